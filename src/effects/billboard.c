/* Billboards: single billboard matrices and batches drawn with one draw call.
 *
 * A batch keeps its billboards in host memory in the layout the shader
 * pipelines read (bb_rec), and tracks which of them changed since the last
 * upload. Three drawing paths:
 *   BB_INSTANCED  ES 3: bb_rec per instance, a 4-vertex corner strip.
 *   BB_EXPANDED   ES 2: bb_rec written four times with a corner attribute;
 *                 the vertex shader builds the corners; sorting rewrites
 *                 only the index buffer.
 *   BB_FIXED      ES 1.1: corners computed on the CPU (they depend on the
 *                 camera) into a vertex buffer in draw order.
 * The shader and the CPU compute the same corners (bb_basis mirrors the
 * vertex shader); see include/dmgl/effect_billboard.h for the formulas. */
#include "shader/shader_backend.h"
#include "core/util.h"
#include "dgi_shaders.h"
#if defined(DMGL_HAVE_FIXED)
#include "fixed/fixed_backend.h"
#endif
#include "dmgl/effect_billboard.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* The fog feature's snippets and uniforms are reused so billboards fog with
 * exactly the formula meshes use. */
extern const dgi_shader_feature dgi_shader_feature_fog;
#if defined(DMGL_HAVE_FIXED)
extern const dgi_fixed_feature dgi_fixed_feature_fog;
#endif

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
} bb_camera;

struct dg_billboard_batch {
    dg_context *ctx;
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

/* ---- small helpers -------------------------------------------------------- */

static uint8_t unorm8(float x) {
    return (uint8_t)(dgi_clamp01(x) * 255.0f + 0.5f);
}

static dg_result resolve_style(const dg_billboard_style *in, dg_billboard_style *out, const char *fn) {
    dg_billboard_style s;
    memset(&s, 0, sizeof s);
    if (in) s = *in;
    if ((unsigned)s.mode > DG_BILLBOARD_AXIAL) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: unknown billboard mode", fn);
    if (!dgi_finite3(s.axis)) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: style.axis has NaN or Inf", fn);
    if (!dgi_finite(s.pivot.x) || !dgi_finite(s.pivot.y) || fabsf(s.pivot.x) > 1e6f || fabsf(s.pivot.y) > 1e6f)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: style.pivot must be finite", fn);
    if (s.size_in_pixels && s.mode != DG_BILLBOARD_SCREEN)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: sizes in pixels need the screen-aligned mode", fn);
    float len = dg_vec3_length(s.axis);
    if (!(len > 0) || !dgi_finite(len)) s.axis = dg_v3(0, 1, 0);
    else s.axis = dg_vec3_scale(s.axis, 1.0f / len);
    *out = s;
    return DG_OK;
}

/* Everything the corners of this frame depend on. */
static dg_result camera_init(const dg_context *ctx, const dg_billboard_style *style, bb_camera *c, const char *fn) {
    memset(c, 0, sizeof *c);
    c->view = ctx->render.view;
    c->proj = ctx->render.proj;
    c->eye = ctx->render.eye;
    dg_mat4 inv;
    if (!dg_mat4_inverse(c->view, &inv)) return dgi_fail(DG_ERR_STATE, "%s: the camera's view matrix is singular", fn);
    c->right = dg_v3(inv.m[0], inv.m[1], inv.m[2]);
    c->up = dg_v3(inv.m[4], inv.m[5], inv.m[6]);
    c->right_unit = dg_vec3_normalize(c->right);
    dg_vec3 a = style->axis;
    dg_vec3 f = dgi_v3_madd(c->right_unit, a, -dg_vec3_dot(c->right_unit, a));
    if (dg_vec3_length(f) < 1e-4f) f = dg_vec3_cross(a, dg_vec3_normalize(dg_v3(inv.m[8], inv.m[9], inv.m[10])));
    c->axial_fallback = dg_vec3_normalize(f);
    dg_mat4 pv = dg_mat4_mul(c->proj, c->view);
    for (int i = 0; i < 4; ++i) c->w_row[i] = pv.m[i * 4 + 3];
    int vw = ctx->viewport[2] > 0 ? ctx->viewport[2] : 1, vh = ctx->viewport[3] > 0 ? ctx->viewport[3] : 1;
    c->px_to_ndc[0] = 2.0f / (float)vw;
    c->px_to_ndc[1] = 2.0f / (float)vh;
    if (style->size_in_pixels) {
        float p00 = c->proj.m[0], p11 = c->proj.m[5];
        if (!(fabsf(p00) > 0) || !(fabsf(p11) > 0))
            return dgi_fail(DG_ERR_STATE, "%s: pixel sizes need a projection with non-zero scale", fn);
        c->kx = c->px_to_ndc[0] / p00;
        c->ky = c->px_to_ndc[1] / p11;
    }
    return DG_OK;
}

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

/* ---- single billboards ------------------------------------------------------ */

dg_result dg_billboard_matrix(const dg_context *ctx, const dg_billboard_style *style, dg_vec3 position, dg_vec2 size,
                              float rotation, dg_mat4 *out) {
    static const char *fn = "dg_billboard_matrix";
    DGI_CHECK_CTX(ctx, fn);
    DGI_CHECK_ARG(out, fn, "out is NULL");
    *out = dg_mat4_identity();
    DGI_CHECK_ARG(dgi_finite3(position), fn, "position has NaN or Inf");
    DGI_CHECK_ARG(dgi_finite(size.x) && dgi_finite(size.y) && size.x > 0 && size.y > 0, fn,
                  "size must be finite and > 0");
    DGI_CHECK_ARG(dgi_finite(rotation), fn, "rotation has NaN or Inf");
    dg_billboard_style s;
    dg_result r = resolve_style(style, &s, fn);
    if (r != DG_OK) return r;
    bb_camera cam;
    r = camera_init(ctx, &s, &cam, fn);
    if (r != DG_OK) return r;
    dg_vec3 R, U, N;
    bb_basis(&cam, &s, position, &R, &U, &N);
    float c = s.mode == DG_BILLBOARD_AXIAL ? 1.0f : cosf(rotation);
    float sn = s.mode == DG_BILLBOARD_AXIAL ? 0.0f : sinf(rotation);
    dg_vec3 A = dg_vec3_scale(dg_vec3_add(dg_vec3_scale(R, c), dg_vec3_scale(U, sn)), size.x);
    dg_vec3 B = dg_vec3_scale(dg_vec3_add(dg_vec3_scale(R, -sn), dg_vec3_scale(U, c)), size.y);
    dg_vec3 T = dgi_v3_madd(dgi_v3_madd(position, A, -s.pivot.x), B, -s.pivot.y);
    dg_mat4 m = dg_mat4_identity();
    m.m[0] = A.x; m.m[1] = A.y; m.m[2] = A.z;
    m.m[4] = B.x; m.m[5] = B.y; m.m[6] = B.z;
    m.m[8] = N.x; m.m[9] = N.y; m.m[10] = N.z;
    m.m[12] = T.x; m.m[13] = T.y; m.m[14] = T.z;
    if (!dg_mat4_is_finite(&m) || dg_mat4_determinant(m) == 0.0f)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: the billboard is degenerate (eye at its position?)", fn);
    *out = m;
    return DG_OK;
}

dg_result dg_billboard_quad_data(dg_mesh_data *out) {
    DGI_CHECK_ARG(out, "dg_billboard_quad_data", "out is NULL");
    memset(out, 0, sizeof *out);
    out->vertices = dgi_calloc(4, sizeof(dg_vertex));
    out->indices = dgi_calloc(6, sizeof(uint32_t));
    if (!out->vertices || !out->indices) {
        dg_mesh_data_free(out);
        return DGI_FAIL(DG_ERR_OUT_OF_MEMORY, "out of memory");
    }
    for (int k = 0; k < 4; ++k) {
        dg_vertex *v = &out->vertices[k];
        float u = (float)(k & 1), t = (float)(k >> 1);
        v->position[0] = u - 0.5f;
        v->position[1] = t - 0.5f;
        v->normal[2] = 1.0f;
        v->uv[0] = u;
        v->uv[1] = t;
        v->tangent[0] = 1.0f;
        v->tangent[3] = 1.0f;
    }
    static const uint32_t idx[6] = {0, 1, 2, 2, 1, 3};
    memcpy(out->indices, idx, sizeof idx);
    out->vertex_count = 4;
    out->index_count = 6;
    return DG_OK;
}

dg_result dg_billboard_atlas_cell(int columns, int rows, int index, dg_vec4 *out) {
    static const char *fn = "dg_billboard_atlas_cell";
    DGI_CHECK_ARG(out, fn, "out is NULL");
    *out = dg_v4(0, 0, 1, 1);
    DGI_CHECK_ARG(columns >= 1 && rows >= 1 && columns <= 65536 && rows <= 65536, fn,
                  "columns and rows must be 1..65536");
    DGI_CHECK_ARG(index >= 0 && (long long)index < (long long)columns * rows, fn, "index outside the atlas");
    int col = index % columns, row = index / columns;
    /* Row 0 is the image's top, which dg_texture_from_image puts at v = 1. */
    *out = dg_v4((float)col / (float)columns, 1.0f - (float)(row + 1) / (float)rows, (float)(col + 1) / (float)columns,
                 1.0f - (float)row / (float)rows);
    return DG_OK;
}

/* ---- batch data ------------------------------------------------------------- */

static void destroy_gl(dg_billboard_batch *b) {
    dgi_ensure_current(b->ctx);
    if (b->vbo) glDeleteBuffers(1, &b->vbo);
    if (b->ibo) glDeleteBuffers(1, &b->ibo);
    if (b->corner_vbo) glDeleteBuffers(1, &b->corner_vbo);
    if (b->sorted_ibo) glDeleteBuffers(1, &b->sorted_ibo);
    if (b->point_ibo) glDeleteBuffers(1, &b->point_ibo);
    for (int i = 0; i < b->program_count; ++i) dgi_program_destroy(&b->programs[i].prog);
}

void dg_billboard_batch_destroy(dg_billboard_batch *b) {
    if (!b) return;
    destroy_gl(b);
    dgi_free(b->recs);
    dgi_free(b->order);
    dgi_free(b->order_new);
    dgi_free(b->keys);
    dgi_free(b->keys_tmp);
    dgi_free(b->idx_tmp);
    dgi_free(b->staging);
    dgi_context_detach(b->ctx, b);
    dgi_free(b);
}

static void write_natural_indices(void *dst, int first, int count, bool index32) {
    for (int q = first; q < first + count; ++q) {
        uint32_t v = (uint32_t)q * 4u;
        uint32_t i6[6] = {v, v + 1, v + 2, v + 2, v + 1, v + 3};
        if (index32) memcpy((uint32_t *)dst + (size_t)(q - first) * 6, i6, sizeof i6);
        else
            for (int k = 0; k < 6; ++k) ((uint16_t *)dst)[(size_t)(q - first) * 6 + (size_t)k] = (uint16_t)i6[k];
    }
}

/* Indices of the quads in `order` (ES 2 and ES 1.1 draw indexed). */
static void write_order_indices(void *dst, const uint32_t *order, int count, bool index32) {
    for (int i = 0; i < count; ++i) {
        uint32_t v = order[i] * 4u;
        uint32_t i6[6] = {v, v + 1, v + 2, v + 2, v + 1, v + 3};
        if (index32) memcpy((uint32_t *)dst + (size_t)i * 6, i6, sizeof i6);
        else
            for (int k = 0; k < 6; ++k) ((uint16_t *)dst)[(size_t)i * 6 + (size_t)k] = (uint16_t)i6[k];
    }
}

static bool ensure_staging(dg_billboard_batch *b, size_t bytes) {
    if (b->staging_size >= bytes) return true;
    void *p = dgi_realloc(b->staging, b->staging_size, bytes);
    if (!p) return false;
    b->staging = p;
    b->staging_size = bytes;
    return true;
}

dg_result dg_billboard_batch_create(dg_context *ctx, const dg_billboard_batch_desc *desc, dg_billboard_batch **out) {
    static const char *fn = "dg_billboard_batch_create";
    DGI_CHECK_ARG(out, fn, "out is NULL");
    *out = NULL;
    DGI_CHECK_CTX(ctx, fn);
    DGI_CHECK_ARG(desc, fn, "desc is NULL");
    DGI_CHECK_ARG(desc->capacity >= 1 && desc->capacity <= DG_BILLBOARD_MAX_COUNT, fn,
                  "capacity must be 1..DG_BILLBOARD_MAX_COUNT (1048576)");
    dg_billboard_style style;
    dg_result r = resolve_style(&desc->style, &style, fn);
    if (r != DG_OK) return r;
    int path = dgi_is_fixed(ctx) ? BB_FIXED : (dgi_es3(ctx) && ctx->caps.instancing) ? BB_INSTANCED : BB_EXPANDED;
#if !defined(DMGL_HAVE_FIXED)
    if (path == BB_FIXED) return dgi_fail(DG_ERR_UNSUPPORTED, "%s: DMGL was built without the ES 1.1 backend", fn);
#endif
    bool index32 = desc->capacity > BB_USHORT_QUADS;
    if (path != BB_INSTANCED && index32 && !ctx->caps.uint_index)
        return dgi_fail(DG_ERR_UNSUPPORTED,
                        "%s: batches above 16384 billboards need 32-bit indices (OES_element_index_uint) on this context",
                        fn);
    dg_billboard_batch *b = dgi_calloc(1, sizeof *b);
    if (!b) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory", fn);
    b->ctx = ctx;
    b->style = style;
    b->capacity = desc->capacity;
    b->path = path;
    b->index32 = index32;
    b->recs = dgi_calloc((size_t)b->capacity, sizeof(bb_rec));
    if (!b->recs) {
        dgi_free(b);
        return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory for %d billboards", fn, desc->capacity);
    }
    dgi_ensure_current(ctx);
    while (glGetError() != GL_NO_ERROR) {
    }
    size_t cap = (size_t)b->capacity;
    size_t vbytes = path == BB_INSTANCED ? cap * sizeof(bb_rec)
                    : path == BB_EXPANDED ? cap * 4 * sizeof(bb_vert_expanded)
                                          : cap * 4 * sizeof(bb_vert_fixed);
    glGenBuffers(1, &b->vbo);
    glBindBuffer(GL_ARRAY_BUFFER, b->vbo);
    glBufferData(GL_ARRAY_BUFFER, (GLsizeiptr)vbytes, NULL, GL_DYNAMIC_DRAW);
    if (path == BB_INSTANCED) {
        static const uint8_t corners[16] = {0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 1, 1, 0, 0};
        glGenBuffers(1, &b->corner_vbo);
        glBindBuffer(GL_ARRAY_BUFFER, b->corner_vbo);
        glBufferData(GL_ARRAY_BUFFER, sizeof corners, corners, GL_STATIC_DRAW);
    } else {
        size_t ibytes = cap * 6 * (index32 ? 4 : 2);
        if (!ensure_staging(b, ibytes)) {
            glBindBuffer(GL_ARRAY_BUFFER, 0);
            dg_billboard_batch_destroy(b);
            return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory", fn);
        }
        write_natural_indices(b->staging, 0, b->capacity, index32);
        glGenBuffers(1, &b->ibo);
        glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, b->ibo);
        glBufferData(GL_ELEMENT_ARRAY_BUFFER, (GLsizeiptr)ibytes, b->staging, GL_DYNAMIC_DRAW);
        glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);
    }
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    if (path != BB_FIXED) {
        GLfloat range[2] = {1, 1};
        GLint dims[2] = {0, 0};
        glGetFloatv(GL_ALIASED_POINT_SIZE_RANGE, range);
        glGetIntegerv(GL_MAX_VIEWPORT_DIMS, dims);
        b->max_point_size = range[1] > 4096 ? 4096 : range[1];
        b->max_viewport[0] = dims[0];
        b->max_viewport[1] = dims[1];
    }
    r = dgi_gl_check_always(ctx, fn);
    if (r != DG_OK) {
        dg_billboard_batch_destroy(b);
        return r;
    }
    dgi_context_attach(ctx, b); /* detached by its destroy (lifetimes: context_internal.h) */
    *out = b;
    return DG_OK;
}

static dg_result check_data(const dg_billboard_batch *b, int count, const dg_billboard_data *d, const char *fn) {
    DGI_CHECK_ARG(d, fn, "data is NULL");
    DGI_CHECK_ARG(d->positions, fn, "data.positions is NULL");
    bool uniform_size = !d->sizes;
    if (uniform_size)
        DGI_CHECK_ARG(dgi_finite(d->size.x) && dgi_finite(d->size.y) && d->size.x > 0 && d->size.y > 0, fn,
                      "data.sizes is NULL and data.size is not finite and > 0");
    dg_vec4 u = d->uv_rect;
    if (!d->uv_rects && !(dgi_finite(u.x) && dgi_finite(u.y) && dgi_finite(u.z) && dgi_finite(u.w)))
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: data.uv_rect has NaN or Inf", fn);
    for (int i = 0; i < count; ++i) {
        if (!dgi_finite3(d->positions[i]))
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: position %d has NaN or Inf", fn, i);
        if (!uniform_size) {
            dg_vec2 s = d->sizes[i];
            if (!(dgi_finite(s.x) && dgi_finite(s.y) && s.x > 0 && s.y > 0))
                return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: size %d must be finite and > 0", fn, i);
        }
        if (d->rotations && !dgi_finite(d->rotations[i]))
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: rotation %d has NaN or Inf", fn, i);
        if (d->colors) {
            dg_vec4 c = d->colors[i];
            if (!(dgi_finite(c.x) && dgi_finite(c.y) && dgi_finite(c.z) && dgi_finite(c.w)))
                return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: colour %d has NaN or Inf", fn, i);
        }
        if (d->uv_rects) {
            dg_vec4 u = d->uv_rects[i];
            if (!(dgi_finite(u.x) && dgi_finite(u.y) && dgi_finite(u.z) && dgi_finite(u.w)))
                return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: uv rectangle %d has NaN or Inf", fn, i);
        }
    }
    (void)b;
    return DG_OK;
}

static void store_data(dg_billboard_batch *b, int first, int count, const dg_billboard_data *d) {
    bool axial = b->style.mode == DG_BILLBOARD_AXIAL;
    dg_vec4 uv = d->uv_rect;
    if (uv.x == 0 && uv.y == 0 && uv.z == 0 && uv.w == 0) uv = dg_v4(0, 0, 1, 1);
    for (int i = 0; i < count; ++i) {
        bb_rec *r = &b->recs[first + i];
        dg_vec3 p = d->positions[i];
        dg_vec2 s = d->sizes ? d->sizes[i] : d->size;
        float rot = (d->rotations && !axial) ? d->rotations[i] : 0.0f;
        r->pos[0] = p.x;
        r->pos[1] = p.y;
        r->pos[2] = p.z;
        r->shape[0] = s.x;
        r->shape[1] = s.y;
        r->shape[2] = rot != 0.0f ? cosf(rot) : 1.0f;
        r->shape[3] = rot != 0.0f ? sinf(rot) : 0.0f;
        if (d->uv_rects) {
            dg_vec4 u = d->uv_rects[i];
            r->uv[0] = u.x;
            r->uv[1] = u.y;
            r->uv[2] = u.z;
            r->uv[3] = u.w;
        } else {
            r->uv[0] = uv.x;
            r->uv[1] = uv.y;
            r->uv[2] = uv.z;
            r->uv[3] = uv.w;
        }
        if (d->colors) {
            dg_vec4 c = d->colors[i];
            r->color[0] = unorm8(c.x);
            r->color[1] = unorm8(c.y);
            r->color[2] = unorm8(c.z);
            r->color[3] = unorm8(c.w);
        } else {
            memset(r->color, 255, 4);
        }
    }
    if (b->dirty_hi <= b->dirty_lo) {
        b->dirty_lo = first;
        b->dirty_hi = first + count;
    } else {
        if (first < b->dirty_lo) b->dirty_lo = first;
        if (first + count > b->dirty_hi) b->dirty_hi = first + count;
    }
    b->version++;
}

dg_result dg_billboard_batch_set(dg_billboard_batch *b, int count, const dg_billboard_data *data) {
    static const char *fn = "dg_billboard_batch_set";
    DGI_CHECK_ARG(b, fn, "batch is NULL");
    DGI_CHECK_ALIVE(b->ctx, fn);
    if (count < 1 || count > b->capacity)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: count %d outside 1..capacity (%d)", fn, count, b->capacity);
    dg_result r = check_data(b, count, data, fn);
    if (r != DG_OK) return r;
    store_data(b, 0, count, data);
    b->count = count;
    return DG_OK;
}

dg_result dg_billboard_batch_update(dg_billboard_batch *b, int first, int count, const dg_billboard_data *data) {
    static const char *fn = "dg_billboard_batch_update";
    DGI_CHECK_ARG(b, fn, "batch is NULL");
    DGI_CHECK_ALIVE(b->ctx, fn);
    if (first < 0 || count < 1 || count > b->capacity || first > b->capacity - count)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: range %d..%d+%d outside the capacity (%d)", fn, first, first, count,
                        b->capacity);
    if (first > b->count)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: first (%d) leaves a gap after the last billboard (%d)", fn, first,
                        b->count);
    dg_result r = check_data(b, count, data, fn);
    if (r != DG_OK) return r;
    store_data(b, first, count, data);
    if (first + count > b->count) b->count = first + count;
    return DG_OK;
}

void dg_billboard_batch_clear(dg_billboard_batch *b) {
    if (!b) return;
    b->count = 0;
    b->dirty_lo = b->dirty_hi = 0;
    b->version++;
}

int dg_billboard_batch_count(const dg_billboard_batch *b) { return b ? b->count : 0; }

dg_result dg_billboard_batch_stats(const dg_billboard_batch *b, dg_billboard_stats *out) {
    DGI_CHECK_ARG(b, "dg_billboard_batch_stats", "batch is NULL");
    DGI_CHECK_ARG(out, "dg_billboard_batch_stats", "out is NULL");
    *out = b->stats;
    return DG_OK;
}

dg_result dg_billboard_batch_order(const dg_billboard_batch *b, uint32_t *out, int count) {
    static const char *fn = "dg_billboard_batch_order";
    DGI_CHECK_ARG(b, fn, "batch is NULL");
    DGI_CHECK_ARG(out, fn, "out is NULL");
    if (count < 0 || count > b->last_drawn)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: count %d outside 0..billboards drawn last (%d)", fn, count,
                        b->last_drawn);
    for (int i = 0; i < count; ++i) out[i] = b->last_sorted ? b->order[i] : (uint32_t)i;
    return DG_OK;
}

/* ---- sorting ------------------------------------------------------------------ */

/* Float to an unsigned key with the same order. */
static inline uint32_t float_key(float f) {
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    return (u & 0x80000000u) ? ~u : (u | 0x80000000u);
}

/* Stable LSD radix sort of idx by keys, three 11-bit digits; passes whose
 * digit is the same for every key are skipped. Result in keys/idx. */
static void radix_sort(uint32_t *keys, uint32_t *idx, uint32_t *ktmp, uint32_t *itmp, int n) {
    static const int shift[3] = {0, 11, 22};
    uint32_t hist[3][2048];
    memset(hist, 0, sizeof hist);
    for (int i = 0; i < n; ++i) {
        uint32_t k = keys[i];
        hist[0][k & 2047u]++;
        hist[1][(k >> 11) & 2047u]++;
        hist[2][k >> 22]++;
    }
    uint32_t *sk = keys, *si = idx, *dk = ktmp, *di = itmp;
    for (int p = 0; p < 3; ++p) {
        uint32_t *h = hist[p];
        if (h[(sk[0] >> shift[p]) & 2047u] == (uint32_t)n) continue;
        uint32_t sum = 0;
        for (int d = 0; d < 2048; ++d) {
            uint32_t c = h[d];
            h[d] = sum;
            sum += c;
        }
        for (int i = 0; i < n; ++i) {
            uint32_t k = sk[i];
            uint32_t at = h[(k >> shift[p]) & 2047u]++;
            dk[at] = k;
            di[at] = si[i];
        }
        uint32_t *t = sk; sk = dk; dk = t;
        t = si; si = di; di = t;
    }
    if (sk != keys) {
        memcpy(keys, sk, (size_t)n * sizeof *keys);
        memcpy(idx, si, (size_t)n * sizeof *idx);
    }
}

/* Sort back to front (ascending z_eye: farthest first) if the camera's depth
 * row or the data changed since the last sort. */
static dg_result ensure_sorted(dg_billboard_batch *b, const bb_camera *cam) {
    const dg_mat4 *v = &cam->view;
    float row[4] = {v->m[2], v->m[6], v->m[10], v->m[14]};
    int n = b->count;
    if (b->order_valid && b->order_version == b->version && b->order_count == n && !memcmp(row, b->order_row, sizeof row))
        return DG_OK;
    if (!b->order) {
        size_t cap = (size_t)b->capacity;
        b->order = dgi_calloc(cap, sizeof(uint32_t));
        b->order_new = dgi_calloc(cap, sizeof(uint32_t));
        b->keys = dgi_calloc(cap, sizeof(uint32_t));
        b->keys_tmp = dgi_calloc(cap, sizeof(uint32_t));
        b->idx_tmp = dgi_calloc(cap, sizeof(uint32_t));
        if (!b->order || !b->order_new || !b->keys || !b->keys_tmp || !b->idx_tmp) {
            dgi_free(b->order); dgi_free(b->order_new); dgi_free(b->keys); dgi_free(b->keys_tmp); dgi_free(b->idx_tmp);
            b->order = b->order_new = b->keys = b->keys_tmp = b->idx_tmp = NULL;
            return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_billboard_batch_draw: out of memory for sorting");
        }
    }
    const bb_rec *r = b->recs;
    for (int i = 0; i < n; ++i) {
        float z = row[0] * r[i].pos[0] + row[1] * r[i].pos[1] + row[2] * r[i].pos[2] + row[3];
        b->keys[i] = float_key(z);
        b->order_new[i] = (uint32_t)i;
    }
    radix_sort(b->keys, b->order_new, b->keys_tmp, b->idx_tmp, n);
    bool same = b->order_valid && b->order_count == n && !memcmp(b->order, b->order_new, (size_t)n * sizeof(uint32_t));
    uint32_t *t = b->order;
    b->order = b->order_new;
    b->order_new = t;
    if (!same) b->order_id++;
    b->order_valid = true;
    b->order_version = b->version;
    b->order_count = n;
    memcpy(b->order_row, row, sizeof row);
    return DG_OK;
}

/* ---- shader pipelines ---------------------------------------------------------- */

/* Quads (DG_BB_POINTS unset): the corner attribute a_uv picks the corner.
 * Points (screen-aligned batches): one vertex per billboard; the point is
 * the bounding square of the rotated rectangle and the fragment shader
 * maps gl_PointCoord back into the rectangle, discarding what lies outside,
 * so the covered pixels and texture coordinates are those of the quad. */


/* Program slot: fog variant + 1 (0: no fog) in bits 0..2, texture bit 3,
 * alpha test bit 4, premultiplied fog bit 5, points in bits 6..7 (0 quads,
 * 1 points, 2 points that are all square and unrotated), bit 8 points that
 * all share one texture rectangle. */
static dg_result get_program(dg_billboard_batch *b, int fog_variant, bool texture, bool alpha_test, int points,
                             bool one_rect, bool premultiplied, dgi_program **out) {
    if (fog_variant < -1 || fog_variant > 6) return dgi_fail(DG_ERR_STATE, "dg_billboard_batch_draw: unknown fog variant");
    bool premul_fog = premultiplied && fog_variant >= 0;
    one_rect = one_rect && points;
    int slot = (fog_variant + 1) | (texture ? 8 : 0) | (alpha_test ? 16 : 0) | (premul_fog ? 32 : 0) | (points << 6) |
               (one_rect ? 256 : 0);
    for (int i = 0; i < b->program_count; ++i)
        if (b->programs[i].slot == slot) {
            *out = &b->programs[i].prog;
            return DG_OK;
        }
    {
        char defines[512];
        snprintf(defines, sizeof defines, "#define DG_BB_MODE %d\n%s%s%s%s%s%s", (int)b->style.mode,
                 b->style.size_in_pixels ? "#define DG_BB_PIXELS 1\n" : "", texture ? "#define DG_BB_TEXTURE 1\n" : "",
                 alpha_test ? "#define DG_BB_ALPHA_TEST 1\n" : "",
                 points == 2 ? "#define DG_BB_POINTS 1\n#define DG_BB_SQUARE 1\n" : points ? "#define DG_BB_POINTS 1\n" : "",
                 premul_fog ? "#define DG_BB_PREMULTIPLIED 1\n" : "", one_rect ? "#define DG_BB_ONE_RECT 1\n" : "");
        if (fog_variant >= 0) {
            size_t len = strlen(defines);
            /* the fog snippet reads v_eye_pos: points give it per fragment */
            snprintf(defines + len, sizeof defines - len, "#define DG_FEATURE_FOG 1\n#define DG_FOG_VARIANT %d\n",
                     fog_variant);
        }
        /* the fog pieces read v_eye_pos, which points give per fragment as bb_eye_pos */
        const bool fogged = fog_variant >= 0;
        const char *const fs_fog[] = {dgi_shader_billboard_fs_head_glsl, dgi_shader_fog_fs_decl_glsl, dgi_shader_billboard_fs_main_glsl,
                                      dgi_shader_billboard_eye_alias_glsl, dgi_shader_fog_fs_final_glsl,
                                      dgi_shader_billboard_eye_unalias_glsl, dgi_shader_billboard_fs_tail_glsl, NULL};
        const char *const fs_plain[] = {dgi_shader_billboard_fs_head_glsl, dgi_shader_billboard_fs_main_glsl,
                                        dgi_shader_billboard_fs_tail_glsl, NULL};
        dgi_program prog;
        dg_result r = dgi_program_build_parts(b->ctx, "billboard shader", DGI_GLSL(dgi_shader_billboard_vert),
                                              fogged ? fs_fog : fs_plain, defines, &prog);
        if (r != DG_OK) return r;
        if (b->program_count == BB_PROGRAMS) { /* evict the oldest */
            dgi_program_destroy(&b->programs[0].prog);
            memmove(&b->programs[0], &b->programs[1], sizeof b->programs[0] * (BB_PROGRAMS - 1));
            b->program_count--;
        }
        b->programs[b->program_count].slot = slot;
        b->programs[b->program_count].prog = prog;
        *out = &b->programs[b->program_count++].prog;
    }
    return DG_OK;
}

static void bind_rec_attributes(const void *base, GLsizei stride, bool instanced) {
    const char *o = (const char *)base;
    glEnableVertexAttribArray(DGI_ATTR_POSITION);
    glEnableVertexAttribArray(DGI_ATTR_EXTRA0);
    glEnableVertexAttribArray(DGI_ATTR_EXTRA1);
    glEnableVertexAttribArray(DGI_ATTR_COLOR);
    glVertexAttribPointer(DGI_ATTR_POSITION, 3, GL_FLOAT, GL_FALSE, stride, o + offsetof(bb_rec, pos));
    glVertexAttribPointer(DGI_ATTR_EXTRA0, 4, GL_FLOAT, GL_FALSE, stride, o + offsetof(bb_rec, shape));
    glVertexAttribPointer(DGI_ATTR_EXTRA1, 4, GL_FLOAT, GL_FALSE, stride, o + offsetof(bb_rec, uv));
    glVertexAttribPointer(DGI_ATTR_COLOR, 4, GL_UNSIGNED_BYTE, GL_TRUE, stride, o + offsetof(bb_rec, color));
    if (instanced) {
        glVertexAttribDivisor(DGI_ATTR_POSITION, 1);
        glVertexAttribDivisor(DGI_ATTR_EXTRA0, 1);
        glVertexAttribDivisor(DGI_ATTR_EXTRA1, 1);
        glVertexAttribDivisor(DGI_ATTR_COLOR, 1);
    }
}

static void unbind_attributes(bool instanced) {
    if (instanced) {
        glVertexAttribDivisor(DGI_ATTR_POSITION, 0);
        glVertexAttribDivisor(DGI_ATTR_EXTRA0, 0);
        glVertexAttribDivisor(DGI_ATTR_EXTRA1, 0);
        glVertexAttribDivisor(DGI_ATTR_COLOR, 0);
    }
    glDisableVertexAttribArray(DGI_ATTR_POSITION);
    glDisableVertexAttribArray(DGI_ATTR_EXTRA0);
    glDisableVertexAttribArray(DGI_ATTR_EXTRA1);
    glDisableVertexAttribArray(DGI_ATTR_COLOR);
    glDisableVertexAttribArray(DGI_ATTR_UV);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);
}

/* Buffers keep their full capacity; a write covering all of it replaces
 * the storage (no wait for draws still reading the old contents). */
static void upload(GLenum target, size_t offset, size_t bytes, size_t capacity_bytes, const void *data) {
    if (offset == 0 && bytes >= capacity_bytes) glBufferData(target, (GLsizeiptr)bytes, data, GL_DYNAMIC_DRAW);
    else glBufferSubData(target, (GLintptr)offset, (GLsizeiptr)bytes, data);
}

static void expand_recs(const bb_rec *recs, int first, int count, bb_vert_expanded *dst) {
    static const uint8_t corner[4][2] = {{0, 0}, {1, 0}, {0, 1}, {1, 1}};
    for (int i = 0; i < count; ++i) {
        const bb_rec *r = &recs[first + i];
        for (int k = 0; k < 4; ++k) {
            dst->rec = *r;
            dst->corner[0] = corner[k][0];
            dst->corner[1] = corner[k][1];
            dst->corner[2] = dst->corner[3] = 0;
            ++dst;
        }
    }
}

/* Can this draw use point sprites? Screen-aligned only, with a projection
 * without skew (the point path converts sizes with P00 and P11) and square
 * pixels, a viewport the guard band fits around, and every visible
 * billboard's bounding square within the largest point size. The size scan
 * is redone only when the camera or the data changed. */
static int points_fit(dg_billboard_batch *b, const bb_camera *cam) {
    if (b->style.mode != DG_BILLBOARD_SCREEN || b->max_point_size < 2.0f) return 0;
    const float *P = cam->proj.m;
    if (P[1] != 0 || P[2] != 0 || P[4] != 0 || P[6] != 0 || P[3] != 0 || P[7] != 0) return 0;
    float ex = P[0] / cam->px_to_ndc[0], ey = P[5] / cam->px_to_ndc[1]; /* pixels per eye unit at w = 1 */
    if (!(ex > 0) || !(ey > 0) || fabsf(ex - ey) > 1e-4f * ex) return 0;
    int margin = (int)ceilf(b->max_point_size * 0.5f) + 1;
    const dg_context *ctx = b->ctx;
    if (ctx->viewport[2] + 2 * margin > b->max_viewport[0] || ctx->viewport[3] + 2 * margin > b->max_viewport[1])
        return 0;
    dg_mat4 pv = dg_mat4_mul(cam->proj, cam->view);
    float key[9] = {pv.m[2], pv.m[6], pv.m[10], pv.m[14], pv.m[3], pv.m[7], pv.m[11], pv.m[15], ex};
    if (b->style.size_in_pixels) memset(key, 0, sizeof key); /* pixel sizes do not depend on the camera */
    if (b->points_valid && b->points_version == b->version && b->points_count == b->count &&
        !memcmp(key, b->points_key, sizeof key))
        return b->points_fit;
    float limit = b->max_point_size, worst = 0;
    bool square = true, one_rect = true;
    const bb_rec *r = b->recs;
    for (int i = 0; i < b->count; ++i) {
        float w = r[i].shape[0], h = r[i].shape[1], c = fabsf(r[i].shape[2]), s = fabsf(r[i].shape[3]);
        square = square && w == h && s == 0.0f;
        one_rect = one_rect && !memcmp(r[i].uv, r[0].uv, sizeof r[0].uv);
        float ext = fmaxf(c * w + s * h, s * w + c * h);
        if (!b->style.size_in_pixels) {
            float z = key[0] * r[i].pos[0] + key[1] * r[i].pos[1] + key[2] * r[i].pos[2] + key[3];
            float cw = key[4] * r[i].pos[0] + key[5] * r[i].pos[1] + key[6] * r[i].pos[2] + key[7];
            if (!(cw > 0) || z < -cw || z > cw) continue; /* clipped away whole, as the quad would be */
            ext *= ex / cw;
        }
        worst = fmaxf(worst, ext);
    }
    memcpy(b->points_key, key, sizeof key);
    b->points_valid = true;
    b->points_version = b->version;
    b->points_count = b->count;
    b->points_fit = worst <= limit ? (square ? 2 : 1) : 0;
    b->points_one_rect = one_rect && b->count > 0;
    if (b->points_one_rect) memcpy(b->points_rect, r[0].uv, sizeof b->points_rect);
    return b->points_fit;
}

/* Bring the GPU copy up to date for the shader pipelines; returns the number
 * of billboards whose vertex/instance data was rewritten. */
static dg_result shader_upload(dg_billboard_batch *b, bool sorted, bool points, int *rewritten) {
    int n = b->count;
    size_t cap = (size_t)b->capacity;
    bool dirty = b->dirty_hi > b->dirty_lo;
    int lo = b->dirty_lo, hi = b->dirty_hi < n ? b->dirty_hi : n;
    *rewritten = 0;
    glBindBuffer(GL_ARRAY_BUFFER, b->vbo);
    if (b->path == BB_INSTANCED) {
        /* Instances (and points) are read in buffer order: sorting reorders the data. */
        size_t whole = (size_t)n * sizeof(bb_rec), cap_bytes = cap * sizeof(bb_rec);
        if (sorted) {
            if (!b->gpu_sorted || b->gpu_order_id != b->order_id || dirty) {
                if (!ensure_staging(b, whole)) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_billboard_batch_draw: out of memory");
                bb_rec *dst = b->staging;
                const uint32_t *order = b->order;
                for (int i = 0; i < n; ++i) dst[i] = b->recs[order[i]];
                upload(GL_ARRAY_BUFFER, 0, whole, cap_bytes, dst);
                *rewritten = n;
                b->gpu_sorted = true;
                b->gpu_order_id = b->order_id;
            }
        } else if (b->gpu_sorted) {
            upload(GL_ARRAY_BUFFER, 0, whole, cap_bytes, b->recs);
            *rewritten = n;
            b->gpu_sorted = false;
        } else if (dirty && hi > lo) {
            upload(GL_ARRAY_BUFFER, (size_t)lo * sizeof(bb_rec), (size_t)(hi - lo) * sizeof(bb_rec), cap_bytes,
                   b->recs + lo);
            *rewritten = hi - lo;
        }
    } else {
        /* Vertices stay in index order; sorting writes an index buffer
         * (six indices per quad, or one per point). */
        if (dirty && hi > lo) {
            size_t per = 4 * sizeof(bb_vert_expanded);
            if (!ensure_staging(b, (size_t)(hi - lo) * per))
                return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_billboard_batch_draw: out of memory");
            expand_recs(b->recs, lo, hi - lo, b->staging);
            upload(GL_ARRAY_BUFFER, (size_t)lo * per, (size_t)(hi - lo) * per, cap * per, b->staging);
            *rewritten = hi - lo;
        }
        GLuint *ibo = points ? &b->point_ibo : &b->sorted_ibo;
        uint64_t *ibo_id = points ? &b->point_ibo_order_id : &b->gpu_order_id;
        bool *ibo_valid = points ? &b->point_ibo_valid : &b->gpu_sorted;
        if (sorted && (!*ibo_valid || *ibo_id != b->order_id)) {
            size_t isz = b->index32 ? 4 : 2, bytes = (size_t)n * (points ? 1 : 6) * isz;
            if (!ensure_staging(b, bytes)) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_billboard_batch_draw: out of memory");
            if (!points) write_order_indices(b->staging, b->order, n, b->index32);
            else if (b->index32) memcpy(b->staging, b->order, bytes);
            else
                for (int i = 0; i < n; ++i) ((uint16_t *)b->staging)[i] = (uint16_t)b->order[i];
            if (!*ibo) glGenBuffers(1, ibo);
            glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, *ibo);
            glBufferData(GL_ELEMENT_ARRAY_BUFFER, (GLsizeiptr)bytes, b->staging, GL_STREAM_DRAW);
            glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);
            *ibo_id = b->order_id;
            *ibo_valid = true;
        }
    }
    b->dirty_lo = b->dirty_hi = 0;
    return DG_OK;
}

static void set_vec2(dgi_program *p, const char *name, float x, float y) {
    GLint l = dgi_uniform(p, name);
    if (l >= 0) glUniform2f(l, x, y);
}

/* Fog colour that makes the blend mode fade correctly: additive batches
 * must add nothing in dense fog, multiplicative ones multiply by white. */
static dg_vec3 fog_color_for(dg_blend blend, dg_vec3 fog) {
    if (blend == DG_BLEND_ADD) return dg_v3(0, 0, 0);
    if (blend == DG_BLEND_MULTIPLY) return dg_v3(1, 1, 1);
    return fog;
}

static void apply_depth_blend(const dg_billboard_draw_desc *d) {
    if (d->no_depth_test) glDisable(GL_DEPTH_TEST);
    else glEnable(GL_DEPTH_TEST);
    glDepthMask(d->no_depth_write ? GL_FALSE : GL_TRUE);
    glDisable(GL_CULL_FACE); /* billboards are seen from both sides */
    dgi_apply_blend(d->blend);
}

static void restore_depth_blend(void) {
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
    glEnable(GL_DEPTH_TEST);
}

static dg_result shader_draw(dg_billboard_batch *b, const dg_billboard_draw_desc *d, const bb_camera *cam, bool fog) {
    dg_context *ctx = b->ctx;
    dgi_draw_state st;
    memset(&st, 0, sizeof st);
    st.render = &ctx->render;
    st.fog = fog;
    const dgi_shader_feature *ff = &dgi_shader_feature_fog;
    int fog_variant = -1;
    if (fog) fog_variant = ff->variant ? (int)ff->variant(ctx, &st) : 0;
    int point_mode = points_fit(b, cam);
    bool points = point_mode != 0;
    dgi_program *prog = NULL;
    bool one_rect = points && b->points_one_rect;
    dg_result r = get_program(b, fog_variant, d->texture != NULL, d->alpha_test > 0, point_mode, one_rect,
                              d->blend == DG_BLEND_PREMULTIPLIED, &prog);
    if (r != DG_OK) return r;
    int rewritten = 0;
    r = shader_upload(b, d->sort, points, &rewritten);
    if (r != DG_OK) {
        glBindBuffer(GL_ARRAY_BUFFER, 0);
        return r;
    }
    b->stats.rewritten = rewritten;
    b->stats.point_sprites = points;

    dgi_program_use(prog);
    dgi_set_mat4(prog, "u_view", &cam->view);
    dgi_set_mat4(prog, "u_proj", &cam->proj);
    set_vec2(prog, "u_pivot", b->style.pivot.x, b->style.pivot.y);
    set_vec2(prog, "u_px_to_ndc", cam->px_to_ndc[0], cam->px_to_ndc[1]);
    const int *vp = ctx->viewport;
    int margin = points ? (int)ceilf(b->max_point_size * 0.5f) + 1 : 0;
    if (points) {
        set_vec2(prog, "u_eye_per_px", cam->px_to_ndc[0] / cam->proj.m[0], cam->px_to_ndc[1] / cam->proj.m[5]);
        set_vec2(prog, "u_guard", (float)vp[2] / (float)(vp[2] + 2 * margin), (float)vp[3] / (float)(vp[3] + 2 * margin));
        if (one_rect) {
            const float *q = b->points_rect;
            dgi_set_vec4(prog, "u_rect", dg_v4(q[0], q[1], q[2], q[3]));
        }
    } else {
        dgi_set_vec3(prog, "u_eye", cam->eye);
        dgi_set_vec3(prog, "u_axis", b->style.axis);
        dgi_set_vec3(prog, "u_cam_right", cam->right_unit);
        dgi_set_vec3(prog, "u_fallback", cam->axial_fallback);
    }
    int unit = 0;
    if (d->texture) dgi_set_texture(prog, "u_texture", d->texture, unit++);
    if (d->alpha_test > 0) dgi_set_float(prog, "u_alpha_ref", d->alpha_test);
    if (fog && ff->bind) {
        ff->bind(ctx, prog, &st, &unit);
        dgi_set_vec3(prog, "u_fog_color", fog_color_for(d->blend, ctx->render.fog.color));
    }
    apply_depth_blend(d);
    int n = b->count;
    GLenum itype = b->index32 ? GL_UNSIGNED_INT : GL_UNSIGNED_SHORT;
    if (points) {
        /* Guard band: a viewport larger by the largest point radius on each
         * side (clip xy scaled to match) keeps points whose centre lies just
         * off screen, which GL would drop whole; the scissor keeps the
         * framebuffer's bounds. */
        glViewport(vp[0] - margin, vp[1] - margin, vp[2] + 2 * margin, vp[3] + 2 * margin);
        glEnable(GL_SCISSOR_TEST);
        glScissor(vp[0], vp[1], vp[2], vp[3]);
        glBindBuffer(GL_ARRAY_BUFFER, b->vbo);
        if (b->path == BB_INSTANCED) {
            bind_rec_attributes(NULL, (GLsizei)sizeof(bb_rec), false);
            dgi_draw_arrays(ctx, GL_POINTS, 0, n);
        } else {
            /* the first of each billboard's four vertices */
            bind_rec_attributes((const void *)offsetof(bb_vert_expanded, rec), (GLsizei)(4 * sizeof(bb_vert_expanded)),
                                false);
            if (d->sort) {
                glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, b->point_ibo);
                dgi_draw_elements(ctx, GL_POINTS, n, itype, 0);
            } else {
                dgi_draw_arrays(ctx, GL_POINTS, 0, n);
            }
        }
        glDisable(GL_SCISSOR_TEST);
        glViewport(vp[0], vp[1], vp[2], vp[3]);
        b->stats.draw_calls = dgi_draw_calls(ctx, GL_POINTS, n);
    } else if (b->path == BB_INSTANCED) {
        glBindBuffer(GL_ARRAY_BUFFER, b->corner_vbo);
        glEnableVertexAttribArray(DGI_ATTR_UV);
        glVertexAttribPointer(DGI_ATTR_UV, 2, GL_UNSIGNED_BYTE, GL_FALSE, 4, NULL);
        /* split like dgi_draw_arrays (two triangles per instance): ES 3.0
         * has no base instance, so each part points the attributes further */
        int chunk = dgi_draw_part_items(ctx, n, 2);
        glBindBuffer(GL_ARRAY_BUFFER, b->vbo);
        int calls = 0;
        for (int first = 0; first < n; first += chunk, ++calls) {
            if (first) glFlush();
            bind_rec_attributes((const void *)((size_t)first * sizeof(bb_rec)), (GLsizei)sizeof(bb_rec), true);
            glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, n - first < chunk ? n - first : chunk);
        }
        b->stats.draw_calls = calls;
    } else {
        glBindBuffer(GL_ARRAY_BUFFER, b->vbo);
        bind_rec_attributes((const void *)offsetof(bb_vert_expanded, rec), (GLsizei)sizeof(bb_vert_expanded), false);
        glEnableVertexAttribArray(DGI_ATTR_UV);
        glVertexAttribPointer(DGI_ATTR_UV, 2, GL_UNSIGNED_BYTE, GL_FALSE, (GLsizei)sizeof(bb_vert_expanded),
                              (const void *)offsetof(bb_vert_expanded, corner));
        glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, d->sort ? b->sorted_ibo : b->ibo);
        dgi_draw_elements(ctx, GL_TRIANGLES, n * 6, itype, 0);
        b->stats.draw_calls = dgi_draw_calls(ctx, GL_TRIANGLES, n * 6);
    }
    unbind_attributes(b->path == BB_INSTANCED && !points);
    for (int u = unit - 1; u >= 0; --u) {
        glActiveTexture(GL_TEXTURE0 + (GLenum)u);
        glBindTexture(GL_TEXTURE_2D, 0);
    }
    glActiveTexture(GL_TEXTURE0);
    restore_depth_blend();
    glUseProgram(0);
    return DG_OK;
}

/* ---- fixed pipeline ---------------------------------------------------------------- */
#if defined(DMGL_HAVE_FIXED)

/* The part of the camera the ES 1.1 corners depend on. */
static void fixed_camera_key(const dg_billboard_batch *b, const bb_camera *c, float key[24]) {
    memset(key, 0, 24 * sizeof(float));
    if (b->style.mode == DG_BILLBOARD_SCREEN) {
        /* world-size screen billboards do not move with the camera's position */
        const float k[6] = {c->right.x, c->right.y, c->right.z, c->up.x, c->up.y, c->up.z};
        memcpy(key, k, sizeof k);
        if (b->style.size_in_pixels) {
            memcpy(key + 6, c->w_row, sizeof c->w_row);
            key[10] = c->kx;
            key[11] = c->ky;
        }
    } else {
        const float k[9] = {c->eye.x, c->eye.y, c->eye.z, c->right_unit.x, c->right_unit.y, c->right_unit.z,
                            c->axial_fallback.x, c->axial_fallback.y, c->axial_fallback.z};
        memcpy(key, k, sizeof k);
    }
}

/* Corners of billboards first..first+count-1 of the draw order (order NULL:
 * index order) into dst, four vertices each: (0,0), (1,0), (0,1), (1,1). */
static void fixed_write(const dg_billboard_batch *b, const bb_camera *c, const uint32_t *order, int first, int count,
                        bb_vert_fixed *dst) {
    const dg_billboard_style *s = &b->style;
    const float ox = 0.5f + s->pivot.x, oy = 0.5f + s->pivot.y;
    const bool constant_basis = s->mode == DG_BILLBOARD_SCREEN && !s->size_in_pixels;
    dg_vec3 R = c->right, U = c->up;
    for (int i = first; i < first + count; ++i) {
        const bb_rec *r = &b->recs[order ? order[i] : (uint32_t)i];
        dg_vec3 p = dg_v3(r->pos[0], r->pos[1], r->pos[2]);
        if (!constant_basis) bb_basis(c, s, p, &R, &U, NULL);
        const float w = r->shape[0], h = r->shape[1], cs = r->shape[2], sn = r->shape[3];
        /* rotated, scaled axes: corner = base + A * cx + B * cy */
        const float ax = (cs * R.x + sn * U.x) * w, ay = (cs * R.y + sn * U.y) * w, az = (cs * R.z + sn * U.z) * w;
        const float bx = (cs * U.x - sn * R.x) * h, by = (cs * U.y - sn * R.y) * h, bz = (cs * U.z - sn * R.z) * h;
        const float x0 = p.x - ax * ox - bx * oy, y0 = p.y - ay * ox - by * oy, z0 = p.z - az * ox - bz * oy;
        const float u0 = r->uv[0], v0 = r->uv[1], u1 = r->uv[2], v1 = r->uv[3];
        bb_vert_fixed *q = dst + (size_t)(i - first) * 4;
        q[0].pos[0] = x0;           q[0].pos[1] = y0;           q[0].pos[2] = z0;
        q[1].pos[0] = x0 + ax;      q[1].pos[1] = y0 + ay;      q[1].pos[2] = z0 + az;
        q[2].pos[0] = x0 + bx;      q[2].pos[1] = y0 + by;      q[2].pos[2] = z0 + bz;
        q[3].pos[0] = x0 + ax + bx; q[3].pos[1] = y0 + ay + by; q[3].pos[2] = z0 + az + bz;
        q[0].uv[0] = u0; q[0].uv[1] = v0;
        q[1].uv[0] = u1; q[1].uv[1] = v0;
        q[2].uv[0] = u0; q[2].uv[1] = v1;
        q[3].uv[0] = u1; q[3].uv[1] = v1;
        memcpy(q[0].color, r->color, 4);
        memcpy(q[1].color, r->color, 4);
        memcpy(q[2].color, r->color, 4);
        memcpy(q[3].color, r->color, 4);
    }
}

static dg_result fixed_upload(dg_billboard_batch *b, const bb_camera *cam, bool sorted, int *rewritten) {
    int n = b->count;
    float key[24];
    fixed_camera_key(b, cam, key);
    bool camera_same = b->gpu_camera_valid && !memcmp(key, b->gpu_camera, sizeof key);
    bool order_same = sorted ? (b->gpu_sorted && b->gpu_order_id == b->order_id) : !b->gpu_sorted;
    bool dirty = b->dirty_hi > b->dirty_lo;
    int lo = b->dirty_lo, hi = b->dirty_hi < n ? b->dirty_hi : n;
    size_t cap_bytes = (size_t)b->capacity * 4 * sizeof(bb_vert_fixed);
    *rewritten = 0;
    glBindBuffer(GL_ARRAY_BUFFER, b->vbo);
    if (!camera_same || !order_same || (sorted && dirty)) {
        size_t bytes = (size_t)n * 4 * sizeof(bb_vert_fixed);
        if (!ensure_staging(b, bytes)) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_billboard_batch_draw: out of memory");
        fixed_write(b, cam, sorted ? b->order : NULL, 0, n, b->staging);
        upload(GL_ARRAY_BUFFER, 0, bytes, cap_bytes, b->staging);
        *rewritten = n;
    } else if (dirty && hi > lo) {
        size_t per = 4 * sizeof(bb_vert_fixed);
        if (!ensure_staging(b, (size_t)(hi - lo) * per))
            return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_billboard_batch_draw: out of memory");
        fixed_write(b, cam, NULL, lo, hi - lo, b->staging);
        upload(GL_ARRAY_BUFFER, (size_t)lo * per, (size_t)(hi - lo) * per, cap_bytes, b->staging);
        *rewritten = hi - lo;
    }
    memcpy(b->gpu_camera, key, sizeof key);
    b->gpu_camera_valid = true;
    b->gpu_sorted = sorted;
    b->gpu_order_id = b->order_id;
    b->dirty_lo = b->dirty_hi = 0;
    return DG_OK;
}

static dg_result fixed_draw(dg_billboard_batch *b, const dg_billboard_draw_desc *d, const bb_camera *cam, bool fog) {
    dg_context *ctx = b->ctx;
    int rewritten = 0;
    dg_result r = fixed_upload(b, cam, d->sort, &rewritten);
    if (r != DG_OK) {
        glBindBuffer(GL_ARRAY_BUFFER, 0);
        return r;
    }
    b->stats.rewritten = rewritten;
    glMatrixMode(GL_PROJECTION);
    glLoadMatrixf(cam->proj.m);
    glMatrixMode(GL_MODELVIEW);
    glLoadMatrixf(cam->view.m);
    glDisable(GL_LIGHTING);
    glBindBuffer(GL_ARRAY_BUFFER, b->vbo);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, b->ibo);
    const GLsizei stride = (GLsizei)sizeof(bb_vert_fixed);
    glEnableClientState(GL_VERTEX_ARRAY);
    glVertexPointer(3, GL_FLOAT, stride, (const void *)offsetof(bb_vert_fixed, pos));
    glEnableClientState(GL_COLOR_ARRAY);
    glColorPointer(4, GL_UNSIGNED_BYTE, stride, (const void *)offsetof(bb_vert_fixed, color));
    glDisableClientState(GL_NORMAL_ARRAY);
    glActiveTexture(GL_TEXTURE0);
    glClientActiveTexture(GL_TEXTURE0);
    if (d->texture) {
        glEnable(GL_TEXTURE_2D);
        glBindTexture(GL_TEXTURE_2D, d->texture->name);
        glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
        glEnableClientState(GL_TEXTURE_COORD_ARRAY);
        glTexCoordPointer(2, GL_FLOAT, stride, (const void *)offsetof(bb_vert_fixed, uv));
    } else {
        glDisable(GL_TEXTURE_2D);
        glDisableClientState(GL_TEXTURE_COORD_ARRAY);
    }
    if (d->alpha_test > 0) {
        glEnable(GL_ALPHA_TEST);
        glAlphaFunc(GL_GEQUAL, d->alpha_test);
    }
    dgi_draw_state st;
    memset(&st, 0, sizeof st);
    st.render = &ctx->render;
    st.fog = fog;
    dgi_fixed_pass fd;
    memset(&fd, 0, sizeof fd);
    fd.next_unit = 1;
    const dgi_fixed_feature *ff = &dgi_fixed_feature_fog;
    if (fog && ff->begin) {
        r = ff->begin(ctx, &st, &fd);
        /* glFog cannot scale the fog colour by alpha: premultiplied
         * billboards fog towards black so their clear texels stay clear. */
        dg_vec3 fc = d->blend == DG_BLEND_PREMULTIPLIED ? dg_v3(0, 0, 0) : fog_color_for(d->blend, ctx->render.fog.color);
        const float col[4] = {fc.x, fc.y, fc.z, 1.0f};
        glFogfv(GL_FOG_COLOR, col);
    }
    if (r == DG_OK) {
        apply_depth_blend(d);
        GLenum itype = b->index32 ? GL_UNSIGNED_INT : GL_UNSIGNED_SHORT;
        dgi_draw_elements(ctx, GL_TRIANGLES, b->count * 6, itype, 0);
        b->stats.draw_calls = dgi_draw_calls(ctx, GL_TRIANGLES, b->count * 6);
    }
    if (fog && ff->end) ff->end(ctx, &st, &fd);
    glDisable(GL_ALPHA_TEST);
    glDisableClientState(GL_VERTEX_ARRAY);
    glDisableClientState(GL_COLOR_ARRAY);
    glDisableClientState(GL_TEXTURE_COORD_ARRAY);
    glDisable(GL_TEXTURE_2D);
    glBindTexture(GL_TEXTURE_2D, 0);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);
    glColor4f(1, 1, 1, 1);
    restore_depth_blend();
    return r;
}
#endif

dg_result dg_billboard_batch_draw(dg_billboard_batch *b, const dg_billboard_draw_desc *desc) {
    static const char *fn = "dg_billboard_batch_draw";
    DGI_CHECK_ARG(b, fn, "batch is NULL");
    DGI_CHECK_ALIVE(b->ctx, fn);
    dg_billboard_draw_desc d;
    memset(&d, 0, sizeof d);
    if (desc) d = *desc;
    DGI_CHECK_ARG((unsigned)d.blend <= DG_BLEND_MULTIPLY, fn, "unknown blend mode");
    DGI_CHECK_ARG(dgi_finite(d.alpha_test) && d.alpha_test >= 0 && d.alpha_test <= 1, fn, "alpha_test must be in 0..1");
    dg_context *ctx = b->ctx;
    if (d.texture) {
        DGI_CHECK_ARG(d.texture->ctx == ctx, fn, "the texture belongs to another context");
        DGI_CHECK_ARG(d.texture->type == DG_TEXTURE_2D, fn, "the texture must be 2D");
    }
    bb_camera cam;
    dg_result r = camera_init(ctx, &b->style, &cam, fn);
    if (r != DG_OK) return r;
    dgi_ensure_current(ctx);
    b->stats.draw_calls = 0;
    b->stats.billboards = b->count;
    b->stats.rewritten = 0;
    b->stats.sorted = false;
    b->stats.point_sprites = false;
    b->last_drawn = 0;
    b->last_sorted = false;
    if (b->count == 0) return DG_OK;
    if (d.sort) {
        r = ensure_sorted(b, &cam);
        if (r != DG_OK) return r;
    }
    bool fog = ctx->render.fog_enabled && !d.no_fog;
#if defined(DMGL_HAVE_FIXED)
    if (b->path == BB_FIXED) r = fixed_draw(b, &d, &cam, fog);
    else
#endif
        r = shader_draw(b, &d, &cam, fog);
    if (r != DG_OK) return r;
    b->stats.sorted = d.sort;
    b->stats.total_draw_calls += b->stats.draw_calls;
    b->last_drawn = b->count;
    b->last_sorted = d.sort;
    return dgi_gl_check(ctx, fn);
}
