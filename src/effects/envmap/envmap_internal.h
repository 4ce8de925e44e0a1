/* Environment mapping internals shared by the API (envmap.c) and its two
 * backends (envmap_shader.c, envmap_fixed.c). */
#ifndef DMGL_ENVMAP_INTERNAL_H
#define DMGL_ENVMAP_INTERNAL_H

#include "core/draw_internal.h"
#include "core/util.h"
#include "dmgl/effect_envmap.h"

/* How the map is sampled on its context (may differ from the kind: the
 * fixed backend samples lat-long images through a cube map). */
typedef enum envmap_sample { SAMPLE_CUBE = 0, SAMPLE_LATLONG = 1, SAMPLE_SPHERE = 2 } envmap_sample;

#define ENV_DEFAULT_DYNAMIC_SIZE 128
#define ENV_FALLBACK_SPHERE_SIZE 256
#define ENV_TWO_PI 6.28318530717958647692f

/* State changed during draws through a const dg_envmap. */
typedef struct envmap_scratch {
    float *coords;        /* fixed: per-vertex sphere-map coordinates      */
    size_t coords_cap;    /* floats                                        */
    uint8_t *sphere_rgba; /* fixed fallback: resampled sphere map          */
    float sphere_rot[9];  /* view rotation the sphere map was made for     */
    bool sphere_valid;
} envmap_scratch;

struct dg_envmap;

/* What differs per pipeline outside the draw features: the sky background
 * (picked once in dg_envmap_create). */
typedef struct dgi_envmap_ops {
    /* Draw the sky through inv = inverse(proj * view rotation). */
    dg_result (*draw_background)(dg_context *ctx, const struct dg_envmap *env, const dg_mat4 *inv);
} dgi_envmap_ops;

extern const dgi_envmap_ops dgi_envmap_shader_ops;
extern const dgi_envmap_ops dgi_envmap_fixed_ops;

struct dg_envmap {
    dg_context *ctx;
    const dgi_envmap_ops *ops;
    dg_envmap_kind kind;
    envmap_sample sample;
    dg_texture *tex;
    bool owns_tex;
    /* GL parameters set on the owned texture beyond its dg_texture_desc
     * (set again after a context restore, which rebuilds it from the desc) */
    bool nearest_mip; /* GL_LINEAR_MIPMAP_NEAREST (not desc.trilinear)   */
    bool clamp_t;     /* lat-long: GL_CLAMP_TO_EDGE in t (the poles)     */
    bool dynamic;
    dg_render_target *rt;
    dg_envmap_scene_fn draw_scene;
    void *user;
    float znear, zfar;
    dg_vec4 clear_color;
    float strength;
    bool updating;
    dg_image latlong; /* fixed without cube maps: kept to rebuild the sphere map */
    envmap_scratch *scratch;
};

/* Bilinear sample of the lat-long image in direction d. */
void dgi_envmap_latlong_sample_dir(const dg_image *img, dg_vec3 d, float *out);
/* The view matrix's rotation (upper 3x3). */
dg_mat3 dgi_envmap_view_rotation(const dg_mat4 *v);
/* The draw has an envmap (both backends' features). */
bool dgi_envmap_enabled(dg_context *ctx, const dgi_draw_state *st);
/* The draw's envmap is usable on this context (both backends' features). */
dg_result dgi_envmap_check(dg_context *ctx, const dgi_draw_state *st);

#endif
