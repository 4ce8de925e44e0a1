/* The reference scene: Suzanne, Blinn-Phong lit, turning under one light. */
#include "scene.h"

#include <string.h>

typedef struct lit_state {
    dg_mesh *suzanne;
} lit_state;

static dg_result lit_init(dg_context *ctx, void *state, const dgs_params *p) {
    lit_state *s = state;
    return dgs_load_suzanne(ctx, p, &s->suzanne);
}

static dg_result lit_frame(dg_context *ctx, void *state, const dgs_params *p) {
    lit_state *s = state;
    dg_clear(ctx, 0.12f, 0.13f, 0.16f, 1.0f);
    dgs_reference_camera(ctx, p);
    dgs_reference_light(ctx);
    dg_material m = dgs_reference_material();
    dg_draw_desc d = dgs_reference_draw(s->suzanne, &m, p);
    return dg_draw(ctx, &d);
}

static void lit_destroy(dg_context *ctx, void *state) {
    (void)ctx;
    lit_state *s = state;
    dg_mesh_destroy(s->suzanne);
}

static const dgs_scene k_lit = {
    .name = "lit_suzanne",
    .title = "Reference scene: Blinn-Phong lit Suzanne (per vertex on es1, per pixel on es2/es3)",
    .group = "effects",
    .profiles = DGS_ALL,
    .gallery_frames = 1,
    .bench = true,
    .state_size = sizeof(lit_state),
    .init = lit_init,
    .frame = lit_frame,
    .destroy = lit_destroy,
};

void dgs_register_core(void) { dgs_register(&k_lit); }
