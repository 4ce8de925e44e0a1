/* fluid2d rendering on every profile: the smoke layer composited over the
 * scene as the premultiplied formula says, fire emission from the
 * blackbody ramp, the debug views, the GPU engine's picture against the CPU
 * engine's (es2, es3), the CPU engine's fields drawn through a texture on
 * ES 1.1. */
#include "f2_util.h"

#include <stdio.h>

#define RW 96
#define RH 96

static dg_fluid2d *make(dg_context *ctx, dg_fluid2d_engine engine, int n, const dg_fluid2d_params *p) {
    dg_fluid2d_desc d = f2_desc(n, n);
    d.engine = engine;
    if (p) d.params = *p;
    dg_fluid2d *f = NULL;
    DGT_CHECK_OK(dg_fluid2d_create(ctx, &d, &f));
    return f;
}

static void fill(dg_fluid2d *f, dg_fluid2d_field field, const float *value) {
    int w, h;
    dg_fluid2d_size(f, &w, &h);
    int c = dg_fluid2d_field_components(field);
    size_t n = (size_t)w * h;
    float *buf = malloc(n * (size_t)c * sizeof(float));
    for (size_t k = 0; k < n; ++k)
        for (int i = 0; i < c; ++i) buf[k * (size_t)c + (size_t)i] = value[i];
    DGT_CHECK_OK(dg_fluid2d_write(f, field, buf, n * (size_t)c));
    free(buf);
}

/* Centre pixel of the framebuffer after clearing to bg and rendering. */
static void render_centre(dg_context *ctx, dg_fluid2d *f, const dg_fluid2d_render_desc *d, const float bg[3],
                          float out[4], const char *save) {
    DGT_CHECK_OK(dg_context_bind_default(ctx));
    dg_clear(ctx, bg[0], bg[1], bg[2], 1.0f);
    DGT_CHECK_OK(dg_fluid2d_render(f, d));
    dg_image img = dgt_read(ctx);
    dgt_pixel(&img, RW / 2, RH / 2, out);
    if (save) dgt_save(&img, save);
    dg_image_free(&img);
}

/* The fire colour worked out here: x = t / t_white is 6500 K * x, the
 * ramp's entries x_k * dg_blackbody_rgb(6500 K * x_k) at x_k = k / 16 are
 * interpolated linearly, scaled by the exposure, then the ACES fit
 * (Narkowicz 2015) and the sRGB encoding. */
static float aces_srgb(float v) {
    float a = (v * (2.51f * v + 0.03f)) / (v * (2.43f * v + 0.59f) + 0.14f);
    a = fminf(fmaxf(a, 0.0f), 1.0f);
    return a <= 0.0031308f ? 12.92f * a : 1.055f * powf(a, 1.0f / 2.4f) - 0.055f;
}

static dg_vec3 fire_expected(float x, float exposure) {
    int k = (int)(x * 16.0f);
    float a = x * 16.0f - (float)k, x0 = (float)k / 16.0f, x1 = (float)(k + 1) / 16.0f;
    dg_vec3 c0 = dg_blackbody_rgb(6500.0f * x0), c1 = dg_blackbody_rgb(6500.0f * x1), e;
    e.x = aces_srgb(exposure * (x0 * c0.x + a * (x1 * c1.x - x0 * c0.x)));
    e.y = aces_srgb(exposure * (x0 * c0.y + a * (x1 * c1.y - x0 * c0.y)));
    e.z = aces_srgb(exposure * (x0 * c0.z + a * (x1 * c1.z - x0 * c0.z)));
    return e;
}

static void test_analytic(dg_context *ctx, dg_fluid2d_engine engine, const char *tag) {
    dg_fluid2d_params p;
    memset(&p, 0, sizeof p);
    p.burn_rate = 1.0f; /* fire on: temperature emits */
    dg_fluid2d *f = make(ctx, engine, 16, &p);
    if (!f) return;
    const float bg[3] = {0.2f, 0.4f, 0.6f};
    const float dye[3] = {0.3f, 0.15f, 0.06f}, temp = 1.2f;
    fill(f, DG_FLUID2D_DYE, dye);
    fill(f, DG_FLUID2D_TEMPERATURE, &temp);
    dg_fluid2d_render_desc d;
    memset(&d, 0, sizeof d);
    d.density_scale = 3.0f;
    float px[4];
    char name[64];
    snprintf(name, sizeof name, "fluid2d_smoke_%s", tag);
    render_centre(ctx, f, &d, bg, px, name);
    /* Expected: m = max dye = 0.3, a = 1 - exp(-3 m), premultiplied colour
     * a * dye / m plus the emission of T = 1.2 with white at 4 (x = 0.3,
     * 1950 K), seen through the half of the smoke in front (exp(-1.5 m)),
     * tone-mapped, over bg. */
    float m = 0.3f, a = 1.0f - expf(-3.0f * m);
    dg_vec3 e = dg_fluid2d_fire_color(temp, 4.0f), es = fire_expected(0.3f, expf(-1.5f * m));
    float want[3];
    for (int k = 0; k < 3; ++k) {
        float src = fminf(a * dye[k] / m + (&es.x)[k], 1.0f);
        want[k] = fminf(src + bg[k] * (1.0f - a), 1.0f); /* the framebuffer saturates */
    }
    /* 8-bit colour texture, 8-bit framebuffer: 3/255 */
    for (int k = 0; k < 3; ++k) DGT_CHECK_NEAR(px[k], want[k], 3.0 / 255.0);
    /* The ramp itself (exposure 1): at x = 0.3 between two entries, at an
     * entry (x = 0.5, 3250 K), and white-hot (6500 K; float rounding 1e-5) */
    const float xs[3] = {0.3f, 0.5f, 0.999f};
    for (int n = 0; n < 3; ++n) {
        dg_vec3 c = dg_fluid2d_fire_color(4.0f * xs[n], 4.0f), w = fire_expected(xs[n], 1.0f);
        DGT_CHECK_NEAR(c.x, w.x, 1e-5f);
        DGT_CHECK_NEAR(c.y, w.y, 1e-5f);
        DGT_CHECK_NEAR(c.z, w.z, 1e-5f);
    }
    dg_vec3 c05 = dg_fluid2d_fire_color(2.0f, 4.0f); /* 3250 K is orange: red > green > blue */
    DGT_CHECK(c05.x > c05.y && c05.y > c05.z);

    /* Velocity view: uniform (6, -3) cells/s with scale 12 -> (0.75, 0.375, 0.5). */
    float vel[2] = {6.0f, -3.0f};
    fill(f, DG_FLUID2D_VELOCITY_FACES, vel);
    d.view = DG_FLUID2D_VIEW_VELOCITY;
    d.velocity_scale = 12.0f;
    render_centre(ctx, f, &d, bg, px, NULL);
    DGT_CHECK_NEAR(px[0], 0.75f, 3.0 / 255.0);
    DGT_CHECK_NEAR(px[1], 0.375f, 3.0 / 255.0);
    DGT_CHECK_NEAR(px[2], 0.5f, 3.0 / 255.0);
    /* Pressure view: q = -0.4 with scale 0.5 -> blue 0.8. */
    float q = -0.4f;
    fill(f, DG_FLUID2D_PRESSURE, &q);
    d.view = DG_FLUID2D_VIEW_PRESSURE;
    d.pressure_scale = 0.5f;
    render_centre(ctx, f, &d, bg, px, NULL);
    DGT_CHECK_NEAR(px[0], 0.0f, 3.0 / 255.0);
    DGT_CHECK_NEAR(px[2], 0.8f, 3.0 / 255.0);
    /* Temperature view: the ramp at full strength. */
    d.view = DG_FLUID2D_VIEW_TEMPERATURE;
    render_centre(ctx, f, &d, bg, px, NULL);
    for (int k = 0; k < 3; ++k) DGT_CHECK_NEAR(px[k], (&e.x)[k], 3.0 / 255.0);
    /* A sub-rectangle leaves the rest of the framebuffer alone. */
    DGT_CHECK_OK(dg_context_bind_default(ctx));
    dg_clear(ctx, bg[0], bg[1], bg[2], 1.0f);
    d.view = DG_FLUID2D_VIEW_TEMPERATURE;
    d.x = 0;
    d.y = 0;
    d.width = RW / 2;
    d.height = RH / 2;
    DGT_CHECK_OK(dg_fluid2d_render(f, &d));
    dg_image img = dgt_read(ctx);
    dgt_pixel(&img, RW / 4, RH - RH / 4, px); /* bottom-left quarter (y from the top) */
    DGT_CHECK_NEAR(px[0], e.x, 3.0 / 255.0);
    dgt_pixel(&img, RW - 4, 4, px); /* top right: untouched */
    DGT_CHECK_NEAR(px[0], bg[0], 2.0 / 255.0);
    DGT_CHECK_NEAR(px[2], bg[2], 2.0 / 255.0);
    dg_image_free(&img);
    /* Bad render arguments. */
    memset(&d, 0, sizeof d);
    d.view = (dg_fluid2d_view)42;
    DGT_CHECK_ERR(dg_fluid2d_render(f, &d), DG_ERR_INVALID_ARGUMENT);
    memset(&d, 0, sizeof d);
    d.density_scale = NAN;
    DGT_CHECK_ERR(dg_fluid2d_render(f, &d), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_fluid2d_render(NULL, NULL), DG_ERR_INVALID_ARGUMENT);
    dg_fluid2d_destroy(f);
}

/* A smoke plume simulated and drawn by one engine. */
static dg_image plume(dg_context *ctx, dg_fluid2d_engine engine, const char *name) {
    dg_fluid2d_params p;
    memset(&p, 0, sizeof p);
    p.buoyancy_temperature = 30.0f;
    p.vorticity = 0.3f;
    dg_fluid2d *f = make(ctx, engine, 32, &p);
    dg_image img;
    memset(&img, 0, sizeof img);
    if (!f) return img;
    for (int s = 0; s < 12; ++s) {
        dg_fluid2d_splat_desc sp;
        memset(&sp, 0, sizeof sp);
        sp.position = (dg_vec2){16.0f, 6.0f};
        sp.radius = 3.0f;
        sp.velocity = (dg_vec2){4.0f, 10.0f};
        sp.dye = dg_v3(0.9f, 0.6f, 0.3f);
        sp.temperature = 0.5f;
        DGT_CHECK_OK(dg_fluid2d_splat(f, &sp));
        DGT_CHECK_OK(dg_fluid2d_step(f, 1.0f / 30.0f));
    }
    DGT_CHECK_OK(dg_context_bind_default(ctx));
    dg_clear(ctx, 0.1f, 0.1f, 0.15f, 1.0f);
    dg_fluid2d_render_desc d;
    memset(&d, 0, sizeof d);
    d.shade = true;
    DGT_CHECK_OK(dg_fluid2d_render(f, &d));
    img = dgt_read(ctx);
    dgt_save(&img, name);
    dg_fluid2d_destroy(f);
    return img;
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    dg_context *ctx = dgt_context(RW, RH);
    if (!ctx) return dgt_end();
    bool fixed = dg_context_backend(ctx) == DG_BACKEND_FIXED;
    test_analytic(ctx, DG_FLUID2D_ENGINE_CPU, "cpu");
    if (!fixed) test_analytic(ctx, DG_FLUID2D_ENGINE_GPU, "gpu");
    /* AUTO picks the GPU engine on the shader backend, the CPU engine on ES 1.1. */
    dg_fluid2d_desc d = f2_desc(8, 8);
    d.engine = DG_FLUID2D_ENGINE_AUTO;
    dg_fluid2d *f = NULL;
    DGT_CHECK_OK(dg_fluid2d_create(ctx, &d, &f));
    DGT_CHECK(dg_fluid2d_get_engine(f) == (fixed ? DG_FLUID2D_ENGINE_CPU : DG_FLUID2D_ENGINE_GPU));
    dg_fluid2d_destroy(f);
    if (fixed) {
        d.engine = DG_FLUID2D_ENGINE_GPU;
        DGT_CHECK_ERR(dg_fluid2d_create(ctx, &d, &f), DG_ERR_UNSUPPORTED);
    } else {
        d = f2_desc(dg_context_caps(ctx)->max_texture_size + 1, 8);
        d.engine = DG_FLUID2D_ENGINE_GPU;
        DGT_CHECK_ERR(dg_fluid2d_create(ctx, &d, &f), DG_ERR_INVALID_ARGUMENT);
    }
    dg_image cpu = plume(ctx, DG_FLUID2D_ENGINE_CPU, "fluid2d_plume_cpu");
    if (!fixed) {
        /* Same simulation, same colours: the GPU picture matches the CPU's
         * within 4/255 on all but a few edge pixels (float32 storage on
         * es3, half floats on es2). */
        dg_image gpu = plume(ctx, DG_FLUID2D_ENGINE_GPU, "fluid2d_plume_gpu");
        dgt_check_similar(&gpu, &cpu, "fluid2d_plume_gpu_vs_cpu", 4, 0.01);
        dg_image_free(&gpu);
    }
    /* The plume is visible: smoke brightens the centre column over the background. */
    float px[4];
    dgt_pixel(&cpu, RW / 2, RH / 2, px);
    DGT_CHECK_MSG(px[0] > 0.2f, "no smoke in the middle of the picture (red %g)", px[0]);
    dg_image_free(&cpu);
    dg_context_destroy(ctx);
    return dgt_end();
}
