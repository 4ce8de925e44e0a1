/* fluid2d light on the smoke view, one texel per cell and one pixel per
 * cell, against values this test works out from the formulas of
 * dg_fluid2d_render:
 *   - shade: a density ramp with a known gradient gives the brightness
 *     1 - density_scale / 2 * dot(central difference, light) for four light
 *     directions (every profile, both engines where they run);
 *   - bloom: a single bright cell spreads by the separable Gaussian of the
 *     header, recomputed here from the unbloomed picture (8-bit passes
 *     included); what it adds sums to bloom * the bright part, and nothing
 *     lands beyond the kernel's taps (es2, es3);
 *   - rays: behind a dense block along the light, the white background is
 *     darkened by 1 - rays * (the block's share of the 16 samples) * alpha,
 *     beside and in front of it not at all (es2, es3);
 *   - bad values are refused and the simulation renders on; ES 1.1
 *     refuses bloom and rays with DG_ERR_UNSUPPORTED. */
#include "f2_util.h"

#include <stdio.h>

#define N 32

static dg_fluid2d *make(dg_context *ctx, dg_fluid2d_engine engine) {
    dg_fluid2d_desc d = f2_desc(N, N);
    d.engine = engine;
    dg_fluid2d *f = NULL;
    DGT_CHECK_OK(dg_fluid2d_create(ctx, &d, &f));
    return f;
}

/* Render over a cleared framebuffer and read it (pixel (i, j) of the grid
 * at image (i, N - 1 - j)). */
static dg_image draw(dg_context *ctx, dg_fluid2d *f, const dg_fluid2d_render_desc *d, float bg) {
    DGT_CHECK_OK(dg_context_bind_default(ctx));
    dg_clear(ctx, bg, bg, bg, 1.0f);
    DGT_CHECK_OK(dg_fluid2d_render(f, d));
    return dgt_read(ctx);
}

static float px(const dg_image *img, int i, int j, int ch) {
    float p[4];
    dgt_pixel(img, i, N - 1 - j, p);
    return p[ch];
}

static float q8(float x) { return floorf(fminf(fmaxf(x, 0.0f), 1.0f) * 255.0f + 0.5f) / 255.0f; }

static void write_dye(dg_fluid2d *f, const float *m) {
    float *dye = calloc(3 * (size_t)N * N, sizeof(float));
    for (size_t k = 0; k < (size_t)N * N; ++k) dye[3 * k] = dye[3 * k + 1] = dye[3 * k + 2] = m[k];
    DGT_CHECK_OK(dg_fluid2d_write(f, DG_FLUID2D_DYE, dye, 3 * (size_t)N * N));
    free(dye);
}

static void test_shade(dg_context *ctx, dg_fluid2d_engine engine, const char *name) {
    dg_fluid2d *f = make(ctx, engine);
    if (!f) return;
    float m[N * N];
    const float gx = 0.03f, gy = 0.01f; /* density per cell along x and y */
    for (int j = 0; j < N; ++j)
        for (int i = 0; i < N; ++i) m[j * N + i] = gx * (i + 0.5f) + gy * (j + 0.5f);
    write_dye(f, m);
    /* (light, expected factor before the clamp): density_scale 2, so the
     * factor is 1 - dot((2 gx, 2 gy), light) */
    const dg_vec2 lights[4] = {{1, 0}, {0, 0}, {3, 4}, {-3, 4}};
    const dg_vec2 unit[4] = {{1, 0}, {0, 1}, {0.6f, 0.8f}, {-0.6f, 0.8f}};
    float worst = 0.0f;
    for (int l = 0; l < 4; ++l) {
        dg_fluid2d_render_desc d;
        memset(&d, 0, sizeof d);
        d.shade = true;
        d.nearest = true;
        d.light_direction = lights[l];
        dg_image img = draw(ctx, f, &d, 0.0f);
        float s = 1.0f - 2.0f * (gx * unit[l].x + gy * unit[l].y);
        s = fminf(fmaxf(s, 0.35f), 1.0f);
        for (int j = 1; j < N - 1; j += 3)
            for (int i = 1; i < N - 1; i += 3) {
                float mm = m[j * N + i], a = 1.0f - expf(-2.0f * mm);
                float want = fminf(mm, 1.0f) * a / mm * s;
                worst = fmaxf(worst, fabsf(px(&img, i, j, 0) - want));
            }
        if (l == 2) dgt_save(&img, "fluid2d_light_shade");
        dg_image_free(&img);
    }
    printf("%s shade: worst |pixel - formula| %.4f (4 directions)\n", name, worst);
    DGT_CHECK_MSG(worst <= 2.5f / 255.0f, "%s: shaded ramp off the formula by %.4f", name, worst);
    dg_fluid2d_destroy(f);
}

/* One direction of the bloom's blur over the w x h image src (3 floats per
 * pixel), edges clamped, weights normalised, the result rounded to 8 bits. */
static void blur(const float *src, float *dst, int dx, int dy, float sigma) {
    int taps = (int)ceilf(3.0f * sigma);
    taps = taps < 15 ? taps : 15;
    for (int j = 0; j < N; ++j)
        for (int i = 0; i < N; ++i)
            for (int c = 0; c < 3; ++c) {
                double s = 0.0, ws = 0.0;
                for (int k = -taps; k <= taps; ++k) {
                    int x = i + k * dx, y = j + k * dy;
                    x = x < 0 ? 0 : (x >= N ? N - 1 : x);
                    y = y < 0 ? 0 : (y >= N ? N - 1 : y);
                    double w = exp(-(double)(k * k) / (2.0 * sigma * sigma));
                    s += w * src[3 * (y * N + x) + c];
                    ws += w;
                }
                dst[3 * (j * N + i) + c] = q8((float)(s / ws));
            }
}

static void test_bloom(dg_context *ctx, dg_fluid2d_engine engine, const char *name) {
    dg_fluid2d *f = make(ctx, engine);
    if (!f) return;
    float m[N * N];
    memset(m, 0, sizeof m);
    m[16 * N + 15] = 1.0f; /* one cell: colour 1 - exp(-2) = 0.865, above the threshold */
    write_dye(f, m);
    dg_fluid2d_render_desc d;
    memset(&d, 0, sizeof d);
    d.nearest = true;
    dg_image plain = draw(ctx, f, &d, 0.0f);
    d.bloom = 4.0f;
    d.bloom_threshold = 0.5f;
    d.bloom_radius = 1.5f;
    dg_image lit = draw(ctx, f, &d, 0.0f);
    dgt_save(&lit, "fluid2d_light_bloom");
    static float b[3 * N * N], t[3 * N * N], g[3 * N * N];
    for (int j = 0; j < N; ++j)
        for (int i = 0; i < N; ++i) {
            float c[3], mx = 0.0f;
            for (int k = 0; k < 3; ++k) mx = fmaxf(mx, c[k] = px(&plain, i, j, k));
            for (int k = 0; k < 3; ++k) b[3 * (j * N + i) + k] = mx > 0.0f ? c[k] * fmaxf(mx - 0.5f, 0.0f) / mx : 0.0f;
        }
    blur(b, t, 1, 0, 1.5f);
    blur(t, g, 0, 1, 1.5f);
    float worst = 0.0f;
    double added = 0.0, bright = 0.0, beyond = 0.0;
    for (int j = 0; j < N; ++j)
        for (int i = 0; i < N; ++i) {
            float want = q8(px(&plain, i, j, 0) + 4.0f * g[3 * (j * N + i)]);
            float got = px(&lit, i, j, 0);
            worst = fmaxf(worst, fabsf(got - want));
            added += got - px(&plain, i, j, 0);
            bright += b[3 * (j * N + i)];
            if (abs(i - 15) > 5 || abs(j - 16) > 5) beyond += got;
        }
    printf("%s bloom: worst |pixel - blur| %.4f, added %.3f = %.3f x (bloom x bright part), at the spot %.3f -> %.3f, "
           "2 cells away %.3f, beyond the taps %.3f\n",
           name, worst, added, added / (4.0 * bright), px(&plain, 15, 16, 0), px(&lit, 15, 16, 0), px(&lit, 17, 16, 0),
           beyond);
    DGT_CHECK_MSG(worst <= 3.0f / 255.0f, "%s: bloom off the Gaussian by %.4f", name, worst);
    /* the kernel is normalised: 8-bit rounding of the small tails loses a few per cent */
    DGT_CHECK_MSG(fabs(added / (4.0 * bright) - 1.0) <= 0.15, "%s: bloom added %.3f for %.3f", name, added, 4.0 * bright);
    DGT_CHECK_MSG(px(&lit, 17, 16, 0) >= 4.0f / 255.0f, "%s: no glow two cells from the spot", name);
    DGT_CHECK_MSG(beyond == 0.0, "%s: bloom beyond its taps (%.3f)", name, beyond);
    dg_image_free(&plain);
    dg_image_free(&lit);
    dg_fluid2d_destroy(f);
}

static void test_rays(dg_context *ctx, dg_fluid2d_engine engine, const char *name) {
    dg_fluid2d *f = make(ctx, engine);
    if (!f) return;
    float m[N * N];
    memset(m, 0, sizeof m);
    for (int j = 12; j < 20; ++j)
        for (int i = 12; i < 20; ++i) m[j * N + i] = 3.0f;
    write_dye(f, m);
    dg_fluid2d_render_desc d;
    memset(&d, 0, sizeof d);
    d.nearest = true;
    d.rays = 0.8f;
    d.rays_length = 16.0f; /* one cell per sample */
    dg_image img = draw(ctx, f, &d, 1.0f);
    dgt_save(&img, "fluid2d_light_rays");
    /* below the block the 16 samples upwards (rows 6..21 from row 5) meet
     * its 8 rows of alpha 1 - exp(-6) */
    const float a = q8(1.0f - expf(-6.0f));
    const float behind = px(&img, 15, 5, 0), beside = px(&img, 5, 5, 0), above = px(&img, 15, 25, 0);
    const float want = 1.0f - 0.8f * 8.0f * a / 16.0f;
    printf("%s rays: behind the block %.3f (formula %.3f), beside %.3f, above %.3f\n", name, behind, want, beside, above);
    DGT_CHECK_NEAR(behind, want, 2.0 / 255.0);
    DGT_CHECK_NEAR(beside, 1.0, 1.0 / 255.0);
    DGT_CHECK_NEAR(above, 1.0, 1.0 / 255.0);
    /* half as far below the block's bottom: 8 of the 16 samples still, from row 11 */
    DGT_CHECK_NEAR(px(&img, 15, 11, 0), want, 2.0 / 255.0);
    dg_image_free(&img);
    dg_fluid2d_destroy(f);
}

static void test_errors(dg_context *ctx, bool fixed) {
    dg_fluid2d *f = make(ctx, DG_FLUID2D_ENGINE_AUTO);
    if (!f) return;
    dg_fluid2d_render_desc d;
    memset(&d, 0, sizeof d);
    d.bloom = -1.0f;
    DGT_CHECK_ERR(dg_fluid2d_render(f, &d), DG_ERR_INVALID_ARGUMENT);
    d.bloom = NAN;
    DGT_CHECK_ERR(dg_fluid2d_render(f, &d), DG_ERR_INVALID_ARGUMENT);
    d.bloom = 0.0f;
    d.rays = 2.0f;
    DGT_CHECK_ERR(dg_fluid2d_render(f, &d), DG_ERR_INVALID_ARGUMENT);
    d.rays = 0.0f;
    d.bloom_radius = 6.0f;
    DGT_CHECK_ERR(dg_fluid2d_render(f, &d), DG_ERR_INVALID_ARGUMENT);
    d.bloom_radius = 0.0f;
    d.light_direction = (dg_vec2){INFINITY, 0.0f};
    DGT_CHECK_ERR(dg_fluid2d_render(f, &d), DG_ERR_INVALID_ARGUMENT);
    d.light_direction = (dg_vec2){0.0f, 0.0f};
    d.bloom = 1.0f;
    d.rays = 0.5f;
    if (fixed) DGT_CHECK_ERR(dg_fluid2d_render(f, &d), DG_ERR_UNSUPPORTED);
    else DGT_CHECK_OK(dg_fluid2d_render(f, &d));
    DGT_CHECK_OK(dg_fluid2d_render(f, NULL)); /* still usable */
    dg_fluid2d_destroy(f);
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    dg_context *ctx = dgt_context(N, N);
    if (!ctx) return dgt_end();
    bool fixed = dg_context_backend(ctx) == DG_BACKEND_FIXED;
    test_shade(ctx, DG_FLUID2D_ENGINE_CPU, "cpu");
    if (!fixed) {
        test_shade(ctx, DG_FLUID2D_ENGINE_GPU, "gpu");
        test_bloom(ctx, DG_FLUID2D_ENGINE_CPU, "cpu");
        test_bloom(ctx, DG_FLUID2D_ENGINE_GPU, "gpu");
        test_rays(ctx, DG_FLUID2D_ENGINE_CPU, "cpu");
        test_rays(ctx, DG_FLUID2D_ENGINE_GPU, "gpu");
    }
    test_errors(ctx, fixed);
    dg_context_destroy(ctx);
    return dgt_end();
}
