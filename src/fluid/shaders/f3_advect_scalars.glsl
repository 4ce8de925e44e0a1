uniform SAMP u_vel, u_scal;
uniform float u_dt;
void main() {
    vec3 c = cell();
    vec3 f;
    vec3 vel = vel_c(u_vel, c);
    vec3 b = trace(c, vel, u_dt, u_n, f);
    gl_FragColor = limit(react(tri(u_scal, b, f), c, c - u_dt * vel));
}
