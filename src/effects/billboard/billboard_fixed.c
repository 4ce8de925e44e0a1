/* Billboards on the ES 1.1 fixed pipeline: corners computed on the CPU
 * (they depend on the camera) into a vertex buffer in draw order. Built
 * only with the fixed backend. */
#include "effects/billboard/billboard_internal.h"
#include "fixed/fixed_backend.h"

#include <string.h>

/* Billboards fog with the fog feature's glFog setup. */
extern const dgi_fixed_feature dgi_fixed_feature_fog;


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
        if (!dgi_billboard_ensure_staging(b, bytes)) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_billboard_batch_draw: out of memory");
        fixed_write(b, cam, sorted ? b->order : NULL, 0, n, b->staging);
        dgi_billboard_upload(GL_ARRAY_BUFFER, 0, bytes, cap_bytes, b->staging);
        *rewritten = n;
    } else if (dirty && hi > lo) {
        size_t per = 4 * sizeof(bb_vert_fixed);
        if (!dgi_billboard_ensure_staging(b, (size_t)(hi - lo) * per))
            return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_billboard_batch_draw: out of memory");
        fixed_write(b, cam, NULL, lo, hi - lo, b->staging);
        dgi_billboard_upload(GL_ARRAY_BUFFER, (size_t)lo * per, (size_t)(hi - lo) * per, cap_bytes, b->staging);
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
        dg_vec3 fc = d->blend == DG_BLEND_PREMULTIPLIED ? dg_v3(0, 0, 0) : dgi_billboard_fog_color(d->blend, ctx->render.fog.color);
        const float col[4] = {fc.x, fc.y, fc.z, 1.0f};
        glFogfv(GL_FOG_COLOR, col);
    }
    if (r == DG_OK) {
        dgi_billboard_apply_depth_blend(d);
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
    dgi_billboard_restore_depth_blend();
    return r;
}

const dgi_billboard_ops dgi_billboard_fixed_ops = {
    .draw = fixed_draw,
};
