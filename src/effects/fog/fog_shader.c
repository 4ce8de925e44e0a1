/* Fog in the lit shader: the fog feature (pieces fog_fs_decl.glsl and
 * fog_fs_final.glsl at the fs_decl and fs_final hooks). */
#include "effects/fog/fog_internal.h"
#include "shader/shader_backend.h"
#include "dgi_shaders.h"

static unsigned fog_variant(dg_context *ctx, const dgi_draw_state *st) {
    (void)ctx;
    return (unsigned)st->render->fog.mode + 3u * (unsigned)st->render->fog.distance;
}

static void fog_bind(dg_context *ctx, dgi_program *p, const dgi_draw_state *st, int *unit) {
    (void)ctx;
    (void)unit;
    const dg_fog *f = &st->render->fog;
    dgi_set_vec3(p, "u_fog_color", f->color);
    if (f->mode == DG_FOG_LINEAR) dgi_set_vec3(p, "u_fog_params", dg_v3(f->start, f->end, 1.0f / (f->end - f->start)));
    else dgi_set_vec3(p, "u_fog_params", dg_v3(f->density, 0, 0));
}

/* Variant: mode (0 linear, 1 exp, 2 exp2) + 3 * (1 if radial).
 * Radial distance is computed as m * length(p / m) with m the largest
 * component, and exp2 as exp(-x*x) with x = density*d, so nothing squares
 * a large distance: that keeps the factor right under mediump (fp16). */
const dgi_shader_feature dgi_shader_feature_fog = {
    .name = "fog",
    .variant_count = 6u /* mode + 3 * radial */,
    .fs_decl = DGI_GLSL(dgi_shader_fog_fs_decl_glsl),
    .fs_final = DGI_GLSL(dgi_shader_fog_fs_final_glsl),
    .enabled = dgi_fog_enabled,
    .variant = fog_variant,
    .bind = fog_bind,
};
