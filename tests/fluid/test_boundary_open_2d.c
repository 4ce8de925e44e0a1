/* fluid2d open edges against a balance the test computes itself: a hot
 * smoke source rises through a box with open top and sides.
 *
 * 1. Mass balance: every step the test adds a known Gaussian of dye (read,
 *    add, write: the emitted amount is the sum it wrote), then measures the
 *    dye that crossed the open edges from the read-back face velocities and
 *    the dye of the cells beside them: flux = sum(max(v_out, 0) * dt *
 *    dye_cell) (the upwind flux of a semi-Lagrangian step; inflow through
 *    an open edge brings ambient air, no dye). Emitted must
 *    equal inside + left within the tolerance beside the check, and a
 *    substantial part must have left (else the balance is trivial).
 * 2. Accumulation layer: the dye along the plume axis in the top rows
 *    against the rows below them, bounded (see the bound's comment: a
 *    smaller rise remains); the same run with a closed top must show the
 *    lid's layer far above that bound, so the check can fail.
 *
 * The same code runs on the CPU engine (no --profile, label cpu) and on the
 * GPU engine (--profile es2|es3, float storage). */
#include "f2_util.h"

#include <stdio.h>

dg_context *dgt_context(int w, int h);

static dg_context *g_ctx; /* NULL: CPU engine */
static const char *g_name = "cpu";

enum { N = 64, STEPS = 240 };
static const float DT = 0.05f;

typedef struct plume_result {
    double emitted, inside, left, top_ratio;
} plume_result;

static dg_fluid2d *make(unsigned open) {
    dg_fluid2d_desc d = f2_desc(N, N);
    d.params.pressure = DG_FLUID2D_PRESSURE_MULTIGRID;
    d.params.iterations = 4;
    d.params.buoyancy_temperature = 40.0f;
    d.params.open_edges = open;
    if (g_ctx) {
        d.engine = DG_FLUID2D_ENGINE_GPU;
        d.storage = DG_FLUID2D_STORAGE_FLOAT32;
    }
    dg_fluid2d *f = NULL;
    DGT_CHECK_OK(dg_fluid2d_create(g_ctx, &d, &f));
    return f;
}

/* Mean dye (red) of the plume's columns (the middle quarter) in row j. */
static double axis_row(const float *dye, int j) {
    double s = 0.0;
    for (int i = 3 * N / 8; i < 5 * N / 8; ++i) s += dye[3 * ((size_t)j * N + i)];
    return s / (N / 4);
}

static plume_result run_plume(unsigned open) {
    plume_result r = {0, 0, 0, 0};
    dg_fluid2d *f = make(open);
    if (!f) return r;
    const size_t nc = (size_t)N * N;
    float *dye = calloc(3 * nc, sizeof(float)), *tmp = calloc(nc, sizeof(float));
    float *uv = calloc(2 * nc, sizeof(float));
    const double cx = 0.5 * N, cy = 0.12 * N, rad = 0.06 * N;
    for (int s = 0; s < STEPS; ++s) {
        DGT_CHECK_OK(dg_fluid2d_read(f, DG_FLUID2D_DYE, dye, 3 * nc));
        DGT_CHECK_OK(dg_fluid2d_read(f, DG_FLUID2D_TEMPERATURE, tmp, nc));
        for (int j = 0; j < N; ++j)
            for (int i = 0; i < N; ++i) {
                double dx = i + 0.5 - cx, dy = j + 0.5 - cy;
                float g = (float)exp(-(dx * dx + dy * dy) / (rad * rad));
                size_t k = (size_t)j * N + i;
                /* the emitted amount is what lands in the field (as written) */
                float before = dye[3 * k];
                dye[3 * k] += 0.2f * g;
                r.emitted += (double)dye[3 * k] - before;
                tmp[k] = fmaxf(tmp[k], g);
            }
        DGT_CHECK_OK(dg_fluid2d_write(f, DG_FLUID2D_DYE, dye, 3 * nc));
        DGT_CHECK_OK(dg_fluid2d_write(f, DG_FLUID2D_TEMPERATURE, tmp, nc));
        DGT_CHECK_OK(dg_fluid2d_step(f, DT));
        /* the scalars are advected by the step's final (projected) faces,
         * from the field as written above */
        DGT_CHECK_OK(dg_fluid2d_read(f, DG_FLUID2D_VELOCITY_FACES, uv, 2 * nc));
        for (int i = 0; i < N; ++i) {
            if (open & DG_FLUID2D_OPEN_TOP) {
                size_t k = (size_t)(N - 1) * N + i;
                r.left += fmax(uv[2 * k + 1], 0.0) * DT * dye[3 * k];
            }
            if (open & DG_FLUID2D_OPEN_BOTTOM) r.left += fmax(-uv[2 * (size_t)i + 1], 0.0) * DT * dye[3 * (size_t)i];
        }
        for (int j = 0; j < N; ++j) {
            size_t kl = (size_t)j * N, kr = kl + N - 1;
            /* the left edge's face is zero-gradient: u(-1, j) = u(0, j) */
            if (open & DG_FLUID2D_OPEN_LEFT) r.left += fmax(-uv[2 * kl], 0.0) * DT * dye[3 * kl];
            if (open & DG_FLUID2D_OPEN_RIGHT) r.left += fmax(uv[2 * kr], 0.0) * DT * dye[3 * kr];
        }
    }
    DGT_CHECK_OK(dg_fluid2d_read(f, DG_FLUID2D_DYE, dye, 3 * nc));
    for (size_t k = 0; k < nc; ++k) r.inside += dye[3 * k];
    /* top rows against the rows 6..10 below the top, along the axis */
    double top = (axis_row(dye, N - 1) + axis_row(dye, N - 2)) / 2.0, below = 0.0;
    for (int j = N - 11; j <= N - 7; ++j) below += axis_row(dye, j) / 5.0;
    r.top_ratio = below > 0.0 ? top / below : 0.0;
    free(dye);
    free(tmp);
    free(uv);
    dg_fluid2d_destroy(f);
    return r;
}

static void check_open_plume(void) {
    const unsigned open = DG_FLUID2D_OPEN_TOP | DG_FLUID2D_OPEN_LEFT | DG_FLUID2D_OPEN_RIGHT;
    plume_result o = run_plume(open);
    double err = fabs(o.emitted - o.inside - o.left) / o.emitted;
    printf("%s open plume: emitted %.2f inside %.2f left %.2f (%.1f %%), balance error %.4f, top/below %.3f\n",
           g_name, o.emitted, o.inside, o.left, 100.0 * o.left / o.emitted, err, o.top_ratio);
    /* semi-Lagrangian bilinear advection is not conservative in a
     * non-uniform flow: measured 0.056 on the CPU and GPU engines (the
     * same digits); bound 0.08 */
    DGT_CHECK_MSG(err <= 0.08, "%s: emitted %g != inside %g + left %g (error %.4f)", g_name, o.emitted, o.inside,
                  o.left, err);
    DGT_CHECK_MSG(o.left >= 0.3 * o.emitted, "%s: only %.1f %% of the smoke left through the open edges", g_name,
                  100.0 * o.left / o.emitted);
    /* under the open top: measured 1.27 (with zero-gradient inflow of the
     * edge's smoke before: 1.31); the closed lid below pools it 600x. The
     * remaining rise is a thin layer at the open edge: the edge row is the
     * pressure-zero row, outside the solve, so its horizontal faces are
     * never projected and smoke that reaches it spreads sideways (row sums
     * 4.5 below, 12.2 in the top row; see the fluid2d guide); bound 1.35 */
    DGT_CHECK_MSG(o.top_ratio <= 1.35, "%s: dye under the open top is %.3fx the dye below it", g_name, o.top_ratio);

    plume_result c = run_plume(DG_FLUID2D_OPEN_LEFT | DG_FLUID2D_OPEN_RIGHT);
    printf("%s closed top: emitted %.2f inside %.2f left %.2f, top/below %.3f\n", g_name, c.emitted, c.inside, c.left,
           c.top_ratio);
    /* the lid pools the smoke: measured 613; the check above must see it */
    DGT_CHECK_MSG(c.top_ratio > 2.0, "%s: a closed top shows no layer (%.3f): the check cannot fail", g_name,
                  c.top_ratio);
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    if (!dgt_profile_name()) {
        check_open_plume();
        return dgt_end();
    }
    g_ctx = dgt_context(16, 16);
    if (!g_ctx) return dgt_end();
    if (dg_context_caps(g_ctx)->float_render) {
        g_name = dgt_profile_name();
        check_open_plume();
    } else {
        printf("no float render targets on %s: skipped\n", dgt_profile_name());
    }
    dg_context_destroy(g_ctx);
    return dgt_end();
}
