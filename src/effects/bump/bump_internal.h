/* Bump mapping internals shared by the API (bump.c) and its two backends
 * (bump_shader.c, bump_fixed.c). */
#ifndef DMGL_BUMP_INTERNAL_H
#define DMGL_BUMP_INTERNAL_H

#include "core/draw_internal.h"
#include "core/util.h"
#include "dmgl/effect_bump.h"

struct dg_bumpmap {
    dg_context *ctx;
    const dg_texture *normal_map;
    dg_texture *owned; /* generated from a height map */
    bool no_base_texture;
    GLuint color_vbo;  /* ES 1.1: per-vertex light vectors, refilled per draw */
    GLuint unit_tex;   /* ES 1.1: 1x1 texture that keeps constant-only stages enabled */
    /* ES 1.1: 1x1 textures holding the ambient colour of the one-stage
     * multiply-add, a few colours cached so that draws alternating between
     * materials do not rewrite a texture still in use */
    GLuint mad_tex[4];
    uint8_t mad_rgba[4][4];
    int mad_next;
};

/* The draw has a bump map (both backends' features). */
bool dgi_bump_enabled(dg_context *ctx, const dgi_draw_state *st);
/* The draw's bump map is usable on this context (both backends' features). */
dg_result dgi_bump_check(dg_context *ctx, const dgi_draw_state *st);
/* Sign of the model's handedness: mirroring flips the bitangent. */
float dgi_bump_handedness(const dg_mat4 *m);
/* Test hook (dgi_bump_set_unit_limit): pretend the context has at most this
 * many texture units (0: off). */
extern int dgi_bump_unit_limit;

#endif
