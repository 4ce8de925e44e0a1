/* The two pipelines agree on the same scene: the reference scene rendered
 * on ES 1.1 (per-vertex lighting) and on this shader profile (per-pixel)
 * from the same calls. Diffuse only: Gouraud and per-pixel diffuse on a
 * finely tessellated sphere differ by a few levels at most; specular
 * highlights legitimately differ (Gouraud, viewer at infinity) and are
 * tested against their own formulas in test_lit. */
#include "dgtest.h"

#include <string.h>

#define W 96
#define H 96

static dg_image render(dg_profile profile) {
    dg_image img;
    memset(&img, 0, sizeof img);
    dg_context_desc cd;
    memset(&cd, 0, sizeof cd);
    cd.profile = profile;
    cd.width = W;
    cd.height = H;
    cd.samples = 1; /* exact pixels across backends: no anti-aliasing */
    dg_context *ctx = NULL;
    DGT_CHECK_OK(dg_context_create(&cd, &ctx));
    if (!ctx) return img;
    dg_mesh_data md;
    dg_mesh *sphere = NULL, *cube = NULL;
    DGT_CHECK_OK(dg_mesh_data_sphere(0.8f, 96, 64, &md));
    DGT_CHECK_OK(dg_mesh_create(ctx, &md, &sphere));
    dg_mesh_data_free(&md);
    DGT_CHECK_OK(dg_mesh_data_cube(0.7f, &md));
    DGT_CHECK_OK(dg_mesh_create(ctx, &md, &cube));
    dg_mesh_data_free(&md);
    dg_set_camera_look_at(ctx, dg_v3(0.5f, 1.0f, 4.0f), dg_v3(0, 0, 0), dg_v3(0, 1, 0), 40, 1, 0.5f, 20);
    dg_light l;
    memset(&l, 0, sizeof l);
    l.direction = dg_v3(-0.3f, -0.8f, -0.6f);
    l.ambient = dg_v3(0.15f, 0.15f, 0.15f);
    dg_set_light(ctx, &l);
    dg_material m = dg_material_default();
    m.diffuse = dg_v4(0.3f, 0.7f, 0.9f, 1);
    dg_clear(ctx, 0.1f, 0.1f, 0.1f, 1);
    dg_draw_desc d;
    memset(&d, 0, sizeof d);
    d.mesh = sphere;
    d.material = &m;
    d.model = dg_mat4_translate(dg_v3(-0.5f, 0, 0));
    DGT_CHECK_OK(dg_draw(ctx, &d));
    m.diffuse = dg_v4(0.9f, 0.5f, 0.2f, 1);
    d.mesh = cube;
    d.model = dg_mat4_mul(dg_mat4_translate(dg_v3(0.7f, 0, 0.3f)), dg_mat4_rotate(dg_v3(1, 1, 0), 0.6f));
    DGT_CHECK_OK(dg_draw(ctx, &d));
    img = dgt_read(ctx);
    dg_mesh_destroy(sphere);
    dg_mesh_destroy(cube);
    dg_context_destroy(ctx);
    return img;
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    dg_image fixed = render(DG_PROFILE_ES1);
    dg_image shader = render(dgt_profile());
    if (fixed.pixels && shader.pixels) {
        dg_image_diff diff;
        DGT_CHECK_OK(dg_image_compare(&fixed, &shader, 6, &diff, NULL));
        /* stated tolerance: RMSE <= 2/255 and at most 1% of pixels (the
         * silhouettes, where coverage rules may differ) off by more than 6/255 */
        DGT_CHECK_MSG(diff.rmse <= 2.0 / 255, "RMSE %.5f", diff.rmse);
        DGT_CHECK_MSG(diff.fraction_over <= 0.01, "%.3f%% pixels over 6/255", diff.fraction_over * 100);
        printf("es1 vs %s: RMSE %.5f, max %d, %.3f%% over 6/255\n", dgt_profile_name(), diff.rmse, diff.max_abs,
               diff.fraction_over * 100);
        dgt_check_similar(&fixed, &shader, "cross_backend", 6, 0.01);
    }
    dg_image_free(&fixed);
    dg_image_free(&shader);
    return dgt_end();
}
