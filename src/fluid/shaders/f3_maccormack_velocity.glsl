// MacCormack correction of the face velocities (u_fwd: forward result).
uniform SAMP u_vel, u_fwd;
uniform float u_dt, u_kv;
float mc(vec3 c, vec3 vel, vec3 h, float comp) {
    vec3 ff, fb;
    vec3 bf = trace(c, vel, u_dt, h, ff);
    vec3 bb = trace(c, vel, -u_dt, h, fb);
    vec4 lo, hi;
    corners(u_vel, bf, lo, hi);
    float back = pick(tri(u_fwd, bb, fb), comp);
    float v = pick(F(u_fwd, c), comp) + 0.5 * (pick(F(u_vel, c), comp) - back);
    return clamp(v, pick(lo, comp), pick(hi, comp));
}
void main() {
    vec3 c = cell();
    vec4 o = vec4(0.0);
    if (c.y <= u_n.y && c.z <= u_n.z) o.x = mc(c, vel_u(u_vel, c), HU(), 0.0);
    if (c.x <= u_n.x && c.z <= u_n.z) o.y = mc(c, vel_v(u_vel, c), HV(), 1.0);
    if (c.x <= u_n.x && c.y <= u_n.y) o.z = mc(c, vel_w(u_vel, c), HW(), 2.0);
    gl_FragColor = limit(o * u_kv);
}
