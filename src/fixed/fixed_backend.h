/* Fixed-function (ES 1.1) backend internals and the hooks through which the
 * effects configure texture units and state around a draw. */
#ifndef DMGL_FIXED_BACKEND_H
#define DMGL_FIXED_BACKEND_H

#include "core/draw_internal.h"

/* Shared by the features of one draw. */
typedef struct dgi_fixed_draw {
    int next_unit;          /* first free texture unit                       */
    bool base_texture_done; /* a feature already placed the base texture     */
    bool lighting_done;     /* a feature replaced fixed-function lighting    */
} dgi_fixed_pass;

/* An effect's fixed-pipeline implementation. begin() runs after the
 * matrices (GL_MODELVIEW = view * model, GL_PROJECTION = proj), the light
 * (unless a feature set lighting_done) and the vertex arrays (position,
 * normal, texcoord of unit 0 = mesh uv, from the mesh VBO) are set; it
 * claims texture units from next_unit. end() restores what begin changed. */
typedef struct dgi_fixed_feature {
    const char *name;
    bool (*enabled)(dg_context *ctx, const dgi_draw_state *st);
    dg_result (*check)(dg_context *ctx, const dgi_draw_state *st); /* optional */
    /* Runs before lighting and the base texture are set up (bump mapping
     * replaces both); optional. */
    dg_result (*prepare)(dg_context *ctx, const dgi_draw_state *st, dgi_fixed_pass *fd);
    dg_result (*begin)(dg_context *ctx, const dgi_draw_state *st, dgi_fixed_pass *fd);
    void (*end)(dg_context *ctx, const dgi_draw_state *st, dgi_fixed_pass *fd);
    /* Texture units begin() claims for this draw (optional: none). The
     * features before it in the list keep that many free. */
    int (*units)(dg_context *ctx, const dgi_draw_state *st);
} dgi_fixed_feature;

extern const dgi_fixed_feature *const dgi_fixed_features[];
extern const int dgi_fixed_feature_count;
/* Texture units the enabled features after `self` claim in this draw. */
int dgi_fixed_units_after(dg_context *ctx, const dgi_draw_state *st, const dgi_fixed_feature *self);

struct dgi_fixed_backend {
    int reserved;
};

/* Texture unit helpers. */
void dgi_fixed_unit_disable(int unit);
/* One 4-vertex triangle strip from client arrays, no buffer bound: `pos`
 * with pos_size floats a vertex, `uv` with uv_size on the client texture
 * unit that is active (the one ES 1.1 client-array quad). */
void dgi_fixed_draw_strip4(int pos_size, const float *pos, int uv_size, const float *uv);
/* glFog from f (mode, colour, start/end, density), nicest hint, GL_FOG on
 * (the one glFog setup: meshes and planar shadows). */
void dgi_fixed_fog_apply(const dg_fog *f);
/* Load a matrix into GL_TEXTURE of `unit`. */
void dgi_fixed_texture_matrix(int unit, const dg_mat4 *m);

#endif
