// GLSL of the fluid2d GPU engine. One fragment source holds every pass;
// the engine selects a pass and the storage variant with #defines:
//   DG_PASS_*   which pass (VEL, JACOBI, GRADIENT, SCALARS, PREDICT_VEL,
//               PREDICT_S, COLOR, COPY_OBS, MG_SMOOTH, MG_RESTRICT,
//               MG_PROLONG)
//   DG_FIXED    fields stored as 16-bit fixed point, two values per RGBA8
//               texel: a logical RGBA field is two textures (xy, zw), and
//               DG_OUT_HALF 0/1 says which half this draw writes
//   DG_HALF     fields stored as half floats (store() saturates at 65504)
//   DG_HWLIN    bilinear samples by the texture unit (float storage with
//               linear filtering); otherwise four fetches and mix()
//   DG_OBST     obstacles present (the obstacle texture is read)
//   DG_MC       MacCormack advection
//   DG_VORT     vorticity confinement
//   DG_INFLOW   inflow edges (params.inflow): the closed edges' faces move
//               at u_in_face, back-traces beyond an open or inflow edge
//               read its ghost (u_in_mask, u_in_dye, u_in_temp); without
//               it the IN_* faces are the literal 0.0 of a closed wall
//   DG_BANDS    the field textures hold the grid in bands side by side
//               (fluid2d_gpu.c says why): field_tc() maps a cell to its
//               texel, frag_cell() a fragment of a field target to its cell
// The formulas follow the CPU engine (fluid2d_cpu.c) term by term; the
// comments there explain them. Without bands cell (i, j) is texel (i, j)
// and a fragment's cell is floor(gl_FragCoord.xy).
// Samplers default to lowp in fragment shaders, and Mesa returns lowp
// texture results at half precision: the fields need the full float.
#ifdef GL_FRAGMENT_PRECISION_HIGH
precision highp sampler2D;
#endif
uniform vec2 u_size;  // grid (or level) size
uniform vec2 u_inv;  // 1 / u_size
uniform vec4 u_edges;  // left closed, bottom closed, right open, top open (1 = yes)
uniform vec4 u_open;  // open left, right, bottom, top
#ifdef DG_INFLOW
uniform vec4 u_in_face;  // face velocity of the closed left, bottom, right, top edge (an inflow's, else 0)
uniform vec4 u_in_mask;  // ghosts feed back-traces: left, right, bottom, top (open or inflow)
uniform vec4 u_in_dye;  // ghost dye (each of R, G, B): left, right, bottom, top
uniform vec4 u_in_temp;  // ghost temperature: left, right, bottom, top
#define IN_L u_in_face.x
#define IN_B u_in_face.y
#define IN_R u_in_face.z
#define IN_T u_in_face.w
#define IN2_L (u_in_face.x + u_in_face.x)
#define IN2_B (u_in_face.y + u_in_face.y)
#else
#define IN_L 0.0
#define IN_B 0.0
#define IN_R 0.0
#define IN_T 0.0
#define IN2_L 0.0
#define IN2_B 0.0
#endif
float sat(float x) { return clamp(x, 0.0, 1.0); }
// Texel (i, j), clamped to the grid: a texel-centre sample through a
// NEAREST filter, clamped by CLAMP_TO_EDGE (on llvmpipe a third
// cheaper than texelFetch); texelFetch where the pass filters the
// fields linearly (DG_LINEAR_PASS on ES 3: a linear sample at a centre
// is exact only where the coordinate arithmetic is).
#ifdef DG_BANDS
// Band b = floor(j / bh) holds rows b bh .. (b + 1) bh - 1 at columns
// b w ..: cell (i, j) is texel (i + b w, j - b bh). Cells are clamped
// to the grid first (the texture's edge clamp would read a neighbour
// band); +0.5 keeps the floor off the band boundaries' rounding.
uniform vec4 u_band;  // w, bh, 1 / bh, 0
uniform vec2 u_tinv;  // 1 / the field texture's size
uniform float u_oband;  // 1 / w when this pass writes a field, 0 when it writes a plain target
vec2 field_tc(vec2 c) {
  c = clamp(c, vec2(0.0), u_size - 1.0);
  float b = floor((c.y + 0.5) * u_band.z);
  return (c + vec2(b * u_band.x + 0.5, 0.5 - b * u_band.y)) * u_tinv;
}
vec2 frag_cell() {
  vec2 f = floor(gl_FragCoord.xy);
  float b = floor((f.x + 0.5) * u_oband);
  return f + vec2(-b * u_band.x, b * u_band.y);
}
#define FETCH(t, c) texture2D(t, ((c) + 0.5) * u_inv)
#define FFETCH(t, c) texture2D(t, field_tc(c))
#else
#define frag_cell() floor(gl_FragCoord.xy)
#if defined(DG_GLSL3) && defined(DG_LINEAR_PASS)
#define FETCH(t, c) texelFetch(t, ivec2(clamp(c, vec2(0.0), u_size - 1.0)), 0)
#else
#define FETCH(t, c) texture2D(t, ((c) + 0.5) * u_inv)
#endif
#define FFETCH(t, c) FETCH(t, c)
#endif
#ifdef DG_FIXED
// value = lo + span * k / 65534, k in 0..65534 in two bytes (hi, lo)
vec2 dec2(vec4 t, vec2 lo, vec2 span) {
  vec4 b = floor(t * 255.0 + 0.5);
  return lo + span * ((b.xz * 256.0 + b.yw) / 65534.0);
}
vec4 enc2(vec2 v, vec2 lo, vec2 span) {
  vec2 k = floor(clamp((v - lo) / span, 0.0, 1.0) * 65534.0 + 0.5);
  vec2 hi = floor(k / 256.0);
  return vec4(hi.x, k.x - hi.x * 256.0, hi.y, k.y - hi.y * 256.0) / 255.0;
}
uniform vec4 u_vp_lo, u_vp_span, u_s_lo, u_s_span, u_out_lo, u_out_span;
uniform vec2 u_obs_lo, u_obs_span;
uniform sampler2D u_vp0, u_vp1, u_s0, u_s1, u_h0, u_h1, u_obs;
vec4 VPt(vec2 c) {
  return vec4(dec2(FFETCH(u_vp0, c), u_vp_lo.xy, u_vp_span.xy), dec2(FFETCH(u_vp1, c), u_vp_lo.zw, u_vp_span.zw)); }
vec4 St(vec2 c) {
  return vec4(dec2(FFETCH(u_s0, c), u_s_lo.xy, u_s_span.xy), dec2(FFETCH(u_s1, c), u_s_lo.zw, u_s_span.zw)); }
#ifdef DG_HAT_S
vec4 Ht(vec2 c) {
  return vec4(dec2(FFETCH(u_h0, c), u_s_lo.xy, u_s_span.xy), dec2(FFETCH(u_h1, c), u_s_lo.zw, u_s_span.zw)); }
#else
vec4 Ht(vec2 c) {
  return vec4(dec2(FFETCH(u_h0, c), u_vp_lo.xy, u_vp_span.xy), dec2(FFETCH(u_h1, c), u_vp_lo.zw, u_vp_span.zw)); }
#endif
// obstacle: code 0 = fluid, else velocity = lo + span * (code - 1) / 65534
vec3 Ot(vec2 c) { vec4 b = floor(FETCH(u_obs, c) * 255.0 + 0.5);
  vec2 k = b.xz * 256.0 + b.yw;
  return k.x > 0.5 ? vec3(u_obs_lo + u_obs_span * ((k - 1.0) / 65534.0), 1.0) : vec3(0.0); }
void store(vec4 v) {
#if DG_OUT_HALF == 0
  gl_FragColor = enc2(v.xy, u_out_lo.xy, u_out_span.xy);
#else
  gl_FragColor = enc2(v.zw, u_out_lo.zw, u_out_span.zw);
#endif
}
#else
uniform sampler2D u_vp0, u_s0, u_h0, u_obs;
vec4 VPt(vec2 c) { return FFETCH(u_vp0, c); }
vec4 St(vec2 c) { return FFETCH(u_s0, c); }
vec4 Ht(vec2 c) { return FFETCH(u_h0, c); }
vec3 Ot(vec2 c) { return FETCH(u_obs, c).xyz; }
#ifdef DG_HALF
// half floats hold at most 65504 (beyond: Inf, then NaN in the next pass);
// the output saturates there, as fixed8 saturates at its range
void store(vec4 v) { gl_FragColor = clamp(v, -65504.0, 65504.0); }
#else
void store(vec4 v) { gl_FragColor = v; }
#endif
#endif
// Bilinear samples at index-space p (sample (i, j) at (i, j)), clamped.
#ifdef DG_HWLIN
vec4 VPb(vec2 p) { return texture2D(u_vp0, (clamp(p, vec2(0.0), u_size - 1.0) + 0.5) * u_inv); }
vec4 Sb(vec2 p) { return texture2D(u_s0, (clamp(p, vec2(0.0), u_size - 1.0) + 0.5) * u_inv); }
vec4 Hb(vec2 p) { return texture2D(u_h0, (clamp(p, vec2(0.0), u_size - 1.0) + 0.5) * u_inv); }
#else
// (one line each: GLSL ES 1.00 has no line continuation)
#define DG_BILINEAR(NAME, FETCH) vec4 NAME(vec2 p) { p = clamp(p, vec2(0.0), u_size - 1.0); vec2 i0 = min(floor(p), u_size - 2.0); vec2 f = p - i0; vec4 a = FETCH(i0), b = FETCH(i0 + vec2(1.0, 0.0)), c = FETCH(i0 + vec2(0.0, 1.0)), d = FETCH(i0 + vec2(1.0)); return mix(mix(a, b, f.x), mix(c, d, f.x), f.y); }
DG_BILINEAR(VPb, VPt)
DG_BILINEAR(Sb, St)
DG_BILINEAR(Hb, Ht)
#endif
// The four samples around p and the bilinear weights (MacCormack clamp).
#define DG_CORNERS(NAME, FETCH) void NAME(vec2 p, out vec4 a, out vec4 b, out vec4 c, out vec4 d, out vec2 f) { p = clamp(p, vec2(0.0), u_size - 1.0); vec2 i0 = min(floor(p), u_size - 2.0); f = p - i0; a = FETCH(i0); b = FETCH(i0 + vec2(1.0, 0.0)); c = FETCH(i0 + vec2(0.0, 1.0)); d = FETCH(i0 + vec2(1.0)); }
DG_CORNERS(VPc, VPt)
DG_CORNERS(Sc, St)
// Cell kinds: 0 fluid, 1 solid (or outside: wall), 2 open-edge cell.
float solid_at(vec2 c) {
#ifdef DG_OBST
  return Ot(c).z;
#else
  return 0.0;
#endif
}
// a wall (outside) or a solid: a ghost in the pressure solve
float ghost_at(vec2 c) {
  return (c.x < 0.0 || c.y < 0.0 || c.x > u_size.x - 0.5 || c.y > u_size.y - 0.5 || solid_at(c) > 0.5) ? 1.0 : 0.0;
}
float kind_at(vec2 c) {
  if (c.x < 0.0 || c.y < 0.0 || c.x > u_size.x - 0.5 || c.y > u_size.y - 0.5) return 1.0;
  if (solid_at(c) > 0.5) return 1.0;
  if ((u_open.x > 0.5 && c.x < 0.5) || (u_open.y > 0.5 && c.x > u_size.x - 1.5) ||
      (u_open.z > 0.5 && c.y < 0.5) || (u_open.w > 0.5 && c.y > u_size.y - 1.5)) return 2.0;
  return 0.0;
}
// Staggered velocity where it is not stored (closed left/bottom wall faces
// are zero, or an inflow's speed).
float Uf(vec2 c) { return VPt(c).x; }
float Vf(vec2 c) { return VPt(c).y; }
// From texel values (named by offset: m1 = -1), so that a pass that
// fetched a neighbourhood once computes them all from registers: the
// compiler cannot merge fetches at c + a + b and c + (a + b).
float v_uface(vec2 c, vec4 p00, vec4 p10, vec4 p0m1, vec4 p1m1) {
  float top = p00.y + p10.y;
  float below = c.y > 0.5 ? p0m1.y + p1m1.y : (u_edges.y > 0.5 ? IN2_B : top);
  return 0.25 * (below + top);
}
float u_vface(vec2 c, vec4 p00, vec4 p01, vec4 pm10, vec4 pm11) {
  float right = p00.x + p01.x;
  float left = c.x > 0.5 ? pm10.x + pm11.x : (u_edges.x > 0.5 ? IN2_L : right);
  return 0.25 * (left + right);
}
float u_centre(vec2 c, vec4 p00, vec4 pm10) { return 0.5 * ((c.x > 0.5 ? pm10.x : (u_edges.x > 0.5 ? IN_L : p00.x)) + p00.x); }
float v_centre(vec2 c, vec4 p00, vec4 p0m1) { return 0.5 * ((c.y > 0.5 ? p0m1.y : (u_edges.y > 0.5 ? IN_B : p00.y)) + p00.y); }
float v_at_uface(vec2 c) {
  return v_uface(c, VPt(c), VPt(c + vec2(1.0, 0.0)), VPt(c + vec2(0.0, -1.0)), VPt(c + vec2(1.0, -1.0))); }
float u_at_vface(vec2 c) {
  return u_vface(c, VPt(c), VPt(c + vec2(0.0, 1.0)), VPt(c + vec2(-1.0, 0.0)), VPt(c + vec2(-1.0, 1.0))); }
float u_at_centre(vec2 c) { return u_centre(c, VPt(c), VPt(c + vec2(-1.0, 0.0))); }
float v_at_centre(vec2 c) { return v_centre(c, VPt(c), VPt(c + vec2(0.0, -1.0))); }
float wall_x(float x) { return u_edges.x > 0.5 ? clamp(1.0 + x, 0.0, 1.0) : 1.0; }
float wall_y(float y) { return u_edges.y > 0.5 ? clamp(1.0 + y, 0.0, 1.0) : 1.0; }
#ifdef DG_INFLOW
// a sample s between a closed edge's face moving at g and sample 0 (fac < 1)
float toward(float s, float fac, float g) { return g + fac * (s - g); }
// back-traces beyond an open or inflow edge read its ghost one cell
// outside, bilinearly (the CPU engine's ghost_mix)
vec4 ghost_mix(vec4 s, vec2 bk) {
  vec2 lo = clamp(1.0 + bk, 0.0, 1.0), hi = clamp(u_size - bk, 0.0, 1.0);
  vec4 g;
  g = vec4(vec3(u_in_dye.x), u_in_temp.x); if (u_in_mask.x > 0.5) s = g + lo.x * (s - g);
  g = vec4(vec3(u_in_dye.y), u_in_temp.y); if (u_in_mask.y > 0.5) s = g + hi.x * (s - g);
  g = vec4(vec3(u_in_dye.z), u_in_temp.z); if (u_in_mask.z > 0.5) s = g + lo.y * (s - g);
  g = vec4(vec3(u_in_dye.w), u_in_temp.w); if (u_in_mask.w > 0.5) s = g + hi.y * (s - g);
  return s;
}
#endif
uniform int u_nsplat;
uniform vec4 u_sp_pos[DG_MAX_SPLATS];  // x, y, 1/r^2, fuel
uniform vec4 u_sp_val[DG_MAX_SPLATS];  // velocity | dye + temperature
// The splat loop: DG_NSPLAT (0, 1, 2, 4, 8 or 16, the step's splat
// count rounded up) is a compile-time bound, as GLSL ES 1.00 asks; a
// loop to the uniform count instead costs llvmpipe a quarter of a
// millisecond per pass even when it runs no iteration, and unrolling
// all 16 costs seconds of compilation.
#define SPLAT_LOOP(k) for (int k = 0; k < DG_NSPLAT; ++k) if (k < u_nsplat)
// a macro, not a function: GLSL ES 1.00 (WebGL 1, mobile) indexes uniform
// arrays in fragment shaders only with loop indices or constants
#define gauss(k, p) exp(-(((p).x - u_sp_pos[k].x) * ((p).x - u_sp_pos[k].x) + ((p).y - u_sp_pos[k].y) * ((p).y - u_sp_pos[k].y)) * u_sp_pos[k].z)
uniform float u_dt;
// ---- velocity and fuel ---------------------------------------------
#if defined(DG_PASS_VEL) || defined(DG_PASS_PREDICT_VEL)
uniform float u_kv, u_kf, u_cold, u_eps;
uniform vec2 u_grav, u_buoy;
#ifdef DG_VORT
// curl at the corner of texel a from a, its right and its upper neighbour
float wc(vec4 a, vec4 ar, vec4 au) { return (ar.y - a.y) - (au.x - a.x); }
// confinement force at a cell centre from the curls at its four corners
vec2 fcell(float bl, float br, float tl, float tr) {
  float om = 0.25 * (bl + br + tl + tr);
  float gx = 0.5 * ((abs(br) + abs(tr)) - (abs(bl) + abs(tl)));
  float gy = 0.5 * ((abs(tl) + abs(tr)) - (abs(bl) + abs(br)));
  float inv = 1.0 / (sqrt(gx * gx + gy * gy) + 1e-5);
  return vec2(u_eps * ((gy * inv) * om), -u_eps * ((gx * inv) * om));
}
#endif
// Semi-Lagrangian (or MacCormack-corrected) value of channel ch of VP at back point bk.
float adv_vp(vec2 bk, vec2 fw, float here, int ch, float fac, float facf) {
#ifdef DG_MC
  vec4 a, b, c, d; vec2 f;
  VPc(bk, a, b, c, d, f);
  vec4 sl4 = mix(mix(a, b, f.x), mix(c, d, f.x), f.y);
  vec4 mn = min(min(a, b), min(c, d)), mx = max(max(a, b), max(c, d));
  vec4 hat = Hb(fw);
#ifdef DG_INFLOW
  float g = ch == 0 ? IN_L : ch == 1 ? IN_B : 0.0;
  float sl = toward(ch == 0 ? sl4.x : ch == 1 ? sl4.y : sl4.w, fac, g);
  float back = toward(ch == 0 ? hat.x : ch == 1 ? hat.y : hat.w, facf, g);
  float lo = ch == 0 ? mn.x : ch == 1 ? mn.y : mn.w, hi = ch == 0 ? mx.x : ch == 1 ? mx.y : mx.w;
  if (fac < 1.0) { lo = min(lo, g); hi = max(hi, g); }
#else
  float sl = (ch == 0 ? sl4.x : ch == 1 ? sl4.y : sl4.w) * fac;
  float back = (ch == 0 ? hat.x : ch == 1 ? hat.y : hat.w) * facf;
  float lo = ch == 0 ? mn.x : ch == 1 ? mn.y : mn.w, hi = ch == 0 ? mx.x : ch == 1 ? mx.y : mx.w;
  if (fac < 1.0) { lo = min(lo, 0.0); hi = max(hi, 0.0); }
#endif
  return clamp(sl + 0.5 * (here - back), lo, hi);
#else
  vec4 s = VPb(bk);
#ifdef DG_INFLOW
  return toward(ch == 0 ? s.x : ch == 1 ? s.y : s.w, fac, ch == 0 ? IN_L : ch == 1 ? IN_B : 0.0);
#else
  return (ch == 0 ? s.x : ch == 1 ? s.y : s.w) * fac;
#endif
#endif
}
float face_solid(vec2 c, vec2 n, bool n_valid, int comp, out float vel) {
#ifdef DG_OBST
  vec3 oa = Ot(c), ob = n_valid ? Ot(n) : vec3(0.0);
  float va = comp == 0 ? oa.x : oa.y, vb = comp == 0 ? ob.x : ob.y;
  bool sa = oa.z > 0.5, sb = ob.z > 0.5;
  vel = (sa && sb) ? 0.5 * (va + vb) : (sa ? va : vb);
  return (sa || sb) ? 1.0 : 0.0;
#else
  vel = 0.0;
  return 0.0;
#endif
}
void main() {
  vec2 c = frag_cell();
  float dt = u_dt;
// the neighbourhood, each texel fetched once
  vec4 C = VPt(c);
  vec4 p10 = VPt(c + vec2(1.0, 0.0)), pm10 = VPt(c + vec2(-1.0, 0.0));
  vec4 p01 = VPt(c + vec2(0.0, 1.0)), p0m1 = VPt(c + vec2(0.0, -1.0));
  vec4 p1m1 = VPt(c + vec2(1.0, -1.0)), pm11 = VPt(c + vec2(-1.0, 1.0));
  float vv = v_uface(c, C, p10, p0m1, p1m1), uu = u_vface(c, C, p01, pm10, pm11);
  float uc = u_centre(c, C, pm10), vc = v_centre(c, C, p0m1);
#ifdef DG_PASS_PREDICT_VEL
// plain semi-Lagrangian u, v, fuel: the MacCormack prediction
  vec2 bu = vec2(c.x - dt * C.x, c.y - dt * vv);
  vec2 bv = vec2(c.x - dt * uu, c.y - dt * C.y);
  vec2 bf = vec2(c.x - dt * uc, c.y - dt * vc);
#ifdef DG_INFLOW
  store(vec4(toward(VPb(bu).x, wall_x(bu.x), IN_L), toward(VPb(bv).y, wall_y(bv.y), IN_B), 0.0, VPb(bf).w));
#else
  store(vec4(VPb(bu).x * wall_x(bu.x), VPb(bv).y * wall_y(bv.y), 0.0, VPb(bf).w));
#endif
#else
#ifdef DG_VORT
  vec4 pm1m1 = VPt(c + vec2(-1.0, -1.0)), p2m1 = VPt(c + vec2(2.0, -1.0)), p20 = VPt(c + vec2(2.0, 0.0));
  vec4 p11 = VPt(c + vec2(1.0, 1.0)), pm12 = VPt(c + vec2(-1.0, 2.0)), p02 = VPt(c + vec2(0.0, 2.0));
  float wm1m1 = wc(pm1m1, p0m1, pm10), w0m1 = wc(p0m1, p1m1, C), w1m1 = wc(p1m1, p2m1, p10);
  float wm10 = wc(pm10, C, pm11), w00 = wc(C, p10, p01), w10 = wc(p10, p20, p11);
  float wm11 = wc(pm11, p01, pm12), w01 = wc(p01, p11, p02);
  vec2 f00 = fcell(wm1m1, w0m1, wm10, w00), f10 = fcell(w0m1, w1m1, w00, w10), f01 = fcell(wm10, w00, wm11, w01);
#endif
// u on the right face
  vec2 bu = vec2(c.x - dt * C.x, c.y - dt * vv), fu = vec2(c.x + dt * C.x, c.y + dt * vv);
  float un = adv_vp(bu, fu, C.x, 0, wall_x(bu.x), wall_x(fu.x));
  float force = u_grav.x;
#ifdef DG_VORT
  force += 0.5 * (f00.x + f10.x);
#endif
  un = un * u_kv + dt * force;
// v on the top face
  vec2 bv = vec2(c.x - dt * uu, c.y - dt * C.y), fv = vec2(c.x + dt * uu, c.y + dt * C.y);
  float vn = adv_vp(bv, fv, C.y, 1, wall_y(bv.y), wall_y(fv.y));
  force = u_grav.y;
  vec4 s0 = St(c), s1 = St(c + vec2(0.0, 1.0));
  force += u_buoy.x * (0.5 * (s0.w + s1.w)) - u_buoy.y * (0.5 * ((s0.x + s0.y + s0.z) + (s1.x + s1.y + s1.z)));
#ifdef DG_VORT
  force += 0.5 * (f00.y + f01.y);
#endif
  vn = vn * u_kv + dt * force;
// fuel at the centre
  vec2 bf = vec2(c.x - dt * uc, c.y - dt * vc), ff = vec2(c.x + dt * uc, c.y + dt * vc);
  float fa = adv_vp(bf, ff, C.w, 3, 1.0, 1.0);
  float fn = max(fa, 0.0) * u_kf;
// splats
  vec2 pu = c + vec2(1.0, 0.5), pv = c + vec2(0.5, 1.0), pc = c + 0.5;
  SPLAT_LOOP(k) {
    if (u_sp_val[k].x != 0.0) un += u_sp_val[k].x * gauss(k, pu);
    if (u_sp_val[k].y != 0.0) vn += u_sp_val[k].y * gauss(k, pv);
    if (u_sp_pos[k].w != 0.0) fn += u_sp_pos[k].w * gauss(k, pc);
  }
// walls and solids
  float sv;
  bool right = c.x > u_size.x - 1.5, top = c.y > u_size.y - 1.5;
  if (right && u_edges.z < 0.5) un = IN_R;
  else if (face_solid(c, c + vec2(1.0, 0.0), !right, 0, sv) > 0.5) un = sv;
  if (top && u_edges.w < 0.5) vn = IN_T;
  else if (face_solid(c, c + vec2(0.0, 1.0), !top, 1, sv) > 0.5) vn = sv;
  if (solid_at(c) > 0.5) fn = 0.0;
  float q = (u_cold > 0.5 || kind_at(c) > 0.5) ? 0.0 : C.z;
  store(vec4(un, vn, q, fn));
#endif
}
#endif
// ---- gradient subtraction ----------------------------------------------
#ifdef DG_PASS_GRADIENT
void main() {
  vec2 c = frag_cell();
  vec4 C = VPt(c), R = VPt(c + vec2(1.0, 0.0)), T = VPt(c + vec2(0.0, 1.0));
  float k = kind_at(c), kr = kind_at(c + vec2(1.0, 0.0)), kt = kind_at(c + vec2(0.0, 1.0));
  float u = C.x, v = C.y;
  if (k != 1.0 && kr != 1.0 && (k == 0.0 || kr == 0.0)) u -= R.z - C.z;
  if (k != 1.0 && kt != 1.0 && (k == 0.0 || kt == 0.0)) v -= T.z - C.z;
  store(vec4(u, v, C.z, C.w));
}
#endif
// ---- scalars: dye and temperature, splats, combustion --------------------
#if defined(DG_PASS_SCALARS) || defined(DG_PASS_PREDICT_S)
uniform float u_kd, u_kt;
uniform vec4 u_burn;  // amount (rate * dt), ignition, heat, 0
uniform vec3 u_smoke;  // burn_smoke * smoke colour
void main() {
  vec2 c = frag_cell();
  float dt = u_dt;
  float uc = u_at_centre(c), vc = v_at_centre(c);
  vec2 bk = vec2(c.x - dt * uc, c.y - dt * vc);
#ifdef DG_PASS_PREDICT_S
#ifdef DG_INFLOW
  store(ghost_mix(Sb(bk), bk));
#else
  store(Sb(bk));
#endif
#else
  if (solid_at(c) > 0.5) { store(vec4(0.0)); return; }
#ifdef DG_MC
  vec4 a, b, cc, d; vec2 f;
  Sc(bk, a, b, cc, d, f);
  vec4 sl = mix(mix(a, b, f.x), mix(cc, d, f.x), f.y);
  vec4 back = Hb(vec2(c.x + dt * uc, c.y + dt * vc));
  vec4 s = clamp(sl + 0.5 * (St(c) - back), min(min(a, b), min(cc, d)), max(max(a, b), max(cc, d)));
#else
  vec4 s = Sb(bk);
#endif
  // inflow through an open edge brings ambient air: a ghost of 0 one cell
  // outside (as the CPU engine's inflow_fade)
#ifdef DG_INFLOW
  // with inflow edges: dissipated, then each ghost mixed in (the CPU order)
  s *= vec4(u_kd, u_kd, u_kd, u_kt);
  s = ghost_mix(s, bk);
#else
  vec2 lo = clamp(1.0 + bk, 0.0, 1.0), hi = clamp(u_size - bk, 0.0, 1.0);
  s *= mix(1.0, lo.x, u_open.x) * mix(1.0, hi.x, u_open.y) * mix(1.0, lo.y, u_open.z) * mix(1.0, hi.y, u_open.w);
  s *= vec4(u_kd, u_kd, u_kd, u_kt);
#endif
  vec2 pc = c + 0.5;
  SPLAT_LOOP(k) {
    s += u_sp_val[k] * gauss(k, pc);
  }
  if (u_burn.x > 0.0) {
    float burn = s.w > u_burn.y ? min(VPt(c).w, u_burn.x) : 0.0;
    s.w += u_burn.z * burn;
    s.xyz += u_smoke * burn;
  }
  store(s);
#endif
}
#endif
// ---- burn: the fuel the scalar pass burned leaves VP -------------------------
// The scalar pass took min(fuel, amount) where its advected T was above the
// ignition temperature; T there only grew (burn_heat >= 0), so the new T is
// above it exactly where the old one was, and the same amount is taken from
// the same fuel value in the same cell and step (as the CPU combustion).
#ifdef DG_PASS_BURN
uniform vec4 u_burn;  // amount (rate * dt), ignition, heat, 0
void main() {
  vec2 c = frag_cell();
  vec4 C = VPt(c);
  float burn = St(c).w > u_burn.y ? min(C.w, u_burn.x) : 0.0;
  store(vec4(C.xyz, C.w - burn));
}
#endif
// ---- colours for rendering (same formulas as fluid2d_color.c) -----------------
#ifdef DG_PASS_COLOR
uniform int u_view;
uniform vec4 u_rp;  // density_scale, fire_intensity, fire_temperature, shade
uniform vec2 u_rs;  // velocity_scale, pressure_scale
uniform vec2 u_ldir; // light direction (shade)
uniform float u_fire;
// the fire ramp (dgi_f2_fire_ramp): x * blackbody(6500 K * x) at x = k / 16
uniform vec3 u_ramp[17];
vec3 fire_emission(float t, float tw) {
  if (!(t > 0.0)) return vec3(0.0);
  float x = t / tw;
  if (x >= 1.0) return u_ramp[16] * x;
  float fk = x * 16.0, k0 = floor(fk), a = fk - k0;
  vec3 e = vec3(0.0);
  // GLSL ES 1.00 indexes uniform arrays with loop indices only
  for (int k = 0; k < 16; ++k)
    if (float(k) == k0) e = u_ramp[k] + a * (u_ramp[k + 1] - u_ramp[k]);
  return e;
}
// ACES fit (Narkowicz 2015), then the sRGB encoding (as fluid2d.c)
vec3 fire_display(vec3 v) {
  v = max(v, 0.0);
  vec3 a = clamp((v * (2.51 * v + 0.03)) / (v * (2.43 * v + 0.59) + 0.14), 0.0, 1.0);
  vec3 lo = 12.92 * a, hi = 1.055 * pow(a, vec3(1.0 / 2.4)) - 0.055;
  return vec3(a.x <= 0.0031308 ? lo.x : hi.x, a.y <= 0.0031308 ? lo.y : hi.y, a.z <= 0.0031308 ? lo.z : hi.z);
}
vec3 fire_color(float t, float tw) { return fire_display(fire_emission(t, tw)); }
float dmax(vec4 s) { return max(max(max(s.x, s.y), s.z), 0.0); }
void main() {
  vec2 c = floor(gl_FragCoord.xy);
  vec4 o = vec4(0.0, 0.0, 0.0, 1.0);
  if (u_view == 0) {
    vec4 s = St(c);
    float m = dmax(s);
    float a = 1.0 - exp(-u_rp.x * m);
    float inv = m > 1e-6 ? a / m : 0.0;
    float sh = 1.0;
    if (u_rp.w > 0.5) {
      float above = dmax(St(c + vec2(0.0, 1.0))), below = dmax(St(c + vec2(0.0, -1.0)));
      float right = dmax(St(c + vec2(1.0, 0.0))), left = dmax(St(c + vec2(-1.0, 0.0)));
      sh = clamp(1.0 - 0.5 * u_rp.x * (u_ldir.x * (right - left) + u_ldir.y * (above - below)), 0.35, 1.0);
    }
    o.rgb = vec3(sat(s.x), sat(s.y), sat(s.z)) * inv * sh;
    // emission from the middle of the smoke: the half in front absorbs
    if (u_fire > 0.5) o.rgb += fire_display(u_rp.y * exp(-0.5 * u_rp.x * m) * fire_emission(s.w, u_rp.z));
    o.a = a;
  } else if (u_view == 1) {
    o.rgb = vec3(0.5 + 0.5 * u_at_centre(c) / u_rs.x, 0.5 + 0.5 * v_at_centre(c) / u_rs.x, 0.5);
  } else if (u_view == 2) {
    float q = VPt(c).z / u_rs.y;
    o.rgb = vec3(q, 0.0, -q);
  } else if (u_view == 3) {
    o.rgb = fire_color(St(c).w, u_rp.z);
  } else {
    o.rgb = vec3(solid_at(c));
  }
  gl_FragColor = clamp(o, 0.0, 1.0);
}
#endif
// ---- copy the static obstacles (start of a mesh injection) ---------------
#ifdef DG_PASS_COPY_OBS
uniform sampler2D u_src;
void main() { gl_FragColor = texture2D(u_src, (floor(gl_FragCoord.xy) + 0.5) * u_inv); }
#endif
// ---- multigrid (float storage only) ------------------------------------------
// Level 0 is VP (q in .z, the right-hand side is the divergence of the
// velocity); coarser levels hold (e, rhs, kind, 0).
#if defined(DG_PASS_MG_SMOOTH) || defined(DG_PASS_MG_RESTRICT) || defined(DG_PASS_MG_PROLONG)
uniform float u_level0;  // this pass's level is level 0 (VP)
uniform sampler2D u_lev;  // level texture (when not level 0)
uniform vec2 u_csize, u_cinv;  // the coarse level of a restriction / prolongation
uniform sampler2D u_coarse;
vec4 Lt(vec2 c) { return texture2D(u_lev, (c + 0.5) * u_inv); }
bool inside(vec2 c) { return c.x >= 0.0 && c.y >= 0.0 && c.x < u_size.x - 0.5 && c.y < u_size.y - 0.5; }
// e, rhs, kind of cell c of this level (out of range: kind 1 = wall)
vec3 cell(vec2 c) {
  if (!inside(c)) return vec3(0.0, 0.0, 1.0);
  if (u_level0 > 0.5) {
    vec4 C = VPt(c);
    float div = (C.x - (c.x > 0.5 ? Uf(c + vec2(-1.0, 0.0)) : IN_L)) + (C.y - (c.y > 0.5 ? Vf(c + vec2(0.0, -1.0)) : IN_B));
    return vec3(C.z, div, kind_at(c));
  }
  return Lt(c).xyz;
}
// Gauss-Seidel update of cell c from its neighbours' values e_l, e_r, e_b, e_t
float gs(vec3 cc, vec3 l, vec3 r, vec3 b, vec3 t, float el, float er, float eb, float et) {
  if (cc.z != 0.0) return 0.0;
  float sum = 0.0, cnt = 0.0;
  if (l.z != 1.0) { sum += el; cnt += 1.0; }
  if (r.z != 1.0) { sum += er; cnt += 1.0; }
  if (b.z != 1.0) { sum += eb; cnt += 1.0; }
  if (t.z != 1.0) { sum += et; cnt += 1.0; }
  return cnt > 0.0 ? (sum - cc.y) * (1.0 / cnt) : 0.0;
}
float gs_old(vec2 c) {
  vec3 cc = cell(c), l = cell(c + vec2(-1.0, 0.0)), r = cell(c + vec2(1.0, 0.0));
  vec3 b = cell(c + vec2(0.0, -1.0)), t = cell(c + vec2(0.0, 1.0));
  return gs(cc, l, r, b, t, l.x, r.x, b.x, t.x);
}
float resid(vec2 c) {
  vec3 cc = cell(c);
  if (cc.z != 0.0) return 0.0;
  vec3 n[4];
  n[0] = cell(c + vec2(-1.0, 0.0)); n[1] = cell(c + vec2(1.0, 0.0));
  n[2] = cell(c + vec2(0.0, -1.0)); n[3] = cell(c + vec2(0.0, 1.0));
  float sum = 0.0, cnt = 0.0;
  for (int k = 0; k < 4; ++k) if (n[k].z != 1.0) { sum += n[k].x; cnt += 1.0; }
  return cc.y - (sum - cnt * cc.x);
}
void out_level(vec2 c, float e) {
  if (u_level0 > 0.5) { vec4 C = VPt(c); store(vec4(C.x, C.y, e, C.w)); }
  else { vec4 L = Lt(c); gl_FragColor = vec4(e, L.yzw); }
}
#endif
#ifdef DG_PASS_MG_SMOOTH
// One red-black sweep in one pass: red cells ((i + j) even) update from
// their black neighbours; black cells first redo the red neighbours'
// updates, then their own.
void main() {
  vec2 c = frag_cell();
  bool red = mod(c.x + c.y, 2.0) < 0.5;
  if (red) { out_level(c, gs_old(c)); return; }
  vec3 cc = cell(c), l = cell(c + vec2(-1.0, 0.0)), r = cell(c + vec2(1.0, 0.0));
  vec3 b = cell(c + vec2(0.0, -1.0)), t = cell(c + vec2(0.0, 1.0));
  float el = l.z == 0.0 ? gs_old(c + vec2(-1.0, 0.0)) : l.x;
  float er = r.z == 0.0 ? gs_old(c + vec2(1.0, 0.0)) : r.x;
  float eb = b.z == 0.0 ? gs_old(c + vec2(0.0, -1.0)) : b.x;
  float et = t.z == 0.0 ? gs_old(c + vec2(0.0, 1.0)) : t.x;
  out_level(c, gs(cc, l, r, b, t, el, er, eb, et));
}
#endif
#ifdef DG_PASS_MG_RESTRICT
// Drawn over the coarse level: rhs = sum of the children's residuals,
// kind from the children (any open-edge child: open; any fluid: fluid).
void main() {
  vec2 C = floor(gl_FragCoord.xy);
  float sum = 0.0; bool dir = false, fluid = false;
  for (int b = 0; b < 2; ++b) for (int a = 0; a < 2; ++a) {
    vec2 f = 2.0 * C + vec2(float(a), float(b));
    if (!inside(f)) continue;
    float k = cell(f).z;
    dir = dir || k == 2.0;
    fluid = fluid || k == 0.0;
    sum += resid(f);
  }
  float kind = dir ? 2.0 : (fluid ? 0.0 : 1.0);
  gl_FragColor = vec4(0.0, kind == 0.0 ? sum : 0.0, kind, 0.0);
}
#endif
#ifdef DG_PASS_MG_PROLONG
// e += bilinear interpolation of the coarse correction (cell centred)
vec4 Ct(vec2 c) { return texture2D(u_coarse, (c + 0.5) * u_cinv); }
void main() {
  vec2 c = frag_cell();
  vec3 cc = cell(c);
  float e = cc.x;
  if (cc.z == 0.0) {
    vec2 p = clamp(0.5 * c - 0.25, vec2(0.0), u_csize - 1.0);
    vec2 i0 = floor(p), f = p - i0;
    vec2 i1 = min(i0 + 1.0, u_csize - 1.0);
    float a0 = Ct(i0).x, a1 = Ct(vec2(i1.x, i0.y)).x, b0 = Ct(vec2(i0.x, i1.y)).x, b1 = Ct(i1).x;
    float r0 = a0 + f.x * (a1 - a0), r1 = b0 + f.x * (b1 - b0);
    e += r0 + f.y * (r1 - r0);
  }
  out_level(c, e);
}
#endif
