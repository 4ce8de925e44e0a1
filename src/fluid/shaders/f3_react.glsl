// Combustion and dissipation after the scalars' advection (u_react = 1),
// after a back-trace that ends beyond an open or inflow face took that
// face's ghost value (ambient air, or the inflow's smoke and heat) one cell
// outside, linearly: p is the unclamped trace (the CPU engine's inflow_mix,
// faces in the same order). The fourth channel keeps the fuel burned in
// the cell this step (for the mass-conserving correction).
uniform SAMP u_flag;
uniform vec3 u_ghost_lo, u_ghost_hi;  // 1 where the low / high face of an axis has a ghost
uniform vec4 u_ghost[6];              // ghost scalars of faces -x, +x, -y, +y, -z, +z
vec4 ghost_mix(vec4 s, float w, vec4 g) { return g + w * (s - g); }
uniform float u_react;
uniform vec3 u_keep;  // 1 / (1 + rate dt) for density, temperature, fuel
uniform vec4 u_burn;  // burn_rate dt, ignition, heat, smoke
vec4 react(vec4 s, vec3 c, vec3 p) {
    if (u_react < 0.5) return s;
    vec3 wl = clamp(p, 0.0, 1.0), wh = clamp(u_n + 1.0 - p, 0.0, 1.0);
    if (u_ghost_lo.x > 0.5) s = ghost_mix(s, wl.x, u_ghost[0]);
    if (u_ghost_hi.x > 0.5) s = ghost_mix(s, wh.x, u_ghost[1]);
    if (u_ghost_lo.y > 0.5) s = ghost_mix(s, wl.y, u_ghost[2]);
    if (u_ghost_hi.y > 0.5) s = ghost_mix(s, wh.y, u_ghost[3]);
    if (u_ghost_lo.z > 0.5) s = ghost_mix(s, wl.z, u_ghost[4]);
    if (u_ghost_hi.z > 0.5) s = ghost_mix(s, wh.z, u_ghost[5]);
    float fl = F(u_flag, c).x;
    float T = s.y, Fu = s.z;
    float burned = T > u_burn.y ? min(Fu, u_burn.x) : 0.0;
    return vec4((s.x + u_burn.w * burned) * u_keep.x * fl, (T + u_burn.z * burned) * u_keep.y * fl,
                (Fu - burned) * u_keep.z * fl, burned);
}
