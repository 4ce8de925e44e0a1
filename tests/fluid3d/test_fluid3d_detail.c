/* fluid3d render-time detail (dg_fluid3d_read_detail) against quantities
 * the test computes itself, on a 24^3 grid holding smooth smoke (four
 * Gaussian blobs of radius 4 cells) and a velocity field with energy at
 * every scale (f3t_random_faces):
 *
 * 1. A still field has no unresolved energy: the detail field is exactly
 *    the trilinear upsampling, which the test works out itself.
 * 2. Low-pass: the mean of each factor^3 block of the detail field matches
 *    the simulated cell (relative RMS within the bound beside the check).
 * 3. High wavenumbers: the energy above the grid's Nyquist wavenumber
 *    (the variance inside the blocks) rises over the plain upsampling's by
 *    the factor beside the check.
 * 4. Refusals (factor 5, a short array, the velocity field).
 * The GPU run (es2, es3) also checks that both engines agree.
 *
 * CPU engine (no --profile, label cpu) and GPU engine (es2, es3). */
#include "f3test.h"

#include <stdio.h>

dg_context *dgt_context(int w, int h);

enum { N = 24 };
static const char *g_name = "cpu";

static size_t at(int x, int y, int z, int n) { return (size_t)x + (size_t)n * ((size_t)y + (size_t)n * (size_t)z); }

static dg_fluid3d *make(dg_context *ctx, bool moving) {
    dg_fluid3d_desc d;
    memset(&d, 0, sizeof d);
    d.width = d.height = d.depth = N;
    d.engine = ctx ? DG_FLUID3D_ENGINE_GPU : DG_FLUID3D_ENGINE_CPU;
    d.threads = 1;
    dg_fluid3d *f = NULL;
    DGT_CHECK_OK(dg_fluid3d_create(ctx, &d, &f));
    if (!f) return NULL;
    const size_t nc = (size_t)N * N * N;
    float *den = (float *)calloc(nc, sizeof(float));
    const float blob[4][3] = {{8, 8, 8}, {16, 10, 14}, {10, 16, 16}, {15, 15, 7}};
    for (int z = 0; z < N; ++z)
        for (int y = 0; y < N; ++y)
            for (int x = 0; x < N; ++x)
                for (int b = 0; b < 4; ++b) {
                    float dx = x + 0.5f - blob[b][0], dy = y + 0.5f - blob[b][1], dz = z + 0.5f - blob[b][2];
                    den[at(x, y, z, N)] += expf(-(dx * dx + dy * dy + dz * dz) / 16.0f);
                }
    DGT_CHECK_OK(dg_fluid3d_write(f, DG_FLUID3D_DENSITY, den, nc));
    free(den);
    if (moving) {
        float *faces = f3t_random_faces(N, N, N, 7u, 1.0f);
        for (size_t i = 0; i < 3 * nc; ++i) faces[i] *= 4.0f; /* cells per second */
        DGT_CHECK_OK(dg_fluid3d_write(f, DG_FLUID3D_VELOCITY_FACES, faces, 3 * nc));
        free(faces);
    }
    return f;
}

/* The trilinear upsampling of the coarse field (index coordinates clamped
 * to the cell centres), as the test's own reference. */
static void upsample(const float *c, int F, float *out) {
    const int M = F * N;
    for (int z = 0; z < M; ++z)
        for (int y = 0; y < M; ++y)
            for (int x = 0; x < M; ++x) {
                float p[3] = {(x + 0.5f) / F - 0.5f, (y + 0.5f) / F - 0.5f, (z + 0.5f) / F - 0.5f};
                int i0[3];
                float t[3];
                for (int a = 0; a < 3; ++a) {
                    float q = fminf(fmaxf(p[a], 0.0f), N - 1.0f);
                    i0[a] = (int)fminf(floorf(q), N - 2.0f);
                    t[a] = q - i0[a];
                }
                float v = 0.0f;
                for (int k = 0; k < 8; ++k) {
                    float w = ((k & 1) ? t[0] : 1 - t[0]) * ((k & 2) ? t[1] : 1 - t[1]) * ((k & 4) ? t[2] : 1 - t[2]);
                    v += w * c[at(i0[0] + (k & 1), i0[1] + ((k >> 1) & 1), i0[2] + ((k >> 2) & 1), N)];
                }
                out[at(x, y, z, M)] = v;
            }
}

/* Relative RMS of (block means - coarse) and the energy inside the blocks. */
static void bands(const float *fine, const float *coarse, int F, double *lowpass_err, double *high) {
    const int M = F * N;
    double e2 = 0.0, c2 = 0.0, h = 0.0;
    for (int z = 0; z < N; ++z)
        for (int y = 0; y < N; ++y)
            for (int x = 0; x < N; ++x) {
                double m = 0.0;
                for (int k = 0; k < F * F * F; ++k) m += fine[at(F * x + k % F, F * y + (k / F) % F, F * z + k / (F * F), M)];
                m /= F * F * F;
                for (int k = 0; k < F * F * F; ++k) {
                    double d = fine[at(F * x + k % F, F * y + (k / F) % F, F * z + k / (F * F), M)] - m;
                    h += d * d;
                }
                double c = coarse[at(x, y, z, N)];
                e2 += (m - c) * (m - c);
                c2 += c * c;
            }
    *lowpass_err = sqrt(e2 / c2);
    *high = h;
}

static float *detail(dg_fluid3d *f, int F, float strength) {
    size_t n = (size_t)N * N * N * F * F * F;
    float *out = (float *)calloc(n, sizeof(float));
    dg_fluid3d_detail_desc d;
    memset(&d, 0, sizeof d);
    d.factor = F;
    d.strength = strength;
    d.phase = 0.3f;
    DGT_CHECK_OK(dg_fluid3d_read_detail(f, DG_FLUID3D_DENSITY, &d, out, n));
    return out;
}

/* Cases 1-3 on one engine; returns its detail field at factor 2 (for the
 * engines' agreement). */
static float *check_engine(dg_context *ctx) {
    const char *eng = ctx ? "gpu" : "cpu";
    const size_t nc = (size_t)N * N * N;
    float *coarse = (float *)calloc(nc, sizeof(float));
    dg_fluid3d *still = make(ctx, false);
    DGT_CHECK_OK(dg_fluid3d_read(still, DG_FLUID3D_DENSITY, coarse, nc));
    float *ref = (float *)calloc(nc * 8, sizeof(float)), *s = detail(still, 2, 0.25f);
    upsample(coarse, 2, ref);
    float e = 0.0f;
    for (size_t i = 0; i < nc * 8; ++i) e = fmaxf(e, fabsf(s[i] - ref[i]));
    printf("%s %s: still field: detail %.2e off the trilinear upsampling\n", g_name, eng, (double)e);
    /* measured 1.2e-7 (CPU, es3 float32), 2.4e-4 (es2 half floats, values
     * up to 1.3); bound 1e-5 (float32), 2e-3 (half floats) */
    DGT_CHECK_MSG(e <= (ctx && !dg_context_caps(ctx)->float_render ? 2e-3f : 1e-5f),
                  "%s %s: a still field's detail is %g off its trilinear upsampling", g_name, eng, e);
    free(s);
    dg_fluid3d_destroy(still);

    dg_fluid3d *f = make(ctx, true);
    float *keep = NULL;
    for (int F = 2; F <= 4; F += 2) {
        float *plain = detail(f, F, 1e-9f), *rich = detail(f, F, 0.25f);
        double lp0, h0, lp1, h1;
        bands(plain, coarse, F, &lp0, &h0);
        bands(rich, coarse, F, &lp1, &h1);
        printf("%s %s: factor %d: low-pass error %.4f (plain upsampling %.4f), energy above the grid's Nyquist "
               "%.3gx the plain upsampling's\n",
               g_name, eng, F, lp1, lp0, h1 / h0);
        /* measured 0.071 (factor 2), 0.059 (factor 4) on both engines; the
         * plain upsampling's own 0.026; bound 0.1 of the field's RMS */
        DGT_CHECK_MSG(lp1 <= 0.1, "%s %s: factor %d: the detail's block means are %.4f off the simulated field",
                      g_name, eng, F, lp1);
        /* measured 1.99x (factor 2), 1.94x (factor 4) on both engines;
         * bound 1.5x */
        DGT_CHECK_MSG(h1 >= 1.5 * h0, "%s %s: factor %d: the energy above the grid's Nyquist rose only %.3gx", g_name,
                      eng, F, h1 / h0);
        free(plain);
        if (F == 2)
            keep = rich;
        else
            free(rich);
    }
    free(ref);
    free(coarse);
    dg_fluid3d_destroy(f);
    return keep;
}

static void refusals(dg_context *ctx) {
    dg_fluid3d *f = make(ctx, false);
    if (!f) return;
    size_t n = (size_t)N * N * N * 8;
    float *out = (float *)calloc(n, sizeof(float));
    dg_fluid3d_detail_desc d;
    memset(&d, 0, sizeof d);
    d.factor = 5;
    DGT_CHECK(dg_fluid3d_read_detail(f, DG_FLUID3D_DENSITY, &d, out, n) == DG_ERR_INVALID_ARGUMENT);
    printf("%s: %s\n", g_name, dg_last_error());
    DGT_CHECK(dg_fluid3d_read_detail(f, DG_FLUID3D_DENSITY, NULL, out, n - 1) == DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK(dg_fluid3d_read_detail(f, DG_FLUID3D_VELOCITY, NULL, out, n) == DG_ERR_INVALID_ARGUMENT);
    d.factor = 2;
    d.strength = -1.0f;
    DGT_CHECK(dg_fluid3d_read_detail(f, DG_FLUID3D_DENSITY, &d, out, n) == DG_ERR_INVALID_ARGUMENT);
    /* still usable */
    DGT_CHECK_OK(dg_fluid3d_read_detail(f, DG_FLUID3D_TEMPERATURE, NULL, out, n));
    DGT_CHECK_OK(dg_fluid3d_step(f, 0.05f));
    free(out);
    dg_fluid3d_destroy(f);
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    if (!dgt_profile_name()) {
        free(check_engine(NULL));
        refusals(NULL);
        return dgt_end();
    }
    dg_context *ctx = dgt_context(16, 16);
    if (!ctx) return dgt_end();
    g_name = dgt_profile_name();
    const dg_caps *caps = dg_context_caps(ctx);
    if (caps->float_render || (caps->half_float_render && caps->half_float_texture)) {
        float *cpu = check_engine(NULL), *gpu = check_engine(ctx);
        float e = 0.0f, m = 0.0f;
        for (size_t i = 0; cpu && gpu && i < (size_t)N * N * N * 8; ++i) {
            e = fmaxf(e, fabsf(cpu[i] - gpu[i]));
            m = fmaxf(m, fabsf(cpu[i]));
        }
        printf("%s: GPU engine's detail %.2e of the largest value off the CPU engine's\n", g_name, (double)(e / m));
        /* float32: measured 3.6e-7; bound 1e-4; half floats: measured 4.8e-4; bound 3e-2 */
        DGT_CHECK_MSG(e <= (caps->float_render ? 1e-4f : 3e-2f) * m, "%s: the engines' detail differs by %g", g_name, e);
        free(cpu);
        free(gpu);
        refusals(ctx);
    } else {
        printf("no float render targets on %s: nothing to run the GPU engine on\n", g_name);
    }
    dg_context_destroy(ctx);
    return dgt_end();
}
