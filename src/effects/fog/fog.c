/* Fog: the API (dg_set_fog, validated), the GL-free factor, and when it
 * applies. Each backend's part: fog_shader.c (a per-pixel factor in the lit
 * shader, src/effects/fog/shaders/) and fog_fixed.c (glFog). Both use
 * d = |z_eye| by default, so the two backends agree; the shader can use
 * radial distance instead. */
#include "effects/fog/fog_internal.h"
#include "core/util.h"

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
        return DGI_FAIL(DG_ERR_UNSUPPORTED, "radial fog distance needs the shader backend (glFog uses depth)");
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

bool dgi_fog_enabled(dg_context *ctx, const dgi_draw_state *st) {
    (void)ctx;
    return st->fog;
}
