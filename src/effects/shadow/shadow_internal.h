/* Planar shadow internals shared by the pass (shadow.c) and its two
 * pipelines (shadow_shader.c, shadow_fixed.c). */
#ifndef DMGL_SHADOW_INTERNAL_H
#define DMGL_SHADOW_INTERNAL_H

#include "core/draw_internal.h"
#include "core/util.h"
#include "dmgl/effect_shadow.h"

struct dgi_planar_shadow_ops;

/* One dg_draw_planar_shadows call's flat-colour drawing state. */
typedef struct flat_pass {
    dg_context *ctx;
    const struct dgi_planar_shadow_ops *ops;
    struct dgi_program *prog; /* shader backend: the flat program in use */
    dg_mat4 view, proj;
} flat_pass;

/* What differs per pipeline in the pass (picked once per call from the
 * context): how flat geometry is drawn and coloured, and fog. */
typedef struct dgi_planar_shadow_ops {
    /* Set up flat drawing (fog: NULL, or the fog the shadows get). */
    dg_result (*begin)(flat_pass *fp, const dg_fog *fog);
    void (*color)(flat_pass *fp, float r, float g, float b, float a);
    /* world: the object-to-world transform (shadow matrix included). */
    void (*draw_mesh)(flat_pass *fp, const dg_mesh *mesh, dg_mat4 world);
    /* A world-space quad as a 4-vertex strip from client memory. */
    void (*draw_rect)(flat_pass *fp, const float xyz[12]);
    /* Around one receiver's casters (directional: the light is at infinity). */
    void (*receiver_begin)(flat_pass *fp, const dg_fog *fog, bool directional);
    void (*receiver_end)(flat_pass *fp);
    /* Back to the state the draws expect. */
    void (*end)(flat_pass *fp);
} dgi_planar_shadow_ops;

extern const dgi_planar_shadow_ops dgi_planar_shadow_shader_ops;
extern const dgi_planar_shadow_ops dgi_planar_shadow_fixed_ops;

#endif
