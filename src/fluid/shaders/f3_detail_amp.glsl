// Render-time detail: the amplitude a of each cell (dgi_fluid3d_detail_amp):
// strength * |u - mean of u over the cell and its six neighbours|, at most
// one cell, from the centred velocity (neighbours clamped to the grid).
uniform SAMP u_vel;
uniform float u_strength;
vec3 vc(vec3 c) { return vel_c(u_vel, clamp(c, vec3(1.0), u_n)); }
void main() {
    vec3 c = cell();
    vec3 v = vc(c);
    vec3 m = v + vc(c - X) + vc(c + X) + vc(c - Y) + vc(c + Y) + vc(c - Z) + vc(c + Z);
    vec3 d = v - m * (1.0 / 7.0);
    gl_FragColor = vec4(min(u_strength * sqrt(dot(d, d)), 1.0), 0.0, 0.0, 0.0);
}
