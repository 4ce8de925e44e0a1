/* fluid2d GPU engine against the CPU engine: the same inputs, K steps,
 * every field compared within a tolerance set by the storage precision;
 * on each storage path the context offers (float, half, forced 16-bit
 * fixed point), with the manual bilinear fallback forced, and in the plain
 * and the banded field layouts. */
#include "f2_util.h"
#include "fluid/fluid2d_gpu.h"

#include <stdio.h>

dg_context *dgt_context(int w, int h);

typedef struct scenario {
    const char *name;
    dg_fluid2d_params params;
    bool obstacles, mesh;
    int steps;
} scenario;

static void drive(dg_fluid2d *f, const scenario *sc, int n, int step) {
    dg_fluid2d_splat_desc s;
    memset(&s, 0, sizeof s);
    s.position = (dg_vec2){0.3f * n + 0.02f * n * (float)(step % 5), 0.25f * n};
    s.radius = 0.08f * n;
    s.velocity = (dg_vec2){8.0f, 25.0f};
    s.dye = dg_v3(0.8f, 0.5f, 0.2f);
    s.temperature = 0.6f;
    s.fuel = sc->params.burn_rate > 0 ? 0.5f : 0.0f;
    DGT_CHECK_OK(dg_fluid2d_splat(f, &s));
    if (sc->mesh) {
        dg_mesh_data sq;
        memset(&sq, 0, sizeof sq);
        DGT_CHECK_OK(dg_mesh_data_sphere(0.2f, 12, 8, &sq));
        dg_mat4 prev = dg_mat4_translate(dg_v3(0.3f - 0.02f * step, 0.1f, 0.0f));
        dg_mat4 cur = dg_mat4_translate(dg_v3(0.3f - 0.02f * (step + 1), 0.1f, 0.0f));
        DGT_CHECK_OK(dg_fluid2d_inject_mesh(f, &sq, prev, cur, 1.0f / 30.0f));
        dg_mesh_data_free(&sq);
    }
    DGT_CHECK_OK(dg_fluid2d_step(f, 1.0f / 30.0f));
}

static double g_worst; /* largest relative difference of the current path */
static int g_ran;      /* scenarios the current path ran */

static void compare(const char *what, dg_fluid2d *gpu, dg_fluid2d *cpu, dg_fluid2d_field field, double rel_tol) {
    int w, h;
    dg_fluid2d_size(cpu, &w, &h);
    size_t n = (size_t)w * h * (size_t)dg_fluid2d_field_components(field);
    float *a = f2_read(gpu, field), *b = f2_read(cpu, field);
    double scale = 0, maxd = 0, sumd = 0;
    for (size_t k = 0; k < n; ++k) scale = fmax(scale, fabs(b[k]));
    for (size_t k = 0; k < n; ++k) {
        double d = fabs((double)a[k] - b[k]);
        maxd = fmax(maxd, d);
        sumd += d;
    }
    double mean = sumd / n;
    printf("  %-10s %-12s scale %9.4g max diff %9.3g (%.2e) mean %.3g\n", what,
           field == DG_FLUID2D_VELOCITY_FACES ? "velocity" : field == DG_FLUID2D_PRESSURE ? "pressure"
           : field == DG_FLUID2D_DYE ? "dye" : field == DG_FLUID2D_TEMPERATURE ? "temperature" : "fuel",
           scale, maxd, scale > 0 ? maxd / scale : 0, mean);
    DGT_CHECK_MSG(maxd <= rel_tol * fmax(scale, 1e-3), "%s field %d: max difference %g > %g x %g", what, (int)field, maxd,
                  rel_tol, scale);
    if (scale > 0 && maxd / scale > g_worst) g_worst = maxd / scale;
    free(a);
    free(b);
}

/* The simulation pair of one storage path, reused by its scenarios (each
 * starts from cleared fields, its own parameters and obstacles), so that
 * every shader variant is compiled once per path. */
typedef struct pair {
    dg_fluid2d *cpu, *gpu;
} pair;

#define N 32

static bool open_pair(dg_context *ctx, dg_fluid2d_storage storage, bool manual, int bands, pair *pr) {
    memset(pr, 0, sizeof *pr);
    dg_fluid2d_desc d = f2_desc(N, N);
    DGT_CHECK_OK(dg_fluid2d_create(NULL, &d, &pr->cpu));
    d.engine = DG_FLUID2D_ENGINE_GPU;
    d.storage = storage;
    dgi_f2_gpu_force_manual_filter = manual;
    dgi_f2_gpu_bands = bands;
    dg_result r = dg_fluid2d_create(ctx, &d, &pr->gpu);
    dgi_f2_gpu_force_manual_filter = false;
    dgi_f2_gpu_bands = 0;
    const dg_caps *caps = dg_context_caps(ctx);
    if ((storage == DG_FLUID2D_STORAGE_FLOAT32 && !caps->float_render) ||
        (storage == DG_FLUID2D_STORAGE_HALF && !caps->half_float_render)) {
        /* ES 2.0 has no RGBA32F render targets: a clear error, not a wrong picture */
        DGT_CHECK_ERR(r, DG_ERR_UNSUPPORTED);
        DGT_CHECK(strstr(dg_last_error(), "storage needs") != NULL);
        dg_fluid2d_destroy(pr->cpu);
        pr->cpu = NULL;
        return false;
    }
    DGT_CHECK_OK(r);
    return pr->cpu && pr->gpu;
}

static void close_pair(pair *pr) {
    dg_fluid2d_destroy(pr->gpu);
    dg_fluid2d_destroy(pr->cpu);
}

static void run(pair *pr, const scenario *sc, dg_fluid2d_storage storage, double tol) {
    const int n = N;
    dg_fluid2d *cpu = pr->cpu, *gpu = pr->gpu;
    if (storage == DG_FLUID2D_STORAGE_FIXED8 && sc->params.pressure == DG_FLUID2D_PRESSURE_MULTIGRID) {
        /* documented: the fixed-point path has no multigrid */
        DGT_CHECK_ERR(dg_fluid2d_set_params(gpu, &sc->params), DG_ERR_UNSUPPORTED);
        return;
    }
    DGT_CHECK_OK(dg_fluid2d_set_params(cpu, &sc->params));
    DGT_CHECK_OK(dg_fluid2d_set_params(gpu, &sc->params));
    DGT_CHECK_OK(dg_fluid2d_clear(cpu));
    DGT_CHECK_OK(dg_fluid2d_clear(gpu));
    g_ran++;
    dg_fluid2d_info info;
    dg_fluid2d_get_info(gpu, &info);
    printf("%s on %s:\n", sc->name, info.path);
    if (sc->obstacles) {
        uint8_t *m = calloc((size_t)n * n, 1);
        float *v = calloc(2 * (size_t)n * n, sizeof(float));
        for (int j = 12; j < 18; ++j)
            for (int i = 18; i < 22; ++i) {
                m[j * n + i] = 1;
                v[2 * (j * n + i) + 1] = 3.0f;
            }
        DGT_CHECK_OK(dg_fluid2d_set_obstacles(cpu, m, v));
        DGT_CHECK_OK(dg_fluid2d_set_obstacles(gpu, m, v));
        free(m);
        free(v);
    }
    for (int s = 0; s < sc->steps; ++s) {
        drive(cpu, sc, n, s);
        drive(gpu, sc, n, s);
    }
    compare(sc->name, gpu, cpu, DG_FLUID2D_VELOCITY_FACES, tol);
    compare(sc->name, gpu, cpu, DG_FLUID2D_PRESSURE, tol);
    compare(sc->name, gpu, cpu, DG_FLUID2D_DYE, tol);
    compare(sc->name, gpu, cpu, DG_FLUID2D_TEMPERATURE, tol);
    if (sc->params.burn_rate > 0) compare(sc->name, gpu, cpu, DG_FLUID2D_FUEL, tol);
    if (sc->obstacles || sc->mesh) {
        float *a = f2_read(gpu, DG_FLUID2D_OBSTACLE), *b = f2_read(cpu, DG_FLUID2D_OBSTACLE);
        int diff = 0;
        for (int k = 0; k < n * n; ++k) diff += a[k] != b[k];
        DGT_CHECK_MSG(diff <= 2, "%s: %d obstacle cells differ", sc->name, diff);
        free(a);
        free(b);
    }
    DGT_CHECK_OK(dg_fluid2d_set_obstacles(cpu, NULL, NULL));
    DGT_CHECK_OK(dg_fluid2d_set_obstacles(gpu, NULL, NULL));
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    dg_context *ctx = dgt_context(64, 64);
    if (!ctx) return dgt_end();
    scenario sc[6];
    memset(sc, 0, sizeof sc);
    sc[0].name = "smoke";
    sc[0].params.buoyancy_temperature = 20.0f;
    sc[0].params.velocity_dissipation = 0.1f;
    sc[0].steps = 8;
    sc[1] = sc[0];
    sc[1].name = "vorticity";
    sc[1].params.vorticity = 0.4f;
    sc[2] = sc[0];
    sc[2].name = "obstacles";
    sc[2].obstacles = true;
    sc[2].params.open_edges = DG_FLUID2D_OPEN_TOP;
    sc[2].params.iterations = 7; /* the GPU engine fuses sweeps in pairs: an odd count runs a single one too */
    sc[3] = sc[0];
    sc[3].name = "fire+mc";
    sc[3].params.burn_rate = 1.0f;
    sc[3].params.ignition_temperature = 0.3f;
    sc[3].params.advection = DG_FLUID2D_ADVECT_MACCORMACK;
    sc[4] = sc[0];
    sc[4].name = "multigrid";
    sc[4].params.pressure = DG_FLUID2D_PRESSURE_MULTIGRID;
    sc[5] = sc[0];
    sc[5].name = "mesh";
    sc[5].mesh = true;
    /* Tolerances (max difference relative to the field's largest value,
     * after 8 steps of every scenario): float32 storage differs from the
     * CPU by float rounding only, with the texture unit's bilinear filter
     * or the shader's (measured 3e-6; bound 1e-4); half floats round each
     * stored value to 11 significant bits and 16-bit fixed point to
     * range / 65534, and these errors feed back through the steps
     * (measured 1.5e-2 and 7e-3; bound 3e-2). */
    /* Every scenario on the context's own path, in the plain layout with
     * the texture unit's filter (what GPUs run) and in the engine's own
     * choice here (on llvmpipe: bands, test_fluid2d_bands); the other paths
     * with the scenarios that exercise what differs there (each shader
     * variant costs llvmpipe a fraction of a second to compile). Scenario
     * bits: 1 smoke, 2 vorticity, 4 obstacles, 8 fire + MacCormack,
     * 16 multigrid, 32 mesh. Bands: 0 the engine's choice, 1 plain. */
    const dg_caps *caps = dg_context_caps(ctx);
    const dg_fluid2d_storage own = caps->float_render ? DG_FLUID2D_STORAGE_FLOAT32 : DG_FLUID2D_STORAGE_HALF;
    const struct {
        dg_fluid2d_storage storage;
        bool manual;
        int bands;
        double tol;
        unsigned scenarios;
    } paths[] = {{own, false, 1, own == DG_FLUID2D_STORAGE_FLOAT32 ? 1e-4 : 3e-2, 63},
                 {own, false, 0, own == DG_FLUID2D_STORAGE_FLOAT32 ? 1e-4 : 3e-2, 63},
                 {DG_FLUID2D_STORAGE_FLOAT32, true, 1, 1e-4, 1 | 4 | 8},
                 {DG_FLUID2D_STORAGE_HALF, own == DG_FLUID2D_STORAGE_HALF, 0, 3e-2,
                  own == DG_FLUID2D_STORAGE_HALF ? 1 | 8 : 1},
                 {DG_FLUID2D_STORAGE_FIXED8, false, 0, 3e-2, 1 | 4 | 8 | 16 | 32}};
    for (size_t p = 0; p < sizeof paths / sizeof paths[0]; ++p) {
        g_worst = 0;
        g_ran = 0;
        pair pr;
        if (open_pair(ctx, paths[p].storage, paths[p].manual, paths[p].bands, &pr)) {
            for (int k = 0; k < 6; ++k)
                if (paths[p].scenarios & (1u << k)) run(&pr, &sc[k], paths[p].storage, paths[p].tol);
        }
        close_pair(&pr);
        if (g_ran)
            printf("== %s%s%s: worst relative difference %.3g (tolerance %.3g)\n",
                   dg_fluid2d_storage_name(paths[p].storage), paths[p].manual ? " manual" : "",
                   paths[p].bands == 1 ? " plain" : "", g_worst, paths[p].tol);
        else
            printf("== %s: not offered by this context (clear DG_ERR_UNSUPPORTED checked)\n",
                   dg_fluid2d_storage_name(paths[p].storage));
    }
    /* The adaptive solve on the GPU engine: blocks of sweeps until the
     * divergence target is met (read back between blocks). */
    {
        dg_fluid2d_desc d = f2_desc(N, N);
        d.engine = DG_FLUID2D_ENGINE_GPU;
        d.params.adaptive = DG_FLUID2D_ADAPTIVE_DIVERGENCE;
        /* half floats store q with 11 significant bits: a residual below
         * about 0.1 is out of their reach, so half storage gets 0.3 */
        const float target = caps->float_render ? 0.05f : 0.3f;
        d.params.divergence_target = target;
        d.params.iterations = 3000;
        d.params.cold_start = true;
        dg_fluid2d *f = NULL;
        DGT_CHECK_OK(dg_fluid2d_create(ctx, &d, &f));
        if (f) {
            f2_divergent_field(f, 10.0f);
            DGT_CHECK_OK(dg_fluid2d_step(f, 1e-5f));
            dg_fluid2d_divergence dv;
            dg_fluid2d_stats st;
            DGT_CHECK_OK(dg_fluid2d_measure_divergence(f, &dv));
            DGT_CHECK_OK(dg_fluid2d_get_stats(f, &st));
            printf("adaptive on the GPU: %d sweeps, max divergence %.4g (target %.2f)\n", st.iterations, dv.max_abs,
                   target);
            DGT_CHECK(st.iterations < 3000);
            /* the check reads the stored pressure; the gradient pass then
             * stores the velocity, rounding it once more (half: 1e-3 relative) */
            DGT_CHECK(dv.max_abs <= target * 1.2f);
            dg_fluid2d_destroy(f);
        }
    }
    dg_context_destroy(ctx);
    return dgt_end();
}
