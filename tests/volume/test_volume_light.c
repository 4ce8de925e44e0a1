/* The 3D look against answers worked out here:
 *  - fire as emission: a uniform slab of constant temperature seen through
 *    its depth L has the closed form C = e / sigma (1 - exp(-sigma L)), with
 *    e = emission * x^4 * dg_blackbody_rgb(6500 K x) at a ramp point x; after
 *    the tone curve, exposure * C through the ACES fit and sRGB (computed
 *    here). CPU ray cast (cpu), ray march (es2, es3), ES 1.1 shear-warp
 *    without the curve (es1, which refuses the curve);
 *  - self-shadowing: light falling along -y, a dense slab over the left
 *    half of a thin layer; the thin layer's scattered light on the left is
 *    that on the right times exp(-sigma_b * integral of the slab's density)
 *    (everything else along the two paths is the same). CPU ray cast (cpu)
 *    and ray march (es2, es3) against that and against each other;
 *  - the box hidden: a uniform cube seen face on has a hard edge where its
 *    side projects (alpha jumps from 0 to 1 - exp(-sigma L) in one pixel);
 *    with edge_fade the largest pixel-to-pixel alpha step falls below a
 *    bound, on the CPU ray cast, ray march and the ES 1.1 shear-warp;
 *  - es1's 8-bit slices: thin uniform smoke seen sheared and magnified,
 *    against the CPU ray cast: the old ordered dither made its residual a
 *    crosshatch repeating every 4 voxels;
 *  - the smoke's shadow on the scene: a floor under half a box of smoke
 *    darkens by exp(-sigma h) there and not beside it (es2, es3). */
#include "dgtest.h"
#include "dmgl/dmgl.h"
#include "vtest_common.h"

#include <stdio.h>
#include <string.h>

#define W 40
#define H 40

static double aces_srgb(double v) {
    v = v > 0.0 ? v : 0.0;
    double a = (v * (2.51 * v + 0.03)) / (v * (2.43 * v + 0.59) + 0.14);
    a = a < 0.0 ? 0.0 : (a > 1.0 ? 1.0 : a);
    return a <= 0.0031308 ? 12.92 * a : 1.055 * pow(a, 1.0 / 2.4) - 0.055;
}

/* ---- fire slab ------------------------------------------------------------ */

#define SLAB_N 12
#define SLAB_SIGMA 1.5   /* extinction per object unit at the slab's density */
#define SLAB_EMISSION 7.0f
#define SLAB_X (10.0f / 15.0f) /* a ramp point: 4333 K */

static dg_volume *fire_slab(void) {
    dg_volume_desc d = {SLAB_N, SLAB_N, SLAB_N, {0, 0, 0}, true};
    dg_volume *v = NULL;
    DGT_CHECK_OK(dg_volume_create(&d, &v));
    if (!v) return NULL;
    float *den = dg_volume_density(v), *tmp = dg_volume_temperature(v);
    for (int i = 0; i < SLAB_N * SLAB_N * SLAB_N; ++i) {
        den[i] = 0.5f;
        tmp[i] = SLAB_X; /* temperature range [0, 1] */
    }
    dg_volume_touch(v);
    return v;
}

/* Grey soot (a display colour, outside the tone curve) of extinction
 * 2 * SLAB_SIGMA at density 1, blackbody emission. */
#define SLAB_SOOT 0.15
static dg_transfer_function *fire_tf(void) {
    dg_transfer_function_desc td = dg_transfer_function_fire((float)(2.0 * SLAB_SIGMA), SLAB_EMISSION, 0.0f, 1.0f);
    td.points[0].r = td.points[0].g = td.points[0].b = (float)SLAB_SOOT;
    td.points[1].r = td.points[1].g = td.points[1].b = (float)SLAB_SOOT;
    dg_transfer_function *tf = NULL;
    DGT_CHECK_OK(dg_transfer_function_create(&td, &tf));
    return tf;
}

/* Closed form along the slab's depth (L = 1): the soot's colour times A
 * plus the emission, the latter tone-mapped when exposure > 0. */
static void slab_closed_form(double exposure, double out[4]) {
    dg_vec3 bb = dg_blackbody_rgb(6500.0f * SLAB_X);
    const double x4 = pow(SLAB_X, 4.0), e[3] = {SLAB_EMISSION * x4 * bb.x, SLAB_EMISSION * x4 * bb.y, SLAB_EMISSION * x4 * bb.z};
    double a = 1.0 - exp(-SLAB_SIGMA);
    for (int c = 0; c < 3; ++c) {
        out[c] = e[c] / SLAB_SIGMA * a;
        if (exposure > 0.0) out[c] = aces_srgb(exposure * out[c]);
        out[c] += SLAB_SOOT * a; /* the scattered colour, not tone-mapped */
    }
    out[3] = a;
}

/* Largest channel error over the central 10 x 10 pixels. */
static double central_error(const dg_volume_image *img, const double want[4], double got[4]) {
    double worst = 0;
    for (int k = 0; k < 4; ++k) got[k] = 0;
    for (int y = H / 2 - 5; y < H / 2 + 5; ++y)
        for (int x = W / 2 - 5; x < W / 2 + 5; ++x)
            for (int k = 0; k < 4; ++k) {
                double g = img->rgba[((size_t)y * W + x) * 4 + k];
                worst = fmax(worst, fabs(g - want[k]));
                got[k] += g / 100.0;
            }
    return worst;
}

static void check_slab(const char *who, const dg_volume_image *img, double exposure, double tol) {
    double want[4], got[4];
    slab_closed_form(exposure, want);
    double err = central_error(img, want, got);
    printf("fire slab %-12s exposure %.1f: want (%.4f %.4f %.4f %.4f) got (%.4f %.4f %.4f %.4f) max err %.5f (tol "
           "%.4f)\n",
           who, exposure, want[0], want[1], want[2], want[3], got[0], got[1], got[2], got[3], err, tol);
    DGT_CHECK_MSG(err <= tol, "%s: fire slab off the closed form by %.5f > %.4f", who, err, tol);
}

static void test_cpu_fire_slab(void) {
    dg_volume *vol = fire_slab();
    dg_transfer_function *tf = fire_tf();
    dg_volume_image img;
    DGT_CHECK_OK(dg_volume_image_alloc(W, H, &img));
    dg_volume_view view = vt_orbit_view(0.0f, 0.0f, 3.0f, false);
    /* the ray cast's midpoint rule is exact on a uniform field: float
     * rounding only (measured 3e-7); the emission's 4 ramp colours and the
     * tone curve are the documented ones */
    DGT_CHECK_OK(dg_volume_raycast_cpu(vol, tf, &view, NULL, &img));
    check_slab("ray cast", &img, 0.0, 1e-5);
    dg_raycast_desc cd;
    memset(&cd, 0, sizeof cd);
    cd.tone = DG_VOLUME_TONE_ACES;
    cd.exposure = 1.5f;
    DGT_CHECK_OK(dg_volume_raycast_cpu(vol, tf, &view, &cd, &img));
    check_slab("ray cast", &img, 1.5, 1e-5);
    /* the old piecewise ramp at x = 2/3 was orange (1, 0.57, 0.13): the
     * blackbody at 4333 K is a paler, yellower white */
    dg_vec3 bb = dg_blackbody_rgb(6500.0f * SLAB_X);
    DGT_CHECK_MSG(bb.x == 1.0f && bb.y > 0.6f && bb.z > 0.3f, "blackbody at 4333 K is (%.3f %.3f %.3f)", bb.x, bb.y,
                  bb.z);
    cd.exposure = -1.0f;
    DGT_CHECK(dg_volume_raycast_cpu(vol, tf, &view, &cd, &img) == DG_ERR_INVALID_ARGUMENT);
    cd.exposure = 1.0f;
    cd.tone = (dg_volume_tone)7;
    DGT_CHECK(dg_volume_raycast_cpu(vol, tf, &view, &cd, &img) == DG_ERR_INVALID_ARGUMENT);
    dg_volume_image_free(&img);
    dg_transfer_function_destroy(tf);
    dg_volume_destroy(vol);
}

/* ---- self-shadowing -------------------------------------------------------- */

#define SH_N 24
#define SH_SIGMA 4.0       /* extinction at density 1 */
#define SH_THIN 0.05f      /* the lit layer, y < 1/2 */
#define SH_SLAB 1.0f       /* the slab over the left half, 1/2 < y < 3/4 */

static dg_volume *shadow_scene(void) {
    dg_volume_desc d = {SH_N, SH_N, SH_N, {0, 0, 0}, false};
    dg_volume *v = NULL;
    DGT_CHECK_OK(dg_volume_create(&d, &v));
    if (!v) return NULL;
    float *den = dg_volume_density(v);
    for (int z = 0; z < SH_N; ++z)
        for (int y = 0; y < SH_N; ++y)
            for (int x = 0; x < SH_N; ++x) {
                float f = 0.0f;
                if (y < SH_N / 2) f = SH_THIN;
                else if (y < 3 * SH_N / 4 && x < SH_N / 2) f = SH_SLAB;
                den[x + SH_N * (y + (size_t)SH_N * z)] = f;
            }
    dg_volume_touch(v);
    return v;
}

/* The slab's optical depth along the light: sigma * density * 1/4 (the
 * integral of the trilinear field over a run of whole cells is the sum of
 * their values times the cell size). */
static double slab_transmittance(void) { return exp(-SH_SIGMA * SH_SLAB * 0.25); }

/* Mean colour (red) over a 4 x 4 block centred at object point (ox, oy) of
 * the face-on view (ortho +-0.9). */
static double block_red(const dg_volume_image *img, double ox, double oy) {
    int cx = (int)((ox / 1.8 + 0.5) * W), cy = (int)((oy / 1.8 + 0.5) * H);
    double s = 0;
    for (int y = cy - 2; y < cy + 2; ++y)
        for (int x = cx - 2; x < cx + 2; ++x) s += img->rgba[((size_t)y * W + x) * 4] / 16.0;
    return s;
}

/* Left over right: ambient removed, the ratio of the light reaching the
 * two halves (colour = A * albedo * (ambient + T_light), A the same). */
static double shadow_ratio(const dg_volume_image *img, double ambient, double albedo, double *left, double *right) {
    const double a = 1.0 - exp(-SH_SIGMA * SH_THIN * 1.0); /* along the whole depth */
    *left = block_red(img, -0.25, -0.2) / (a * albedo) - ambient;
    *right = block_red(img, 0.25, -0.2) / (a * albedo) - ambient;
    return *left / *right;
}

static dg_raycast_desc shadow_cast(void) {
    dg_raycast_desc cd;
    memset(&cd, 0, sizeof cd);
    cd.light_dir = dg_v3(0.0f, -1.0f, 0.0f);
    cd.ambient = dg_v3(0.1f, 0.1f, 0.1f);
    cd.light_steps = 64;
    return cd;
}

static void check_ratio(const char *who, const dg_volume_image *img, double tol) {
    double l, r, ratio = shadow_ratio(img, 0.1, 0.85, &l, &r), want = slab_transmittance();
    printf("self-shadow %-10s: light reaching the thin layer left %.4f right %.4f, ratio %.4f, analytic "
           "exp(-sigma int rho) %.4f (tol %.3f)\n",
           who, l, r, ratio, want, tol);
    DGT_CHECK_MSG(fabs(ratio - want) <= tol, "%s: shadowed/lit %.4f, analytic %.4f (tol %.3f)", who, ratio, want, tol);
    DGT_CHECK_MSG(r > 0.8, "%s: the unshadowed half receives %.3f of the light (thin smoke above: > 0.8)", who, r);
}

static void test_cpu_shadow(void) {
    dg_volume *vol = shadow_scene();
    dg_transfer_function_desc td = dg_transfer_function_smoke((float)SH_SIGMA);
    dg_transfer_function *tf = NULL;
    DGT_CHECK_OK(dg_transfer_function_create(&td, &tf));
    dg_volume_image img;
    DGT_CHECK_OK(dg_volume_image_alloc(W, H, &img));
    dg_volume_view view = vt_orbit_view(0.0f, 0.0f, 3.0f, false);
    dg_raycast_desc cd = shadow_cast();
    DGT_CHECK_OK(dg_volume_raycast_cpu(vol, tf, &view, &cd, &img));
    /* midpoint light march, 64 steps over at most 1/2 to the top face:
     * measured error 0.0011 */
    check_ratio("ray cast", &img, 0.005);
    cd.light_steps = 65;
    DGT_CHECK(dg_volume_raycast_cpu(vol, tf, &view, &cd, &img) == DG_ERR_INVALID_ARGUMENT);
    dg_volume_image_free(&img);
    dg_transfer_function_destroy(tf);
    dg_volume_destroy(vol);
}

/* ---- the box's edge --------------------------------------------------------- */

#define EDGE_N 16
#define EDGE_FADE 0.2f

/* Largest alpha step between neighbouring pixels along x. */
static double max_alpha_step(const dg_volume_image *img) {
    double m = 0;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x + 1 < W; ++x)
            m = fmax(m, fabs(img->rgba[((size_t)y * W + x + 1) * 4 + 3] - img->rgba[((size_t)y * W + x) * 4 + 3]));
    return m;
}

/* The closed form of the faded cube's largest step: on the middle row the
 * ray at object x crosses the field sigma * w(x) * w(z) along z, w the
 * smoothstep fade over EDGE_FADE of the side; w(z) integrates to
 * 1 - EDGE_FADE, so alpha = 1 - exp(-sigma w(x) (1 - EDGE_FADE)). */
static double fade_w(double u) {
    if (u <= 0.0 || u >= 1.0) return 0.0;
    double q = fmin(u, 1.0 - u) / EDGE_FADE;
    q = q > 1.0 ? 1.0 : q;
    return q * q * (3.0 - 2.0 * q);
}
static double edge_expected_step(double sigma) {
    double m = 0, prev = 0;
    for (int px = 0; px < W; ++px) {
        double u = ((px + 0.5) / W - 0.5) * 1.8 + 0.5;
        double a = 1.0 - exp(-sigma * fade_w(u) * (1.0 - EDGE_FADE));
        if (px > 0) m = fmax(m, fabs(a - prev));
        prev = a;
    }
    return m;
}

static void test_cpu_edge(void) {
    dg_volume *vol = vt_uniform_cube(EDGE_N, 0.25f);
    dg_transfer_function_desc td = dg_transfer_function_smoke(8.0f);
    dg_transfer_function *tf = NULL;
    DGT_CHECK_OK(dg_transfer_function_create(&td, &tf));
    dg_volume_image img;
    DGT_CHECK_OK(dg_volume_image_alloc(W, H, &img));
    dg_volume_view view = vt_orbit_view(0.0f, 0.0f, 3.0f, false);
    dg_raycast_desc cd;
    memset(&cd, 0, sizeof cd);
    DGT_CHECK_OK(dg_volume_raycast_cpu(vol, tf, &view, &cd, &img));
    double hard = max_alpha_step(&img);
    cd.edge_fade = EDGE_FADE;
    DGT_CHECK_OK(dg_volume_raycast_cpu(vol, tf, &view, &cd, &img));
    /* the ray cast's quadrature of w(z): measured 0.0005 off the closed form */
    double soft = max_alpha_step(&img), want = edge_expected_step(2.0), bound = want + 0.005;
    printf("box edge, ray cast: largest alpha step %.4f without fade, %.4f with edge_fade %.2f (closed form %.4f, "
           "bound %.4f)\n",
           hard, soft, (double)EDGE_FADE, want, bound);
    DGT_CHECK_MSG(hard > 0.8, "the hard edge steps by %.3f only (1 - exp(-2) = 0.86)", hard);
    DGT_CHECK_MSG(soft <= bound, "edge_fade leaves a step of %.4f > %.4f", soft, bound);
    cd.edge_fade = 0.6f;
    DGT_CHECK(dg_volume_raycast_cpu(vol, tf, &view, &cd, &img) == DG_ERR_INVALID_ARGUMENT);
    dg_volume_image_free(&img);
    dg_transfer_function_destroy(tf);
    dg_volume_destroy(vol);
}

/* ---- GL renderers ------------------------------------------------------------ */

static dg_context *g_ctx;
static dg_render_target *g_rt;

static void setup_target(void) {
    const dg_caps *c = dg_context_caps(g_ctx);
    dg_render_target_desc d;
    memset(&d, 0, sizeof d);
    d.width = W;
    d.height = H;
    d.color_format = c->float_render ? DG_FORMAT_RGBA32F : c->half_float_render ? DG_FORMAT_RGBA16F : DG_FORMAT_RGBA8;
    DGT_CHECK_OK(dg_render_target_create(g_ctx, &d, &g_rt));
}

static dg_result draw_gl(dg_volume_renderer *r, const dg_volume *vol, const dg_transfer_function *tf,
                         const dg_volume_view *view, const dg_volume_draw_desc *dd, dg_volume_image *img) {
    dg_render_target_bind(g_rt);
    dg_clear(g_ctx, 0, 0, 0, 0);
    dg_result res = dg_volume_renderer_draw(r, vol, tf, view, dd);
    if (res == DG_OK) res = dg_read_pixels_float(g_ctx, 0, 0, W, H, img->rgba);
    return res;
}

static void test_gl_fire_slab(dg_volume_renderer *r, bool fixed) {
    dg_volume *vol = fire_slab();
    dg_transfer_function *tf = fire_tf();
    dg_volume_image img;
    DGT_CHECK_OK(dg_volume_image_alloc(W, H, &img));
    dg_volume_view view = vt_orbit_view(0.0f, 0.0f, 3.0f, false);
    dg_volume_draw_desc dd;
    memset(&dd, 0, sizeof dd);
    const char *who = dg_volume_method_name(dg_volume_renderer_method(r));
    /* linear: C < 1 here, so 8 bits hold it. Ray march: the 256-entry
     * transfer texture and half-float fields, measured 0.0008; ES 1.1: 8-bit
     * slices and blending, measured 0.011 */
    DGT_CHECK_OK(draw_gl(r, vol, tf, &view, &dd, &img));
    check_slab(who, &img, 0.0, fixed ? 0.02 : 0.003);
    dd.tone = DG_VOLUME_TONE_ACES;
    dd.exposure = 1.5f;
    if (fixed) {
        DGT_CHECK(draw_gl(r, vol, tf, &view, &dd, &img) == DG_ERR_UNSUPPORTED);
        dd.tone = DG_VOLUME_TONE_NONE; /* still usable after the refusal */
        DGT_CHECK_OK(draw_gl(r, vol, tf, &view, &dd, &img));
    } else {
        /* the curve's slope is below 1.3 here: the linear error, measured 0.0009 */
        DGT_CHECK_OK(draw_gl(r, vol, tf, &view, &dd, &img));
        check_slab(who, &img, 1.5, 0.004);
    }
    dg_volume_image_free(&img);
    dg_transfer_function_destroy(tf);
    dg_volume_destroy(vol);
}

static void test_gl_shadow(dg_volume_renderer *r, bool fixed) {
    dg_volume *vol = shadow_scene();
    dg_transfer_function_desc td = dg_transfer_function_smoke((float)SH_SIGMA);
    dg_transfer_function *tf = NULL;
    DGT_CHECK_OK(dg_transfer_function_create(&td, &tf));
    dg_volume_image img, ref;
    DGT_CHECK_OK(dg_volume_image_alloc(W, H, &img));
    DGT_CHECK_OK(dg_volume_image_alloc(W, H, &ref));
    dg_volume_view view = vt_orbit_view(0.0f, 0.0f, 3.0f, false);
    dg_raycast_desc cd = shadow_cast();
    dg_volume_draw_desc dd;
    memset(&dd, 0, sizeof dd);
    dd.light_dir = cd.light_dir;
    dd.ambient = cd.ambient;
    dd.light_steps = cd.light_steps;
    DGT_CHECK_OK(draw_gl(r, vol, tf, &view, &dd, &img));
    /* ray march: the 256-entry extinction table and half-float densities,
     * measured 0.0015; ES 1.1: the light march from voxel centres (the same
     * ratio) and 8-bit slices, measured 0.01 */
    check_ratio(fixed ? "es1 slices" : "ray march", &img, fixed ? 0.03 : 0.006);
    if (fixed) {
        /* the CPU shear-warp has no self-shadowing: a clear refusal */
        dg_volume_renderer_desc rd;
        memset(&rd, 0, sizeof rd);
        rd.method = DG_VOLUME_SHEAR_WARP_CPU;
        dg_volume_renderer *cpu = NULL;
        DGT_CHECK_OK(dg_volume_renderer_create(g_ctx, &rd, &cpu));
        if (cpu) DGT_CHECK(draw_gl(cpu, vol, tf, &view, &dd, &img) == DG_ERR_UNSUPPORTED);
        dg_volume_renderer_destroy(cpu);
    }
    cd.step = fixed ? 1.0f : 0.5f; /* the renderer's step */
    DGT_CHECK_OK(dg_volume_raycast_cpu(vol, tf, &view, &cd, &ref));
    double rmse = 1;
    DGT_CHECK_OK(dg_volume_image_rmse(&img, &ref, &rmse));
    /* measured 0.0011 (es3), 0.0011 (es2), 0.029 (es1: 8-bit slices and
     * blending, the same bias as in test_volume_oracle's es1 bound) */
    const double bound = fixed ? 0.04 : 0.003;
    printf("self-shadow %s vs CPU ray cast: RMSE %.5f (bound %.3f)\n", fixed ? "es1 slices" : "ray march", rmse, bound);
    DGT_CHECK_MSG(rmse <= bound, "self-shadowed image off the CPU ray cast: RMSE %.5f > %.3f", rmse, bound);
    dg_volume_image_free(&img);
    dg_volume_image_free(&ref);
    dg_transfer_function_destroy(tf);
    dg_volume_destroy(vol);
}

static void test_gl_edge(dg_volume_renderer *r, bool fixed) {
    dg_volume *vol = vt_uniform_cube(EDGE_N, 0.25f);
    dg_transfer_function_desc td = dg_transfer_function_smoke(8.0f);
    dg_transfer_function *tf = NULL;
    DGT_CHECK_OK(dg_transfer_function_create(&td, &tf));
    dg_volume_image img, ref;
    DGT_CHECK_OK(dg_volume_image_alloc(W, H, &img));
    DGT_CHECK_OK(dg_volume_image_alloc(W, H, &ref));
    dg_volume_view view = vt_orbit_view(0.0f, 0.0f, 3.0f, false);
    dg_volume_draw_desc dd;
    memset(&dd, 0, sizeof dd);
    const char *who = dg_volume_method_name(dg_volume_renderer_method(r));
    DGT_CHECK_OK(draw_gl(r, vol, tf, &view, &dd, &img));
    double hard = max_alpha_step(&img);
    dd.edge_fade = EDGE_FADE;
    DGT_CHECK_OK(draw_gl(r, vol, tf, &view, &dd, &img));
    /* ray march: the step and half-float fields, measured +0.001; ES 1.1:
     * the fade at voxel centres, interpolated bilinearly, 8 bits, measured
     * +0.01 */
    double soft = max_alpha_step(&img), want = edge_expected_step(2.0), bound = want + (fixed ? 0.03 : 0.008);
    printf("box edge, %s: largest alpha step %.4f without fade, %.4f with edge_fade %.2f (closed form %.4f, bound "
           "%.4f)\n",
           who, hard, soft, (double)EDGE_FADE, want, bound);
    DGT_CHECK_MSG(hard > 0.6, "%s: the hard edge steps by %.3f only", who, hard);
    DGT_CHECK_MSG(soft <= bound, "%s: edge_fade leaves a step of %.4f > %.4f", who, soft, bound);
    if (!fixed) {
        dg_raycast_desc cd;
        memset(&cd, 0, sizeof cd);
        cd.step = 0.5f;
        cd.edge_fade = EDGE_FADE;
        DGT_CHECK_OK(dg_volume_raycast_cpu(vol, tf, &view, &cd, &ref));
        double rmse = 1;
        DGT_CHECK_OK(dg_volume_image_rmse(&img, &ref, &rmse));
        printf("edge fade ray march vs CPU ray cast: RMSE %.5f (bound 0.002)\n", rmse);
        DGT_CHECK_MSG(rmse <= 0.002, "faded ray march off the CPU ray cast: RMSE %.5f", rmse);
        /* jitter: the same image on average, each pixel within a step's
         * quadrature of it */
        dd.jitter = true;
        DGT_CHECK_OK(draw_gl(r, vol, tf, &view, &dd, &img));
        DGT_CHECK_OK(dg_volume_image_rmse(&img, &ref, &rmse));
        printf("jittered ray march vs CPU ray cast: RMSE %.5f (bound 0.004)\n", rmse);
        DGT_CHECK_MSG(rmse <= 0.004, "jittered ray march off the CPU ray cast: RMSE %.5f", rmse);
    }
    dg_volume_image_free(&img);
    dg_volume_image_free(&ref);
    dg_transfer_function_destroy(tf);
    dg_volume_destroy(vol);
}

/* es1's dither: thin uniform smoke, 16^3 magnified to 3.3 pixels a voxel,
 * seen from yaw 0.2, pitch 0.3 (principal axis z, both slice axes
 * sheared). The residual against the CPU ray cast is rounding noise; an
 * ordered dither makes it a pattern that repeats every 4 voxels along the
 * slice axes (the crosshatch: a ray crosses the texels i + a s, j + b s and
 * its thresholds, hence its error, are the same 4 voxels over), so the
 * residual's correlation with itself 4 voxels along x (13 pixels) tells
 * the two apart. */
#define DI_S 96
#define DI_N 16
static void test_fixed_dither(dg_volume_renderer *r) {
    dg_volume *vol = vt_uniform_cube(DI_N, 0.05f);
    dg_transfer_function_desc td = dg_transfer_function_smoke(4.0f);
    dg_transfer_function *tf = NULL;
    DGT_CHECK_OK(dg_transfer_function_create(&td, &tf));
    dg_render_target_desc rd;
    memset(&rd, 0, sizeof rd);
    rd.width = rd.height = DI_S;
    rd.color_format = DG_FORMAT_RGBA8;
    dg_render_target *rt = NULL;
    DGT_CHECK_OK(dg_render_target_create(g_ctx, &rd, &rt));
    dg_volume_image img, ref;
    DGT_CHECK_OK(dg_volume_image_alloc(DI_S, DI_S, &img));
    DGT_CHECK_OK(dg_volume_image_alloc(DI_S, DI_S, &ref));
    dg_volume_view view = vt_orbit_view(0.2f, 0.3f, 3.0f, false);
    if (rt && vol && tf) {
        dg_render_target_bind(rt);
        dg_clear(g_ctx, 0, 0, 0, 0);
        DGT_CHECK_OK(dg_volume_renderer_draw(r, vol, tf, &view, NULL));
        DGT_CHECK_OK(dg_read_pixels_float(g_ctx, 0, 0, DI_S, DI_S, img.rgba));
        DGT_CHECK_OK(dg_volume_raycast_cpu(vol, tf, &view, NULL, &ref));
    }
    /* pixels whose 5x5 neighbourhood lies inside the smoke (alpha > 0.1) */
#define DI_A(im, x, y) ((double)(im).rgba[((size_t)(y) * DI_S + (x)) * 4 + 3])
#define DI_IN(x, y) (DI_A(ref, (x) - 2, (y) - 2) > 0.1 && DI_A(ref, (x) + 2, (y) + 2) > 0.1 && \
                     DI_A(ref, (x) - 2, (y) + 2) > 0.1 && DI_A(ref, (x) + 2, (y) - 2) > 0.1)
    double mean = 0;
    int count = 0;
    for (int y = 2; y < DI_S - 2; ++y)
        for (int x = 2; x < DI_S - 2; ++x)
            if (DI_IN(x, y)) mean += DI_A(img, x, y) - DI_A(ref, x, y), ++count;
    mean = count ? mean / count : 0.0;
    const int lag = (int)floor(4.0 * DI_S / 1.8 / DI_N + 0.5);
    double sab = 0, saa = 0, sbb = 0;
    for (int y = 2; y < DI_S - 2; ++y)
        for (int x = 2; x + lag < DI_S - 2; ++x) {
            if (!DI_IN(x, y) || !DI_IN(x + lag, y)) continue;
            double a = DI_A(img, x, y) - DI_A(ref, x, y) - mean, b = DI_A(img, x + lag, y) - DI_A(ref, x + lag, y) - mean;
            sab += a * b;
            saa += a * a;
            sbb += b * b;
        }
#undef DI_IN
#undef DI_A
    double corr = saa > 0 && sbb > 0 ? sab / sqrt(saa * sbb) : 1.0;
    /* measured 0.10 with the hashed thresholds, 0.51 with the old ordered
     * (Bayer) dither stepped by 7 a slice */
    printf("es1 thin smoke: residual against the ray cast (mean %.5f over %d pixels) correlated %.3f with itself 4 "
           "voxels (%d pixels) along x (bound 0.3)\n",
           mean, count, corr, lag);
    DGT_CHECK_MSG(count > 1000, "only %d interior pixels", count);
    DGT_CHECK_MSG(corr <= 0.3, "es1 slices: the residual repeats every 4 voxels (correlation %.3f): a dither pattern",
                  corr);
    dg_render_target_bind(g_rt);
    dg_render_target_destroy(rt);
    dg_volume_image_free(&img);
    dg_volume_image_free(&ref);
    dg_transfer_function_destroy(tf);
    dg_volume_destroy(vol);
}

/* The smoke's shadow on the scene: a floor under a volume whose left half
 * holds smoke of extinction 1 per unit through the box's height 1, lit
 * straight down. Floor colour = ambient + light * T (white material):
 * T = exp(-1) under the smoke, 1 beside it. */
static void test_gl_scene_shadow(void) {
    const int n = 16;
    dg_volume_desc vd = {n, n, n, {0, 0, 0}, false};
    dg_volume *vol = NULL;
    DGT_CHECK_OK(dg_volume_create(&vd, &vol));
    if (!vol) return;
    float *den = dg_volume_density(vol);
    for (int i = 0; i < n * n * n; ++i) den[i] = (i % n) < n / 2 ? 0.5f : 0.0f;
    dg_volume_touch(vol);
    dg_transfer_function_desc td = dg_transfer_function_smoke(2.0f);
    dg_transfer_function *tf = NULL;
    DGT_CHECK_OK(dg_transfer_function_create(&td, &tf));
    dg_volume_shadow *vs = NULL;
    DGT_CHECK_OK(dg_volume_shadow_create(g_ctx, NULL, &vs));
    const dg_vec3 down = dg_v3(0.0f, -1.0f, 0.0f);
    DGT_CHECK_OK(dg_volume_shadow_update(vs, vol, tf, NULL, down));
    /* the CPU lookup: the layers at depth 1/2 and below the box (8-bit) */
    float t_mid = 0, t_floor = 0, t_above = 0, t_beside = 0;
    DGT_CHECK_OK(dg_volume_shadow_transmittance(vs, dg_v3(-0.25f, 0.0f, 0.0f), &t_mid));
    DGT_CHECK_OK(dg_volume_shadow_transmittance(vs, dg_v3(-0.25f, -0.6f, 0.0f), &t_floor));
    DGT_CHECK_OK(dg_volume_shadow_transmittance(vs, dg_v3(-0.25f, 0.7f, 0.0f), &t_above));
    DGT_CHECK_OK(dg_volume_shadow_transmittance(vs, dg_v3(0.25f, -0.6f, 0.0f), &t_beside));
    printf("volume shadow map: T at half depth %.4f (exp(-1/2) = %.4f), below %.4f (exp(-1) = %.4f), above %.4f, "
           "beside %.4f\n",
           t_mid, exp(-0.5), t_floor, exp(-1.0), t_above, t_beside);
    DGT_CHECK(fabs(t_mid - exp(-0.5)) < 0.005 && fabs(t_floor - exp(-1.0)) < 0.005);
    DGT_CHECK(t_above == 1.0f && t_beside > 0.995f);

    dg_mesh_data pd;
    dg_mesh *floor_mesh = NULL;
    DGT_CHECK_OK(dg_mesh_data_plane(2.0f, 1, 1.0f, &pd));
    DGT_CHECK_OK(dg_mesh_create(g_ctx, &pd, &floor_mesh));
    dg_mesh_data_free(&pd);
    dg_set_camera(g_ctx, dg_mat4_look_at(dg_v3(0, 3, 0), dg_v3(0, 0, 0), dg_v3(0, 0, -1)),
                  dg_mat4_ortho(-0.9f, 0.9f, -0.9f, 0.9f, 0.1f, 10.0f));
    dg_light light;
    memset(&light, 0, sizeof light);
    light.type = DG_LIGHT_DIRECTIONAL;
    light.direction = down;
    light.color = dg_v3(0.8f, 0.8f, 0.8f);
    light.ambient = dg_v3(0.1f, 0.1f, 0.1f);
    dg_set_light(g_ctx, &light);
    dg_material mat = dg_material_default();
    mat.diffuse = dg_v4(1, 1, 1, 1);
    dg_draw_desc dd;
    memset(&dd, 0, sizeof dd);
    dd.mesh = floor_mesh;
    dd.material = &mat;
    dd.model = dg_mat4_translate(dg_v3(0.0f, -0.6f, 0.0f));
    float px[2][2][4]; /* [with shadow][left/right] */
    for (int with = 0; with < 2 && floor_mesh; ++with) {
        DGT_CHECK_OK(dg_set_volume_shadow(g_ctx, with ? vs : NULL));
        dg_render_target_bind(g_rt);
        dg_clear(g_ctx, 0, 0, 0, 1);
        DGT_CHECK_OK(dg_draw(g_ctx, &dd));
        const int xs[2] = {(int)((-0.25 / 1.8 + 0.5) * W), (int)((0.25 / 1.8 + 0.5) * W)};
        for (int side = 0; side < 2; ++side)
            DGT_CHECK_OK(dg_read_pixels_float(g_ctx, xs[side], H / 2, 1, 1, px[with][side]));
    }
    const double want = 0.1 + 0.8 * exp(-1.0);
    printf("floor under the plume %.4f (want 0.1 + 0.8 exp(-1) = %.4f), beside %.4f (without the shadow %.4f / "
           "%.4f)\n",
           px[1][0][0], want, px[1][1][0], px[0][0][0], px[0][1][0]);
    /* 8-bit layers: measured 0.001 off */
    DGT_CHECK_MSG(fabs(px[1][0][0] - want) < 0.006, "floor under the plume %.4f, want %.4f", px[1][0][0], want);
    DGT_CHECK_MSG(fabs(px[1][1][0] - px[0][1][0]) < 1e-3, "the floor beside the plume changed: %.4f -> %.4f",
                  px[0][1][0], px[1][1][0]);
    DGT_CHECK_MSG(fabs(px[0][0][0] - 0.9) < 0.003, "the unshadowed floor is %.4f, not 0.9", px[0][0][0]);
    DGT_CHECK_OK(dg_set_volume_shadow(g_ctx, NULL));
    DGT_CHECK(dg_volume_shadow_update(vs, vol, tf, NULL, dg_v3(0, 0, 0)) == DG_ERR_INVALID_ARGUMENT);
    dg_mesh_destroy(floor_mesh);
    dg_volume_shadow_destroy(vs);
    dg_transfer_function_destroy(tf);
    dg_volume_destroy(vol);
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    if (!dgt_profile_name()) {
        test_cpu_fire_slab();
        test_cpu_shadow();
        test_cpu_edge();
        return dgt_end();
    }
    g_ctx = dgt_context(W, H);
    if (!g_ctx) return dgt_end();
    setup_target();
    dg_volume_renderer *r = NULL;
    if (g_rt) DGT_CHECK_OK(dg_volume_renderer_create(g_ctx, NULL, &r));
    if (r) {
        bool fixed = dg_volume_renderer_method(r) == DG_VOLUME_SHEAR_WARP_FIXED;
        test_gl_fire_slab(r, fixed);
        test_gl_edge(r, fixed);
        test_gl_shadow(r, fixed);
        if (fixed) {
            test_fixed_dither(r);
            dg_volume_shadow *vs = NULL;
            DGT_CHECK(dg_volume_shadow_create(g_ctx, NULL, &vs) == DG_ERR_UNSUPPORTED && vs == NULL);
        } else {
            test_gl_scene_shadow();
        }
    }
    dg_volume_renderer_destroy(r);
    dg_render_target_destroy(g_rt);
    dg_context_destroy(g_ctx);
    return dgt_end();
}
