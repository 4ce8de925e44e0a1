uniform vec4 u_color;
#ifdef DG_FLAT_FOG
uniform vec3 u_fog_color;
uniform vec4 u_fog; /* mode (0 linear, 1 exp, 2 exp2), density or start, end, radial */
varying vec4 v_eyeh;
#endif
void main() {
    vec3 c = u_color.rgb;
#ifdef DG_FLAT_FOG
    {
        vec3 e = v_eyeh.xyz / v_eyeh.w;
        float d = u_fog.w > 0.5 ? length(e) : abs(e.z);
        float f;
        if (u_fog.x < 0.5) f = (u_fog.z - d) / (u_fog.z - u_fog.y);
        else if (u_fog.x < 1.5) f = exp(-u_fog.y * d);
        else { float x = u_fog.y * d; f = exp(-x * x); }
        c = mix(u_fog_color, c, clamp(f, 0.0, 1.0));
    }
#endif
    gl_FragColor = vec4(c, u_color.a);
}
