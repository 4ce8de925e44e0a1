/* fluid2d light stages of the smoke view (bloom, light shafts) on the colour
 * texture either engine made, in GL shaders on ES 2 and 3 (formulas in
 * include/dmgl/fluid2d.h, dg_fluid2d_render): both engines share this code,
 * so they agree wherever their colour textures agree. */
#include "fluid/fluid2d_color.h"

#include "core/context_internal.h"
#include "core/gl_state.h"
#include "core/texture_internal.h"
#include "dgi_shaders.h"
#include "dmgl/render.h"
#include "shader/shader_util.h"

#include <math.h>
#include <string.h>

struct dgi_f2_light {
    dg_context *ctx;
    dg_render_target *blur[2]; /* bloom: horizontal, then vertical */
    dg_render_target *out;     /* the lit colour image            */
    bool out_nearest;
    dgi_program blur_prog[2];  /* [0] of the bright part along x, [1] along y */
    dgi_program compose;
    bool built;
};

void dgi_f2_light_destroy(dgi_f2_light *l) {
    if (!l) return;
    if (!dgi_context_gone(l->ctx)) {
        dgi_ensure_current(l->ctx);
        if (l->built) {
            dgi_program_destroy(&l->blur_prog[0]);
            dgi_program_destroy(&l->blur_prog[1]);
            dgi_program_destroy(&l->compose);
        }
        dg_render_target_destroy(l->blur[0]);
        dg_render_target_destroy(l->blur[1]);
        dg_render_target_destroy(l->out);
    }
    dgi_free(l);
}

void dgi_f2_light_forget(dgi_f2_light *l) {
    if (!l) return;
    memset(l->blur_prog, 0, sizeof l->blur_prog);
    memset(&l->compose, 0, sizeof l->compose);
    l->built = false;
}

static dg_result make_target(dg_context *ctx, int w, int h, bool nearest, dg_render_target **out) {
    dg_render_target_desc rd;
    memset(&rd, 0, sizeof rd);
    rd.width = w;
    rd.height = h;
    rd.color_format = DG_FORMAT_RGBA8;
    rd.no_depth = true;
    rd.filter = nearest ? DG_FILTER_NEAREST : DG_FILTER_LINEAR;
    rd.wrap = DG_WRAP_CLAMP;
    return dg_render_target_create(ctx, &rd, out);
}

/* Programs and targets, made at the first lit render (the output again
 * when the magnification filter changes). */
static dg_result ensure(dg_fluid2d *f, const dg_fluid2d_render_desc *d) {
    if (!f->light) {
        f->light = dgi_calloc(1, sizeof *f->light);
        if (!f->light) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_render: out of memory");
        f->light->ctx = f->ctx;
    }
    dgi_f2_light *l = f->light;
    dg_result r = DG_OK;
    if (!l->built) {
        const char *vs = dgi_shader_f2_fullscreen_vert, *fs = dgi_shader_f2_light_frag;
        r = dgi_program_build(f->ctx, "fluid2d bloom x", vs, fs, "#define DG_LIGHT_BLUR 1\n#define DG_LIGHT_BRIGHT 1\n",
                              &l->blur_prog[0]);
        if (r == DG_OK) r = dgi_program_build(f->ctx, "fluid2d bloom y", vs, fs, "#define DG_LIGHT_BLUR 1\n", &l->blur_prog[1]);
        if (r == DG_OK) r = dgi_program_build(f->ctx, "fluid2d light compose", vs, fs, "#define DG_LIGHT_COMPOSE 1\n", &l->compose);
        if (r != DG_OK) {
            dgi_program_destroy(&l->blur_prog[0]);
            dgi_program_destroy(&l->blur_prog[1]);
            return r;
        }
        l->built = true;
    }
    GLint fbo; /* render target creation restores the context's record, not the GL binding */
    glGetIntegerv(GL_FRAMEBUFFER_BINDING, &fbo);
    if (l->out && l->out_nearest != d->nearest) {
        dg_render_target_destroy(l->out);
        l->out = NULL;
    }
    for (int k = 0; k < 2 && r == DG_OK; ++k)
        if (!l->blur[k] && d->bloom > 0.0f) r = make_target(f->ctx, f->w, f->h, true, &l->blur[k]);
    if (!l->out && r == DG_OK) {
        r = make_target(f->ctx, f->w, f->h, d->nearest, &l->out);
        l->out_nearest = d->nearest;
    }
    glBindFramebuffer(GL_FRAMEBUFFER, (GLuint)fbo);
    return r;
}

static void bind_tex(dgi_program *p, const char *name, int unit, GLuint tex) {
    glActiveTexture(GL_TEXTURE0 + (GLenum)unit);
    glBindTexture(GL_TEXTURE_2D, tex);
    GLint loc = dgi_uniform(p, name);
    if (loc >= 0) glUniform1i(loc, unit);
}

static void pass_begin(dgi_program *p, dg_render_target *dst, int w, int h) {
    glBindFramebuffer(GL_FRAMEBUFFER, dst->fbo);
    glViewport(0, 0, w, h);
    dgi_program_use(p);
    glUniform2f(dgi_uniform(p, "u_inv"), 1.0f / (float)w, 1.0f / (float)h);
}

dg_result dgi_f2_light_draw(dg_fluid2d *f, const dg_texture *tex, const dg_fluid2d_render_desc *d, const int vp[4]) {
    if (d->view != DG_FLUID2D_VIEW_SMOKE || (d->bloom <= 0.0f && d->rays <= 0.0f))
        return dgi_f2_draw_texture(f->ctx, tex, d, vp);
    dg_result r = ensure(f, d);
    if (r != DG_OK) return r;
    dgi_f2_light *l = f->light;
    const int w = f->w, h = f->h;
    dgi_gl_state saved;
    dgi_gl_state_save(&saved, DGI_GL_STATE_PROGRAM);
    if (d->bloom > 0.0f) {
        float sigma = d->bloom_radius, taps = ceilf(3.0f * sigma);
        taps = taps < 15.0f ? taps : 15.0f;
        for (int k = 0; k < 2; ++k) {
            dgi_program *p = &l->blur_prog[k];
            pass_begin(p, l->blur[k], w, h);
            bind_tex(p, "u_src", 0, k == 0 ? tex->name : dg_render_target_texture(l->blur[0])->name);
            glUniform2f(dgi_uniform(p, "u_dir"), k == 0 ? 1.0f : 0.0f, k == 0 ? 0.0f : 1.0f);
            glUniform2f(dgi_uniform(p, "u_blur"), sigma, taps);
            GLint lt = dgi_uniform(p, "u_threshold");
            if (lt >= 0) glUniform1f(lt, d->bloom_threshold);
            dgi_draw_fullscreen(f->ctx);
        }
    }
    dgi_program *p = &l->compose;
    pass_begin(p, l->out, w, h);
    bind_tex(p, "u_src", 0, tex->name);
    bind_tex(p, "u_bloom_tex", 1, d->bloom > 0.0f ? dg_render_target_texture(l->blur[1])->name : tex->name);
    glUniform3f(dgi_uniform(p, "u_light"), d->bloom, d->rays, d->bloom > 0.0f ? 1.0f : 0.0f);
    const float steps = d->rays_length / 16.0f;
    glUniform2f(dgi_uniform(p, "u_ray_step"), d->light_direction.x * steps / (float)w,
                d->light_direction.y * steps / (float)h);
    dgi_draw_fullscreen(f->ctx);
    for (int unit = 1; unit >= 0; --unit) {
        glActiveTexture(GL_TEXTURE0 + (GLenum)unit);
        glBindTexture(GL_TEXTURE_2D, 0);
    }
    dgi_gl_state_restore(&saved);
    return dgi_f2_draw_texture(f->ctx, dg_render_target_texture(l->out), d, vp);
}
