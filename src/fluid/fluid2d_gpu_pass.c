/* fluid2d GPU engine: its storage textures, the shader programs of each
 * pass and variant, uniforms, one pass (a full-screen triangle into a
 * pool texture) and the GL state saved around the engine's work. */
#include "fluid/fluid2d_gpu_internal.h"

#include "dgi_shaders.h"

#include <float.h>
#include <stdlib.h>
#include <stdio.h>
#include <string.h>

const char *const dgi_f2_gpu_pass_define[PASS_COUNT] = {
    "DG_PASS_VEL",       "DG_PASS_PREDICT_VEL", "DG_PASS_JACOBI",     "DG_PASS_GRADIENT",
    "DG_PASS_SCALARS",   "DG_PASS_PREDICT_S",   "DG_PASS_COLOR",      "DG_PASS_COPY_OBS",
    "DG_PASS_MG_SMOOTH", "DG_PASS_MG_RESTRICT", "DG_PASS_MG_PROLONG", "DG_PASS_BURN"};

/* ---- Textures ---------------------------------------------------------------- */

static void tex_params(GLenum filter) {
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, (GLint)filter);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, (GLint)filter);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
}

/* A texture of the storage format (or RGBA8 when rgba8) with a framebuffer. */
gtex *dgi_f2_gpu_tex_new(gpu_f2 *g, int w, int h, bool rgba8, bool linear) {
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

void dgi_f2_gpu_tex_delete(gtex *t) {
    if (!t || !t->tex) return;
    glDeleteFramebuffers(1, &t->fbo);
    glDeleteTextures(1, &t->tex);
    memset(t, 0, sizeof *t);
}

/* The pool: grid-sized storage textures; a pass takes a free one. */
gtex *dgi_f2_gpu_acquire(gpu_f2 *g) {
    for (int k = 0; k < g->ntex; ++k)
        if (g->tex[k].tex && g->tex[k].pool && !g->tex[k].used) {
            g->tex[k].used = true;
            return &g->tex[k];
        }
    gtex *t = dgi_f2_gpu_tex_new(g, g->tw, g->th, g->fixed, g->hwlin);
    if (t) t->pool = true;
    return t;
}

void dgi_f2_gpu_release(gtex *t) {
    if (t) t->used = false;
}

size_t dgi_f2_gpu_texture_bytes(const gpu_f2 *g) {
    size_t b = 0;
    for (int k = 0; k < g->ntex; ++k)
        if (g->tex[k].tex) b += g->tex[k].bytes;
    return b;
}

/* ---- Programs -------------------------------------------------------------------- */

/* Passes that take bilinear samples of the fields (their textures filter
 * linearly while they run, see set_filter). */
bool dgi_f2_gpu_linear_pass(int pass) {
    return pass == PASS_VEL || pass == PASS_PREDICT_VEL || pass == PASS_SCALARS || pass == PASS_PREDICT_S;
}

dgi_program *dgi_f2_gpu_get_prog(gpu_f2 *g, int pass, unsigned variant) {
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
             "#define %s 1\n#define DG_MAX_SPLATS %d\n#define DG_NSPLAT %d\n%s%s%s%s%s%s%s#define DG_OUT_HALF %d\n%s%s%s",
             dgi_f2_gpu_pass_define[pass], DG_FLUID2D_MAX_SPLATS, nsplat, g->bands > 1 ? "#define DG_BANDS 1\n" : "",
             dgi_f2_gpu_linear_pass(pass) ? "#define DG_LINEAR_PASS 1\n" : "", g->fixed ? "#define DG_FIXED 1\n" : "",
             g->hwlin ? "#define DG_HWLIN 1\n" : "", (variant & V_OBST) ? "#define DG_OBST 1\n" : "",
             (variant & V_MC) ? "#define DG_MC 1\n" : "", (variant & V_VORT) ? "#define DG_VORT 1\n" : "",
             (variant & V_HALF1) ? 1 : 0, (variant & V_HAT_S) ? "#define DG_HAT_S 1\n" : "",
             !g->fixed && g->type != GL_FLOAT ? "#define DG_HALF 1\n" : "",
             (variant & V_INFLOW) ? "#define DG_INFLOW 1\n" : "");
    char name[64];
    snprintf(name, sizeof name, "fluid2d %s", dgi_f2_gpu_pass_define[pass] + 8);
    prog *p = &g->progs[g->nprog];
    char *jac = NULL; /* the Jacobi pass's fused sweeps are generated, a second piece */
    if (pass == PASS_JACOBI && !(jac = dgi_f2_jacobi_source((int)((variant >> V_FUSED_SHIFT) & 7u) + 1))) {
        dgi_fail(DG_ERR_OUT_OF_MEMORY, "fluid2d: out of memory");
        return NULL;
    }
    dg_result built = dgi_program_build_parts(g->ctx, name, DGI_GLSL(dgi_shader_f2_fullscreen_vert),
                                              DGI_GLSL(dgi_shader_f2_passes_glsl, jac), defines, &p->p);
    dgi_free(jac);
    if (built != DG_OK) return NULL;
    p->key = key;
    g->nprog++;
    return &p->p;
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
void dgi_f2_gpu_tex_unit(dgi_program *p, const char *n, int unit, const gtex *t) {
    if (dgi_uniform(p, n) < 0) return;
    glActiveTexture(GL_TEXTURE0 + (GLenum)unit);
    glBindTexture(GL_TEXTURE_2D, t ? t->tex : 0);
}

void dgi_f2_gpu_sampler_unit(dgi_program *p, const char *n, int unit) {
    GLint l = dgi_uniform(p, n);
    if (l >= 0) glUniform1i(l, unit);
}

/* Use p for a draw over a w x h grid (or level) into a vw x vh target;
 * true when its uniform values must be set (the first draw with it since
 * dgi_f2_gpu_begin_gl, or another size): consecutive Jacobi sweeps then only change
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
void dgi_f2_gpu_common_uniforms(gpu_f2 *g, const dg_fluid2d *f, dgi_program *p, int w, int h, bool field_out,
                            const field *hat, bool bilinear) {
    const unsigned open = f->params.open_edges;
    if (g->hwlin) {
        set_filter(g->vp.h[0], bilinear, 0);
        set_filter(g->s.h[0], bilinear, 2);
        if (hat) set_filter(hat->h[0], bilinear, 4);
    }
    dgi_f2_gpu_tex_unit(p, "u_vp0", 0, g->vp.h[0]);
    dgi_f2_gpu_tex_unit(p, "u_s0", 2, g->s.h[0]);
    if (hat) dgi_f2_gpu_tex_unit(p, "u_h0", 4, hat->h[0]);
    dgi_f2_gpu_tex_unit(p, "u_obs", 6, g->obs_cur);
    if (g->fixed) {
        dgi_f2_gpu_tex_unit(p, "u_vp1", 1, g->vp.h[1]);
        dgi_f2_gpu_tex_unit(p, "u_s1", 3, g->s.h[1]);
        if (hat) dgi_f2_gpu_tex_unit(p, "u_h1", 5, hat->h[1]);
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
    if (dgi_f2_any_inflow(&f->params)) {
        const dg_fluid2d_params *prm = &f->params;
        float ghost[DG_FLUID2D_EDGE_COUNT][4];
        unsigned gm = dgi_f2_ghosts(prm, ghost);
        const float face[4] = {dgi_f2_inflow_face(prm, 0), dgi_f2_inflow_face(prm, 2), dgi_f2_inflow_face(prm, 1),
                               dgi_f2_inflow_face(prm, 3)};
        float mask[4], dye[4], temp[4];
        for (int e = 0; e < DG_FLUID2D_EDGE_COUNT; ++e) {
            mask[e] = (gm & (1u << e)) ? 1.0f : 0.0f;
            dye[e] = ghost[e][0];
            temp[e] = ghost[e][3];
        }
        set4(p, "u_in_face", face);
        set4(p, "u_in_mask", mask);
        set4(p, "u_in_dye", dye);
        set4(p, "u_in_temp", temp);
    }
    dgi_f2_gpu_sampler_unit(p, "u_vp0", 0);
    dgi_f2_gpu_sampler_unit(p, "u_s0", 2);
    dgi_f2_gpu_sampler_unit(p, "u_h0", 4);
    dgi_f2_gpu_sampler_unit(p, "u_obs", 6);
    dgi_f2_gpu_sampler_unit(p, "u_lev", 4);
    dgi_f2_gpu_sampler_unit(p, "u_coarse", 5);
    if (g->fixed) {
        dgi_f2_gpu_sampler_unit(p, "u_vp1", 1);
        dgi_f2_gpu_sampler_unit(p, "u_s1", 3);
        dgi_f2_gpu_sampler_unit(p, "u_h1", 5);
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
void dgi_f2_gpu_draw_pass(gpu_f2 *g, int pass) {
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
        pr->name[pass] = dgi_f2_gpu_pass_define[pass] + 8;
    }
}

/* Run a pass that replaces logical field *dst (halves: bit 0 x,y; bit 1
 * z,w; float storage writes both at once). */
dg_result dgi_f2_gpu_run_pass(gpu_f2 *g, dg_fluid2d *f, int pass, unsigned variant, field *dst, int halves,
                          const field *hat, uniform_fn fn, const void *arg, bool dst_is_s, bool release_old) {
    field out = *dst;
    gtex *fresh[2] = {NULL, NULL};
    int draws = g->fixed ? 2 : 1;
    for (int d = 0; d < draws; ++d) {
        if (g->fixed && !(halves & (1 << d))) continue;
        gtex *t = dgi_f2_gpu_acquire(g);
        if (!t) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_step: cannot allocate a render target");
        fresh[d] = t;
        dgi_program *p = dgi_f2_gpu_get_prog(g, pass, variant | (d == 1 ? V_HALF1 : 0u));
        if (!p) {
            dgi_f2_gpu_release(t);
            if (fresh[0] && d == 1) dgi_f2_gpu_release(fresh[0]);
            return dg_last_error_code();
        }
        dgi_f2_gpu_common_uniforms(g, f, p, g->w, g->h, true, hat, dgi_f2_gpu_linear_pass(pass));
        if (g->fixed) {
            set4(p, "u_out_lo", dst_is_s ? g->s_lo : g->vp_lo);
            set4(p, "u_out_span", dst_is_s ? g->s_span : g->vp_span);
        }
        if (fn) fn(g, f, p, arg);
        glBindFramebuffer(GL_FRAMEBUFFER, t->fbo);
        dgi_f2_gpu_draw_pass(g, pass);
    }
    if (!g->fixed) {
        if (release_old) dgi_f2_gpu_release(dst->h[0]);
        out.h[0] = out.h[1] = fresh[0];
    } else {
        for (int d = 0; d < 2; ++d)
            if (fresh[d]) {
                if (release_old) dgi_f2_gpu_release(dst->h[d]);
                out.h[d] = fresh[d];
            }
    }
    *dst = out;
    return DG_OK;
}

/* ---- GL state around the engine's work ----------------------------------------------- */

void dgi_f2_gpu_begin_gl(gpu_f2 *g) {
    dgi_ensure_current(g->ctx);
    g->stamp++;
    g->cur_prog = NULL;
    g->cur_vw = g->cur_vh = 0;
    dgi_gl_state_save(&g->saved, 0);
    glBindBuffer(GL_ARRAY_BUFFER, g->vbo);
    glVertexAttribPointer(DGI_ATTR_POSITION, 2, GL_FLOAT, GL_FALSE, 0, 0);
    glEnableVertexAttribArray(DGI_ATTR_POSITION);
}

void dgi_f2_gpu_end_gl(gpu_f2 *g) {
    glDisableVertexAttribArray(DGI_ATTR_POSITION);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    for (int u = 6; u >= 0; --u) {
        glActiveTexture(GL_TEXTURE0 + (GLenum)u);
        glBindTexture(GL_TEXTURE_2D, 0);
    }
    glUseProgram(0);
    dgi_gl_state_restore(&g->saved);
}
