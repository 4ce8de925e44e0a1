/* Contexts and capabilities per profile: the backend follows the profile,
 * the forced ES 2.0 profile refuses ES 3 features, the headless default
 * framebuffer has depth and stencil, and clears read back exactly. */
#include "dgtest.h"

#include <string.h>

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    dg_context *ctx = dgt_context(64, 48);
    if (!ctx) return dgt_end();
    const dg_caps *c = dg_context_caps(ctx);
    dg_profile p = dgt_profile();
    DGT_CHECK(dg_context_profile(ctx) == p);
    DGT_CHECK(strlen(c->renderer) > 0 && strlen(c->version) > 0);
    DGT_CHECK(c->max_texture_size >= 64);
    DGT_CHECK(c->max_texture_units >= 2);
    DGT_CHECK(c->fbo);
    DGT_CHECK(c->depth_bits >= 16);
    DGT_CHECK_MSG(c->stencil_bits >= 8, "stencil bits %d", c->stencil_bits);
    int w, h;
    dg_context_size(ctx, &w, &h);
    DGT_CHECK(w == 64 && h == 48);
    DGT_CHECK(!strcmp(dg_profile_name(p), dgt_profile_name()));
    switch (p) {
    case DG_PROFILE_ES1:
        DGT_CHECK(dg_context_backend(ctx) == DG_BACKEND_FIXED);
        DGT_CHECK(c->gl_major == 1 && c->gl_minor == 1);
        DGT_CHECK(strstr(c->version, "ES-CM") != NULL);
        DGT_CHECK(c->texture_combine && c->texture_dot3);
        DGT_CHECK(!c->float_texture && !c->texture_3d && !c->instancing && !c->depth_texture);
        /* this Mesa: cube maps with reflection texgen; packed depth-stencil
         * only (separate depth24 + stencil8 is reported unsupported) */
        DGT_CHECK(c->cube_map && c->cube_map_texgen);
        DGT_CHECK(c->fbo_packed_depth_stencil);
        break;
    case DG_PROFILE_ES2:
        DGT_CHECK(dg_context_backend(ctx) == DG_BACKEND_SHADER);
        DGT_CHECK(c->gl_major == 2 && c->gl_minor == 0);
        DGT_CHECK(!c->es3 && !c->texture_3d && !c->instancing && !c->float_render && !c->multiple_render_targets);
        DGT_CHECK(c->max_3d_texture_size == 0);
        DGT_CHECK(c->cube_map && !c->cube_map_texgen);
        break;
    default:
        DGT_CHECK(dg_context_backend(ctx) == DG_BACKEND_SHADER);
        DGT_CHECK(c->gl_major >= 3 && c->es3);
        DGT_CHECK(c->texture_3d && c->instancing && c->npot && c->float_texture && c->half_float_texture);
        DGT_CHECK(c->max_3d_texture_size >= 64);
        break;
    }

    /* clear and read back */
    dg_clear(ctx, 1.0f, 0.5f, 0.0f, 1.0f);
    dg_image img = dgt_read(ctx);
    DGT_CHECK(img.width == 64 && img.height == 48);
    float px[4];
    dgt_pixel(&img, 10, 10, px);
    DGT_CHECK_NEAR(px[0], 1.0, 1e-6);
    DGT_CHECK_NEAR(px[1], 128.0 / 255, 1.0 / 255);
    DGT_CHECK_NEAR(px[2], 0.0, 1e-6);
    dg_image_free(&img);
    DGT_CHECK_OK(dg_context_check_gl(ctx, "after clear"));
    DGT_CHECK(dg_context_finish_frame(ctx) >= 0.0);

    /* a second context of another profile lives beside the first */
    dg_context_desc d;
    memset(&d, 0, sizeof d);
    d.profile = p == DG_PROFILE_ES1 ? DG_PROFILE_ES3 : DG_PROFILE_ES1;
    d.width = d.height = 16;
    dg_context *other = NULL;
    DGT_CHECK_OK(dg_context_create(&d, &other));
    dg_clear(other, 0, 1, 0, 1);
    dg_context_destroy(other);
    /* the first still works after the second is gone */
    DGT_CHECK_OK(dg_context_make_current(ctx));
    dg_clear(ctx, 0, 0, 1, 1);
    img = dgt_read(ctx);
    dgt_pixel(&img, 5, 5, px);
    DGT_CHECK_NEAR(px[2], 1.0, 1e-6);
    dg_image_free(&img);

    /* adopting the current context gives the same profile and caps */
    dg_context *adopted = NULL;
    DGT_CHECK_OK(dg_context_create_from_current(p, &adopted));
    if (adopted) {
        DGT_CHECK(dg_context_backend(adopted) == dg_context_backend(ctx));
        DGT_CHECK(dg_context_caps(adopted)->es3 == c->es3);
        DGT_CHECK(!strcmp(dg_context_platform_name(adopted), "adopted"));
        dg_context_destroy(adopted); /* must not destroy the EGL context */
    }
    DGT_CHECK_OK(dg_context_make_current(ctx));
    DGT_CHECK_OK(dg_context_bind_default(ctx)); /* the adopted wrapper shared this GL context's bindings */
    dg_clear(ctx, 1, 1, 1, 1);
    DGT_CHECK_OK(dg_context_check_gl(ctx, "after adopt/destroy"));

    /* an explicit platform that is not present fails cleanly */
    memset(&d, 0, sizeof d);
    d.profile = p;
    d.platform = DG_PLATFORM_DEVICE;
    dg_context *dev = NULL;
    dg_result r = dg_context_create(&d, &dev);
    DGT_CHECK(r == DG_OK || r == DG_ERR_NO_CONTEXT);
    dg_context_destroy(dev);

    dg_context_destroy(ctx);
    return dgt_end();
}
