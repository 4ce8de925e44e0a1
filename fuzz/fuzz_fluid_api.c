/* libFuzzer target: the fluid API driven by a byte string. The input picks
 * a GPU storage path (fluid2d: float32, half or fixed8 on ES 3, half or
 * fixed8 on the ES 2.0 profile; fluid3d on small grids: 3D-texture or atlas
 * storage, float32 or half) and decodes into a sequence of splat, step,
 * set_params, inject_mesh, set_obstacles and write calls with extreme floats
 * (denormals, 1e-30, 65504, 1e9, 1e12, 3e38, Inf, NaN, raw bit patterns).
 * Each call goes to a CPU engine and the GPU engine alike, on an EGL
 * headless context. A finding (abort) is:
 *   - the two engines disagree on whether a call is accepted;
 *   - an accepted sequence leaves a NaN or infinite value in a field;
 *   - the fields differ by more than the tolerances the GPU tests use,
 *     relative to the field's largest value on the CPU engine (floor 1e-3):
 *     fluid2d 1e-4 for float32, 3e-2 for half and fixed8
 *     (test_fluid2d_gpu.c); fluid3d 1e-4 for float32, 5e-2 for half
 *     (test_fluid3d_gpu.c). Fixed8 storage saturates by design outside its
 *     documented ranges, so its fields are compared only while the CPU
 *     engine's stay inside them, and it stores each value to a quantum of
 *     range / 65535 (signed fields 2 range / 65535): fields much smaller
 *     than the range differ by that much whatever their scale, so its
 *     bound adds 8 quanta (a step reads and writes each field through
 *     several passes). Half floats hold at most 65504 (the GPU engines
 *     saturate there): fields are compared only while the CPU engine's
 *     stay within half of it (beyond, they must still be finite), against
 *     the field's peak in the input (compare_fields says why).
 * The simulations are made once per path (shaders compile once) and
 * cleared for each input, so that an input replays the same way alone. */
#include "fuzz_common.h"

#include <stdbool.h>
#include <string.h>

/* ---- Decoding ----------------------------------------------------------- */

typedef struct reader {
    const uint8_t *p;
    size_t n;
} reader;

static uint8_t rd_u8(reader *r) {
    if (!r->n) return 0;
    r->n--;
    return *r->p++;
}

static bool rd_more(const reader *r) { return r->n > 0; }

/* Magnitudes that hit the edges: zero, denormal, tiny, ordinary, the half
 * float limit, beyond it, the API's huge bounds and past them, the float
 * limit, Inf and NaN. The top bit of the byte gives the sign; 0x7f and 0xff
 * take the next four bytes as a raw float. */
static const float k_magnitudes[] = {0.0f,  1e-40f, 1e-30f, 1e-12f, 1e-6f, 1e-3f, 0.1f,  0.5f,   1.0f,   2.0f,
                                     3.7f,  10.0f,  64.0f,  500.0f, 1e3f,  1e4f,  65504, 7e4f,   1e6f,   1e9f,
                                     1e12f, 2e12f,  1e20f,  1e30f,  3e38f, INFINITY, NAN};
#define MAGNITUDES ((int)(sizeof k_magnitudes / sizeof k_magnitudes[0]))

static float rd_float(reader *r) {
    uint8_t b = rd_u8(r);
    if ((b & 0x7f) == 0x7f) {
        uint32_t u = 0;
        for (int k = 0; k < 4; ++k) u = u << 8 | rd_u8(r);
        float f;
        memcpy(&f, &u, sizeof f);
        return f;
    }
    float m = k_magnitudes[(b & 0x7f) % MAGNITUDES];
    return (b & 0x80) ? -m : m;
}

/* Mostly ordinary values (a position across the grid and a little outside),
 * sometimes an extreme one. */
static float rd_coord(reader *r, int size) {
    uint8_t b = rd_u8(r);
    if (b >= 240) return rd_float(r);
    return (float)b / 239.0f * (float)(size + 4) - 2.0f;
}

/* ---- Comparing ---------------------------------------------------------- */

typedef struct field_check {
    int field, components;
    const char *name;
    float fixed_range; /* fixed8: the documented range of the field; half: 65504; 0: neither */
    bool is_signed;    /* stored over [-range, range] */
    bool quantised;    /* fixed8: a quantum of range / 65535 */
} field_check;

/* Half storage: the largest |CPU value| each field had in this input
 * (reset per input). A field that shrank from large values keeps the
 * absolute rounding of the large ones (2^-11 of them per stored pass), so
 * its bound is relative to this peak, not to its own size. */
static double g_half_peak[32];
/* ... and of the pressure, whose rounding (2^-11 of it, one ulp 2^-10 of
 * it near powers of two) the projection's gradient puts into the velocity:
 * a pressure of 1 +- 0.03 gave velocities of 1e-3 that differ by 1.07 ulp
 * of 1 (half_small_field_differs); velocity bounds add 4 such ulps. */
static double g_half_pressure_peak;
/* Float32 storage likewise: the gradient of a pressure p carries its
 * rounding, up to an ulp of p (2^-23 p) per value, into the velocity: a
 * written pressure of -10 - 0.1 k gave velocities of 0.03 that differ by
 * 4 ulps of 10 (3.8e-6, over the 1e-4 relative bound of 3.0e-6); velocity
 * bounds add 4 such ulps of the largest pressure. */
static double g_float_pressure_peak;

/* Half storage: an input amount past half of 65504 (a splat's velocity or
 * a written value) can pass the limit inside a step, where the GPU engine
 * saturates and the CPU engine does not, and change what the step makes of
 * the other fields (a splat of 65504 cells/s gave a temperature 16 % off).
 * Such an input is checked for finite fields only. */
static bool half_amounts_ok(bool half, const float *v, int n) {
    for (int k = 0; half && k < n; ++k)
        if (!(fabsf(v[k]) <= 0.5f * 65504.0f)) return false;
    return true;
}

/* Returns false (and stops comparing this input) when the CPU field left a
 * fixed8 range, or on half storage came within half of 65504 (the GPU
 * engine saturates there, and a step's intermediate values, such as the
 * velocity before projection, reach past the stored ones); aborts on a
 * finding. */
static bool compare_fields(const char *path, const field_check *fc, const float *cpu, const float *gpu, size_t n,
                           double tol, bool compare) {
    double scale = 0, maxd = 0;
    size_t worst = 0;
    for (size_t i = 0; i < n; ++i) {
        FUZZ_CHECK(isfinite(cpu[i]), "%s: CPU engine %s[%zu] = %g", path, fc->name, i, (double)cpu[i]);
        FUZZ_CHECK(isfinite(gpu[i]), "%s: GPU engine %s[%zu] = %g (CPU %g)", path, fc->name, i, (double)gpu[i],
                   (double)cpu[i]);
        scale = fmax(scale, fabs(cpu[i]));
    }
    bool half = fc->fixed_range == 65504.0f && !fc->quantised;
    if (half) {
        if (scale > 0.5 * 65504.0) return false;
        g_half_peak[fc->field & 31] = fmax(g_half_peak[fc->field & 31], scale);
        if (!strcmp(fc->name, "pressure")) g_half_pressure_peak = fmax(g_half_pressure_peak, scale);
    }
    if (fc->fixed_range == 0 && !strcmp(fc->name, "pressure")) g_float_pressure_peak = fmax(g_float_pressure_peak, scale);
    if (fc->fixed_range > 0 && scale > fc->fixed_range) return false;
    if (fc->fixed_range > 0 && !fc->is_signed)
        for (size_t i = 0; i < n; ++i)
            if (cpu[i] < 0) return false; /* saturates at 0 */
    if (!compare) return true;
    for (size_t i = 0; i < n; ++i) {
        double d = fabs((double)gpu[i] - (double)cpu[i]);
        if (d > maxd) maxd = d, worst = i;
    }
    double quanta = fc->quantised ? 8.0 * fc->fixed_range * (fc->is_signed ? 2.0 : 1.0) / 65535.0 : 0.0;
    if (half) {
        scale = g_half_peak[fc->field & 31];
        if (!strcmp(fc->name, "velocity")) quanta += 4.0 * g_half_pressure_peak / 1024.0;
    }
    if (fc->fixed_range == 0 && !strcmp(fc->name, "velocity")) quanta += 4.0 * g_float_pressure_peak * 0x1p-23;
    FUZZ_CHECK(maxd <= tol * fmax(scale, 1e-3) + quanta, "%s: %s differs by %g at %zu (CPU %g, GPU %g), over %g x %g + %g",
               path, fc->name, maxd, worst, (double)cpu[worst], (double)gpu[worst], tol, scale, quanta);
    return true;
}

/* A GPU engine may lack a feature on its context (DG_ERR_UNSUPPORTED, e.g.
 * multigrid in fixed8 storage on ES 2.0); returns true when the CPU engine
 * accepted what the GPU engine could not, so the caller undoes it there. */
static bool gpu_unsupported(dg_result cpu, dg_result gpu) { return cpu == DG_OK && gpu == DG_ERR_UNSUPPORTED; }

static void check_same_result(const char *path, const char *call, dg_result cpu, dg_result gpu) {
    if (gpu_unsupported(cpu, gpu)) return;
    FUZZ_CHECK((cpu == DG_OK) == (gpu == DG_OK), "%s: %s: CPU engine says %s, GPU engine %s (%s)", path, call,
               dg_result_string(cpu), dg_result_string(gpu), dg_last_error());
}

/* ---- Contexts ----------------------------------------------------------- */

static dg_context *g_ctx[2]; /* [0] ES 3, [1] the ES 2.0 profile */
static bool g_ctx_tried[2];

static dg_context *context_for(int es2) {
    if (!g_ctx_tried[es2]) {
        g_ctx_tried[es2] = true;
        dg_context_desc cd = {.profile = es2 ? DG_PROFILE_ES2 : DG_PROFILE_ES3, .width = 16, .height = 16};
        if (dg_context_create(&cd, &g_ctx[es2]) != DG_OK) g_ctx[es2] = NULL;
    }
    if (g_ctx[es2]) dg_context_make_current(g_ctx[es2]);
    return g_ctx[es2];
}

enum { F2_W = 12, F2_H = 10, F2_CELLS = F2_W * F2_H }; /* the fluid2d grid */

static dg_mesh_data g_cube; /* the injected obstacle */

/* Classes of input issue 13 lists as open (the API is to validate them or
 * the engines to agree on them), kept out of the default run so that it
 * looks for what is not known yet; FUZZ_FLUID_OPEN=1 lets them in:
 *   - fluid2d inject_mesh with a vertex at or behind the eye plane (w <= 0:
 *     the CPU rasteriser drops the triangle, GL clips it), beyond a guard
 *     band of 64 NDC units or moving faster than 1e6 cells/s (CPU and GPU
 *     rasterise such triangles differently). */
static bool g_open_classes;

static bool f2_mesh_in_known_domain(const dg_mat4 *prev, const dg_mat4 *cur, float dt) {
    if (g_open_classes) return true;
    for (uint32_t i = 0; i < g_cube.vertex_count; ++i) {
        const float *p = g_cube.vertices[i].position;
        dg_vec4 a = dg_mat4_mul_vec4(*prev, dg_v4(p[0], p[1], p[2], 1)), b = dg_mat4_mul_vec4(*cur, dg_v4(p[0], p[1], p[2], 1));
        /* on or behind the eye: both engines refuse the mesh (dg_fluid2d_inject_mesh), which is compared */
        if (!(a.w > 1e-3f && b.w > 1e-3f)) return true;
        float ax = a.x / a.w, ay = a.y / a.w, bx = b.x / b.w, by = b.y / b.w;
        if (!(fabsf(ax) <= 64 && fabsf(ay) <= 64 && fabsf(bx) <= 64 && fabsf(by) <= 64)) return false;
        float speed = fmaxf(fabsf(bx - ax) * F2_W, fabsf(by - ay) * F2_H) / dt;
        if (!(speed <= 1e6f)) return false;
    }
    return true;
}

/* ---- fluid2d ------------------------------------------------------------ */


static const struct {
    int es2;
    dg_fluid2d_storage storage;
    double tol;
} k_f2_paths[] = {{0, DG_FLUID2D_STORAGE_FLOAT32, 1e-4}, {0, DG_FLUID2D_STORAGE_HALF, 3e-2},
                  {0, DG_FLUID2D_STORAGE_FIXED8, 3e-2},  {1, DG_FLUID2D_STORAGE_HALF, 3e-2},
                  {1, DG_FLUID2D_STORAGE_FIXED8, 3e-2}};
#define F2_PATHS ((int)(sizeof k_f2_paths / sizeof k_f2_paths[0]))

static struct {
    bool tried;
    dg_fluid2d *cpu, *gpu;
    char name[128];
} g_f2[F2_PATHS];

static bool f2_get(int path) {
    if (!g_f2[path].tried) {
        g_f2[path].tried = true;
        dg_context *ctx = context_for(k_f2_paths[path].es2);
        if (!ctx) return false;
        dg_fluid2d_desc d = {.width = F2_W, .height = F2_H, .engine = DG_FLUID2D_ENGINE_GPU,
                             .storage = k_f2_paths[path].storage};
        if (dg_fluid2d_create(ctx, &d, &g_f2[path].gpu) != DG_OK) {
            g_f2[path].gpu = NULL; /* this context cannot run the path */
            return false;
        }
        d.engine = DG_FLUID2D_ENGINE_CPU;
        d.threads = 1;
        FUZZ_CHECK(dg_fluid2d_create(NULL, &d, &g_f2[path].cpu) == DG_OK, "fluid2d CPU: %s", dg_last_error());
        dg_fluid2d_info info;
        dg_fluid2d_get_info(g_f2[path].gpu, &info);
        snprintf(g_f2[path].name, sizeof g_f2[path].name, "fluid2d %s %s", k_f2_paths[path].es2 ? "es2" : "es3",
                 info.path);
    }
    if (!g_f2[path].gpu) return false;
    context_for(k_f2_paths[path].es2);
    return true;
}

static bool f2_compare(int path, bool compare) {
    dg_fluid2d_fixed_ranges ranges = {512, 256, 8}; /* the documented defaults */
    bool fixed = k_f2_paths[path].storage == DG_FLUID2D_STORAGE_FIXED8;
    bool half = k_f2_paths[path].storage == DG_FLUID2D_STORAGE_HALF;
    float hr = half ? 65504.0f : 0.0f; /* the largest half float */
    const field_check checks[] = {{DG_FLUID2D_VELOCITY_FACES, 2, "velocity", fixed ? ranges.velocity : hr, true, fixed},
                                  {DG_FLUID2D_PRESSURE, 1, "pressure", fixed ? ranges.pressure : hr, true, fixed},
                                  {DG_FLUID2D_DYE, 3, "dye", fixed ? ranges.scalar : hr, half, fixed},
                                  {DG_FLUID2D_TEMPERATURE, 1, "temperature", fixed ? ranges.scalar : hr, half, fixed},
                                  {DG_FLUID2D_FUEL, 1, "fuel", fixed ? ranges.scalar : hr, half, fixed}};
    enum { FIELDS = sizeof checks / sizeof checks[0] };
    static float a[FIELDS][3 * F2_CELLS], b[FIELDS][3 * F2_CELLS];
    bool inside = true;
    /* every field's range first: a pressure past its fixed8 range changed
     * the velocity the same step made (fixed8_pressure_saturates) */
    for (size_t k = 0; k < FIELDS; ++k) {
        size_t n = (size_t)checks[k].components * F2_CELLS;
        FUZZ_CHECK(dg_fluid2d_read(g_f2[path].cpu, checks[k].field, a[k], n) == DG_OK, "read: %s", dg_last_error());
        FUZZ_CHECK(dg_fluid2d_read(g_f2[path].gpu, checks[k].field, b[k], n) == DG_OK, "read: %s", dg_last_error());
        inside &= compare_fields(g_f2[path].name, &checks[k], a[k], b[k], n, k_f2_paths[path].tol, false);
    }
    for (size_t k = 0; k < FIELDS && compare && inside; ++k)
        compare_fields(g_f2[path].name, &checks[k], a[k], b[k], (size_t)checks[k].components * F2_CELLS,
                       k_f2_paths[path].tol, true);
    return inside;
}

static void f2_params(reader *r, dg_fluid2d_params *p) {
    int what = rd_u8(r) % 14;
    float x = rd_float(r);
    switch (what) {
    case 0: p->vorticity = x; break;
    case 1: p->buoyancy_temperature = x; break;
    case 2: p->buoyancy_density = x; break;
    case 3: p->gravity = (dg_vec2){x, rd_float(r)}; break;
    case 4: p->velocity_dissipation = x; break;
    case 5: p->dye_dissipation = x, p->temperature_dissipation = rd_float(r); break;
    case 6: p->burn_rate = x, p->burn_heat = rd_float(r); break;
    case 7: p->ignition_temperature = x, p->burn_smoke = rd_float(r); break;
    case 8: p->iterations = 1 + rd_u8(r) % 40; break;
    case 9: p->pressure = (rd_u8(r) & 1) ? DG_FLUID2D_PRESSURE_MULTIGRID : DG_FLUID2D_PRESSURE_JACOBI; break;
    case 10: p->advection = (rd_u8(r) & 1) ? DG_FLUID2D_ADVECT_MACCORMACK : DG_FLUID2D_ADVECT_SEMI_LAGRANGIAN; break;
    case 11: p->open_edges = rd_u8(r) & 0xf; break;
    case 12: p->fuel_dissipation = x; break;
    default: p->smoke_color = dg_v3(x, rd_float(r), rd_float(r)); break;
    }
}

static void run_fluid2d(reader *r, int path) {
    dg_fluid2d *cpu = g_f2[path].cpu, *gpu = g_f2[path].gpu;
    const char *name = g_f2[path].name;
    memset(g_half_peak, 0, sizeof g_half_peak), g_half_pressure_peak = 0, g_float_pressure_peak = 0;
    FUZZ_CHECK(dg_fluid2d_clear(cpu) == DG_OK && dg_fluid2d_clear(gpu) == DG_OK, "clear: %s", dg_last_error());
    dg_fluid2d_params params = {0};
    FUZZ_CHECK(dg_fluid2d_set_params(cpu, &params) == DG_OK && dg_fluid2d_set_params(gpu, &params) == DG_OK,
               "default params: %s", dg_last_error());
    FUZZ_CHECK(dg_fluid2d_set_obstacles(cpu, NULL, NULL) == DG_OK && dg_fluid2d_set_obstacles(gpu, NULL, NULL) == DG_OK,
               "no obstacles: %s", dg_last_error());
    bool compare = true;
    int steps = 0;
    for (int op = 0; op < 32 && rd_more(r) && steps < 6; ++op) {
        switch (rd_u8(r) % 6) {
        case 0: {
            dg_fluid2d_splat_desc s = {.position = {rd_coord(r, F2_W), rd_coord(r, F2_H)}, .radius = rd_float(r)};
            s.velocity = (dg_vec2){rd_float(r), rd_float(r)};
            s.dye = dg_v3(rd_float(r), rd_float(r), rd_float(r));
            s.temperature = rd_float(r);
            s.fuel = rd_float(r);
            check_same_result(name, "splat", dg_fluid2d_splat(cpu, &s), dg_fluid2d_splat(gpu, &s));
            const float amounts2[] = {s.velocity.x, s.velocity.y, s.dye.x, s.dye.y, s.dye.z, s.temperature, s.fuel};
            compare = compare && half_amounts_ok(k_f2_paths[path].storage == DG_FLUID2D_STORAGE_HALF, amounts2, 7);
            break;
        }
        case 1: {
            float dt = rd_float(r);
            dg_result a = dg_fluid2d_step(cpu, dt), b = dg_fluid2d_step(gpu, dt);
            check_same_result(name, "step", a, b);
            if (a == DG_OK && b == DG_OK) compare = f2_compare(path, compare) && compare, ++steps;
            break;
        }
        case 2: {
            dg_fluid2d_params before = params;
            f2_params(r, &params);
            dg_result a = dg_fluid2d_set_params(cpu, &params), b = dg_fluid2d_set_params(gpu, &params);
            check_same_result(name, "set_params", a, b);
            if (gpu_unsupported(a, b)) dg_fluid2d_set_params(cpu, &before), a = DG_ERR_UNSUPPORTED;
            if (a != DG_OK) dg_fluid2d_get_params(cpu, &params); /* keep what the engines hold */
            break;
        }
        case 3: {
            /* a cube moved, scaled and put in perspective in clip space: w
             * near 0 or negative puts it across the eye plane */
            dg_vec3 t0 = dg_v3(rd_float(r) * 0.1f, rd_float(r) * 0.1f, 0), t1 = dg_v3(rd_coord(r, 2) - 1, rd_coord(r, 2) - 1, 0);
            float s = rd_float(r);
            dg_mat4 prev = dg_mat4_mul(dg_mat4_translate(t0), dg_mat4_scale(dg_v3(0.4f, 0.4f, 0.4f)));
            dg_mat4 cur = dg_mat4_mul(dg_mat4_translate(t1), dg_mat4_scale(dg_v3(s, s, 0.5f)));
            cur.m[11] = rd_float(r) * 0.01f; /* w gains z: perspective */
            float dt = rd_float(r);
            if (!f2_mesh_in_known_domain(&prev, &cur, dt)) break;
            dg_result a = dg_fluid2d_inject_mesh(cpu, &g_cube, prev, cur, dt), b = dg_fluid2d_inject_mesh(gpu, &g_cube, prev, cur, dt);
            check_same_result(name, "inject_mesh", a, b);
            break;
        }
        case 4: {
            static uint8_t solid[F2_CELLS];
            static float vel[2 * F2_CELLS];
            int x0 = rd_u8(r) % F2_W, y0 = rd_u8(r) % F2_H, x1 = x0 + rd_u8(r) % 4, y1 = y0 + rd_u8(r) % 4;
            float vx = rd_float(r), vy = rd_float(r);
            for (int j = 0; j < F2_H; ++j)
                for (int i = 0; i < F2_W; ++i) {
                    solid[i + F2_W * j] = i >= x0 && i <= x1 && j >= y0 && j <= y1;
                    vel[2 * (i + F2_W * j)] = vx, vel[2 * (i + F2_W * j) + 1] = vy;
                }
            bool moving = rd_u8(r) & 1;
            check_same_result(name, "set_obstacles", dg_fluid2d_set_obstacles(cpu, solid, moving ? vel : NULL),
                              dg_fluid2d_set_obstacles(gpu, solid, moving ? vel : NULL));
            break;
        }
        default: {
            static const dg_fluid2d_field fields[] = {DG_FLUID2D_VELOCITY, DG_FLUID2D_VELOCITY_FACES, DG_FLUID2D_PRESSURE,
                                                      DG_FLUID2D_DYE, DG_FLUID2D_TEMPERATURE, DG_FLUID2D_FUEL};
            static float data[3 * F2_CELLS];
            dg_fluid2d_field field = fields[rd_u8(r) % 6];
            float base = rd_float(r), ramp = rd_float(r) * 1e-2f;
            size_t n = (size_t)dg_fluid2d_field_components(field) * F2_CELLS;
            for (size_t i = 0; i < n; ++i) data[i] = base + ramp * (float)(i % 7);
            dg_result a = dg_fluid2d_write(cpu, field, data, n), b = dg_fluid2d_write(gpu, field, data, n);
            check_same_result(name, "write", a, b);
            if (a == DG_OK && b == DG_OK) compare = f2_compare(path, compare) && compare;
            break;
        }
        }
    }
    /* splats and meshes still queued would go into the next input's first
     * step: a short step takes them now, the next input clears the fields */
    dg_fluid2d_step(cpu, 1e-3f);
    dg_fluid2d_step(gpu, 1e-3f);
}

/* ---- fluid3d ------------------------------------------------------------ */

enum { F3_W = 6, F3_H = 5, F3_D = 4, F3_CELLS = F3_W * F3_H * F3_D };

static const struct {
    int es2;
    dg_fluid3d_storage storage;
    dg_fluid3d_format format;
    double tol;
} k_f3_paths[] = {{0, DG_FLUID3D_STORAGE_TEXTURE_3D, DG_FLUID3D_FORMAT_FLOAT32, 1e-4},
                  {0, DG_FLUID3D_STORAGE_ATLAS, DG_FLUID3D_FORMAT_FLOAT32, 1e-4},
                  {0, DG_FLUID3D_STORAGE_TEXTURE_3D, DG_FLUID3D_FORMAT_HALF, 5e-2},
                  {1, DG_FLUID3D_STORAGE_ATLAS, DG_FLUID3D_FORMAT_HALF, 5e-2}};
#define F3_PATHS ((int)(sizeof k_f3_paths / sizeof k_f3_paths[0]))

static struct {
    bool tried;
    dg_fluid3d *cpu, *gpu;
    char name[128];
} g_f3[F3_PATHS];

static bool f3_get(int path) {
    if (!g_f3[path].tried) {
        g_f3[path].tried = true;
        dg_context *ctx = context_for(k_f3_paths[path].es2);
        if (!ctx) return false;
        dg_fluid3d_desc d = {.width = F3_W, .height = F3_H, .depth = F3_D, .engine = DG_FLUID3D_ENGINE_GPU,
                             .storage = k_f3_paths[path].storage, .format = k_f3_paths[path].format};
        if (dg_fluid3d_create(ctx, &d, &g_f3[path].gpu) != DG_OK) {
            g_f3[path].gpu = NULL;
            return false;
        }
        d.engine = DG_FLUID3D_ENGINE_CPU;
        d.storage = DG_FLUID3D_STORAGE_AUTO;
        d.format = DG_FLUID3D_FORMAT_AUTO;
        d.threads = 1;
        FUZZ_CHECK(dg_fluid3d_create(NULL, &d, &g_f3[path].cpu) == DG_OK, "fluid3d CPU: %s", dg_last_error());
        dg_fluid3d_info info;
        dg_fluid3d_get_info(g_f3[path].gpu, &info);
        snprintf(g_f3[path].name, sizeof g_f3[path].name, "fluid3d %s %s", k_f3_paths[path].es2 ? "es2" : "es3",
                 info.path);
    }
    if (!g_f3[path].gpu) return false;
    context_for(k_f3_paths[path].es2);
    return true;
}

static bool f3_compare(int path, bool compare) {
    float hr = k_f3_paths[path].format == DG_FLUID3D_FORMAT_HALF ? 65504.0f : 0.0f; /* the largest half float */
    const field_check checks[] = {{DG_FLUID3D_VELOCITY_FACES, 3, "velocity", hr, true, false},
                                  {DG_FLUID3D_PRESSURE, 1, "pressure", hr, true, false},
                                  {DG_FLUID3D_DENSITY, 1, "density", hr, true, false},
                                  {DG_FLUID3D_TEMPERATURE, 1, "temperature", hr, true, false},
                                  {DG_FLUID3D_FUEL, 1, "fuel", hr, true, false}};
    enum { FIELDS = sizeof checks / sizeof checks[0] };
    static float a[FIELDS][3 * F3_CELLS], b[FIELDS][3 * F3_CELLS];
    bool inside = true;
    for (size_t k = 0; k < FIELDS; ++k) { /* every field's range first, as in fluid2d */
        size_t n = (size_t)checks[k].components * F3_CELLS;
        FUZZ_CHECK(dg_fluid3d_read(g_f3[path].cpu, checks[k].field, a[k], n) == DG_OK, "read: %s", dg_last_error());
        FUZZ_CHECK(dg_fluid3d_read(g_f3[path].gpu, checks[k].field, b[k], n) == DG_OK, "read: %s", dg_last_error());
        inside &= compare_fields(g_f3[path].name, &checks[k], a[k], b[k], n, k_f3_paths[path].tol, false);
    }
    for (size_t k = 0; k < FIELDS && compare && inside; ++k)
        compare_fields(g_f3[path].name, &checks[k], a[k], b[k], (size_t)checks[k].components * F3_CELLS,
                       k_f3_paths[path].tol, true);
    return inside;
}

static void f3_params(reader *r, dg_fluid3d_params *p) {
    int what = rd_u8(r) % 12;
    float x = rd_float(r);
    switch (what) {
    case 0: p->vorticity = x; break;
    case 1: p->buoyancy_temperature = x; break;
    case 2: p->buoyancy_density = x; break;
    case 3: p->gravity = dg_v3(x, rd_float(r), rd_float(r)); break;
    case 4: p->velocity_dissipation = x; break;
    case 5: p->density_dissipation = x, p->temperature_dissipation = rd_float(r); break;
    case 6: p->burn_rate = x, p->burn_heat = rd_float(r); break;
    case 7: p->ignition_temperature = x, p->burn_smoke = rd_float(r); break;
    case 8: p->iterations = 1 + rd_u8(r) % 40; break;
    case 9: p->pressure = (rd_u8(r) & 1) ? DG_FLUID3D_PRESSURE_MULTIGRID : DG_FLUID3D_PRESSURE_JACOBI; break;
    case 10: p->advection = (rd_u8(r) & 1) ? DG_FLUID3D_ADVECT_MACCORMACK : DG_FLUID3D_ADVECT_SEMI_LAGRANGIAN; break;
    default: p->open_faces = rd_u8(r) & 0x3f; break;
    }
}

static void run_fluid3d(reader *r, int path) {
    dg_fluid3d *cpu = g_f3[path].cpu, *gpu = g_f3[path].gpu;
    const char *name = g_f3[path].name;
    memset(g_half_peak, 0, sizeof g_half_peak), g_half_pressure_peak = 0, g_float_pressure_peak = 0;
    FUZZ_CHECK(dg_fluid3d_clear(cpu) == DG_OK && dg_fluid3d_clear(gpu) == DG_OK, "clear: %s", dg_last_error());
    dg_fluid3d_params params = {0};
    FUZZ_CHECK(dg_fluid3d_set_params(cpu, &params) == DG_OK && dg_fluid3d_set_params(gpu, &params) == DG_OK,
               "default params: %s", dg_last_error());
    FUZZ_CHECK(dg_fluid3d_set_obstacles(cpu, NULL, NULL) == DG_OK && dg_fluid3d_set_obstacles(gpu, NULL, NULL) == DG_OK,
               "no obstacles: %s", dg_last_error());
    int steps = 0;
    bool compare = true;
    for (int op = 0; op < 24 && rd_more(r) && steps < 4; ++op) {
        switch (rd_u8(r) % 5) {
        case 0: {
            dg_fluid3d_splat_desc s = {.position = dg_v3(rd_coord(r, F3_W), rd_coord(r, F3_H), rd_coord(r, F3_D)),
                                       .radius = rd_float(r)};
            s.velocity = dg_v3(rd_float(r), rd_float(r), rd_float(r));
            s.density = rd_float(r);
            s.temperature = rd_float(r);
            s.fuel = rd_float(r);
            check_same_result(name, "splat", dg_fluid3d_splat(cpu, &s), dg_fluid3d_splat(gpu, &s));
            const float amounts3[] = {s.velocity.x, s.velocity.y, s.velocity.z, s.density, s.temperature, s.fuel};
            compare = compare && half_amounts_ok(k_f3_paths[path].format == DG_FLUID3D_FORMAT_HALF, amounts3, 6);
            break;
        }
        case 1: {
            float dt = rd_float(r);
            dg_result a = dg_fluid3d_step(cpu, dt), b = dg_fluid3d_step(gpu, dt);
            check_same_result(name, "step", a, b);
            if (a == DG_OK && b == DG_OK) compare = f3_compare(path, compare) && compare, ++steps;
            break;
        }
        case 2: {
            dg_fluid3d_params before = params;
            f3_params(r, &params);
            dg_result a = dg_fluid3d_set_params(cpu, &params), b = dg_fluid3d_set_params(gpu, &params);
            check_same_result(name, "set_params", a, b);
            if (gpu_unsupported(a, b)) dg_fluid3d_set_params(cpu, &before), a = DG_ERR_UNSUPPORTED;
            if (a != DG_OK) dg_fluid3d_get_params(cpu, &params);
            break;
        }
        case 3: {
            /* model -> grid space: the cube moved and scaled within and
             * beyond the grid */
            dg_vec3 t0 = dg_v3(rd_coord(r, F3_W), rd_coord(r, F3_H), rd_coord(r, F3_D));
            dg_vec3 t1 = dg_v3(rd_coord(r, F3_W), rd_coord(r, F3_H), rd_coord(r, F3_D));
            float s = rd_float(r), dt = rd_float(r);
            dg_mat4 prev = dg_mat4_mul(dg_mat4_translate(t0), dg_mat4_scale(dg_v3(2, 2, 2)));
            dg_mat4 cur = dg_mat4_mul(dg_mat4_translate(t1), dg_mat4_scale(dg_v3(s, s, s)));
            check_same_result(name, "inject_mesh", dg_fluid3d_inject_mesh(cpu, &g_cube, prev, cur, dt),
                              dg_fluid3d_inject_mesh(gpu, &g_cube, prev, cur, dt));
            break;
        }
        default: {
            static const dg_fluid3d_field fields[] = {DG_FLUID3D_VELOCITY, DG_FLUID3D_VELOCITY_FACES, DG_FLUID3D_PRESSURE,
                                                      DG_FLUID3D_DENSITY, DG_FLUID3D_TEMPERATURE, DG_FLUID3D_FUEL};
            static float data[3 * F3_CELLS];
            dg_fluid3d_field field = fields[rd_u8(r) % 6];
            float base = rd_float(r), ramp = rd_float(r) * 1e-2f;
            size_t n = (size_t)dg_fluid3d_field_components(field) * F3_CELLS;
            for (size_t i = 0; i < n; ++i) data[i] = base + ramp * (float)(i % 7);
            dg_result a = dg_fluid3d_write(cpu, field, data, n), b = dg_fluid3d_write(gpu, field, data, n);
            check_same_result(name, "write", a, b);
            if (a == DG_OK && b == DG_OK) compare = f3_compare(path, compare) && compare;
            break;
        }
        }
    }
    dg_fluid3d_step(cpu, 1e-3f); /* what is still queued, as in fluid2d */
    dg_fluid3d_step(gpu, 1e-3f);
}

/* ---- Entry -------------------------------------------------------------- */

int LLVMFuzzerInitialize(int *argc, char ***argv) {
    (void)argc, (void)argv;
    fuzz_quiet_log(); /* refusals are expected */
    /* llvmpipe on one thread: the grids here are a few dozen cells, and
     * its worker threads' hand-offs cost more than they share (400
     * executions from the seeds: 3.4-4.4 s of CPU against 4.1-6.6 s with
     * two threads). Set before the first context; an LP_NUM_THREADS given
     * wins. */
    setenv("LP_NUM_THREADS", "0", 0);
    const char *open = getenv("FUZZ_FLUID_OPEN");
    g_open_classes = open && open[0] == '1';
    FUZZ_CHECK(dg_mesh_data_cube(1.0f, &g_cube) == DG_OK, "cube: %s", dg_last_error());
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    reader r = {data, size};
    uint8_t head = rd_u8(&r);
    if (head & 0x80) {
        int path = (head & 0x7f) % F3_PATHS;
        if (f3_get(path)) run_fluid3d(&r, path);
    } else {
        int path = head % F2_PATHS;
        if (f2_get(path)) run_fluid2d(&r, path);
    }
    return 0;
}
