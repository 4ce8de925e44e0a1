/* Render targets with a depth texture: a plane at a known distance writes
 * the analytic window depth, which a shader then reads back from the
 * texture (drawn as a textured rectangle: depth in the red channel); the
 * cleared background reads 1. ES 1.1 refuses them with a clear error, and
 * bad combinations are refused everywhere. */
#include "dgtest.h"

#include <string.h>

#define W 64
#define H 64

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    dg_context *ctx = dgt_context(W, H);
    if (!ctx) return dgt_end();
    const dg_caps *caps = dg_context_caps(ctx);
    dg_render_target_desc rd;
    memset(&rd, 0, sizeof rd);
    rd.width = W;
    rd.height = H;
    rd.depth_texture = true;
    dg_render_target *rt = NULL;
    if (dg_context_backend(ctx) == DG_BACKEND_FIXED || !caps->depth_texture) {
        DGT_CHECK_ERR(dg_render_target_create(ctx, &rd, &rt), DG_ERR_UNSUPPORTED);
        DGT_CHECK(strstr(dg_last_error(), "depth textures") != NULL);
        DGT_CHECK(rt == NULL);
        rd.depth_texture = false;
        DGT_CHECK_OK(dg_render_target_create(ctx, &rd, &rt)); /* still usable */
        DGT_CHECK(dg_render_target_depth_texture(rt) == NULL);
        dg_render_target_destroy(rt);
        dg_context_destroy(ctx);
        return dgt_end();
    }
    rd.no_depth = true;
    DGT_CHECK_ERR(dg_render_target_create(ctx, &rd, &rt), DG_ERR_INVALID_ARGUMENT);
    rd.no_depth = false;
    if (!caps->es3) {
        rd.stencil = true;
        DGT_CHECK_ERR(dg_render_target_create(ctx, &rd, &rt), DG_ERR_UNSUPPORTED);
        rd.stencil = false;
    }
    DGT_CHECK_OK(dg_render_target_create(ctx, &rd, &rt));
    const dg_texture *depth = dg_render_target_depth_texture(rt);
    DGT_CHECK(depth != NULL);
    if (!rt || !depth) return dgt_end();
    uint8_t junk[4] = {0};
    DGT_CHECK_ERR(dg_texture_update((dg_texture *)depth, 0, junk), DG_ERR_INVALID_ARGUMENT);

    /* a plane facing the camera at distance dist over the left half */
    const float n = 1.0f, fz = 9.0f, dist = 3.0f;
    dg_mesh_data md;
    DGT_CHECK_OK(dg_mesh_data_plane(8.0f, 1, 1.0f, &md));
    dg_mesh_data_transform(&md, dg_mat4_rotate(dg_v3(1, 0, 0), 1.5707963f)); /* normal +Z */
    dg_mesh *plane = NULL;
    DGT_CHECK_OK(dg_mesh_create(ctx, &md, &plane));
    dg_mesh_data_free(&md);
    DGT_CHECK_OK(dg_render_target_bind(rt));
    DGT_CHECK_OK(dg_set_camera_look_at(ctx, dg_v3(0, 0, dist), dg_v3(0, 0, 0), dg_v3(0, 1, 0), 60.0f, 1.0f, n, fz));
    dg_clear(ctx, 0, 0, 0, 1);
    DGT_CHECK_OK(dg_draw(ctx, &(dg_draw_desc){.mesh = plane, .unlit = true,
                                              .model = dg_mat4_translate(dg_v3(-4.0f, 0, 0))})); /* x <= 0 */
    DGT_CHECK_OK(dg_context_bind_default(ctx));
    dg_clear(ctx, 0.5f, 0.5f, 0.5f, 1);
    DGT_CHECK_OK(dg_draw_texture_rect(ctx, depth, -1, -1, 1, 1, NULL, DG_BLEND_NONE));
    dg_image img = dgt_read(ctx);
    dgt_save(&img, "depth_target");
    /* window depth of eye distance dist: 0.5 * (f + n)/(f - n) - f n/((f - n) dist) + 0.5 */
    const float expect = 0.5f * (fz + n) / (fz - n) - fz * n / ((fz - n) * dist) + 0.5f;
    float left[4], right[4];
    dgt_pixel(&img, W / 4, H / 2, left);
    dgt_pixel(&img, 3 * W / 4, H / 2, right);
    DGT_CHECK_MSG(left[0] > expect - 2.0f / 255 && left[0] < expect + 2.0f / 255, "plane depth %.4f, expected %.4f",
                  left[0], expect);
    DGT_CHECK_MSG(right[0] > 1.0f - 2.0f / 255, "cleared depth %.4f, expected 1", right[0]);
    dg_image_free(&img);

    /* ES 3: depth texture with stencil (a packed depth-stencil texture):
     * stencil work such as planar shadows runs into it */
    if (caps->es3) {
        dg_render_target *rts = NULL;
        rd.stencil = true;
        DGT_CHECK_OK(dg_render_target_create(ctx, &rd, &rts));
        if (rts) {
            DGT_CHECK(dg_render_target_depth_texture(rts) != NULL);
            DGT_CHECK_OK(dg_render_target_bind(rts));
            dg_clear(ctx, 0, 0, 0, 1);
            dg_light l;
            memset(&l, 0, sizeof l);
            l.direction = dg_v3(0.2f, -1.0f, -0.3f);
            DGT_CHECK_OK(dg_set_light(ctx, &l));
            dg_shadow_caster cs = {.mesh = plane, .model = dg_mat4_translate(dg_v3(0, 0.5f, 0))};
            dg_shadow_receiver rc;
            memset(&rc, 0, sizeof rc);
            rc.plane = dg_v4(0, 0, 1, 0);
            DGT_CHECK_OK(dg_draw_planar_shadows(ctx, &(dg_planar_shadow_desc){.casters = &cs, .caster_count = 1,
                                                                               .receivers = &rc, .receiver_count = 1}));
            DGT_CHECK_OK(dg_context_bind_default(ctx));
            dg_render_target_destroy(rts);
        }
    }

    dg_mesh_destroy(plane);
    dg_render_target_destroy(rt);
    dg_context_destroy(ctx);
    return dgt_end();
}
