/* The 2D flame has no two-step pulse ("onion rings", issue 15): with the
 * gallery's fluid2d_fire settings (tools/scenes/fluid2d.c, 128x128), the
 * temperature on the flame axis, 37..53 cells above the burner (where the
 * flame's cap rises through in steps 10..50), sampled over consecutive
 * steps, must not alternate high/low from one step to the next. The measure
 * is the sum of |T[n] - (T[n-1] + T[n+1]) / 2| (the part of the sequence at
 * the two-step period) relative to the sum of T. The burner is held still
 * (the gallery sways it and adds gusts, which move the flame but are not
 * the pulse looked for).
 * The same code runs on the CPU engine (no --profile, label cpu) and on the
 * GPU engine (--profile es2|es3; float storage where it renders). */
#include "f2_util.h"

#include <stdio.h>

dg_context *dgt_context(int w, int h);

static dg_context *g_ctx; /* NULL: CPU engine */

enum { N = 128, WARM = 10, SAMPLES = 40, ROW0 = 48, ROW1 = 65 };

static void check_flame_axis(const char *name) {
    dg_fluid2d_desc d = dg_fluid2d_desc_default();
    d.width = N;
    d.height = N;
    d.engine = g_ctx ? DG_FLUID2D_ENGINE_GPU : DG_FLUID2D_ENGINE_CPU;
    /* float storage where it renders, else the context's own (half or fixed8 on ES 2.0) */
    if (g_ctx && dg_context_caps(g_ctx)->float_render) d.storage = DG_FLUID2D_STORAGE_FLOAT32;
    d.threads = 1;
    d.params.vorticity = 0.35f;
    d.params.buoyancy_temperature = 30.0f;
    d.params.velocity_dissipation = 0.2f;
    d.params.temperature_dissipation = 3.0f;
    d.params.dye_dissipation = 0.25f;
    d.params.fuel_dissipation = 0.3f;
    d.params.burn_rate = 2.5f;
    d.params.ignition_temperature = 0.25f;
    d.params.burn_heat = 1.0f;
    d.params.burn_smoke = 0.6f;
    d.params.smoke_color = dg_v3(0.32f, 0.3f, 0.28f);
    d.params.open_edges = DG_FLUID2D_OPEN_ALL & ~DG_FLUID2D_OPEN_BOTTOM;
    dg_fluid2d *f = NULL;
    DGT_CHECK_OK(dg_fluid2d_create(g_ctx, &d, &f));
    if (!f) return;
    dg_fluid2d_info info;
    dg_fluid2d_get_info(f, &info);
    printf("%s: %s\n", name, info.path);
    const float dt = 1.0f / 30.0f;
    /* the burner held still (the gallery sways it and adds gusts: those
     * move the flame, not the two-step pulse this looks for) */
    dg_fluid2d_splat_desc sp;
    memset(&sp, 0, sizeof sp);
    sp.position = (dg_vec2){0.5f * N, 0.09f * N};
    sp.radius = 0.045f * N;
    sp.velocity = (dg_vec2){0.0f, 0.15f * N};
    sp.fuel = 0.3f;
    sp.temperature = 0.3f;
    /* T on the axis (mean of the 4 middle columns) in rows ROW0..ROW1-1,
     * where the flame's cap rises through during the samples */
    static double t[ROW1 - ROW0][SAMPLES];
    for (int n = 0; n < WARM + SAMPLES; ++n) {
        DGT_CHECK_OK(dg_fluid2d_splat(f, &sp));
        DGT_CHECK_OK(dg_fluid2d_step(f, dt));
        if (n < WARM) continue;
        float *T = f2_read(f, DG_FLUID2D_TEMPERATURE);
        for (int j = ROW0; j < ROW1; ++j) {
            double s = 0.0;
            for (int i = N / 2 - 2; i < N / 2 + 2; ++i) s += T[(size_t)j * N + (size_t)i];
            t[j - ROW0][n - WARM] = s / 4.0;
        }
        free(T);
    }
    double alt = 0.0, sum = 0.0;
    for (int j = 0; j < ROW1 - ROW0; ++j)
        for (int n = 1; n + 1 < SAMPLES; ++n) {
            alt += fabs(t[j][n] - 0.5 * (t[j][n - 1] + t[j][n + 1]));
            sum += t[j][n];
        }
    const double mean = sum / ((ROW1 - ROW0) * (SAMPLES - 2)), ratio = alt / sum;
    printf("%s: T on the axis in row %d, steps %d..%d:", name, ROW0 + 4, WARM + 20, WARM + 31);
    for (int n = 20; n < 32; ++n) printf(" %.3f", t[4][n]);
    printf("\n%s: rows %d..%d: mean T %.3f, two-step part %.2f %% of it\n", name, ROW0, ROW1 - 1, mean,
           100.0 * ratio);
    DGT_CHECK_MSG(mean > 0.1, "%s: the flame reaches the sampled rows (mean T %.3f, bound > 0.1)", name, mean);
    /* bound 4 %: measured 1.84 % (CPU, es3 float32) and 1.85 % (es2
     * rgba16f); the combustion that took the burned fuel away a step late,
     * from the advected fuel, gave 10.09 % (CPU and es3) */
    DGT_CHECK_MSG(ratio < 0.04, "%s: two-step alternation of T %.2f %% of its mean (bound 4 %%)", name, 100.0 * ratio);
    dg_fluid2d_destroy(f);
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    if (!dgt_profile_name()) {
        check_flame_axis("cpu");
        return dgt_end();
    }
    g_ctx = dgt_context(16, 16);
    if (!g_ctx) return dgt_end();
    check_flame_axis(dgt_profile_name());
    dg_context_destroy(g_ctx);
    return dgt_end();
}
