/* fluid3d GPU engine: the caller's GL state saved and restored around
 * the engine's work, the field textures (2D atlas or 3D) and their
 * transfers, and the obstacle flags of every multigrid level. */
#include "fluid/fluid3d_gpu_internal.h"
#include "core/texture_internal.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* ------------------------------------------------------------------------ */
/* GL state                                                                  */

void dgi_f3_gpu_save_state(g3 *g) {
    dgi_ensure_current(g->ctx);
    dgi_gl_state_save(&g->saved, DGI_GL_STATE_PROGRAM | DGI_GL_STATE_STENCIL);
}

void dgi_f3_gpu_restore_state(g3 *g) {
    dgi_gl_state_restore(&g->saved);
    for (int u = 0; u < 6; u++) {
        glActiveTexture(GL_TEXTURE0 + (GLenum)u);
        glBindTexture(GL_TEXTURE_2D, 0);
        if (g->tex3d) glBindTexture(GL_TEXTURE_3D, 0);
    }
    glActiveTexture(GL_TEXTURE0);
}

/* ------------------------------------------------------------------------ */
/* Textures and transfers                                                    */

/* Copy a padded RGBA field (x fastest over (n+2)^3) into the texture's
 * texel order (identity for 3D; the tiles of the atlas). */
static void to_texture_order(const g3_level *L, const float *src, float *dst, bool tex3d) {
    size_t slice = (size_t)L->tw * L->th * 4;
    if (tex3d) {
        memcpy(dst, src, slice * (size_t)L->td * sizeof(float));
        return;
    }
    memset(dst, 0, (size_t)L->aw * L->ah * 4 * sizeof(float));
    for (int k = 0; k < L->td; k++) {
        int ox = (k % L->cols) * L->tw, oy = (k / L->cols) * L->th;
        for (int j = 0; j < L->th; j++)
            memcpy(dst + ((size_t)(oy + j) * L->aw + ox) * 4, src + slice * k + (size_t)j * L->tw * 4,
                   sizeof(float) * 4 * (size_t)L->tw);
    }
}

static void from_texture_order(const g3_level *L, const float *src, float *dst, bool tex3d) {
    size_t slice = (size_t)L->tw * L->th * 4;
    if (tex3d) {
        memcpy(dst, src, slice * (size_t)L->td * sizeof(float));
        return;
    }
    for (int k = 0; k < L->td; k++) {
        int ox = (k % L->cols) * L->tw, oy = (k / L->cols) * L->th;
        for (int j = 0; j < L->th; j++)
            memcpy(dst + slice * k + (size_t)j * L->tw * 4, src + ((size_t)(oy + j) * L->aw + ox) * 4,
                   sizeof(float) * 4 * (size_t)L->tw);
    }
}

static size_t level_texels(const g3 *g, const g3_level *L) {
    return g->tex3d ? (size_t)L->tw * L->th * L->td : (size_t)L->aw * L->ah;
}

/* Upload a padded RGBA field (NULL: zeros) into t. */
dg_result dgi_f3_gpu_upload(g3 *g, const g3_level *L, g3_tex *t, const float *padded) {
    size_t n = level_texels(g, L);
    float *buf = (float *)dgi_calloc(n * 4, sizeof(float));
    if (!buf) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid3d: out of memory for a texture upload");
    if (padded) to_texture_order(L, padded, buf, g->tex3d);
    const void *data = buf;
    uint16_t *halves = NULL;
    if (g->upload_type != GL_FLOAT) {
        halves = (uint16_t *)dgi_malloc(n * 4 * sizeof(uint16_t));
        if (!halves) {
            dgi_free(buf);
            return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid3d: out of memory for a texture upload");
        }
        /* saturated at the passes' limit (dgi_float_to_half gives Inf
         * beyond 65504, and a written 2e10 stayed Inf through the step) */
        for (size_t i = 0; i < n * 4; i++)
            halves[i] = dgi_float_to_half(fminf(fmaxf(buf[i], -G3_HALF_LIMIT), G3_HALF_LIMIT));
        data = halves;
    }
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    if (g->tex3d) {
        glBindTexture(GL_TEXTURE_3D, t->name);
        glTexSubImage3D(GL_TEXTURE_3D, 0, 0, 0, 0, L->tw, L->th, L->td, GL_RGBA, g->upload_type, data);
        glBindTexture(GL_TEXTURE_3D, 0);
    } else {
        glBindTexture(GL_TEXTURE_2D, t->name);
        glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, L->aw, L->ah, GL_RGBA, g->upload_type, data);
        glBindTexture(GL_TEXTURE_2D, 0);
    }
    dgi_free(halves);
    dgi_free(buf);
    return dgi_gl_check_always(g->ctx, "dg_fluid3d: texture upload");
}

/* Read w x h RGBA texels of the bound framebuffer as floats (ES 2: in the
 * implementation's own read format of a half-float target). */
dg_result dgi_f3_gpu_read_bound(g3 *g, int w, int h, float *out) {
    size_t n = (size_t)w * (size_t)h;
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    if (g->es3) {
        glReadPixels(0, 0, w, h, GL_RGBA, GL_FLOAT, out);
        return DG_OK;
    }
    GLint fmt = 0, type = 0;
    glGetIntegerv(GL_IMPLEMENTATION_COLOR_READ_FORMAT, &fmt);
    glGetIntegerv(GL_IMPLEMENTATION_COLOR_READ_TYPE, &type);
    if (fmt == GL_RGBA && type == GL_FLOAT) {
        glReadPixels(0, 0, w, h, GL_RGBA, GL_FLOAT, out);
    } else if (fmt == GL_RGBA && (type == GL_HALF_FLOAT_OES || type == GL_HALF_FLOAT)) {
        uint16_t *hv = (uint16_t *)dgi_malloc(n * 4 * sizeof(uint16_t));
        if (!hv) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid3d: out of memory for a read-back");
        glReadPixels(0, 0, w, h, GL_RGBA, (GLenum)type, hv);
        for (size_t i = 0; i < n * 4; i++) out[i] = dgi_half_to_float(hv[i]);
        dgi_free(hv);
    } else {
        return dgi_fail(DG_ERR_UNSUPPORTED, "dg_fluid3d: the context reads half-float targets only as format "
                        "0x%x type 0x%x, which the GPU engine cannot read back", (unsigned)fmt, (unsigned)type);
    }
    return DG_OK;
}

/* Read t back into a padded RGBA field. */
dg_result dgi_f3_gpu_download(g3 *g, const g3_level *L, const g3_tex *t, float *padded) {
    size_t n = level_texels(g, L);
    float *buf = (float *)dgi_malloc(n * 4 * sizeof(float));
    if (!buf) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid3d: out of memory for a read-back");
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    dg_result r = DG_OK;
    if (g->tex3d) {
        glBindFramebuffer(GL_FRAMEBUFFER, g->fbo3d);
        size_t slice = (size_t)L->tw * L->th * 4;
        for (int k = 0; k < L->td; k++) {
            glFramebufferTextureLayer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, t->name, 0, k);
            glReadPixels(0, 0, L->tw, L->th, GL_RGBA, GL_FLOAT, buf + slice * k);
        }
    } else {
        glBindFramebuffer(GL_FRAMEBUFFER, t->fbo);
        r = dgi_f3_gpu_read_bound(g, L->aw, L->ah, buf);
    }
    if (r == DG_OK) r = dgi_gl_check_always(g->ctx, "dg_fluid3d: read-back");
    if (r == DG_OK) from_texture_order(L, buf, padded, g->tex3d);
    dgi_free(buf);
    return r;
}

dg_result dgi_f3_gpu_create_tex(g3 *g, const g3_level *L, g3_tex *t) {
    glGenTextures(1, &t->name);
    GLenum target = g->tex3d ? GL_TEXTURE_3D : GL_TEXTURE_2D;
    glBindTexture(target, t->name);
    glTexParameteri(target, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(target, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(target, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(target, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    if (g->tex3d) {
        glTexParameteri(target, GL_TEXTURE_WRAP_R, GL_CLAMP_TO_EDGE);
        glTexImage3D(target, 0, g->internal, L->tw, L->th, L->td, 0, GL_RGBA, g->upload_type, NULL);
    } else {
        glTexImage2D(target, 0, g->internal, L->aw, L->ah, 0, GL_RGBA, g->upload_type, NULL);
    }
    glBindTexture(target, 0);
    dg_result r = dgi_gl_check_always(g->ctx, "dg_fluid3d: texture creation");
    if (r != DG_OK) return r;
    g->texture_bytes += level_texels(g, L) * (g->half ? 8 : 16);
    GLenum status;
    if (g->tex3d) {
        glBindFramebuffer(GL_FRAMEBUFFER, g->fbo3d);
        glFramebufferTextureLayer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, t->name, 0, 0);
        status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    } else {
        glGenFramebuffers(1, &t->fbo);
        glBindFramebuffer(GL_FRAMEBUFFER, t->fbo);
        glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, t->name, 0);
        status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    }
    if (status != GL_FRAMEBUFFER_COMPLETE)
        return dgi_fail(DG_ERR_UNSUPPORTED, "dg_fluid3d: %s %s render target is incomplete (status 0x%x)",
                        g->half ? "half-float" : "float", g->tex3d ? "3D texture layer" : "atlas", (unsigned)status);
    return dgi_f3_gpu_upload(g, L, t, NULL);
}

void dgi_f3_gpu_delete_tex(g3_tex *t) {
    if (t->fbo) glDeleteFramebuffers(1, &t->fbo);
    if (t->name) glDeleteTextures(1, &t->name);
    t->fbo = t->name = 0;
}

/* Quads of a level: [cells: interior texels of slices 1..nz] then [faces:
 * texels 1..n+1 of slices 1..nz+1]. Vertex: clip xy, tile origin xy, slice. */
dg_result dgi_f3_gpu_level_geometry(g3 *g, g3_level *L) {
    int tiles_c = g->tex3d ? 1 : L->nz, tiles_f = g->tex3d ? 1 : L->nz + 1;
    int nverts = 6 * (tiles_c + tiles_f);
    float *v = (float *)dgi_malloc(sizeof(float) * 5 * (size_t)nverts);
    if (!v) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid3d: out of memory");
    float W = (float)(g->tex3d ? L->tw : L->aw), H = (float)(g->tex3d ? L->th : L->ah);
    int q = 0;
    for (int region = 0; region < 2; region++) {
        int tiles = region == G3_CELLS ? tiles_c : tiles_f;
        int x1 = region == G3_CELLS ? L->nx + 1 : L->nx + 2, y1 = region == G3_CELLS ? L->ny + 1 : L->ny + 2;
        for (int t = 0; t < tiles; t++) {
            int k = g->tex3d ? 0 : t + 1;
            float ox = g->tex3d ? 0.0f : (float)((k % L->cols) * L->tw), oy = g->tex3d ? 0.0f : (float)((k / L->cols) * L->th);
            float X0 = (ox + 1.0f) / W * 2.0f - 1.0f, X1 = (ox + (float)x1) / W * 2.0f - 1.0f;
            float Y0 = (oy + 1.0f) / H * 2.0f - 1.0f, Y1 = (oy + (float)y1) / H * 2.0f - 1.0f;
            float corner[6][2] = {{X0, Y0}, {X1, Y0}, {X0, Y1}, {X0, Y1}, {X1, Y0}, {X1, Y1}};
            for (int c = 0; c < 6; c++, q++) {
                v[5 * q + 0] = corner[c][0];
                v[5 * q + 1] = corner[c][1];
                v[5 * q + 2] = ox;
                v[5 * q + 3] = oy;
                v[5 * q + 4] = (float)k;
            }
        }
    }
    L->cell_verts = 6 * tiles_c;
    L->face_verts = 6 * tiles_f;
    glGenBuffers(1, &L->vbo);
    glBindBuffer(GL_ARRAY_BUFFER, L->vbo);
    glBufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(sizeof(float) * 5 * (size_t)nverts), v, GL_STATIC_DRAW);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    dgi_free(v);
    return DG_OK;
}

/* ------------------------------------------------------------------------ */
/* Obstacles: flags of every level on the host, then uploads                */

static void host_level_flags(const g3_level *L, float *fl, unsigned open) {
    int sx = L->tw, sy = L->th, sz = L->td;
    long sxy = (long)sx * sy;
    for (int k = 0; k < sz; k++)
        for (int j = 0; j < sy; j++) {
            fl[(long)j * sx + (long)k * sxy] = (open & DG_FLUID3D_OPEN_NEG_X) ? 1.0f : 0.0f;
            fl[sx - 1 + (long)j * sx + (long)k * sxy] = (open & DG_FLUID3D_OPEN_POS_X) ? 1.0f : 0.0f;
        }
    for (int k = 0; k < sz; k++)
        for (int i = 0; i < sx; i++) {
            fl[i + (long)k * sxy] = (open & DG_FLUID3D_OPEN_NEG_Y) ? 1.0f : 0.0f;
            fl[i + (long)(sy - 1) * sx + (long)k * sxy] = (open & DG_FLUID3D_OPEN_POS_Y) ? 1.0f : 0.0f;
        }
    for (int j = 0; j < sy; j++)
        for (int i = 0; i < sx; i++) {
            fl[i + (long)j * sx] = (open & DG_FLUID3D_OPEN_NEG_Z) ? 1.0f : 0.0f;
            fl[i + (long)j * sx + (long)(sz - 1) * sxy] = (open & DG_FLUID3D_OPEN_POS_Z) ? 1.0f : 0.0f;
        }
}

/* Pack (fl, n) of a level into g->host and upload it as its flag texture;
 * also reset the level's pressure textures (x = 0, ghosts carrying fl). */
dg_result dgi_f3_gpu_upload_level_flags(g3 *g, g3_level *L, bool reset_pressure) {
    int sx = L->tw, sy = L->th;
    long sxy = (long)sx * sy;
    size_t n = (size_t)L->tw * L->th * L->td;
    float *h = g->host;
    memset(h, 0, n * 4 * sizeof(float));
    const float *fl = L->host_fl;
    for (size_t q = 0; q < n; q++) h[4 * q] = fl[q];
    for (int k = 1; k <= L->nz; k++)
        for (int j = 1; j <= L->ny; j++)
            for (int i = 1; i <= L->nx; i++) {
                long q = i + (long)j * sx + (long)k * sxy;
                if (fl[q] != 0.0f) h[4 * q + 1] = fl[q - 1] + fl[q + 1] + fl[q - sx] + fl[q + sx] + fl[q - sxy] + fl[q + sxy];
            }
    dg_result r = dgi_f3_gpu_upload(g, L, &L->flag, h);
    if (r != DG_OK || !reset_pressure) return r;
    /* Pressure levels: (0, 0, n, fl) everywhere, so ghosts carry the walls. */
    for (size_t q = 0; q < n; q++) {
        h[4 * q + 3] = h[4 * q];
        h[4 * q + 2] = h[4 * q + 1];
        h[4 * q] = h[4 * q + 1] = 0.0f;
    }
    r = dgi_f3_gpu_upload(g, L, &L->x[0], h);
    if (r == DG_OK) r = dgi_f3_gpu_upload(g, L, &L->x[1], h);
    return r;
}

/* Flags of levels 1.. from level 0's (a coarse cell is fluid when any of
 * its children is), uploaded with reset pressure textures. */
static dg_result upload_coarse_flags(g3 *g, unsigned open) {
    dg_result r = DG_OK;
    for (int l = 1; l < g->levels && r == DG_OK; l++) {
        g3_level *F = &g->lv[l - 1], *C = &g->lv[l];
        host_level_flags(C, C->host_fl, open);
        const int fn[3] = {F->nx, F->ny, F->nz}, cn[3] = {C->nx, C->ny, C->nz};
        dgi_f3_coarse_flags(F->host_fl, F->tw, (long)F->tw * F->th, fn, C->host_fl, C->tw, (long)C->tw * C->th, cn);
        r = dgi_f3_gpu_upload_level_flags(g, C, true);
    }
    return r;
}

/* The multigrid levels' textures, geometry and flags, at the first multigrid solve. */
dg_result dgi_f3_gpu_ensure_levels(g3 *g) {
    if (g->levels_ready || g->levels < 2) return DG_OK;
    dg_result r = DG_OK;
    for (int l = 1; l < g->levels && r == DG_OK; l++) {
        g3_level *L = &g->lv[l];
        r = dgi_f3_gpu_create_tex(g, L, &L->x[0]);
        if (r == DG_OK) r = dgi_f3_gpu_create_tex(g, L, &L->x[1]);
        if (r == DG_OK) r = dgi_f3_gpu_create_tex(g, L, &L->r);
        if (r == DG_OK) r = dgi_f3_gpu_create_tex(g, L, &L->flag);
        if (r == DG_OK) r = dgi_f3_gpu_level_geometry(g, L);
        if (r == DG_OK) {
            L->host_fl = (float *)dgi_calloc((size_t)L->tw * L->th * L->td, sizeof(float));
            if (!L->host_fl) r = dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid3d: out of memory");
        }
    }
    if (r == DG_OK) g->levels_ready = true;
    if (r == DG_OK) r = upload_coarse_flags(g, g->open_faces);
    return r;
}

dg_result dgi_f3_gpu_set_obstacles_impl(dg_fluid3d *f, const uint8_t *solid, const float *velocity) {
    g3 *g = G3(f);
    unsigned open = f->params.open_faces;
    bool open_changed = !g->flags_uploaded || open != g->open_faces;
    g3_level *L0 = &g->lv[0];
    int sx = L0->tw, sy = L0->th;
    long sxy = (long)sx * sy;
    size_t n = (size_t)L0->tw * L0->th * L0->td;
    /* New open faces rebuild the pressure textures (their ghosts carry the
     * walls); the pressure itself is the next solve's start, which the CPU
     * engine keeps across the change: carried over (it was reset to 0, and
     * a written or solved pressure gave other velocities after the step). */
    float *keep = NULL;
    if (open_changed && g->flags_uploaded) {
        dg_result rk = dgi_f3_gpu_read_level0(g, &L0->x[L0->cur]);
        keep = rk == DG_OK ? (float *)dgi_malloc(n * sizeof(float)) : NULL;
        if (rk != DG_OK || !keep) return rk != DG_OK ? rk : dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid3d: out of memory");
        for (size_t q = 0; q < n; q++) keep[q] = g->host[4 * q];
    }
    host_level_flags(L0, L0->host_fl, open);
    float *h = g->host;
    memset(h, 0, n * 4 * sizeof(float));
    int solid_cells = 0;
    for (int k = 1; k <= f->nz; k++)
        for (int j = 1; j <= f->ny; j++)
            for (int i = 1; i <= f->nx; i++) {
                long q = i + (long)j * sx + (long)k * sxy;
                size_t e = (size_t)(i - 1) + (size_t)f->nx * ((size_t)(j - 1) + (size_t)f->ny * (size_t)(k - 1));
                bool s = solid && solid[e];
                L0->host_fl[q] = s ? 0.0f : 1.0f;
                if (s) {
                    solid_cells++;
                    if (velocity)
                        for (int c = 0; c < 3; c++) h[4 * q + c] = velocity[3 * e + c];
                }
            }
    dgi_f3_gpu_inflow_ghosts(f, L0, h);
    dg_result r = dgi_f3_gpu_upload(g, L0, &g->solid, h);
    if (r == DG_OK) r = dgi_f3_gpu_upload_level_flags(g, L0, open_changed);
    if (r == DG_OK && keep) { /* g->host holds the reset texels (0, 0, n, fl): the interior gets its pressure back */
        for (int k = 1; k <= f->nz; k++)
            for (int j = 1; j <= f->ny; j++)
                for (int i = 1; i <= f->nx; i++) {
                    long q = i + (long)j * sx + (long)k * sxy;
                    h[4 * q] = keep[q];
                }
        r = dgi_f3_gpu_upload(g, L0, &L0->x[L0->cur], h);
    }
    dgi_free(keep);
    if (r == DG_OK && g->levels_ready) r = upload_coarse_flags(g, open);
    if (r != DG_OK) return r;
    g->open_faces = open;
    g->built = f->params;
    g->flags_uploaded = true;
    g->solid_cells = solid_cells;
    return DG_OK;
}
