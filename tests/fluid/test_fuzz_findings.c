/* Findings of fuzz/fuzz_fluid_api.c (issue 13), each checked here as a
 * focused case beside its input in fuzz/regressions/fluid_api/ (replayed by
 * test_fuzz_regressions.fluid_api).
 *
 * fluid3d_cpu_velocity_inf: dg_fluid3d_write took any finite value, and a
 * velocity of 3e38 overflowed the CPU engine's divergence to Inf in the next
 * step. Writes are now bounded by DG_FLUID3D_MAX_VALUE (1e12, fluid2d's
 * bound); at that bound one step stays finite. */
#include "dgtest.h"
#include "dmgl/dmgl.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

enum { W = 6, H = 5, D = 4, CELLS = W * H * D }; /* the fuzzer's grid */

static bool all_finite(const float *a, size_t n) {
    for (size_t i = 0; i < n; ++i)
        if (!isfinite(a[i])) return false;
    return true;
}

static void test_fluid3d_write_bound(void) {
    dg_fluid3d_desc d;
    memset(&d, 0, sizeof d);
    d.width = W, d.height = H, d.depth = D;
    d.engine = DG_FLUID3D_ENGINE_CPU;
    d.threads = 1;
    dg_fluid3d *f = NULL;
    DGT_CHECK_OK(dg_fluid3d_create(NULL, &d, &f));
    if (!f) return;
    static float v[3 * CELLS], out[3 * CELLS];
    /* the finding's write: 3e38 + 0.037 * (i % 7) */
    for (size_t i = 0; i < 3 * CELLS; ++i) v[i] = 3e38f + 0.037f * (float)(i % 7);
    DGT_CHECK_ERR(dg_fluid3d_write(f, DG_FLUID3D_VELOCITY, v, 3 * CELLS), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK(strstr(dg_last_error(), "beyond") != NULL);
    for (size_t i = 0; i < 3 * CELLS; ++i) v[i] = i == 5 ? -2 * DG_FLUID3D_MAX_VALUE : 1.0f;
    DGT_CHECK_ERR(dg_fluid3d_write(f, DG_FLUID3D_PRESSURE, v, CELLS), DG_ERR_INVALID_ARGUMENT);
    /* at the bound, with the finding's dt and the most Jacobi sweeps the
     * fuzzer sets: finite */
    for (size_t i = 0; i < 3 * CELLS; ++i) v[i] = (i % 2 ? -1.0f : 1.0f) * DG_FLUID3D_MAX_VALUE;
    DGT_CHECK_OK(dg_fluid3d_write(f, DG_FLUID3D_VELOCITY, v, 3 * CELLS));
    dg_fluid3d_params p;
    DGT_CHECK_OK(dg_fluid3d_get_params(f, &p));
    p.iterations = 40;
    p.vorticity = DG_FLUID3D_MAX_FORCE;
    DGT_CHECK_OK(dg_fluid3d_set_params(f, &p));
    const float dts[] = {0.1f, DG_FLUID3D_MAX_DT};
    for (int k = 0; k < 2; ++k) {
        DGT_CHECK_OK(dg_fluid3d_step(f, dts[k]));
        DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_VELOCITY, out, 3 * CELLS));
        DGT_CHECK_MSG(all_finite(out, 3 * CELLS), "velocity finite after a step of %g s from +-1e12", (double)dts[k]);
        DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_PRESSURE, out, CELLS));
        DGT_CHECK_MSG(all_finite(out, CELLS), "pressure finite after a step of %g s from +-1e12", (double)dts[k]);
    }
    dg_fluid3d_destroy(f);
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    test_fluid3d_write_bound();
    return dgt_end();
}
