// Semi-Lagrangian advection of the face velocities; u_kv scales the result
// (dissipation; 1 for the MacCormack forward pass).
uniform SAMP u_vel;
uniform float u_dt, u_kv;
float adv(vec3 c, vec3 vel, vec3 h, float comp) {
    vec3 f;
    vec3 b = trace(c, vel, u_dt, h, f);
    return pick(tri(u_vel, b, f), comp);
}
void main() {
    vec3 c = cell();
    vec4 o = vec4(0.0);
    if (c.y <= u_n.y && c.z <= u_n.z) o.x = adv(c, vel_u(u_vel, c), HU(), 0.0);
    if (c.x <= u_n.x && c.z <= u_n.z) o.y = adv(c, vel_v(u_vel, c), HV(), 1.0);
    if (c.x <= u_n.x && c.y <= u_n.y) o.z = adv(c, vel_w(u_vel, c), HW(), 2.0);
    gl_FragColor = limit(o * u_kv);
}
