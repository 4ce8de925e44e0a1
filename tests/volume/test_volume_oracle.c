/* Volume renderers against answers worked out here, not against each other:
 *  - a two-layer volume seen along -z, an emissive thin layer in front of a
 *    dark absorbing one and the reverse; the colour of the composite is the
 *    emission-absorption integral of dmgl/volume.h along the ray, which the
 *    test evaluates itself by fine quadrature of the documented model
 *    (trilinear field, exact transfer function). Alpha is the same in both
 *    orders (1 - T_front T_back) but the colour is not (C_front + T_front
 *    C_back): any renderer that composites in the wrong order is off by
 *    ~0.5. Checked on the CPU shear-warp and the CPU ray cast (cpu), the
 *    ES 1.1 shear-warp (es1) and ray marching (es2, es3);
 *  - ray marching against the converged CPU ray cast (step 0.05) on smooth
 *    smoke, with a bound set from the measured error (margin <= 1.5x). */
#include "dgtest.h"
#include "dmgl/dmgl.h"
#include "vtest_common.h"

#include <stdio.h>
#include <string.h>

#define W 32
#define H 32
#define N 24

/* front_emits: the z > 0 half (facing the camera at +z) is the thin hot
 * layer, the z < 0 half the dense cold one; else the reverse. */
static dg_volume *two_layers(bool front_emits) {
    dg_volume_desc d = {N, N, N, {0, 0, 0}, true};
    dg_volume *v = NULL;
    DGT_CHECK_OK(dg_volume_create(&d, &v));
    if (!v) return NULL;
    float *den = dg_volume_density(v), *tmp = dg_volume_temperature(v);
    for (int z = 0; z < N; ++z) {
        bool front = z >= N / 2, hot = front == front_emits;
        for (int i = 0; i < N * N; ++i) {
            den[(size_t)z * N * N + i] = hot ? 0.1f : 1.0f;
            tmp[(size_t)z * N * N + i] = hot ? 1.0f : 0.0f;
        }
    }
    dg_volume_touch(v);
    return v;
}

/* White thin smoke turning black where dense; orange emission when hot. */
static dg_transfer_function *layer_tf(void) {
    dg_transfer_function_desc td;
    memset(&td, 0, sizeof td);
    td.density_max = 1.0f;
    td.extinction = 4.0f;
    td.point_count = 2;
    td.points[0] = (dg_tf_point){0.0f, 1.0f, 1.0f, 1.0f, 0.0f};
    td.points[1] = (dg_tf_point){1.0f, 0.0f, 0.0f, 0.0f, 1.0f};
    td.temperature_min = 0.0f;
    td.temperature_max = 1.0f;
    td.emission = 1.0f;
    td.emission_count = 2;
    td.emission_points[0] = (dg_tf_emission_point){0.0f, 0.0f, 0.0f, 0.0f};
    td.emission_points[1] = (dg_tf_emission_point){1.0f, 1.0f, 0.5f, 0.2f};
    dg_transfer_function *tf = NULL;
    DGT_CHECK_OK(dg_transfer_function_create(&td, &tf));
    return tf;
}

/* The documented model along the central ray (x = y = 0, from z = +0.5 to
 * -0.5): the field is piecewise linear between voxel centres along z and
 * clamped to the edge; front-to-back midpoint quadrature with 20000 steps
 * (converged to < 1e-6). */
static void closed_form(bool front_emits, const dg_transfer_function *tf, double out[4]) {
    const int steps = 20000;
    const double ds = 1.0 / steps;
    double c[3] = {0, 0, 0}, T = 1.0;
    for (int s = 0; s < steps; ++s) {
        double z = 0.5 - (s + 0.5) * ds;            /* object space */
        double g = (z + 0.5) * N - 0.5;              /* voxel-centre coordinate */
        if (g < 0) g = 0;
        if (g > N - 1) g = N - 1;
        int k0 = (int)floor(g);
        if (k0 > N - 2) k0 = N - 2;
        double f = g - k0;
        bool front0 = k0 >= N / 2, front1 = k0 + 1 >= N / 2;
        double d0 = front0 == front_emits ? 0.1 : 1.0, d1 = front1 == front_emits ? 0.1 : 1.0;
        double t0 = front0 == front_emits ? 1.0 : 0.0, t1 = front1 == front_emits ? 1.0 : 0.0;
        dg_tf_sample sm = dg_transfer_function_eval(tf, (float)(d0 + f * (d1 - d0)), (float)(t0 + f * (t1 - t0)));
        double a = 1.0 - exp(-sm.extinction * ds);
        double col[3] = {sm.r, sm.g, sm.b}, em[3] = {sm.er, sm.eg, sm.eb};
        for (int k = 0; k < 3; ++k) {
            /* over one step: scattering colour with the step's opacity,
             * emission integrated against the step's decay */
            double e = sm.extinction > 0 ? em[k] * a / sm.extinction : em[k] * ds;
            c[k] += T * (col[k] * a + e);
        }
        T *= 1.0 - a;
    }
    out[0] = c[0];
    out[1] = c[1];
    out[2] = c[2];
    out[3] = 1.0 - T;
}

static dg_volume_view front_view(void) {
    /* camera on +z looking at the origin, parallel: the central rays cross
     * both layers along the whole depth */
    return vt_orbit_view(0.0f, 0.0f, 3.0f, false);
}

/* Max channel difference over the central 8 x 8 pixels (|x|, |y| < 0.23 in
 * object space: well inside the box) against the closed form. */
static double central_error(const dg_volume_image *img, const double want[4], double got_out[4]) {
    double worst = 0;
    for (int k = 0; k < 4; ++k) got_out[k] = 0;
    for (int y = H / 2 - 4; y < H / 2 + 4; ++y)
        for (int x = W / 2 - 4; x < W / 2 + 4; ++x)
            for (int k = 0; k < 4; ++k) {
                double g = img->rgba[((size_t)y * W + x) * 4 + k];
                worst = fmax(worst, fabs(g - want[k]));
                got_out[k] += g / 64.0;
            }
    return worst;
}

static void report(const char *who, bool front_emits, const double want[4], const double got[4], double err,
                   double tol) {
    printf("%-18s %-14s want (%.4f %.4f %.4f %.4f) got (%.4f %.4f %.4f %.4f) max err %.4f (tol %.3f)\n", who,
           front_emits ? "emissive front" : "absorbing front", want[0], want[1], want[2], want[3], got[0], got[1],
           got[2], got[3], err, tol);
    DGT_CHECK_MSG(err <= tol, "%s, %s: composite off the closed form by %.4f > %.3f", who,
                  front_emits ? "emissive front" : "absorbing front", err, tol);
}

/* The two orders differ by far more than any tolerance below: a check that
 * the scene can tell them apart at all. */
static void check_orders_differ(const dg_transfer_function *tf) {
    double a[4], b[4];
    closed_form(true, tf, a);
    closed_form(false, tf, b);
    printf("closed form: emissive front (%.4f %.4f %.4f %.4f), absorbing front (%.4f %.4f %.4f %.4f)\n", a[0], a[1],
           a[2], a[3], b[0], b[1], b[2], b[3]);
    DGT_CHECK_MSG(a[0] - b[0] > 0.4 && fabs(a[3] - b[3]) < 1e-6, "the two-layer scene does not separate the orders");
}

static void test_cpu_renderers(void) {
    dg_transfer_function *tf = layer_tf();
    if (!tf) return;
    check_orders_differ(tf);
    dg_shear_warp *sw = NULL;
    DGT_CHECK_OK(dg_shear_warp_create(NULL, &sw));
    dg_volume_image img;
    DGT_CHECK_OK(dg_volume_image_alloc(W, H, &img));
    dg_volume_view view = front_view();
    for (int order = 0; order < 2 && sw; ++order) {
        bool front_emits = order == 0;
        dg_volume *vol = two_layers(front_emits);
        double want[4], got[4];
        closed_form(front_emits, tf, want);
        DGT_CHECK_OK(dg_shear_warp_render_cpu(sw, vol, tf, &view, &img));
        /* shear-warp samples the voxel slices (one per voxel: the emission
         * and the interface fall on whole voxels), measured max error
         * 0.0179 (emissive front) and 0.0032; bound 0.025. The wrong order
         * is off by 0.55. */
        report("cpu shear-warp", front_emits, want, got, central_error(&img, want, got), 0.025);
        dg_raycast_desc rd = {.step = 0.1f, .termination = 1.0f};
        DGT_CHECK_OK(dg_volume_raycast_cpu(vol, tf, &view, &rd, &img));
        /* the ray cast (step 0.1 voxel) converges: measured 1e-4; bound 5e-4 */
        report("cpu ray cast", front_emits, want, got, central_error(&img, want, got), 5e-4);
        dg_volume_destroy(vol);
    }
    dg_volume_image_free(&img);
    dg_shear_warp_destroy(sw);
    dg_transfer_function_destroy(tf);
}

/* ---- GL renderers ------------------------------------------------------- */

static dg_context *g_ctx;
static dg_render_target *g_rt;
static bool g_float_rt;

static void setup_target(void) {
    const dg_caps *c = dg_context_caps(g_ctx);
    dg_render_target_desc d;
    memset(&d, 0, sizeof d);
    d.width = W;
    d.height = H;
    d.color_format = c->float_render ? DG_FORMAT_RGBA32F : c->half_float_render ? DG_FORMAT_RGBA16F : DG_FORMAT_RGBA8;
    g_float_rt = d.color_format != DG_FORMAT_RGBA8;
    DGT_CHECK_OK(dg_render_target_create(g_ctx, &d, &g_rt));
}

static void draw_gl(dg_volume_renderer *r, const dg_volume *vol, const dg_transfer_function *tf,
                    const dg_volume_view *view, dg_volume_image *img) {
    dg_render_target_bind(g_rt);
    dg_clear(g_ctx, 0, 0, 0, 0);
    DGT_CHECK_OK(dg_volume_renderer_draw(r, vol, tf, view, NULL));
    DGT_CHECK_OK(dg_read_pixels_float(g_ctx, 0, 0, W, H, img->rgba));
}

static void test_gl_layers(void) {
    dg_transfer_function *tf = layer_tf();
    dg_volume_renderer_desc rd;
    memset(&rd, 0, sizeof rd);
    dg_volume_renderer *r = NULL;
    DGT_CHECK_OK(dg_volume_renderer_create(g_ctx, &rd, &r));
    dg_volume_image img;
    DGT_CHECK_OK(dg_volume_image_alloc(W, H, &img));
    dg_volume_view view = front_view();
    bool fixed = r && dg_volume_renderer_method(r) == DG_VOLUME_SHEAR_WARP_FIXED;
    for (int order = 0; order < 2 && r && tf; ++order) {
        bool front_emits = order == 0;
        dg_volume *vol = two_layers(front_emits);
        double want[4], got[4];
        closed_form(front_emits, tf, want);
        draw_gl(r, vol, tf, &view, &img);
        /* ray marching (half-voxel steps, float target): measured max error
         * 0.0022 (es2, es3), bound 0.0035; ES 1.1 shear-warp (8-bit slices
         * and blending, voxel slices as on the CPU): measured 0.0207, bound
         * 0.03. The wrong order is off by 0.55. */
        report(dg_volume_method_name(dg_volume_renderer_method(r)), front_emits, want, got,
               central_error(&img, want, got), fixed ? 0.03 : 0.0035);
        dg_volume_destroy(vol);
    }
    dg_volume_image_free(&img);
    dg_volume_renderer_destroy(r);
    dg_transfer_function_destroy(tf);
}

/* Ray marching against the converged CPU ray cast on smooth smoke and fire,
 * three views. */
static void test_ray_march_converged(void) {
    dg_volume_renderer_desc rd;
    memset(&rd, 0, sizeof rd);
    rd.method = DG_VOLUME_RAY_MARCH;
    rd.termination = 1.0f;
    dg_volume_renderer *r = NULL;
    DGT_CHECK_OK(dg_volume_renderer_create(g_ctx, &rd, &r));
    dg_volume *smoke = vt_blobs(20, 20, 20, false, 11u), *fire = vt_blobs(16, 20, 16, true, 5u);
    dg_transfer_function_desc sd = dg_transfer_function_smoke(6.0f), fd = dg_transfer_function_fire(4.0f, 2.0f, 0, 1);
    dg_transfer_function *stf = NULL, *ftf = NULL;
    DGT_CHECK_OK(dg_transfer_function_create(&sd, &stf));
    DGT_CHECK_OK(dg_transfer_function_create(&fd, &ftf));
    dg_volume_image img, ref;
    DGT_CHECK_OK(dg_volume_image_alloc(W, H, &img));
    DGT_CHECK_OK(dg_volume_image_alloc(W, H, &ref));
    const float yaw[3] = {0.4f, 2.1f, 4.0f}, pitch[3] = {0.3f, -0.5f, 0.9f};
    /* measured RMSE on llvmpipe, worst of the three views: 1.0e-4 (es3,
     * float target), 0.7e-4 (es2, half target); bound 1.5x the worst */
    const double bound = 1.5e-4;
    double worst = 0;
    for (int v = 0; v < 3 && r; ++v) {
        dg_volume *vol = v == 2 ? fire : smoke;
        dg_transfer_function *tf = v == 2 ? ftf : stf;
        dg_volume_view view = vt_orbit_view(yaw[v], pitch[v], 2.6f, v == 1);
        dg_raycast_desc cd = {.step = 0.05f, .termination = 1.0f};
        DGT_CHECK_OK(dg_volume_raycast_cpu(vol, tf, &view, &cd, &ref));
        draw_gl(r, vol, tf, &view, &img);
        double rmse = 1;
        DGT_CHECK_OK(dg_volume_image_rmse(&img, &ref, &rmse));
        printf("ray march vs converged ray cast, view %d: RMSE %.5f (bound %.4f)\n", v, rmse, bound);
        worst = fmax(worst, rmse);
        DGT_CHECK_MSG(rmse <= bound, "view %d: ray march RMSE %.5f against the converged ray cast > %.4f", v, rmse,
                      bound);
    }
    printf("ray march worst RMSE %.5f\n", worst);
    dg_volume_image_free(&img);
    dg_volume_image_free(&ref);
    dg_volume_renderer_destroy(r);
    dg_transfer_function_destroy(stf);
    dg_transfer_function_destroy(ftf);
    dg_volume_destroy(smoke);
    dg_volume_destroy(fire);
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    if (!dgt_profile_name()) {
        test_cpu_renderers();
        return dgt_end();
    }
    g_ctx = dgt_context(W, H);
    if (!g_ctx) return dgt_end();
    setup_target();
    if (g_rt) {
        test_gl_layers();
        if (dg_context_backend(g_ctx) != DG_BACKEND_FIXED) test_ray_march_converged();
    }
    dg_render_target_destroy(g_rt);
    dg_context_destroy(g_ctx);
    return dgt_end();
}
