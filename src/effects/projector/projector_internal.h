/* Projective texture lighting internals shared by the API (projector.c) and
 * its two backends (projector_shader.c, projector_fixed.c). */
#ifndef DMGL_PROJECTOR_INTERNAL_H
#define DMGL_PROJECTOR_INTERNAL_H

#include "core/draw_internal.h"
#include "dmgl/effect_projector.h"

/* How the ES 1.1 copy of the slide is prepared. */
typedef enum dgi_projector_bake {
    DGI_PROJECTOR_BAKE_SCALED = 0, /* tint / scale, the combiner's RGB_SCALE restores it */
    DGI_PROJECTOR_BAKE_CLAMPED     /* min(1, tint * slide): single-stage add             */
} dgi_projector_bake;

struct dg_projector;

/* What differs per pipeline (picked once in dg_projector_create): the ES 1.1
 * copies of the slide, ramp and step; the shader backend needs none. */
typedef struct dgi_projector_ops {
    /* Bring the pipeline's copies up to date (force_copy: the slide changed). */
    dg_result (*sync)(struct dg_projector *p, bool force_copy);
    void (*release)(struct dg_projector *p);
} dgi_projector_ops;

extern const dgi_projector_ops dgi_projector_shader_ops;
extern const dgi_projector_ops dgi_projector_fixed_ops;

struct dg_projector {
    dg_context *ctx;
    const dgi_projector_ops *ops;
    dg_projector_desc desc;  /* resolved: defaults applied, slide = the one in use */
    dg_texture *owned_slide; /* loaded by dg_projector_load_slide                 */
    dg_mat4 view, proj;
    dg_vec3 tint;            /* intensity * color                                   */
    float throw_distance;    /* |target - position|: the attenuation ramp's d0      */

    /* ES 1.1 state (unused on the shader backend). */
    bool use_cube;           /* cube-map path; else bordered 2D + q step            */
    dg_texture *copy;        /* the slide copy: cube map, or 2D with a black border */
    int copy_width, copy_height;    /* size of copy                                 */
    int inner_width, inner_height;  /* 2D: the slide's region inside the border     */
    const dg_texture *copy_source;  /* what was copied, with what                   */
    int copy_source_width, copy_source_height;
    dgi_projector_bake copy_bake;
    dg_vec3 copy_tint;
    float copy_scale;        /* RGB_SCALE the copy needs (1, 2 or 4)                */
    bool copy_valid;
    dg_texture *ramp;        /* attenuation ramp, 256 x 1                           */
    float ramp_key[4];       /* c, l, k, d0 it was built for                        */
    bool ramp_valid;
    dg_texture *step;        /* 2 x 1 q step (2D path)                              */
};

/* Tests set this before creating a projector to take the ES 1.1 fallback
 * path (bordered 2D slide plus q step) even where cube maps exist. */
extern bool dgi_projector_force_planar;

/* True when the mesh's bounds under `model` lie wholly outside the
 * projector's frustum (or behind it): then L = 0 on the whole draw. */
bool dgi_projector_misses(const dg_projector *p, const dg_mesh *mesh, const dg_mat4 *model);
/* Whether a draw needs the projector at all: add mode adds nothing to a
 * mesh the frustum misses (modulate still blackens it). */
bool dgi_projector_applies(const dgi_draw_state *st);

/* The texture bias matrix: NDC -1..1 to texture 0..1. */
dg_mat4 dgi_projector_bias_matrix(void);

/* The combiner scale for a tint: the smallest of 1, 2, 4 covering it. */
float dgi_projector_scale_for(dg_vec3 tint);
/* Whether this projector's fixed-pipeline draw needs the second, additive
 * pass (add mode whose light is a product of several units). */
bool dgi_projector_fixed_two_pass(const dg_projector *p);
/* Bring the ES 1.1 copies (slide copy, ramp, step) up to date. */
dg_result dgi_projector_fixed_sync(dg_projector *p, bool force_copy);
void dgi_projector_fixed_release(dg_projector *p);

#endif
