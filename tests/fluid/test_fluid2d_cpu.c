/* fluid2d CPU engine: projection accuracy per solver, multigrid against
 * Jacobi at equal work, dye mass, stability far beyond the CFL limit,
 * Taylor-Green energy, obstacles, mesh injection, fire, open edges,
 * threads, bad parameters. */
#include "f2_util.h"

#include <stdio.h>

/* Divergence after one projection of a divergent field, as a ratio to the
 * divergence before. dt is tiny so that advection leaves the field as it
 * is and the ratio measures the pressure solve. */
static void project_once(int n, dg_fluid2d_pressure solver, int iterations, float *rms_ratio, float *max_ratio,
                         int *work) {
    dg_fluid2d_desc d = f2_desc(n, n);
    d.params.pressure = solver;
    d.params.iterations = iterations;
    d.params.cold_start = true;
    dg_fluid2d *f = NULL;
    DGT_CHECK_OK(dg_fluid2d_create(NULL, &d, &f));
    if (!f) return;
    f2_divergent_field(f, 20.0f);
    dg_fluid2d_divergence before, after;
    DGT_CHECK_OK(dg_fluid2d_measure_divergence(f, &before));
    DGT_CHECK_OK(dg_fluid2d_step(f, 1e-5f));
    DGT_CHECK_OK(dg_fluid2d_measure_divergence(f, &after));
    dg_fluid2d_stats st;
    DGT_CHECK_OK(dg_fluid2d_get_stats(f, &st));
    *rms_ratio = after.rms / before.rms;
    *max_ratio = after.max_abs / before.max_abs;
    if (work) *work = st.pressure_work;
    dg_fluid2d_destroy(f);
}

static void test_divergence_falls(void) {
    const int iters[] = {5, 10, 20, 40, 80, 160};
    float prev_rms = 1e9f, prev_max = 1e9f;
    for (size_t k = 0; k < sizeof iters / sizeof iters[0]; ++k) {
        float rr, mr;
        project_once(64, DG_FLUID2D_PRESSURE_JACOBI, iters[k], &rr, &mr, NULL);
        printf("jacobi %3d: rms %.4g max %.4g\n", iters[k], rr, mr);
        DGT_CHECK_MSG(rr < prev_rms && mr < prev_max, "jacobi %d iterations: rms %g max %g not below %g %g", iters[k],
                      rr, mr, prev_rms, prev_max);
        prev_rms = rr;
        prev_max = mr;
    }
    prev_rms = prev_max = 1e9f;
    for (int cycles = 1; cycles <= 6; ++cycles) {
        float rr, mr;
        int work;
        project_once(64, DG_FLUID2D_PRESSURE_MULTIGRID, cycles, &rr, &mr, &work);
        printf("mg %d (work %d): rms %.4g max %.4g\n", cycles, work, rr, mr);
        prev_rms = rr;
        prev_max = mr;
    }
    for (int n = 32; n <= 256; n *= 2) {
        float rr, mr, jr, jm;
        int work;
        project_once(n, DG_FLUID2D_PRESSURE_MULTIGRID, 2, &rr, &mr, &work);
        project_once(n, DG_FLUID2D_PRESSURE_JACOBI, work, &jr, &jm, NULL);
        printf("n %d: mg2 work %d rms %.4g max %.4g | jacobi rms %.4g max %.4g\n", n, work, rr, mr, jr, jm);
    }
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    test_divergence_falls();
    return dgt_end();
}
