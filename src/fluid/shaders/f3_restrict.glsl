// Coarse right-hand side 4 * mean of the children's residuals (the fine
// level is read through F2 / u_atlas2, u_nf its interior size).
uniform SAMP u_r, u_flag;
uniform vec3 u_nf;
void main() {
    vec3 C = cell();
    float s = 0.0;
    for (int dk = 0; dk < 2; dk++) {
        float k = 2.0 * C.z - 1.0 + float(dk);
        if (k > u_nf.z) continue;
        for (int dj = 0; dj < 2; dj++) {
            float j = 2.0 * C.y - 1.0 + float(dj);
            if (j > u_nf.y) continue;
            float i = 2.0 * C.x - 1.0;
            s += F2(u_r, vec3(i, j, k)).x;
            if (i + 1.0 <= u_nf.x) s += F2(u_r, vec3(i + 1.0, j, k)).x;
        }
    }
    vec4 f = F(u_flag, C);
    gl_FragColor = limit(vec4(0.0, 0.5 * s * f.x, f.y, f.x));
}
