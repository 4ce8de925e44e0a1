/* Fog on the ES 1.1 fixed pipeline: glFog (dgi_fixed_fog_apply) around the
 * draw. Built only with the fixed backend. */
#include "effects/fog/fog_internal.h"
#include "fixed/fixed_backend.h"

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
    .enabled = dgi_fog_enabled,
    .begin = fog_begin,
    .end = fog_end,
};
