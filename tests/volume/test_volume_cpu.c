/* CPU volume renderers: analytic transmittance of a uniform cube, shear-warp
 * against the converged ray cast for random views, transfer functions, bad
 * input. */
#include "dgtest.h"
#include "dmgl/volume.h"
#include "vtest_common.h"

#include <stdlib.h>
#include <string.h>

/* The uniform cube: every renderer must give T = exp(-sigma L) for the
 * analytic path length L of each pixel whose ray stays two voxels away from
 * the cube's edges (the field is sampled, so edges are blurred by about a
 * voxel). Tolerance 2 % of T (the bound). Shear-warp integrates whole
 * slices, so a ray that enters or leaves through a side face of its slice
 * stack is off by up to a slice (the staircase of slice-based rendering);
 * for it the analytic L is checked on the rays through the two faces
 * perpendicular to its principal axis, where it is exact. */
static void check_cube(const char *what, dg_volume *cube, const dg_transfer_function *tf, float sigma,
                       const dg_volume_view *view, bool shear_warp) {
    const int W = 64, H = 64;
    dg_volume_image img;
    DGT_CHECK_OK(dg_volume_image_alloc(W, H, &img));
    dg_shear_warp *sw = NULL;
    int axis = -1;
    if (shear_warp) {
        DGT_CHECK_OK(dg_shear_warp_create(NULL, &sw));
        DGT_CHECK_OK(dg_shear_warp_render_cpu(sw, cube, tf, view, &img));
        dg_shear_warp_info info;
        DGT_CHECK_OK(dg_shear_warp_get_info(sw, &info));
        axis = info.principal_axis;
    } else {
        dg_raycast_desc rd = {.step = 0.25f, .termination = 1.0f};
        DGT_CHECK_OK(dg_volume_raycast_cpu(cube, tf, view, &rd, &img));
    }
    int checked = 0, bad = 0;
    double worst = 0.0;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            double L = 0.0;
            if (!vt_cube_path(view, x, y, W, H, 2.0 / 16.0, axis, &L)) continue;
            double expect = exp(-sigma * L);
            double got = 1.0 - img.rgba[((size_t)y * W + x) * 4 + 3];
            double rel = fabs(got - expect) / expect;
            if (rel > worst) worst = rel;
            if (rel > 0.02) ++bad;
            ++checked;
        }
    DGT_CHECK_MSG(checked >= 20, "%s: only %d pixels see the cube's interior", what, checked);
    DGT_CHECK_MSG(bad == 0, "%s: %d of %d pixels off exp(-sigma L) by > 2%% (worst %.3f%%)", what, bad, checked,
                  worst * 100.0);
    dg_shear_warp_destroy(sw);
    dg_volume_image_free(&img);
}

static void test_uniform_cube(void) {
    dg_volume *cube = vt_uniform_cube(16, 1.0f);
    const float sigma = 1.5f;
    dg_transfer_function_desc td = dg_transfer_function_smoke(sigma);
    dg_transfer_function *tf = NULL;
    DGT_CHECK_OK(dg_transfer_function_create(&td, &tf));
    struct {
        const char *name;
        float yaw, pitch;
        bool perspective;
    } views[] = {
        {"axis-aligned parallel", 0.0f, 0.0f, false},   {"axis-aligned perspective", 0.0f, 0.0f, true},
        {"oblique parallel 30/0", 0.52f, 0.0f, false},  {"oblique parallel 26/-17", 0.45f, -0.3f, false},
        {"oblique perspective 29/17", 0.5f, 0.3f, true}, {"side axis x (yaw 80)", 1.40f, 0.1f, false},
        {"top axis y (pitch 75)", 0.2f, 1.31f, true},   {"back (yaw 180)", 3.1f, 0.2f, false},
    };
    for (size_t v = 0; v < sizeof views / sizeof views[0]; ++v) {
        dg_volume_view view = vt_orbit_view(views[v].yaw, views[v].pitch, 3.0f, views[v].perspective);
        char name[128];
        snprintf(name, sizeof name, "shear-warp %s", views[v].name);
        check_cube(name, cube, tf, sigma, &view, true);
        snprintf(name, sizeof name, "ray cast %s", views[v].name);
        check_cube(name, cube, tf, sigma, &view, false);
    }
    dg_transfer_function_destroy(tf);
    dg_volume_destroy(cube);
}

/* Shear-warp against the converged ray cast of a smooth smoke volume. */
static void test_against_raycast(void) {
    dg_volume *vol = vt_blobs(24, 24, 24, false, 7u);
    dg_transfer_function_desc td = dg_transfer_function_smoke(6.0f);
    dg_transfer_function *tf = NULL;
    DGT_CHECK_OK(dg_transfer_function_create(&td, &tf));
    dg_shear_warp *sw = NULL;
    DGT_CHECK_OK(dg_shear_warp_create(NULL, &sw));
    const int W = 64, H = 64;
    dg_volume_image a, b, c;
    DGT_CHECK_OK(dg_volume_image_alloc(W, H, &a));
    DGT_CHECK_OK(dg_volume_image_alloc(W, H, &b));
    DGT_CHECK_OK(dg_volume_image_alloc(W, H, &c));
    uint32_t seed = 12345u;
    double worst = 0.0;
    for (int v = 0; v < 6; ++v) {
        float yaw = vt_rand(&seed) * 6.2832f, pitch = (vt_rand(&seed) - 0.5f) * 2.8f;
        bool persp = v % 2 == 1;
        dg_volume_view view = vt_orbit_view(yaw, pitch, 2.6f, persp);
        DGT_CHECK_OK(dg_shear_warp_render_cpu(sw, vol, tf, &view, &a));
        dg_raycast_desc rd = {.step = 0.1f, .termination = 1.0f};
        DGT_CHECK_OK(dg_volume_raycast_cpu(vol, tf, &view, &rd, &b));
        double rmse = 1.0;
        DGT_CHECK_OK(dg_volume_image_rmse(&a, &b, &rmse));
        /* 0.01 on the 0..1 scale: the accuracy target */
        DGT_CHECK_MSG(rmse < 0.01, "view %d (yaw %.2f pitch %.2f %s): shear-warp vs ray cast RMSE %.4f", v,
                      (double)yaw, (double)pitch, persp ? "perspective" : "parallel", rmse);
        if (rmse > worst) worst = rmse;
        if (v == 0) {
            /* the reference has converged: halving its step changes < 0.001 */
            dg_raycast_desc fine = {.step = 0.05f, .termination = 1.0f};
            DGT_CHECK_OK(dg_volume_raycast_cpu(vol, tf, &view, &fine, &c));
            double conv = 1.0;
            DGT_CHECK_OK(dg_volume_image_rmse(&b, &c, &conv));
            DGT_CHECK_MSG(conv < 0.001, "ray cast step 0.1 vs 0.05: RMSE %.5f", conv);
            /* and the volume is not trivially empty */
            double mean_a = 0.0;
            for (int i = 0; i < W * H; ++i) mean_a += b.rgba[i * 4 + 3];
            DGT_CHECK_MSG(mean_a / (W * H) > 0.05, "mean opacity %.3f: the test volume is nearly empty",
                          mean_a / (W * H));
        }
    }
    printf("shear-warp vs converged ray cast: worst RMSE %.4f over 6 views\n", worst);
    /* the intermediate image exists and holds the same total opacity order */
    dg_shear_warp_info info;
    DGT_CHECK_OK(dg_shear_warp_get_info(sw, &info));
    DGT_CHECK(info.intermediate_width >= 24 && info.intermediate_height >= 24);
    DGT_CHECK(info.samples > 0 && info.samples <= info.samples_possible);
    dg_volume_image inter;
    DGT_CHECK_OK(dg_shear_warp_copy_intermediate(sw, &inter));
    DGT_CHECK(inter.width == info.intermediate_width && inter.height == info.intermediate_height);
    dg_volume_image_free(&inter);

    /* skipping empty runs and early termination change nothing visible */
    dg_shear_warp_desc sd = {.termination = 1.0f, .intermediate_scale = 1.0f, .no_empty_skip = true};
    dg_shear_warp *full = NULL;
    DGT_CHECK_OK(dg_shear_warp_create(&sd, &full));
    dg_volume_view view = vt_orbit_view(0.8f, 0.4f, 2.6f, false);
    DGT_CHECK_OK(dg_shear_warp_render_cpu(sw, vol, tf, &view, &a));
    DGT_CHECK_OK(dg_shear_warp_render_cpu(full, vol, tf, &view, &b));
    double diff = 1.0;
    DGT_CHECK_OK(dg_volume_image_rmse(&a, &b, &diff));
    /* termination at 0.995 leaves at most 0.005 of opacity per ray */
    DGT_CHECK_MSG(diff < 0.002, "with vs without skipping: RMSE %.5f", diff);
    dg_shear_warp_info i1, i2;
    DGT_CHECK_OK(dg_shear_warp_get_info(sw, &i1));
    DGT_CHECK_OK(dg_shear_warp_get_info(full, &i2));
    DGT_CHECK_MSG(i1.samples < 0.8 * i2.samples, "skipping composited %.0f of %.0f samples", i1.samples, i2.samples);
    dg_shear_warp_destroy(full);

    dg_volume_image_free(&a);
    dg_volume_image_free(&b);
    dg_volume_image_free(&c);
    dg_shear_warp_destroy(sw);
    dg_transfer_function_destroy(tf);
    dg_volume_destroy(vol);
}

/* Fire: emission from temperature, shear-warp against the ray cast. */
static void test_fire(void) {
    dg_volume *vol = vt_blobs(20, 24, 20, true, 3u);
    /* emission 12: the blackbody ramp's x^4 brightness puts the blobs'
     * temperatures (up to 1) at a mean red of 0.05 */
    dg_transfer_function_desc td = dg_transfer_function_fire(4.0f, 12.0f, 0.0f, 1.0f);
    dg_transfer_function *tf = NULL;
    DGT_CHECK_OK(dg_transfer_function_create(&td, &tf));
    DGT_CHECK(dg_transfer_function_has_emission(tf));
    dg_shear_warp *sw = NULL;
    DGT_CHECK_OK(dg_shear_warp_create(NULL, &sw));
    dg_volume_image a, b;
    DGT_CHECK_OK(dg_volume_image_alloc(48, 48, &a));
    DGT_CHECK_OK(dg_volume_image_alloc(48, 48, &b));
    dg_volume_view view = vt_orbit_view(0.5f, 0.3f, 2.6f, true);
    DGT_CHECK_OK(dg_shear_warp_render_cpu(sw, vol, tf, &view, &a));
    dg_raycast_desc rd = {.step = 0.1f, .termination = 1.0f};
    DGT_CHECK_OK(dg_volume_raycast_cpu(vol, tf, &view, &rd, &b));
    double rmse = 1.0, red = 0.0;
    DGT_CHECK_OK(dg_volume_image_rmse(&a, &b, &rmse));
    for (int i = 0; i < 48 * 48; ++i) red += b.rgba[i * 4];
    DGT_CHECK_MSG(red / (48 * 48) > 0.02, "fire emits too little to test (mean red %.3f)", red / (48 * 48));
    DGT_CHECK_MSG(rmse < 0.01, "fire: shear-warp vs ray cast RMSE %.4f", rmse);
    dg_volume_image_free(&a);
    dg_volume_image_free(&b);
    dg_shear_warp_destroy(sw);
    dg_transfer_function_destroy(tf);
    dg_volume_destroy(vol);
}

static void test_transfer_function(void) {
    dg_transfer_function_desc td = dg_transfer_function_smoke(4.0f);
    dg_transfer_function *tf = NULL;
    DGT_CHECK_OK(dg_transfer_function_create(&td, &tf));
    const uint64_t version0 = dg_transfer_function_version(tf); /* unique per transfer function */
    /* opacity over a step: 1 - exp(-sigma d), sigma = 4 * density */
    DGT_CHECK_NEAR(dg_transfer_function_alpha(tf, 0.5f, 0.1f), 1.0 - exp(-0.2), 1e-6);
    DGT_CHECK_NEAR(dg_transfer_function_alpha(tf, 2.0f, 0.1f), 1.0 - exp(-0.4), 1e-6); /* clamps at max */
    DGT_CHECK_NEAR(dg_transfer_function_alpha(tf, -1.0f, 0.1f), 0.0, 1e-9);
    /* opacity correction composes: two half steps equal one full step */
    float a = 0.3f;
    float half = dg_opacity_correct(a, 1.0f, 0.5f);
    DGT_CHECK_NEAR(1.0 - (1.0 - half) * (1.0 - half), a, 1e-6);
    DGT_CHECK_NEAR(dg_opacity_correct(a, 1.0f, 2.0f), 1.0 - 0.7 * 0.7, 1e-6);
    dg_tf_sample s = dg_transfer_function_eval(tf, 0.25f, 0.0f);
    DGT_CHECK_NEAR(s.extinction, 1.0, 1e-6);
    DGT_CHECK_NEAR(s.r, 0.85, 1e-6);
    /* a stepped curve: opacity zero below 0.4, colour interpolated */
    dg_transfer_function_desc d2;
    memset(&d2, 0, sizeof d2);
    d2.extinction = 2.0f;
    d2.point_count = 3;
    d2.points[0] = (dg_tf_point){0.0f, 0, 0, 0, 0};
    d2.points[1] = (dg_tf_point){0.4f, 1, 0, 0, 0};
    d2.points[2] = (dg_tf_point){0.8f, 0, 0, 1, 1};
    DGT_CHECK_OK(dg_transfer_function_set(tf, &d2));
    s = dg_transfer_function_eval(tf, 0.6f, 0.0f);
    DGT_CHECK_NEAR(s.extinction, 1.0, 1e-6);
    DGT_CHECK_NEAR(s.r, 0.5, 1e-6);
    DGT_CHECK_NEAR(s.b, 0.5, 1e-6);
    DGT_CHECK_NEAR(dg_transfer_function_eval(tf, 0.3f, 0.0f).extinction, 0.0, 1e-9);
    DGT_CHECK(dg_transfer_function_version(tf) == version0 + 1);
    /* fire: emission rises with temperature */
    dg_transfer_function_desc fd = dg_transfer_function_fire(1.0f, 2.0f, 300.0f, 1500.0f);
    DGT_CHECK_OK(dg_transfer_function_set(tf, &fd));
    dg_tf_sample cold = dg_transfer_function_eval(tf, 0.0f, 300.0f), hot = dg_transfer_function_eval(tf, 0.0f, 1500.0f);
    DGT_CHECK_NEAR(cold.er + cold.eg + cold.eb, 0.0, 1e-9);
    DGT_CHECK_NEAR(hot.er, 2.0, 1e-6);
    DGT_CHECK(hot.eb > 0.0f && hot.eb < hot.er);
    dg_transfer_function_destroy(tf);
}

/* A thin smoke that a renderer with 8-bit opacity would drop keeps its
 * opacity: sigma * L = 0.002 gives opacity 0.002 (half of 1/255). */
static void test_thin_smoke(void) {
    dg_volume *cube = vt_uniform_cube(16, 0.002f);
    dg_transfer_function_desc td = dg_transfer_function_smoke(1.0f);
    dg_transfer_function *tf = NULL;
    DGT_CHECK_OK(dg_transfer_function_create(&td, &tf));
    dg_shear_warp *sw = NULL;
    DGT_CHECK_OK(dg_shear_warp_create(NULL, &sw));
    dg_volume_image img;
    DGT_CHECK_OK(dg_volume_image_alloc(32, 32, &img));
    dg_volume_view view = vt_orbit_view(0.0f, 0.0f, 3.0f, false);
    DGT_CHECK_OK(dg_shear_warp_render_cpu(sw, cube, tf, &view, &img));
    float a = img.rgba[((size_t)16 * 32 + 16) * 4 + 3];
    DGT_CHECK_NEAR(a, 1.0 - exp(-0.002), 2e-5);
    dg_volume_image_free(&img);
    dg_shear_warp_destroy(sw);
    dg_transfer_function_destroy(tf);
    dg_volume_destroy(cube);
}

/* Gradient lighting: a uniform volume has no gradient, so lighting leaves it
 * unchanged (exactly); on smooth smoke lit from +x the side facing the light
 * brightens relative to the other, and shear-warp (shaded voxels) agrees with
 * the ray cast (shaded samples) within RMSE 0.01. */
static void test_gradient_light(void) {
    dg_transfer_function_desc td = dg_transfer_function_smoke(6.0f);
    dg_transfer_function *tf = NULL;
    DGT_CHECK_OK(dg_transfer_function_create(&td, &tf));
    dg_volume_gradient_light light = {dg_v3(-1.0f, 0.0f, 0.0f), 0.2f};
    dg_shear_warp_desc sd = {.light = light};
    dg_shear_warp *lit = NULL, *plain = NULL;
    DGT_CHECK_OK(dg_shear_warp_create(&sd, &lit));
    DGT_CHECK_OK(dg_shear_warp_create(NULL, &plain));
    const int W = 48, H = 48;
    dg_volume_image a, b, c;
    DGT_CHECK_OK(dg_volume_image_alloc(W, H, &a));
    DGT_CHECK_OK(dg_volume_image_alloc(W, H, &b));
    DGT_CHECK_OK(dg_volume_image_alloc(W, H, &c));
    dg_volume_view view = vt_orbit_view(0.0f, 0.0f, 3.0f, false);

    dg_volume *cube = vt_uniform_cube(12, 1.0f);
    DGT_CHECK_OK(dg_shear_warp_render_cpu(lit, cube, tf, &view, &a));
    DGT_CHECK_OK(dg_shear_warp_render_cpu(plain, cube, tf, &view, &b));
    double d = 1.0;
    DGT_CHECK_OK(dg_volume_image_rmse(&a, &b, &d));
    DGT_CHECK_MSG(d < 1e-6, "lighting changed a uniform cube: RMSE %.2g", d);
    dg_volume_destroy(cube);

    dg_volume *vol = vt_blobs(24, 24, 24, false, 21u);
    DGT_CHECK_OK(dg_shear_warp_render_cpu(lit, vol, tf, &view, &a));
    DGT_CHECK_OK(dg_shear_warp_render_cpu(plain, vol, tf, &view, &b));
    dg_raycast_desc rd = {.step = 0.1f, .termination = 1.0f, .light = light};
    DGT_CHECK_OK(dg_volume_raycast_cpu(vol, tf, &view, &rd, &c));
    DGT_CHECK_OK(dg_volume_image_rmse(&a, &b, &d));
    DGT_CHECK_MSG(d > 0.02, "lighting has no visible effect (RMSE %.4f)", d);
    DGT_CHECK_OK(dg_volume_image_rmse(&a, &c, &d));
    DGT_CHECK_MSG(d < 0.01, "lit shear-warp vs lit ray cast: RMSE %.4f", d);
    printf("gradient light: shear-warp vs ray cast RMSE %.4f\n", d);
    /* brightness ratio lit / unlit, right (facing the light) vs left half */
    double ratio[2] = {0, 0}, wsum[2] = {0, 0};
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            size_t i = ((size_t)y * W + x) * 4;
            if (b.rgba[i] < 0.05f) continue;
            int side = x >= W / 2;
            ratio[side] += a.rgba[i] / b.rgba[i];
            wsum[side] += 1.0;
        }
    DGT_CHECK(wsum[0] > 0 && wsum[1] > 0);
    if (wsum[0] > 0 && wsum[1] > 0)
        DGT_CHECK_MSG(ratio[1] / wsum[1] > ratio[0] / wsum[0] + 0.05, "lit side %.3f vs far side %.3f",
                      ratio[1] / wsum[1], ratio[0] / wsum[0]);
    dg_volume_gradient_light bad = {dg_v3(0, -1, 0), 2.0f};
    DGT_CHECK_ERR(dg_shear_warp_set_light(lit, &bad), DG_ERR_INVALID_ARGUMENT);
    bad.ambient = 0.5f;
    bad.direction.x = NAN;
    DGT_CHECK_ERR(dg_shear_warp_set_light(lit, &bad), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_OK(dg_shear_warp_set_light(lit, NULL));
    DGT_CHECK_OK(dg_shear_warp_render_cpu(lit, vol, tf, &view, &a));
    DGT_CHECK_OK(dg_volume_image_rmse(&a, &b, &d));
    DGT_CHECK_MSG(d < 1e-7, "light off again: RMSE %.2g", d);
    dg_volume_destroy(vol);
    dg_volume_image_free(&a);
    dg_volume_image_free(&b);
    dg_volume_image_free(&c);
    dg_shear_warp_destroy(lit);
    dg_shear_warp_destroy(plain);
    dg_transfer_function_destroy(tf);
}

static void test_bad_input(void) {
    dg_volume *vol = NULL;
    dg_volume_desc vd;
    memset(&vd, 0, sizeof vd);
    DGT_CHECK_ERR(dg_volume_create(&vd, &vol), DG_ERR_INVALID_ARGUMENT);
    vd.nx = 8, vd.ny = -1, vd.nz = 8;
    DGT_CHECK_ERR(dg_volume_create(&vd, &vol), DG_ERR_INVALID_ARGUMENT);
    vd.ny = DG_VOLUME_MAX_DIM + 1;
    DGT_CHECK_ERR(dg_volume_create(&vd, &vol), DG_ERR_INVALID_ARGUMENT);
    vd.ny = 8;
    vd.spacing[0] = NAN;
    DGT_CHECK_ERR(dg_volume_create(&vd, &vol), DG_ERR_INVALID_ARGUMENT);
    vd.spacing[0] = 0.0f;
    DGT_CHECK_ERR(dg_volume_create(NULL, &vol), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_volume_create(&vd, NULL), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK(vol == NULL);
    DGT_CHECK_OK(dg_volume_create(&vd, &vol));
    DGT_CHECK(dg_volume_temperature(vol) == NULL);

    dg_transfer_function_desc td = dg_transfer_function_smoke(4.0f);
    dg_transfer_function *tf = NULL;
    DGT_CHECK_OK(dg_transfer_function_create(&td, &tf));
    const uint64_t version0 = dg_transfer_function_version(tf);
    dg_shear_warp *sw = NULL;
    DGT_CHECK_OK(dg_shear_warp_create(NULL, &sw));
    dg_volume_image img;
    DGT_CHECK_OK(dg_volume_image_alloc(16, 16, &img));
    dg_volume_view view = vt_orbit_view(0.3f, 0.2f, 3.0f, false);

    /* empty: no density yet */
    DGT_CHECK_ERR(dg_shear_warp_render_cpu(sw, vol, tf, &view, &img), DG_ERR_STATE);
    DGT_CHECK_ERR(dg_volume_raycast_cpu(vol, tf, &view, NULL, &img), DG_ERR_STATE);
    DGT_CHECK_ERR(dg_shear_warp_copy_intermediate(sw, &img), DG_ERR_STATE);
    float field[512];
    for (int i = 0; i < 512; ++i) field[i] = 0.5f;
    field[100] = NAN;
    DGT_CHECK_ERR(dg_volume_set_density(vol, field), DG_ERR_INVALID_ARGUMENT);
    field[100] = INFINITY;
    DGT_CHECK_ERR(dg_volume_set_density(vol, field), DG_ERR_INVALID_ARGUMENT);
    field[100] = 0.5f;
    DGT_CHECK_ERR(dg_volume_set_density(vol, NULL), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_volume_set_density(NULL, field), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_volume_set_temperature(vol, field), DG_ERR_STATE);
    DGT_CHECK_OK(dg_volume_set_density(vol, field));
    DGT_CHECK_OK(dg_shear_warp_render_cpu(sw, vol, tf, &view, &img));
    /* NaN written in place is caught at render time */
    dg_volume_density(vol)[7] = NAN;
    DGT_CHECK_OK(dg_volume_touch(vol));
    DGT_CHECK_ERR(dg_shear_warp_render_cpu(sw, vol, tf, &view, &img), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_volume_raycast_cpu(vol, tf, &view, NULL, &img), DG_ERR_INVALID_ARGUMENT);
    dg_volume_density(vol)[7] = 0.5f;

    /* degenerate views */
    dg_volume_view bad = view;
    bad.model = dg_mat4_scale(dg_v3(1, 0, 1));
    DGT_CHECK_ERR(dg_shear_warp_render_cpu(sw, vol, tf, &bad, &img), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_volume_raycast_cpu(vol, tf, &bad, NULL, &img), DG_ERR_INVALID_ARGUMENT);
    bad = view;
    bad.projection.m[5] = NAN;
    DGT_CHECK_ERR(dg_shear_warp_render_cpu(sw, vol, tf, &bad, &img), DG_ERR_INVALID_ARGUMENT);
    /* perspective eye inside the volume: shear-warp refuses, the ray caster copes */
    bad = vt_orbit_view(0.3f, 0.2f, 0.2f, true);
    DGT_CHECK_ERR(dg_shear_warp_render_cpu(sw, vol, tf, &bad, &img), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_OK(dg_volume_raycast_cpu(vol, tf, &bad, NULL, &img));
    DGT_CHECK_ERR(dg_shear_warp_render_cpu(sw, vol, tf, NULL, &img), DG_ERR_INVALID_ARGUMENT);
    /* the renderer stays usable after errors */
    DGT_CHECK_OK(dg_shear_warp_render_cpu(sw, vol, tf, &view, &img));

    /* other arguments */
    DGT_CHECK_ERR(dg_shear_warp_render_cpu(NULL, vol, tf, &view, &img), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_shear_warp_render_cpu(sw, NULL, tf, &view, &img), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_shear_warp_render_cpu(sw, vol, NULL, &view, &img), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_shear_warp_render_cpu(sw, vol, tf, &view, NULL), DG_ERR_INVALID_ARGUMENT);
    dg_volume_image empty = {0, 0, NULL};
    DGT_CHECK_ERR(dg_shear_warp_render_cpu(sw, vol, tf, &view, &empty), DG_ERR_INVALID_ARGUMENT);
    dg_raycast_desc rd = {.step = -1.0f, .termination = 0.0f};
    DGT_CHECK_ERR(dg_volume_raycast_cpu(vol, tf, &view, &rd, &img), DG_ERR_INVALID_ARGUMENT);
    dg_shear_warp_desc sd = {.termination = 2.0f, .intermediate_scale = 0.0f, .no_empty_skip = false};
    dg_shear_warp *sw2 = NULL;
    DGT_CHECK_ERR(dg_shear_warp_create(&sd, &sw2), DG_ERR_INVALID_ARGUMENT);
    sd.termination = 0.0f;
    sd.intermediate_scale = NAN;
    DGT_CHECK_ERR(dg_shear_warp_create(&sd, &sw2), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK(sw2 == NULL);
    dg_volume_image big;
    DGT_CHECK_ERR(dg_volume_image_alloc(0, 10, &big), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_volume_image_alloc(100000, 10, &big), DG_ERR_INVALID_ARGUMENT);

    /* transfer function descs */
    dg_transfer_function_desc b = td;
    b.extinction = -1.0f;
    DGT_CHECK_ERR(dg_transfer_function_set(tf, &b), DG_ERR_INVALID_ARGUMENT);
    b = td;
    b.points[1].density = -0.5f;
    DGT_CHECK_ERR(dg_transfer_function_set(tf, &b), DG_ERR_INVALID_ARGUMENT);
    b = td;
    b.points[0].opacity = NAN;
    DGT_CHECK_ERR(dg_transfer_function_set(tf, &b), DG_ERR_INVALID_ARGUMENT);
    b = td;
    b.point_count = DG_TF_MAX_POINTS + 1;
    DGT_CHECK_ERR(dg_transfer_function_set(tf, &b), DG_ERR_INVALID_ARGUMENT);
    b = td;
    b.temperature_min = 2.0f;
    b.temperature_max = 1.0f;
    DGT_CHECK_ERR(dg_transfer_function_set(tf, &b), DG_ERR_INVALID_ARGUMENT);
    b = td;
    b.density_max = -2.0f;
    dg_transfer_function *tf2 = NULL;
    DGT_CHECK_ERR(dg_transfer_function_create(&b, &tf2), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_transfer_function_create(NULL, &tf2), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK(tf2 == NULL);
    DGT_CHECK(dg_transfer_function_version(tf) == version0); /* failed sets left it alone */

    dg_volume_image_free(&img);
    dg_shear_warp_destroy(sw);
    dg_transfer_function_destroy(tf);
    dg_volume_destroy(vol);
    /* NULL-safe destroys */
    dg_volume_destroy(NULL);
    dg_shear_warp_destroy(NULL);
    dg_transfer_function_destroy(NULL);
    dg_volume_image_free(NULL);
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    test_transfer_function();
    test_uniform_cube();
    test_thin_smoke();
    test_against_raycast();
    test_fire();
    test_gradient_light();
    test_bad_input();
    return dgt_end();
}
