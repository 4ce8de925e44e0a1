// The mass-conserving correction's sums over each (x, y) column of the
// grid, drawn into a 2 width x height plane (the CPU engine's mass_before
// and conserve_mass). Left half, before the advection (u_after = 0):
// (density, fuel, density flux out, fuel flux out), the fluxes upwind
// through the open and inflow faces by the face velocities the advection
// uses; right half, after it (u_after = 1): (density, fuel, fuel burned, 0).
uniform SAMP u_scal, u_vel;
uniform float u_after, u_dt;
uniform vec3 u_cross_lo, u_cross_hi;  // 1 where a low / high face is open or an inflow
uniform vec3 u_gd_lo, u_gd_hi;        // the ghost density of those faces
vec2 flux(float outward, vec4 s, float ghost) {
    return outward > 0.0 ? outward * u_dt * s.xz : vec2(outward * u_dt * ghost, 0.0);
}
void main() {
    vec2 px = floor(gl_FragCoord.xy);
    vec3 c = vec3(px.x + 1.0 - u_after * u_n.x, px.y + 1.0, 1.0);
    vec4 sum = vec4(0.0);
    // a constant bound with a break (GLSL ES 1.00 loops)
    for (int k = 1; k <= 4096; k++) {
        c.z = float(k);
        if (c.z > u_n.z) break;
        vec4 s = F(u_scal, c);
        if (u_after > 0.5) {
            sum += vec4(s.x, s.z, s.w, 0.0);
            continue;
        }
        sum.xy += s.xz;
        vec2 fx = vec2(0.0);
        if (c.x < 1.5 && u_cross_lo.x > 0.5) fx += flux(-F(u_vel, c).x, s, u_gd_lo.x);
        if (c.x > u_n.x - 0.5 && u_cross_hi.x > 0.5) fx += flux(F(u_vel, c + X).x, s, u_gd_hi.x);
        if (c.y < 1.5 && u_cross_lo.y > 0.5) fx += flux(-F(u_vel, c).y, s, u_gd_lo.y);
        if (c.y > u_n.y - 0.5 && u_cross_hi.y > 0.5) fx += flux(F(u_vel, c + Y).y, s, u_gd_hi.y);
        if (c.z < 1.5 && u_cross_lo.z > 0.5) fx += flux(-F(u_vel, c).z, s, u_gd_lo.z);
        if (c.z > u_n.z - 0.5 && u_cross_hi.z > 0.5) fx += flux(F(u_vel, c + Z).z, s, u_gd_hi.z);
        sum.zw += fx;
    }
    gl_FragColor = sum;
}
