/* fluid2d against known solutions, not against itself: divergence computed
 * here from the read-back face velocities, projection of a known
 * solenoidal + gradient field at three resolutions, uniform-flow blob
 * advection, dissipation against the documented law 1 / (1 + rate dt),
 * Taylor-Green convergence, the buoyancy coefficient and hydrostatic
 * balance in a closed box.
 *
 * The same code runs on the CPU engine (no --profile, label cpu) and on the
 * GPU engine (--profile es2|es3) in float and half storage; each check's
 * bound depends on the storage and sits beside its measured value. */
#include "f2_util.h"

#include <stdio.h>
#include <time.h>

dg_context *dgt_context(int w, int h);

typedef struct engine_under_test {
    const char *name;
    dg_context *ctx; /* NULL: CPU engine */
    dg_fluid2d_storage storage;
} engine_under_test;

static engine_under_test g_e;

static bool is_half(void) { return g_e.ctx && g_e.storage == DG_FLUID2D_STORAGE_HALF; }

static dg_fluid2d *make(int w, int h, const dg_fluid2d_params *p) {
    dg_fluid2d_desc d = f2_desc(w, h);
    if (p) d.params = *p;
    if (g_e.ctx) {
        d.engine = DG_FLUID2D_ENGINE_GPU;
        d.storage = g_e.storage;
    }
    dg_fluid2d *f = NULL;
    DGT_CHECK_OK(dg_fluid2d_create(g_e.ctx, &d, &f));
    return f;
}

/* Discrete divergence of the stored faces, fluid cells of a closed box:
 * div(i, j) = u(i, j) - u(i-1, j) + v(i, j) - v(i, j-1), the faces on the
 * left and bottom walls zero (fluid2d.h). */
static void test_divergence(dg_fluid2d *f, double *rms, double *max_abs) {
    int w, h;
    dg_fluid2d_size(f, &w, &h);
    float *uv = f2_read(f, DG_FLUID2D_VELOCITY_FACES);
    double s2 = 0.0, m = 0.0;
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i) {
            size_t k = (size_t)j * w + i;
            double ul = i > 0 ? uv[2 * (k - 1)] : 0.0, vb = j > 0 ? uv[2 * (k - w) + 1] : 0.0;
            double d = uv[2 * k] - ul + uv[2 * k + 1] - vb;
            s2 += d * d;
            m = fmax(m, fabs(d));
        }
    free(uv);
    *rms = sqrt(s2 / ((double)w * h));
    *max_abs = m;
}

/* ---- 1. divergence after projection, Jacobi and multigrid ------------------ */

static void project_divergent(int n, dg_fluid2d_pressure solver, int iterations, double *rms, double *max_abs,
                              double *rms0, int *work) {
    dg_fluid2d_params p;
    memset(&p, 0, sizeof p);
    p.pressure = solver;
    p.iterations = iterations;
    p.cold_start = true;
    dg_fluid2d *f = make(n, n, &p);
    if (!f) return;
    f2_divergent_field(f, 20.0f);
    double m0;
    test_divergence(f, rms0, &m0);
    DGT_CHECK_OK(dg_fluid2d_step(f, 1e-5f)); /* advection leaves the field, the projection acts */
    test_divergence(f, rms, max_abs);
    /* closed walls: zero normal velocity on the right and top wall faces
     * (the stored faces there), exactly */
    float *uv = f2_read(f, DG_FLUID2D_VELOCITY_FACES);
    double wall = 0;
    for (int k = 0; k < n; ++k)
        wall = fmax(wall, fmax(fabs(uv[2 * ((size_t)k * n + n - 1)]), fabs(uv[2 * ((size_t)(n - 1) * n + k) + 1])));
    free(uv);
    DGT_CHECK_MSG(wall == 0.0, "%s: closed walls carry normal velocity %g", g_e.name, wall);
    dg_fluid2d_divergence lib;
    DGT_CHECK_OK(dg_fluid2d_measure_divergence(f, &lib));
    /* the library's own measure agrees with this one (float: measured
     * relative difference < 1e-5; half storage rounds the faces the test
     * reads, measured < 2 %) */
    double rel = is_half() ? 0.05 : 1e-3;
    DGT_CHECK_MSG(fabs(lib.max_abs - *max_abs) <= rel * *max_abs + 1e-6 && fabs(lib.rms - *rms) <= rel * *rms + 1e-6,
                  "%s: dg_fluid2d_measure_divergence says rms %g max %g, the faces say rms %g max %g", g_e.name,
                  lib.rms, lib.max_abs, *rms, *max_abs);
    dg_fluid2d_stats st;
    DGT_CHECK_OK(dg_fluid2d_get_stats(f, &st));
    if (work) *work = st.pressure_work;
    dg_fluid2d_destroy(f);
}

static void check_projection_divergence(void) {
    const int n = 64, long_jacobi = 400;
    double jr, jm, r0, mr, mm, lr, lm;
    int work = 0;
    project_divergent(n, DG_FLUID2D_PRESSURE_MULTIGRID, 4, &mr, &mm, &r0, &work);
    project_divergent(n, DG_FLUID2D_PRESSURE_JACOBI, work, &jr, &jm, &r0, NULL);
    project_divergent(n, DG_FLUID2D_PRESSURE_JACOBI, long_jacobi, &lr, &lm, &r0, NULL);
    printf("%s: divergence rms before %.4g; after multigrid 4 cycles (work %d) rms %.3g max %.3g; jacobi %d rms %.3g "
           "max %.3g; jacobi %d rms %.3g max %.3g; jacobi/mg rms at equal work %.1f\n",
           g_e.name, r0, work, mr, mm, work, jr, jm, long_jacobi, lr, lm, jr / fmax(mr, 1e-30));
    /* absolute bounds in 1/s for this field (rms divergence 1.2 /s before):
     * measured cpu and gpu float: multigrid max 1.3e-4, Jacobi 32 max 2.19,
     * Jacobi 400 max 0.352; gpu half (es3 / es2): multigrid max 0.248 /
     * 0.182, Jacobi 32 2.2, Jacobi 400 0.474 / 0.433 */
    double mg_bound = is_half() ? 0.35 : 2e-4;
    double jac_bound = 2.5, long_bound = is_half() ? 0.6 : 0.42;
    DGT_CHECK_MSG(mm <= mg_bound, "%s: multigrid leaves max |div| %g > %g", g_e.name, mm, mg_bound);
    DGT_CHECK_MSG(jm <= jac_bound, "%s: Jacobi %d leaves max |div| %g > %g", g_e.name, work, jm, jac_bound);
    DGT_CHECK_MSG(lm <= long_bound, "%s: Jacobi %d leaves max |div| %g > %g", g_e.name, long_jacobi, lm, long_bound);
    /* equal work: multigrid >= 10x lower rms divergence than Jacobi
     * (measured 23000x cpu and gpu float; half storage: 11.7x es3, 15.6x es2,
     * its rounding floor) */
    DGT_CHECK_MSG(mr * 10.0 <= jr, "%s: multigrid rms %g is not 10x below Jacobi's %g at equal work %d", g_e.name, mr,
                  jr, work);
}

/* ---- 2. projection of a known field ---------------------------------------- */

/* In unit coordinates X = x / n: the solenoidal part (sin pi X cos pi Y,
 * -cos pi X sin pi Y) and the gradient of cos(2 pi X) cos(pi Y) / (2 pi),
 * both with zero normal velocity on the walls; the projection must return
 * the solenoidal part. Returns the max face error over the amplitude. */
static double known_field_error(int n) {
    dg_fluid2d_params p;
    memset(&p, 0, sizeof p);
    p.pressure = DG_FLUID2D_PRESSURE_MULTIGRID;
    p.iterations = 12;
    p.cold_start = true;
    dg_fluid2d *f = make(n, n, &p);
    if (!f) return 1.0;
    const double U = 10.0, pi = 3.14159265358979;
    float *faces = calloc(2 * (size_t)n * n, sizeof(float));
    double *want = calloc(2 * (size_t)n * n, sizeof(double));
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            size_t k = (size_t)j * n + i;
            double xu = (i + 1.0) / n, yu = (j + 0.5) / n, xv = (i + 0.5) / n, yv = (j + 1.0) / n;
            double us = sin(pi * xu) * cos(pi * yu), vs = -cos(pi * xv) * sin(pi * yv);
            double ug = -sin(2 * pi * xu) * cos(pi * yu), vg = -0.5 * cos(2 * pi * xv) * sin(pi * yv);
            want[2 * k] = U * us;
            want[2 * k + 1] = U * vs;
            faces[2 * k] = (float)(U * (us + ug));
            faces[2 * k + 1] = (float)(U * (vs + vg));
        }
    DGT_CHECK_OK(dg_fluid2d_write(f, DG_FLUID2D_VELOCITY_FACES, faces, 2 * (size_t)n * n));
    DGT_CHECK_OK(dg_fluid2d_step(f, 1e-6f));
    float *got = f2_read(f, DG_FLUID2D_VELOCITY_FACES);
    double e = 0.0;
    for (size_t k = 0; k < 2 * (size_t)n * n; ++k) e = fmax(e, fabs(got[k] - want[k]));
    free(got);
    free(faces);
    free(want);
    dg_fluid2d_destroy(f);
    return e / U;
}

static void check_known_projection(void) {
    double e32 = known_field_error(32), e64 = known_field_error(64), e128 = known_field_error(128);
    printf("%s: known-field projection max error 32: %.3e 64: %.3e 128: %.3e (ratios %.2f %.2f)\n", g_e.name, e32, e64,
           e128, e32 / e64, e64 / e128);
    /* second order: the error falls ~4x per halving of the cell (measured
     * 3.96-4.11x, cpu and gpu float; 4.8e-4 at 32); asserted >= 3x and
     * e32 <= 6e-4. Half storage rounds the pressure (which grows with n):
     * its error grows instead (measured 4.9e-3, 8.0e-3, 1.75e-2), bounded. */
    if (!is_half()) {
        DGT_CHECK_MSG(e32 <= 6e-4, "%s: error %g at 32", g_e.name, e32);
        DGT_CHECK_MSG(e32 / e64 >= 3.0, "%s: error falls %.2fx from 32 to 64, not second order", g_e.name, e32 / e64);
        DGT_CHECK_MSG(e64 / e128 >= 3.0, "%s: error falls %.2fx from 64 to 128, not second order", g_e.name, e64 / e128);
    } else {
        DGT_CHECK_MSG(e32 <= 7e-3 && e64 <= 0.011 && e128 <= 0.024, "%s: half-storage errors %g %g %g", g_e.name, e32,
                      e64, e128);
    }
}

/* ---- 3. uniform-flow advection of a blob -------------------------------- */

typedef struct blob_result {
    double cx, cy, peak, peak0;
} blob_result;

static blob_result advect_blob(dg_fluid2d_advection adv, double U, double V, float dt, int steps) {
    const int n = 64;
    blob_result r = {0, 0, 0, 0};
    dg_fluid2d_params p;
    memset(&p, 0, sizeof p);
    p.advection = adv;
    p.open_edges = DG_FLUID2D_OPEN_ALL;
    p.pressure = DG_FLUID2D_PRESSURE_MULTIGRID;
    dg_fluid2d *f = make(n, n, &p);
    if (!f) return r;
    float *vel = calloc(2 * (size_t)n * n, sizeof(float));
    float *dye = calloc(3 * (size_t)n * n, sizeof(float));
    const double x0 = 20.0, y0 = 24.0, sigma = 3.0;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            size_t k = (size_t)j * n + i;
            vel[2 * k] = (float)U;
            vel[2 * k + 1] = (float)V;
            double dx = i + 0.5 - x0, dy = j + 0.5 - y0;
            float g = (float)exp(-(dx * dx + dy * dy) / (2 * sigma * sigma));
            dye[3 * k] = dye[3 * k + 1] = dye[3 * k + 2] = g;
            r.peak0 = fmax(r.peak0, g);
        }
    DGT_CHECK_OK(dg_fluid2d_write(f, DG_FLUID2D_VELOCITY_FACES, vel, 2 * (size_t)n * n));
    DGT_CHECK_OK(dg_fluid2d_write(f, DG_FLUID2D_DYE, dye, 3 * (size_t)n * n));
    for (int s = 0; s < steps; ++s) DGT_CHECK_OK(dg_fluid2d_step(f, dt));
    float *d = f2_read(f, DG_FLUID2D_DYE);
    double m = 0, mx = 0, my = 0;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            double c = d[3 * ((size_t)j * n + i)];
            m += c;
            mx += c * (i + 0.5);
            my += c * (j + 0.5);
            r.peak = fmax(r.peak, c);
        }
    r.cx = mx / m;
    r.cy = my / m;
    free(d);
    free(vel);
    free(dye);
    dg_fluid2d_destroy(f);
    return r;
}

static void check_blob_advection(void) {
    const double U = 12.0, V = 5.0;
    /* t = 1.5 s: 18 cells right, 7.5 up; 0.6 cells per step along x (the
     * GPU engine 1.2, to stay fast on llvmpipe) */
    const float dt = g_e.ctx ? 0.1f : 0.05f;
    const int steps = g_e.ctx ? 15 : 30;
    const double T = dt * (double)steps;
    blob_result sl = advect_blob(DG_FLUID2D_ADVECT_SEMI_LAGRANGIAN, U, V, dt, steps);
    blob_result mc = advect_blob(DG_FLUID2D_ADVECT_MACCORMACK, U, V, dt, steps);
    double ex = 20.0 + U * T, ey = 24.0 + V * T;
    printf("%s: blob centroid SL (%.4f, %.4f) MC (%.4f, %.4f), expected (%.4f, %.4f); peak %.4f -> SL %.4f MC %.4f\n",
           g_e.name, sl.cx, sl.cy, mc.cx, mc.cy, ex, ey, sl.peak0, sl.peak, mc.peak);
    /* centroid within 0.05 cells of x0 + u t (measured: < 1e-4 float,
     * 1.1e-3 half) */
    DGT_CHECK_MSG(fabs(sl.cx - ex) <= 0.05 && fabs(sl.cy - ey) <= 0.05, "%s: SL centroid (%g, %g) vs (%g, %g)",
                  g_e.name, sl.cx, sl.cy, ex, ey);
    /* MacCormack's clamped correction is not moment-preserving: measured
     * 0.06 cells behind after 18 cells; bound 0.1 */
    DGT_CHECK_MSG(fabs(mc.cx - ex) <= 0.1 && fabs(mc.cy - ey) <= 0.1, "%s: MC centroid (%g, %g) vs (%g, %g)",
                  g_e.name, mc.cx, mc.cy, ex, ey);
    /* MacCormack loses at most a third of what semi-Lagrangian loses of the
     * peak (measured cpu: SL 40 %, MC 5.6 %; gpu (fewer, longer steps): SL
     * 24 %, MC 4 %) */
    double lsl = 1.0 - sl.peak / sl.peak0, lmc = 1.0 - mc.peak / mc.peak0;
    DGT_CHECK_MSG(lsl > 0.0 && lmc * 3.0 <= lsl, "%s: peak loss MC %.4f vs SL %.4f, not 3x better", g_e.name, lmc,
                  lsl);
}

/* ---- 4. dissipation against the documented law ----------------------------- */

static void check_dissipation(void) {
    const int n = 16;
    const float dts[2] = {0.1f, 0.5f};
    for (int t = 0; t < 2; ++t) {
        dg_fluid2d_params p;
        memset(&p, 0, sizeof p);
        p.dye_dissipation = 0.8f;
        p.temperature_dissipation = 2.0f;
        p.fuel_dissipation = 0.4f;
        p.velocity_dissipation = 1.5f;
        dg_fluid2d *f = make(n, n, &p);
        if (!f) return;
        float *dye = calloc(3 * (size_t)n * n, sizeof(float)), *tmp = calloc((size_t)n * n, sizeof(float)),
              *fuel = calloc((size_t)n * n, sizeof(float)), *vel = calloc(2 * (size_t)n * n, sizeof(float));
        for (int k = 0; k < 3 * n * n; ++k) dye[k] = 1.0f;
        for (int k = 0; k < n * n; ++k) tmp[k] = 2.0f, fuel[k] = 0.5f;
        /* a slow discretely solenoidal swirl (stream function on the
         * nodes): dt * speed < 1e-3 cells, so the dissipation alone acts */
        const double A = 1e-3, pi = 3.14159265358979;
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                size_t k = (size_t)j * n + i;
#define PSI(a, b) (A * n * sin(pi * (a) / n) * sin(pi * (b) / n))
                vel[2 * k] = (float)(PSI(i + 1, j + 1) - PSI(i + 1, j));
                vel[2 * k + 1] = (float)(-(PSI(i + 1, j + 1) - PSI(i, j + 1)));
#undef PSI
            }
        DGT_CHECK_OK(dg_fluid2d_write(f, DG_FLUID2D_DYE, dye, 3 * (size_t)n * n));
        DGT_CHECK_OK(dg_fluid2d_write(f, DG_FLUID2D_TEMPERATURE, tmp, (size_t)n * n));
        DGT_CHECK_OK(dg_fluid2d_write(f, DG_FLUID2D_FUEL, fuel, (size_t)n * n));
        DGT_CHECK_OK(dg_fluid2d_write(f, DG_FLUID2D_VELOCITY_FACES, vel, 2 * (size_t)n * n));
        float *v0 = f2_read(f, DG_FLUID2D_VELOCITY_FACES);
        DGT_CHECK_OK(dg_fluid2d_step(f, dts[t]));
        double dt = dts[t];
        /* fluid2d.h: each step multiplies a field by 1 / (1 + rate dt) */
        double kd = 1.0 / (1.0 + 0.8 * dt), kt = 1.0 / (1.0 + 2.0 * dt), kf = 1.0 / (1.0 + 0.4 * dt),
               kv = 1.0 / (1.0 + 1.5 * dt);
        float *d = f2_read(f, DG_FLUID2D_DYE), *T = f2_read(f, DG_FLUID2D_TEMPERATURE),
              *fu = f2_read(f, DG_FLUID2D_FUEL), *v1 = f2_read(f, DG_FLUID2D_VELOCITY_FACES);
        double ed = 0, et = 0, ef = 0, ev = 0, vmax = 0;
        for (int k = 0; k < n * n; ++k) {
            ed = fmax(ed, fabs(d[3 * k] - kd));
            et = fmax(et, fabs(T[k] - 2.0 * kt));
            ef = fmax(ef, fabs(fu[k] - 0.5 * kf));
            for (int c = 0; c < 2; ++c) {
                ev = fmax(ev, fabs(v1[2 * k + c] - kv * v0[2 * k + c]));
                vmax = fmax(vmax, fabs(v0[2 * k + c]));
            }
        }
        printf("%s: dissipation dt %.2f: dye %.6f (want %.6f), temperature err %.2e, fuel err %.2e, velocity err "
               "%.2e of %.2e\n",
               g_e.name, dt, d[0], kd, et, ef, ev, vmax);
        /* float: exact to rounding (measured < 1e-7); half: one rounding of
         * the stored value (measured 6.5e-4 at 2.0, 2^-11 relative) */
        double tol = is_half() ? 6e-4 : 2e-6;
        DGT_CHECK_MSG(ed <= tol && et <= 2 * tol && ef <= tol, "%s dt %g: scalars off the law by %g %g %g", g_e.name,
                      dt, ed, et, ef);
        /* measured 1.6e-7 (float), 3.2e-6 (half) of 3.1e-3 */
        DGT_CHECK_MSG(ev <= (is_half() ? 2e-3 : 1e-4) * vmax, "%s dt %g: velocity off the law by %g of %g", g_e.name,
                      dt, ev, vmax);
        free(d);
        free(T);
        free(fu);
        free(v1);
        free(v0);
        free(dye);
        free(tmp);
        free(fuel);
        free(vel);
        dg_fluid2d_destroy(f);
    }
}

/* ---- 5. Taylor-Green at two resolutions ------------------------------------ */

/* The Taylor-Green cell (sin pi X cos pi Y, -cos pi X sin pi Y) is a steady
 * solution of the Euler equations in the closed unit box: the scheme's
 * departure from it after t = 0.5 s (at CFL 0.5) is its error. */
static double taylor_green_error(int n) {
    dg_fluid2d_params p;
    memset(&p, 0, sizeof p);
    p.pressure = DG_FLUID2D_PRESSURE_MULTIGRID;
    p.iterations = 3;
    dg_fluid2d *f = make(n, n, &p);
    if (!f) return 1.0;
    const double U = n, pi = 3.14159265358979; /* one box per second */
    float *faces = calloc(2 * (size_t)n * n, sizeof(float));
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            size_t k = (size_t)j * n + i;
            double xu = (i + 1.0) / n, yu = (j + 0.5) / n, xv = (i + 0.5) / n, yv = (j + 1.0) / n;
            faces[2 * k] = (float)(U * sin(pi * xu) * cos(pi * yu));
            faces[2 * k + 1] = (float)(-U * cos(pi * xv) * sin(pi * yv));
        }
    DGT_CHECK_OK(dg_fluid2d_write(f, DG_FLUID2D_VELOCITY_FACES, faces, 2 * (size_t)n * n));
    const int steps = n; /* dt = 0.5 / n: CFL 0.5 */
    for (int s = 0; s < steps; ++s) DGT_CHECK_OK(dg_fluid2d_step(f, 0.5f / (float)n));
    float *got = f2_read(f, DG_FLUID2D_VELOCITY_FACES);
    double e2 = 0, u2 = 0;
    for (size_t k = 0; k < 2 * (size_t)n * n; ++k) {
        e2 += (got[k] - faces[k]) * (double)(got[k] - faces[k]);
        u2 += (double)faces[k] * faces[k];
    }
    free(got);
    free(faces);
    dg_fluid2d_destroy(f);
    return sqrt(e2 / u2);
}

static void check_taylor_green(void) {
    /* the GPU engine on llvmpipe takes 16 and 32 (the CPU 32 and 64) to stay fast */
    const int n0 = g_e.ctx ? 16 : 32;
    double e32 = taylor_green_error(n0), e64 = taylor_green_error(2 * n0);
    printf("%s: Taylor-Green relative L2 error after 0.5 s: %d: %.4f %d: %.4f (ratio %.2f)\n", g_e.name, n0, e32,
           2 * n0, e64, e32 / e64);
    /* semi-Lagrangian at fixed CFL is first order: the error about halves
     * with the cell (measured ratio 1.94 at 32 -> 64, 1.89 at 16 -> 32;
     * errors 0.061 at 32, 0.116 at 16); asserted >= 1.6 and the coarse
     * error within 1.3x. Half storage adds its rounding every step
     * (measured 0.124 -> 0.079, ratio 1.57): >= 1.4. */
    double bound = (n0 == 16 ? 0.116 : 0.061) * 1.3 * (is_half() ? 1.1 : 1.0);
    DGT_CHECK_MSG(e32 <= bound, "%s: Taylor-Green error %g at %d > %g", g_e.name, e32, n0, bound);
    DGT_CHECK_MSG(e32 / e64 >= (is_half() ? 1.4 : 1.6), "%s: Taylor-Green error falls only %.2fx from %d to %d",
                  g_e.name, e32 / e64, n0, 2 * n0);
}

/* ---- 6. buoyancy coefficient --------------------------------------------- */

/* Temperature and smoke in vertical stripes of zero horizontal mean
 * (temperature cos 8 pi X, smoke cos 16 pi X: cosines of the Neumann
 * eigenmodes across the box): the force beta T - alpha smoke is then
 * solenoidal away from the top and bottom walls (their influence decays as
 * exp(-8 pi d / w)), and the smoke's uniform part is a gradient that goes,
 * so at mid-height the first step's v / dt is the force itself. */
static void check_buoyancy(void) {
    const int w = 64, h = 64, periods = 4;
    dg_fluid2d_params p;
    memset(&p, 0, sizeof p);
    p.buoyancy_temperature = 3.0f;
    p.buoyancy_density = 1.2f;
    p.pressure = DG_FLUID2D_PRESSURE_MULTIGRID;
    p.iterations = 10;
    p.cold_start = true;
    dg_fluid2d *f = make(w, h, &p);
    if (!f) return;
    float *T = calloc((size_t)w * h, sizeof(float)), *dye = calloc(3 * (size_t)w * h, sizeof(float));
    double want[64];
    const double pi = 3.14159265358979;
    for (int i = 0; i < w; ++i) {
        double c = cos(2 * pi * periods * (i + 0.5) / w), s = cos(4 * pi * periods * (i + 0.5) / w);
        /* documented: beta per unit temperature up, alpha per unit smoke
         * (mean of the dye RGB) down */
        want[i] = 3.0 * 2.0 * c - 1.2 * (0.5 * s + 0.25 * s + 0.0) / 3.0;
        for (int j = 0; j < h; ++j) {
            size_t k = (size_t)j * w + i;
            T[k] = (float)(2.0 * c);
            dye[3 * k] = (float)(0.5 * s + 0.5); /* smoke >= 0; its constant part is a gradient and goes */
            dye[3 * k + 1] = (float)(0.25 * s + 0.25);
            dye[3 * k + 2] = 0.0f;
        }
    }
    DGT_CHECK_OK(dg_fluid2d_write(f, DG_FLUID2D_TEMPERATURE, T, (size_t)w * h));
    DGT_CHECK_OK(dg_fluid2d_write(f, DG_FLUID2D_DYE, dye, 3 * (size_t)w * h));
    const float dt = 0.01f;
    DGT_CHECK_OK(dg_fluid2d_step(f, dt));
    float *uv = f2_read(f, DG_FLUID2D_VELOCITY_FACES);
    double err = 0, amax = 0;
    for (int j = h / 2 - 4; j < h / 2 + 4; ++j)
        for (int i = 0; i < w; ++i) {
            double a = uv[2 * ((size_t)j * w + i) + 1] / dt;
            err = fmax(err, fabs(a - want[i]));
            amax = fmax(amax, fabs(want[i]));
        }
    printf("%s: buoyancy: mid-height acceleration off beta T - alpha smoke by %.3e of %.3f cells/s^2\n", g_e.name, err,
           amax);
    /* measured: 1.2e-4 of 6.16 cells/s^2 (cpu, gpu float), 6.5e-3 (half:
     * the faces' rounding, 2^-11 relative) */
    DGT_CHECK_MSG(err <= (is_half() ? 0.0015 : 1e-4) * amax, "%s: buoyancy acceleration off by %g of %g", g_e.name, err,
                  amax);
    free(uv);
    free(T);
    free(dye);
    dg_fluid2d_destroy(f);
}

/* ---- 7. hydrostatic balance --------------------------------------------- */

/* A uniform acceleration in a closed box is all gradient: the pressure
 * balances it and the fluid stays at rest, wall faces included (closed
 * walls carry no normal velocity). */
static void check_hydrostatic(void) {
    const int n = 32;
    dg_fluid2d_params p;
    memset(&p, 0, sizeof p);
    p.gravity = (dg_vec2){3.0f, -5.0f};
    p.pressure = DG_FLUID2D_PRESSURE_MULTIGRID;
    p.iterations = 10;
    dg_fluid2d *f = make(n, n, &p);
    if (!f) return;
    for (int s = 0; s < 3; ++s) DGT_CHECK_OK(dg_fluid2d_step(f, 0.1f));
    float m = f2_max_abs(f, DG_FLUID2D_VELOCITY_FACES);
    printf("%s: hydrostatic: max |face velocity| %.3g after 3 steps of gravity (3, -5) cells/s^2\n", g_e.name, m);
    /* measured 2.3e-6 (cpu, gpu float), 8.8e-3 (half: the hydrostatic
     * pressure, up to 16, rounds by 2^-11 of it); a leaking wall gives 0.3
     * per step */
    DGT_CHECK_MSG(m <= (is_half() ? 0.015 : 1e-5), "%s: fluid at rest moves under uniform gravity: %g cells/s", g_e.name,
                  m);
    dg_fluid2d_destroy(f);
}

static double now_s(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static void run_all(void) {
    void (*checks[])(void) = {check_projection_divergence, check_known_projection, check_blob_advection,
                              check_dissipation, check_taylor_green, check_buoyancy, check_hydrostatic};
    for (size_t k = 0; k < sizeof checks / sizeof checks[0]; ++k) {
        double t0 = now_s();
        checks[k]();
        printf("  (%.2f s)\n", now_s() - t0);
    }
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    if (!dgt_profile_name()) {
        g_e = (engine_under_test){"cpu", NULL, DG_FLUID2D_STORAGE_AUTO};
        run_all();
        return dgt_end();
    }
    dg_context *ctx = dgt_context(16, 16);
    if (!ctx) return dgt_end();
    const dg_caps *caps = dg_context_caps(ctx);
    if (caps->float_render) {
        g_e = (engine_under_test){"gpu float", ctx, DG_FLUID2D_STORAGE_FLOAT32};
        run_all();
    }
    if (caps->half_float_render) {
        g_e = (engine_under_test){"gpu half", ctx, DG_FLUID2D_STORAGE_HALF};
        run_all();
    }
    DGT_CHECK_MSG(caps->float_render || caps->half_float_render, "no float or half render targets on %s",
                  dgt_profile_name());
    dg_context_destroy(ctx);
    return dgt_end();
}
