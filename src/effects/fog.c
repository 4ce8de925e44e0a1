/* Fog: glFog on the fixed backend, a per-pixel factor in the lit shader.
 * Both use d = |z_eye| by default, so the two backends agree; the shader
 * can use radial distance instead. */
#include "shader/shader_backend.h"
#include "dgi_shaders.h"
#if defined(DMGL_HAVE_FIXED)
#include "fixed/fixed_backend.h"
#endif

#include <math.h>

dg_result dg_set_fog(dg_context *ctx, const dg_fog *fog) {
    DGI_CHECK_CTX(ctx, "dg_set_fog");
    if (!fog) {
        ctx->render.fog_enabled = false;
        return DG_OK;
    }
    DGI_CHECK_ARG((unsigned)fog->mode <= DG_FOG_EXP2, "dg_set_fog", "unknown fog mode");
    DGI_CHECK_ARG((unsigned)fog->distance <= DG_FOG_DISTANCE_RADIAL, "dg_set_fog", "unknown fog distance");
    DGI_CHECK_ARG(dgi_finite(fog->color.x) && dgi_finite(fog->color.y) && dgi_finite(fog->color.z), "dg_set_fog",
                  "colour has NaN or Inf");
    if (fog->mode == DG_FOG_LINEAR) {
        DGI_CHECK_ARG(dgi_finite(fog->start) && dgi_finite(fog->end) && fog->start >= 0 && fog->end > fog->start,
                      "dg_set_fog", "linear fog needs 0 <= start < end");
    } else {
        DGI_CHECK_ARG(dgi_finite(fog->density) && fog->density > 0, "dg_set_fog", "exp/exp2 fog needs density > 0");
    }
    if (fog->distance == DG_FOG_DISTANCE_RADIAL && dgi_is_fixed(ctx))
        return dgi_fail(DG_ERR_UNSUPPORTED, "dg_set_fog: radial fog distance needs the shader backend (glFog uses depth)");
    ctx->render.fog = *fog;
    ctx->render.fog_enabled = true;
    return DG_OK;
}

float dg_fog_factor(const dg_fog *fog, float d) {
    if (!fog) return 1.0f;
    float f;
    d = fabsf(d);
    switch (fog->mode) {
    case DG_FOG_LINEAR: f = (fog->end - d) / (fog->end - fog->start); break;
    case DG_FOG_EXP: f = expf(-fog->density * d); break;
    default: {
        float x = fog->density * d;
        f = expf(-x * x);
    }
    }
    return f < 0 ? 0 : f > 1 ? 1 : f;
}

static bool fog_enabled(dg_context *ctx, const dgi_draw_state *st) {
    (void)ctx;
    return st->fog;
}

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
    .enabled = fog_enabled,
    .variant = fog_variant,
    .bind = fog_bind,
};

#if defined(DMGL_HAVE_FIXED)
static dg_result fog_begin(dg_context *ctx, const dgi_draw_state *st, dgi_fixed_pass *fd) {
    (void)ctx;
    (void)fd;
    dgi_fixed_fog_apply(&st->render->fog);
    return DG_OK;
}

static void fog_end(dg_context *ctx, const dgi_draw_state *st, dgi_fixed_pass *fd) {
    (void)ctx;
    (void)st;
    (void)fd;
    glDisable(GL_FOG);
}

const dgi_fixed_feature dgi_fixed_feature_fog = {
    .name = "fog",
    .enabled = fog_enabled,
    .begin = fog_begin,
    .end = fog_end,
};
#endif
