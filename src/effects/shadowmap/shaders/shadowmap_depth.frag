varying vec2 v_zw;
void main() {
#ifdef DG_SM_PACKED
    float z = clamp(v_zw.x / v_zw.y * 0.5 + 0.5, 0.0, 0.99999);
    float v = z * 255.0;
    float r = floor(v);
    v = (v - r) * 255.0;
    float g = floor(v);
    v = (v - g) * 255.0;
    float b = floor(v);
    gl_FragColor = vec4(r, g, b, 255.0) / 255.0;
#else
    gl_FragColor = vec4(1.0);
#endif
}
