/* Projective texture lighting on the shader backend: the lit shader's
 * projector feature (the slide looked up through the projector's texture
 * matrix). The slide is used as it is, so the shader ops do nothing. */
#include "effects/projector/projector_internal.h"
#include "shader/shader_backend.h"
#include "dgi_shaders.h"

static dg_result shader_sync(dg_projector *p, bool force_copy) {
    (void)p;
    (void)force_copy;
    return DG_OK;
}

static void shader_release(dg_projector *p) { (void)p; }

const dgi_projector_ops dgi_projector_shader_ops = {
    .sync = shader_sync,
    .release = shader_release,
};

static bool proj_enabled(dg_context *ctx, const dgi_draw_state *st) {
    (void)ctx;
    return dgi_projector_applies(st);
}

/* Variant: 1 for add mode, + 2 with attenuation. */
static unsigned proj_variant(dg_context *ctx, const dgi_draw_state *st) {
    (void)ctx;
    const dg_projector *p = st->desc->projector;
    return (p->desc.mode == DG_PROJECTOR_ADD ? 1u : 0u) + (p->desc.attenuation ? 2u : 0u);
}

static dg_result proj_check(dg_context *ctx, const dgi_draw_state *st) {
    const dg_projector *p = st->desc->projector;
    if (p->ctx != ctx) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_draw: the projector belongs to another context");
    if (!dgi_context_has(ctx, p->desc.slide)) /* not owned: the application may have destroyed it */
        return dgi_fail(DG_ERR_STATE, "dg_draw: the projector's slide texture was destroyed (dg_projector_update with a new one)");
    return DG_OK;
}

static void proj_bind(dg_context *ctx, dgi_program *prog, const dgi_draw_state *st, int *unit) {
    (void)ctx;
    const dg_projector *p = st->desc->projector;
    dg_mat4 tm = dg_mat4_mul(dgi_projector_bias_matrix(), dg_mat4_mul(p->proj, dg_mat4_mul(p->view, st->model)));
    dgi_set_mat4(prog, "u_proj_tex", &tm);
    const dg_texture *slide = p->desc.slide;
    dgi_set_texture(prog, "u_proj_slide", slide, (*unit)++);
    /* Clamp lookups half a texel inside, as CLAMP_TO_EDGE would, whatever
     * the slide's own wrap mode. */
    float hu = 0.5f / (float)slide->width, hv = 0.5f / (float)slide->height;
    dgi_set_vec4(prog, "u_proj_clamp", dg_v4(hu, hv, 1.0f - hu, 1.0f - hv));
    dgi_set_vec3(prog, "u_proj_tint", p->tint);
    dgi_set_vec3(prog, "u_proj_att",
                 dg_v3(p->desc.constant_attenuation, p->desc.linear_attenuation, p->desc.quadratic_attenuation));
}

/* The lookup is done unconditionally (derivatives stay defined for
 * mipmapped slides) and selected by the exact frustum test; dividing by
 * max(q, 1e-4) keeps the coordinates finite behind the projector. */
const dgi_shader_feature dgi_shader_feature_projector = {
    .name = "projector",
    .variant_count = 4u /* add + 2 * attenuation */,
    .vs_decl = DGI_GLSL(dgi_shader_projector_vs_decl_glsl),
    .vs_main = DGI_GLSL(dgi_shader_projector_vs_main_glsl),
    .fs_decl = DGI_GLSL(dgi_shader_projector_fs_decl_glsl),
    .fs_color = DGI_GLSL(dgi_shader_projector_fs_color_glsl),
    .enabled = proj_enabled,
    .variant = proj_variant,
    .check = proj_check,
    .bind = proj_bind,
};
