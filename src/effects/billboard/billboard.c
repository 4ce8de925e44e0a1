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
#include "effects/billboard/billboard_internal.h"
#include "core/backend_ops.h"

#include <stdio.h>
#include <string.h>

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
    c->size_px_to_ndc[0] = c->px_to_ndc[0] * (float)dgi_fb_scale(ctx);
    c->size_px_to_ndc[1] = c->px_to_ndc[1] * (float)dgi_fb_scale(ctx);
    if (style->size_in_pixels) {
        float p00 = c->proj.m[0], p11 = c->proj.m[5];
        if (!(fabsf(p00) > 0) || !(fabsf(p11) > 0))
            return dgi_fail(DG_ERR_STATE, "%s: pixel sizes need a projection with non-zero scale", fn);
        c->kx = c->size_px_to_ndc[0] / p00;
        c->ky = c->size_px_to_ndc[1] / p11;
    }
    return DG_OK;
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
void dgi_billboard_write_order_indices(void *dst, const uint32_t *order, int count, bool index32) {
    for (int i = 0; i < count; ++i) {
        uint32_t v = order[i] * 4u;
        uint32_t i6[6] = {v, v + 1, v + 2, v + 2, v + 1, v + 3};
        if (index32) memcpy((uint32_t *)dst + (size_t)i * 6, i6, sizeof i6);
        else
            for (int k = 0; k < 6; ++k) ((uint16_t *)dst)[(size_t)i * 6 + (size_t)k] = (uint16_t)i6[k];
    }
}

bool dgi_billboard_ensure_staging(dg_billboard_batch *b, size_t bytes) {
    if (b->staging_size >= bytes) return true;
    void *p = dgi_realloc(b->staging, b->staging_size, bytes);
    if (!p) return false;
    b->staging = p;
    b->staging_size = bytes;
    return true;
}

/* The batch's buffers on its context (current), empty: the data is
 * uploaded by the next draw. Used by create and restore. */
static dg_result build_gl(dg_billboard_batch *b, const char *fn) {
    while (glGetError() != GL_NO_ERROR) {
    }
    size_t cap = (size_t)b->capacity;
    size_t vbytes = b->path == BB_INSTANCED ? cap * sizeof(bb_rec)
                    : b->path == BB_EXPANDED ? cap * 4 * sizeof(bb_vert_expanded)
                                          : cap * 4 * sizeof(bb_vert_fixed);
    glGenBuffers(1, &b->vbo);
    glBindBuffer(GL_ARRAY_BUFFER, b->vbo);
    glBufferData(GL_ARRAY_BUFFER, (GLsizeiptr)vbytes, NULL, GL_DYNAMIC_DRAW);
    if (b->path == BB_INSTANCED) {
        static const uint8_t corners[16] = {0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 1, 1, 0, 0};
        glGenBuffers(1, &b->corner_vbo);
        glBindBuffer(GL_ARRAY_BUFFER, b->corner_vbo);
        glBufferData(GL_ARRAY_BUFFER, sizeof corners, corners, GL_STATIC_DRAW);
    } else {
        size_t ibytes = cap * 6 * (b->index32 ? 4 : 2);
        if (!dgi_billboard_ensure_staging(b, ibytes)) {
            glBindBuffer(GL_ARRAY_BUFFER, 0);
            return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory", fn);
        }
        write_natural_indices(b->staging, 0, b->capacity, b->index32);
        glGenBuffers(1, &b->ibo);
        glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, b->ibo);
        glBufferData(GL_ELEMENT_ARRAY_BUFFER, (GLsizeiptr)ibytes, b->staging, GL_DYNAMIC_DRAW);
        glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);
    }
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    if (b->path != BB_FIXED) {
        GLfloat range[2] = {1, 1};
        GLint dims[2] = {0, 0};
        glGetFloatv(GL_ALIASED_POINT_SIZE_RANGE, range);
        glGetIntegerv(GL_MAX_VIEWPORT_DIMS, dims);
        b->max_point_size = range[1] > 4096 ? 4096 : range[1];
        b->max_viewport[0] = dims[0];
        b->max_viewport[1] = dims[1];
    }
    return DG_OK;
}

/* dg_context_restore: buffers made again, every billboard uploaded again by
 * the next draw (the records are on the CPU), programs rebuilt on use. */
static dg_result batch_restore(void *object, dgi_restore_stage stage) {
    dg_billboard_batch *b = object;
    if (stage == DGI_RESTORE_FORGET) {
        destroy_gl(b); /* nothing is current: frees the programs' host side only */
        b->vbo = b->ibo = b->corner_vbo = b->sorted_ibo = b->point_ibo = 0;
        b->program_count = 0;
        return DG_OK;
    }
    if (stage != DGI_RESTORE_OBJECTS) return DG_OK;
    b->dirty_lo = 0;
    b->dirty_hi = b->count;
    b->gpu_sorted = false;
    b->point_ibo_valid = false;
    b->gpu_camera_valid = false;
    b->points_valid = false;
    b->gpu_order_id = ~(uint64_t)0;
    b->version++;
    dg_result r = build_gl(b, "dg_context_restore (billboard batch)");
    return r != DG_OK ? r : dgi_gl_check_always(b->ctx, "dg_context_restore (billboard batch)");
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
    const dgi_billboard_ops *ops = path == BB_FIXED ? DGI_FIXED_OPS(dgi_billboard_fixed_ops) : &dgi_billboard_shader_ops;
    if (!ops) return dgi_fail(DG_ERR_UNSUPPORTED, "%s: DMGL was built without the ES 1.1 backend", fn);
    bool index32 = desc->capacity > BB_USHORT_QUADS;
    if (path != BB_INSTANCED && index32 && !ctx->caps.uint_index)
        return dgi_fail(DG_ERR_UNSUPPORTED,
                        "%s: batches above 16384 billboards need 32-bit indices (OES_element_index_uint) on this context",
                        fn);
    dg_billboard_batch *b = dgi_calloc(1, sizeof *b);
    if (!b) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory", fn);
    b->ctx = ctx;
    b->ops = ops;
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
    r = build_gl(b, fn);
    if (r == DG_OK) r = dgi_gl_check_always(ctx, fn);
    if (r != DG_OK) {
        dg_billboard_batch_destroy(b);
        return r;
    }
    dgi_context_attach(ctx, b); /* detached by its destroy (lifetimes: context_internal.h) */
    dgi_context_on_restore(ctx, b, batch_restore);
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

/* ---- GL helpers both pipelines use ------------------------------------------ */

void dgi_billboard_upload(GLenum target, size_t offset, size_t bytes, size_t capacity_bytes, const void *data) {
    if (offset == 0 && bytes >= capacity_bytes) glBufferData(target, (GLsizeiptr)bytes, data, GL_DYNAMIC_DRAW);
    else glBufferSubData(target, (GLintptr)offset, (GLsizeiptr)bytes, data);
}

dg_vec3 dgi_billboard_fog_color(dg_blend blend, dg_vec3 fog) {
    if (blend == DG_BLEND_ADD) return dg_v3(0, 0, 0);
    if (blend == DG_BLEND_MULTIPLY) return dg_v3(1, 1, 1);
    return fog;
}

void dgi_billboard_apply_depth_blend(const dg_billboard_draw_desc *d) {
    if (d->no_depth_test) glDisable(GL_DEPTH_TEST);
    else glEnable(GL_DEPTH_TEST);
    glDepthMask(d->no_depth_write ? GL_FALSE : GL_TRUE);
    glDisable(GL_CULL_FACE); /* billboards are seen from both sides */
    dgi_apply_blend(d->blend);
}

void dgi_billboard_restore_depth_blend(void) {
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
    glEnable(GL_DEPTH_TEST);
}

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
    r = b->ops->draw(b, &d, &cam, fog);
    if (r != DG_OK) return r;
    b->stats.sorted = d.sort;
    b->stats.total_draw_calls += b->stats.draw_calls;
    b->last_drawn = b->count;
    b->last_sorted = d.sort;
    return dgi_gl_check(ctx, fn);
}
