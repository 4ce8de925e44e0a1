// Gaussian splats, F3_SPLATS at a time: u_sp[i] = (index-space centre of
// the scalars, radius), u_sa[i] = amounts (velocity xyz or scalars). The
// CPU engine's box of 3 radii and its separable product are reproduced.
uniform SAMP u_src;
uniform float u_count, u_faces;
uniform vec4 u_sp[F3_SPLATS];
uniform vec4 u_sa[F3_SPLATS];
float gauss(vec3 c, vec3 p, float r, float amount, vec3 h) {
    float reach = 3.0 * r;
    vec3 lo = max(floor(p - reach), vec3(1.0)), hi = min(ceil(p + reach), h);
    if (any(lessThan(c, lo)) || any(greaterThan(c, hi))) return 0.0;
    float ir = 1.0 / (r * r);
    vec3 d = c - p;
    return amount * exp(-d.z * d.z * ir) * exp(-d.y * d.y * ir) * exp(-d.x * d.x * ir);
}
void main() {
    vec3 c = cell();
    vec4 o = F(u_src, c);
    for (int i = 0; i < F3_SPLATS; i++) {
        if (float(i) >= u_count) break;
        vec3 p = u_sp[i].xyz;
        float r = u_sp[i].w;
        vec4 a = u_sa[i];
        if (u_faces > 0.5) {
            if (a.x != 0.0 && c.y <= u_n.y && c.z <= u_n.z) o.x += gauss(c, p + vec3(0.5, 0.0, 0.0), r, a.x, HU());
            if (a.y != 0.0 && c.x <= u_n.x && c.z <= u_n.z) o.y += gauss(c, p + vec3(0.0, 0.5, 0.0), r, a.y, HV());
            if (a.z != 0.0 && c.x <= u_n.x && c.y <= u_n.y) o.z += gauss(c, p + vec3(0.0, 0.0, 0.5), r, a.z, HW());
        } else {
            if (a.x != 0.0) o.x += gauss(c, p, r, a.x, u_n);
            if (a.y != 0.0) o.y += gauss(c, p, r, a.y, u_n);
            if (a.z != 0.0) o.z += gauss(c, p, r, a.z, u_n);
        }
    }
    gl_FragColor = limit(o);
}
