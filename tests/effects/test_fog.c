/* Fog at known depths equals the analytic blend f*c + (1-f)*fog within
 * 2/255 on every backend, for linear, exp and exp2; a slanted floor follows
 * the per-pixel depth; radial distance (shader backend) uses |p_eye|. */
#include "dgtest.h"

#include <string.h>

#define W 64
#define H 64

static const dg_vec3 kFog = {0.2f, 0.5f, 0.9f};
static const dg_vec4 kColor = {0.9f, 0.3f, 0.1f, 1.0f};

static float expected(const dg_fog *fog, float d, int ch) {
    float f = dg_fog_factor(fog, d);
    float c = ch == 0 ? kColor.x : ch == 1 ? kColor.y : kColor.z;
    float g = ch == 0 ? kFog.x : ch == 1 ? kFog.y : kFog.z;
    return f * c + (1 - f) * g;
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    dg_context *ctx = dgt_context(W, H);
    if (!ctx) return dgt_end();
    bool fixed = dg_context_backend(ctx) == DG_BACKEND_FIXED;

    /* A plane segmented enough that per-vertex fog (if an implementation
     * used it) would still be close; facing the camera it has one depth. */
    dg_mesh_data pd;
    DGT_CHECK_OK(dg_mesh_data_plane(2.0f, 8, 1.0f, &pd));
    dg_mesh *plane = NULL;
    DGT_CHECK_OK(dg_mesh_create(ctx, &pd, &plane));
    dg_mesh_data_free(&pd);
    /* orthographic camera looking down -z: the eye depth of a point is -z */
    DGT_CHECK_OK(dg_set_camera(ctx, dg_mat4_identity(), dg_mat4_ortho(-1, 1, -1, 1, 0.1f, 200.0f)));
    dg_material m = dg_material_default();
    m.diffuse = kColor;
    dg_draw_desc d;
    memset(&d, 0, sizeof d);
    d.mesh = plane;
    d.material = &m;
    d.unlit = true;

    const dg_fog_mode modes[3] = {DG_FOG_LINEAR, DG_FOG_EXP, DG_FOG_EXP2};
    const float depths[5] = {1.0f, 5.0f, 12.0f, 25.0f, 60.0f};
    for (int mi = 0; mi < 3; ++mi) {
        dg_fog fog;
        memset(&fog, 0, sizeof fog);
        fog.mode = modes[mi];
        fog.color = kFog;
        fog.start = 3.0f;
        fog.end = 40.0f;
        fog.density = modes[mi] == DG_FOG_EXP ? 0.07f : 0.05f;
        DGT_CHECK_OK(dg_set_fog(ctx, &fog));
        for (int di = 0; di < 5; ++di) {
            float z = depths[di];
            /* the plane is XZ with normal +Y: stand it up to face the camera */
            d.model = dg_mat4_mul(dg_mat4_translate(dg_v3(0, 0, -z)), dg_mat4_rotate(dg_v3(1, 0, 0), DG_PI / 2));
            dg_clear(ctx, 0, 0, 0, 1);
            DGT_CHECK_OK(dg_draw(ctx, &d));
            dg_image img = dgt_read(ctx);
            float px[4];
            dgt_pixel(&img, W / 2, H / 2, px);
            for (int ch = 0; ch < 3; ++ch) {
                float e = expected(&fog, z, ch);
                DGT_CHECK_MSG(fabsf(px[ch] - e) <= 2.0f / 255.0f, "mode %d depth %.0f ch %d: %.4f vs %.4f", mi, z, ch,
                              px[ch], e);
            }
            /* the corners are at the same depth (depth, not radial distance) */
            dgt_pixel(&img, 2, 2, px);
            DGT_CHECK_MSG(fabsf(px[0] - expected(&fog, z, 0)) <= 2.0f / 255.0f, "corner mode %d depth %.0f", mi, z);
            dg_image_free(&img);
        }
    }

    /* A floor receding from the camera: fog follows the depth of each pixel.
     * Perspective camera at the origin; the floor is y = -1. */
    DGT_CHECK_OK(dg_set_camera_look_at(ctx, dg_v3(0, 0, 0), dg_v3(0, 0, -1), dg_v3(0, 1, 0), 90.0f, 1.0f, 0.1f, 200.0f));
    DGT_CHECK_OK(dg_mesh_data_plane(400.0f, 64, 1.0f, &pd));
    dg_mesh *floor = NULL;
    DGT_CHECK_OK(dg_mesh_create(ctx, &pd, &floor));
    dg_mesh_data_free(&pd);
    d.mesh = floor;
    d.model = dg_mat4_translate(dg_v3(0, -1, 0));
    dg_fog fog;
    memset(&fog, 0, sizeof fog);
    fog.mode = DG_FOG_LINEAR;
    fog.color = kFog;
    fog.start = 1.0f;
    fog.end = 30.0f;
    DGT_CHECK_OK(dg_set_fog(ctx, &fog));
    dg_clear(ctx, 0, 0, 0, 1);
    DGT_CHECK_OK(dg_draw(ctx, &d));
    dg_image img = dgt_read(ctx);
    for (int py = H / 2 + 3; py < H; py += 4) {
        /* pixel row py (from the top) sees the floor at eye depth 1/tan */
        float ndc_y = 1.0f - (py + 0.5f) / H * 2.0f; /* < 0 */
        float z = 1.0f / -ndc_y;                    /* fov 90: y_ndc = y/z */
        float px[4];
        dgt_pixel(&img, W / 2, py, px);
        /* 3/255: the pixel centre's depth vs the depth the rasteriser
         * interpolates for it differ by a fraction of the row's depth range */
        DGT_CHECK_MSG(fabsf(px[1] - expected(&fog, z, 1)) <= 3.0f / 255.0f, "floor row %d depth %.2f: %.4f vs %.4f", py, z,
                      px[1], expected(&fog, z, 1));
    }
    dg_image_free(&img);

    /* Radial distance: a wide plane at depth 10 under a 90 degree camera; the
     * corner pixel is at distance sqrt(10^2 + x^2 + y^2). */
    fog.mode = DG_FOG_EXP;
    fog.density = 0.06f;
    fog.distance = DG_FOG_DISTANCE_RADIAL;
    if (fixed) {
        DGT_CHECK_ERR(dg_set_fog(ctx, &fog), DG_ERR_UNSUPPORTED);
    } else {
        DGT_CHECK_OK(dg_set_fog(ctx, &fog));
        d.mesh = plane;
        d.model = dg_mat4_mul(dg_mat4_translate(dg_v3(0, 0, -10)),
                              dg_mat4_mul(dg_mat4_scale(dg_v3(20, 20, 20)), dg_mat4_rotate(dg_v3(1, 0, 0), DG_PI / 2)));
        dg_clear(ctx, 0, 0, 0, 1);
        DGT_CHECK_OK(dg_draw(ctx, &d));
        img = dgt_read(ctx);
        float px[4];
        int cx = 4, cy = 4;
        float x = ((cx + 0.5f) / W * 2 - 1) * 10, y = (1 - (cy + 0.5f) / H * 2) * 10;
        float dist = sqrtf(100 + x * x + y * y);
        dgt_pixel(&img, cx, cy, px);
        DGT_CHECK_MSG(fabsf(px[0] - expected(&fog, dist, 0)) <= 2.0f / 255.0f, "radial corner %.4f vs %.4f", px[0],
                      expected(&fog, dist, 0));
        DGT_CHECK_MSG(fabsf(px[0] - expected(&fog, 10.0f, 0)) > 10.0f / 255.0f, "radial equals depth fog at the corner");
        dgt_pixel(&img, W / 2, H / 2, px);
        DGT_CHECK_NEAR(px[0], expected(&fog, 10.0f, 0), 2.0 / 255);
        dg_image_free(&img);
    }

    /* A draw can opt out of fog; fog off restores the plain colour. */
    fog.distance = DG_FOG_DISTANCE_DEPTH;
    DGT_CHECK_OK(dg_set_fog(ctx, &fog));
    DGT_CHECK_OK(dg_set_camera(ctx, dg_mat4_identity(), dg_mat4_ortho(-1, 1, -1, 1, 0.1f, 200.0f)));
    d.mesh = plane;
    d.model = dg_mat4_mul(dg_mat4_translate(dg_v3(0, 0, -50)), dg_mat4_rotate(dg_v3(1, 0, 0), DG_PI / 2));
    d.no_fog = true;
    dg_clear(ctx, 0, 0, 0, 1);
    DGT_CHECK_OK(dg_draw(ctx, &d));
    img = dgt_read(ctx);
    float px[4];
    dgt_pixel(&img, W / 2, H / 2, px);
    DGT_CHECK_NEAR(px[0], kColor.x, 1.5 / 255);
    dg_image_free(&img);
    d.no_fog = false;
    DGT_CHECK_OK(dg_set_fog(ctx, NULL));
    dg_clear(ctx, 0, 0, 0, 1);
    DGT_CHECK_OK(dg_draw(ctx, &d));
    img = dgt_read(ctx);
    dgt_pixel(&img, W / 2, H / 2, px);
    DGT_CHECK_NEAR(px[1], kColor.y, 1.5 / 255);
    dg_image_free(&img);

    dg_mesh_destroy(plane);
    dg_mesh_destroy(floor);
    dg_context_destroy(ctx);
    return dgt_end();
}
