/* Shadow mapping on the shader backend: the context slot with the depth
 * programs, and the lit shader's `shadowmap` feature (fs_shadow hook). */
#include "effects/shadowmap/shadowmap_internal.h"
#include "dgi_shaders.h"

static void sm_slot_destroy(dg_context *ctx, void *data) {
    (void)ctx;
    sm_slot *s = data;
    for (int i = 0; i < 2; ++i)
        if (s->ready[i]) dgi_program_destroy(&s->depth[i]);
}

sm_slot *dgi_shadow_map_slot(dg_context *ctx) { return dgi_context_slot(ctx, DGI_SLOT_SHADOW_MAP, sizeof(sm_slot), sm_slot_destroy); }

dg_shadow_map *dgi_shadow_map_active(const dg_context *ctx) {
    const sm_slot *s = dgi_context_slot_peek(ctx, DGI_SLOT_SHADOW_MAP);
    return s ? s->active : NULL;
}

/* ---- Depth pass program ---------------------------------------------------- */

/* Packed: window depth z in [0,1) split into three exact base-255 digits
 * (floor, not fract tricks, so 8-bit rounding cannot carry). The depth
 * texture path writes no colour (there is no colour attachment). */

dgi_program *dgi_shadow_map_depth_program(dg_context *ctx, bool packed) {
    sm_slot *s = dgi_shadow_map_slot(ctx);
    if (!s) {
        dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_shadow_map: out of memory");
        return NULL;
    }
    int k = packed ? 1 : 0;
    if (!s->ready[k]) {
        if (dgi_program_build(ctx, "shadow map depth", dgi_shader_shadowmap_depth_vert, dgi_shader_shadowmap_depth_frag, packed ? "#define DG_SM_PACKED 1\n" : NULL,
                              &s->depth[k]) != DG_OK)
            return NULL;
        s->ready[k] = true;
    }
    return &s->depth[k];
}

/* ---- Lit shader feature ---------------------------------------------------- */

static bool sm_enabled(dg_context *ctx, const dgi_draw_state *st) {
    if (!st->lit || st->desc->no_shadow_map) return false;
    dg_shadow_map *m = dgi_shadow_map_active(ctx);
    return m && m->rendered;
}

/* Variant: box width (1..7, 0 = hard edges) + 8 if packed + 16 if perspective. */
static unsigned sm_variant(dg_context *ctx, const dgi_draw_state *st) {
    (void)st;
    dg_shadow_map *m = dgi_shadow_map_active(ctx);
    if (!m) return 0;
    return (unsigned)m->width + (m->storage == DG_SHADOW_MAP_PACKED_RGBA8 ? 8u : 0u) + (m->perspective ? 16u : 0u);
}

static void sm_bind(dg_context *ctx, dgi_program *p, const dgi_draw_state *st, int *unit) {
    (void)st;
    dg_shadow_map *m = dgi_shadow_map_active(ctx);
    if (!m) return;
    glActiveTexture(GL_TEXTURE0 + (GLenum)*unit);
    glBindTexture(GL_TEXTURE_2D, m->tex);
    glActiveTexture(GL_TEXTURE0);
    dgi_set_int(p, "u_shadow_map", *unit);
    (*unit)++;
    dgi_set_mat4(p, "u_shadow_view", &m->view);
    dgi_set_mat4(p, "u_shadow_proj", &m->tex_proj);
    dgi_set_vec4(p, "u_shadow_params", dg_v4(m->znear, m->zfar, (float)m->size, m->darkness));
    float slope = m->bias_scale * (m->width ? 0.75f * (float)(m->width + 1) : 1.0f);
    dgi_set_vec4(p, "u_shadow_bias", dg_v4(m->texel_const, m->texel_per_depth, slope, m->bias_scale));
}

const dgi_shader_feature dgi_shader_feature_shadowmap = {
    .name = "shadowmap",
    .variant_count = 32u /* pcf width 0..7 + 8 if packed + 16 if perspective */,
    .fs_decl = DGI_GLSL(dgi_shader_shadowmap_fs_decl_glsl),
    .fs_shadow = DGI_GLSL(dgi_shader_shadowmap_fs_shadow_glsl),
    .enabled = sm_enabled,
    .variant = sm_variant,
    .bind = sm_bind,
};
