/* Context loss, forced natively: the application's EGL context (here one
 * DMGL made, standing for the application's) is adopted, then destroyed
 * behind the adopting context's back. Every call then returns
 * DG_ERR_CONTEXT_LOST, dg_read_pixels hands back no bytes (never
 * uninitialised ones), nothing crashes or touches a freed or stale GL name
 * (ASan+UBSan+LSan in the sanitizer build), and a new context works
 * afterwards. */
#include "dgtest.h"
#include "dmgl/dmgl.h"

#include <stdio.h>
#include <string.h>

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    dg_context *app = dgt_context(16, 16);
    if (!app) return dgt_end();
    DGT_CHECK_OK(dg_context_make_current(app));
    dg_context *ctx = NULL;
    DGT_CHECK_OK(dg_context_create_from_current(dgt_profile(), &ctx));
    if (!ctx) return dgt_end();

    /* before the loss: a render target of the adopted context draws and reads */
    dg_render_target_desc rd;
    memset(&rd, 0, sizeof rd);
    rd.width = rd.height = 16;
    dg_render_target *rt = NULL;
    DGT_CHECK_OK(dg_render_target_create(ctx, &rd, &rt));
    dg_texture_desc td;
    memset(&td, 0, sizeof td);
    td.width = td.height = 4;
    dg_texture *tex = NULL;
    DGT_CHECK_OK(dg_texture_create(ctx, &td, &tex));
    dg_mesh_data md;
    DGT_CHECK_OK(dg_mesh_data_sphere(1, 8, 6, &md));
    dg_mesh *mesh = NULL;
    DGT_CHECK_OK(dg_mesh_create(ctx, &md, &mesh));
    dg_mesh_data_free(&md);
    dg_image img;
    if (rt) {
        DGT_CHECK_OK(dg_render_target_bind(rt));
        dg_clear(ctx, 1, 0, 0, 1);
        DGT_CHECK_OK(dg_read_pixels(ctx, 0, 0, 16, 16, &img));
        if (img.pixels) DGT_CHECK(img.pixels[0] == 255 && img.pixels[1] == 0 && img.pixels[3] == 255);
        dg_image_free(&img);
        DGT_CHECK_OK(dg_context_bind_default(ctx));
    }

    /* the application destroys its EGL context behind DMGL's back */
    dg_context_destroy(app);

    DGT_CHECK_ERR(dg_render_target_bind(rt), DG_ERR_CONTEXT_LOST);
    DGT_CHECK(dg_last_error_code() == DG_ERR_CONTEXT_LOST);
    DGT_CHECK(strstr(dg_last_error(), "lost") != NULL);
    DGT_CHECK(!strcmp(dg_result_string(DG_ERR_CONTEXT_LOST), "DG_ERR_CONTEXT_LOST"));
    dg_clear(ctx, 0, 1, 0, 1); /* no result to give: does nothing */
    memset(&img, 0xAB, sizeof img);
    DGT_CHECK_ERR(dg_read_pixels(ctx, 0, 0, 16, 16, &img), DG_ERR_CONTEXT_LOST);
    DGT_CHECK(img.pixels == NULL && img.width == 0);
    float f[4] = {-1, -1, -1, -1};
    DGT_CHECK_ERR(dg_read_pixels_float(ctx, 0, 0, 1, 1, f), DG_ERR_CONTEXT_LOST);
    uint8_t px[4 * 4 * 4] = {0};
    DGT_CHECK_ERR(dg_texture_update(tex, 0, px), DG_ERR_CONTEXT_LOST);
    DGT_CHECK_ERR(dg_draw(ctx, &(dg_draw_desc){.mesh = mesh}), DG_ERR_CONTEXT_LOST);
    DGT_CHECK_ERR(dg_context_make_current(ctx), DG_ERR_CONTEXT_LOST);
    DGT_CHECK_ERR(dg_context_check_gl(ctx, "after the loss"), DG_ERR_CONTEXT_LOST);
    dg_mesh *m2 = NULL;
    dg_mesh_data md2;
    DGT_CHECK_OK(dg_mesh_data_sphere(1, 8, 6, &md2));
    DGT_CHECK_ERR(dg_mesh_create(ctx, &md2, &m2), DG_ERR_CONTEXT_LOST);
    DGT_CHECK(m2 == NULL);
    dg_mesh_data_free(&md2);

    /* destroying everything sends no GL anywhere and frees the memory */
    dg_mesh_destroy(mesh);
    dg_texture_destroy(tex);
    dg_render_target_destroy(rt);
    dg_context_destroy(ctx);

    /* the library is still usable */
    dg_context *fresh = dgt_context(16, 16);
    if (fresh) {
        dg_clear(fresh, 0, 0, 1, 1);
        DGT_CHECK_OK(dg_read_pixels(fresh, 0, 0, 16, 16, &img));
        if (img.pixels) DGT_CHECK(img.pixels[2] == 255 && img.pixels[0] == 0);
        dg_image_free(&img);
        dg_context_destroy(fresh);
    }
    return dgt_end();
}
