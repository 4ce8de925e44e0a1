/* fluid2d GPU engine: the step of dmgl/fluid2d.h in fragment shaders on
 * the shader backend (ES 2.0 and ES 3.x).
 *
 * Storage: two logical RGBA fields, VP = (u, v, q, fuel) and S = (dye r,
 * g, b, temperature), ping-ponged through a small pool of textures (a pass
 * writes a free texture and frees the one it replaced, so the pool holds
 * the fields plus one scratch texture). Float storage keeps a logical field
 * in one RGBA32F/RGBA16F texture; the FIXED8 path in two RGBA8 textures
 * (x, y and z, w as 16 bits each) and runs one draw per half it writes.
 * Obstacles live in a third texture (velocity, solid) when there are any.
 *
 * Passes per step (Jacobi with N iterations): velocity + forces + fuel (1),
 * ceil(N / 2) Jacobi passes of two sweeps each (the divergence is
 * recomputed from the texels they fetch anyway, so it needs no texture and
 * no pass), gradient subtraction (1), scalars + combustion (1). MacCormack
 * adds one prediction per advected field; the fixed-point path doubles the
 * draws that write both halves.
 *
 * Bands: llvmpipe rasterises 64x64-pixel tiles, one tile per thread, so a
 * grid within one tile (64x64 and smaller) runs every pass on one core.
 * There the field textures hold the grid in B bands of h / B rows side by
 * side (a 64x64 grid as 128x32): the same texels, over B tiles. The
 * shaders map cells to texels (DG_BANDS), and sample bilinearly by hand,
 * since the texture unit would filter across a band's edge. Measured at
 * 64x64 on 2 cores (one run): a 13-fetch pass 0.21 -> 0.15 ms, a one-fetch
 * pass unchanged at 0.11 ms; a 20-sweep step 1.2-1.8x the steps per second
 * (bench: bands_speedup). Obstacles, multigrid levels and the colour
 * target stay plain; GPUs always get one band.
 *
 * Why two sweeps per pass: on llvmpipe a pass costs ~0.1 ms before any
 * work, and a fragment's sweep fetches 5 texels; two fused sweeps fetch 13
 * (the diamond of radius 2) and save a pass. Measured at 64x64 with 20
 * sweeps (ES 3, one run): 1, 2, 3, 4 sweeps per pass gave 4.4, 3.5, 3.7,
 * 4.1 ms per step. On tiled mobile GPUs a pass also costs a tile resolve,
 * and the extra fetches hit the texture cache. */
#include "fluid/fluid2d_gpu.h"
#include "fluid/fluid2d_color.h"

#include "core/context_internal.h"
#include "core/texture_internal.h"
#include "shader/shader_backend.h"

#include <float.h>
#include <stdlib.h>
#include <stdio.h>
#include <string.h>

bool dgi_f2_gpu_force_manual_filter = false;
int dgi_f2_gpu_bands = 0;
dgi_f2_gpu_pass_profile *dgi_f2_gpu_profile = NULL;
int dgi_f2_gpu_fused_sweeps = DGI_F2_FUSED_SWEEPS;

enum {
    PASS_VEL = 0,
    PASS_PREDICT_VEL,
    PASS_JACOBI,
    PASS_GRADIENT,
    PASS_SCALARS,
    PASS_PREDICT_S,
    PASS_COLOR,
    PASS_COPY_OBS,
    PASS_MG_SMOOTH,
    PASS_MG_RESTRICT,
    PASS_MG_PROLONG,
    PASS_COUNT
};
_Static_assert(PASS_COUNT <= DGI_F2_PROFILE_KINDS, "the profile has a slot per pass kind");
static const char *const k_pass_define[PASS_COUNT] = {
    "DG_PASS_VEL",       "DG_PASS_PREDICT_VEL", "DG_PASS_JACOBI",     "DG_PASS_GRADIENT",
    "DG_PASS_SCALARS",   "DG_PASS_PREDICT_S",   "DG_PASS_COLOR",      "DG_PASS_COPY_OBS",
    "DG_PASS_MG_SMOOTH", "DG_PASS_MG_RESTRICT", "DG_PASS_MG_PROLONG"};

/* Variant bits of a program. */
#define V_OBST (1u << 0)
#define V_MC (1u << 1)
#define V_VORT (1u << 2)
#define V_HALF1 (1u << 3) /* fixed: this draw writes z, w */
#define V_HAT_S (1u << 4) /* fixed: the hat texture holds S ranges */
#define V_SPLAT_SHIFT 5   /* 3 bits: splat loop bound 0, 1, 2, 4, 8, 16 */
#define V_FUSED_SHIFT 8   /* 3 bits: Jacobi sweeps per pass, minus 1 */

#define MAX_TEX 48
#define MAX_PROGS 96
#define MAX_LEVELS 16

typedef struct gtex {
    GLuint tex, fbo;
    bool pool;   /* a grid-sized storage texture of the ping-pong pool */
    bool used;
    bool linear; /* current filter */
    size_t bytes;
} gtex;

/* A logical RGBA field: one texture, or (fixed) two halves. */
typedef struct field {
    gtex *h[2];
} field;

typedef struct prog {
    unsigned key;
    dgi_program p;
    unsigned stamp; /* the uniform values were set in this begin_gl ... */
    int sw, sh;     /* ... for this size                              */
} prog;

typedef struct gpu_f2 {
    dg_context *ctx;
    int w, h;
    int bands;                   /* field textures: the grid in `bands` bands of th rows ... */
    int tw, th;                  /* ... side by side: tw = w * bands, th = h / bands */
    bool fixed, hwlin;
    GLint ifmt;
    GLenum fmt, type;
    size_t texel_bytes;          /* bytes per texel of the storage textures */
    gtex tex[MAX_TEX];
    int ntex;
    field vp, s;
    /* Obstacles: static (uploaded) and the mesh layers (two, alternating,
     * so that the last step's stays readable while the next is drawn). */
    gtex *obs_static;
    gtex *obs_dyn[2];
    GLuint dyn_depth[2];
    int dyn_index;
    bool dyn_pending;
    gtex *obs_cur;               /* obstacles of the last (or next) step, NULL = none */
    GLuint mesh_vbo, mesh_ibo;
    /* Multigrid levels 1.. (level 0 is VP): two textures each. */
    int levels;
    int lw[MAX_LEVELS], lh[MAX_LEVELS];
    gtex *lev[MAX_LEVELS][2];
    prog progs[MAX_PROGS];
    int nprog;
    dgi_program mesh_prog;
    bool mesh_ready;
    char *fs;                    /* the fragment source, joined */
    GLuint vbo;
    dg_render_target *color_rt;
    bool color_nearest;
    /* Fixed-point ranges (lo, span) per channel. */
    float vp_lo[4], vp_span[4], s_lo[4], s_span[4], obs_lo[2], obs_span[2];
    int passes;
    int fused;                   /* Jacobi sweeps per pass */
    unsigned stamp;              /* increases with each begin_gl: uniform values are set once per program */
    const dgi_program *cur_prog;
    int cur_vw, cur_vh;
    /* GL state saved around a step. */
    GLint saved_fbo, saved_viewport[4];
    GLboolean saved_blend, saved_depth, saved_cull, saved_scissor;
} gpu_f2;

#define GPU(f) ((gpu_f2 *)(f)->impl)

/* ---- Storage choice ------------------------------------------------------------ */

dg_result dgi_fluid2d_gpu_check(dg_context *ctx, dg_fluid2d_storage storage, dg_fluid2d_storage *resolved,
                                const char *fn) {
    const dg_caps *c = &ctx->caps;
    switch (storage) {
    case DG_FLUID2D_STORAGE_AUTO:
        if (c->float_render && c->float_texture) *resolved = DG_FLUID2D_STORAGE_FLOAT32;
        else if (c->half_float_render && c->half_float_texture) *resolved = DG_FLUID2D_STORAGE_HALF;
        else if (c->highp_fragment) {
            *resolved = DG_FLUID2D_STORAGE_FIXED8;
            dgi_log(DG_LOG_INFO, "%s: no float render target, using the 16-bit fixed-point RGBA8 path", fn);
        } else
            return dgi_fail(DG_ERR_UNSUPPORTED,
                            "%s: the GPU engine needs float or half-float render targets, or highp fragment "
                            "shaders for its fixed-point path; this context has none (use the CPU engine)",
                            fn);
        return DG_OK;
    case DG_FLUID2D_STORAGE_FLOAT32:
        if (!(c->float_render && c->float_texture))
            return dgi_fail(DG_ERR_UNSUPPORTED,
                            "%s: RGBA32F storage needs float colour buffers (ES 3 with EXT_color_buffer_float); "
                            "this %s context has none (try HALF or FIXED8)",
                            fn, dg_profile_name(ctx->profile));
        break;
    case DG_FLUID2D_STORAGE_HALF:
        if (!(c->half_float_render && c->half_float_texture))
            return dgi_fail(DG_ERR_UNSUPPORTED,
                            "%s: RGBA16F storage needs half-float render targets (ES 3, or ES 2 with "
                            "OES_texture_half_float + EXT_color_buffer_half_float); this context has none (try FIXED8)",
                            fn);
        break;
    case DG_FLUID2D_STORAGE_FIXED8:
        if (!c->highp_fragment)
            return dgi_fail(DG_ERR_UNSUPPORTED,
                            "%s: the fixed-point path decodes 16-bit values and needs highp fragment shaders", fn);
        break;
    }
    *resolved = storage;
    return DG_OK;
}

/* ---- Textures ---------------------------------------------------------------- */

static void tex_params(GLenum filter) {
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, (GLint)filter);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, (GLint)filter);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
}

/* A texture of the storage format (or RGBA8 when rgba8) with a framebuffer. */
static gtex *tex_new(gpu_f2 *g, int w, int h, bool rgba8, bool linear) {
    gtex *t = NULL;
    for (int k = 0; k < g->ntex; ++k)
        if (!g->tex[k].tex) {
            t = &g->tex[k];
            break;
        }
    if (!t) {
        if (g->ntex >= MAX_TEX) return NULL;
        t = &g->tex[g->ntex++];
    }
    memset(t, 0, sizeof *t);
    glGenTextures(1, &t->tex);
    glBindTexture(GL_TEXTURE_2D, t->tex);
    tex_params(linear ? GL_LINEAR : GL_NEAREST);
    t->linear = linear;
    if (rgba8) glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, w, h, 0, GL_RGBA, GL_UNSIGNED_BYTE, NULL);
    else glTexImage2D(GL_TEXTURE_2D, 0, g->ifmt, w, h, 0, g->fmt, g->type, NULL);
    glBindTexture(GL_TEXTURE_2D, 0);
    glGenFramebuffers(1, &t->fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, t->fbo);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, t->tex, 0);
    GLenum st = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    t->bytes = (size_t)w * (size_t)h * (rgba8 ? 4 : g->texel_bytes);
    t->used = true;
    if (st != GL_FRAMEBUFFER_COMPLETE) {
        glDeleteFramebuffers(1, &t->fbo);
        glDeleteTextures(1, &t->tex);
        memset(t, 0, sizeof *t);
        return NULL;
    }
    return t;
}

static void tex_delete(gtex *t) {
    if (!t || !t->tex) return;
    glDeleteFramebuffers(1, &t->fbo);
    glDeleteTextures(1, &t->tex);
    memset(t, 0, sizeof *t);
}

/* The pool: grid-sized storage textures; a pass takes a free one. */
static gtex *acquire(gpu_f2 *g) {
    for (int k = 0; k < g->ntex; ++k)
        if (g->tex[k].tex && g->tex[k].pool && !g->tex[k].used) {
            g->tex[k].used = true;
            return &g->tex[k];
        }
    gtex *t = tex_new(g, g->tw, g->th, g->fixed, g->hwlin);
    if (t) t->pool = true;
    return t;
}

static void release(gtex *t) {
    if (t) t->used = false;
}

static size_t texture_bytes(const gpu_f2 *g) {
    size_t b = 0;
    for (int k = 0; k < g->ntex; ++k)
        if (g->tex[k].tex) b += g->tex[k].bytes;
    return b;
}

/* ---- Programs -------------------------------------------------------------------- */

/* Passes that take bilinear samples of the fields (their textures filter
 * linearly while they run, see set_filter). */
static bool linear_pass(int pass) {
    return pass == PASS_VEL || pass == PASS_PREDICT_VEL || pass == PASS_SCALARS || pass == PASS_PREDICT_S;
}

static dgi_program *get_prog(gpu_f2 *g, int pass, unsigned variant) {
    unsigned key = (unsigned)pass | (variant << 8);
    for (int k = 0; k < g->nprog; ++k)
        if (g->progs[k].key == key) return &g->progs[k].p;
    if (g->nprog >= MAX_PROGS) {
        dgi_fail(DG_ERR_STATE, "fluid2d: too many shader variants");
        return NULL;
    }
    char defines[512];
    unsigned sb = (variant >> V_SPLAT_SHIFT) & 7u;
    int nsplat = sb ? 1 << (sb - 1) : 0;
    snprintf(defines, sizeof defines,
             "#define %s 1\n#define DG_MAX_SPLATS %d\n#define DG_NSPLAT %d\n%s%s%s%s%s%s%s#define DG_OUT_HALF %d\n%s",
             k_pass_define[pass], DG_FLUID2D_MAX_SPLATS, nsplat, g->bands > 1 ? "#define DG_BANDS 1\n" : "",
             linear_pass(pass) ? "#define DG_LINEAR_PASS 1\n" : "", g->fixed ? "#define DG_FIXED 1\n" : "",
             g->hwlin ? "#define DG_HWLIN 1\n" : "", (variant & V_OBST) ? "#define DG_OBST 1\n" : "",
             (variant & V_MC) ? "#define DG_MC 1\n" : "", (variant & V_VORT) ? "#define DG_VORT 1\n" : "",
             (variant & V_HALF1) ? 1 : 0, (variant & V_HAT_S) ? "#define DG_HAT_S 1\n" : "");
    char name[64];
    snprintf(name, sizeof name, "fluid2d %s", k_pass_define[pass] + 8);
    if (!g->fs) {
        size_t len = 1;
        for (int k = 0; dgi_f2_fs_parts[k]; ++k) len += strlen(dgi_f2_fs_parts[k]);
        g->fs = malloc(len);
        if (!g->fs) {
            dgi_fail(DG_ERR_OUT_OF_MEMORY, "fluid2d: out of memory");
            return NULL;
        }
        g->fs[0] = '\0';
        for (int k = 0; dgi_f2_fs_parts[k]; ++k) strcat(g->fs, dgi_f2_fs_parts[k]);
    }
    prog *p = &g->progs[g->nprog];
    char *src = g->fs;
    if (pass == PASS_JACOBI) { /* the fused sweeps are generated */
        char *jac = dgi_f2_jacobi_source((int)((variant >> V_FUSED_SHIFT) & 7u) + 1);
        src = jac ? malloc(strlen(g->fs) + strlen(jac) + 1) : NULL;
        if (src) {
            strcpy(src, g->fs);
            strcat(src, jac);
        }
        free(jac);
        if (!src) {
            dgi_fail(DG_ERR_OUT_OF_MEMORY, "fluid2d: out of memory");
            return NULL;
        }
    }
    dg_result built = dgi_program_build(g->ctx, name, dgi_f2_vs, src, defines, &p->p);
    if (src != g->fs) free(src);
    if (built != DG_OK) return NULL;
    p->key = key;
    g->nprog++;
    return &p->p;
}

static void set2(dgi_program *p, const char *n, float x, float y) {
    GLint l = dgi_uniform(p, n);
    if (l >= 0) glUniform2f(l, x, y);
}
static void set4(dgi_program *p, const char *n, const float v[4]) {
    GLint l = dgi_uniform(p, n);
    if (l >= 0) glUniform4fv(l, 1, v);
}
static void set1(dgi_program *p, const char *n, float x) {
    GLint l = dgi_uniform(p, n);
    if (l >= 0) glUniform1f(l, x);
}
static void seti(dgi_program *p, const char *n, int x) {
    GLint l = dgi_uniform(p, n);
    if (l >= 0) glUniform1i(l, x);
}

/* Textures filter linearly only in the passes that take bilinear samples:
 * a fetch at a texel centre through a LINEAR filter still reads four
 * texels, which would make every Jacobi sweep four times the work. */
static void set_filter(gtex *t, bool linear, int unit) {
    if (!t || t->linear == linear) return;
    glActiveTexture(GL_TEXTURE0 + (GLenum)unit);
    glBindTexture(GL_TEXTURE_2D, t->tex);
    GLint f = linear ? GL_LINEAR : GL_NEAREST;
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, f);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, f);
    t->linear = linear;
}

/* Bind a texture to the unit of a sampler the program uses. */
static void tex_unit(dgi_program *p, const char *n, int unit, const gtex *t) {
    if (dgi_uniform(p, n) < 0) return;
    glActiveTexture(GL_TEXTURE0 + (GLenum)unit);
    glBindTexture(GL_TEXTURE_2D, t ? t->tex : 0);
}

static void sampler_unit(dgi_program *p, const char *n, int unit) {
    GLint l = dgi_uniform(p, n);
    if (l >= 0) glUniform1i(l, unit);
}

/* Use p for a draw over a w x h grid (or level) into a vw x vh target;
 * true when its uniform values must be set (the first draw with it since
 * begin_gl, or another size): consecutive Jacobi sweeps then only change
 * the textures and the target. */
static bool use_prog(gpu_f2 *g, dgi_program *p, int w, int h, int vw, int vh) {
    if (g->cur_prog != p) {
        dgi_program_use(p);
        g->cur_prog = p;
    }
    if (g->cur_vw != vw || g->cur_vh != vh) {
        glViewport(0, 0, vw, vh);
        g->cur_vw = vw;
        g->cur_vh = vh;
    }
    for (int k = 0; k < g->nprog; ++k) {
        prog *pr = &g->progs[k];
        if (&pr->p != p) continue;
        if (pr->stamp == g->stamp && pr->sw == w && pr->sh == h) return false;
        pr->stamp = g->stamp;
        pr->sw = w;
        pr->sh = h;
        return true;
    }
    return true;
}

/* Uniforms and textures every pass may use; the pass runs over a w x h
 * grid or level, and field_out says it writes a field texture (banded). */
static void common_uniforms(gpu_f2 *g, const dg_fluid2d *f, dgi_program *p, int w, int h, bool field_out,
                            const field *hat, bool bilinear) {
    const unsigned open = f->params.open_edges;
    if (g->hwlin) {
        set_filter(g->vp.h[0], bilinear, 0);
        set_filter(g->s.h[0], bilinear, 2);
        if (hat) set_filter(hat->h[0], bilinear, 4);
    }
    tex_unit(p, "u_vp0", 0, g->vp.h[0]);
    tex_unit(p, "u_s0", 2, g->s.h[0]);
    if (hat) tex_unit(p, "u_h0", 4, hat->h[0]);
    tex_unit(p, "u_obs", 6, g->obs_cur);
    if (g->fixed) {
        tex_unit(p, "u_vp1", 1, g->vp.h[1]);
        tex_unit(p, "u_s1", 3, g->s.h[1]);
        if (hat) tex_unit(p, "u_h1", 5, hat->h[1]);
    }
    if (!use_prog(g, p, w, h, field_out ? g->tw : w, field_out ? g->th : h)) return;
    set2(p, "u_size", (float)w, (float)h);
    set2(p, "u_inv", 1.0f / (float)w, 1.0f / (float)h);
    if (g->bands > 1) {
        const float band[4] = {(float)g->w, (float)g->th, 1.0f / (float)g->th, 0.0f};
        set4(p, "u_band", band);
        set2(p, "u_tinv", 1.0f / (float)g->tw, 1.0f / (float)g->th);
        set1(p, "u_oband", field_out ? 1.0f / (float)g->w : 0.0f);
    }
    const float edges[4] = {(open & DG_FLUID2D_OPEN_LEFT) ? 0.0f : 1.0f, (open & DG_FLUID2D_OPEN_BOTTOM) ? 0.0f : 1.0f,
                            (open & DG_FLUID2D_OPEN_RIGHT) ? 1.0f : 0.0f, (open & DG_FLUID2D_OPEN_TOP) ? 1.0f : 0.0f};
    const float op[4] = {(open & DG_FLUID2D_OPEN_LEFT) ? 1.0f : 0.0f, (open & DG_FLUID2D_OPEN_RIGHT) ? 1.0f : 0.0f,
                         (open & DG_FLUID2D_OPEN_BOTTOM) ? 1.0f : 0.0f, (open & DG_FLUID2D_OPEN_TOP) ? 1.0f : 0.0f};
    set4(p, "u_edges", edges);
    set4(p, "u_open", op);
    sampler_unit(p, "u_vp0", 0);
    sampler_unit(p, "u_s0", 2);
    sampler_unit(p, "u_h0", 4);
    sampler_unit(p, "u_obs", 6);
    sampler_unit(p, "u_lev", 4);
    sampler_unit(p, "u_coarse", 5);
    if (g->fixed) {
        sampler_unit(p, "u_vp1", 1);
        sampler_unit(p, "u_s1", 3);
        sampler_unit(p, "u_h1", 5);
        set4(p, "u_vp_lo", g->vp_lo);
        set4(p, "u_vp_span", g->vp_span);
        set4(p, "u_s_lo", g->s_lo);
        set4(p, "u_s_span", g->s_span);
        set2(p, "u_obs_lo", g->obs_lo[0], g->obs_lo[1]);
        set2(p, "u_obs_span", g->obs_span[0], g->obs_span[1]);
    }
}

/* The full-screen draw of a pass; with a profile attached (the bench), each
 * pass alone between two glFinish, its time added to its kind. */
static void draw_pass(gpu_f2 *g, int pass) {
    dgi_f2_gpu_pass_profile *pr = dgi_f2_gpu_profile;
    double t0 = 0.0;
    if (pr) {
        glFinish();
        t0 = dg_time_seconds();
    }
    glDrawArrays(GL_TRIANGLES, 0, 3);
    g->passes++;
    if (pr) {
        glFinish();
        pr->ms[pass] += (dg_time_seconds() - t0) * 1000.0;
        pr->count[pass]++;
        pr->name[pass] = k_pass_define[pass] + 8;
    }
}

typedef void (*uniform_fn)(gpu_f2 *g, dg_fluid2d *f, dgi_program *p, const void *arg);

/* Run a pass that replaces logical field *dst (halves: bit 0 x,y; bit 1
 * z,w; float storage writes both at once). */
static dg_result run_pass(gpu_f2 *g, dg_fluid2d *f, int pass, unsigned variant, field *dst, int halves,
                          const field *hat, uniform_fn fn, const void *arg, bool dst_is_s, bool release_old) {
    field out = *dst;
    gtex *fresh[2] = {NULL, NULL};
    int draws = g->fixed ? 2 : 1;
    for (int d = 0; d < draws; ++d) {
        if (g->fixed && !(halves & (1 << d))) continue;
        gtex *t = acquire(g);
        if (!t) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_step: cannot allocate a render target");
        fresh[d] = t;
        dgi_program *p = get_prog(g, pass, variant | (d == 1 ? V_HALF1 : 0u));
        if (!p) {
            release(t);
            if (fresh[0] && d == 1) release(fresh[0]);
            return dg_last_error_code();
        }
        common_uniforms(g, f, p, g->w, g->h, true, hat, linear_pass(pass));
        if (g->fixed) {
            set4(p, "u_out_lo", dst_is_s ? g->s_lo : g->vp_lo);
            set4(p, "u_out_span", dst_is_s ? g->s_span : g->vp_span);
        }
        if (fn) fn(g, f, p, arg);
        glBindFramebuffer(GL_FRAMEBUFFER, t->fbo);
        draw_pass(g, pass);
    }
    if (!g->fixed) {
        if (release_old) release(dst->h[0]);
        out.h[0] = out.h[1] = fresh[0];
    } else {
        for (int d = 0; d < 2; ++d)
            if (fresh[d]) {
                if (release_old) release(dst->h[d]);
                out.h[d] = fresh[d];
            }
    }
    *dst = out;
    return DG_OK;
}

/* ---- GL state around the engine's work ----------------------------------------------- */

static void begin_gl(gpu_f2 *g) {
    dgi_ensure_current(g->ctx);
    g->stamp++;
    g->cur_prog = NULL;
    g->cur_vw = g->cur_vh = 0;
    glGetIntegerv(GL_FRAMEBUFFER_BINDING, &g->saved_fbo);
    glGetIntegerv(GL_VIEWPORT, g->saved_viewport);
    g->saved_blend = glIsEnabled(GL_BLEND);
    g->saved_depth = glIsEnabled(GL_DEPTH_TEST);
    g->saved_cull = glIsEnabled(GL_CULL_FACE);
    g->saved_scissor = glIsEnabled(GL_SCISSOR_TEST);
    glDisable(GL_BLEND);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_CULL_FACE);
    glDisable(GL_SCISSOR_TEST);
    glBindBuffer(GL_ARRAY_BUFFER, g->vbo);
    glVertexAttribPointer(DGI_ATTR_POSITION, 2, GL_FLOAT, GL_FALSE, 0, 0);
    glEnableVertexAttribArray(DGI_ATTR_POSITION);
}

static void end_gl(gpu_f2 *g) {
    glDisableVertexAttribArray(DGI_ATTR_POSITION);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    for (int u = 6; u >= 0; --u) {
        glActiveTexture(GL_TEXTURE0 + (GLenum)u);
        glBindTexture(GL_TEXTURE_2D, 0);
    }
    glUseProgram(0);
    glBindFramebuffer(GL_FRAMEBUFFER, (GLuint)g->saved_fbo);
    glViewport(g->saved_viewport[0], g->saved_viewport[1], g->saved_viewport[2], g->saved_viewport[3]);
    if (g->saved_blend) glEnable(GL_BLEND);
    if (g->saved_depth) glEnable(GL_DEPTH_TEST);
    if (g->saved_cull) glEnable(GL_CULL_FACE);
    if (g->saved_scissor) glEnable(GL_SCISSOR_TEST);
}

/* ---- Read-back and upload --------------------------------------------------------------- */

static void enc16(float v, float lo, float span, uint8_t *hi, uint8_t *lo8) {
    float x = (v - lo) / span;
    x = x < 0.0f ? 0.0f : (x > 1.0f ? 1.0f : x);
    unsigned k = (unsigned)floorf(x * 65534.0f + 0.5f);
    *hi = (uint8_t)(k >> 8);
    *lo8 = (uint8_t)(k & 255u);
}

static float dec16(uint8_t hi, uint8_t lo8, float lo, float span) {
    return lo + span * ((float)(hi * 256u + lo8) / 65534.0f);
}

/* Read one texture as RGBA floats (w*h*4) or bytes. */
static dg_result read_tex(gpu_f2 *g, const gtex *t, int w, int h, float *out_f, uint8_t *out_b) {
    glBindFramebuffer(GL_FRAMEBUFFER, t->fbo);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    if (out_b) {
        glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, out_b);
        return dgi_gl_check_always(g->ctx, "dg_fluid2d_read");
    }
    GLint fmt = GL_RGBA, type = GL_FLOAT;
    if (!dgi_es3(g->ctx)) {
        glGetIntegerv(GL_IMPLEMENTATION_COLOR_READ_FORMAT, &fmt);
        glGetIntegerv(GL_IMPLEMENTATION_COLOR_READ_TYPE, &type);
    }
    size_t n = (size_t)w * (size_t)h * 4;
    if (fmt == GL_RGBA && type == GL_FLOAT) {
        glReadPixels(0, 0, w, h, GL_RGBA, GL_FLOAT, out_f);
    } else if (fmt == GL_RGBA && (type == GL_HALF_FLOAT_OES || type == GL_HALF_FLOAT)) {
        uint16_t *tmp = malloc(n * sizeof(uint16_t));
        if (!tmp) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_read: out of memory");
        glReadPixels(0, 0, w, h, GL_RGBA, (GLenum)type, tmp);
        for (size_t k = 0; k < n; ++k) out_f[k] = dgi_half_to_float(tmp[k]);
        free(tmp);
    } else {
        return dgi_fail(DG_ERR_UNSUPPORTED,
                        "dg_fluid2d_read: the context cannot read float render targets back (read format 0x%x "
                        "type 0x%x)",
                        (unsigned)fmt, (unsigned)type);
    }
    return dgi_gl_check_always(g->ctx, "dg_fluid2d_read");
}

/* Between the banded layout of a field texture (tw x th texels of `size`
 * bytes) and grid order (w x h): band b's rows are grid rows b th ... */
static void unband(const gpu_f2 *g, const void *banded, void *grid, size_t size) {
    const size_t row = (size_t)g->w * size;
    for (int j = 0; j < g->h; ++j) {
        int b = j / g->th, r = j - b * g->th;
        memcpy((char *)grid + (size_t)j * row, (const char *)banded + ((size_t)r * (size_t)g->tw + (size_t)b * (size_t)g->w) * size, row);
    }
}
static void band(const gpu_f2 *g, const void *grid, void *banded, size_t size) {
    const size_t row = (size_t)g->w * size;
    for (int j = 0; j < g->h; ++j) {
        int b = j / g->th, r = j - b * g->th;
        memcpy((char *)banded + ((size_t)r * (size_t)g->tw + (size_t)b * (size_t)g->w) * size, (const char *)grid + (size_t)j * row, row);
    }
}

/* Read a field texture in grid order: w*h RGBA floats or bytes. */
static dg_result read_field_tex(gpu_f2 *g, const gtex *t, float *out_f, uint8_t *out_b) {
    if (g->bands == 1) return read_tex(g, t, g->w, g->h, out_f, out_b);
    const size_t size = out_b ? 4 : 4 * sizeof(float);
    void *tmp = malloc((size_t)g->w * (size_t)g->h * size);
    if (!tmp) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_read: out of memory");
    dg_result r = read_tex(g, t, g->tw, g->th, out_b ? NULL : tmp, out_b ? tmp : NULL);
    if (r == DG_OK) unband(g, tmp, out_b ? (void *)out_b : (void *)out_f, size);
    free(tmp);
    return r;
}

/* Read a logical field as w*h*4 floats (decoded on the fixed path). */
static dg_result read_field(gpu_f2 *g, const field *fl, const float lo[4], const float span[4], float *out) {
    const size_t n = (size_t)g->w * (size_t)g->h;
    if (!g->fixed) return read_field_tex(g, fl->h[0], out, NULL);
    uint8_t *b = malloc(4 * n);
    if (!b) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_read: out of memory");
    for (int half = 0; half < 2; ++half) {
        dg_result r = read_field_tex(g, fl->h[half], NULL, b);
        if (r != DG_OK) {
            free(b);
            return r;
        }
        for (size_t k = 0; k < n; ++k) {
            out[4 * k + 2 * (size_t)half] = dec16(b[4 * k], b[4 * k + 1], lo[2 * half], span[2 * half]);
            out[4 * k + 2 * (size_t)half + 1] = dec16(b[4 * k + 2], b[4 * k + 3], lo[2 * half + 1], span[2 * half + 1]);
        }
    }
    free(b);
    return DG_OK;
}

/* Upload w x h RGBA texels (floats or bytes) in the texture's own order. */
static dg_result upload_tex(gpu_f2 *g, const gtex *t, int w, int h, const float *rgba, const uint8_t *bytes) {
    const size_t n = (size_t)w * (size_t)h * 4;
    glBindTexture(GL_TEXTURE_2D, t->tex);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    if (bytes) {
        glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, bytes);
    } else if (g->type == GL_FLOAT) {
        glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, w, h, GL_RGBA, GL_FLOAT, rgba);
    } else {
        uint16_t *tmp = malloc(n * sizeof(uint16_t));
        if (!tmp) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_write: out of memory");
        for (size_t k = 0; k < n; ++k) tmp[k] = dgi_float_to_half(rgba[k]);
        glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, w, h, GL_RGBA, g->type, tmp);
        free(tmp);
    }
    glBindTexture(GL_TEXTURE_2D, 0);
    return dgi_gl_check_always(g->ctx, "dg_fluid2d_write");
}

/* Upload a field texture from grid order (w*h RGBA floats or bytes). */
static dg_result upload_field_tex(gpu_f2 *g, const gtex *t, const float *rgba, const uint8_t *bytes) {
    if (g->bands == 1) return upload_tex(g, t, g->w, g->h, rgba, bytes);
    const size_t size = bytes ? 4 : 4 * sizeof(float);
    void *tmp = malloc((size_t)g->w * (size_t)g->h * size);
    if (!tmp) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_write: out of memory");
    band(g, bytes ? (const void *)bytes : (const void *)rgba, tmp, size);
    dg_result r = upload_tex(g, t, g->tw, g->th, bytes ? NULL : tmp, bytes ? tmp : NULL);
    free(tmp);
    return r;
}

static dg_result write_field(gpu_f2 *g, const field *fl, const float lo[4], const float span[4], const float *in) {
    if (!g->fixed) return upload_field_tex(g, fl->h[0], in, NULL);
    const size_t n = (size_t)g->w * (size_t)g->h;
    uint8_t *b = malloc(4 * n);
    if (!b) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_write: out of memory");
    dg_result r = DG_OK;
    for (int half = 0; half < 2 && r == DG_OK; ++half) {
        for (size_t k = 0; k < n; ++k) {
            enc16(in[4 * k + 2 * (size_t)half], lo[2 * half], span[2 * half], &b[4 * k], &b[4 * k + 1]);
            enc16(in[4 * k + 2 * (size_t)half + 1], lo[2 * half + 1], span[2 * half + 1], &b[4 * k + 2], &b[4 * k + 3]);
        }
        r = upload_field_tex(g, fl->h[half], NULL, b);
    }
    free(b);
    return r;
}

/* ---- Obstacles --------------------------------------------------------------------- */

static dg_result upload_obstacles(gpu_f2 *g, gtex *t, const uint8_t *solid, const float *vel) {
    const size_t n = (size_t)g->w * (size_t)g->h;
    if (g->fixed) {
        uint8_t *b = calloc(4 * n, 1);
        if (!b) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_set_obstacles: out of memory");
        for (size_t k = 0; k < n; ++k) {
            if (!solid[k]) continue;
            float vx = vel ? vel[2 * k] : 0.0f, vy = vel ? vel[2 * k + 1] : 0.0f;
            /* codes 1..65535: solid with that velocity */
            for (int c = 0; c < 2; ++c) {
                float x = ((c ? vy : vx) - g->obs_lo[c]) / g->obs_span[c];
                x = x < 0.0f ? 0.0f : (x > 1.0f ? 1.0f : x);
                unsigned code = (unsigned)floorf(x * 65534.0f + 0.5f) + 1u;
                b[4 * k + 2 * (size_t)c] = (uint8_t)(code >> 8);
                b[4 * k + 2 * (size_t)c + 1] = (uint8_t)(code & 255u);
            }
        }
        dg_result r = upload_tex(g, t, g->w, g->h, NULL, b);
        free(b);
        return r;
    }
    float *p = calloc(4 * n, sizeof(float));
    if (!p) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_set_obstacles: out of memory");
    for (size_t k = 0; k < n; ++k)
        if (solid[k]) {
            p[4 * k] = vel ? vel[2 * k] : 0.0f;
            p[4 * k + 1] = vel ? vel[2 * k + 1] : 0.0f;
            p[4 * k + 2] = 1.0f;
        }
    dg_result r = upload_tex(g, t, g->w, g->h, p, NULL);
    free(p);
    return r;
}

static dg_result gpu_obstacles_changed(dg_fluid2d *f) {
    gpu_f2 *g = GPU(f);
    dgi_ensure_current(g->ctx);
    if (!f->static_solid) {
        tex_delete(g->obs_static);
        g->obs_static = NULL;
        g->obs_cur = NULL;
        return DG_OK;
    }
    if (!g->obs_static) {
        g->obs_static = tex_new(g, g->w, g->h, g->fixed, false);
        if (!g->obs_static) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_set_obstacles: no texture");
    }
    g->obs_cur = g->obs_static;
    return upload_obstacles(g, g->obs_static, f->static_solid, f->static_vel);
}

static dg_result gpu_inject_mesh(dg_fluid2d *f, const dg_mesh_data *mesh, const dg_mat4 *prev, const dg_mat4 *cur,
                                 float dt) {
    gpu_f2 *g = GPU(f);
    if (!g->ctx->caps.uint_index && mesh->vertex_count > 65535)
        return dgi_fail(DG_ERR_UNSUPPORTED, "dg_fluid2d_inject_mesh: more than 65535 vertices need 32-bit indices");
    begin_gl(g);
    dg_result r = DG_OK;
    if (!g->mesh_ready) {
        char defines[64];
        snprintf(defines, sizeof defines, "%s", g->fixed ? "#define DG_FIXED 1\n" : "");
        r = dgi_program_build(g->ctx, "fluid2d mesh injection", dgi_f2_mesh_vs, dgi_f2_mesh_fs, defines, &g->mesh_prog);
        if (r != DG_OK) goto done;
        g->mesh_ready = true;
        glGenBuffers(1, &g->mesh_vbo);
        glGenBuffers(1, &g->mesh_ibo);
    }
    if (!g->dyn_pending) {
        int idx = g->dyn_index ^ 1;
        if (!g->obs_dyn[idx]) {
            g->obs_dyn[idx] = tex_new(g, g->w, g->h, g->fixed, false);
            if (!g->obs_dyn[idx]) {
                r = dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_inject_mesh: no texture");
                goto done;
            }
            glGenRenderbuffers(1, &g->dyn_depth[idx]);
            glBindRenderbuffer(GL_RENDERBUFFER, g->dyn_depth[idx]);
            glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT16, g->w, g->h);
            glBindFramebuffer(GL_FRAMEBUFFER, g->obs_dyn[idx]->fbo);
            glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, g->dyn_depth[idx]);
            g->obs_dyn[idx]->bytes += (size_t)g->w * (size_t)g->h * 2;
        }
        gtex *t = g->obs_dyn[idx];
        glBindFramebuffer(GL_FRAMEBUFFER, t->fbo);
        glViewport(0, 0, g->w, g->h);
        glClearColor(0.0f, 0.0f, 0.0f, 0.0f);
        glClearDepthf(1.0f);
        glDepthMask(GL_TRUE);
        glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        if (g->obs_static) {
            dgi_program *p = get_prog(g, PASS_COPY_OBS, 0);
            if (!p) {
                r = dg_last_error_code();
                goto done;
            }
            dgi_program_use(p);
            set2(p, "u_inv", 1.0f / (float)g->w, 1.0f / (float)g->h);
            set2(p, "u_size", (float)g->w, (float)g->h);
            sampler_unit(p, "u_src", 0);
            tex_unit(p, "u_src", 0, g->obs_static);
            glDrawArrays(GL_TRIANGLES, 0, 3);
        }
        g->dyn_index = idx;
        g->dyn_pending = true;
    }
    glBindFramebuffer(GL_FRAMEBUFFER, g->obs_dyn[g->dyn_index]->fbo);
    glViewport(0, 0, g->w, g->h);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    dgi_program_use(&g->mesh_prog);
    dgi_set_mat4(&g->mesh_prog, "u_prev", prev);
    dgi_set_mat4(&g->mesh_prog, "u_cur", cur);
    set2(&g->mesh_prog, "u_size", (float)g->w, (float)g->h);
    set1(&g->mesh_prog, "u_inv_dt", 1.0f / dt);
    if (g->fixed) {
        set2(&g->mesh_prog, "u_obs_lo", g->obs_lo[0], g->obs_lo[1]);
        set2(&g->mesh_prog, "u_obs_span", g->obs_span[0], g->obs_span[1]);
    }
    {
        float *pos = malloc((size_t)mesh->vertex_count * 3 * sizeof(float));
        if (!pos) {
            r = dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_inject_mesh: out of memory");
            goto done;
        }
        for (uint32_t k = 0; k < mesh->vertex_count; ++k) memcpy(pos + 3 * k, mesh->vertices[k].position, 12);
        glBindBuffer(GL_ARRAY_BUFFER, g->mesh_vbo);
        glBufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(mesh->vertex_count * 3 * sizeof(float)), pos, GL_STREAM_DRAW);
        free(pos);
        glVertexAttribPointer(DGI_ATTR_POSITION, 3, GL_FLOAT, GL_FALSE, 0, 0);
        glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g->mesh_ibo);
        if (g->ctx->caps.uint_index) {
            glBufferData(GL_ELEMENT_ARRAY_BUFFER, (GLsizeiptr)(mesh->index_count * sizeof(uint32_t)), mesh->indices,
                         GL_STREAM_DRAW);
            dgi_draw_elements(g->ctx, GL_TRIANGLES, (GLsizei)mesh->index_count, GL_UNSIGNED_INT, 0);
        } else {
            uint16_t *i16 = malloc(mesh->index_count * sizeof(uint16_t));
            if (!i16) {
                r = dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_inject_mesh: out of memory");
                goto done;
            }
            for (uint32_t k = 0; k < mesh->index_count; ++k) i16[k] = (uint16_t)mesh->indices[k];
            glBufferData(GL_ELEMENT_ARRAY_BUFFER, (GLsizeiptr)(mesh->index_count * sizeof(uint16_t)), i16,
                         GL_STREAM_DRAW);
            free(i16);
            dgi_draw_elements(g->ctx, GL_TRIANGLES, (GLsizei)mesh->index_count, GL_UNSIGNED_SHORT, 0);
        }
        glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);
    }
    glDisable(GL_DEPTH_TEST);
    r = dgi_gl_check_always(g->ctx, "dg_fluid2d_inject_mesh");
done:
    end_gl(g);
    return r;
}

/* ---- The step ------------------------------------------------------------------------ */

typedef struct vel_args {
    float dt;
} vel_args;

static void splat_uniforms(const dg_fluid2d *f, dgi_program *p, bool scalars) {
    float pos[4 * DG_FLUID2D_MAX_SPLATS], val[4 * DG_FLUID2D_MAX_SPLATS];
    int n = f->splats.count;
    for (int k = 0; k < n; ++k) {
        const dg_fluid2d_splat_desc *s = &f->splats.s[k];
        pos[4 * k] = s->position.x;
        pos[4 * k + 1] = s->position.y;
        pos[4 * k + 2] = 1.0f / (s->radius * s->radius);
        pos[4 * k + 3] = s->fuel;
        if (scalars) {
            val[4 * k] = s->dye.x;
            val[4 * k + 1] = s->dye.y;
            val[4 * k + 2] = s->dye.z;
            val[4 * k + 3] = s->temperature;
        } else {
            val[4 * k] = s->velocity.x;
            val[4 * k + 1] = s->velocity.y;
            val[4 * k + 2] = 0.0f;
            val[4 * k + 3] = 0.0f;
        }
    }
    seti(p, "u_nsplat", n);
    if (n > 0) {
        GLint l = dgi_uniform(p, "u_sp_pos");
        if (l >= 0) glUniform4fv(l, n, pos);
        l = dgi_uniform(p, "u_sp_val");
        if (l >= 0) glUniform4fv(l, n, val);
    }
}

static void vel_uniforms(gpu_f2 *g, dg_fluid2d *f, dgi_program *p, const void *arg) {
    (void)g;
    const vel_args *a = arg;
    const dg_fluid2d_params *pr = &f->params;
    set1(p, "u_dt", a->dt);
    set1(p, "u_kv", dgi_f2_decay(pr->velocity_dissipation, a->dt));
    set1(p, "u_kf", dgi_f2_decay(pr->fuel_dissipation, a->dt));
    set1(p, "u_cold", pr->cold_start ? 1.0f : 0.0f);
    set1(p, "u_eps", pr->vorticity);
    set2(p, "u_grav", pr->gravity.x, pr->gravity.y);
    set2(p, "u_buoy", pr->buoyancy_temperature, pr->buoyancy_density * (1.0f / 3.0f));
    set2(p, "u_burnprev", f->prev_burn_amount, f->prev_ignition);
    splat_uniforms(f, p, false);
}

static void scalar_uniforms(gpu_f2 *g, dg_fluid2d *f, dgi_program *p, const void *arg) {
    (void)g;
    const vel_args *a = arg;
    const dg_fluid2d_params *pr = &f->params;
    set1(p, "u_dt", a->dt);
    set1(p, "u_kd", dgi_f2_decay(pr->dye_dissipation, a->dt));
    set1(p, "u_kt", dgi_f2_decay(pr->temperature_dissipation, a->dt));
    const float burn[4] = {pr->burn_rate > 0.0f ? pr->burn_rate * a->dt : 0.0f, pr->ignition_temperature,
                           pr->burn_heat, 0.0f};
    set4(p, "u_burn", burn);
    GLint l = dgi_uniform(p, "u_smoke");
    if (l >= 0)
        glUniform3f(l, pr->burn_smoke * pr->smoke_color.x, pr->burn_smoke * pr->smoke_color.y,
                    pr->burn_smoke * pr->smoke_color.z);
    splat_uniforms(f, p, true);
}

/* Multigrid --------------------------------------------------------------------------------- */

static dg_result ensure_levels(gpu_f2 *g) {
    if (g->levels) return DG_OK;
    int levels = dgi_f2_mg_levels(g->w, g->h);
    for (int l = 1; l < levels; ++l) {
        g->lw[l] = dgi_f2_level_size(g->w, l);
        g->lh[l] = dgi_f2_level_size(g->h, l);
        for (int k = 0; k < 2; ++k) {
            g->lev[l][k] = tex_new(g, g->lw[l], g->lh[l], false, false);
            if (!g->lev[l][k]) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_step: multigrid level textures");
        }
    }
    g->lw[0] = g->w;
    g->lh[0] = g->h;
    g->levels = levels;
    return DG_OK;
}

/* One multigrid pass on level l (l == 0: VP). For smoothing and
 * prolongation the result replaces the level; restriction writes level
 * l + 1 from level l. */
static dg_result mg_pass(gpu_f2 *g, dg_fluid2d *f, int pass, int l, unsigned variant) {
    dgi_program *p = get_prog(g, pass, variant);
    if (!p) return dg_last_error_code();
    int tl = pass == PASS_MG_RESTRICT ? l + 1 : l; /* target level */
    common_uniforms(g, f, p, g->lw[l], g->lh[l], l == 0 && pass != PASS_MG_RESTRICT, NULL, false);
    set1(p, "u_level0", l == 0 ? 1.0f : 0.0f);
    if (l > 0) tex_unit(p, "u_lev", 4, g->lev[l][0]);
    if (pass == PASS_MG_PROLONG) {
        tex_unit(p, "u_coarse", 5, g->lev[l + 1][0]);
        set2(p, "u_csize", (float)g->lw[l + 1], (float)g->lh[l + 1]);
        set2(p, "u_cinv", 1.0f / (float)g->lw[l + 1], 1.0f / (float)g->lh[l + 1]);
    }
    gtex *target;
    if (tl == 0) {
        target = acquire(g);
        if (!target) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_step: cannot allocate a render target");
    } else {
        target = g->lev[tl][1];
    }
    glBindFramebuffer(GL_FRAMEBUFFER, target->fbo);
    if (tl != l) { /* restriction draws over the coarse level */
        glViewport(0, 0, g->lw[tl], g->lh[tl]);
        g->cur_vw = g->lw[tl];
        g->cur_vh = g->lh[tl];
    }
    draw_pass(g, pass);
    if (tl == 0) {
        release(g->vp.h[0]);
        g->vp.h[0] = g->vp.h[1] = target;
    } else {
        gtex *t = g->lev[tl][0];
        g->lev[tl][0] = g->lev[tl][1];
        g->lev[tl][1] = t;
    }
    return DG_OK;
}

static dg_result mg_vcycle(gpu_f2 *g, dg_fluid2d *f, unsigned variant, int smooth) {
    const int L = g->levels;
    dg_result r = DG_OK;
#define RUN(x)                                                                                                         \
    do {                                                                                                               \
        if ((r = (x)) != DG_OK) return r;                                                                              \
    } while (0)
    if (L == 1) {
        for (int s = 0; s < DGI_F2_COARSE_SWEEPS; ++s) RUN(mg_pass(g, f, PASS_MG_SMOOTH, 0, variant));
        return DG_OK;
    }
    for (int l = 0; l < L - 1; ++l) {
        for (int s = 0; s < smooth; ++s) RUN(mg_pass(g, f, PASS_MG_SMOOTH, l, l == 0 ? variant : 0u));
        RUN(mg_pass(g, f, PASS_MG_RESTRICT, l, l == 0 ? variant : 0u));
    }
    for (int s = 0; s < DGI_F2_COARSE_SWEEPS; ++s) RUN(mg_pass(g, f, PASS_MG_SMOOTH, L - 1, 0u));
    for (int l = L - 2; l >= 0; --l) {
        RUN(mg_pass(g, f, PASS_MG_PROLONG, l, l == 0 ? variant : 0u));
        for (int s = 0; s < smooth; ++s) RUN(mg_pass(g, f, PASS_MG_SMOOTH, l, l == 0 ? variant : 0u));
    }
#undef RUN
    return DG_OK;
}

static int mg_work(const gpu_f2 *g, int smooth) {
    double work = 0.0, scale = 1.0;
    for (int l = 0; l < g->levels - 1; ++l) {
        work += scale * (2.0 * smooth + 2.0);
        scale *= 0.25;
    }
    work += scale * DGI_F2_COARSE_SWEEPS;
    return (int)ceil(work);
}

/* Max |residual| of the pressure equation over fluid cells, from a
 * read-back of VP (the adaptive mode's check). */
static dg_result residual_max(gpu_f2 *g, dg_fluid2d *f, float *out) {
    const int w = g->w, h = g->h;
    const size_t n = (size_t)w * (size_t)h;
    float *vp = malloc(4 * n * sizeof(float)), *solid = calloc(n, sizeof(float));
    if (!vp || !solid) {
        free(vp);
        free(solid);
        return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_step: out of memory");
    }
    dg_result r = read_field(g, &g->vp, g->vp_lo, g->vp_span, vp);
    if (r == DG_OK) r = f->engine->read_solid(f, solid);
    float mx = 0.0f;
    if (r == DG_OK) {
        const unsigned open = f->params.open_edges;
        uint8_t *m = malloc(n);
        if (!m) r = dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_step: out of memory");
        for (size_t k = 0; m && k < n; ++k) m[k] = solid[k] != 0.0f;
        for (int j = 0; m && j < h; ++j)
            for (int i = 0; i < w; ++i) {
                if (dgi_f2_kind(m, w, h, open, i, j) != DGI_F2_FLUID) continue;
                size_t k = (size_t)j * (size_t)w + (size_t)i;
                float div = (vp[4 * k] - (i > 0 ? vp[4 * (k - 1)] : 0.0f)) +
                            (vp[4 * k + 1] - (j > 0 ? vp[4 * (k - (size_t)w) + 1] : 0.0f));
                float sum = 0.0f;
                int cnt = 0;
                const int di[4] = {-1, 1, 0, 0}, dj[4] = {0, 0, -1, 1};
                for (int d = 0; d < 4; ++d) {
                    int ii = i + di[d], jj = j + dj[d];
                    if (dgi_f2_kind(m, w, h, open, ii, jj) == DGI_F2_SOLID) continue;
                    sum += vp[4 * ((size_t)jj * (size_t)w + (size_t)ii) + 2];
                    cnt++;
                }
                float res = div - (sum - (float)cnt * vp[4 * k + 2]);
                mx = fmaxf(mx, fabsf(res));
            }
        free(m);
    }
    free(vp);
    free(solid);
    *out = mx;
    return r;
}

static dg_result gpu_step(dg_fluid2d *f, float dt) {
    gpu_f2 *g = GPU(f);
    const dg_fluid2d_params *p = &f->params;
    bool mg = p->pressure == DG_FLUID2D_PRESSURE_MULTIGRID;
    if (mg && g->fixed)
        return dgi_fail(DG_ERR_UNSUPPORTED,
                        "dg_fluid2d_step: the multigrid solver needs float storage; the FIXED8 path has Jacobi only");
    begin_gl(g);
    g->passes = 0;
    g->obs_cur = g->dyn_pending ? g->obs_dyn[g->dyn_index] : g->obs_static;
    unsigned var = 0;
    if (g->obs_cur) var |= V_OBST;
    bool mc = p->advection == DG_FLUID2D_ADVECT_MACCORMACK;
    /* the advection passes compile the splat loop for the count, rounded up */
    unsigned sbits = 0;
    for (int n = f->splats.count; n > 0 && sbits < 5; n = n > 1 ? (n + 1) / 2 : 0) sbits++;
    const unsigned splat_var = sbits << V_SPLAT_SHIFT;
    vel_args a = {dt};
    dg_result r = DG_OK;
    int iterations = 0, work = 0;
    field hat = {{NULL, NULL}};
    /* 1. velocity and fuel */
    unsigned vvar = var | splat_var | (p->vorticity > 0.0f ? V_VORT : 0u);
    if (mc) {
        hat = g->vp; /* becomes the prediction; VP keeps its textures */
        r = run_pass(g, f, PASS_PREDICT_VEL, var, &hat, 3, NULL, vel_uniforms, &a, false, false);
        if (r != DG_OK) goto done;
        vvar |= V_MC;
    }
    r = run_pass(g, f, PASS_VEL, vvar, &g->vp, 3, mc ? &hat : NULL, vel_uniforms, &a, false, true);
    if (mc) {
        release(hat.h[0]);
        release(hat.h[1]);
    }
    if (r != DG_OK) goto done;
    /* 2. projection */
    {
        int cap = p->iterations;
        int block = p->adaptive ? p->check_interval : cap;
        double t0 = dg_time_seconds();
        if (mg && (r = ensure_levels(g)) != DG_OK) goto done;
        while (iterations < cap) {
            int nb = block < cap - iterations ? block : cap - iterations;
            for (int k = 0; k < nb;) {
                int sweeps = 1;
                if (mg) r = mg_vcycle(g, f, var, p->multigrid_smooth);
                else {
                    sweeps = nb - k < g->fused ? nb - k : g->fused;
                    r = run_pass(g, f, PASS_JACOBI, var | ((unsigned)(sweeps - 1) << V_FUSED_SHIFT), &g->vp, 2, NULL, NULL,
                                 NULL, false, true);
                }
                if (r != DG_OK) goto done;
                k += sweeps;
            }
            iterations += nb;
            work += mg ? nb * mg_work(g, p->multigrid_smooth) : nb;
            if (p->adaptive == DG_FLUID2D_ADAPTIVE_DIVERGENCE) {
                float res = 0.0f;
                r = residual_max(g, f, &res);
                if (r != DG_OK) goto done;
                if (res <= p->divergence_target) break;
            } else if (p->adaptive == DG_FLUID2D_ADAPTIVE_TIME) {
                glFinish();
                if ((dg_time_seconds() - t0) * 1000.0 >= p->time_budget_ms) break;
            }
        }
    }
    r = run_pass(g, f, PASS_GRADIENT, var, &g->vp, 1, NULL, NULL, NULL, false, true);
    if (r != DG_OK) goto done;
    /* 3. scalars */
    if (mc) {
        hat = g->s;
        r = run_pass(g, f, PASS_PREDICT_S, var, &hat, 3, NULL, scalar_uniforms, &a, true, false);
        if (r != DG_OK) goto done;
    }
    r = run_pass(g, f, PASS_SCALARS, var | splat_var | (mc ? V_MC | V_HAT_S : 0u), &g->s, 3, mc ? &hat : NULL,
                 scalar_uniforms, &a,
                 true, true);
    if (mc) {
        release(hat.h[0]);
        release(hat.h[1]);
    }
    if (r != DG_OK) goto done;
    r = dgi_gl_check(g->ctx, "dg_fluid2d_step");
done:
    end_gl(g);
    g->dyn_pending = false;
    f->stats.iterations = iterations;
    f->stats.pressure_work = work;
    f->stats.passes = g->passes;
    return r;
}

/* ---- Fields ------------------------------------------------------------------------------ */

static dg_result gpu_read(dg_fluid2d *f, dg_fluid2d_field field_id, float *out) {
    gpu_f2 *g = GPU(f);
    const size_t n = (size_t)g->w * (size_t)g->h;
    bool from_s = field_id == DG_FLUID2D_DYE || field_id == DG_FLUID2D_TEMPERATURE;
    float *tmp = malloc(4 * n * sizeof(float));
    if (!tmp) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_read: out of memory");
    dgi_ensure_current(g->ctx);
    GLint fbo;
    glGetIntegerv(GL_FRAMEBUFFER_BINDING, &fbo);
    dg_result r = from_s ? read_field(g, &g->s, g->s_lo, g->s_span, tmp) : read_field(g, &g->vp, g->vp_lo, g->vp_span, tmp);
    glBindFramebuffer(GL_FRAMEBUFFER, (GLuint)fbo);
    if (r == DG_OK) {
        for (size_t k = 0; k < n; ++k) {
            const float *t = tmp + 4 * k;
            switch (field_id) {
            case DG_FLUID2D_VELOCITY_FACES:
                out[2 * k] = t[0];
                out[2 * k + 1] = t[1];
                break;
            case DG_FLUID2D_PRESSURE: out[k] = t[2]; break;
            case DG_FLUID2D_FUEL: out[k] = t[3]; break;
            case DG_FLUID2D_DYE:
                out[3 * k] = t[0];
                out[3 * k + 1] = t[1];
                out[3 * k + 2] = t[2];
                break;
            case DG_FLUID2D_TEMPERATURE: out[k] = t[3]; break;
            default: break;
            }
        }
    }
    free(tmp);
    return r;
}

static dg_result gpu_write(dg_fluid2d *f, dg_fluid2d_field field_id, const float *data) {
    gpu_f2 *g = GPU(f);
    const size_t n = (size_t)g->w * (size_t)g->h;
    bool to_s = field_id == DG_FLUID2D_DYE || field_id == DG_FLUID2D_TEMPERATURE;
    float *tmp = malloc(4 * n * sizeof(float));
    if (!tmp) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_write: out of memory");
    dgi_ensure_current(g->ctx);
    GLint fbo;
    glGetIntegerv(GL_FRAMEBUFFER_BINDING, &fbo);
    field *fl = to_s ? &g->s : &g->vp;
    const float *lo = to_s ? g->s_lo : g->vp_lo, *span = to_s ? g->s_span : g->vp_span;
    dg_result r = read_field(g, fl, lo, span, tmp);
    if (r == DG_OK) {
        for (size_t k = 0; k < n; ++k) {
            float *t = tmp + 4 * k;
            switch (field_id) {
            case DG_FLUID2D_VELOCITY_FACES:
                t[0] = data[2 * k];
                t[1] = data[2 * k + 1];
                break;
            case DG_FLUID2D_PRESSURE: t[2] = data[k]; break;
            case DG_FLUID2D_FUEL: t[3] = data[k]; break;
            case DG_FLUID2D_DYE:
                t[0] = data[3 * k];
                t[1] = data[3 * k + 1];
                t[2] = data[3 * k + 2];
                break;
            case DG_FLUID2D_TEMPERATURE: t[3] = data[k]; break;
            default: break;
            }
        }
        r = write_field(g, fl, lo, span, tmp);
    }
    glBindFramebuffer(GL_FRAMEBUFFER, (GLuint)fbo);
    free(tmp);
    return r;
}

static dg_result gpu_clear(dg_fluid2d *f) {
    gpu_f2 *g = GPU(f);
    const size_t n = (size_t)g->w * (size_t)g->h;
    float *z = calloc(4 * n, sizeof(float));
    if (!z) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_clear: out of memory");
    dgi_ensure_current(g->ctx);
    dg_result r = write_field(g, &g->vp, g->vp_lo, g->vp_span, z);
    if (r == DG_OK) r = write_field(g, &g->s, g->s_lo, g->s_span, z);
    free(z);
    return r;
}

static dg_result gpu_read_solid(dg_fluid2d *f, float *out) {
    gpu_f2 *g = GPU(f);
    const size_t n = (size_t)g->w * (size_t)g->h;
    if (!g->obs_cur) {
        memset(out, 0, n * sizeof(float));
        return DG_OK;
    }
    dgi_ensure_current(g->ctx);
    GLint fbo;
    glGetIntegerv(GL_FRAMEBUFFER_BINDING, &fbo);
    dg_result r;
    if (g->fixed) {
        uint8_t *b = malloc(4 * n);
        if (!b) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_read: out of memory");
        r = read_tex(g, g->obs_cur, g->w, g->h, NULL, b);
        for (size_t k = 0; r == DG_OK && k < n; ++k) out[k] = (b[4 * k] | b[4 * k + 1]) ? 1.0f : 0.0f;
        free(b);
    } else {
        float *t = malloc(4 * n * sizeof(float));
        if (!t) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_read: out of memory");
        r = read_tex(g, g->obs_cur, g->w, g->h, t, NULL);
        for (size_t k = 0; r == DG_OK && k < n; ++k) out[k] = t[4 * k + 2] > 0.5f ? 1.0f : 0.0f;
        free(t);
    }
    glBindFramebuffer(GL_FRAMEBUFFER, (GLuint)fbo);
    return r;
}

static dg_result gpu_measure_divergence(dg_fluid2d *f, dg_fluid2d_divergence *out) {
    const size_t n = (size_t)f->w * (size_t)f->h;
    float *d = malloc(n * sizeof(float)), *solid = malloc(n * sizeof(float));
    if (!d || !solid) {
        free(d);
        free(solid);
        return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_measure_divergence: out of memory");
    }
    dg_result r = dg_fluid2d_read(f, DG_FLUID2D_DIVERGENCE, d, n);
    if (r == DG_OK) r = gpu_read_solid(f, solid);
    double sum = 0.0;
    float mx = 0.0f;
    long cells = 0;
    if (r == DG_OK) {
        uint8_t *m = malloc(n);
        if (!m) r = dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_measure_divergence: out of memory");
        for (size_t k = 0; m && k < n; ++k) m[k] = solid[k] != 0.0f;
        for (int j = 0; m && j < f->h; ++j)
            for (int i = 0; i < f->w; ++i) {
                if (dgi_f2_kind(m, f->w, f->h, f->params.open_edges, i, j) != DGI_F2_FLUID) continue;
                float v = d[(size_t)j * (size_t)f->w + (size_t)i];
                sum += (double)v * (double)v;
                mx = fmaxf(mx, fabsf(v));
                cells++;
            }
        free(m);
    }
    out->rms = cells ? (float)sqrt(sum / (double)cells) : 0.0f;
    out->max_abs = mx;
    free(d);
    free(solid);
    return r;
}

/* ---- Rendering: a colour pass at grid resolution, then the textured draw ----------------- */

static void color_uniforms(gpu_f2 *g, dg_fluid2d *f, dgi_program *p, const dg_fluid2d_render_desc *d) {
    (void)g;
    seti(p, "u_view", (int)d->view);
    const float rp[4] = {d->density_scale, d->fire_intensity, d->fire_temperature, d->shade ? 1.0f : 0.0f};
    set4(p, "u_rp", rp);
    set2(p, "u_rs", d->velocity_scale, d->pressure_scale);
    set1(p, "u_fire", f->params.burn_rate > 0.0f ? 1.0f : 0.0f);
}

static dg_result gpu_render(dg_fluid2d *f, const dg_fluid2d_render_desc *d, const int vp[4]) {
    gpu_f2 *g = GPU(f);
    if (g->color_rt && g->color_nearest != d->nearest) {
        dg_render_target_destroy(g->color_rt);
        g->color_rt = NULL;
    }
    if (!g->color_rt) {
        dg_render_target_desc rd;
        memset(&rd, 0, sizeof rd);
        rd.width = g->w;
        rd.height = g->h;
        rd.color_format = DG_FORMAT_RGBA8;
        rd.no_depth = true;
        rd.filter = d->nearest ? DG_FILTER_NEAREST : DG_FILTER_LINEAR;
        rd.wrap = DG_WRAP_CLAMP;
        GLint fbo; /* the GL binding: the engine binds its own targets behind the context's record */
        glGetIntegerv(GL_FRAMEBUFFER_BINDING, &fbo);
        dg_result r = dg_render_target_create(g->ctx, &rd, &g->color_rt); /* restores the context's record */
        glBindFramebuffer(GL_FRAMEBUFFER, (GLuint)fbo);
        if (r != DG_OK) return r;
        g->color_nearest = d->nearest;
    }
    begin_gl(g);
    dgi_program *p = get_prog(g, PASS_COLOR, g->obs_cur ? V_OBST : 0u);
    dg_result r = p ? DG_OK : dg_last_error_code();
    if (p) {
        common_uniforms(g, f, p, g->w, g->h, false, NULL, false);
        color_uniforms(g, f, p, d);
        glBindFramebuffer(GL_FRAMEBUFFER, g->color_rt->fbo);
        glDrawArrays(GL_TRIANGLES, 0, 3);
    }
    end_gl(g);
    if (r != DG_OK) return r;
    return dgi_f2_draw_texture(g->ctx, dg_render_target_texture(g->color_rt), d, vp);
}

static void gpu_info(const dg_fluid2d *f, dg_fluid2d_info *out) {
    const gpu_f2 *g = GPU(f);
    size_t bpv = g->fixed ? 2 : (g->type == GL_FLOAT ? 4 : 2);
    out->threads = 1;
    out->manual_filtering = !g->hwlin;
    out->texture_bytes = texture_bytes(g);
    out->minimal_bytes = (size_t)g->w * (size_t)g->h * bpv * (8 + (g->obs_cur ? 3 : 0));
    if (g->bands > 1)
        snprintf(out->path, sizeof out->path, "gpu %s %s %s, %d bands", dg_profile_name(g->ctx->profile),
                 dg_fluid2d_storage_name(f->desc.storage), g->hwlin ? "linear" : "manual bilinear", g->bands);
    else
        snprintf(out->path, sizeof out->path, "gpu %s %s %s", dg_profile_name(g->ctx->profile),
                 dg_fluid2d_storage_name(f->desc.storage), g->hwlin ? "linear" : "manual bilinear");
}

static void gpu_destroy(dg_fluid2d *f) {
    gpu_f2 *g = GPU(f);
    if (!g) return;
    dgi_ensure_current(g->ctx);
    for (int k = 0; k < g->ntex; ++k) tex_delete(&g->tex[k]);
    for (int k = 0; k < 2; ++k)
        if (g->dyn_depth[k]) glDeleteRenderbuffers(1, &g->dyn_depth[k]);
    for (int k = 0; k < g->nprog; ++k) dgi_program_destroy(&g->progs[k].p);
    if (g->mesh_ready) {
        dgi_program_destroy(&g->mesh_prog);
        glDeleteBuffers(1, &g->mesh_vbo);
        glDeleteBuffers(1, &g->mesh_ibo);
    }
    if (g->vbo) glDeleteBuffers(1, &g->vbo);
    dg_render_target_destroy(g->color_rt);
    free(g->fs);
    free(g);
    f->impl = NULL;
}

static const dgi_fluid2d_engine gpu_engine = {
    "gpu",           gpu_destroy,    gpu_step,               gpu_read,   gpu_write, gpu_clear, gpu_obstacles_changed,
    gpu_inject_mesh, gpu_read_solid, gpu_measure_divergence, gpu_render, gpu_info,
};

/* Bands of a w x h grid: enough for its field textures to cover as many
 * llvmpipe tiles as the rasteriser has threads, when the grid alone covers
 * fewer; whole rows per band, at least 4; 1 elsewhere (and on GPUs). */
static int choose_bands(const dg_context *ctx, int w, int h) {
    const int max = ctx->caps.max_texture_size;
    if (dgi_f2_gpu_bands > 0) {
        int b = dgi_f2_gpu_bands;
        return (h % b == 0 && (long)w * b <= max) ? b : 1;
    }
    if (!ctx->quirks.band_small_fluid_grids) return 1;
    const int tile = ctx->quirks.raster_tile, threads = ctx->quirks.raster_threads;
    if (tile <= 0 || threads < 2) return 1;
#define TILES(x, y) ((((x) + tile - 1) / tile) * (((y) + tile - 1) / tile))
    int best = 1, most = TILES(w, h);
    for (int b = 2; b <= 16 && most < threads; b *= 2) {
        if (h % b != 0 || h / b < 4 || (long)w * b > max) break;
        if (TILES(w * b, h / b) > most) { /* only bands that add tiles pay for their mapping */
            best = b;
            most = TILES(w * b, h / b);
        }
    }
#undef TILES
    return best;
}

dg_result dgi_fluid2d_gpu_init(dg_fluid2d *f) {
    static const char *fn = "dg_fluid2d_create";
    gpu_f2 *g = dgi_calloc(1, sizeof *g);
    if (!g) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory", fn);
    dg_context *ctx = f->ctx;
    g->ctx = ctx;
    g->w = f->w;
    g->h = f->h;
    g->bands = choose_bands(ctx, f->w, f->h);
    g->tw = g->w * g->bands;
    g->th = g->h / g->bands;
    g->fixed = f->desc.storage == DG_FLUID2D_STORAGE_FIXED8;
    g->fused = dgi_f2_gpu_fused_sweeps >= 1 && dgi_f2_gpu_fused_sweeps <= DGI_F2_MAX_FUSED ? dgi_f2_gpu_fused_sweeps
                                                                                         : DGI_F2_FUSED_SWEEPS;
    dg_result r = DG_OK;
    if (g->fixed) {
        g->ifmt = GL_RGBA;
        g->fmt = GL_RGBA;
        g->type = GL_UNSIGNED_BYTE;
        g->texel_bytes = 4;
        g->hwlin = false;
    } else {
        bool f32 = f->desc.storage == DG_FLUID2D_STORAGE_FLOAT32;
        r = dgi_texture_gl_format(ctx, f32 ? DG_FORMAT_RGBA32F : DG_FORMAT_RGBA16F, &g->ifmt, &g->fmt, &g->type);
        if (r != DG_OK) {
            free(g);
            return r;
        }
        g->texel_bytes = f32 ? 16 : 8;
        g->hwlin = (f32 ? ctx->caps.float_linear : ctx->caps.half_float_linear) && !dgi_f2_gpu_force_manual_filter &&
                   g->bands == 1;
    }
    const dg_fluid2d_fixed_ranges *fr = &f->desc.fixed_ranges;
    const float vp_lo[4] = {-fr->velocity, -fr->velocity, -fr->pressure, 0.0f};
    const float vp_span[4] = {2 * fr->velocity, 2 * fr->velocity, 2 * fr->pressure, fr->scalar};
    const float s_lo[4] = {0.0f, 0.0f, 0.0f, -fr->scalar};
    const float s_span[4] = {fr->scalar, fr->scalar, fr->scalar, 2 * fr->scalar};
    memcpy(g->vp_lo, vp_lo, sizeof vp_lo);
    memcpy(g->vp_span, vp_span, sizeof vp_span);
    memcpy(g->s_lo, s_lo, sizeof s_lo);
    memcpy(g->s_span, s_span, sizeof s_span);
    g->obs_lo[0] = g->obs_lo[1] = -fr->velocity;
    g->obs_span[0] = g->obs_span[1] = 2 * fr->velocity;
    f->impl = g;
    f->engine = &gpu_engine;
    dgi_ensure_current(ctx);
    while (glGetError() != GL_NO_ERROR) {
    }
    GLint fbo;
    glGetIntegerv(GL_FRAMEBUFFER_BINDING, &fbo);
    const int halves = g->fixed ? 2 : 1;
    for (int k = 0; k < halves && r == DG_OK; ++k) {
        g->vp.h[k] = acquire(g);
        g->s.h[k] = acquire(g);
        if (!g->vp.h[k] || !g->s.h[k])
            r = dgi_fail(DG_ERR_UNSUPPORTED,
                         "%s: cannot create %s render targets of %d x %d on this context (framebuffer incomplete)", fn,
                         dg_fluid2d_storage_name(f->desc.storage), g->w, g->h);
    }
    if (!g->fixed) {
        g->vp.h[1] = g->vp.h[0];
        g->s.h[1] = g->s.h[0];
    }
    if (r == DG_OK) {
        static const float tri[6] = {-1, -1, 3, -1, -1, 3};
        glGenBuffers(1, &g->vbo);
        glBindBuffer(GL_ARRAY_BUFFER, g->vbo);
        glBufferData(GL_ARRAY_BUFFER, sizeof tri, tri, GL_STATIC_DRAW);
        glBindBuffer(GL_ARRAY_BUFFER, 0);
        r = gpu_clear(f);
    }
    /* Compile the core passes now, so that a context that cannot run them
     * fails here with the compiler's message. */
    if (r == DG_OK && (!get_prog(g, PASS_VEL, 0) || !get_prog(g, PASS_JACOBI, 0) ||
                       !get_prog(g, PASS_GRADIENT, 0) || !get_prog(g, PASS_SCALARS, 0)))
        r = dg_last_error_code();
    glBindFramebuffer(GL_FRAMEBUFFER, (GLuint)fbo);
    if (r == DG_OK) r = dgi_gl_check_always(ctx, fn);
    if (r != DG_OK) {
        gpu_destroy(f);
        f->engine = NULL;
        return r;
    }
    return DG_OK;
}
