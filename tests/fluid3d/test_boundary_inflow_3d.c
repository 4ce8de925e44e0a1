/* fluid3d inflow faces (dmgl/fluid_boundary.h) against a balance the test
 * works out itself.
 *
 * 1. Filling: the -x face is an inflow of speed U carrying smoke of density
 *    RHO into an empty box whose +x face is open. Until the smoke front
 *    reaches the far face (U t < width), the smoke inside must grow at
 *    U * area * RHO per second (area = height * depth cells), and the flow
 *    must be the uniform U the inflow sets (the projection's potential flow
 *    between an inflow and an open face).
 * 2. Clean inflow through an open face: the box starts full of smoke
 *    (density 1), the +x face draws it out at speed U (an inflow of speed
 *    -U) and the -x face is open: what enters there is ambient air, so the
 *    smoke inside falls at U * area per second (zero-gradient inflow would
 *    keep it at 1 everywhere) and the first layer, which the air reached
 *    many steps ago, holds next to none.
 * 3. Refusals: an inflow into a closed box, a face both open and an inflow,
 *    smoke with no speed; the simulation stays usable.
 * The GPU run (es2, es3) also checks that both engines agree.
 *
 * CPU engine (no --profile, label cpu) and GPU engine (es2, es3). */
#include "f3test.h"

#include <stdio.h>

dg_context *dgt_context(int w, int h);

static dg_context *g_ctx; /* NULL: CPU engine */
static const char *g_name = "cpu";
static float g_loose = 1.0f; /* half-float storage (ES 2): bounds x10 */

enum { NX = 20, NY = 10, NZ = 10, FILL_STEPS = 25 };
static const float DT = 0.1f, U = 4.0f, RHO = 0.5f;

static dg_fluid3d *make(bool gpu, const dg_fluid3d_params *p) {
    dg_fluid3d_desc d;
    memset(&d, 0, sizeof d);
    d.width = NX;
    d.height = NY;
    d.depth = NZ;
    d.engine = gpu ? DG_FLUID3D_ENGINE_GPU : DG_FLUID3D_ENGINE_CPU;
    d.threads = 1;
    d.params = *p;
    dg_fluid3d *f = NULL;
    DGT_CHECK_OK(dg_fluid3d_create(gpu ? g_ctx : NULL, &d, &f));
    return f;
}

static dg_fluid3d_params fill_params(void) {
    dg_fluid3d_params p;
    memset(&p, 0, sizeof p);
    p.pressure = DG_FLUID3D_PRESSURE_MULTIGRID;
    p.iterations = 4;
    p.open_faces = DG_FLUID3D_OPEN_POS_X;
    p.inflow[0].speed = U; /* -x */
    p.inflow[0].density = RHO;
    return p;
}

/* Case 1 on one engine; the final density into den (NX*NY*NZ floats). */
static void fill(bool gpu, float *den) {
    const size_t nc = (size_t)NX * NY * NZ;
    dg_fluid3d_params p = fill_params();
    dg_fluid3d *f = make(gpu, &p);
    if (!f) return;
    double m5 = 0.0;
    for (int s = 1; s <= FILL_STEPS; ++s) {
        DGT_CHECK_OK(dg_fluid3d_step(f, DT));
        if (s == 5) {
            DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_DENSITY, den, nc));
            m5 = f3t_sum(den, nc);
        }
    }
    DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_DENSITY, den, nc));
    double rate = (f3t_sum(den, nc) - m5) / ((FILL_STEPS - 5) * DT), want = U * NY * NZ * RHO;
    float *vel = (float *)calloc(3 * nc, sizeof(float));
    DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_VELOCITY, vel, 3 * nc));
    double worst = 0.0;
    for (size_t i = 0; i < nc; ++i) {
        double e = fabs(vel[3 * i] - U) + fabs(vel[3 * i + 1]) + fabs(vel[3 * i + 2]);
        worst = e > worst ? e : worst;
    }
    printf("%s %s: smoke grows at %.3f per s, U * area * rho = %.3f (%.2e off); flow off uniform U by %.2e\n", g_name,
           gpu ? "gpu" : "cpu", rate, want, fabs(rate / want - 1.0), worst);
    /* measured 6.1e-4 (CPU, es3 float32), 5.3e-3 (es2 half floats); bound
     * 1e-3, 1e-2 on half floats */
    double loose = gpu ? g_loose : 1.0;
    DGT_CHECK_MSG(fabs(rate / want - 1.0) <= 1e-3 * loose, "%s: the inflow fills at %g per s, not U * area * rho = %g", g_name,
                  rate, want);
    /* measured 9.3e-5 (CPU, es3), 2.6e-3 (es2); bound 1e-3 of U, 1e-2 on half floats */
    DGT_CHECK_MSG(worst <= 1e-3 * U * loose, "%s: the flow between the inflow and the open face is %g off uniform", g_name, worst);
    free(vel);
    dg_fluid3d_destroy(f);
}

/* Case 2 on one engine; the final density into den. */
static void flush(bool gpu, float *den) {
    const size_t nc = (size_t)NX * NY * NZ;
    dg_fluid3d_params p;
    memset(&p, 0, sizeof p);
    p.pressure = DG_FLUID3D_PRESSURE_MULTIGRID;
    p.iterations = 4;
    p.open_faces = DG_FLUID3D_OPEN_NEG_X;
    p.inflow[1].speed = -U; /* +x draws out */
    dg_fluid3d *f = make(gpu, &p);
    if (!f) return;
    for (size_t i = 0; i < nc; ++i) den[i] = 1.0f;
    DGT_CHECK_OK(dg_fluid3d_write(f, DG_FLUID3D_DENSITY, den, nc));
    double m5 = 0.0;
    for (int s = 1; s <= FILL_STEPS; ++s) {
        DGT_CHECK_OK(dg_fluid3d_step(f, DT));
        if (s == 5) {
            DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_DENSITY, den, nc));
            m5 = f3t_sum(den, nc);
        }
    }
    DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_DENSITY, den, nc));
    double rate = (m5 - f3t_sum(den, nc)) / ((FILL_STEPS - 5) * DT), want = U * NY * NZ;
    double first = 0.0;
    for (int z = 0; z < NZ; ++z)
        for (int y = 0; y < NY; ++y) first = fmax(first, den[(size_t)NX * ((size_t)y + NY * (size_t)z)]);
    printf("%s %s: air drawn in through the open face: smoke falls at %.3f per s, U * area = %.3f (%.2e off); "
           "first layer %.2e\n",
           g_name, gpu ? "gpu" : "cpu", rate, want, fabs(rate / want - 1.0), first);
    /* measured 3.3e-3 (CPU, es3; the 4 V-cycles' residual leaves the flow
     * 1e-4 off uniform), 1.6e-3 (es2); bound 5e-3 */
    DGT_CHECK_MSG(fabs(rate / want - 1.0) <= 5e-3, "%s: the smoke falls at %g per s, not U * area = %g", g_name, rate,
                  want);
    /* measured 4.4e-6 (CPU, es2, es3); bound 1e-4 (zero-gradient inflow left 1 there) */
    DGT_CHECK_MSG(first <= 1e-4, "%s: the air entering the open face carries smoke %g", g_name, first);
    dg_fluid3d_destroy(f);
}

static void refusals(void) {
    dg_fluid3d_params p = fill_params();
    dg_fluid3d *f = make(g_ctx != NULL, &p);
    if (!f) return;
    dg_fluid3d_params bad = p;
    bad.open_faces = 0;
    DGT_CHECK(dg_fluid3d_set_params(f, &bad) == DG_ERR_INVALID_ARGUMENT);
    printf("%s: %s\n", g_name, dg_last_error());
    bad = p;
    bad.open_faces |= DG_FLUID3D_OPEN_NEG_X;
    DGT_CHECK(dg_fluid3d_set_params(f, &bad) == DG_ERR_INVALID_ARGUMENT);
    bad = p;
    bad.inflow[2].density = 1.0f;
    DGT_CHECK(dg_fluid3d_set_params(f, &bad) == DG_ERR_INVALID_ARGUMENT);
    bad = p;
    bad.inflow[0].speed = NAN;
    DGT_CHECK(dg_fluid3d_set_params(f, &bad) == DG_ERR_INVALID_ARGUMENT);
    /* balanced inflows need no open face: a wind tunnel between -z and +z */
    bad = p;
    memset(bad.inflow, 0, sizeof bad.inflow);
    bad.open_faces = 0;
    bad.inflow[4].speed = 2.0f;
    bad.inflow[5].speed = -2.0f;
    DGT_CHECK_OK(dg_fluid3d_set_params(f, &bad));
    DGT_CHECK_OK(dg_fluid3d_step(f, DT));
    dg_fluid3d_params back;
    DGT_CHECK_OK(dg_fluid3d_get_params(f, &back));
    DGT_CHECK(back.inflow[4].speed == 2.0f && back.inflow[0].speed == 0.0f);
    dg_fluid3d_destroy(f);
}

static void agree(const float *a, const float *b, const char *what, float tol) {
    const size_t nc = (size_t)NX * NY * NZ;
    float e = 0.0f;
    for (size_t i = 0; i < nc; ++i) e = fmaxf(e, fabsf(a[i] - b[i]));
    printf("%s %s: GPU engine %.2e off the CPU engine\n", g_name, what, (double)e);
    DGT_CHECK_MSG(e <= tol, "%s %s: the GPU engine differs from the CPU engine by %g (tolerance %g)", g_name, what, e,
                  tol);
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    const size_t nc = (size_t)NX * NY * NZ;
    float *cpu = (float *)calloc(nc, sizeof(float)), *gpu = (float *)calloc(nc, sizeof(float));
    if (!dgt_profile_name()) {
        fill(false, cpu);
        flush(false, cpu);
        refusals();
    } else if ((g_ctx = dgt_context(16, 16)) != NULL) {
        g_name = dgt_profile_name();
        const dg_caps *caps = dg_context_caps(g_ctx);
        if (caps->float_render || (caps->half_float_render && caps->half_float_texture)) {
            /* float32 storage: 1e-4 of the values (measured 1.8e-7, 3.9e-7 on
             * es3); half floats (ES 2): 3e-2 (measured 2.7e-3, 4.2e-3) */
            float tol = caps->float_render ? 1e-4f : 3e-2f;
            g_loose = caps->float_render ? 1.0f : 10.0f;
            fill(false, cpu);
            fill(true, gpu);
            agree(cpu, gpu, "filling", tol);
            flush(false, cpu);
            flush(true, gpu);
            agree(cpu, gpu, "clean inflow", tol);
            refusals();
        } else {
            printf("no float render targets on %s: nothing to run the GPU engine on\n", g_name);
        }
        dg_context_destroy(g_ctx);
    }
    free(cpu);
    free(gpu);
    return dgt_end();
}
