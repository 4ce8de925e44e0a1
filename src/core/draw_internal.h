/* What a dg_draw call hands to the backends and to the effect features. */
#ifndef DMGL_DRAW_INTERNAL_H
#define DMGL_DRAW_INTERNAL_H

#include "core/context_internal.h"
#include "core/mesh_internal.h"
#include "core/texture_internal.h"

typedef struct dgi_draw_state {
    const dg_draw_desc *desc;
    const dg_mesh *mesh;
    dg_mat4 model, view, proj;
    dg_mat4 model_view, view_proj, mvp;
    dg_mat3 normal_matrix;   /* world-space normals: inverse transpose of model */
    dg_material material;    /* defaults resolved */
    const dgi_render_state *render;
    bool lit;                /* a light is set and the draw is not unlit */
    bool fog;                /* fog applies to this draw */
} dgi_draw_state;

/* Resolve defaults, validate and fill st (shared by both backends). */
dg_result dgi_draw_state_init(dg_context *ctx, const dg_draw_desc *desc, dgi_draw_state *st);

/* Backend entry points. */
dg_result dgi_shader_draw(dg_context *ctx, const dgi_draw_state *st);
dg_result dgi_fixed_draw(dg_context *ctx, const dgi_draw_state *st);
dg_result dgi_shader_draw_texture_rect(dg_context *ctx, const dg_texture *tex, const float rect[4], const float rgba[4], dg_blend blend);
dg_result dgi_fixed_draw_texture_rect(dg_context *ctx, const dg_texture *tex, const float rect[4], const float rgba[4], dg_blend blend);

/* GL blend state for a dg_blend (works on both pipelines). */
void dgi_apply_blend(dg_blend blend);

/* Light direction towards the light (directional) or light position (point)
 * as the lighting code wants it, in world space. */
static inline dg_vec3 dgi_light_direction_to_light(const dg_light *l) {
    dg_vec3 d = dg_vec3_normalize(l->direction);
    return dg_vec3_scale(d, -1.0f);
}

#endif
