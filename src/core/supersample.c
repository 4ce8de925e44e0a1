/* Supersampled anti-aliasing of a headless default framebuffer, for
 * contexts that cannot multisample one: ES 1.1 (no multisampled
 * renderbuffers; Mesa's multisampled pbuffers resolve without partial
 * coverage) and a true ES 2.0 driver without glBlitFramebuffer.
 *
 * The default framebuffer is a render target `factor` times the context's
 * size in each dimension (factor 2: 4 samples a pixel on a regular grid,
 * factor 4: 16). Before it is read it is box-filtered down to the real size
 * by drawing its texture over a target half its size with GL_LINEAR: each
 * destination pixel centre falls exactly between four texels, so bilinear
 * sampling weighs them 1/4 each, a 2x2 box (exact up to the sampler's weight
 * precision, 8 bits or better). Factor 4 is two such halvings (a 4x4 box).
 * Only powers of two are offered because no odd box can be built from
 * bilinear taps without rounding every pass. */
#include "core/context_internal.h"
#include "core/draw_internal.h"
#include "core/texture_internal.h"

#include <string.h>

bool dgi_antialias_force_supersample;

/* Raw GL objects, not dg_render_targets: they are the context's own
 * framebuffer, not objects of the application's (nothing to attach,
 * count or restore one by one; a restored context makes them again with
 * its default framebuffer). level 0 is drawn into (factor x the size, with
 * depth and stencil), the last is the real size; factor 4 has a 2x level
 * between. Each level's colour is a texture the next level samples. */
struct dgi_supersample {
    int levels;
    GLuint fbo[3], depth_rb;
    dg_texture tex[3];
};

int dgi_supersample_factor(const dg_context *ctx, int samples) {
    int factor = samples >= 16 ? 4 : 2; /* 2..15 samples: 2x2 (4 samples); 16: 4x4 (16) */
    int max = ctx->caps.max_renderbuffer_size > 0 ? ctx->caps.max_renderbuffer_size : ctx->caps.max_texture_size;
    if (max > ctx->caps.max_texture_size) max = ctx->caps.max_texture_size;
    while (factor > 1 && (ctx->width * factor > max || ctx->height * factor > max)) factor /= 2;
    return factor;
}

/* An RGBA8 texture of w x h, linear and clamped (the box filter's tap),
 * as the colour of a new framebuffer object. */
static GLuint make_level(dg_context *ctx, dg_texture *t, int w, int h) {
    memset(t, 0, sizeof *t);
    t->ctx = ctx;
    t->target = GL_TEXTURE_2D;
    t->type = DG_TEXTURE_2D;
    t->format = DG_FORMAT_RGBA8;
    t->width = w;
    t->height = h;
    t->internal_format = GL_RGBA;
    t->gl_format = GL_RGBA;
    t->gl_type = GL_UNSIGNED_BYTE;
    glGenTextures(1, &t->name);
    glBindTexture(GL_TEXTURE_2D, t->name);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, w, h, 0, GL_RGBA, GL_UNSIGNED_BYTE, NULL);
    glBindTexture(GL_TEXTURE_2D, 0);
    GLuint fbo = 0;
    ctx->fbo.gen_framebuffers(1, &fbo);
    ctx->fbo.bind_framebuffer(GL_FRAMEBUFFER, fbo);
    ctx->fbo.framebuffer_texture_2d(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, t->name, 0);
    return fbo;
}

/* Depth and stencil of the drawn level, as the plain default framebuffer
 * has them (create_default_fbo): packed depth-stencil where offered. */
static void attach_depth(dg_context *ctx, struct dgi_supersample *ss, int w, int h) {
    dgi_fbo_api *f = &ctx->fbo;
    f->gen_renderbuffers(1, &ss->depth_rb);
    f->bind_renderbuffer(GL_RENDERBUFFER, ss->depth_rb);
    if (ctx->caps.fbo_packed_depth_stencil) {
        f->renderbuffer_storage(GL_RENDERBUFFER, GL_DEPTH24_STENCIL8_OES, w, h);
        f->framebuffer_renderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, ss->depth_rb);
        f->framebuffer_renderbuffer(GL_FRAMEBUFFER, GL_STENCIL_ATTACHMENT, GL_RENDERBUFFER, ss->depth_rb);
        ctx->caps.stencil_bits = 8;
        ctx->caps.depth_bits = 24;
    } else {
        f->renderbuffer_storage(GL_RENDERBUFFER, ctx->caps.fbo_depth24 ? GL_DEPTH_COMPONENT24_OES : GL_DEPTH_COMPONENT16, w, h);
        f->framebuffer_renderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, ss->depth_rb);
        ctx->caps.stencil_bits = 0;
        ctx->caps.depth_bits = ctx->caps.fbo_depth24 ? 24 : 16;
        dgi_log(DG_LOG_WARN, "no packed depth-stencil: the default framebuffer has no stencil (planar shadows unavailable)");
    }
}

void dgi_supersample_forget(dg_context *ctx) {
    dgi_free(ctx->ss);
    ctx->ss = NULL;
    ctx->ss_factor = 1;
}

dg_result dgi_supersample_create(dg_context *ctx, int factor) {
    dgi_supersample_forget(ctx); /* none left but after a loss, whose names died with their context */
    ctx->ss = dgi_calloc(1, sizeof *ctx->ss);
    if (!ctx->ss) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "supersampled default framebuffer: out of memory");
    struct dgi_supersample *ss = ctx->ss;
    ss->levels = factor == 4 ? 3 : 2;
    int scale = factor;
    for (int i = 0; i < ss->levels; ++i, scale /= 2) {
        ss->fbo[i] = make_level(ctx, &ss->tex[i], ctx->width * scale, ctx->height * scale);
        if (i == 0) attach_depth(ctx, ss, ctx->width * factor, ctx->height * factor);
        GLenum status = ctx->fbo.check_framebuffer_status(GL_FRAMEBUFFER);
        if (status != GL_FRAMEBUFFER_COMPLETE) {
            dgi_supersample_destroy(ctx);
            return dgi_fail(DG_ERR_UNSUPPORTED, "supersampled default framebuffer (%dx%d) incomplete (status 0x%04x)",
                            ctx->width * scale, ctx->height * scale, status);
        }
    }
    dg_result r = dgi_gl_check_always(ctx, "create supersampled default framebuffer");
    if (r != DG_OK) {
        dgi_supersample_destroy(ctx);
        return r;
    }
    ctx->ss_factor = factor;
    ctx->default_fbo = ss->fbo[0];
    ctx->default_resolve_fbo = ss->fbo[ss->levels - 1];
    ctx->fbo.bind_framebuffer(GL_FRAMEBUFFER, ctx->default_fbo);
    ctx->caps.samples = factor * factor;
    ctx->caps.antialias = DG_ANTIALIAS_SUPERSAMPLE;
    return DG_OK;
}

void dgi_supersample_destroy(dg_context *ctx) {
    struct dgi_supersample *ss = ctx->ss;
    if (!ss) return;
    for (int i = 0; i < 3; ++i) {
        if (ss->fbo[i]) ctx->fbo.delete_framebuffers(1, &ss->fbo[i]);
        if (ss->tex[i].name) glDeleteTextures(1, &ss->tex[i].name);
    }
    if (ss->depth_rb) ctx->fbo.delete_renderbuffers(1, &ss->depth_rb);
    if (ctx->default_fbo == ss->fbo[0]) ctx->default_fbo = 0;
    if (ctx->default_resolve_fbo == ss->fbo[ss->levels - 1]) ctx->default_resolve_fbo = 0;
    dgi_free(ss);
    ctx->ss = NULL;
    ctx->ss_factor = 1;
}

static void set_enabled(GLenum cap, GLboolean on) {
    if (on) glEnable(cap);
    else glDisable(cap);
}

/* One halving: level i's texture drawn over all of level i + 1. */
static void halve(dg_context *ctx, const struct dgi_supersample *ss, int i) {
    static const float white[4] = {1, 1, 1, 1};
    static const float rect[4] = {-1, -1, 1, 1};
    ctx->fbo.bind_framebuffer(GL_FRAMEBUFFER, ss->fbo[i + 1]);
    glViewport(0, 0, ss->tex[i + 1].width, ss->tex[i + 1].height);
#if defined(DMGL_HAVE_FIXED)
    if (dgi_is_fixed(ctx)) {
        dgi_fixed_draw_texture_rect(ctx, &ss->tex[i], rect, white, DG_BLEND_NONE);
        return;
    }
#endif
    dgi_shader_draw_texture_rect(ctx, &ss->tex[i], rect, white, DG_BLEND_NONE);
}

/* Box-filter the supersampled default framebuffer into the real-size level
 * and leave that bound for reading. The caller's state survives: the draws
 * change only what the texture-rect draw restores itself, and what they
 * must not see (scissor, stencil, culling, colour mask, ES 1.1 fog and
 * alpha test) is switched off around them and put back. */
void dgi_supersample_resolve(dg_context *ctx) {
    const struct dgi_supersample *ss = ctx->ss;
    GLboolean scissor = glIsEnabled(GL_SCISSOR_TEST), stencil = glIsEnabled(GL_STENCIL_TEST),
              cull = glIsEnabled(GL_CULL_FACE), mask[4];
    glGetBooleanv(GL_COLOR_WRITEMASK, mask);
    glDisable(GL_SCISSOR_TEST);
    glDisable(GL_STENCIL_TEST);
    glDisable(GL_CULL_FACE);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
#if defined(DMGL_HAVE_FIXED)
    GLboolean fog = GL_FALSE, alpha_test = GL_FALSE;
    if (dgi_is_fixed(ctx)) {
        fog = glIsEnabled(GL_FOG);
        alpha_test = glIsEnabled(GL_ALPHA_TEST);
        glDisable(GL_FOG);
        glDisable(GL_ALPHA_TEST);
    }
#endif
    for (int i = 0; i + 1 < ss->levels; ++i) halve(ctx, ss, i);
#if defined(DMGL_HAVE_FIXED)
    if (dgi_is_fixed(ctx)) {
        set_enabled(GL_FOG, fog);
        set_enabled(GL_ALPHA_TEST, alpha_test);
    }
#endif
    set_enabled(GL_SCISSOR_TEST, scissor);
    set_enabled(GL_STENCIL_TEST, stencil);
    set_enabled(GL_CULL_FACE, cull);
    glColorMask(mask[0], mask[1], mask[2], mask[3]);
    glViewport(ctx->viewport[0], ctx->viewport[1], ctx->viewport[2], ctx->viewport[3]);
}
