/* Bump mapping on the shader backend: the lit shader's normal is replaced
 * per pixel by the normal map's normal taken through the interpolated TBN
 * frame (fs_normal hook). */
#include "effects/bump/bump_internal.h"
#include "shader/shader_backend.h"
#include "dgi_shaders.h"

static unsigned bump_variant(dg_context *ctx, const dgi_draw_state *st) {
    (void)ctx;
    return st->desc->bump->no_base_texture ? 1u : 0u;
}

static void bump_bind(dg_context *ctx, dgi_program *p, const dgi_draw_state *st, int *unit) {
    (void)ctx;
    dgi_set_texture(p, "u_bump_map", st->desc->bump->normal_map, (*unit)++);
    dgi_set_float(p, "u_bump_handedness", dgi_bump_handedness(&st->model));
}

/* The tangent goes to world space through the model matrix (tangents follow
 * the surface, unlike normals) and is made orthogonal to the normal per
 * vertex; a zero or normal-parallel tangent gets the perpendicular
 * dg_mesh_data_compute_tangents would choose. The fragment shader only
 * decodes the texel, as (c - 128) / 127 so that a flat texel leaves n
 * exactly as it was, and takes it through the interpolated frame. */
const dgi_shader_feature dgi_shader_feature_bump = {
    .name = "bump",
    .variant_count = 2u,
    .vs_decl = DGI_GLSL(dgi_shader_bump_vs_decl_glsl),
    .vs_main = DGI_GLSL(dgi_shader_bump_vs_main_glsl),
    .fs_decl = DGI_GLSL(dgi_shader_bump_fs_decl_glsl),
    .fs_normal = DGI_GLSL(dgi_shader_bump_fs_normal_glsl),
    .enabled = dgi_bump_enabled,
    .variant = bump_variant,
    .check = dgi_bump_check,
    .bind = bump_bind,
};
