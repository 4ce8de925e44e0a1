/* fluid3d GPU engine: the CPU engine's steps as fragment-shader passes over
 * floating-point render targets (see fluid3d_gpu_glsl.h for the layouts).
 *
 * Layouts: by default (and on ES 2.0) the (n+2) slices are tiles of one 2D
 * atlas and a pass draws all tiles' quads with one call. By choice on ES 3
 * (or where the atlas does not fit), each field is a 3D texture of (n+2)^3
 * texels; a pass attaches up to 8 consecutive layers to as many colour
 * attachments (glFramebufferTextureLayer) and draws one quad for them, the
 * fragment shader running the pass once per layer. Obstacles are voxelised
 * on the host (as for the CPU engine) and uploaded with their flags and
 * neighbour counts for every multigrid level. Nothing is read back inside a
 * step, except for the adaptive solve's checks.
 */
#include "fluid/fluid3d_internal.h"
#include "core/context_internal.h"
#include "core/texture_internal.h"
#include "shader/shader_util.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "fluid/fluid3d_gpu_glsl.h"

int dgi_f3_gpu_layers_per_draw = 0;

#define G3_MAX_LEVELS 12
#define G3_MAX_SPLATS_PER_PASS 16
#define G3_HALF_LIMIT 65000.0f
#define G3_FLOAT_LIMIT 3.0e38f

typedef struct g3_tex {
    GLuint name;
    GLuint fbo; /* atlas: a framebuffer with this texture attached */
} g3_tex;

typedef struct g3_level {
    int nx, ny, nz;
    int tw, th, td;         /* texels per axis of the padded grid (n + 2)      */
    int cols, aw, ah;       /* atlas: tiles per row, atlas size                */
    g3_tex x[2];            /* pressure / correction ping-pong (x, b, n, fl)   */
    int cur;
    g3_tex r;               /* residual                                        */
    g3_tex flag;            /* (fl, n, 0, 0), uploaded                         */
    GLuint vbo;             /* cells quads, then faces quads                   */
    int cell_verts, face_verts;
    float *host_fl;         /* padded flags (host)                             */
} g3_level;

enum { G3_CELLS = 0, G3_FACES = 1 };

enum {
    G3_P_ADVECT_VEL = 0,
    G3_P_MC_VEL,
    G3_P_ADVECT_SCAL,
    G3_P_MC_SCAL,
    G3_P_VORT,
    G3_P_FORCE,
    G3_P_APPLY,
    G3_P_DIV,
    G3_P_RELAX,
    G3_P_RESID,
    G3_P_RESTRICT,
    G3_P_PROLONG,
    G3_P_GRAD,
    G3_P_SPLAT,
    G3_P_COUNT
};

typedef struct g3 {
    dg_context *ctx;
    bool tex3d, half, es3;
    GLint internal;
    GLenum upload_format, upload_type;
    float limit;
    int splats_per_pass;
    g3_level lv[G3_MAX_LEVELS];
    int levels;
    g3_tex vel[3], scal[3];  /* the third of each only for MacCormack */
    int vel_cur, scal_cur, nbuf;
    bool levels_ready;       /* multigrid levels 1.. exist (made at the first multigrid solve) */
    g3_tex solid, vort, force;
    GLuint fbo3d;
    int layers;              /* 3D textures: layers written per draw (MRT), 1..8 */
    dgi_program prog[G3_P_COUNT];
    bool prog_ready[G3_P_COUNT];
    unsigned open_faces;
    bool flags_uploaded;
    int solid_cells;
    int draws;
    float *host;            /* scratch: one padded RGBA field              */
    uint16_t *host_half;    /* scratch for ES 2 half-float transfers        */
    size_t texture_bytes;
    /* saved state of the caller */
    GLint saved_fbo, saved_viewport[4], saved_program;
    GLboolean saved_blend, saved_depth, saved_cull, saved_scissor, saved_stencil;
} g3;

#define G3(f) ((g3 *)(f)->impl)

static const char *const g3_pass_names[G3_P_COUNT] = {
    "fluid3d advect velocity", "fluid3d maccormack velocity", "fluid3d advect scalars", "fluid3d maccormack scalars",
    "fluid3d vorticity",       "fluid3d force",               "fluid3d apply",          "fluid3d divergence",
    "fluid3d relax",           "fluid3d residual",            "fluid3d restrict",       "fluid3d prolong",
    "fluid3d gradient",        "fluid3d splat"};

static const char *pass_source(int p) {
    switch (p) {
    case G3_P_ADVECT_VEL: return g3_fs_advect_velocity;
    case G3_P_MC_VEL: return g3_fs_maccormack_velocity;
    case G3_P_ADVECT_SCAL: return g3_fs_advect_scalars;
    case G3_P_MC_SCAL: return g3_fs_maccormack_scalars;
    case G3_P_VORT: return g3_fs_vorticity;
    case G3_P_FORCE: return g3_fs_force;
    case G3_P_APPLY: return g3_fs_apply;
    case G3_P_DIV: return g3_fs_divergence;
    case G3_P_RELAX: return g3_fs_relax;
    case G3_P_RESID: return g3_fs_residual;
    case G3_P_RESTRICT: return g3_fs_restrict;
    case G3_P_PROLONG: return g3_fs_prolong;
    case G3_P_GRAD: return g3_fs_gradient;
    default: return g3_fs_splat;
    }
}

/* ------------------------------------------------------------------------ */
/* Capabilities                                                              */

typedef struct g3_layout {
    int cols, aw, ah;
} g3_layout;

static bool atlas_layout(int tw, int th, int td, int max, g3_layout *out) {
    if (tw > max || th > max) return false;
    int cols = (int)ceil(sqrt((double)td));
    if (cols * tw > max) cols = max / tw;
    if (cols < 1) return false;
    int rows = (td + cols - 1) / cols;
    if ((long)rows * th > max) return false;
    out->cols = cols;
    out->aw = cols * tw;
    out->ah = rows * th;
    return true;
}

dg_result dgi_fluid3d_gpu_check(dg_context *ctx, int nx, int ny, int nz, dg_fluid3d_storage *storage,
                                dg_fluid3d_format *format) {
    static const char *fn = "dg_fluid3d_create";
    if (!dgi_is_shader(ctx))
        return dgi_fail(DG_ERR_UNSUPPORTED, "%s: the GPU engine needs the shader backend (ES 2.0 or later); "
                        "this is an ES 1.1 context, use the CPU engine", fn);
    const dg_caps *c = &ctx->caps;
    if (*format == DG_FLUID3D_FORMAT_FLOAT32 && !c->float_render)
        return dgi_fail(DG_ERR_UNSUPPORTED, "%s: the context cannot render to RGBA32F textures (GPU engine, FORMAT_FLOAT32)", fn);
    if (*format == DG_FLUID3D_FORMAT_HALF && !(c->half_float_render && c->half_float_texture))
        return dgi_fail(DG_ERR_UNSUPPORTED, "%s: the context cannot render to half-float textures (GPU engine, FORMAT_HALF)", fn);
    if (*format == DG_FLUID3D_FORMAT_AUTO) {
        if (c->float_render)
            *format = DG_FLUID3D_FORMAT_FLOAT32;
        else if (c->half_float_render && c->half_float_texture)
            *format = DG_FLUID3D_FORMAT_HALF;
        else
            return dgi_fail(DG_ERR_UNSUPPORTED, "%s: the GPU engine needs float or half-float render targets "
                            "(EXT_color_buffer_float / EXT_color_buffer_half_float), which this context lacks", fn);
    }
    int tw = nx + 2, th = ny + 2, td = nz + 2;
    bool fits3d = c->texture_3d && tw <= c->max_3d_texture_size && th <= c->max_3d_texture_size && td <= c->max_3d_texture_size;
    g3_layout lay;
    bool fits_atlas = atlas_layout(tw, th, td, c->max_texture_size, &lay);
    if (*storage == DG_FLUID3D_STORAGE_TEXTURE_3D) {
        if (!c->texture_3d)
            return dgi_fail(DG_ERR_UNSUPPORTED, "%s: STORAGE_TEXTURE_3D needs 3D textures (ES 3); use the atlas", fn);
        if (!fits3d)
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: grid %dx%dx%d needs %dx%dx%d texels, beyond the context's "
                            "3D texture size %d", fn, nx, ny, nz, tw, th, td, c->max_3d_texture_size);
    } else if (*storage == DG_FLUID3D_STORAGE_ATLAS) {
        if (!fits_atlas)
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: grid %dx%dx%d does not fit an atlas of %d slices of %dx%d "
                            "within the context's texture size %d", fn, nx, ny, nz, td, tw, th, c->max_texture_size);
    } else {
        /* the atlas first: a pass is one draw into one target, where 3D
         * textures take a draw and framebuffer changes per batch of up to 8
         * layers (at 32^3 on llvmpipe about half the steps per second; on
         * tiled GPUs each batch is a render pass) */
        if (fits_atlas)
            *storage = DG_FLUID3D_STORAGE_ATLAS;
        else if (fits3d)
            *storage = DG_FLUID3D_STORAGE_TEXTURE_3D;
        else
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: grid %dx%dx%d is beyond the context's texture limits "
                            "(3D %d, 2D %d)", fn, nx, ny, nz, c->max_3d_texture_size, c->max_texture_size);
    }
    return DG_OK;
}

/* ------------------------------------------------------------------------ */
/* GL state                                                                  */

static void save_state(g3 *g) {
    dgi_ensure_current(g->ctx);
    glGetIntegerv(GL_FRAMEBUFFER_BINDING, &g->saved_fbo);
    glGetIntegerv(GL_VIEWPORT, g->saved_viewport);
    glGetIntegerv(GL_CURRENT_PROGRAM, &g->saved_program);
    g->saved_blend = glIsEnabled(GL_BLEND);
    g->saved_depth = glIsEnabled(GL_DEPTH_TEST);
    g->saved_cull = glIsEnabled(GL_CULL_FACE);
    g->saved_scissor = glIsEnabled(GL_SCISSOR_TEST);
    g->saved_stencil = glIsEnabled(GL_STENCIL_TEST);
    glDisable(GL_BLEND);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_CULL_FACE);
    glDisable(GL_SCISSOR_TEST);
    glDisable(GL_STENCIL_TEST);
}

static void enable(GLenum cap, GLboolean on) {
    if (on)
        glEnable(cap);
    else
        glDisable(cap);
}

static void restore_state(g3 *g) {
    glBindFramebuffer(GL_FRAMEBUFFER, (GLuint)g->saved_fbo);
    glViewport(g->saved_viewport[0], g->saved_viewport[1], g->saved_viewport[2], g->saved_viewport[3]);
    glUseProgram((GLuint)g->saved_program);
    enable(GL_BLEND, g->saved_blend);
    enable(GL_DEPTH_TEST, g->saved_depth);
    enable(GL_CULL_FACE, g->saved_cull);
    enable(GL_SCISSOR_TEST, g->saved_scissor);
    enable(GL_STENCIL_TEST, g->saved_stencil);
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
static dg_result upload(g3 *g, const g3_level *L, g3_tex *t, const float *padded) {
    size_t n = level_texels(g, L);
    float *buf = (float *)dgi_calloc(n * 4, sizeof(float));
    if (!buf) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid3d: out of memory for a texture upload");
    if (padded) to_texture_order(L, padded, buf, g->tex3d);
    const void *data = buf;
    uint16_t *halves = NULL;
    if (g->upload_type != GL_FLOAT) {
        halves = (uint16_t *)malloc(n * 4 * sizeof(uint16_t));
        if (!halves) {
            free(buf);
            return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid3d: out of memory for a texture upload");
        }
        for (size_t i = 0; i < n * 4; i++) halves[i] = dgi_float_to_half(buf[i]);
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
    free(halves);
    free(buf);
    return dgi_gl_check_always(g->ctx, "dg_fluid3d: texture upload");
}

/* Read t back into a padded RGBA field. */
static dg_result download(g3 *g, const g3_level *L, const g3_tex *t, float *padded) {
    size_t n = level_texels(g, L);
    float *buf = (float *)malloc(n * 4 * sizeof(float));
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
        if (g->es3) {
            glReadPixels(0, 0, L->aw, L->ah, GL_RGBA, GL_FLOAT, buf);
        } else {
            /* ES 2: the implementation's own read format of the half-float target. */
            GLint fmt = 0, type = 0;
            glGetIntegerv(GL_IMPLEMENTATION_COLOR_READ_FORMAT, &fmt);
            glGetIntegerv(GL_IMPLEMENTATION_COLOR_READ_TYPE, &type);
            if (fmt == GL_RGBA && type == GL_FLOAT) {
                glReadPixels(0, 0, L->aw, L->ah, GL_RGBA, GL_FLOAT, buf);
            } else if (fmt == GL_RGBA && (type == GL_HALF_FLOAT_OES || type == GL_HALF_FLOAT)) {
                uint16_t *h = (uint16_t *)malloc(n * 4 * sizeof(uint16_t));
                if (!h) {
                    free(buf);
                    return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid3d: out of memory for a read-back");
                }
                glReadPixels(0, 0, L->aw, L->ah, GL_RGBA, (GLenum)type, h);
                for (size_t i = 0; i < n * 4; i++) buf[i] = dgi_half_to_float(h[i]);
                free(h);
            } else {
                r = dgi_fail(DG_ERR_UNSUPPORTED, "dg_fluid3d: the context reads half-float targets only as format "
                             "0x%x type 0x%x, which the GPU engine cannot read back", (unsigned)fmt, (unsigned)type);
            }
        }
    }
    if (r == DG_OK) r = dgi_gl_check_always(g->ctx, "dg_fluid3d: read-back");
    if (r == DG_OK) from_texture_order(L, buf, padded, g->tex3d);
    free(buf);
    return r;
}

static dg_result create_tex(g3 *g, const g3_level *L, g3_tex *t) {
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
    return upload(g, L, t, NULL);
}

static void delete_tex(g3_tex *t) {
    if (t->fbo) glDeleteFramebuffers(1, &t->fbo);
    if (t->name) glDeleteTextures(1, &t->name);
    t->fbo = t->name = 0;
}

/* Quads of a level: [cells: interior texels of slices 1..nz] then [faces:
 * texels 1..n+1 of slices 1..nz+1]. Vertex: clip xy, tile origin xy, slice. */
static dg_result level_geometry(g3 *g, g3_level *L) {
    int tiles_c = g->tex3d ? 1 : L->nz, tiles_f = g->tex3d ? 1 : L->nz + 1;
    int nverts = 6 * (tiles_c + tiles_f);
    float *v = (float *)malloc(sizeof(float) * 5 * (size_t)nverts);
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
    free(v);
    return DG_OK;
}

/* ------------------------------------------------------------------------ */
/* Passes                                                                    */

static dgi_program *program(g3 *g, int p) {
    if (g->prog_ready[p]) return &g->prog[p];
    char defines[128];
    snprintf(defines, sizeof defines, "%s#define F3_SPLATS %d\n", g->tex3d ? "#define F3_TEX3D 1\n" : "",
             g->splats_per_pass);
    /* several layers per draw: the pass body becomes a function run once per
     * layer, its results written to one colour attachment each */
    char mrt_head[64] = "", mrt_tail[1024] = "";
    if (g->layers > 1) {
        snprintf(mrt_head, sizeof mrt_head, "#define main f3_layer_main\n");
        size_t k = (size_t)snprintf(mrt_tail, sizeof mrt_tail, "#undef main\n");
        for (int i = 1; i < g->layers; ++i)
            k += (size_t)snprintf(mrt_tail + k, sizeof mrt_tail - k, "layout(location = %d) out vec4 f3_out%d;\n", i, i);
        k += (size_t)snprintf(mrt_tail + k, sizeof mrt_tail - k, "void main() {\n  f3_layer_main();\n  vec4 first = dg_frag_color;\n");
        for (int i = 1; i < g->layers; ++i)
            k += (size_t)snprintf(mrt_tail + k, sizeof mrt_tail - k,
                                  "  g_dz = %d.0;\n  f3_layer_main();\n  f3_out%d = dg_frag_color;\n", i, i);
        snprintf(mrt_tail + k, sizeof mrt_tail - k, "  dg_frag_color = first;\n}\n");
    }
    size_t n = strlen(mrt_head) + strlen(g3_common) + strlen(g3_react) + strlen(pass_source(p)) + strlen(mrt_tail) + 1;
    char *fs = (char *)malloc(n);
    if (!fs) {
        dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid3d: out of memory");
        return NULL;
    }
    snprintf(fs, n, "%s%s%s%s%s", g3_common, mrt_head, (p == G3_P_ADVECT_SCAL || p == G3_P_MC_SCAL) ? g3_react : "",
             pass_source(p), mrt_tail);
    dg_result r = dgi_program_build(g->ctx, g3_pass_names[p], g3_vs, fs, defines, &g->prog[p]);
    free(fs);
    if (r != DG_OK) return NULL;
    g->prog_ready[p] = true;
    return &g->prog[p];
}

static void set_level_uniforms(g3 *g, dgi_program *p, const g3_level *L, const g3_level *L2) {
    glUniform3f(dgi_uniform(p, "u_n"), (float)L->nx, (float)L->ny, (float)L->nz);
    glUniform3f(dgi_uniform(p, "u_atlas"), (float)L->cols, (float)L->tw, (float)L->th);
    glUniform2f(dgi_uniform(p, "u_inv_atlas"), 1.0f / (float)(L->aw ? L->aw : 1), 1.0f / (float)(L->ah ? L->ah : 1));
    if (L2) {
        glUniform3f(dgi_uniform(p, "u_atlas2"), (float)L2->cols, (float)L2->tw, (float)L2->th);
        glUniform2f(dgi_uniform(p, "u_inv_atlas2"), 1.0f / (float)(L2->aw ? L2->aw : 1), 1.0f / (float)(L2->ah ? L2->ah : 1));
    }
    glUniform1f(dgi_uniform(p, "u_limit"), g->limit);
}

static void bind_tex(g3 *g, dgi_program *p, const char *name, int unit, const g3_tex *t) {
    glActiveTexture(GL_TEXTURE0 + (GLenum)unit);
    glBindTexture(g->tex3d ? GL_TEXTURE_3D : GL_TEXTURE_2D, t->name);
    glUniform1i(dgi_uniform(p, name), unit);
}

/* Draw program p over the region of level L into dst. */
static void draw(g3 *g, dgi_program *p, const g3_level *L, const g3_tex *dst, int region) {
    glBindBuffer(GL_ARRAY_BUFFER, L->vbo);
    glEnableVertexAttribArray(DGI_ATTR_POSITION);
    glEnableVertexAttribArray(DGI_ATTR_EXTRA0);
    glVertexAttribPointer(DGI_ATTR_POSITION, 2, GL_FLOAT, GL_FALSE, 5 * sizeof(float), (const void *)0);
    glVertexAttribPointer(DGI_ATTR_EXTRA0, 3, GL_FLOAT, GL_FALSE, 5 * sizeof(float), (const void *)(2 * sizeof(float)));
    GLint slice = dgi_uniform(p, "u_slice");
    int first = region == G3_CELLS ? 0 : L->cell_verts;
    int count = region == G3_CELLS ? L->cell_verts : L->face_verts;
    if (g->tex3d) {
        glBindFramebuffer(GL_FRAMEBUFFER, g->fbo3d);
        glViewport(0, 0, L->tw, L->th);
        int k1 = region == G3_CELLS ? L->nz : L->nz + 1;
        const int N = g->layers;
        for (int k = 1; k <= k1; k += N) {
            /* layers k .. k + m - 1 on attachments 0 .. m - 1; outputs
             * beyond the last layer go nowhere */
            int m = k1 - k + 1 < N ? k1 - k + 1 : N;
            GLenum bufs[8];
            for (int i = 0; i < N; ++i) {
                if (i < m) glFramebufferTextureLayer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0 + (GLenum)i, dst->name, 0, k + i);
                else if (i > 0) glFramebufferTextureLayer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0 + (GLenum)i, 0, 0, 0);
                bufs[i] = i < m ? GL_COLOR_ATTACHMENT0 + (GLenum)i : GL_NONE;
            }
            if (N > 1) glDrawBuffers(N, bufs);
            glUniform1f(slice, (float)k);
            glDrawArrays(GL_TRIANGLES, first, count);
            g->draws++;
        }
        if (N > 1) { /* back to one attachment: read-back and uploads use attachment 0 */
            for (int i = 1; i < N; ++i) glFramebufferTextureLayer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0 + (GLenum)i, 0, 0, 0);
            const GLenum one = GL_COLOR_ATTACHMENT0;
            glDrawBuffers(1, &one);
        }
    } else {
        glBindFramebuffer(GL_FRAMEBUFFER, dst->fbo);
        glViewport(0, 0, L->aw, L->ah);
        glUniform1f(slice, 0.0f);
        glDrawArrays(GL_TRIANGLES, first, count);
        g->draws++;
    }
    glDisableVertexAttribArray(DGI_ATTR_EXTRA0);
    glDisableVertexAttribArray(DGI_ATTR_POSITION);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
}

static dgi_program *use(g3 *g, int p, const g3_level *L, const g3_level *L2) {
    dgi_program *prog = program(g, p);
    if (!prog) return NULL;
    dgi_program_use(prog);
    set_level_uniforms(g, prog, L, L2);
    return prog;
}

static int next_of(const g3 *g, int cur, int avoid) {
    for (int i = 0; i < g->nbuf; i++)
        if (i != cur && i != avoid) return i;
    return 0;
}

/* Textures made at their first use, so a simulation holds what its
 * parameters need. */
static dg_result ensure_tex(g3 *g, const g3_level *L, g3_tex *t) { return t->name ? DG_OK : create_tex(g, L, t); }

#define USE(g, p, L, L2)                                                                                               \
    dgi_program *prog = use(g, p, L, L2);                                                                              \
    if (!prog) return dg_last_error_code()

static dg_result pass_advect(g3 *g, const dg_fluid3d_params *prm, float dt) {
    g3_level *L = &g->lv[0];
    bool mc = prm->advection == DG_FLUID3D_ADVECT_MACCORMACK;
    float kv = prm->velocity_dissipation > 0.0f ? 1.0f / (1.0f + prm->velocity_dissipation * dt) : 1.0f;
    if (mc && g->nbuf < 3) {
        dg_result r = create_tex(g, L, &g->vel[2]);
        if (r == DG_OK) r = create_tex(g, L, &g->scal[2]);
        if (r != DG_OK) return r;
        g->nbuf = 3;
    }
    int v0 = g->vel_cur, v1 = next_of(g, v0, -1), v2 = next_of(g, v0, v1);
    int s0 = g->scal_cur, s1 = next_of(g, s0, -1), s2 = next_of(g, s0, s1);
    {
        USE(g, G3_P_ADVECT_VEL, L, NULL);
        bind_tex(g, prog, "u_vel", 0, &g->vel[v0]);
        glUniform1f(dgi_uniform(prog, "u_dt"), dt);
        glUniform1f(dgi_uniform(prog, "u_kv"), mc ? 1.0f : kv);
        draw(g, prog, L, &g->vel[v1], G3_FACES);
    }
    {
        USE(g, G3_P_ADVECT_SCAL, L, NULL);
        bind_tex(g, prog, "u_vel", 0, &g->vel[v0]);
        bind_tex(g, prog, "u_scal", 1, &g->scal[s0]);
        bind_tex(g, prog, "u_flag", 2, &L->flag);
        glUniform1f(dgi_uniform(prog, "u_dt"), dt);
        glUniform1f(dgi_uniform(prog, "u_react"), mc ? 0.0f : 1.0f);
        glUniform3f(dgi_uniform(prog, "u_keep"), 1.0f / (1.0f + prm->density_dissipation * dt),
                    1.0f / (1.0f + prm->temperature_dissipation * dt), 1.0f / (1.0f + prm->fuel_dissipation * dt));
        glUniform4f(dgi_uniform(prog, "u_burn"), prm->burn_rate * dt, prm->ignition_temperature, prm->burn_heat,
                    prm->burn_smoke);
        draw(g, prog, L, &g->scal[s1], G3_CELLS);
    }
    if (!mc) {
        g->vel_cur = v1;
        g->scal_cur = s1;
        return DG_OK;
    }
    {
        USE(g, G3_P_MC_VEL, L, NULL);
        bind_tex(g, prog, "u_vel", 0, &g->vel[v0]);
        bind_tex(g, prog, "u_fwd", 1, &g->vel[v1]);
        glUniform1f(dgi_uniform(prog, "u_dt"), dt);
        glUniform1f(dgi_uniform(prog, "u_kv"), kv);
        draw(g, prog, L, &g->vel[v2], G3_FACES);
    }
    {
        USE(g, G3_P_MC_SCAL, L, NULL);
        bind_tex(g, prog, "u_vel", 0, &g->vel[v0]);
        bind_tex(g, prog, "u_scal", 1, &g->scal[s0]);
        bind_tex(g, prog, "u_fwd", 2, &g->scal[s1]);
        bind_tex(g, prog, "u_flag", 3, &L->flag);
        glUniform1f(dgi_uniform(prog, "u_dt"), dt);
        glUniform1f(dgi_uniform(prog, "u_react"), 1.0f);
        glUniform3f(dgi_uniform(prog, "u_keep"), 1.0f / (1.0f + prm->density_dissipation * dt),
                    1.0f / (1.0f + prm->temperature_dissipation * dt), 1.0f / (1.0f + prm->fuel_dissipation * dt));
        glUniform4f(dgi_uniform(prog, "u_burn"), prm->burn_rate * dt, prm->ignition_temperature, prm->burn_heat,
                    prm->burn_smoke);
        draw(g, prog, L, &g->scal[s2], G3_CELLS);
    }
    g->vel_cur = v2;
    g->scal_cur = s2;
    return DG_OK;
}

static dg_result pass_vorticity(g3 *g) {
    g3_level *L = &g->lv[0];
    dg_result er = ensure_tex(g, L, &g->vort);
    if (er != DG_OK) return er;
    USE(g, G3_P_VORT, L, NULL);
    bind_tex(g, prog, "u_vel", 0, &g->vel[g->vel_cur]);
    draw(g, prog, L, &g->vort, G3_CELLS);
    return DG_OK;
}

static dg_result pass_forces(g3 *g, const dg_fluid3d_params *prm, float dt) {
    g3_level *L = &g->lv[0];
    bool buoyant = prm->buoyancy_density != 0.0f || prm->buoyancy_temperature != 0.0f;
    bool gravity = prm->gravity.x != 0.0f || prm->gravity.y != 0.0f || prm->gravity.z != 0.0f;
    bool vortex = prm->vorticity != 0.0f;
    bool forces = vortex || buoyant || gravity;
    if (vortex) {
        dg_result r = pass_vorticity(g);
        if (r != DG_OK) return r;
    }
    if (forces) {
        dg_result er = ensure_tex(g, L, &g->force);
        if (er != DG_OK) return er;
        USE(g, G3_P_FORCE, L, NULL);
        bind_tex(g, prog, "u_vort", 0, vortex ? &g->vort : &L->flag); /* unread without vorticity */
        bind_tex(g, prog, "u_scal", 1, &g->scal[g->scal_cur]);
        bind_tex(g, prog, "u_flag", 2, &L->flag);
        glUniform1f(dgi_uniform(prog, "u_eps"), prm->vorticity);
        glUniform1f(dgi_uniform(prog, "u_vortex"), vortex ? 1.0f : 0.0f);
        glUniform2f(dgi_uniform(prog, "u_ab"), prm->buoyancy_density, prm->buoyancy_temperature);
        draw(g, prog, L, &g->force, G3_CELLS);
    }
    int v0 = g->vel_cur, v1 = next_of(g, v0, -1);
    USE(g, G3_P_APPLY, L, NULL);
    bind_tex(g, prog, "u_vel", 0, &g->vel[v0]);
    /* Without forces the shader never reads u_force: any texture will do. */
    bind_tex(g, prog, "u_force", 1, forces ? &g->force : &L->flag);
    bind_tex(g, prog, "u_flag", 2, &L->flag);
    bind_tex(g, prog, "u_solid", 3, &g->solid);
    glUniform1f(dgi_uniform(prog, "u_dt"), dt);
    glUniform1f(dgi_uniform(prog, "u_forces"), forces ? 1.0f : 0.0f);
    glUniform3f(dgi_uniform(prog, "u_g"), prm->gravity.x * dt, prm->gravity.y * dt, prm->gravity.z * dt);
    draw(g, prog, L, &g->vel[v1], G3_FACES);
    g->vel_cur = v1;
    return DG_OK;
}

/* Divergence of the current velocity into dst (q from P's current level
 * unless cold). */
static dg_result pass_divergence(g3 *g, g3_tex *dst, bool cold) {
    g3_level *L = &g->lv[0];
    dg_result er = ensure_tex(g, L, dst);
    if (er != DG_OK) return er;
    USE(g, G3_P_DIV, L, NULL);
    bind_tex(g, prog, "u_vel", 0, &g->vel[g->vel_cur]);
    bind_tex(g, prog, "u_flag", 1, &L->flag);
    bind_tex(g, prog, "u_p", 2, &L->x[L->cur]);
    glUniform1f(dgi_uniform(prog, "u_cold"), cold ? 1.0f : 0.0f);
    draw(g, prog, L, dst, G3_CELLS);
    return DG_OK;
}

static dg_result relax(g3 *g, g3_level *L, float color) {
    USE(g, G3_P_RELAX, L, NULL);
    bind_tex(g, prog, "u_x", 0, &L->x[L->cur]);
    glUniform1f(dgi_uniform(prog, "u_color"), color);
    draw(g, prog, L, &L->x[1 - L->cur], G3_CELLS);
    L->cur = 1 - L->cur;
    return DG_OK;
}

static dg_result smooth(g3 *g, g3_level *L, int sweeps) {
    for (int s = 0; s < sweeps; s++)
        for (int color = 0; color < 2; color++) {
            dg_result r = relax(g, L, (float)color);
            if (r != DG_OK) return r;
        }
    return DG_OK;
}

#define G3_COARSEST_SWEEPS 24 /* as the CPU engine */

static dg_result residual(g3 *g, g3_level *L) {
    dg_result er = ensure_tex(g, L, &L->r);
    if (er != DG_OK) return er;
    USE(g, G3_P_RESID, L, NULL);
    bind_tex(g, prog, "u_x", 0, &L->x[L->cur]);
    draw(g, prog, L, &L->r, G3_CELLS);
    return DG_OK;
}

static dg_result vcycle(g3 *g, int l, int nu) {
    g3_level *L = &g->lv[l];
    if (l == g->levels - 1) return smooth(g, L, G3_COARSEST_SWEEPS);
    g3_level *C = &g->lv[l + 1];
    dg_result r = smooth(g, L, nu);
    if (r == DG_OK) r = residual(g, L);
    if (r != DG_OK) return r;
    {
        USE(g, G3_P_RESTRICT, C, L);
        bind_tex(g, prog, "u_r", 0, &L->r);
        bind_tex(g, prog, "u_flag", 1, &C->flag);
        glUniform3f(dgi_uniform(prog, "u_nf"), (float)L->nx, (float)L->ny, (float)L->nz);
        draw(g, prog, C, &C->x[C->cur], G3_CELLS);
    }
    r = vcycle(g, l + 1, nu);
    if (r != DG_OK) return r;
    {
        USE(g, G3_P_PROLONG, L, C);
        bind_tex(g, prog, "u_x", 0, &L->x[L->cur]);
        bind_tex(g, prog, "u_xc", 1, &C->x[C->cur]);
        draw(g, prog, L, &L->x[1 - L->cur], G3_CELLS);
        L->cur = 1 - L->cur;
    }
    return smooth(g, L, nu);
}

static int vcycle_work(const g3 *g, int nu) {
    double w = 0.0, fine = (double)g->lv[0].nx * g->lv[0].ny * g->lv[0].nz;
    for (int l = 0; l < g->levels; l++) {
        double cells = (double)g->lv[l].nx * g->lv[l].ny * g->lv[l].nz;
        double sweeps = l == g->levels - 1 ? G3_COARSEST_SWEEPS : 2.0 * nu + 2.0;
        w += sweeps * cells / fine;
    }
    return (int)ceil(w);
}

static dg_result read_level0(g3 *g, const g3_tex *t);

/* Largest |residual| over the fluid cells (adaptive mode; reads back). */
static dg_result max_residual(g3 *g, float *out) {
    g3_level *L = &g->lv[0];
    dg_result r = residual(g, L);
    if (r == DG_OK) r = read_level0(g, &L->r);
    if (r != DG_OK) return r;
    float mx = 0.0f;
    size_t n = (size_t)L->tw * L->th * L->td;
    for (size_t i = 0; i < n; i++) {
        float a = fabsf(g->host[4 * i]);
        mx = a > mx ? a : mx;
    }
    *out = mx;
    return DG_OK;
}

static double now_ms(void) {
    struct timespec ts;
    timespec_get(&ts, TIME_UTC);
    return 1e3 * (double)ts.tv_sec + 1e-6 * (double)ts.tv_nsec;
}

static dg_result ensure_levels(g3 *g);

static dg_result solve_pressure(dg_fluid3d *f) {
    g3 *g = G3(f);
    const dg_fluid3d_params *prm = &f->params;
    g3_level *L0 = &g->lv[0];
    bool mg = prm->pressure == DG_FLUID3D_PRESSURE_MULTIGRID;
    if (mg) {
        dg_result er = ensure_levels(g);
        if (er != DG_OK) return er;
    }
    int cap = prm->iterations;
    int block = prm->adaptive == DG_FLUID3D_ADAPTIVE_OFF ? cap : prm->check_interval;
    if (block < 1) block = 1;
    int work = mg ? (g->levels > 1 ? vcycle_work(g, prm->multigrid_smooth) : 2 * prm->multigrid_smooth + 1) : 1;
    double t0 = now_ms();
    int done = 0;
    dg_result r = DG_OK;
    float res = 0.0f;
    if (prm->adaptive == DG_FLUID3D_ADAPTIVE_DIVERGENCE) {
        r = max_residual(g, &res);
        if (r != DG_OK) return r;
        if (res <= prm->divergence_target) cap = 0;
    }
    while (done < cap && r == DG_OK) {
        int n = block < cap - done ? block : cap - done;
        if (!mg)
            for (int i = 0; i < n && r == DG_OK; i++) r = relax(g, L0, -1.0f);
        else if (g->levels > 1)
            for (int i = 0; i < n && r == DG_OK; i++) r = vcycle(g, 0, prm->multigrid_smooth);
        else
            r = smooth(g, L0, n * (2 * prm->multigrid_smooth + 1));
        done += n;
        if (r != DG_OK) break;
        if (prm->adaptive == DG_FLUID3D_ADAPTIVE_DIVERGENCE) {
            r = max_residual(g, &res);
            if (r == DG_OK && res <= prm->divergence_target) break;
        }
        if (prm->adaptive == DG_FLUID3D_ADAPTIVE_TIME) {
            glFinish();
            if (now_ms() - t0 >= prm->time_budget_ms) break;
        }
    }
    f->stats.pressure_seconds = 1e-3 * (now_ms() - t0);
    f->stats.iterations = done;
    f->stats.pressure_work = done * work;
    return r;
}

static dg_result pass_gradient(g3 *g) {
    g3_level *L = &g->lv[0];
    int v0 = g->vel_cur, v1 = next_of(g, v0, -1);
    USE(g, G3_P_GRAD, L, NULL);
    bind_tex(g, prog, "u_vel", 0, &g->vel[v0]);
    bind_tex(g, prog, "u_p", 1, &L->x[L->cur]);
    draw(g, prog, L, &g->vel[v1], G3_FACES);
    g->vel_cur = v1;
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
static dg_result upload_level_flags(g3 *g, g3_level *L, bool reset_pressure) {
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
    dg_result r = upload(g, L, &L->flag, h);
    if (r != DG_OK || !reset_pressure) return r;
    /* Pressure levels: (0, 0, n, fl) everywhere, so ghosts carry the walls. */
    for (size_t q = 0; q < n; q++) {
        h[4 * q + 3] = h[4 * q];
        h[4 * q + 2] = h[4 * q + 1];
        h[4 * q] = h[4 * q + 1] = 0.0f;
    }
    r = upload(g, L, &L->x[0], h);
    if (r == DG_OK) r = upload(g, L, &L->x[1], h);
    return r;
}

/* Flags of levels 1.. from level 0's (a coarse cell is fluid when any of
 * its children is), uploaded with reset pressure textures. */
static dg_result upload_coarse_flags(g3 *g, unsigned open) {
    dg_result r = DG_OK;
    for (int l = 1; l < g->levels && r == DG_OK; l++) {
        g3_level *F = &g->lv[l - 1], *C = &g->lv[l];
        host_level_flags(C, C->host_fl, open);
        long fsx = F->tw, fsxy = (long)F->tw * F->th, csx = C->tw, csxy = (long)C->tw * C->th;
        for (int K = 1; K <= C->nz; K++)
            for (int J = 1; J <= C->ny; J++)
                for (int I = 1; I <= C->nx; I++) {
                    float any = 0.0f;
                    for (int a = 0; a < 8; a++) {
                        int i = 2 * I - 1 + (a & 1), j = 2 * J - 1 + ((a >> 1) & 1), k = 2 * K - 1 + ((a >> 2) & 1);
                        if (i > F->nx || j > F->ny || k > F->nz) continue;
                        if (F->host_fl[i + (long)j * fsx + (long)k * fsxy] != 0.0f) any = 1.0f;
                    }
                    C->host_fl[I + (long)J * csx + (long)K * csxy] = any;
                }
        r = upload_level_flags(g, C, true);
    }
    return r;
}

/* The multigrid levels' textures, geometry and flags, at the first multigrid solve. */
static dg_result ensure_levels(g3 *g) {
    if (g->levels_ready || g->levels < 2) return DG_OK;
    dg_result r = DG_OK;
    for (int l = 1; l < g->levels && r == DG_OK; l++) {
        g3_level *L = &g->lv[l];
        r = create_tex(g, L, &L->x[0]);
        if (r == DG_OK) r = create_tex(g, L, &L->x[1]);
        if (r == DG_OK) r = create_tex(g, L, &L->r);
        if (r == DG_OK) r = create_tex(g, L, &L->flag);
        if (r == DG_OK) r = level_geometry(g, L);
        if (r == DG_OK) {
            L->host_fl = (float *)calloc((size_t)L->tw * L->th * L->td, sizeof(float));
            if (!L->host_fl) r = dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid3d: out of memory");
        }
    }
    if (r == DG_OK) g->levels_ready = true;
    if (r == DG_OK) r = upload_coarse_flags(g, g->open_faces);
    return r;
}

static dg_result gpu_set_obstacles_impl(dg_fluid3d *f, const uint8_t *solid, const float *velocity) {
    g3 *g = G3(f);
    unsigned open = f->params.open_faces;
    bool open_changed = !g->flags_uploaded || open != g->open_faces;
    g3_level *L0 = &g->lv[0];
    int sx = L0->tw, sy = L0->th;
    long sxy = (long)sx * sy;
    host_level_flags(L0, L0->host_fl, open);
    size_t n = (size_t)L0->tw * L0->th * L0->td;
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
    dg_result r = upload(g, L0, &g->solid, h);
    if (r != DG_OK) return r;
    r = upload_level_flags(g, L0, open_changed);
    if (r == DG_OK && g->levels_ready) r = upload_coarse_flags(g, open);
    if (r != DG_OK) return r;
    g->open_faces = open;
    g->flags_uploaded = true;
    g->solid_cells = solid_cells;
    return DG_OK;
}

/* ------------------------------------------------------------------------ */
/* Engine operations                                                         */

static dg_result gpu_set_obstacles(dg_fluid3d *f, const uint8_t *solid, const float *velocity) {
    g3 *g = G3(f);
    save_state(g);
    dg_result r = gpu_set_obstacles_impl(f, solid, velocity);
    restore_state(g);
    return r;
}

static dg_result gpu_step(dg_fluid3d *f, float dt) {
    g3 *g = G3(f);
    const dg_fluid3d_params *prm = &f->params;
    save_state(g);
    g->draws = 0;
    dg_result r = DG_OK;
    if (!g->flags_uploaded || g->open_faces != prm->open_faces) r = gpu_set_obstacles_impl(f, NULL, NULL);
    if (r == DG_OK) r = pass_advect(g, prm, dt);
    if (r == DG_OK) r = pass_forces(g, prm, dt);
    g3_level *L0 = &g->lv[0];
    if (r == DG_OK) r = pass_divergence(g, &L0->x[1 - L0->cur], prm->cold_start);
    if (r == DG_OK) {
        L0->cur = 1 - L0->cur;
        r = solve_pressure(f);
    }
    if (r == DG_OK) r = pass_gradient(g);
    if (r == DG_OK) r = dgi_gl_check(g->ctx, "dg_fluid3d_step");
    f->stats.passes = g->draws;
    f->stats.solid_cells = g->solid_cells;
    restore_state(g);
    return r;
}

static dg_result gpu_splat(dg_fluid3d *f, const dg_fluid3d_splat_desc *s) {
    /* One splat per call (the front end queues them); both textures. */
    g3 *g = G3(f);
    g3_level *L = &g->lv[0];
    save_state(g);
    dg_result r = DG_OK;
    dgi_program *prog = use(g, G3_P_SPLAT, L, NULL);
    if (!prog) {
        restore_state(g);
        return dg_last_error_code();
    }
    /* The CPU engine's index coordinates: centres at grid x + 0.5. */
    float sp[4] = {s->position.x + 0.5f, s->position.y + 0.5f, s->position.z + 0.5f, s->radius};
    glUniform1f(dgi_uniform(prog, "u_count"), 1.0f);
    glUniform4fv(dgi_uniform(prog, "u_sp"), 1, sp);
    if (s->velocity.x != 0.0f || s->velocity.y != 0.0f || s->velocity.z != 0.0f) {
        float sa[4] = {s->velocity.x, s->velocity.y, s->velocity.z, 0.0f};
        glUniform4fv(dgi_uniform(prog, "u_sa"), 1, sa);
        glUniform1f(dgi_uniform(prog, "u_faces"), 1.0f);
        int v1 = next_of(g, g->vel_cur, -1);
        bind_tex(g, prog, "u_src", 0, &g->vel[g->vel_cur]);
        draw(g, prog, L, &g->vel[v1], G3_FACES);
        g->vel_cur = v1;
    }
    if (s->density != 0.0f || s->temperature != 0.0f || s->fuel != 0.0f) {
        float sa[4] = {s->density, s->temperature, s->fuel, 0.0f};
        glUniform4fv(dgi_uniform(prog, "u_sa"), 1, sa);
        glUniform1f(dgi_uniform(prog, "u_faces"), 0.0f);
        int s1 = next_of(g, g->scal_cur, -1);
        bind_tex(g, prog, "u_src", 0, &g->scal[g->scal_cur]);
        draw(g, prog, L, &g->scal[s1], G3_CELLS);
        g->scal_cur = s1;
    }
    r = dgi_gl_check(g->ctx, "dg_fluid3d_splat");
    restore_state(g);
    return r;
}

/* Read a level-0 texture into g->host (padded RGBA). */
static dg_result read_level0(g3 *g, const g3_tex *t) { return download(g, &g->lv[0], t, g->host); }

static dg_result gpu_read(dg_fluid3d *f, dg_fluid3d_field field, float *out) {
    g3 *g = G3(f);
    g3_level *L = &g->lv[0];
    save_state(g);
    dg_result r = DG_OK;
    if (!g->flags_uploaded) r = gpu_set_obstacles_impl(f, NULL, NULL);
    int ch = 0;
    const g3_tex *t = NULL;
    switch (field) {
    case DG_FLUID3D_VELOCITY:
    case DG_FLUID3D_VELOCITY_FACES: t = &g->vel[g->vel_cur]; break;
    case DG_FLUID3D_PRESSURE: t = &L->x[L->cur]; break;
    case DG_FLUID3D_DENSITY: t = &g->scal[g->scal_cur]; break;
    case DG_FLUID3D_TEMPERATURE: t = &g->scal[g->scal_cur]; ch = 1; break;
    case DG_FLUID3D_FUEL: t = &g->scal[g->scal_cur]; ch = 2; break;
    case DG_FLUID3D_DIVERGENCE:
        if (r == DG_OK) r = pass_divergence(g, &L->r, true);
        t = &L->r;
        ch = 1;
        break;
    case DG_FLUID3D_VORTICITY:
        if (r == DG_OK) r = pass_vorticity(g);
        t = &g->vort;
        break;
    case DG_FLUID3D_OBSTACLE: t = &L->flag; break;
    default: break;
    }
    if (r == DG_OK) r = read_level0(g, t);
    restore_state(g);
    if (r != DG_OK) return r;
    long sx = L->tw, sxy = (long)L->tw * L->th;
    const float *h = g->host;
    size_t e = 0;
    for (int k = 1; k <= f->nz; k++)
        for (int j = 1; j <= f->ny; j++)
            for (int i = 1; i <= f->nx; i++, e++) {
                long q = i + (long)j * sx + (long)k * sxy;
                switch (field) {
                case DG_FLUID3D_VELOCITY:
                    out[3 * e] = 0.5f * (h[4 * q] + h[4 * (q + 1)]);
                    out[3 * e + 1] = 0.5f * (h[4 * q + 1] + h[4 * (q + sx) + 1]);
                    out[3 * e + 2] = 0.5f * (h[4 * q + 2] + h[4 * (q + sxy) + 2]);
                    break;
                case DG_FLUID3D_VELOCITY_FACES:
                    out[3 * e] = h[4 * (q + 1)];
                    out[3 * e + 1] = h[4 * (q + sx) + 1];
                    out[3 * e + 2] = h[4 * (q + sxy) + 2];
                    break;
                case DG_FLUID3D_VORTICITY:
                    for (int c = 0; c < 3; c++) out[3 * e + c] = h[4 * q + c];
                    break;
                case DG_FLUID3D_OBSTACLE: out[e] = 1.0f - h[4 * q]; break;
                default: out[e] = h[4 * q + ch]; break;
                }
            }
    return DG_OK;
}

static dg_result gpu_write(dg_fluid3d *f, dg_fluid3d_field field, const float *data) {
    g3 *g = G3(f);
    g3_level *L = &g->lv[0];
    save_state(g);
    g3_tex *t = field == DG_FLUID3D_VELOCITY || field == DG_FLUID3D_VELOCITY_FACES ? &g->vel[g->vel_cur]
                : field == DG_FLUID3D_PRESSURE                                     ? &L->x[L->cur]
                                                                                   : &g->scal[g->scal_cur];
    int ch = field == DG_FLUID3D_TEMPERATURE ? 1 : (field == DG_FLUID3D_FUEL ? 2 : 0);
    dg_result r = read_level0(g, t);
    if (r != DG_OK) {
        restore_state(g);
        return r;
    }
    long sx = L->tw, sxy = (long)L->tw * L->th;
    float *h = g->host;
    int nx = f->nx, ny = f->ny, nz = f->nz;
    if (field == DG_FLUID3D_VELOCITY) {
#define CEL(i, j, k, m) data[3 * ((size_t)((i) - 1) + (size_t)nx * ((size_t)((j) - 1) + (size_t)ny * (size_t)((k) - 1))) + (m)]
        for (int k = 1; k <= nz + 1; k++)
            for (int j = 1; j <= ny + 1; j++)
                for (int i = 1; i <= nx + 1; i++) {
                    long q = i + (long)j * sx + (long)k * sxy;
                    int ic = i > nx ? nx : i, jc = j > ny ? ny : j, kc = k > nz ? nz : k;
                    if (j <= ny && k <= nz) h[4 * q] = 0.5f * (CEL(i > 1 ? i - 1 : 1, j, k, 0) + CEL(ic, j, k, 0));
                    if (i <= nx && k <= nz) h[4 * q + 1] = 0.5f * (CEL(i, j > 1 ? j - 1 : 1, k, 1) + CEL(i, jc, k, 1));
                    if (i <= nx && j <= ny) h[4 * q + 2] = 0.5f * (CEL(i, j, k > 1 ? k - 1 : 1, 2) + CEL(i, j, kc, 2));
                }
#undef CEL
    } else {
        size_t e = 0;
        for (int k = 1; k <= nz; k++)
            for (int j = 1; j <= ny; j++)
                for (int i = 1; i <= nx; i++, e++) {
                    long q = i + (long)j * sx + (long)k * sxy;
                    if (field == DG_FLUID3D_VELOCITY_FACES) {
                        h[4 * (q + 1)] = data[3 * e];
                        h[4 * (q + sx) + 1] = data[3 * e + 1];
                        h[4 * (q + sxy) + 2] = data[3 * e + 2];
                    } else {
                        h[4 * q + ch] = data[e];
                    }
                }
    }
    r = upload(g, L, t, h);
    restore_state(g);
    return r;
}

static dg_result gpu_clear(dg_fluid3d *f) {
    g3 *g = G3(f);
    save_state(g);
    dg_result r = DG_OK;
    for (int i = 0; i < g->nbuf && r == DG_OK; i++) r = upload(g, &g->lv[0], &g->vel[i], NULL);
    for (int i = 0; i < g->nbuf && r == DG_OK; i++) r = upload(g, &g->lv[0], &g->scal[i], NULL);
    /* Pressure back to zero, its ghosts keeping the walls. */
    if (r == DG_OK && g->flags_uploaded) r = upload_level_flags(g, &g->lv[0], true);
    restore_state(g);
    return r;
}

static dg_result gpu_divergence(dg_fluid3d *f, dg_fluid3d_divergence *out) {
    g3 *g = G3(f);
    g3_level *L = &g->lv[0];
    save_state(g);
    dg_result r = DG_OK;
    if (!g->flags_uploaded) r = gpu_set_obstacles_impl(f, NULL, NULL);
    if (r == DG_OK) r = pass_divergence(g, &L->r, true);
    if (r == DG_OK) r = read_level0(g, &L->r);
    restore_state(g);
    if (r != DG_OK) return r;
    long sx = L->tw, sxy = (long)L->tw * L->th;
    double s2 = 0.0, mx = 0.0;
    long fluid = 0;
    for (int k = 1; k <= f->nz; k++)
        for (int j = 1; j <= f->ny; j++)
            for (int i = 1; i <= f->nx; i++) {
                long q = i + (long)j * sx + (long)k * sxy;
                if (L->host_fl[q] == 0.0f) continue;
                double d = g->host[4 * q + 1];
                s2 += d * d;
                if (d != d) mx = (double)NAN;
                else if (fabs(d) > mx) mx = fabs(d);
                fluid++;
            }
    out->rms = fluid ? (float)sqrt(s2 / (double)fluid) : 0.0f;
    out->max_abs = (float)mx;
    return DG_OK;
}

static dg_result gpu_texture_info(const dg_fluid3d *f, dg_fluid3d_field field, dg_fluid3d_texture_info *out) {
    const g3 *g = G3(f);
    const g3_level *L = &g->lv[0];
    const g3_tex *t = NULL;
    int ch = 0;
    switch (field) {
    case DG_FLUID3D_VELOCITY_FACES: t = &g->vel[g->vel_cur]; break;
    case DG_FLUID3D_PRESSURE: t = &L->x[L->cur]; break;
    case DG_FLUID3D_DENSITY: t = &g->scal[g->scal_cur]; break;
    case DG_FLUID3D_TEMPERATURE: t = &g->scal[g->scal_cur]; ch = 1; break;
    case DG_FLUID3D_FUEL: t = &g->scal[g->scal_cur]; ch = 2; break;
    default:
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_fluid3d_get_texture: field %d is not kept as a texture (use "
                        "VELOCITY_FACES, PRESSURE, DENSITY, TEMPERATURE or FUEL)", (int)field);
    }
    out->gl_name = t->name;
    out->gl_target = g->tex3d ? GL_TEXTURE_3D : GL_TEXTURE_2D;
    out->channel = ch;
    out->atlas_columns = g->tex3d ? 0 : L->cols;
    out->tile_width = L->tw;
    out->tile_height = L->th;
    out->texture_width = g->tex3d ? L->tw : L->aw;
    out->texture_height = g->tex3d ? L->th : L->ah;
    out->texture_depth = g->tex3d ? L->td : 1;
    return DG_OK;
}

static void gpu_info(const dg_fluid3d *f, dg_fluid3d_info *out) {
    const g3 *g = G3(f);
    out->texture_bytes = g->texture_bytes;
    out->minimal_bytes = f->cells * 7 * (g->half ? 2 : 4);
    snprintf(out->path, sizeof out->path, "gpu %s %s %s", g->es3 ? "es3" : "es2", g->tex3d ? "texture3d" : "atlas",
             g->half ? "rgba16f" : "rgba32f");
}

static void gpu_destroy(dg_fluid3d *f) {
    g3 *g = G3(f);
    if (!g) return;
    dgi_ensure_current(g->ctx);
    for (int i = 0; i < 3; i++) {
        delete_tex(&g->vel[i]);
        delete_tex(&g->scal[i]);
    }
    delete_tex(&g->solid);
    delete_tex(&g->vort);
    delete_tex(&g->force);
    for (int l = 0; l < g->levels; l++) {
        g3_level *L = &g->lv[l];
        delete_tex(&L->x[0]);
        delete_tex(&L->x[1]);
        delete_tex(&L->r);
        delete_tex(&L->flag);
        if (L->vbo) glDeleteBuffers(1, &L->vbo);
        free(L->host_fl);
    }
    for (int p = 0; p < G3_P_COUNT; p++)
        if (g->prog_ready[p]) dgi_program_destroy(&g->prog[p]);
    if (g->fbo3d) glDeleteFramebuffers(1, &g->fbo3d);
    free(g->host);
    free(g->host_half);
    free(g);
    f->impl = NULL;
}

static const dgi_fluid3d_ops gpu_ops = {
    gpu_destroy, gpu_set_obstacles, gpu_step, gpu_splat, gpu_read, gpu_write, gpu_clear, gpu_divergence, gpu_texture_info,
    gpu_info,
};

static void level_dims(g3 *g, g3_level *L, int nx, int ny, int nz) {
    L->nx = nx;
    L->ny = ny;
    L->nz = nz;
    L->tw = nx + 2;
    L->th = ny + 2;
    L->td = nz + 2;
    if (!g->tex3d) {
        g3_layout lay = {0};
        atlas_layout(L->tw, L->th, L->td, g->ctx->caps.max_texture_size, &lay);
        L->cols = lay.cols;
        L->aw = lay.aw;
        L->ah = lay.ah;
    }
}

dg_result dgi_fluid3d_gpu_create(dg_fluid3d *f) {
    g3 *g = (g3 *)calloc(1, sizeof *g);
    if (!g) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid3d_create: out of memory");
    f->impl = g;
    f->ops = &gpu_ops;
    g->ctx = f->ctx;
    g->es3 = f->ctx->caps.es3;
    g->tex3d = f->storage == DG_FLUID3D_STORAGE_TEXTURE_3D;
    g->half = f->format == DG_FLUID3D_FORMAT_HALF;
    g->limit = g->half ? G3_HALF_LIMIT : G3_FLOAT_LIMIT;
    if (g->es3) {
        g->internal = g->half ? GL_RGBA16F : GL_RGBA32F;
        g->upload_type = GL_FLOAT;
    } else {
        g->internal = GL_RGBA;
        g->upload_type = GL_HALF_FLOAT_OES;
    }
    g->splats_per_pass = 1;
    if (!g->es3 && !f->ctx->caps.highp_fragment)
        dgi_log(DG_LOG_WARN, "dg_fluid3d_create: the fragment shaders have only mediump floats here; the GPU engine "
                "runs with reduced precision");
    dgi_ensure_current(g->ctx);
    save_state(g);
    dg_result r = DG_OK;
    if (g->tex3d) glGenFramebuffers(1, &g->fbo3d);
    g->layers = 1;
    if (g->tex3d) { /* as many layers per draw as the context writes at once, up to 8 */
        GLint bufs = 1, atts = 1;
        glGetIntegerv(GL_MAX_DRAW_BUFFERS, &bufs);
        glGetIntegerv(GL_MAX_COLOR_ATTACHMENTS, &atts);
        int n = bufs < atts ? bufs : atts;
        g->layers = n > 8 ? 8 : n < 1 ? 1 : n;
        if (dgi_f3_gpu_layers_per_draw > 0 && dgi_f3_gpu_layers_per_draw < g->layers) g->layers = dgi_f3_gpu_layers_per_draw;
    }
    /* Levels as the CPU engine: halve (rounding up) while every axis has 8 cells or more. */
    level_dims(g, &g->lv[0], f->nx, f->ny, f->nz);
    g->levels = 1;
    while (g->levels < G3_MAX_LEVELS) {
        g3_level *F = &g->lv[g->levels - 1];
        if (F->nx < 8 || F->ny < 8 || F->nz < 8) break;
        level_dims(g, &g->lv[g->levels], (F->nx + 1) / 2, (F->ny + 1) / 2, (F->nz + 1) / 2);
        g->levels++;
    }
    size_t host = (size_t)g->lv[0].tw * g->lv[0].th * g->lv[0].td * 4;
    g->host = (float *)malloc(host * sizeof(float));
    if (!g->host) r = dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid3d_create: out of memory");
    g3_level *L0 = &g->lv[0];
    g->nbuf = 2;
    for (int i = 0; i < 2 && r == DG_OK; i++) r = create_tex(g, L0, &g->vel[i]);
    for (int i = 0; i < 2 && r == DG_OK; i++) r = create_tex(g, L0, &g->scal[i]);
    if (r == DG_OK) r = create_tex(g, L0, &g->solid);
    for (int l = 0; l < 1 && r == DG_OK; l++) {
        g3_level *L = &g->lv[l];
        r = create_tex(g, L, &L->x[0]);
        if (r == DG_OK) r = create_tex(g, L, &L->x[1]);
        if (r == DG_OK) r = create_tex(g, L, &L->flag);
        if (r == DG_OK) r = level_geometry(g, L);
        if (r == DG_OK) {
            L->host_fl = (float *)calloc((size_t)L->tw * L->th * L->td, sizeof(float));
            if (!L->host_fl) r = dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid3d_create: out of memory");
        }
    }
    /* The passes every step needs, compiled now so a shader problem shows at creation. */
    int needed[] = {G3_P_ADVECT_VEL, G3_P_ADVECT_SCAL, G3_P_APPLY, G3_P_DIV, G3_P_RELAX, G3_P_GRAD};
    for (size_t i = 0; i < sizeof needed / sizeof needed[0] && r == DG_OK; i++)
        if (!program(g, needed[i])) r = dg_last_error_code();
    if (r == DG_OK) r = gpu_set_obstacles_impl(f, NULL, NULL);
    restore_state(g);
    if (r != DG_OK) {
        gpu_destroy(f);
        return r;
    }
    return DG_OK;
}
