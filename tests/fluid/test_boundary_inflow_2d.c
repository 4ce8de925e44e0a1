/* fluid2d inflow edges (dmgl/fluid_boundary.h) against a balance the test
 * works out itself.
 *
 * 1. Filling: one edge is an inflow of speed U carrying dye of density RHO
 *    (in each of R, G, B) into an empty box whose opposite edge is open.
 *    Until the dye front reaches the far edge (U t < length), the dye
 *    inside must grow at U * L * RHO per second (L = the inflow edge's
 *    length in cells), and the flow must be the uniform U the inflow sets
 *    (the projection's potential flow between an inflow and an open edge).
 *    Run through the left and the bottom edge (both velocity components),
 *    semi-Lagrangian, and through the bottom edge with MacCormack, whose
 *    bound is the scheme's: without any inflow, a block of dye carried by
 *    the same uniform flow gains 1.9 % in 10 steps and lags 0.43 cells
 *    (semi-Lagrangian: 1.5e-5, on time), so the MacCormack fill is 3.5 %
 *    short of the balance on both engines.
 * 2. Clean inflow through an open edge: the box starts full of dye (1), the
 *    right edge draws it out at speed U (an inflow of speed -U) and the left
 *    edge is open: what enters there is ambient air, so the dye inside falls
 *    at U * L per second and the first column holds next to none.
 * 3. Refusals: an inflow into a closed box, an edge both open and an
 *    inflow, dye or heat with no speed, a non-finite speed; balanced
 *    inflows need no open edge; the simulation stays usable.
 * The GPU run (es2, es3) also checks that both engines agree, and (4) does
 * so for the left inflow on each storage the context renders (float32,
 * half, fixed point; Jacobi, which FIXED8 has) in one band and in the
 * banded layout of llvmpipe (4 bands, manual bilinear filtering).
 *
 * CPU engine (no --profile, label cpu) and GPU engine (es2, es3). */
#include "f2_util.h"
#include "fluid/fluid2d_gpu.h"

#include <stdio.h>

dg_context *dgt_context(int w, int h);

static dg_context *g_ctx; /* NULL: CPU engine */
static const char *g_name = "cpu";
static float g_loose = 1.0f; /* half-float storage (ES 2): bounds x10 */

enum { LONG = 40, SHORT = 20, FILL_STEPS = 25 };
static const float DT = 0.1f, U = 4.0f, RHO = 0.5f;

typedef struct inflow_case {
    int edge;  /* inflow edge: 0 left, 2 bottom */
    bool maccormack;
    int w, h;
} inflow_case;

static dg_fluid2d *make(bool gpu, int w, int h, const dg_fluid2d_params *p) {
    dg_fluid2d_desc d = f2_desc(w, h);
    d.params = *p;
    if (gpu) d.engine = DG_FLUID2D_ENGINE_GPU;
    dg_fluid2d *f = NULL;
    DGT_CHECK_OK(dg_fluid2d_create(gpu ? g_ctx : NULL, &d, &f));
    return f;
}

static dg_fluid2d_params fill_params(int edge, bool maccormack) {
    dg_fluid2d_params p;
    memset(&p, 0, sizeof p);
    p.pressure = DG_FLUID2D_PRESSURE_MULTIGRID;
    p.iterations = 4;
    p.advection = maccormack ? DG_FLUID2D_ADVECT_MACCORMACK : DG_FLUID2D_ADVECT_SEMI_LAGRANGIAN;
    p.open_edges = 1u << (edge + 1); /* the opposite edge */
    p.inflow[edge].speed = U;
    p.inflow[edge].density = RHO;
    return p;
}

static double red_sum(const float *dye, size_t n) {
    double s = 0.0;
    for (size_t k = 0; k < n; ++k) s += dye[3 * k];
    return s;
}

/* Case 1 on one engine; the final dye into dye (3 w h floats). */
static void fill(bool gpu, const inflow_case *ic, float *dye) {
    const size_t n = (size_t)ic->w * (size_t)ic->h;
    dg_fluid2d_params p = fill_params(ic->edge, ic->maccormack);
    dg_fluid2d *f = make(gpu, ic->w, ic->h, &p);
    if (!f) return;
    double m5 = 0.0;
    for (int s = 1; s <= FILL_STEPS; ++s) {
        DGT_CHECK_OK(dg_fluid2d_step(f, DT));
        if (s == 5) {
            DGT_CHECK_OK(dg_fluid2d_read(f, DG_FLUID2D_DYE, dye, 3 * n));
            m5 = red_sum(dye, n);
        }
    }
    DGT_CHECK_OK(dg_fluid2d_read(f, DG_FLUID2D_DYE, dye, 3 * n));
    const int length = ic->edge == 0 ? ic->h : ic->w;
    double rate = (red_sum(dye, n) - m5) / ((FILL_STEPS - 5) * DT), want = U * length * RHO;
    float *vel = (float *)calloc(2 * n, sizeof(float));
    DGT_CHECK_OK(dg_fluid2d_read(f, DG_FLUID2D_VELOCITY, vel, 2 * n));
    const float ux = ic->edge == 0 ? U : 0.0f, uy = ic->edge == 0 ? 0.0f : U;
    /* The open edge's own cells (pressure zero, outside air) are left out:
     * their outer face is not projected. */
    double worst = 0.0;
    for (int j = 0; j < ic->h - (ic->edge == 2); ++j)
        for (int i = 0; i < ic->w - (ic->edge == 0); ++i) {
            size_t k = (size_t)j * (size_t)ic->w + (size_t)i;
            double e = fabs(vel[2 * k] - ux) + fabs(vel[2 * k + 1] - uy);
            worst = e > worst ? e : worst;
        }
    const char *what = ic->edge == 0 ? "left inflow" : ic->maccormack ? "bottom inflow, MacCormack" : "bottom inflow";
    printf("%s %s %s: dye grows at %.4f per s, U * L * rho = %.4f (%.2e off); flow off uniform U by %.2e\n", g_name,
           gpu ? "gpu" : "cpu", what, rate, want, fabs(rate / want - 1.0), worst);
    /* semi-Lagrangian: measured 7.8e-6 (CPU, es3 float32), 5.2e-3 (es2 half
     * floats), bound 1e-3, 1e-2 on half floats; MacCormack 3.5e-2 on both
     * engines, bound 5e-2 (the scheme's, see the top). The flow: 3e-4 of U
     * off (CPU, es3), 4.6e-3 (es2). */
    double loose = gpu ? g_loose : 1.0;
    const double bound = ic->maccormack ? 5e-2 : 1e-3 * loose;
    DGT_CHECK_MSG(fabs(rate / want - 1.0) <= bound, "%s %s: the inflow fills at %g per s, not U * L * rho = %g", g_name,
                  what, rate, want);
    DGT_CHECK_MSG(worst <= 1e-3 * U * loose, "%s %s: the flow between the inflow and the open edge is %g off uniform",
                  g_name, what, worst);
    free(vel);
    dg_fluid2d_destroy(f);
}

/* Case 2 on one engine; the final dye into dye. */
static void flush(bool gpu, float *dye) {
    const size_t n = (size_t)LONG * SHORT;
    dg_fluid2d_params p;
    memset(&p, 0, sizeof p);
    p.pressure = DG_FLUID2D_PRESSURE_MULTIGRID;
    p.iterations = 4;
    p.open_edges = DG_FLUID2D_OPEN_LEFT;
    p.inflow[1].speed = -U; /* the right edge draws out */
    dg_fluid2d *f = make(gpu, LONG, SHORT, &p);
    if (!f) return;
    for (size_t k = 0; k < 3 * n; ++k) dye[k] = 1.0f;
    DGT_CHECK_OK(dg_fluid2d_write(f, DG_FLUID2D_DYE, dye, 3 * n));
    double m5 = 0.0;
    for (int s = 1; s <= FILL_STEPS; ++s) {
        DGT_CHECK_OK(dg_fluid2d_step(f, DT));
        if (s == 5) {
            DGT_CHECK_OK(dg_fluid2d_read(f, DG_FLUID2D_DYE, dye, 3 * n));
            m5 = red_sum(dye, n);
        }
    }
    DGT_CHECK_OK(dg_fluid2d_read(f, DG_FLUID2D_DYE, dye, 3 * n));
    double rate = (m5 - red_sum(dye, n)) / ((FILL_STEPS - 5) * DT), want = U * SHORT;
    double first = 0.0;
    for (int j = 0; j < SHORT; ++j) first = fmax(first, dye[3 * (size_t)LONG * (size_t)j]);
    printf("%s %s: air drawn in through the open edge: dye falls at %.4f per s, U * L = %.4f (%.2e off); first "
           "column %.2e\n",
           g_name, gpu ? "gpu" : "cpu", rate, want, fabs(rate / want - 1.0), first);
    DGT_CHECK_MSG(fabs(rate / want - 1.0) <= 5e-3 * (gpu ? g_loose : 1.0f),
                  "%s: the dye falls at %g per s, not U * L = %g", g_name, rate, want);
    DGT_CHECK_MSG(first <= 1e-4 * (gpu ? g_loose : 1.0f), "%s: the air entering the open edge carries dye %g", g_name,
                  first);
    dg_fluid2d_destroy(f);
}

static void refusals(void) {
    dg_fluid2d_params p = fill_params(0, false);
    dg_fluid2d *f = make(g_ctx != NULL, LONG, SHORT, &p);
    if (!f) return;
    dg_fluid2d_params bad = p;
    bad.open_edges = 0;
    DGT_CHECK(dg_fluid2d_set_params(f, &bad) == DG_ERR_INVALID_ARGUMENT);
    printf("%s: %s\n", g_name, dg_last_error());
    DGT_CHECK(strstr(dg_last_error(), "no open edge") != NULL);
    bad = p;
    bad.open_edges |= DG_FLUID2D_OPEN_LEFT;
    DGT_CHECK(dg_fluid2d_set_params(f, &bad) == DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK(strstr(dg_last_error(), "both open and an inflow") != NULL);
    bad = p;
    bad.inflow[2].density = 1.0f;
    DGT_CHECK(dg_fluid2d_set_params(f, &bad) == DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK(strstr(dg_last_error(), "has speed 0") != NULL);
    bad = p;
    bad.inflow[3].temperature = 1.0f;
    DGT_CHECK(dg_fluid2d_set_params(f, &bad) == DG_ERR_INVALID_ARGUMENT);
    bad = p;
    bad.inflow[0].speed = NAN;
    DGT_CHECK(dg_fluid2d_set_params(f, &bad) == DG_ERR_INVALID_ARGUMENT);
    bad = p;
    bad.inflow[0].speed = 2e4f;
    DGT_CHECK(dg_fluid2d_set_params(f, &bad) == DG_ERR_INVALID_ARGUMENT);
    /* refused at creation too */
    bad = p;
    bad.open_edges = 0;
    dg_fluid2d_desc d = f2_desc(LONG, SHORT);
    d.params = bad;
    if (g_ctx) d.engine = DG_FLUID2D_ENGINE_GPU;
    dg_fluid2d *g = NULL;
    DGT_CHECK(dg_fluid2d_create(g_ctx, &d, &g) == DG_ERR_INVALID_ARGUMENT && g == NULL);
    /* balanced inflows need no open edge: a wind tunnel from bottom to top
     * (lengths equal), or left to right */
    bad = p;
    memset(bad.inflow, 0, sizeof bad.inflow);
    bad.open_edges = 0;
    bad.inflow[2].speed = 2.0f;
    bad.inflow[3].speed = -2.0f;
    DGT_CHECK_OK(dg_fluid2d_set_params(f, &bad));
    DGT_CHECK_OK(dg_fluid2d_step(f, DT));
    dg_fluid2d_params back;
    DGT_CHECK_OK(dg_fluid2d_get_params(f, &back));
    DGT_CHECK(back.inflow[2].speed == 2.0f && back.inflow[0].speed == 0.0f);
    /* the failed calls kept the simulation usable */
    float *vel = f2_read(f, DG_FLUID2D_VELOCITY);
    bool finite = true;
    for (size_t k = 0; k < 2 * (size_t)LONG * SHORT; ++k) finite &= isfinite(vel[k]) != 0;
    DGT_CHECK(finite);
    free(vel);
    dg_fluid2d_destroy(f);
}

static void agree(const float *a, const float *b, size_t n, const char *what, float tol) {
    float e = 0.0f;
    for (size_t k = 0; k < n; ++k) e = fmaxf(e, fabsf(a[k] - b[k]));
    printf("%s %s: GPU engine %.2e off the CPU engine\n", g_name, what, (double)e);
    DGT_CHECK_MSG(e <= tol, "%s %s: the GPU engine differs from the CPU engine by %g (tolerance %g)", g_name, what, e,
                  tol);
}

/* Case 4: the left inflow on one storage and layout against the CPU engine. */
static void layout(dg_fluid2d_storage storage, int bands, float tol) {
    const size_t n = (size_t)LONG * SHORT;
    dg_fluid2d_params p = fill_params(0, false);
    p.pressure = DG_FLUID2D_PRESSURE_JACOBI;
    p.iterations = 60;
    p.inflow[0].temperature = 0.25f;
    float *a = (float *)calloc(4 * n, sizeof(float)), *b = (float *)calloc(4 * n, sizeof(float));
    for (int e = 0; e < 2; ++e) {
        dg_fluid2d_desc d = f2_desc(LONG, SHORT);
        d.params = p;
        if (e) {
            d.engine = DG_FLUID2D_ENGINE_GPU;
            d.storage = storage;
            dgi_f2_gpu_force_manual_filter = bands > 1;
            dgi_f2_gpu_bands = bands;
        }
        dg_fluid2d *f = NULL;
        dg_result r = dg_fluid2d_create(e ? g_ctx : NULL, &d, &f);
        dgi_f2_gpu_force_manual_filter = false;
        dgi_f2_gpu_bands = 0;
        DGT_CHECK_MSG(r == DG_OK, "create %s bands %d: %s", dg_fluid2d_storage_name(storage), bands, dg_last_error());
        if (!f) break;
        for (int s = 0; s < FILL_STEPS; ++s) DGT_CHECK_OK(dg_fluid2d_step(f, DT));
        float *out = e ? b : a;
        DGT_CHECK_OK(dg_fluid2d_read(f, DG_FLUID2D_DYE, out, 3 * n));
        DGT_CHECK_OK(dg_fluid2d_read(f, DG_FLUID2D_TEMPERATURE, out + 3 * n, n));
        dg_fluid2d_destroy(f);
    }
    char what[64];
    snprintf(what, sizeof what, "%s, %d band%s", dg_fluid2d_storage_name(storage), bands, bands > 1 ? "s" : "");
    agree(a, b, 4 * n, what, tol);
    free(a);
    free(b);
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    enum { CASES = 3 };
    const inflow_case cases[CASES] = {{0, false, LONG, SHORT}, {2, false, SHORT, LONG}, {2, true, SHORT, LONG}};
    const char *const names[CASES] = {"left inflow", "bottom inflow", "bottom inflow, MacCormack"};
    const size_t n3 = 3 * (size_t)LONG * SHORT;
    float *cpu = (float *)calloc(n3, sizeof(float)), *gpu = (float *)calloc(n3, sizeof(float));
    if (!dgt_profile_name()) {
        for (int c = 0; c < CASES; ++c) fill(false, &cases[c], cpu);
        flush(false, cpu);
        refusals();
    } else if ((g_ctx = dgt_context(16, 16)) != NULL) {
        g_name = dgt_profile_name();
        const dg_caps *caps = dg_context_caps(g_ctx);
        if (caps->float_render || (caps->half_float_render && caps->half_float_texture)) {
            /* float32 storage: 1e-4 of the values (measured 1.8e-7); half
             * floats (ES 2): 3e-2 (measured 2.9e-3, 4.5e-3) */
            float tol = caps->float_render ? 1e-4f : 3e-2f;
            g_loose = caps->float_render ? 1.0f : 10.0f;
            for (int c = 0; c < CASES; ++c) {
                fill(false, &cases[c], cpu);
                fill(true, &cases[c], gpu);
                agree(cpu, gpu, n3, names[c], tol);
            }
            flush(false, cpu);
            flush(true, gpu);
            agree(cpu, gpu, n3, "clean inflow", tol);
            refusals();
            for (int bands = 1; bands <= 4; bands += 3) {
                /* dye and temperature: float32 1e-4 (measured 2.1e-7), half
                 * 3e-2 (1.2e-2), fixed point 3e-2 (2.1e-3) */
                if (caps->float_render) layout(DG_FLUID2D_STORAGE_FLOAT32, bands, 1e-4f);
                if (caps->half_float_render && caps->half_float_texture) layout(DG_FLUID2D_STORAGE_HALF, bands, 3e-2f);
                layout(DG_FLUID2D_STORAGE_FIXED8, bands, 3e-2f);
            }
        } else {
            printf("no float render targets on %s: nothing to run the GPU engine on\n", g_name);
        }
        dg_context_destroy(g_ctx);
    }
    free(cpu);
    free(gpu);
    return dgt_end();
}
