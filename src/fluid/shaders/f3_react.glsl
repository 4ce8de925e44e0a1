// Combustion and dissipation after the scalars' advection (u_react = 1).
uniform SAMP u_flag;
uniform float u_react;
uniform vec3 u_keep;  // 1 / (1 + rate dt) for density, temperature, fuel
uniform vec4 u_burn;  // burn_rate dt, ignition, heat, smoke
vec4 react(vec4 s, vec3 c) {
    if (u_react < 0.5) return s;
    float fl = F(u_flag, c).x;
    float T = s.y, Fu = s.z;
    float burned = T > u_burn.y ? min(Fu, u_burn.x) : 0.0;
    return vec4((s.x + u_burn.w * burned) * u_keep.x * fl, (T + u_burn.z * burned) * u_keep.y * fl,
                (Fu - burned) * u_keep.z * fl, 0.0);
}
