// Faces between two fluid cells (or fluid and an open wall) lose grad q.
uniform SAMP u_vel, u_p;
void main() {
    vec3 c = cell();
    vec3 o = F(u_vel, c).xyz;
    vec4 pc = F(u_p, c);
    bool cx = c.x <= u_n.x, cy = c.y <= u_n.y, cz = c.z <= u_n.z;
    vec4 r = vec4(0.0);
    if (cy && cz) { vec4 m = F(u_p, c - X); r.x = o.x - pc.w * m.w * (pc.x - m.x); }
    if (cx && cz) { vec4 m = F(u_p, c - Y); r.y = o.y - pc.w * m.w * (pc.x - m.x); }
    if (cx && cy) { vec4 m = F(u_p, c - Z); r.z = o.z - pc.w * m.w * (pc.x - m.x); }
    gl_FragColor = limit(r);
}
