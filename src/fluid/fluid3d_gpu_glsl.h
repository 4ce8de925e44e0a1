/* GLSL of the fluid3d GPU engine: the CPU engine's discretisation pass by
 * pass (src/fluid/fluid3d_cpu.c), written once for GLSL ES 1.00 and 3.00
 * (dgi_program_build adds the prelude) and for both layouts:
 *   F3_TEX3D defined: fields are 3D textures, read with texelFetch; a pass
 *                     draws layers u_slice.. (several per draw: the engine
 *                     wraps main() to run once per layer, g_dz above u_slice);
 *   otherwise:        fields are 2D atlases of z slices, read texel-exactly
 *                     (texelFetch on ES 3, a NEAREST sample at the texel
 *                     centre on ES 2); a pass draws every slice's quad at once.
 * Every field texture has a one-texel border of ghost cells, so interior
 * cell (i, j, k) of the CPU engine's padded arrays is texel (i, j, k) here.
 * Channels: velocity (u, v, w, 0) on the low faces of a cell; scalars
 * (density, temperature, fuel, 0); pressure levels (x, b, n, fl) with n the
 * count of fluid neighbours and fl 1 in fluid (and open-wall ghosts);
 * flags (fl, n, 0, 0); solid velocity (su, sv, sw, 0). */
#ifndef DMGL_FLUID3D_GPU_GLSL_H
#define DMGL_FLUID3D_GPU_GLSL_H

static const char *const g3_vs =
    "attribute vec2 a_position;\n"
    "attribute vec3 a_extra0;\n"
    "varying vec3 v_org;\n"
    "void main() {\n"
    "    v_org = a_extra0;\n"
    "    gl_Position = vec4(a_position, 0.0, 1.0);\n"
    "}\n";

/* Shared declarations and helpers of every pass. */
static const char *const g3_common =
    /* sampler2D defaults to lowp, and Mesa then fetches float textures at
     * half precision: the atlas needs highp like the 3D texture. */
    "#if defined(DG_GLSL3) || defined(DG_HIGHP)\n"
    "precision highp sampler2D;\n"
    "#endif\n"
    "uniform vec3 u_n;\n"            /* interior cells of the level drawn    */
    "uniform vec3 u_atlas;\n"        /* columns, tile width, tile height     */
    "uniform vec2 u_inv_atlas;\n"    /* 1 / atlas size in texels             */
    "uniform vec3 u_atlas2;\n"       /* the same for a second level          */
    "uniform vec2 u_inv_atlas2;\n"
    "uniform float u_slice;\n"
    "uniform float u_limit;\n"       /* largest magnitude the storage holds  */
    "varying vec3 v_org;\n"
    "#ifdef F3_TEX3D\n"
    "#define SAMP sampler3D\n"
    "vec4 F(SAMP t, vec3 c) { return texelFetch(t, ivec3(c), 0); }\n"
    "vec4 F2(SAMP t, vec3 c) { return texelFetch(t, ivec3(c), 0); }\n"
    "#else\n"
    "#define SAMP sampler2D\n"
    "vec2 atlas_xy(vec3 c, vec3 a) {\n"
    "    float row = floor((c.z + 0.5) / a.x);\n"
    "    float col = c.z - row * a.x;\n"
    "    return vec2(col * a.y + c.x, row * a.z + c.y);\n"
    "}\n"
    "#ifdef DG_GLSL3\n"
    "vec4 F(SAMP t, vec3 c) { return texelFetch(t, ivec2(atlas_xy(c, u_atlas)), 0); }\n"
    "vec4 F2(SAMP t, vec3 c) { return texelFetch(t, ivec2(atlas_xy(c, u_atlas2)), 0); }\n"
    "#else\n"
    "vec4 F(SAMP t, vec3 c) { return texture2D(t, (atlas_xy(c, u_atlas) + 0.5) * u_inv_atlas); }\n"
    "vec4 F2(SAMP t, vec3 c) { return texture2D(t, (atlas_xy(c, u_atlas2) + 0.5) * u_inv_atlas2); }\n"
    "#endif\n"
    "#endif\n"
    /* The tile origin is the same at every vertex, but interpolation may
     * leave it a rounding error off an integer: round it. */
    /* F3_LAYERS: one draw writes that many consecutive layers (MRT); the
     * pass body runs once per layer, g_dz layers above u_slice */
    "float g_dz = 0.0;\n"
    "vec3 cell() { vec3 o = floor(v_org + 0.5); return vec3(floor(gl_FragCoord.xy) - o.xy, o.z + u_slice + g_dz); }\n"
    "const vec3 X = vec3(1.0, 0.0, 0.0);\n"
    "const vec3 Y = vec3(0.0, 1.0, 0.0);\n"
    "const vec3 Z = vec3(0.0, 0.0, 1.0);\n"
    "vec3 HU() { return vec3(u_n.x + 1.0, u_n.y, u_n.z); }\n"
    "vec3 HV() { return vec3(u_n.x, u_n.y + 1.0, u_n.z); }\n"
    "vec3 HW() { return vec3(u_n.x, u_n.y, u_n.z + 1.0); }\n"
    /* Face components with the CPU engine's clamp-to-edge ghosts. */
    "float U(SAMP t, vec3 c) { return F(t, clamp(c, vec3(1.0), HU())).x; }\n"
    "float V(SAMP t, vec3 c) { return F(t, clamp(c, vec3(1.0), HV())).y; }\n"
    "float W(SAMP t, vec3 c) { return F(t, clamp(c, vec3(1.0), HW())).z; }\n"
    "vec3 vel_u(SAMP t, vec3 c) {\n"
    "    return vec3(U(t, c), 0.25 * (V(t, c - X) + V(t, c) + V(t, c - X + Y) + V(t, c + Y)),\n"
    "                0.25 * (W(t, c - X) + W(t, c) + W(t, c - X + Z) + W(t, c + Z)));\n"
    "}\n"
    "vec3 vel_v(SAMP t, vec3 c) {\n"
    "    return vec3(0.25 * (U(t, c - Y) + U(t, c) + U(t, c - Y + X) + U(t, c + X)), V(t, c),\n"
    "                0.25 * (W(t, c - Y) + W(t, c) + W(t, c - Y + Z) + W(t, c + Z)));\n"
    "}\n"
    "vec3 vel_w(SAMP t, vec3 c) {\n"
    "    return vec3(0.25 * (U(t, c - Z) + U(t, c) + U(t, c - Z + X) + U(t, c + X)),\n"
    "                0.25 * (V(t, c - Z) + V(t, c) + V(t, c - Z + Y) + V(t, c + Y)), W(t, c));\n"
    "}\n"
    "vec3 vel_c(SAMP t, vec3 c) {\n"
    "    return vec3(0.5 * (U(t, c) + U(t, c + X)), 0.5 * (V(t, c) + V(t, c + Y)), 0.5 * (W(t, c) + W(t, c + Z)));\n"
    "}\n"
    "vec4 lerp4(vec4 a, vec4 b, float t) { return a + t * (b - a); }\n"
    /* Trilinear sample from lower corner b with fractions f. */
    "vec4 tri(SAMP t, vec3 b, vec3 f) {\n"
    "    vec4 c00 = lerp4(F(t, b), F(t, b + X), f.x);\n"
    "    vec4 c10 = lerp4(F(t, b + Y), F(t, b + Y + X), f.x);\n"
    "    vec4 c01 = lerp4(F(t, b + Z), F(t, b + Z + X), f.x);\n"
    "    vec4 c11 = lerp4(F(t, b + Z + Y), F(t, b + Z + Y + X), f.x);\n"
    "    return lerp4(lerp4(c00, c10, f.y), lerp4(c01, c11, f.y), f.z);\n"
    "}\n"
    "void corners(SAMP t, vec3 b, out vec4 lo, out vec4 hi) {\n"
    "    vec4 a0 = F(t, b), a1 = F(t, b + X), a2 = F(t, b + Y), a3 = F(t, b + Y + X);\n"
    "    vec4 a4 = F(t, b + Z), a5 = F(t, b + Z + X), a6 = F(t, b + Z + Y), a7 = F(t, b + Z + Y + X);\n"
    "    lo = min(min(min(a0, a1), min(a2, a3)), min(min(a4, a5), min(a6, a7)));\n"
    "    hi = max(max(max(a0, a1), max(a2, a3)), max(max(a4, a5), max(a6, a7)));\n"
    "}\n"
    /* Back-trace from c by s * vel, clamped to [1, h]: lower corner and fractions. */
    "vec3 trace(vec3 c, vec3 vel, float s, vec3 h, out vec3 f) {\n"
    "    vec3 p = clamp(c - s * vel, vec3(1.0), h);\n"
    "    vec3 b = min(floor(p), h - 1.0);\n"
    "    f = p - b;\n"
    "    return b;\n"
    "}\n"
    "float pick(vec4 v, float comp) { return comp < 0.5 ? v.x : (comp < 1.5 ? v.y : v.z); }\n"
    "vec4 limit(vec4 v) { return clamp(v, -u_limit, u_limit); }\n";

/* Semi-Lagrangian advection of the face velocities; u_kv scales the result
 * (dissipation; 1 for the MacCormack forward pass). */
static const char *const g3_fs_advect_velocity =
    "uniform SAMP u_vel;\n"
    "uniform float u_dt, u_kv;\n"
    "float adv(vec3 c, vec3 vel, vec3 h, float comp) {\n"
    "    vec3 f;\n"
    "    vec3 b = trace(c, vel, u_dt, h, f);\n"
    "    return pick(tri(u_vel, b, f), comp);\n"
    "}\n"
    "void main() {\n"
    "    vec3 c = cell();\n"
    "    vec4 o = vec4(0.0);\n"
    "    if (c.y <= u_n.y && c.z <= u_n.z) o.x = adv(c, vel_u(u_vel, c), HU(), 0.0);\n"
    "    if (c.x <= u_n.x && c.z <= u_n.z) o.y = adv(c, vel_v(u_vel, c), HV(), 1.0);\n"
    "    if (c.x <= u_n.x && c.y <= u_n.y) o.z = adv(c, vel_w(u_vel, c), HW(), 2.0);\n"
    "    gl_FragColor = limit(o * u_kv);\n"
    "}\n";

/* MacCormack correction of the face velocities (u_fwd: forward result). */
static const char *const g3_fs_maccormack_velocity =
    "uniform SAMP u_vel, u_fwd;\n"
    "uniform float u_dt, u_kv;\n"
    "float mc(vec3 c, vec3 vel, vec3 h, float comp) {\n"
    "    vec3 ff, fb;\n"
    "    vec3 bf = trace(c, vel, u_dt, h, ff);\n"
    "    vec3 bb = trace(c, vel, -u_dt, h, fb);\n"
    "    vec4 lo, hi;\n"
    "    corners(u_vel, bf, lo, hi);\n"
    "    float back = pick(tri(u_fwd, bb, fb), comp);\n"
    "    float v = pick(F(u_fwd, c), comp) + 0.5 * (pick(F(u_vel, c), comp) - back);\n"
    "    return clamp(v, pick(lo, comp), pick(hi, comp));\n"
    "}\n"
    "void main() {\n"
    "    vec3 c = cell();\n"
    "    vec4 o = vec4(0.0);\n"
    "    if (c.y <= u_n.y && c.z <= u_n.z) o.x = mc(c, vel_u(u_vel, c), HU(), 0.0);\n"
    "    if (c.x <= u_n.x && c.z <= u_n.z) o.y = mc(c, vel_v(u_vel, c), HV(), 1.0);\n"
    "    if (c.x <= u_n.x && c.y <= u_n.y) o.z = mc(c, vel_w(u_vel, c), HW(), 2.0);\n"
    "    gl_FragColor = limit(o * u_kv);\n"
    "}\n";

/* Combustion and dissipation after the scalars' advection (u_react = 1). */
static const char *const g3_react =
    "uniform SAMP u_flag;\n"
    "uniform float u_react;\n"
    "uniform vec3 u_keep;\n"    /* 1 / (1 + rate dt) for density, temperature, fuel */
    "uniform vec4 u_burn;\n"    /* burn_rate dt, ignition, heat, smoke                */
    "vec4 react(vec4 s, vec3 c) {\n"
    "    if (u_react < 0.5) return s;\n"
    "    float fl = F(u_flag, c).x;\n"
    "    float T = s.y, Fu = s.z;\n"
    "    float burned = T > u_burn.y ? min(Fu, u_burn.x) : 0.0;\n"
    "    return vec4((s.x + u_burn.w * burned) * u_keep.x * fl, (T + u_burn.z * burned) * u_keep.y * fl,\n"
    "                (Fu - burned) * u_keep.z * fl, 0.0);\n"
    "}\n";

static const char *const g3_fs_advect_scalars =
    "uniform SAMP u_vel, u_scal;\n"
    "uniform float u_dt;\n"
    "void main() {\n"
    "    vec3 c = cell();\n"
    "    vec3 f;\n"
    "    vec3 b = trace(c, vel_c(u_vel, c), u_dt, u_n, f);\n"
    "    gl_FragColor = limit(react(tri(u_scal, b, f), c));\n"
    "}\n";

static const char *const g3_fs_maccormack_scalars =
    "uniform SAMP u_vel, u_scal, u_fwd;\n"
    "uniform float u_dt;\n"
    "void main() {\n"
    "    vec3 c = cell();\n"
    "    vec3 vel = vel_c(u_vel, c);\n"
    "    vec3 ff, fb;\n"
    "    vec3 bf = trace(c, vel, u_dt, u_n, ff);\n"
    "    vec3 bb = trace(c, vel, -u_dt, u_n, fb);\n"
    "    vec4 lo, hi;\n"
    "    corners(u_scal, bf, lo, hi);\n"
    "    vec4 v = clamp(F(u_fwd, c) + 0.5 * (F(u_scal, c) - tri(u_fwd, bb, fb)), lo, hi);\n"
    "    gl_FragColor = limit(react(v, c));\n"
    "}\n";

/* Vorticity of the centred velocity (central differences) and its magnitude. */
static const char *const g3_fs_vorticity =
    "uniform SAMP u_vel;\n"
    "vec3 cv(vec3 q) { return vel_c(u_vel, clamp(q, vec3(1.0), u_n)); }\n"
    "void main() {\n"
    "    vec3 c = cell();\n"
    "    vec3 xp = cv(c + X), xm = cv(c - X), yp = cv(c + Y), ym = cv(c - Y), zp = cv(c + Z), zm = cv(c - Z);\n"
    "    float wx = 0.5 * ((yp.z - ym.z) - (zp.y - zm.y));\n"
    "    float wy = 0.5 * ((zp.x - zm.x) - (xp.z - xm.z));\n"
    "    float wz = 0.5 * ((xp.y - xm.y) - (yp.x - ym.x));\n"
    "    gl_FragColor = vec4(wx, wy, wz, sqrt(wx * wx + wy * wy + wz * wz));\n"
    "}\n";

/* Centred force: confinement eps (N x omega) and buoyancy. */
static const char *const g3_fs_force =
    "uniform SAMP u_vort, u_scal, u_flag;\n"
    "uniform float u_eps, u_vortex;\n"
    "uniform vec2 u_ab;\n"      /* alpha, beta */
    "float om(vec3 q) { return F(u_vort, clamp(q, vec3(1.0), u_n)).w; }\n"
    "void main() {\n"
    "    vec3 c = cell();\n"
    "    float fl = F(u_flag, c).x;\n"
    "    vec4 sc = F(u_scal, c);\n"
    "    float lift = (u_ab.y * sc.y - u_ab.x * sc.x) * fl;\n"
    "    vec3 f = vec3(0.0, lift, 0.0);\n"
    "    if (u_vortex > 0.5) {\n"
    "        vec4 w = F(u_vort, c);\n"
    "        vec3 g = 0.5 * vec3(om(c + X) - om(c - X), om(c + Y) - om(c - Y), om(c + Z) - om(c - Z));\n"
    "        g *= inversesqrt(dot(g, g) + 1e-30);\n"
    "        float s = u_eps * fl;\n"
    "        f = vec3(s * (g.y * w.z - g.z * w.y), s * (g.z * w.x - g.x * w.z) + lift, s * (g.x * w.y - g.y * w.x));\n"
    "    }\n"
    "    gl_FragColor = limit(vec4(f, 0.0));\n"
    "}\n";

/* Forces onto the faces between interior cells, then the obstacle and wall
 * conditions on every face. */
static const char *const g3_fs_apply =
    "uniform SAMP u_vel, u_force, u_flag, u_solid;\n"
    "uniform float u_dt, u_forces;\n"
    "uniform vec3 u_g;\n"       /* gravity * dt */
    "float bc(float o, vec3 c, vec3 d, float comp, vec4 fc, vec4 sc) {\n"
    "    float fm = F(u_flag, c - d).x;\n"
    "    float open = fc.x * fm;\n"
    "    float sv = (1.0 - fc.x) * pick(sc, comp) + fc.x * pick(F(u_solid, c - d), comp);\n"
    "    return open * o + (1.0 - open) * sv;\n"
    "}\n"
    "void main() {\n"
    "    vec3 c = cell();\n"
    "    vec3 o = F(u_vel, c).xyz;\n"
    "    bool cx = c.x <= u_n.x, cy = c.y <= u_n.y, cz = c.z <= u_n.z;\n"
    "    if (u_forces > 0.5) {\n"
    "        float h = 0.5 * u_dt;\n"
    "        if (c.x >= 2.0 && cx && cy && cz) o.x += h * (F(u_force, c - X).x + F(u_force, c).x) + u_g.x;\n"
    "        if (c.y >= 2.0 && cx && cy && cz) o.y += h * (F(u_force, c - Y).y + F(u_force, c).y) + u_g.y;\n"
    "        if (c.z >= 2.0 && cx && cy && cz) o.z += h * (F(u_force, c - Z).z + F(u_force, c).z) + u_g.z;\n"
    "    }\n"
    "    vec4 fc = F(u_flag, c), sc = F(u_solid, c);\n"
    "    vec4 r = vec4(0.0);\n"
    "    if (cy && cz) r.x = bc(o.x, c, X, 0.0, fc, sc);\n"
    "    if (cx && cz) r.y = bc(o.y, c, Y, 1.0, fc, sc);\n"
    "    if (cx && cy) r.z = bc(o.z, c, Z, 2.0, fc, sc);\n"
    "    gl_FragColor = limit(r);\n"
    "}\n";

/* Divergence into the pressure level: (q warm-started or 0, div, n, fl). */
static const char *const g3_fs_divergence =
    "uniform SAMP u_vel, u_flag, u_p;\n"
    "uniform float u_cold;\n"
    "void main() {\n"
    "    vec3 c = cell();\n"
    "    vec4 f = F(u_flag, c);\n"
    "    vec4 v = F(u_vel, c);\n"
    "    float d = f.x * ((F(u_vel, c + X).x - v.x) + (F(u_vel, c + Y).y - v.y) + (F(u_vel, c + Z).z - v.z));\n"
    "    float q = u_cold > 0.5 ? 0.0 : F(u_p, c).x * f.x;\n"
    "    gl_FragColor = limit(vec4(q, d, f.y, f.x));\n"
    "}\n";

/* One Jacobi sweep, or one colour of red-black Gauss-Seidel (u_color >= 0:
 * cells of the other colour are copied). */
static const char *const g3_fs_relax =
    "uniform SAMP u_x;\n"
    "uniform float u_color;\n"
    "void main() {\n"
    "    vec3 c = cell();\n"
    "    vec4 s = F(u_x, c);\n"
    "    float par = c.x + c.y + c.z;\n"
    "    par -= 2.0 * floor(par * 0.5);\n"
    "    if (u_color >= 0.0 && par != u_color) { gl_FragColor = s; return; }\n"
    "    float inv = s.z > 0.0 ? 1.0 / s.z : 0.0;\n"
    "    float sum = F(u_x, c - X).x + F(u_x, c + X).x + F(u_x, c - Y).x + F(u_x, c + Y).x + F(u_x, c - Z).x +\n"
    "                F(u_x, c + Z).x;\n"
    "    gl_FragColor = limit(vec4(inv * (sum - s.y), s.yzw));\n"
    "}\n";

static const char *const g3_fs_residual =
    "uniform SAMP u_x;\n"
    "void main() {\n"
    "    vec3 c = cell();\n"
    "    vec4 s = F(u_x, c);\n"
    "    float sum = F(u_x, c - X).x + F(u_x, c + X).x + F(u_x, c - Y).x + F(u_x, c + Y).x + F(u_x, c - Z).x +\n"
    "                F(u_x, c + Z).x;\n"
    "    gl_FragColor = limit(vec4(s.w * (s.y - (sum - s.z * s.x)), 0.0, 0.0, s.w));\n"
    "}\n";

/* Coarse right-hand side 4 * mean of the children's residuals (the fine
 * level is read through F2 / u_atlas2, u_nf its interior size). */
static const char *const g3_fs_restrict =
    "uniform SAMP u_r, u_flag;\n"
    "uniform vec3 u_nf;\n"
    "void main() {\n"
    "    vec3 C = cell();\n"
    "    float s = 0.0;\n"
    "    for (int dk = 0; dk < 2; dk++) {\n"
    "        float k = 2.0 * C.z - 1.0 + float(dk);\n"
    "        if (k > u_nf.z) continue;\n"
    "        for (int dj = 0; dj < 2; dj++) {\n"
    "            float j = 2.0 * C.y - 1.0 + float(dj);\n"
    "            if (j > u_nf.y) continue;\n"
    "            float i = 2.0 * C.x - 1.0;\n"
    "            s += F2(u_r, vec3(i, j, k)).x;\n"
    "            if (i + 1.0 <= u_nf.x) s += F2(u_r, vec3(i + 1.0, j, k)).x;\n"
    "        }\n"
    "    }\n"
    "    vec4 f = F(u_flag, C);\n"
    "    gl_FragColor = limit(vec4(0.0, 0.5 * s * f.x, f.y, f.x));\n"
    "}\n";

/* Fine x += trilinear coarse correction over the coarse fluid cells (the
 * coarse level is read through F2). */
static const char *const g3_fs_prolong =
    "uniform SAMP u_x, u_xc;\n"
    "vec2 tap(vec3 I, vec3 w) {\n"
    "    vec4 x = F2(u_xc, I);\n"
    "    float fw = w.x * w.y * w.z * x.w;\n"
    "    return vec2(fw * x.x, fw);\n"
    "}\n"
    "void main() {\n"
    "    vec3 c = cell();\n"
    "    vec4 s = F(u_x, c);\n"
    "    if (s.w == 0.0) { gl_FragColor = s; return; }\n"
    "    vec3 I0 = floor((c + 1.0) * 0.5);\n"
    "    vec3 odd = c - 2.0 * floor(c * 0.5);\n"
    "    vec3 I1 = I0 + (1.0 - 2.0 * odd);\n"
    "    vec2 a = vec2(0.0);\n"
    "    a += tap(vec3(I0.x, I0.y, I0.z), vec3(0.75, 0.75, 0.75));\n"
    "    a += tap(vec3(I1.x, I0.y, I0.z), vec3(0.25, 0.75, 0.75));\n"
    "    a += tap(vec3(I0.x, I1.y, I0.z), vec3(0.75, 0.25, 0.75));\n"
    "    a += tap(vec3(I1.x, I1.y, I0.z), vec3(0.25, 0.25, 0.75));\n"
    "    a += tap(vec3(I0.x, I0.y, I1.z), vec3(0.75, 0.75, 0.25));\n"
    "    a += tap(vec3(I1.x, I0.y, I1.z), vec3(0.25, 0.75, 0.25));\n"
    "    a += tap(vec3(I0.x, I1.y, I1.z), vec3(0.75, 0.25, 0.25));\n"
    "    a += tap(vec3(I1.x, I1.y, I1.z), vec3(0.25, 0.25, 0.25));\n"
    "    if (a.y > 0.0) s.x += a.x / a.y;\n"
    "    gl_FragColor = limit(s);\n"
    "}\n";

/* Faces between two fluid cells (or fluid and an open wall) lose grad q. */
static const char *const g3_fs_gradient =
    "uniform SAMP u_vel, u_p;\n"
    "void main() {\n"
    "    vec3 c = cell();\n"
    "    vec3 o = F(u_vel, c).xyz;\n"
    "    vec4 pc = F(u_p, c);\n"
    "    bool cx = c.x <= u_n.x, cy = c.y <= u_n.y, cz = c.z <= u_n.z;\n"
    "    vec4 r = vec4(0.0);\n"
    "    if (cy && cz) { vec4 m = F(u_p, c - X); r.x = o.x - pc.w * m.w * (pc.x - m.x); }\n"
    "    if (cx && cz) { vec4 m = F(u_p, c - Y); r.y = o.y - pc.w * m.w * (pc.x - m.x); }\n"
    "    if (cx && cy) { vec4 m = F(u_p, c - Z); r.z = o.z - pc.w * m.w * (pc.x - m.x); }\n"
    "    gl_FragColor = limit(r);\n"
    "}\n";

/* Gaussian splats, F3_SPLATS at a time: u_sp[i] = (index-space centre of
 * the scalars, radius), u_sa[i] = amounts (velocity xyz or scalars). The
 * CPU engine's box of 3 radii and its separable product are reproduced. */
static const char *const g3_fs_splat =
    "uniform SAMP u_src;\n"
    "uniform float u_count, u_faces;\n"
    "uniform vec4 u_sp[F3_SPLATS];\n"
    "uniform vec4 u_sa[F3_SPLATS];\n"
    "float gauss(vec3 c, vec3 p, float r, float amount, vec3 h) {\n"
    "    float reach = 3.0 * r;\n"
    "    vec3 lo = max(floor(p - reach), vec3(1.0)), hi = min(ceil(p + reach), h);\n"
    "    if (any(lessThan(c, lo)) || any(greaterThan(c, hi))) return 0.0;\n"
    "    float ir = 1.0 / (r * r);\n"
    "    vec3 d = c - p;\n"
    "    return amount * exp(-d.z * d.z * ir) * exp(-d.y * d.y * ir) * exp(-d.x * d.x * ir);\n"
    "}\n"
    "void main() {\n"
    "    vec3 c = cell();\n"
    "    vec4 o = F(u_src, c);\n"
    "    for (int i = 0; i < F3_SPLATS; i++) {\n"
    "        if (float(i) >= u_count) break;\n"
    "        vec3 p = u_sp[i].xyz;\n"
    "        float r = u_sp[i].w;\n"
    "        vec4 a = u_sa[i];\n"
    "        if (u_faces > 0.5) {\n"
    "            if (a.x != 0.0 && c.y <= u_n.y && c.z <= u_n.z) o.x += gauss(c, p + vec3(0.5, 0.0, 0.0), r, a.x, HU());\n"
    "            if (a.y != 0.0 && c.x <= u_n.x && c.z <= u_n.z) o.y += gauss(c, p + vec3(0.0, 0.5, 0.0), r, a.y, HV());\n"
    "            if (a.z != 0.0 && c.x <= u_n.x && c.y <= u_n.y) o.z += gauss(c, p + vec3(0.0, 0.0, 0.5), r, a.z, HW());\n"
    "        } else {\n"
    "            if (a.x != 0.0) o.x += gauss(c, p, r, a.x, u_n);\n"
    "            if (a.y != 0.0) o.y += gauss(c, p, r, a.y, u_n);\n"
    "            if (a.z != 0.0) o.z += gauss(c, p, r, a.z, u_n);\n"
    "        }\n"
    "    }\n"
    "    gl_FragColor = limit(o);\n"
    "}\n";

#endif
