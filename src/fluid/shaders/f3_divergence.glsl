// Divergence into the pressure level: (q warm-started or 0, div, n, fl).
uniform SAMP u_vel, u_flag, u_p;
uniform float u_cold;
void main() {
    vec3 c = cell();
    vec4 f = F(u_flag, c);
    vec4 v = F(u_vel, c);
    float d = f.x * ((F(u_vel, c + X).x - v.x) + (F(u_vel, c + Y).y - v.y) + (F(u_vel, c + Z).z - v.z));
    float q = u_cold > 0.5 ? 0.0 : F(u_p, c).x * f.x;
    gl_FragColor = limit(vec4(q, d, f.y, f.x));
}
