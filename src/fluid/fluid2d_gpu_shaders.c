/* GLSL of the fluid2d GPU engine. One fragment source holds every pass;
 * the engine selects a pass and the storage variant with #defines:
 *   DG_PASS_*   which pass (VEL, JACOBI, GRADIENT, SCALARS, PREDICT_VEL,
 *               PREDICT_S, COLOR, COPY_OBS, MG_SMOOTH, MG_RESTRICT,
 *               MG_PROLONG)
 *   DG_FIXED    fields stored as 16-bit fixed point, two values per RGBA8
 *               texel: a logical RGBA field is two textures (xy, zw), and
 *               DG_OUT_HALF 0/1 says which half this draw writes
 *   DG_HWLIN    bilinear samples by the texture unit (float storage with
 *               linear filtering); otherwise four fetches and mix()
 *   DG_OBST     obstacles present (the obstacle texture is read)
 *   DG_MC       MacCormack advection
 *   DG_VORT     vorticity confinement
 *   DG_BANDS    the field textures hold the grid in bands side by side
 *               (fluid2d_gpu.c says why): field_tc() maps a cell to its
 *               texel, frag_cell() a fragment of a field target to its cell
 * The formulas follow the CPU engine (fluid2d_cpu.c) term by term; the
 * comments there explain them. Without bands cell (i, j) is texel (i, j)
 * and a fragment's cell is floor(gl_FragCoord.xy). */
#include "fluid/fluid2d_gpu.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *const dgi_f2_vs =
    "attribute vec2 a_position;\n"
    "void main() { gl_Position = vec4(a_position, 0.0, 1.0); }\n";

/* Mesh injection: clip position now and dt ago, the velocity in grid
 * cells per second as a perspective-correct varying. */
const char *const dgi_f2_mesh_vs =
    "attribute vec3 a_position;\n"
    "uniform mat4 u_prev, u_cur;\n"
    "uniform vec2 u_size;\n"
    "uniform float u_inv_dt;\n"
    "varying vec2 v_vel;\n"
    "void main() {\n"
    "  vec4 c = u_cur * vec4(a_position, 1.0);\n"
    "  vec4 p = u_prev * vec4(a_position, 1.0);\n"
    "  vec2 gc = (c.xy / c.w * 0.5 + 0.5) * u_size;\n"
    "  vec2 gp = (p.xy / p.w * 0.5 + 0.5) * u_size;\n"
    "  v_vel = (gc - gp) * u_inv_dt;\n"
    "  gl_Position = c;\n"
    "}\n";

const char *const dgi_f2_mesh_fs =
    "varying vec2 v_vel;\n"
    "#ifdef DG_FIXED\n"
    "uniform vec2 u_obs_lo, u_obs_span;\n"
    "#endif\n"
    "void main() {\n"
    "#ifdef DG_FIXED\n"
    "  vec2 k = floor(clamp((v_vel - u_obs_lo) / u_obs_span, 0.0, 1.0) * 65534.0 + 0.5) + 1.0;\n"
    "  vec2 hi = floor(k / 256.0);\n"
    "  gl_FragColor = vec4(hi.x, k.x - hi.x * 256.0, hi.y, k.y - hi.y * 256.0) / 255.0;\n"
    "#else\n"
    "  gl_FragColor = vec4(v_vel, 1.0, 0.0);\n"
    "#endif\n"
    "}\n";

const char *const dgi_f2_fs_parts[] = {
    /* Samplers default to lowp in fragment shaders, and Mesa returns lowp
     * texture results at half precision: the fields need the full float. */
    "#ifdef GL_FRAGMENT_PRECISION_HIGH\n"
    "precision highp sampler2D;\n"
    "#endif\n"
    "uniform vec2 u_size;\n"  /* grid (or level) size */
    "uniform vec2 u_inv;\n"   /* 1 / u_size */
    "uniform vec4 u_edges;\n" /* left closed, bottom closed, right open, top open (1 = yes) */
    "uniform vec4 u_open;\n"  /* open left, right, bottom, top */
    "float sat(float x) { return clamp(x, 0.0, 1.0); }\n"
    /* Texel (i, j), clamped to the grid: a texel-centre sample through a
     * NEAREST filter, clamped by CLAMP_TO_EDGE (on llvmpipe a third
     * cheaper than texelFetch); texelFetch where the pass filters the
     * fields linearly (DG_LINEAR_PASS on ES 3: a linear sample at a centre
     * is exact only where the coordinate arithmetic is). */
    "#ifdef DG_BANDS\n"
    /* Band b = floor(j / bh) holds rows b bh .. (b + 1) bh - 1 at columns
     * b w ..: cell (i, j) is texel (i + b w, j - b bh). Cells are clamped
     * to the grid first (the texture's edge clamp would read a neighbour
     * band); +0.5 keeps the floor off the band boundaries' rounding. */
    "uniform vec4 u_band;\n"   /* w, bh, 1 / bh, 0 */
    "uniform vec2 u_tinv;\n"   /* 1 / the field texture's size */
    "uniform float u_oband;\n" /* 1 / w when this pass writes a field, 0 when it writes a plain target */
    "vec2 field_tc(vec2 c) {\n"
    "  c = clamp(c, vec2(0.0), u_size - 1.0);\n"
    "  float b = floor((c.y + 0.5) * u_band.z);\n"
    "  return (c + vec2(b * u_band.x + 0.5, 0.5 - b * u_band.y)) * u_tinv;\n"
    "}\n"
    "vec2 frag_cell() {\n"
    "  vec2 f = floor(gl_FragCoord.xy);\n"
    "  float b = floor((f.x + 0.5) * u_oband);\n"
    "  return f + vec2(-b * u_band.x, b * u_band.y);\n"
    "}\n"
    "#define FETCH(t, c) texture2D(t, ((c) + 0.5) * u_inv)\n"
    "#define FFETCH(t, c) texture2D(t, field_tc(c))\n"
    "#else\n"
    "#define frag_cell() floor(gl_FragCoord.xy)\n"
    "#if defined(DG_GLSL3) && defined(DG_LINEAR_PASS)\n"
    "#define FETCH(t, c) texelFetch(t, ivec2(clamp(c, vec2(0.0), u_size - 1.0)), 0)\n"
    "#else\n"
    "#define FETCH(t, c) texture2D(t, ((c) + 0.5) * u_inv)\n"
    "#endif\n"
    "#define FFETCH(t, c) FETCH(t, c)\n"
    "#endif\n"
    "#ifdef DG_FIXED\n"
    ,
    /* value = lo + span * k / 65534, k in 0..65534 in two bytes (hi, lo) */
    "vec2 dec2(vec4 t, vec2 lo, vec2 span) {\n"
    "  vec4 b = floor(t * 255.0 + 0.5);\n"
    "  return lo + span * ((b.xz * 256.0 + b.yw) / 65534.0);\n"
    "}\n"
    "vec4 enc2(vec2 v, vec2 lo, vec2 span) {\n"
    "  vec2 k = floor(clamp((v - lo) / span, 0.0, 1.0) * 65534.0 + 0.5);\n"
    "  vec2 hi = floor(k / 256.0);\n"
    "  return vec4(hi.x, k.x - hi.x * 256.0, hi.y, k.y - hi.y * 256.0) / 255.0;\n"
    "}\n"
    "uniform vec4 u_vp_lo, u_vp_span, u_s_lo, u_s_span, u_out_lo, u_out_span;\n"
    "uniform vec2 u_obs_lo, u_obs_span;\n"
    "uniform sampler2D u_vp0, u_vp1, u_s0, u_s1, u_h0, u_h1, u_obs;\n"
    "vec4 VPt(vec2 c) {\n"
    "  return vec4(dec2(FFETCH(u_vp0, c), u_vp_lo.xy, u_vp_span.xy), dec2(FFETCH(u_vp1, c), u_vp_lo.zw, u_vp_span.zw)); }\n"
    "vec4 St(vec2 c) {\n"
    "  return vec4(dec2(FFETCH(u_s0, c), u_s_lo.xy, u_s_span.xy), dec2(FFETCH(u_s1, c), u_s_lo.zw, u_s_span.zw)); }\n"
    "#ifdef DG_HAT_S\n"
    "vec4 Ht(vec2 c) {\n"
    "  return vec4(dec2(FFETCH(u_h0, c), u_s_lo.xy, u_s_span.xy), dec2(FFETCH(u_h1, c), u_s_lo.zw, u_s_span.zw)); }\n"
    "#else\n"
    "vec4 Ht(vec2 c) {\n"
    "  return vec4(dec2(FFETCH(u_h0, c), u_vp_lo.xy, u_vp_span.xy), dec2(FFETCH(u_h1, c), u_vp_lo.zw, u_vp_span.zw)); }\n"
    "#endif\n"
    ,
    /* obstacle: code 0 = fluid, else velocity = lo + span * (code - 1) / 65534 */
    "vec3 Ot(vec2 c) { vec4 b = floor(FETCH(u_obs, c) * 255.0 + 0.5);\n"
    "  vec2 k = b.xz * 256.0 + b.yw;\n"
    "  return k.x > 0.5 ? vec3(u_obs_lo + u_obs_span * ((k - 1.0) / 65534.0), 1.0) : vec3(0.0); }\n"
    "void store(vec4 v) {\n"
    "#if DG_OUT_HALF == 0\n"
    "  gl_FragColor = enc2(v.xy, u_out_lo.xy, u_out_span.xy);\n"
    "#else\n"
    "  gl_FragColor = enc2(v.zw, u_out_lo.zw, u_out_span.zw);\n"
    "#endif\n"
    "}\n"
    "#else\n"
    "uniform sampler2D u_vp0, u_s0, u_h0, u_obs;\n"
    "vec4 VPt(vec2 c) { return FFETCH(u_vp0, c); }\n"
    "vec4 St(vec2 c) { return FFETCH(u_s0, c); }\n"
    "vec4 Ht(vec2 c) { return FFETCH(u_h0, c); }\n"
    "vec3 Ot(vec2 c) { return FETCH(u_obs, c).xyz; }\n"
    "void store(vec4 v) { gl_FragColor = v; }\n"
    "#endif\n"
    ,
    /* Bilinear samples at index-space p (sample (i, j) at (i, j)), clamped. */
    "#ifdef DG_HWLIN\n"
    "vec4 VPb(vec2 p) { return texture2D(u_vp0, (clamp(p, vec2(0.0), u_size - 1.0) + 0.5) * u_inv); }\n"
    "vec4 Sb(vec2 p) { return texture2D(u_s0, (clamp(p, vec2(0.0), u_size - 1.0) + 0.5) * u_inv); }\n"
    "vec4 Hb(vec2 p) { return texture2D(u_h0, (clamp(p, vec2(0.0), u_size - 1.0) + 0.5) * u_inv); }\n"
    "#else\n"
    "#define DG_BILINEAR(NAME, FETCH) vec4 NAME(vec2 p) {\\\n"
    "  p = clamp(p, vec2(0.0), u_size - 1.0);\\\n"
    "  vec2 i0 = min(floor(p), u_size - 2.0); vec2 f = p - i0;\\\n"
    "  vec4 a = FETCH(i0), b = FETCH(i0 + vec2(1.0, 0.0)), c = FETCH(i0 + vec2(0.0, 1.0)), d = FETCH(i0 + vec2(1.0));\\\n"
    "  return mix(mix(a, b, f.x), mix(c, d, f.x), f.y); }\n"
    "DG_BILINEAR(VPb, VPt)\n"
    "DG_BILINEAR(Sb, St)\n"
    "DG_BILINEAR(Hb, Ht)\n"
    "#endif\n"
    ,
    /* The four samples around p and the bilinear weights (MacCormack clamp). */
    "#define DG_CORNERS(NAME, FETCH) void NAME(vec2 p, out vec4 a, out vec4 b, out vec4 c, out vec4 d, out vec2 f) {\\\n"
    "  p = clamp(p, vec2(0.0), u_size - 1.0);\\\n"
    "  vec2 i0 = min(floor(p), u_size - 2.0); f = p - i0;\\\n"
    "  a = FETCH(i0); b = FETCH(i0 + vec2(1.0, 0.0)); c = FETCH(i0 + vec2(0.0, 1.0)); d = FETCH(i0 + vec2(1.0)); }\n"
    "DG_CORNERS(VPc, VPt)\n"
    "DG_CORNERS(Sc, St)\n"
    ,
    /* Cell kinds: 0 fluid, 1 solid (or outside: wall), 2 open-edge cell. */
    "float solid_at(vec2 c) {\n"
    "#ifdef DG_OBST\n"
    "  return Ot(c).z;\n"
    "#else\n"
    "  return 0.0;\n"
    "#endif\n"
    "}\n"
    /* a wall (outside) or a solid: a ghost in the pressure solve */
    "float ghost_at(vec2 c) {\n"
    "  return (c.x < 0.0 || c.y < 0.0 || c.x > u_size.x - 0.5 || c.y > u_size.y - 0.5 || solid_at(c) > 0.5) ? 1.0 : 0.0;\n"
    "}\n"
    "float kind_at(vec2 c) {\n"
    "  if (c.x < 0.0 || c.y < 0.0 || c.x > u_size.x - 0.5 || c.y > u_size.y - 0.5) return 1.0;\n"
    "  if (solid_at(c) > 0.5) return 1.0;\n"
    "  if ((u_open.x > 0.5 && c.x < 0.5) || (u_open.y > 0.5 && c.x > u_size.x - 1.5) ||\n"
    "      (u_open.z > 0.5 && c.y < 0.5) || (u_open.w > 0.5 && c.y > u_size.y - 1.5)) return 2.0;\n"
    "  return 0.0;\n"
    "}\n"
    ,
    /* Staggered velocity where it is not stored (closed left/bottom wall faces are zero). */
    "float Uf(vec2 c) { return VPt(c).x; }\n"
    "float Vf(vec2 c) { return VPt(c).y; }\n"
    /* From texel values (named by offset: m1 = -1), so that a pass that
     * fetched a neighbourhood once computes them all from registers: the
     * compiler cannot merge fetches at c + a + b and c + (a + b). */
    "float v_uface(vec2 c, vec4 p00, vec4 p10, vec4 p0m1, vec4 p1m1) {\n"
    "  float top = p00.y + p10.y;\n"
    "  float below = c.y > 0.5 ? p0m1.y + p1m1.y : (u_edges.y > 0.5 ? 0.0 : top);\n"
    "  return 0.25 * (below + top);\n"
    "}\n"
    "float u_vface(vec2 c, vec4 p00, vec4 p01, vec4 pm10, vec4 pm11) {\n"
    "  float right = p00.x + p01.x;\n"
    "  float left = c.x > 0.5 ? pm10.x + pm11.x : (u_edges.x > 0.5 ? 0.0 : right);\n"
    "  return 0.25 * (left + right);\n"
    "}\n"
    "float u_centre(vec2 c, vec4 p00, vec4 pm10) { return 0.5 * ((c.x > 0.5 ? pm10.x : (u_edges.x > 0.5 ? 0.0 : p00.x)) + p00.x); }\n"
    "float v_centre(vec2 c, vec4 p00, vec4 p0m1) { return 0.5 * ((c.y > 0.5 ? p0m1.y : (u_edges.y > 0.5 ? 0.0 : p00.y)) + p00.y); }\n"
    "float v_at_uface(vec2 c) {\n"
    "  return v_uface(c, VPt(c), VPt(c + vec2(1.0, 0.0)), VPt(c + vec2(0.0, -1.0)), VPt(c + vec2(1.0, -1.0))); }\n"
    "float u_at_vface(vec2 c) {\n"
    "  return u_vface(c, VPt(c), VPt(c + vec2(0.0, 1.0)), VPt(c + vec2(-1.0, 0.0)), VPt(c + vec2(-1.0, 1.0))); }\n"
    "float u_at_centre(vec2 c) { return u_centre(c, VPt(c), VPt(c + vec2(-1.0, 0.0))); }\n"
    "float v_at_centre(vec2 c) { return v_centre(c, VPt(c), VPt(c + vec2(0.0, -1.0))); }\n"
    "float wall_x(float x) { return u_edges.x > 0.5 ? clamp(1.0 + x, 0.0, 1.0) : 1.0; }\n"
    "float wall_y(float y) { return u_edges.y > 0.5 ? clamp(1.0 + y, 0.0, 1.0) : 1.0; }\n"
    "uniform int u_nsplat;\n"
    "uniform vec4 u_sp_pos[DG_MAX_SPLATS];\n" /* x, y, 1/r^2, fuel        */
    "uniform vec4 u_sp_val[DG_MAX_SPLATS];\n" /* velocity | dye + temperature */
    /* The splat loop: DG_NSPLAT (0, 1, 2, 4, 8 or 16, the step's splat
     * count rounded up) is a compile-time bound, as GLSL ES 1.00 asks; a
     * loop to the uniform count instead costs llvmpipe a quarter of a
     * millisecond per pass even when it runs no iteration, and unrolling
     * all 16 costs seconds of compilation. */
    "#define SPLAT_LOOP(k) for (int k = 0; k < DG_NSPLAT; ++k) if (k < u_nsplat)\n"
    /* a macro, not a function: GLSL ES 1.00 (WebGL 1, mobile) indexes uniform
     * arrays in fragment shaders only with loop indices or constants */
    "#define gauss(k, p) exp(-(((p).x - u_sp_pos[k].x) * ((p).x - u_sp_pos[k].x) + "
    "((p).y - u_sp_pos[k].y) * ((p).y - u_sp_pos[k].y)) * u_sp_pos[k].z)\n"
    "uniform float u_dt;\n"

    ,
    /* ---- velocity and fuel --------------------------------------------- */
    "#if defined(DG_PASS_VEL) || defined(DG_PASS_PREDICT_VEL)\n"
    "uniform float u_kv, u_kf, u_cold, u_eps;\n"
    "uniform vec2 u_grav, u_buoy, u_burnprev;\n"
    "#ifdef DG_VORT\n"
    /* curl at the corner of texel a from a, its right and its upper neighbour */
    "float wc(vec4 a, vec4 ar, vec4 au) { return (ar.y - a.y) - (au.x - a.x); }\n"
    /* confinement force at a cell centre from the curls at its four corners */
    "vec2 fcell(float bl, float br, float tl, float tr) {\n"
    "  float om = 0.25 * (bl + br + tl + tr);\n"
    "  float gx = 0.5 * ((abs(br) + abs(tr)) - (abs(bl) + abs(tl)));\n"
    "  float gy = 0.5 * ((abs(tl) + abs(tr)) - (abs(bl) + abs(br)));\n"
    "  float inv = 1.0 / (sqrt(gx * gx + gy * gy) + 1e-5);\n"
    "  return vec2(u_eps * ((gy * inv) * om), -u_eps * ((gx * inv) * om));\n"
    "}\n"
    "#endif\n"
    ,
    /* Semi-Lagrangian (or MacCormack-corrected) value of channel ch of VP at back point bk. */
    "float adv_vp(vec2 bk, vec2 fw, float here, int ch, float fac, float facf) {\n"
    "#ifdef DG_MC\n"
    "  vec4 a, b, c, d; vec2 f;\n"
    "  VPc(bk, a, b, c, d, f);\n"
    "  vec4 sl4 = mix(mix(a, b, f.x), mix(c, d, f.x), f.y);\n"
    "  vec4 mn = min(min(a, b), min(c, d)), mx = max(max(a, b), max(c, d));\n"
    "  vec4 hat = Hb(fw);\n"
    "  float sl = (ch == 0 ? sl4.x : ch == 1 ? sl4.y : sl4.w) * fac;\n"
    "  float back = (ch == 0 ? hat.x : ch == 1 ? hat.y : hat.w) * facf;\n"
    "  float lo = ch == 0 ? mn.x : ch == 1 ? mn.y : mn.w, hi = ch == 0 ? mx.x : ch == 1 ? mx.y : mx.w;\n"
    "  if (fac < 1.0) { lo = min(lo, 0.0); hi = max(hi, 0.0); }\n"
    "  return clamp(sl + 0.5 * (here - back), lo, hi);\n"
    "#else\n"
    "  vec4 s = VPb(bk);\n"
    "  return (ch == 0 ? s.x : ch == 1 ? s.y : s.w) * fac;\n"
    "#endif\n"
    "}\n"
    "float face_solid(vec2 c, vec2 n, bool n_valid, int comp, out float vel) {\n"
    "#ifdef DG_OBST\n"
    "  vec3 oa = Ot(c), ob = n_valid ? Ot(n) : vec3(0.0);\n"
    "  float va = comp == 0 ? oa.x : oa.y, vb = comp == 0 ? ob.x : ob.y;\n"
    "  bool sa = oa.z > 0.5, sb = ob.z > 0.5;\n"
    "  vel = (sa && sb) ? 0.5 * (va + vb) : (sa ? va : vb);\n"
    "  return (sa || sb) ? 1.0 : 0.0;\n"
    "#else\n"
    "  vel = 0.0;\n"
    "  return 0.0;\n"
    "#endif\n"
    "}\n"
    "void main() {\n"
    "  vec2 c = frag_cell();\n"
    "  float dt = u_dt;\n"
    /* the neighbourhood, each texel fetched once */
    "  vec4 C = VPt(c);\n"
    "  vec4 p10 = VPt(c + vec2(1.0, 0.0)), pm10 = VPt(c + vec2(-1.0, 0.0));\n"
    "  vec4 p01 = VPt(c + vec2(0.0, 1.0)), p0m1 = VPt(c + vec2(0.0, -1.0));\n"
    "  vec4 p1m1 = VPt(c + vec2(1.0, -1.0)), pm11 = VPt(c + vec2(-1.0, 1.0));\n"
    "  float vv = v_uface(c, C, p10, p0m1, p1m1), uu = u_vface(c, C, p01, pm10, pm11);\n"
    "  float uc = u_centre(c, C, pm10), vc = v_centre(c, C, p0m1);\n"
    "#ifdef DG_PASS_PREDICT_VEL\n"
    ,
    /* plain semi-Lagrangian u, v, fuel: the MacCormack prediction */
    "  vec2 bu = vec2(c.x - dt * C.x, c.y - dt * vv);\n"
    "  vec2 bv = vec2(c.x - dt * uu, c.y - dt * C.y);\n"
    "  vec2 bf = vec2(c.x - dt * uc, c.y - dt * vc);\n"
    "  store(vec4(VPb(bu).x * wall_x(bu.x), VPb(bv).y * wall_y(bv.y), 0.0, VPb(bf).w));\n"
    "#else\n"
    "#ifdef DG_VORT\n"
    "  vec4 pm1m1 = VPt(c + vec2(-1.0, -1.0)), p2m1 = VPt(c + vec2(2.0, -1.0)), p20 = VPt(c + vec2(2.0, 0.0));\n"
    "  vec4 p11 = VPt(c + vec2(1.0, 1.0)), pm12 = VPt(c + vec2(-1.0, 2.0)), p02 = VPt(c + vec2(0.0, 2.0));\n"
    "  float wm1m1 = wc(pm1m1, p0m1, pm10), w0m1 = wc(p0m1, p1m1, C), w1m1 = wc(p1m1, p2m1, p10);\n"
    "  float wm10 = wc(pm10, C, pm11), w00 = wc(C, p10, p01), w10 = wc(p10, p20, p11);\n"
    "  float wm11 = wc(pm11, p01, pm12), w01 = wc(p01, p11, p02);\n"
    "  vec2 f00 = fcell(wm1m1, w0m1, wm10, w00), f10 = fcell(w0m1, w1m1, w00, w10), f01 = fcell(wm10, w00, wm11, w01);\n"
    "#endif\n"
    ,
    /* u on the right face */
    "  vec2 bu = vec2(c.x - dt * C.x, c.y - dt * vv), fu = vec2(c.x + dt * C.x, c.y + dt * vv);\n"
    "  float un = adv_vp(bu, fu, C.x, 0, wall_x(bu.x), wall_x(fu.x));\n"
    "  float force = u_grav.x;\n"
    "#ifdef DG_VORT\n"
    "  force += 0.5 * (f00.x + f10.x);\n"
    "#endif\n"
    "  un = un * u_kv + dt * force;\n"
    ,
    /* v on the top face */
    "  vec2 bv = vec2(c.x - dt * uu, c.y - dt * C.y), fv = vec2(c.x + dt * uu, c.y + dt * C.y);\n"
    "  float vn = adv_vp(bv, fv, C.y, 1, wall_y(bv.y), wall_y(fv.y));\n"
    "  force = u_grav.y;\n"
    "  vec4 s0 = St(c), s1 = St(c + vec2(0.0, 1.0));\n"
    "  force += u_buoy.x * (0.5 * (s0.w + s1.w)) - u_buoy.y * (0.5 * ((s0.x + s0.y + s0.z) + (s1.x + s1.y + s1.z)));\n"
    "#ifdef DG_VORT\n"
    "  force += 0.5 * (f00.y + f01.y);\n"
    "#endif\n"
    "  vn = vn * u_kv + dt * force;\n"
    ,
    /* fuel at the centre */
    "  vec2 bf = vec2(c.x - dt * uc, c.y - dt * vc), ff = vec2(c.x + dt * uc, c.y + dt * vc);\n"
    "  float fa = adv_vp(bf, ff, C.w, 3, 1.0, 1.0);\n"
    "  float burned = (u_burnprev.x > 0.0 && s0.w > u_burnprev.y) ? min(C.w, u_burnprev.x) : 0.0;\n"
    "  float fn = max(fa - burned, 0.0) * u_kf;\n"
    ,
    /* splats */
    "  vec2 pu = c + vec2(1.0, 0.5), pv = c + vec2(0.5, 1.0), pc = c + 0.5;\n"
    "  SPLAT_LOOP(k) {\n"
    "    if (u_sp_val[k].x != 0.0) un += u_sp_val[k].x * gauss(k, pu);\n"
    "    if (u_sp_val[k].y != 0.0) vn += u_sp_val[k].y * gauss(k, pv);\n"
    "    if (u_sp_pos[k].w != 0.0) fn += u_sp_pos[k].w * gauss(k, pc);\n"
    "  }\n"
    ,
    /* walls and solids */
    "  float sv;\n"
    "  bool right = c.x > u_size.x - 1.5, top = c.y > u_size.y - 1.5;\n"
    "  if (right && u_edges.z < 0.5) un = 0.0;\n"
    "  else if (face_solid(c, c + vec2(1.0, 0.0), !right, 0, sv) > 0.5) un = sv;\n"
    "  if (top && u_edges.w < 0.5) vn = 0.0;\n"
    "  else if (face_solid(c, c + vec2(0.0, 1.0), !top, 1, sv) > 0.5) vn = sv;\n"
    "  if (solid_at(c) > 0.5) fn = 0.0;\n"
    "  float q = (u_cold > 0.5 || kind_at(c) > 0.5) ? 0.0 : C.z;\n"
    "  store(vec4(un, vn, q, fn));\n"
    "#endif\n"
    "}\n"
    "#endif\n"

    ,
    /* ---- gradient subtraction ---------------------------------------------- */
    "#ifdef DG_PASS_GRADIENT\n"
    "void main() {\n"
    "  vec2 c = frag_cell();\n"
    "  vec4 C = VPt(c), R = VPt(c + vec2(1.0, 0.0)), T = VPt(c + vec2(0.0, 1.0));\n"
    "  float k = kind_at(c), kr = kind_at(c + vec2(1.0, 0.0)), kt = kind_at(c + vec2(0.0, 1.0));\n"
    "  float u = C.x, v = C.y;\n"
    "  if (k != 1.0 && kr != 1.0 && (k == 0.0 || kr == 0.0)) u -= R.z - C.z;\n"
    "  if (k != 1.0 && kt != 1.0 && (k == 0.0 || kt == 0.0)) v -= T.z - C.z;\n"
    "  store(vec4(u, v, C.z, C.w));\n"
    "}\n"
    "#endif\n"

    ,
    /* ---- scalars: dye and temperature, splats, combustion -------------------- */
    "#if defined(DG_PASS_SCALARS) || defined(DG_PASS_PREDICT_S)\n"
    "uniform float u_kd, u_kt;\n"
    "uniform vec4 u_burn;\n" /* amount (rate * dt), ignition, heat, 0 */
    "uniform vec3 u_smoke;\n" /* burn_smoke * smoke colour */
    "void main() {\n"
    "  vec2 c = frag_cell();\n"
    "  float dt = u_dt;\n"
    "  float uc = u_at_centre(c), vc = v_at_centre(c);\n"
    "  vec2 bk = vec2(c.x - dt * uc, c.y - dt * vc);\n"
    "#ifdef DG_PASS_PREDICT_S\n"
    "  store(Sb(bk));\n"
    "#else\n"
    "  if (solid_at(c) > 0.5) { store(vec4(0.0)); return; }\n"
    "#ifdef DG_MC\n"
    "  vec4 a, b, cc, d; vec2 f;\n"
    "  Sc(bk, a, b, cc, d, f);\n"
    "  vec4 sl = mix(mix(a, b, f.x), mix(cc, d, f.x), f.y);\n"
    "  vec4 back = Hb(vec2(c.x + dt * uc, c.y + dt * vc));\n"
    "  vec4 s = clamp(sl + 0.5 * (St(c) - back), min(min(a, b), min(cc, d)), max(max(a, b), max(cc, d)));\n"
    "#else\n"
    "  vec4 s = Sb(bk);\n"
    "#endif\n"
    "  s *= vec4(u_kd, u_kd, u_kd, u_kt);\n"
    "  vec2 pc = c + 0.5;\n"
    "  SPLAT_LOOP(k) {\n"
    "    s += u_sp_val[k] * gauss(k, pc);\n"
    "  }\n"
    "  if (u_burn.x > 0.0) {\n"
    "    float burn = s.w > u_burn.y ? min(VPt(c).w, u_burn.x) : 0.0;\n"
    "    s.w += u_burn.z * burn;\n"
    "    s.xyz += u_smoke * burn;\n"
    "  }\n"
    "  store(s);\n"
    "#endif\n"
    "}\n"
    "#endif\n"

    ,
    /* ---- colours for rendering (same formulas as fluid2d_color.c) ----------------- */
    "#ifdef DG_PASS_COLOR\n"
    "uniform int u_view;\n"
    "uniform vec4 u_rp;\n"  /* density_scale, fire_intensity, fire_temperature, shade */
    "uniform vec2 u_rs;\n"  /* velocity_scale, pressure_scale */
    "uniform float u_fire;\n"
    "vec3 seg(float x, float x0, float x1, vec3 c0, vec3 c1) { return c0 + (x - x0) / (x1 - x0) * (c1 - c0); }\n"
    "vec3 fire_color(float t, float tw) {\n"
    "  if (!(t > 0.0)) return vec3(0.0);\n"
    "  float x = t / tw;\n"
    "  if (x >= 1.0) return vec3(1.0);\n"
    "  if (x <= 0.15) return seg(x, 0.0, 0.15, vec3(0.0), vec3(0.50, 0.02, 0.00));\n"
    "  if (x <= 0.35) return seg(x, 0.15, 0.35, vec3(0.50, 0.02, 0.00), vec3(0.95, 0.25, 0.02));\n"
    "  if (x <= 0.60) return seg(x, 0.35, 0.60, vec3(0.95, 0.25, 0.02), vec3(1.00, 0.60, 0.10));\n"
    "  if (x <= 0.85) return seg(x, 0.60, 0.85, vec3(1.00, 0.60, 0.10), vec3(1.00, 0.90, 0.50));\n"
    "  return seg(x, 0.85, 1.0, vec3(1.00, 0.90, 0.50), vec3(1.0));\n"
    "}\n"
    "float dmax(vec4 s) { return max(max(max(s.x, s.y), s.z), 0.0); }\n"
    "void main() {\n"
    "  vec2 c = floor(gl_FragCoord.xy);\n"
    "  vec4 o = vec4(0.0, 0.0, 0.0, 1.0);\n"
    "  if (u_view == 0) {\n"
    "    vec4 s = St(c);\n"
    "    float m = dmax(s);\n"
    "    float a = 1.0 - exp(-u_rp.x * m);\n"
    "    float inv = m > 1e-6 ? a / m : 0.0;\n"
    "    float sh = 1.0;\n"
    "    if (u_rp.w > 0.5) {\n"
    "      float above = dmax(St(c + vec2(0.0, 1.0))), below = dmax(St(c + vec2(0.0, -1.0)));\n"
    "      sh = clamp(1.0 - 0.5 * u_rp.x * (above - below), 0.35, 1.0);\n"
    "    }\n"
    "    o.rgb = vec3(sat(s.x), sat(s.y), sat(s.z)) * inv * sh;\n"
    "    if (u_fire > 0.5) o.rgb += u_rp.y * fire_color(s.w, u_rp.z);\n"
    "    o.a = a;\n"
    "  } else if (u_view == 1) {\n"
    "    o.rgb = vec3(0.5 + 0.5 * u_at_centre(c) / u_rs.x, 0.5 + 0.5 * v_at_centre(c) / u_rs.x, 0.5);\n"
    "  } else if (u_view == 2) {\n"
    "    float q = VPt(c).z / u_rs.y;\n"
    "    o.rgb = vec3(q, 0.0, -q);\n"
    "  } else if (u_view == 3) {\n"
    "    o.rgb = fire_color(St(c).w, u_rp.z);\n"
    "  } else {\n"
    "    o.rgb = vec3(solid_at(c));\n"
    "  }\n"
    "  gl_FragColor = clamp(o, 0.0, 1.0);\n"
    "}\n"
    "#endif\n"

    ,
    /* ---- copy the static obstacles (start of a mesh injection) --------------- */
    "#ifdef DG_PASS_COPY_OBS\n"
    "uniform sampler2D u_src;\n"
    "void main() { gl_FragColor = texture2D(u_src, (floor(gl_FragCoord.xy) + 0.5) * u_inv); }\n"
    "#endif\n"

    ,
    /* ---- multigrid (float storage only) ------------------------------------------
     * Level 0 is VP (q in .z, the right-hand side is the divergence of the
     * velocity); coarser levels hold (e, rhs, kind, 0). */
    "#if defined(DG_PASS_MG_SMOOTH) || defined(DG_PASS_MG_RESTRICT) || defined(DG_PASS_MG_PROLONG)\n"
    "uniform float u_level0;\n"   /* this pass's level is level 0 (VP) */
    "uniform sampler2D u_lev;\n"  /* level texture (when not level 0)  */
    "uniform vec2 u_csize, u_cinv;\n" /* the coarse level of a restriction / prolongation */
    "uniform sampler2D u_coarse;\n"
    "vec4 Lt(vec2 c) { return texture2D(u_lev, (c + 0.5) * u_inv); }\n"
    "bool inside(vec2 c) { return c.x >= 0.0 && c.y >= 0.0 && c.x < u_size.x - 0.5 && c.y < u_size.y - 0.5; }\n"
    ,
    /* e, rhs, kind of cell c of this level (out of range: kind 1 = wall) */
    "vec3 cell(vec2 c) {\n"
    "  if (!inside(c)) return vec3(0.0, 0.0, 1.0);\n"
    "  if (u_level0 > 0.5) {\n"
    "    vec4 C = VPt(c);\n"
    "    float div = (C.x - (c.x > 0.5 ? Uf(c + vec2(-1.0, 0.0)) : 0.0)) + (C.y - (c.y > 0.5 ? Vf(c + vec2(0.0, -1.0)) : 0.0));\n"
    "    return vec3(C.z, div, kind_at(c));\n"
    "  }\n"
    "  return Lt(c).xyz;\n"
    "}\n"
    ,
    /* Gauss-Seidel update of cell c from its neighbours' values e_l, e_r, e_b, e_t */
    "float gs(vec3 cc, vec3 l, vec3 r, vec3 b, vec3 t, float el, float er, float eb, float et) {\n"
    "  if (cc.z != 0.0) return 0.0;\n"
    "  float sum = 0.0, cnt = 0.0;\n"
    "  if (l.z != 1.0) { sum += el; cnt += 1.0; }\n"
    "  if (r.z != 1.0) { sum += er; cnt += 1.0; }\n"
    "  if (b.z != 1.0) { sum += eb; cnt += 1.0; }\n"
    "  if (t.z != 1.0) { sum += et; cnt += 1.0; }\n"
    "  return cnt > 0.0 ? (sum - cc.y) * (1.0 / cnt) : 0.0;\n"
    "}\n"
    "float gs_old(vec2 c) {\n"
    "  vec3 cc = cell(c), l = cell(c + vec2(-1.0, 0.0)), r = cell(c + vec2(1.0, 0.0));\n"
    "  vec3 b = cell(c + vec2(0.0, -1.0)), t = cell(c + vec2(0.0, 1.0));\n"
    "  return gs(cc, l, r, b, t, l.x, r.x, b.x, t.x);\n"
    "}\n"
    "float resid(vec2 c) {\n"
    "  vec3 cc = cell(c);\n"
    "  if (cc.z != 0.0) return 0.0;\n"
    "  vec3 n[4];\n"
    "  n[0] = cell(c + vec2(-1.0, 0.0)); n[1] = cell(c + vec2(1.0, 0.0));\n"
    "  n[2] = cell(c + vec2(0.0, -1.0)); n[3] = cell(c + vec2(0.0, 1.0));\n"
    "  float sum = 0.0, cnt = 0.0;\n"
    "  for (int k = 0; k < 4; ++k) if (n[k].z != 1.0) { sum += n[k].x; cnt += 1.0; }\n"
    "  return cc.y - (sum - cnt * cc.x);\n"
    "}\n"
    "void out_level(vec2 c, float e) {\n"
    "  if (u_level0 > 0.5) { vec4 C = VPt(c); store(vec4(C.x, C.y, e, C.w)); }\n"
    "  else { vec4 L = Lt(c); gl_FragColor = vec4(e, L.yzw); }\n"
    "}\n"
    "#endif\n"
    "#ifdef DG_PASS_MG_SMOOTH\n"
    ,
    /* One red-black sweep in one pass: red cells ((i + j) even) update from
     * their black neighbours; black cells first redo the red neighbours'
     * updates, then their own. */
    "void main() {\n"
    "  vec2 c = frag_cell();\n"
    "  bool red = mod(c.x + c.y, 2.0) < 0.5;\n"
    "  if (red) { out_level(c, gs_old(c)); return; }\n"
    "  vec3 cc = cell(c), l = cell(c + vec2(-1.0, 0.0)), r = cell(c + vec2(1.0, 0.0));\n"
    "  vec3 b = cell(c + vec2(0.0, -1.0)), t = cell(c + vec2(0.0, 1.0));\n"
    "  float el = l.z == 0.0 ? gs_old(c + vec2(-1.0, 0.0)) : l.x;\n"
    "  float er = r.z == 0.0 ? gs_old(c + vec2(1.0, 0.0)) : r.x;\n"
    "  float eb = b.z == 0.0 ? gs_old(c + vec2(0.0, -1.0)) : b.x;\n"
    "  float et = t.z == 0.0 ? gs_old(c + vec2(0.0, 1.0)) : t.x;\n"
    "  out_level(c, gs(cc, l, r, b, t, el, er, eb, et));\n"
    "}\n"
    "#endif\n"
    "#ifdef DG_PASS_MG_RESTRICT\n"
    ,
    /* Drawn over the coarse level: rhs = sum of the children's residuals,
     * kind from the children (any open-edge child: open; any fluid: fluid). */
    "void main() {\n"
    "  vec2 C = floor(gl_FragCoord.xy);\n"
    "  float sum = 0.0; bool dir = false, fluid = false;\n"
    "  for (int b = 0; b < 2; ++b) for (int a = 0; a < 2; ++a) {\n"
    "    vec2 f = 2.0 * C + vec2(float(a), float(b));\n"
    "    if (!inside(f)) continue;\n"
    "    float k = cell(f).z;\n"
    "    dir = dir || k == 2.0;\n"
    "    fluid = fluid || k == 0.0;\n"
    "    sum += resid(f);\n"
    "  }\n"
    "  float kind = dir ? 2.0 : (fluid ? 0.0 : 1.0);\n"
    "  gl_FragColor = vec4(0.0, kind == 0.0 ? sum : 0.0, kind, 0.0);\n"
    "}\n"
    "#endif\n"
    "#ifdef DG_PASS_MG_PROLONG\n"
    ,
    /* e += bilinear interpolation of the coarse correction (cell centred) */
    "vec4 Ct(vec2 c) { return texture2D(u_coarse, (c + 0.5) * u_cinv); }\n"
    "void main() {\n"
    "  vec2 c = frag_cell();\n"
    "  vec3 cc = cell(c);\n"
    "  float e = cc.x;\n"
    "  if (cc.z == 0.0) {\n"
    "    vec2 p = clamp(0.5 * c - 0.25, vec2(0.0), u_csize - 1.0);\n"
    "    vec2 i0 = floor(p), f = p - i0;\n"
    "    vec2 i1 = min(i0 + 1.0, u_csize - 1.0);\n"
    "    float a0 = Ct(i0).x, a1 = Ct(vec2(i1.x, i0.y)).x, b0 = Ct(vec2(i0.x, i1.y)).x, b1 = Ct(i1).x;\n"
    "    float r0 = a0 + f.x * (a1 - a0), r1 = b0 + f.x * (b1 - b0);\n"
    "    e += r0 + f.y * (r1 - r0);\n"
    "  }\n"
    "  out_level(c, e);\n"
    "}\n"
    "#endif\n",
    NULL};

/* ---- pressure: F Jacobi sweeps in one pass ----------------------------------
 * A full-screen pass costs about as much as its arithmetic on llvmpipe (and
 * a pass per sweep is most of a step), so one fragment runs F sweeps: its
 * cell after F sweeps depends on the cells within Manhattan distance F,
 * fetched once; sweep s updates the cells within distance F - s in
 * registers. The arithmetic per cell is the single sweep's, in the same
 * order, so F fused sweeps give the same numbers as F passes (on float
 * storage; on half storage the intermediate sweeps keep full precision).
 * The divergence is recomputed from the velocities fetched anyway, so it
 * needs no texture and no pass. Walls and solids are ghosts holding the
 * updated cell's own value; non-fluid cells hold 0. */

typedef struct gen {
    char *s;
    size_t n, cap;
    bool failed;
} gen;

static void put(gen *g, const char *fmt, ...) {
    if (g->failed) return;
    for (;;) {
        va_list ap;
        va_start(ap, fmt);
        int k = vsnprintf(g->s ? g->s + g->n : NULL, g->s ? g->cap - g->n : 0, fmt, ap);
        va_end(ap);
        if (k < 0) {
            g->failed = true;
            return;
        }
        if (g->s && g->n + (size_t)k < g->cap) {
            g->n += (size_t)k;
            return;
        }
        size_t cap = g->cap ? g->cap * 2 : 4096;
        while (cap < g->n + (size_t)k + 1) cap *= 2;
        char *t = realloc(g->s, cap);
        if (!t) {
            g->failed = true;
            return;
        }
        g->s = t;
        g->cap = cap;
    }
}

static int iabs_(int x) { return x < 0 ? -x : x; }

/* 0.5 - k as a GLSL literal, from integers only (a printf %f would follow
 * the application's locale, and a decimal comma breaks the shader). */
static void half_minus(int k, char out[16]) {
    if (k <= 0) snprintf(out, 16, "%d.5", -k);
    else snprintf(out, 16, "-%d.5", k - 1);
}

/* Names of offset (x, y): o = x + 8 (offsets stay within +-DGI_F2_MAX_FUSED). */
#define OX(x) ((x) + 8)

char *dgi_f2_jacobi_source(int fused) {
    if (fused < 1 || fused > DGI_F2_MAX_FUSED) return NULL;
    const int F = fused;
    gen g = {0};
    put(&g, "#ifdef DG_PASS_JACOBI\nvoid main() {\n  vec2 c = frag_cell();\n");
    /* texels and kinds of the diamond of radius F */
    for (int y = -F; y <= F; ++y)
        for (int x = -F; x <= F; ++x) {
            if (iabs_(x) + iabs_(y) > F) continue;
            put(&g, "  vec4 T%d_%d = VPt(c + vec2(%d.0, %d.0));\n", OX(x), OX(y), x, y);
            /* kind (0 fluid, 1 ghost, 2 open) where the cell is updated, else only whether it is a ghost */
            put(&g, "  float k%d_%d = %s(c + vec2(%d.0, %d.0));\n", OX(x), OX(y),
                iabs_(x) + iabs_(y) < F ? "kind_at" : "ghost_at", x, y);
            put(&g, "  float q0_%d_%d = T%d_%d.z;\n", OX(x), OX(y), OX(x), OX(y));
        }
    /* divergence of the cells that are updated (distance <= F - 1) */
    for (int y = -(F - 1); y <= F - 1; ++y)
        for (int x = -(F - 1); x <= F - 1; ++x) {
            if (iabs_(x) + iabs_(y) > F - 1) continue;
            /* the left / bottom face of the grid's first column / row is a
             * closed wall: cell c + x is past it when c.x > 0.5 - x */
            char bx[16], by[16];
            half_minus(x, bx);
            half_minus(y, by);
            put(&g,
                "  float d%d_%d = (T%d_%d.x - (c.x > %s ? T%d_%d.x : 0.0)) + "
                "(T%d_%d.y - (c.y > %s ? T%d_%d.y : 0.0));\n",
                OX(x), OX(y), OX(x), OX(y), bx, OX(x - 1), OX(y), OX(x), OX(y), by, OX(x), OX(y - 1));
        }
    for (int s = 1; s <= F; ++s) {
        int r = F - s;
        for (int y = -r; y <= r; ++y)
            for (int x = -r; x <= r; ++x) {
                if (iabs_(x) + iabs_(y) > r) continue;
                const int nx[4] = {x - 1, x + 1, x, x}, ny[4] = {y, y, y - 1, y + 1};
                char nb[4][96];
                for (int k = 0; k < 4; ++k)
                    snprintf(nb[k], sizeof nb[k], "(k%d_%d == 1.0 ? q%d_%d_%d : q%d_%d_%d)", OX(nx[k]), OX(ny[k]),
                             s - 1, OX(x), OX(y), s - 1, OX(nx[k]), OX(ny[k]));
                put(&g, "  float q%d_%d_%d = k%d_%d == 0.0 ? ((%s + %s) + (%s + %s) - d%d_%d) * 0.25 : 0.0;\n", s,
                    OX(x), OX(y), OX(x), OX(y), nb[0], nb[1], nb[2], nb[3], OX(x), OX(y));
            }
    }
    put(&g, "  store(vec4(T8_8.x, T8_8.y, q%d_8_8, T8_8.w));\n}\n#endif\n", F);
    if (g.failed) {
        free(g.s);
        return NULL;
    }
    return g.s;
}
