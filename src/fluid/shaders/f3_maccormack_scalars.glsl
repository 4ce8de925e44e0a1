uniform SAMP u_vel, u_scal, u_fwd;
uniform float u_dt;
void main() {
    vec3 c = cell();
    vec3 vel = vel_c(u_vel, c);
    vec3 ff, fb;
    vec3 bf = trace(c, vel, u_dt, u_n, ff);
    vec3 bb = trace(c, vel, -u_dt, u_n, fb);
    vec4 lo, hi;
    corners(u_scal, bf, lo, hi);
    vec4 v = clamp(F(u_fwd, c) + 0.5 * (F(u_scal, c) - tri(u_fwd, bb, fb)), lo, hi);
    gl_FragColor = limit(react(v, c, c - u_dt * vel));
}
