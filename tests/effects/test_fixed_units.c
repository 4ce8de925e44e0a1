/* ES 1.1 texture units shared by effects on one draw: a feature leaves free
 * the units the features after it claim (bump mapping before the projector
 * and the environment map), so a draw that cannot fit fails in its check,
 * before any state is set, with the bump chain's own message, and one that
 * fits renders as it does with units to spare. The context's unit count is
 * lowered through its capabilities, as on an ES 1.1 device with few units. */
#include "dgtest.h"

#include "core/context_internal.h"

#include <string.h>

#define W 64
#define H 64

static dg_image render(dg_context *ctx, const dg_draw_desc *d, dg_result *r) {
    dg_clear(ctx, 0, 0, 0, 1);
    *r = dg_draw(ctx, d);
    return dgt_read(ctx);
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    dg_context *ctx = dgt_context(W, H);
    if (!ctx) return dgt_end();
    DGT_CHECK_MSG(dgt_profile() == DG_PROFILE_ES1, "this test is for the fixed pipeline");
    dg_mesh_data md;
    DGT_CHECK_OK(dg_mesh_data_plane(2.0f, 4, 1.0f, &md));
    dg_mesh_data_transform(&md, dg_mat4_rotate(dg_v3(1, 0, 0), 1.5707963f)); /* face +Z */
    dg_mesh *plane = NULL;
    DGT_CHECK_OK(dg_mesh_create(ctx, &md, &plane));
    dg_mesh_data_free(&md);
    DGT_CHECK_OK(dg_set_camera_look_at(ctx, dg_v3(0, 0, 3), dg_v3(0, 0, 0), dg_v3(0, 1, 0), 40.0f, 1.0f, 0.5f, 10.0f));

    /* a height ramp to bump with, a checker slide, a white base texture */
    dg_image hm;
    DGT_CHECK_OK(dg_image_alloc(16, 16, 1, &hm));
    for (int i = 0; i < 16 * 16; ++i) hm.pixels[i] = (uint8_t)((i % 16) * 16);
    dg_bumpmap_desc bd;
    memset(&bd, 0, sizeof bd);
    bd.height_map = &hm;
    bd.gen.strength = 2.0f;
    dg_bumpmap *bump = NULL;
    DGT_CHECK_OK(dg_bumpmap_create(ctx, &bd, &bump));
    uint8_t px[8 * 8 * 4], white[4 * 4 * 4];
    for (int i = 0; i < 64; ++i) {
        uint8_t v = ((i % 8) / 4 + (i / 8) / 4) % 2 ? 255 : 60;
        px[4 * i] = v, px[4 * i + 1] = 200, px[4 * i + 2] = 255 - v, px[4 * i + 3] = 255;
    }
    memset(white, 255, sizeof white);
    dg_texture_desc td;
    memset(&td, 0, sizeof td);
    td.width = td.height = 8;
    td.data[0] = px;
    dg_texture *slide = NULL, *base = NULL;
    DGT_CHECK_OK(dg_texture_create(ctx, &td, &slide));
    td.width = td.height = 4;
    td.data[0] = white;
    DGT_CHECK_OK(dg_texture_create(ctx, &td, &base));
    dg_projector_desc pd;
    memset(&pd, 0, sizeof pd);
    pd.position = dg_v3(0.3f, 0.2f, 2.5f);
    pd.target = dg_v3(0, 0, 0);
    pd.fovy_deg = 40.0f;
    pd.aspect = 1.0f;
    pd.slide = slide;
    pd.attenuation = true;
    pd.linear_attenuation = 0.1f;
    dg_projector *proj = NULL;
    DGT_CHECK_OK(dg_projector_create(ctx, &pd, &proj));

    dg_caps *caps = &ctx->caps;
    const int all_units = caps->max_texture_units;
    DGT_CHECK_MSG(all_units >= 6, "the context has %d texture units (the comparison needs 6)", all_units);

    /* 1. Textured material under a point light with ambient: the bump chain
     *    needs 3 units at least, the projector 2 or 3. With 4 units in all
     *    the bump check must see only what the projector leaves. */
    dg_light pt;
    memset(&pt, 0, sizeof pt);
    pt.type = DG_LIGHT_POINT;
    pt.position = dg_v3(0.5f, 0.8f, 2.0f);
    pt.ambient = dg_v3(0.1f, 0.1f, 0.1f);
    pt.linear_attenuation = 0.2f;
    DGT_CHECK_OK(dg_set_light(ctx, &pt));
    dg_material tm = dg_material_default();
    tm.texture = base;
    dg_draw_desc d;
    memset(&d, 0, sizeof d);
    d.mesh = plane;
    d.material = &tm;
    d.bump = bump;
    d.projector = proj;
    caps->max_texture_units = 4;
    dg_result r;
    dg_image failed = render(ctx, &d, &r);
    DGT_CHECK_MSG(r == DG_ERR_UNSUPPORTED, "bump + projector in 4 units: %s", dg_result_string(r));
    DGT_CHECK_MSG(strstr(dg_last_error(), "bump mapping") && strstr(dg_last_error(), "free"),
                  "refused by the bump chain's check, got: %s", dg_last_error());
    /* nothing was drawn */
    float c[4];
    dgt_pixel(&failed, W / 2, H / 2, c);
    DGT_CHECK_MSG(c[0] == 0 && c[1] == 0 && c[2] == 0, "the refused draw left %.3f %.3f %.3f", c[0], c[1], c[2]);
    dg_image_free(&failed);

    /* 2. An untextured grey material under a directional light without
     *    ambient is DOT3 alone (1 unit): it fits beside the projector and
     *    renders as with every unit free. */
    dg_light dl;
    memset(&dl, 0, sizeof dl);
    dl.direction = dg_v3(-0.3f, -0.2f, -1.0f);
    DGT_CHECK_OK(dg_set_light(ctx, &dl));
    dg_material grey = dg_material_default();
    d.material = &grey;
    caps->max_texture_units = all_units;
    dg_image roomy = render(ctx, &d, &r);
    DGT_CHECK_OK(r);
    caps->max_texture_units = 3;
    dg_image tight = render(ctx, &d, &r);
    DGT_CHECK_OK(r);
    dgt_check_similar(&roomy, &tight, "fixed_units_tight", 0, 0.0);
    dgt_pixel(&tight, W / 2, H / 2, c);
    DGT_CHECK_MSG(c[0] + c[1] + c[2] > 0.1f, "the tight draw is lit (%.3f %.3f %.3f)", c[0], c[1], c[2]);
    dg_image_free(&roomy);
    dg_image_free(&tight);

    /* 3. Still usable: everything back, the first draw succeeds. */
    caps->max_texture_units = all_units;
    DGT_CHECK_OK(dg_set_light(ctx, &pt));
    d.material = &tm;
    dg_image ok = render(ctx, &d, &r);
    DGT_CHECK_OK(r);
    dg_image_free(&ok);

    dg_projector_destroy(proj);
    dg_texture_destroy(slide);
    dg_texture_destroy(base);
    dg_bumpmap_destroy(bump);
    dg_image_free(&hm);
    dg_mesh_destroy(plane);
    dg_context_destroy(ctx);
    return dgt_end();
}
