/* The lit shader's `volume_shadow` feature (fs_shadow hook): the direct
 * light of every lit draw times the active volume shadow's transmittance
 * (volume_shadow.c). */
#include "volume/volume_shadow_internal.h"

#include "shader/shader_backend.h"

#include "dgi_shaders.h"

static bool vs_enabled(dg_context *ctx, const dgi_draw_state *st) {
    if (!st->lit) return false;
    dg_volume_shadow *s = dgi_volume_shadow_active(ctx);
    return s && s->ready;
}

static void vs_bind(dg_context *ctx, dgi_program *p, const dgi_draw_state *st, int *unit) {
    (void)st;
    dg_volume_shadow *s = dgi_volume_shadow_active(ctx);
    if (!s) return;
    glActiveTexture(GL_TEXTURE0 + (GLenum)*unit);
    glBindTexture(GL_TEXTURE_2D, s->tex);
    glActiveTexture(GL_TEXTURE0);
    dgi_set_int(p, "u_volume_shadow", *unit);
    (*unit)++;
    dgi_set_mat4(p, "u_volume_shadow_map", &s->world_to_map);
}

const dgi_shader_feature dgi_shader_feature_volume_shadow = {
    .name = "volume_shadow",
    .fs_decl = DGI_GLSL(dgi_shader_volume_shadow_fs_decl_glsl),
    .fs_shadow = DGI_GLSL(dgi_shader_volume_shadow_fs_shadow_glsl),
    .enabled = vs_enabled,
    .bind = vs_bind,
};
