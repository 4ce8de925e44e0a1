/* Billboards on the shader backend: instanced (ES 3) or expanded (ES 2)
 * quads, or point sprites, built by the vertex shader. */
#include "effects/billboard/billboard_internal.h"
#include "shader/shader_backend.h"
#include "dgi_shaders.h"

#include <stdio.h>
#include <string.h>

/* The fog feature's snippets and uniforms are reused so billboards fog with
 * exactly the formula meshes use. */
extern const dgi_shader_feature dgi_shader_feature_fog;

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
    /* Pixel sizes are the caller's pixels, gl_PointSize the framebuffer's:
     * a supersampled default framebuffer draws such batches as quads. */
    if (b->style.size_in_pixels && cam->size_px_to_ndc[0] != cam->px_to_ndc[0]) return 0;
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
                if (!dgi_billboard_ensure_staging(b, whole)) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_billboard_batch_draw: out of memory");
                bb_rec *dst = b->staging;
                const uint32_t *order = b->order;
                for (int i = 0; i < n; ++i) dst[i] = b->recs[order[i]];
                dgi_billboard_upload(GL_ARRAY_BUFFER, 0, whole, cap_bytes, dst);
                *rewritten = n;
                b->gpu_sorted = true;
                b->gpu_order_id = b->order_id;
            }
        } else if (b->gpu_sorted) {
            dgi_billboard_upload(GL_ARRAY_BUFFER, 0, whole, cap_bytes, b->recs);
            *rewritten = n;
            b->gpu_sorted = false;
        } else if (dirty && hi > lo) {
            dgi_billboard_upload(GL_ARRAY_BUFFER, (size_t)lo * sizeof(bb_rec), (size_t)(hi - lo) * sizeof(bb_rec), cap_bytes,
                   b->recs + lo);
            *rewritten = hi - lo;
        }
    } else {
        /* Vertices stay in index order; sorting writes an index buffer
         * (six indices per quad, or one per point). */
        if (dirty && hi > lo) {
            size_t per = 4 * sizeof(bb_vert_expanded);
            if (!dgi_billboard_ensure_staging(b, (size_t)(hi - lo) * per))
                return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_billboard_batch_draw: out of memory");
            expand_recs(b->recs, lo, hi - lo, b->staging);
            dgi_billboard_upload(GL_ARRAY_BUFFER, (size_t)lo * per, (size_t)(hi - lo) * per, cap * per, b->staging);
            *rewritten = hi - lo;
        }
        GLuint *ibo = points ? &b->point_ibo : &b->sorted_ibo;
        uint64_t *ibo_id = points ? &b->point_ibo_order_id : &b->gpu_order_id;
        bool *ibo_valid = points ? &b->point_ibo_valid : &b->gpu_sorted;
        if (sorted && (!*ibo_valid || *ibo_id != b->order_id)) {
            size_t isz = b->index32 ? 4 : 2, bytes = (size_t)n * (points ? 1 : 6) * isz;
            if (!dgi_billboard_ensure_staging(b, bytes)) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_billboard_batch_draw: out of memory");
            if (!points) dgi_billboard_write_order_indices(b->staging, b->order, n, b->index32);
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

/* Point sprites: one vertex per billboard. */
static void draw_points(dg_billboard_batch *b, const dg_billboard_draw_desc *d, int margin, GLenum itype) {
    dg_context *ctx = b->ctx;
    const int *vp = ctx->viewport;
    int n = b->count;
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
}

/* ES 3 quads: a 4-vertex corner strip per instance. */
static void draw_instanced(dg_billboard_batch *b) {
    dg_context *ctx = b->ctx;
    int n = b->count;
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
}

/* ES 2 quads: four expanded vertices per billboard, indexed. */
static void draw_expanded(dg_billboard_batch *b, const dg_billboard_draw_desc *d, GLenum itype) {
    dg_context *ctx = b->ctx;
    int n = b->count;
    glBindBuffer(GL_ARRAY_BUFFER, b->vbo);
    bind_rec_attributes((const void *)offsetof(bb_vert_expanded, rec), (GLsizei)sizeof(bb_vert_expanded), false);
    glEnableVertexAttribArray(DGI_ATTR_UV);
    glVertexAttribPointer(DGI_ATTR_UV, 2, GL_UNSIGNED_BYTE, GL_FALSE, (GLsizei)sizeof(bb_vert_expanded),
                          (const void *)offsetof(bb_vert_expanded, corner));
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, d->sort ? b->sorted_ibo : b->ibo);
    dgi_draw_elements(ctx, GL_TRIANGLES, n * 6, itype, 0);
    b->stats.draw_calls = dgi_draw_calls(ctx, GL_TRIANGLES, n * 6);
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
    set_vec2(prog, "u_px_to_ndc", cam->size_px_to_ndc[0], cam->size_px_to_ndc[1]); /* read for pixel sizes only */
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
        dgi_set_vec3(prog, "u_fog_color", dgi_billboard_fog_color(d->blend, ctx->render.fog.color));
    }
    dgi_billboard_apply_depth_blend(d);
    GLenum itype = b->index32 ? GL_UNSIGNED_INT : GL_UNSIGNED_SHORT;
    if (points) draw_points(b, d, margin, itype);
    else if (b->path == BB_INSTANCED) draw_instanced(b);
    else draw_expanded(b, d, itype);
    unbind_attributes(b->path == BB_INSTANCED && !points);
    for (int u = unit - 1; u >= 0; --u) {
        glActiveTexture(GL_TEXTURE0 + (GLenum)u);
        glBindTexture(GL_TEXTURE_2D, 0);
    }
    glActiveTexture(GL_TEXTURE0);
    dgi_billboard_restore_depth_blend();
    glUseProgram(0);
    return DG_OK;
}


const dgi_billboard_ops dgi_billboard_shader_ops = {
    .draw = shader_draw,
};
