/* CPU shear-warp keeps an unchanged volume's encoding: renders from the
 * kept encoding equal a fresh renderer's (which encodes) pixel for pixel,
 * across views and principal-axis changes, with gradient light and with
 * emission; a density, transfer-function, light or axis change encodes
 * again and the image follows; views on one principal axis encode once. */
#include "dgtest.h"
#include "dmgl/volume.h"
#include "vtest_common.h"

#include <stdlib.h>
#include <string.h>

#define W 48

/* A renderer created for this one render encodes: the per-call path. */
static void render_fresh(const dg_shear_warp_desc *sd, const dg_volume *vol, const dg_transfer_function *tf,
                         const dg_volume_view *view, dg_volume_image *out) {
    dg_shear_warp *sw = NULL;
    DGT_CHECK_OK(dg_shear_warp_create(sd, &sw));
    DGT_CHECK_OK(dg_shear_warp_render_cpu(sw, vol, tf, view, out));
    dg_shear_warp_info info;
    DGT_CHECK_OK(dg_shear_warp_get_info(sw, &info));
    DGT_CHECK(info.encoded && info.encode_count == 1);
    dg_shear_warp_destroy(sw);
}

/* Exact: the kept encoding holds the same floats the fresh one computes,
 * and composite and warp run the same code on them. */
static bool same_pixels(const dg_volume_image *a, const dg_volume_image *b) {
    return memcmp(a->rgba, b->rgba, (size_t)a->width * a->height * 4 * sizeof(float)) == 0;
}

static double mean_alpha(const dg_volume_image *img) {
    double s = 0.0;
    for (int i = 0; i < img->width * img->height; ++i) s += img->rgba[i * 4 + 3];
    return s / (img->width * img->height);
}

/* Views around the volume, each principal axis at least once; the kept
 * encoding must give the fresh renderer's image for each. */
static void check_views(const char *what, const dg_shear_warp_desc *sd, const dg_volume *vol,
                        const dg_transfer_function *tf, bool perspective) {
    static const float views[][2] = {{0.3f, 0.2f}, {0.4f, 0.25f}, {1.3f, 0.2f}, {1.35f, 0.1f},
                                     {0.5f, 1.2f}, {0.35f, 0.2f}, {2.9f, -0.3f}};
    const int nviews = (int)(sizeof views / sizeof views[0]);
    dg_shear_warp *sw = NULL;
    DGT_CHECK_OK(dg_shear_warp_create(sd, &sw));
    dg_volume_image a, b;
    DGT_CHECK_OK(dg_volume_image_alloc(W, W, &a));
    DGT_CHECK_OK(dg_volume_image_alloc(W, W, &b));
    int axes_seen = 0, prev_axis = -1, encodes = 0;
    for (int v = 0; v < nviews; ++v) {
        dg_volume_view view = vt_orbit_view(views[v][0], views[v][1], 2.6f, perspective);
        DGT_CHECK_OK(dg_shear_warp_render_cpu(sw, vol, tf, &view, &a));
        dg_shear_warp_info info;
        DGT_CHECK_OK(dg_shear_warp_get_info(sw, &info));
        axes_seen |= 1 << info.principal_axis;
        /* encodes exactly when the principal axis changes (or the first time) */
        DGT_CHECK_MSG(info.encoded == (info.principal_axis != prev_axis), "%s view %d: encoded %d, axis %d -> %d",
                      what, v, (int)info.encoded, prev_axis, info.principal_axis);
        encodes += info.encoded;
        DGT_CHECK(info.encode_count == (uint64_t)encodes);
        prev_axis = info.principal_axis;
        render_fresh(sd, vol, tf, &view, &b);
        DGT_CHECK_MSG(same_pixels(&a, &b), "%s view %d: kept encoding differs from a fresh encode", what, v);
    }
    DGT_CHECK_MSG(axes_seen == 7, "%s: the views cover axes mask %d, want all three", what, axes_seen);
    DGT_CHECK_MSG(mean_alpha(&a) > 0.01, "%s: too little in view to test (mean alpha %.4f)", what, mean_alpha(&a));
    dg_volume_image_free(&a);
    dg_volume_image_free(&b);
    dg_shear_warp_destroy(sw);
}

static void test_views_equal_fresh(void) {
    dg_volume *smoke = vt_blobs(24, 20, 28, false, 7u);
    dg_transfer_function_desc td = dg_transfer_function_smoke(6.0f);
    dg_transfer_function *tf = NULL;
    DGT_CHECK_OK(dg_transfer_function_create(&td, &tf));
    check_views("smoke parallel", NULL, smoke, tf, false);
    check_views("smoke perspective", NULL, smoke, tf, true);
    dg_shear_warp_desc lit = {.light = {.direction = {0.3f, -1.0f, -0.4f}, .ambient = 0.3f}};
    check_views("smoke gradient light", &lit, smoke, tf, false);
    dg_volume *fire = vt_blobs(20, 24, 20, true, 3u);
    dg_transfer_function_desc fd = dg_transfer_function_fire(4.0f, 3.0f, 0.0f, 1.0f);
    dg_transfer_function *ftf = NULL;
    DGT_CHECK_OK(dg_transfer_function_create(&fd, &ftf));
    check_views("fire", NULL, fire, ftf, true);
    dg_transfer_function_destroy(ftf);
    dg_transfer_function_destroy(tf);
    dg_volume_destroy(fire);
    dg_volume_destroy(smoke);
}

/* Ten views on one principal axis encode once; each change that the
 * encoding depends on encodes again and the image follows it. */
static void test_reencode_on_change(void) {
    const int n = 24;
    dg_volume *vol = vt_blobs(n, n, n, false, 11u);
    dg_transfer_function_desc td = dg_transfer_function_smoke(6.0f);
    dg_transfer_function *tf = NULL;
    DGT_CHECK_OK(dg_transfer_function_create(&td, &tf));
    dg_shear_warp *sw = NULL;
    DGT_CHECK_OK(dg_shear_warp_create(NULL, &sw));
    dg_volume_image a, b;
    DGT_CHECK_OK(dg_volume_image_alloc(W, W, &a));
    DGT_CHECK_OK(dg_volume_image_alloc(W, W, &b));
    dg_shear_warp_info info;
    int axis = -1;
    for (int v = 0; v < 10; ++v) {
        dg_volume_view view = vt_orbit_view(0.2f + 0.04f * (float)v, 0.2f, 2.6f, false);
        DGT_CHECK_OK(dg_shear_warp_render_cpu(sw, vol, tf, &view, &a));
        DGT_CHECK_OK(dg_shear_warp_get_info(sw, &info));
        if (v == 0) axis = info.principal_axis;
        DGT_CHECK_MSG(info.principal_axis == axis, "view %d left the principal axis (%d -> %d)", v, axis,
                      info.principal_axis);
        DGT_CHECK_MSG(info.encoded == (v == 0), "view %d: encoded %d", v, (int)info.encoded);
    }
    DGT_CHECK_MSG(info.encode_count == 1, "10 views on one axis: %llu encodes, want 1",
                  (unsigned long long)info.encode_count);
    const dg_volume_view view = vt_orbit_view(0.4f, 0.2f, 2.6f, false);
    DGT_CHECK_OK(dg_shear_warp_render_cpu(sw, vol, tf, &view, &a));
    const double alpha0 = mean_alpha(&a);

    /* density halved: encodes, the image thins and equals a fresh render */
    float *d = dg_volume_density(vol);
    float *half = malloc((size_t)n * n * n * sizeof(float));
    DGT_CHECK(half != NULL);
    for (int i = 0; i < n * n * n; ++i) half[i] = 0.5f * d[i];
    DGT_CHECK_OK(dg_volume_set_density(vol, half));
    DGT_CHECK_OK(dg_shear_warp_render_cpu(sw, vol, tf, &view, &a));
    DGT_CHECK_OK(dg_shear_warp_get_info(sw, &info));
    DGT_CHECK_MSG(info.encoded && info.encode_count == 2, "density change: encoded %d, count %llu",
                  (int)info.encoded, (unsigned long long)info.encode_count);
    render_fresh(NULL, vol, tf, &view, &b);
    DGT_CHECK(same_pixels(&a, &b));
    const double alpha_half = mean_alpha(&a);
    /* half the density, half the optical depth: clearly thinner (measured ~0.6x) */
    DGT_CHECK_MSG(alpha_half < 0.8 * alpha0, "halved density: mean alpha %.4f -> %.4f", alpha0, alpha_half);

    /* written in place and touched: encodes */
    for (int i = 0; i < n * n * n; ++i) d[i] = 2.0f * half[i];
    DGT_CHECK_OK(dg_volume_touch(vol));
    DGT_CHECK_OK(dg_shear_warp_render_cpu(sw, vol, tf, &view, &a));
    DGT_CHECK_OK(dg_shear_warp_get_info(sw, &info));
    DGT_CHECK(info.encoded && info.encode_count == 3);
    DGT_CHECK_NEAR(mean_alpha(&a), alpha0, 1e-6); /* the original density again (0.5 * 2 is exact) */

    /* transfer function changed: encodes and follows */
    dg_transfer_function_desc td2 = dg_transfer_function_smoke(2.0f);
    td2.density_max = 0.5f; /* the encoding's scale to table positions changes too */
    DGT_CHECK_OK(dg_transfer_function_set(tf, &td2));
    DGT_CHECK_OK(dg_shear_warp_render_cpu(sw, vol, tf, &view, &a));
    DGT_CHECK_OK(dg_shear_warp_get_info(sw, &info));
    DGT_CHECK(info.encoded && info.encode_count == 4);
    render_fresh(NULL, vol, tf, &view, &b);
    DGT_CHECK(same_pixels(&a, &b));
    DGT_CHECK_MSG(fabs(mean_alpha(&a) - alpha0) > 0.01, "new transfer function: mean alpha %.4f, was %.4f",
                  mean_alpha(&a), alpha0);

    /* gradient light turned on, then its direction changed: encodes each time */
    dg_volume_gradient_light light = {.direction = {0.0f, -1.0f, 0.0f}, .ambient = 0.2f};
    DGT_CHECK_OK(dg_shear_warp_set_light(sw, &light));
    DGT_CHECK_OK(dg_shear_warp_render_cpu(sw, vol, tf, &view, &a));
    DGT_CHECK_OK(dg_shear_warp_get_info(sw, &info));
    DGT_CHECK(info.encoded && info.encode_count == 5);
    DGT_CHECK_OK(dg_shear_warp_render_cpu(sw, vol, tf, &view, &a));
    DGT_CHECK_OK(dg_shear_warp_get_info(sw, &info));
    DGT_CHECK(!info.encoded && info.encode_count == 5);
    light.direction = dg_v3(1.0f, 0.0f, 0.0f);
    DGT_CHECK_OK(dg_shear_warp_set_light(sw, &light));
    DGT_CHECK_OK(dg_shear_warp_render_cpu(sw, vol, tf, &view, &a));
    DGT_CHECK_OK(dg_shear_warp_get_info(sw, &info));
    DGT_CHECK(info.encoded && info.encode_count == 6);
    dg_shear_warp_desc lit = {.light = light};
    render_fresh(&lit, vol, tf, &view, &b);
    DGT_CHECK(same_pixels(&a, &b));

    /* another volume through the same renderer: encodes, and back again */
    dg_volume *other = vt_blobs(n, n, n, false, 12u);
    DGT_CHECK_OK(dg_shear_warp_render_cpu(sw, other, tf, &view, &a));
    DGT_CHECK_OK(dg_shear_warp_get_info(sw, &info));
    DGT_CHECK(info.encoded && info.encode_count == 7);
    DGT_CHECK_OK(dg_shear_warp_render_cpu(sw, vol, tf, &view, &a));
    DGT_CHECK_OK(dg_shear_warp_get_info(sw, &info));
    DGT_CHECK(info.encoded && info.encode_count == 8);

    /* NaN written in place: refused on the encode, and the renderer still
     * works once the field is good again */
    d[5] = NAN;
    DGT_CHECK_OK(dg_volume_touch(vol));
    DGT_CHECK_ERR(dg_shear_warp_render_cpu(sw, vol, tf, &view, &a), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK(strstr(dg_last_error(), "NaN") != NULL);
    d[5] = 0.0f;
    DGT_CHECK_OK(dg_volume_touch(vol));
    DGT_CHECK_OK(dg_shear_warp_render_cpu(sw, vol, tf, &view, &a));
    DGT_CHECK_OK(dg_shear_warp_get_info(sw, &info));
    DGT_CHECK(info.encoded);

    free(half);
    dg_volume_destroy(other);
    dg_volume_image_free(&a);
    dg_volume_image_free(&b);
    dg_shear_warp_destroy(sw);
    dg_transfer_function_destroy(tf);
    dg_volume_destroy(vol);
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    test_views_equal_fresh();
    test_reencode_on_change();
    return dgt_end();
}
