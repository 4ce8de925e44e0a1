// GLSL of the fluid3d GPU engine: the CPU engine's discretisation pass by
// pass (src/fluid/fluid3d_cpu.c), written once for GLSL ES 1.00 and 3.00
// (dgi_program_build adds the prelude) and for both layouts:
//   F3_TEX3D defined: fields are 3D textures, read with texelFetch; a pass
//                     draws layers u_slice.. (several per draw: the engine
//                     wraps main() to run once per layer, g_dz above u_slice);
//   otherwise:        fields are 2D atlases of z slices, read texel-exactly
//                     (texelFetch on ES 3, a NEAREST sample at the texel
//                     centre on ES 2); a pass draws every slice's quad at once.
// Every field texture has a one-texel border of ghost cells, so interior
// cell (i, j, k) of the CPU engine's padded arrays is texel (i, j, k) here.
// Channels: velocity (u, v, w, 0) on the low faces of a cell; scalars
// (density, temperature, fuel, 0); pressure levels (x, b, n, fl) with n the
// count of fluid neighbours and fl 1 in fluid (and open-wall ghosts);
// flags (fl, n, 0, 0); solid velocity (su, sv, sw, 0).
//
// Shared declarations and helpers of every pass.
// sampler2D defaults to lowp, and Mesa then fetches float textures at
// half precision: the atlas needs highp like the 3D texture.
#if defined(DG_GLSL3) || defined(DG_HIGHP)
precision highp sampler2D;
#endif
uniform vec3 u_n;  // interior cells of the level drawn
uniform vec3 u_atlas;  // columns, tile width, tile height
uniform vec2 u_inv_atlas;  // 1 / atlas size in texels
uniform vec3 u_atlas2;  // the same for a second level
uniform vec2 u_inv_atlas2;
uniform float u_slice;
uniform float u_limit;  // largest magnitude the storage holds
varying vec3 v_org;
#ifdef F3_TEX3D
#define SAMP sampler3D
vec4 F(SAMP t, vec3 c) { return texelFetch(t, ivec3(c), 0); }
vec4 F2(SAMP t, vec3 c) { return texelFetch(t, ivec3(c), 0); }
#else
#define SAMP sampler2D
vec2 atlas_xy(vec3 c, vec3 a) {
    float row = floor((c.z + 0.5) / a.x);
    float col = c.z - row * a.x;
    return vec2(col * a.y + c.x, row * a.z + c.y);
}
#ifdef DG_GLSL3
vec4 F(SAMP t, vec3 c) { return texelFetch(t, ivec2(atlas_xy(c, u_atlas)), 0); }
vec4 F2(SAMP t, vec3 c) { return texelFetch(t, ivec2(atlas_xy(c, u_atlas2)), 0); }
#else
vec4 F(SAMP t, vec3 c) { return texture2D(t, (atlas_xy(c, u_atlas) + 0.5) * u_inv_atlas); }
vec4 F2(SAMP t, vec3 c) { return texture2D(t, (atlas_xy(c, u_atlas2) + 0.5) * u_inv_atlas2); }
#endif
#endif
// The tile origin is the same at every vertex, but interpolation may
// leave it a rounding error off an integer: round it.
// F3_LAYERS: one draw writes that many consecutive layers (MRT); the
// pass body runs once per layer, g_dz layers above u_slice
float g_dz = 0.0;
vec3 cell() { vec3 o = floor(v_org + 0.5); return vec3(floor(gl_FragCoord.xy) - o.xy, o.z + u_slice + g_dz); }
const vec3 X = vec3(1.0, 0.0, 0.0);
const vec3 Y = vec3(0.0, 1.0, 0.0);
const vec3 Z = vec3(0.0, 0.0, 1.0);
vec3 HU() { return vec3(u_n.x + 1.0, u_n.y, u_n.z); }
vec3 HV() { return vec3(u_n.x, u_n.y + 1.0, u_n.z); }
vec3 HW() { return vec3(u_n.x, u_n.y, u_n.z + 1.0); }
// Face components with the CPU engine's clamp-to-edge ghosts.
float U(SAMP t, vec3 c) { return F(t, clamp(c, vec3(1.0), HU())).x; }
float V(SAMP t, vec3 c) { return F(t, clamp(c, vec3(1.0), HV())).y; }
float W(SAMP t, vec3 c) { return F(t, clamp(c, vec3(1.0), HW())).z; }
vec3 vel_u(SAMP t, vec3 c) {
    return vec3(U(t, c), 0.25 * (V(t, c - X) + V(t, c) + V(t, c - X + Y) + V(t, c + Y)),
                0.25 * (W(t, c - X) + W(t, c) + W(t, c - X + Z) + W(t, c + Z)));
}
vec3 vel_v(SAMP t, vec3 c) {
    return vec3(0.25 * (U(t, c - Y) + U(t, c) + U(t, c - Y + X) + U(t, c + X)), V(t, c),
                0.25 * (W(t, c - Y) + W(t, c) + W(t, c - Y + Z) + W(t, c + Z)));
}
vec3 vel_w(SAMP t, vec3 c) {
    return vec3(0.25 * (U(t, c - Z) + U(t, c) + U(t, c - Z + X) + U(t, c + X)),
                0.25 * (V(t, c - Z) + V(t, c) + V(t, c - Z + Y) + V(t, c + Y)), W(t, c));
}
vec3 vel_c(SAMP t, vec3 c) {
    return vec3(0.5 * (U(t, c) + U(t, c + X)), 0.5 * (V(t, c) + V(t, c + Y)), 0.5 * (W(t, c) + W(t, c + Z)));
}
vec4 lerp4(vec4 a, vec4 b, float t) { return a + t * (b - a); }
// Trilinear sample from lower corner b with fractions f.
vec4 tri(SAMP t, vec3 b, vec3 f) {
    vec4 c00 = lerp4(F(t, b), F(t, b + X), f.x);
    vec4 c10 = lerp4(F(t, b + Y), F(t, b + Y + X), f.x);
    vec4 c01 = lerp4(F(t, b + Z), F(t, b + Z + X), f.x);
    vec4 c11 = lerp4(F(t, b + Z + Y), F(t, b + Z + Y + X), f.x);
    return lerp4(lerp4(c00, c10, f.y), lerp4(c01, c11, f.y), f.z);
}
void corners(SAMP t, vec3 b, out vec4 lo, out vec4 hi) {
    vec4 a0 = F(t, b), a1 = F(t, b + X), a2 = F(t, b + Y), a3 = F(t, b + Y + X);
    vec4 a4 = F(t, b + Z), a5 = F(t, b + Z + X), a6 = F(t, b + Z + Y), a7 = F(t, b + Z + Y + X);
    lo = min(min(min(a0, a1), min(a2, a3)), min(min(a4, a5), min(a6, a7)));
    hi = max(max(max(a0, a1), max(a2, a3)), max(max(a4, a5), max(a6, a7)));
}
// Back-trace from c by s * vel, clamped to [1, h]: lower corner and fractions.
vec3 trace(vec3 c, vec3 vel, float s, vec3 h, out vec3 f) {
    vec3 p = clamp(c - s * vel, vec3(1.0), h);
    vec3 b = min(floor(p), h - 1.0);
    f = p - b;
    return b;
}
float pick(vec4 v, float comp) { return comp < 0.5 ? v.x : (comp < 1.5 ? v.y : v.z); }
vec4 limit(vec4 v) { return clamp(v, -u_limit, u_limit); }
