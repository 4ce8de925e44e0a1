// Centred force: confinement eps (N x omega) and buoyancy.
uniform SAMP u_vort, u_scal, u_flag;
uniform float u_eps, u_vortex;
uniform vec2 u_ab;  // alpha, beta
float om(vec3 q) { return F(u_vort, clamp(q, vec3(1.0), u_n)).w; }
void main() {
    vec3 c = cell();
    float fl = F(u_flag, c).x;
    vec4 sc = F(u_scal, c);
    float lift = (u_ab.y * sc.y - u_ab.x * sc.x) * fl;
    vec3 f = vec3(0.0, lift, 0.0);
    if (u_vortex > 0.5) {
        vec4 w = F(u_vort, c);
        vec3 g = 0.5 * vec3(om(c + X) - om(c - X), om(c + Y) - om(c - Y), om(c + Z) - om(c - Z));
        g *= inversesqrt(dot(g, g) + 1e-30);
        float s = u_eps * fl;
        f = vec3(s * (g.y * w.z - g.z * w.y), s * (g.z * w.x - g.x * w.z) + lift, s * (g.x * w.y - g.y * w.x));
    }
    gl_FragColor = limit(vec4(f, 0.0));
}
