/* fluid3d against known solutions: divergence computed here from the
 * read-back face velocities (and the library's own measure checked against
 * it), projection of a known solenoidal + gradient field at two
 * resolutions, and the documented dissipation law 1 / (1 + rate dt) at two
 * dt on every field. (Blob advection is in test_fluid3d_cpu's MacCormack
 * test; a uniform flow through open faces is not kept uniform by the 3D
 * engine, whose inflow faces lose speed, so it cannot serve here.)
 * The same code runs on the CPU engine (no --profile, label cpu) and on the
 * GPU engine (es2, es3) in float and half formats; bounds per format sit
 * beside their measured values. */
#include "f3test.h"

#include <stdio.h>

dg_context *dgt_context(int w, int h);

static dg_context *g_ctx; /* NULL: CPU engine */
static dg_fluid3d_format g_format;
static const char *g_name = "cpu";

static bool is_half(void) { return g_ctx && g_format == DG_FLUID3D_FORMAT_HALF; }

static dg_fluid3d *make(int n, const dg_fluid3d_params *p) {
    dg_fluid3d_desc d;
    memset(&d, 0, sizeof d);
    d.width = d.height = d.depth = n;
    d.engine = g_ctx ? DG_FLUID3D_ENGINE_GPU : DG_FLUID3D_ENGINE_CPU;
    d.format = g_format;
    d.threads = 1;
    if (p) d.params = *p;
    dg_fluid3d *f = NULL;
    DGT_CHECK_OK(dg_fluid3d_create(g_ctx, &d, &f));
    return f;
}

static size_t at(int x, int y, int z, int n) { return (size_t)x + (size_t)n * ((size_t)y + (size_t)n * (size_t)z); }

static float *read_field(dg_fluid3d *f, dg_fluid3d_field field, int n) {
    size_t count = (size_t)n * n * n * (size_t)dg_fluid3d_field_components(field);
    float *p = calloc(count, sizeof(float));
    DGT_CHECK_OK(dg_fluid3d_read(f, field, p, count));
    return p;
}

/* div = u(i) - u(i-1) + v(j) - v(j-1) + w(k) - w(k-1) over the stored +
 * faces, the faces on the low walls zero (closed box). */
static void face_divergence(dg_fluid3d *f, int n, double *rms, double *max_abs) {
    float *uvw = read_field(f, DG_FLUID3D_VELOCITY_FACES, n);
    double s2 = 0, m = 0;
    for (int z = 0; z < n; ++z)
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                size_t e = at(x, y, z, n);
                double d = uvw[3 * e] - (x > 0 ? uvw[3 * at(x - 1, y, z, n)] : 0.0) + uvw[3 * e + 1] -
                           (y > 0 ? uvw[3 * at(x, y - 1, z, n) + 1] : 0.0) + uvw[3 * e + 2] -
                           (z > 0 ? uvw[3 * at(x, y, z - 1, n) + 2] : 0.0);
                s2 += d * d;
                m = fmax(m, fabs(d));
            }
    free(uvw);
    *rms = sqrt(s2 / ((double)n * n * n));
    *max_abs = m;
}

static void project_random(int n, dg_fluid3d_pressure solver, int iterations, double *rms, double *max_abs,
                           double *rms0, int *work) {
    dg_fluid3d_params p;
    memset(&p, 0, sizeof p);
    p.pressure = solver;
    p.iterations = iterations;
    p.cold_start = true;
    dg_fluid3d *f = make(n, &p);
    if (!f) return;
    float *faces = f3t_random_faces(n, n, n, 7u, 0.3f);
    for (size_t k = 0; k < 3 * (size_t)n * n * n; ++k) faces[k] *= 4.0f;
    /* closed box: the stored faces on the high walls are walls */
    for (int z = 0; z < n; ++z)
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                size_t e = at(x, y, z, n);
                if (x == n - 1) faces[3 * e] = 0;
                if (y == n - 1) faces[3 * e + 1] = 0;
                if (z == n - 1) faces[3 * e + 2] = 0;
            }
    DGT_CHECK_OK(dg_fluid3d_write(f, DG_FLUID3D_VELOCITY_FACES, faces, 3 * (size_t)n * n * n));
    free(faces);
    double m0;
    face_divergence(f, n, rms0, &m0);
    DGT_CHECK_OK(dg_fluid3d_step(f, 1e-6f)); /* advection leaves the field; the projection acts */
    face_divergence(f, n, rms, max_abs);
    dg_fluid3d_divergence lib;
    DGT_CHECK_OK(dg_fluid3d_measure_divergence(f, &lib));
    /* the library's own measure agrees with the faces' (float: rounding;
     * half: the faces read back are rounded, measured < 3 %) */
    double rel = is_half() ? 0.05 : 1e-3;
    DGT_CHECK_MSG(fabs(lib.max_abs - *max_abs) <= rel * *max_abs + 1e-6 && fabs(lib.rms - *rms) <= rel * *rms + 1e-6,
                  "%s: dg_fluid3d_measure_divergence says rms %g max %g, the faces say rms %g max %g", g_name, lib.rms,
                  lib.max_abs, *rms, *max_abs);
    dg_fluid3d_stats st;
    DGT_CHECK_OK(dg_fluid3d_get_stats(f, &st));
    if (work) *work = st.pressure_work;
    dg_fluid3d_destroy(f);
}

static void check_divergence(void) {
    const int n = 16;
    double mr, mm, jr, jm, r0;
    int work = 0;
    project_random(n, DG_FLUID3D_PRESSURE_MULTIGRID, 4, &mr, &mm, &r0, &work);
    project_random(n, DG_FLUID3D_PRESSURE_JACOBI, work, &jr, &jm, &r0, NULL);
    printf("%s: divergence rms before %.4g; multigrid 4 cycles (work %d) rms %.3g max %.3g; jacobi %d rms %.3g max "
           "%.3g\n",
           g_name, r0, work, mr, mm, work, jr, jm);
    /* absolute bounds (1/s), rms 2.8 /s before: measured cpu and gpu float
     * multigrid max 1.6e-4, Jacobi 32 max 0.375; gpu half (es3 / es2)
     * multigrid max 0.046 / 0.028, Jacobi 0.396 / 0.401. Multigrid >= 10x
     * below Jacobi at equal work (measured 3800x float, 17x half es3). */
    double mg_bound = is_half() ? 0.065 : 2.5e-4, jac_bound = is_half() ? 0.5 : 0.45;
    DGT_CHECK_MSG(mm <= mg_bound, "%s: multigrid leaves max |div| %g > %g", g_name, mm, mg_bound);
    DGT_CHECK_MSG(jm <= jac_bound, "%s: Jacobi %d leaves max |div| %g > %g", g_name, work, jm, jac_bound);
    DGT_CHECK_MSG(mr * 10.0 <= jr, "%s: multigrid rms %g not 10x below Jacobi's %g at equal work", g_name, mr, jr);
}

/* Solenoidal: (sin pi X cos pi Y, -cos pi X sin pi Y, 0) + (0, sin pi Y cos
 * pi Z, -cos pi Y sin pi Z); gradient of cos(2 pi X) cos(pi Y) cos(pi Z) /
 * (2 pi); both with zero normal velocity on the walls. */
static double known_field_error(int n) {
    dg_fluid3d_params p;
    memset(&p, 0, sizeof p);
    p.pressure = DG_FLUID3D_PRESSURE_MULTIGRID;
    p.iterations = 10;
    p.cold_start = true;
    dg_fluid3d *f = make(n, &p);
    if (!f) return 1.0;
    const double U = 5.0, pi = 3.14159265358979;
    size_t cells = (size_t)n * n * n;
    float *faces = calloc(3 * cells, sizeof(float));
    double *want = calloc(3 * cells, sizeof(double));
    for (int z = 0; z < n; ++z)
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                size_t e = at(x, y, z, n);
                double X = (x + 0.5) / n, Y = (y + 0.5) / n, Z = (z + 0.5) / n, Xf = (x + 1.0) / n, Yf = (y + 1.0) / n,
                       Zf = (z + 1.0) / n;
                /* u at (Xf, Y, Z), v at (X, Yf, Z), w at (X, Y, Zf) */
                double us = sin(pi * Xf) * cos(pi * Y);
                double vs = -cos(pi * X) * sin(pi * Yf) + sin(pi * Yf) * cos(pi * Z);
                double ws = -cos(pi * Y) * sin(pi * Zf);
                double ug = -sin(2 * pi * Xf) * cos(pi * Y) * cos(pi * Z);
                double vg = -0.5 * cos(2 * pi * X) * sin(pi * Yf) * cos(pi * Z);
                double wg = -0.5 * cos(2 * pi * X) * cos(pi * Y) * sin(pi * Zf);
                want[3 * e] = U * us;
                want[3 * e + 1] = U * vs;
                want[3 * e + 2] = U * ws;
                faces[3 * e] = (float)(U * (us + ug));
                faces[3 * e + 1] = (float)(U * (vs + vg));
                faces[3 * e + 2] = (float)(U * (ws + wg));
            }
    DGT_CHECK_OK(dg_fluid3d_write(f, DG_FLUID3D_VELOCITY_FACES, faces, 3 * cells));
    DGT_CHECK_OK(dg_fluid3d_step(f, 1e-6f));
    float *got = read_field(f, DG_FLUID3D_VELOCITY_FACES, n);
    double e = 0;
    for (size_t k = 0; k < 3 * cells; ++k) e = fmax(e, fabs(got[k] - want[k]));
    free(got);
    free(faces);
    free(want);
    dg_fluid3d_destroy(f);
    return e / U;
}

static void check_known_projection(void) {
    double e16 = known_field_error(16), e32 = known_field_error(32);
    printf("%s: known-field projection max error 16: %.3e 32: %.3e (ratio %.2f)\n", g_name, e16, e32, e16 / e32);
    /* second order: measured ratio 3.99 (cpu, gpu float), 1.6e-3 at 16;
     * half storage rounds the pressure: measured 4.6e-3 / 6.6e-3 (es3),
     * 3.0e-3 / 4.1e-3 (es2), bounded */
    if (!is_half()) {
        DGT_CHECK_MSG(e16 <= 2e-3, "%s: error %g at 16", g_name, e16);
        DGT_CHECK_MSG(e16 / e32 >= 3.0, "%s: error falls %.2fx from 16 to 32, not second order", g_name, e16 / e32);
    } else {
        DGT_CHECK_MSG(e16 <= 6.5e-3 && e32 <= 9e-3, "%s: half errors %g %g", g_name, e16, e32);
    }
}

static void check_dissipation(void) {
    const int n = 8;
    const float dts[2] = {0.1f, 0.5f};
    size_t cells = (size_t)n * n * n;
    for (int t = 0; t < 2; ++t) {
        dg_fluid3d_params p;
        memset(&p, 0, sizeof p);
        p.density_dissipation = 0.8f;
        p.temperature_dissipation = 2.0f;
        p.fuel_dissipation = 0.4f;
        p.velocity_dissipation = 1.5f;
        dg_fluid3d *f = make(n, &p);
        if (!f) return;
        float *one = calloc(cells, sizeof(float));
        for (size_t k = 0; k < cells; ++k) one[k] = 1.0f;
        DGT_CHECK_OK(dg_fluid3d_write(f, DG_FLUID3D_DENSITY, one, cells));
        DGT_CHECK_OK(dg_fluid3d_write(f, DG_FLUID3D_TEMPERATURE, one, cells));
        DGT_CHECK_OK(dg_fluid3d_write(f, DG_FLUID3D_FUEL, one, cells));
        /* a slow solenoidal swirl in x-y (stream function on the nodes) */
        float *vel = calloc(3 * cells, sizeof(float));
        const double A = 1e-3, pi = 3.14159265358979;
        for (int z = 0; z < n; ++z)
            for (int y = 0; y < n; ++y)
                for (int x = 0; x < n; ++x) {
                    size_t e = at(x, y, z, n);
#define PSI(a, b) (A * n * sin(pi * (a) / n) * sin(pi * (b) / n))
                    vel[3 * e] = (float)(PSI(x + 1, y + 1) - PSI(x + 1, y));
                    vel[3 * e + 1] = (float)(-(PSI(x + 1, y + 1) - PSI(x, y + 1)));
#undef PSI
                }
        DGT_CHECK_OK(dg_fluid3d_write(f, DG_FLUID3D_VELOCITY_FACES, vel, 3 * cells));
        float *v0 = read_field(f, DG_FLUID3D_VELOCITY_FACES, n);
        DGT_CHECK_OK(dg_fluid3d_step(f, dts[t]));
        double dt = dts[t];
        double kd = 1.0 / (1.0 + 0.8 * dt), kt = 1.0 / (1.0 + 2.0 * dt), kf = 1.0 / (1.0 + 0.4 * dt),
               kv = 1.0 / (1.0 + 1.5 * dt);
        float *d = read_field(f, DG_FLUID3D_DENSITY, n), *T = read_field(f, DG_FLUID3D_TEMPERATURE, n),
              *fu = read_field(f, DG_FLUID3D_FUEL, n), *v1 = read_field(f, DG_FLUID3D_VELOCITY_FACES, n);
        double es = 0, ev = 0, vmax = 0;
        for (size_t k = 0; k < cells; ++k) {
            es = fmax(es, fmax(fabs(d[k] - kd), fmax(fabs(T[k] - kt), fabs(fu[k] - kf))));
            for (int c = 0; c < 3; ++c) {
                ev = fmax(ev, fabs(v1[3 * k + c] - kv * v0[3 * k + c]));
                vmax = fmax(vmax, fabs(v0[3 * k + c]));
            }
        }
        printf("%s: dissipation dt %.2f: density %.6f (want %.6f), scalars max err %.2e, velocity err %.2e of %.2e\n",
               g_name, dt, d[0], kd, es, ev, vmax);
        /* float: rounding (measured 3.3e-8, velocity 2.1e-7 of 3.1e-3);
         * half: one rounding, 2^-11 (measured 4.2e-4, velocity 3.2e-6) */
        DGT_CHECK_MSG(es <= (is_half() ? 6e-4 : 2e-6), "%s dt %g: scalars off the law by %g", g_name, dt, es);
        DGT_CHECK_MSG(ev <= (is_half() ? 2e-3 : 1e-4) * vmax, "%s dt %g: velocity off the law by %g of %g", g_name, dt,
                      ev, vmax);
        free(d);
        free(T);
        free(fu);
        free(v1);
        free(v0);
        free(vel);
        free(one);
        dg_fluid3d_destroy(f);
    }
}

static void run_all(void) {
    check_divergence();
    check_known_projection();
    check_dissipation();
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    if (!dgt_profile_name()) {
        run_all();
        return dgt_end();
    }
    g_ctx = dgt_context(16, 16);
    if (!g_ctx) return dgt_end();
    const dg_caps *caps = dg_context_caps(g_ctx);
    if (caps->float_render) {
        g_format = DG_FLUID3D_FORMAT_FLOAT32;
        g_name = "gpu float";
        run_all();
    }
    if (caps->half_float_render) {
        g_format = DG_FLUID3D_FORMAT_HALF;
        g_name = "gpu half";
        run_all();
    }
    dg_context_destroy(g_ctx);
    return dgt_end();
}
