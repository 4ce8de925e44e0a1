/* Billboard internals shared by the API (billboard.c) and its two
 * pipelines (billboard_shader.c, billboard_fixed.c). */
#ifndef DMGL_BILLBOARD_INTERNAL_H
#define DMGL_BILLBOARD_INTERNAL_H

#include "shader/shader_backend.h" /* the batch holds its programs (always built) */
#include "core/util.h"
#include "dmgl/effect_billboard.h"

#include <math.h>

enum { BB_INSTANCED = 0, BB_EXPANDED, BB_FIXED };

/* One billboard as the shaders read it (48 bytes). */
typedef struct bb_rec {
    float pos[3];
    float shape[4]; /* width, height, cos(rotation), sin(rotation) */
    float uv[4];    /* u0, v0, u1, v1 */
    uint8_t color[4];
} bb_rec;

/* ES 2 vertex: the billboard plus which corner this vertex is. */
typedef struct bb_vert_expanded {
    bb_rec rec;
    uint8_t corner[4]; /* (0|1, 0|1, 0, 0) */
} bb_vert_expanded;

/* ES 1.1 vertex: the finished corner. */
typedef struct bb_vert_fixed {
    float pos[3];
    float uv[2];
    uint8_t color[4];
} bb_vert_fixed;

#define BB_PROGRAMS 8
#define BB_USHORT_QUADS 16384 /* 4 * 16384 vertices fit 16-bit indices */

/* What the corners depend on, per draw. */
typedef struct bb_camera {
    dg_mat4 view, proj;
    dg_vec3 eye;
    dg_vec3 right, up;      /* world directions of eye-space x and y (inverse view columns) */
    dg_vec3 right_unit;     /* normalised right: fallback axis                              */
    dg_vec3 axial_fallback; /* right made perpendicular to the axial axis                   */
    float w_row[4];         /* row 3 of proj * view: clip w of a world point                */
    float kx, ky;           /* pixels to eye units at w = 1: 2 / (P00 * W), 2 / (P11 * H)  */
    float px_to_ndc[2];     /* 2 / W, 2 / H                                                 */
    /* NDC per pixel of the caller's (size_in_pixels): px_to_ndc times the
     * supersampling factor while the supersampled default framebuffer is
     * bound (dgi_fb_scale), where W and H count its own larger pixels. */
    float size_px_to_ndc[2];
} bb_camera;

struct dg_billboard_batch;

/* What differs per pipeline (picked once in dg_billboard_batch_create). */
typedef struct dgi_billboard_ops {
    /* Upload what changed and draw the batch (fog: the context's fog applies). */
    dg_result (*draw)(struct dg_billboard_batch *b, const dg_billboard_draw_desc *d, const bb_camera *cam, bool fog);
} dgi_billboard_ops;

extern const dgi_billboard_ops dgi_billboard_shader_ops;
extern const dgi_billboard_ops dgi_billboard_fixed_ops;

struct dg_billboard_batch {
    dg_context *ctx;
    const dgi_billboard_ops *ops;
    dg_billboard_style style; /* axis normalised */
    int capacity, count;
    int path;
    bool index32;
    bb_rec *recs;
    int dirty_lo, dirty_hi; /* [lo, hi): changed since the last upload */
    uint64_t version;       /* bumped by every change of the data      */

    /* Sorting: order of the last sort and what it was computed for. */
    uint32_t *order, *order_new, *keys, *keys_tmp, *idx_tmp;
    bool order_valid;
    float order_row[4];
    uint64_t order_version;
    int order_count;

    /* What the GPU buffers hold. */
    GLuint vbo, ibo, corner_vbo, sorted_ibo, point_ibo;
    bool gpu_sorted;        /* instances / ES 1.1 vertices / ES 2 quad indices in sorted order */
    bool point_ibo_valid;   /* ES 2: point_ibo holds order point_ibo_order_id           */
    uint64_t point_ibo_order_id;
    uint64_t gpu_order_id;  /* which sorted order (order_id at upload)                   */
    uint64_t order_id;      /* bumped whenever the sorted order changes                   */
    float gpu_camera[24];   /* ES 1.1: the camera the corners were computed for           */
    bool gpu_camera_valid;

    void *staging;
    size_t staging_size;

    /* Point sprites (shader pipelines, screen-aligned). */
    float max_point_size;
    int max_viewport[2];
    bool points_valid;
    int points_fit;           /* 0 quads, 1 points, 2 square unrotated points */
    bool points_one_rect;     /* every billboard has the texture rectangle points_rect */
    float points_rect[4];
    float points_key[9];
    uint64_t points_version;
    int points_count;

    /* Compiled variants (a batch rarely needs more than two or three). */
    struct {
        int slot;
        dgi_program prog;
    } programs[BB_PROGRAMS];
    int program_count;
    dg_billboard_stats stats;
    bool last_sorted;       /* the last draw used `order` */
    int last_drawn;
};

/* The billboard's right and up axes at p (before its rotation), scaled so
 * that corner = p + R * lx + U * ly for quad-local offsets (lx, ly), and
 * its unit normal. Mirrors the vertex shader, fallbacks included. */
static inline void bb_basis(const bb_camera *c, const dg_billboard_style *s, dg_vec3 p, dg_vec3 *R, dg_vec3 *U,
                            dg_vec3 *N) {
    switch (s->mode) {
    case DG_BILLBOARD_SCREEN:
        if (s->size_in_pixels) {
            float w = c->w_row[0] * p.x + c->w_row[1] * p.y + c->w_row[2] * p.z + c->w_row[3];
            *R = dgi_v3_scale(c->right, w * c->kx);
            *U = dgi_v3_scale(c->up, w * c->ky);
        } else {
            *R = c->right;
            *U = c->up;
        }
        if (N) *N = dg_vec3_normalize(dgi_v3_cross(c->right, c->up));
        return;
    case DG_BILLBOARD_WORLD: {
        dg_vec3 t = dgi_v3_sub(c->eye, p);
        float tt = dgi_v3_dot(t, t);
        dg_vec3 n = dgi_v3_scale(t, 1.0f / sqrtf(tt > 1e-30f ? tt : 1e-30f));
        dg_vec3 r = dgi_v3_cross(s->axis, n);
        float rr = dgi_v3_dot(r, r);
        if (rr > 1e-8f) {
            r = dgi_v3_scale(r, 1.0f / sqrtf(rr));
        } else {
            dg_vec3 alt = dgi_v3_madd(c->right_unit, n, -dgi_v3_dot(c->right_unit, n));
            float aa = dgi_v3_dot(alt, alt);
            r = dgi_v3_scale(alt, 1.0f / sqrtf(aa > 1e-30f ? aa : 1e-30f));
        }
        *R = r;
        *U = dgi_v3_cross(n, r);
        if (N) *N = n;
        return;
    }
    default: {
        dg_vec3 t = dgi_v3_sub(c->eye, p);
        dg_vec3 r = dgi_v3_cross(s->axis, t);
        float rr = dgi_v3_dot(r, r);
        if (rr > 1e-8f * dgi_v3_dot(t, t) && rr > 0) r = dgi_v3_scale(r, 1.0f / sqrtf(rr));
        else r = c->axial_fallback;
        *R = r;
        *U = s->axis;
        if (N) *N = dgi_v3_cross(r, s->axis);
        return;
    }
    }
}


/* Grow the staging block to at least bytes; false when out of memory. */
bool dgi_billboard_ensure_staging(struct dg_billboard_batch *b, size_t bytes);
/* Quad indices of the billboards order[0..count) into dst. */
void dgi_billboard_write_order_indices(void *dst, const uint32_t *order, int count, bool index32);
/* Buffers keep their full capacity; a write covering all of it replaces
 * the storage (no wait for draws still reading the old contents). */
void dgi_billboard_upload(GLenum target, size_t offset, size_t bytes, size_t capacity_bytes, const void *data);
/* Fog colour that makes the blend mode fade correctly: additive batches
 * must add nothing in dense fog, multiplicative ones multiply by white. */
dg_vec3 dgi_billboard_fog_color(dg_blend blend, dg_vec3 fog);
void dgi_billboard_apply_depth_blend(const dg_billboard_draw_desc *d);
void dgi_billboard_restore_depth_blend(void);

#endif
