// Forces onto the faces between interior cells, then the obstacle and wall
// conditions on every face.
uniform SAMP u_vel, u_force, u_flag, u_solid;
uniform float u_dt, u_forces;
uniform vec3 u_g;  // gravity * dt
float bc(float o, vec3 c, vec3 d, float comp, vec4 fc, vec4 sc) {
    float fm = F(u_flag, c - d).x;
    float open = fc.x * fm;
    float sv = (1.0 - fc.x) * pick(sc, comp) + fc.x * pick(F(u_solid, c - d), comp);
    return open * o + (1.0 - open) * sv;
}
void main() {
    vec3 c = cell();
    vec3 o = F(u_vel, c).xyz;
    bool cx = c.x <= u_n.x, cy = c.y <= u_n.y, cz = c.z <= u_n.z;
    if (u_forces > 0.5) {
        float h = 0.5 * u_dt;
        if (c.x >= 2.0 && cx && cy && cz) o.x += h * (F(u_force, c - X).x + F(u_force, c).x) + u_g.x;
        if (c.y >= 2.0 && cx && cy && cz) o.y += h * (F(u_force, c - Y).y + F(u_force, c).y) + u_g.y;
        if (c.z >= 2.0 && cx && cy && cz) o.z += h * (F(u_force, c - Z).z + F(u_force, c).z) + u_g.z;
    }
    vec4 fc = F(u_flag, c), sc = F(u_solid, c);
    vec4 r = vec4(0.0);
    if (cy && cz) r.x = bc(o.x, c, X, 0.0, fc, sc);
    if (cx && cz) r.y = bc(o.y, c, Y, 1.0, fc, sc);
    if (cx && cy) r.z = bc(o.z, c, Z, 2.0, fc, sc);
    gl_FragColor = limit(r);
}
