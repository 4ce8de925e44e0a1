/* Projective texture lighting on ES 1.1 (no texgen, no shaders): object
 * positions as texture coordinates (x, y, z, 1), the projector transform on
 * the texture matrix, and the border / back-projection cut done by a cube
 * map whose +Z face holds the slide (see include/dmgl/effect_projector.h).
 * Fallback without cube maps: a 2D copy with a black border plus a
 * two-texel q step. */
#include "effects/projector/projector_internal.h"
#include "fixed/fixed_backend.h"

#include <math.h>
#include <string.h>

#define DGI_RAMP_SIZE 256

/* Per-draw scratch, set by begin() and read by end(). The feature hooks
 * only pass the pass-wide dgi_fixed_pass, and one context draws on one
 * thread at a time, so the projector's draw is the only one in flight. */
typedef struct proj_draw {
    const dg_projector *proj;
    int first_unit, units;
    bool begun;
} proj_draw;
static _Thread_local proj_draw g_draw;

static int next_pot(int v) {
    int p = 1;
    while (p < v && p < (1 << 30)) p <<= 1;
    return p;
}

void dgi_projector_fixed_release(dg_projector *p) {
    dg_texture_destroy(p->copy);
    dg_texture_destroy(p->ramp);
    dg_texture_destroy(p->step);
    p->copy = p->ramp = p->step = NULL;
    p->copy_valid = p->ramp_valid = false;
}

/* Draw `slide` times `k` (RGB_SCALE `scale`) over the viewport of the bound
 * framebuffer, with every other piece of fixed state neutral. */
static void draw_slide_quad(const dg_texture *slide, dg_vec3 k, float scale) {
    static const float pos[8] = {-1, -1, 1, -1, -1, 1, 1, 1};
    static const float uv[8] = {0, 0, 1, 0, 0, 1, 1, 1};
    GLint array_buffer = 0, wrap_s = 0, wrap_t = 0;
    glGetIntegerv(GL_ARRAY_BUFFER_BINDING, &array_buffer);
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
    glDisable(GL_LIGHTING);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_BLEND);
    glDisable(GL_CULL_FACE);
    glDisable(GL_FOG);
    glDisable(GL_SCISSOR_TEST);
    glActiveTexture(GL_TEXTURE0);
    glClientActiveTexture(GL_TEXTURE0);
    glMatrixMode(GL_TEXTURE);
    glLoadIdentity();
    glMatrixMode(GL_MODELVIEW);
    glEnable(GL_TEXTURE_2D);
    glBindTexture(GL_TEXTURE_2D, slide->name);
    /* Resampling must not wrap around the slide's edges. */
    glGetTexParameteriv(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, &wrap_s);
    glGetTexParameteriv(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, &wrap_t);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    const float env[4] = {k.x, k.y, k.z, 1.0f};
    glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_COMBINE);
    glTexEnvi(GL_TEXTURE_ENV, GL_COMBINE_RGB, GL_MODULATE);
    glTexEnvi(GL_TEXTURE_ENV, GL_SRC0_RGB, GL_TEXTURE);
    glTexEnvi(GL_TEXTURE_ENV, GL_OPERAND0_RGB, GL_SRC_COLOR);
    glTexEnvi(GL_TEXTURE_ENV, GL_SRC1_RGB, GL_CONSTANT);
    glTexEnvi(GL_TEXTURE_ENV, GL_OPERAND1_RGB, GL_SRC_COLOR);
    glTexEnvi(GL_TEXTURE_ENV, GL_COMBINE_ALPHA, GL_REPLACE);
    glTexEnvi(GL_TEXTURE_ENV, GL_SRC0_ALPHA, GL_CONSTANT);
    glTexEnvi(GL_TEXTURE_ENV, GL_OPERAND0_ALPHA, GL_SRC_ALPHA);
    glTexEnvf(GL_TEXTURE_ENV, GL_RGB_SCALE, scale);
    glTexEnvfv(GL_TEXTURE_ENV, GL_TEXTURE_ENV_COLOR, env);
    glColor4f(1, 1, 1, 1);
    glDisableClientState(GL_NORMAL_ARRAY);
    glDisableClientState(GL_COLOR_ARRAY);
    dgi_fixed_draw_strip4(2, pos, 2, uv);
    const float zero[4] = {0, 0, 0, 0};
    glTexEnvfv(GL_TEXTURE_ENV, GL_TEXTURE_ENV_COLOR, zero);
    glTexEnvf(GL_TEXTURE_ENV, GL_RGB_SCALE, 1.0f);
    glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, wrap_s);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, wrap_t);
    glBindTexture(GL_TEXTURE_2D, 0);
    glDisable(GL_TEXTURE_2D);
    glEnable(GL_DEPTH_TEST);
    glBindBuffer(GL_ARRAY_BUFFER, (GLuint)array_buffer);
}

/* (Re)create the copy texture when its kind or size must change. Its
 * initial pixels are black, which is the border (2D) or the five faces
 * that are not +Z (cube); later copies only overwrite the slide region. */
static dg_result ensure_copy_texture(dg_projector *p, int w, int h) {
    if (p->copy && p->copy_width == w && p->copy_height == h) return DG_OK;
    dg_texture_destroy(p->copy);
    p->copy = NULL;
    p->copy_valid = false;
    uint8_t *zeros = dgi_calloc((size_t)w * (size_t)h, 4);
    if (!zeros) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_projector: out of memory for the slide copy");
    dg_texture_desc td;
    memset(&td, 0, sizeof td);
    td.type = p->use_cube ? DG_TEXTURE_CUBE : DG_TEXTURE_2D;
    td.width = w;
    td.height = h;
    td.format = DG_FORMAT_RGBA8;
    td.filter = DG_FILTER_LINEAR;
    td.wrap = DG_WRAP_CLAMP;
    td.render_target = true;
    for (int f = 0; f < 6; ++f) td.data[f] = zeros;
    dg_result r = dg_texture_create(p->ctx, &td, &p->copy);
    dgi_free(zeros);
    if (r != DG_OK) return r;
    p->copy_width = w;
    p->copy_height = h;
    return DG_OK;
}

static dg_result bake_copy(dg_projector *p, dgi_projector_bake bake, float scale) {
    dg_context *ctx = p->ctx;
    const dg_texture *slide = p->desc.slide;
    int w, h;
    if (p->use_cube) {
        /* The frustum fills the whole +Z face, so the face is square. */
        w = slide->width > slide->height ? slide->width : slide->height;
        if (!ctx->caps.npot) w = next_pot(w);
        if (w > ctx->caps.max_cube_map_size) w = ctx->caps.max_cube_map_size;
        h = w;
    } else {
        w = slide->width + 2;
        h = slide->height + 2;
        if (!ctx->caps.npot) {
            w = next_pot(w);
            h = next_pot(h);
        }
        if (w > ctx->caps.max_texture_size) w = ctx->caps.max_texture_size;
        if (h > ctx->caps.max_texture_size) h = ctx->caps.max_texture_size;
    }
    dg_result r = ensure_copy_texture(p, w, h);
    if (r != DG_OK) return r;
    p->inner_width = p->use_cube ? w : w - 2;
    p->inner_height = p->use_cube ? h : h - 2;

    while (glGetError() != GL_NO_ERROR) {
    }
    GLuint fb = 0;
    ctx->fbo.gen_framebuffers(1, &fb);
    ctx->fbo.bind_framebuffer(GL_FRAMEBUFFER, fb);
    GLenum target = p->use_cube ? (GLenum)GL_TEXTURE_CUBE_MAP_POSITIVE_Z : (GLenum)GL_TEXTURE_2D;
    ctx->fbo.framebuffer_texture_2d(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, target, p->copy->name, 0);
    GLenum status = ctx->fbo.check_framebuffer_status(GL_FRAMEBUFFER);
    if (status == GL_FRAMEBUFFER_COMPLETE) {
        if (p->use_cube) glViewport(0, 0, w, h);
        else glViewport(1, 1, w - 2, h - 2);
        dg_vec3 k = dg_vec3_scale(p->tint, 1.0f / scale);
        draw_slide_quad(slide, k, bake == DGI_PROJECTOR_BAKE_CLAMPED ? scale : 1.0f);
    }
    ctx->fbo.bind_framebuffer(GL_FRAMEBUFFER, ctx->bound_fbo ? ctx->bound_fbo : ctx->default_fbo);
    ctx->fbo.delete_framebuffers(1, &fb);
    glViewport(ctx->viewport[0], ctx->viewport[1], ctx->viewport[2], ctx->viewport[3]);
    if (status != GL_FRAMEBUFFER_COMPLETE)
        return dgi_fail(DG_ERR_UNSUPPORTED, "dg_projector: cannot render the slide copy (framebuffer status 0x%x)",
                        (unsigned)status);
    r = dgi_gl_check_always(ctx, "dg_projector: slide copy");
    if (r != DG_OK) return r;
    p->copy_source = slide;
    p->copy_source_width = slide->width;
    p->copy_source_height = slide->height;
    p->copy_bake = bake;
    p->copy_tint = p->tint;
    p->copy_scale = scale;
    p->copy_valid = true;
    return DG_OK;
}

static float attenuation(const dg_projector *p, float d) {
    float den = p->desc.constant_attenuation + d * (p->desc.linear_attenuation + d * p->desc.quadratic_attenuation);
    if (!(den > 1.0f)) return 1.0f; /* also den = inf: handled below */
    float a = 1.0f / den;
    return a < 0 ? 0 : a;
}

/* att(d) sampled at texel centres of u = d / (d + d0). d0 is the throw
 * distance when the factors were set; moving the projector keeps the ramp
 * (no upload per frame), d0 only spreads the texels. */
static dg_result sync_ramp(dg_projector *p) {
    const float key[4] = {p->desc.constant_attenuation, p->desc.linear_attenuation, p->desc.quadratic_attenuation,
                          p->throw_distance};
    if (p->ramp_valid && !memcmp(key, p->ramp_key, 3 * sizeof key[0])) return DG_OK;
    uint8_t data[DGI_RAMP_SIZE];
    for (int j = 0; j < DGI_RAMP_SIZE; ++j) {
        double u = (j + 0.5) / DGI_RAMP_SIZE;
        float d = (float)(p->throw_distance * u / (1.0 - u));
        float a = attenuation(p, d);
        data[j] = (uint8_t)lrintf(a * 255.0f);
    }
    dg_result r;
    if (!p->ramp) {
        dg_texture_desc td;
        memset(&td, 0, sizeof td);
        td.width = DGI_RAMP_SIZE;
        td.height = 1;
        td.format = DG_FORMAT_R8; /* luminance: the same value in R, G and B */
        td.filter = DG_FILTER_LINEAR;
        td.wrap = DG_WRAP_CLAMP;
        td.data[0] = data;
        r = dg_texture_create(p->ctx, &td, &p->ramp);
    } else {
        r = dg_texture_update(p->ramp, 0, data);
    }
    if (r != DG_OK) return r;
    memcpy(p->ramp_key, key, sizeof key);
    p->ramp_valid = true;
    return DG_OK;
}

static dg_result sync_step(dg_projector *p) {
    if (p->step) return DG_OK;
    static const uint8_t data[8] = {0, 0, 0, 0, 255, 255, 255, 255};
    dg_texture_desc td;
    memset(&td, 0, sizeof td);
    td.width = 2;
    td.height = 1;
    td.format = DG_FORMAT_RGBA8;
    td.filter = DG_FILTER_NEAREST; /* the step at q = 0 must stay a step */
    td.wrap = DG_WRAP_CLAMP;
    td.data[0] = data;
    return dg_texture_create(p->ctx, &td, &p->step);
}

dg_result dgi_projector_fixed_sync(dg_projector *p, bool force_copy) {
    bool clamped = p->desc.mode == DG_PROJECTOR_ADD && !dgi_projector_fixed_two_pass(p);
    dgi_projector_bake bake = clamped ? DGI_PROJECTOR_BAKE_CLAMPED : DGI_PROJECTOR_BAKE_SCALED;
    float scale = dgi_projector_scale_for(p->tint);
    const dg_texture *s = p->desc.slide;
    bool stale = force_copy || !p->copy_valid || p->copy_source != s || p->copy_source_width != s->width ||
                 p->copy_source_height != s->height || p->copy_bake != bake || p->copy_scale != scale ||
                 p->copy_tint.x != p->tint.x || p->copy_tint.y != p->tint.y || p->copy_tint.z != p->tint.z;
    dg_result r = DG_OK;
    if (stale) {
        p->copy_valid = false;
        r = bake_copy(p, bake, scale);
    }
    if (r == DG_OK && p->desc.attenuation) r = sync_ramp(p);
    if (r == DG_OK && !p->use_cube) r = sync_step(p);
    return r;
}

/* ---- the draw ---------------------------------------------------------- */

static void row_of(const dg_mat4 *m, int r, float out[4]) {
    for (int c = 0; c < 4; ++c) out[c] = m->m[c * 4 + r];
}

static dg_mat4 from_rows(float rows[4][4]) {
    dg_mat4 m;
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) m.m[c * 4 + r] = rows[r][c];
    return m;
}

/* Texture matrices from A = P * V * M (clip coordinates of the projector). */
static dg_mat4 cube_matrix(const dg_mat4 *a) {
    float rows[4][4];
    float r1[4];
    row_of(a, 0, rows[0]);
    row_of(a, 1, r1);
    row_of(a, 3, rows[2]);
    for (int c = 0; c < 4; ++c) {
        rows[1][c] = -r1[c]; /* +Z face t runs along -y: flip so that t = v */
        rows[3][c] = c == 3 ? 1.0f : 0.0f;
    }
    return from_rows(rows);
}

static dg_mat4 bordered_matrix(const dg_mat4 *a, int w, int h, int iw, int ih) {
    float r0[4], r1[4], r3[4], rows[4][4];
    row_of(a, 0, r0);
    row_of(a, 1, r1);
    row_of(a, 3, r3);
    /* u = (x/w + 1)/2 maps to s = (1 + u*iw) / w_tex: the slide occupies
     * the texels inside the one-texel border. */
    for (int c = 0; c < 4; ++c) {
        rows[0][c] = (0.5f * iw * r0[c] + (1.0f + 0.5f * iw) * r3[c]) / (float)w;
        rows[1][c] = (0.5f * ih * r1[c] + (1.0f + 0.5f * ih) * r3[c]) / (float)h;
        rows[2][c] = 0.0f;
        rows[3][c] = r3[c];
    }
    return from_rows(rows);
}

static dg_mat4 step_matrix(const dg_mat4 *a) {
    float r3[4], rows[4][4];
    row_of(a, 3, r3);
    for (int c = 0; c < 4; ++c) {
        float e = c == 3 ? 1.0f : 0.0f;
        rows[0][c] = r3[c] + 0.5f * e; /* s = 0.5 + q: texel 1 (white) iff q >= 0 */
        rows[1][c] = 0.5f * e;
        rows[2][c] = 0.0f;
        rows[3][c] = e;
    }
    return from_rows(rows);
}

static dg_mat4 ramp_matrix(const dg_mat4 *a, float d0) {
    float r3[4], rows[4][4];
    row_of(a, 3, r3);
    for (int c = 0; c < 4; ++c) {
        float e = c == 3 ? 1.0f : 0.0f;
        rows[0][c] = r3[c];                      /* s / q = d / (d + d0) */
        rows[1][c] = 0.5f * (r3[c] + d0 * e);    /* t / q = 0.5          */
        rows[2][c] = 0.0f;
        rows[3][c] = r3[c] + d0 * e;
    }
    return from_rows(rows);
}

static void set_stage(GLenum func, float scale) {
    glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_COMBINE);
    glTexEnvi(GL_TEXTURE_ENV, GL_COMBINE_RGB, (GLint)func);
    glTexEnvi(GL_TEXTURE_ENV, GL_SRC0_RGB, GL_PREVIOUS);
    glTexEnvi(GL_TEXTURE_ENV, GL_OPERAND0_RGB, GL_SRC_COLOR);
    glTexEnvi(GL_TEXTURE_ENV, GL_SRC1_RGB, GL_TEXTURE);
    glTexEnvi(GL_TEXTURE_ENV, GL_OPERAND1_RGB, GL_SRC_COLOR);
    glTexEnvi(GL_TEXTURE_ENV, GL_COMBINE_ALPHA, GL_REPLACE);
    glTexEnvi(GL_TEXTURE_ENV, GL_SRC0_ALPHA, GL_PREVIOUS);
    glTexEnvi(GL_TEXTURE_ENV, GL_OPERAND0_ALPHA, GL_SRC_ALPHA);
    glTexEnvf(GL_TEXTURE_ENV, GL_RGB_SCALE, scale);
    glTexEnvf(GL_TEXTURE_ENV, GL_ALPHA_SCALE, 1.0f);
}

static void setup_unit(const dgi_draw_state *st, int unit, const dg_texture *tex, const dg_mat4 *m, GLenum func,
                       float scale) {
    GLenum target = tex->type == DG_TEXTURE_CUBE ? (GLenum)GL_TEXTURE_CUBE_MAP_OES : (GLenum)GL_TEXTURE_2D;
    glActiveTexture(GL_TEXTURE0 + (GLenum)unit);
    glClientActiveTexture(GL_TEXTURE0 + (GLenum)unit);
    glEnable(target);
    glBindTexture(target, tex->name);
    /* Object positions as (x, y, z, 1): three components, q defaults to 1. */
    glBindBuffer(GL_ARRAY_BUFFER, st->mesh->vbo);
    glEnableClientState(GL_TEXTURE_COORD_ARRAY);
    glTexCoordPointer(3, GL_FLOAT, DGI_VERTEX_STRIDE, DGI_OFFSET_POSITION);
    glMatrixMode(GL_TEXTURE);
    glLoadMatrixf(m->m);
    glMatrixMode(GL_MODELVIEW);
    set_stage(func, scale);
}

/* Units from `first`: attenuation ramp, q step (2D path), then the slide
 * copy, whose stage carries the RGB scale so the product clamps once. */
static int setup_units(const dg_projector *p, const dgi_draw_state *st, int first, bool light_only) {
    GLint array_buffer = 0;
    glGetIntegerv(GL_ARRAY_BUFFER_BINDING, &array_buffer);
    dg_mat4 a = dg_mat4_mul(p->proj, dg_mat4_mul(p->view, st->model));
    int u = first;
    if (p->desc.attenuation) {
        dg_mat4 m = ramp_matrix(&a, p->ramp_key[3]);
        setup_unit(st, u++, p->ramp, &m, GL_MODULATE, 1.0f);
    }
    if (!p->use_cube) {
        dg_mat4 m = step_matrix(&a);
        setup_unit(st, u++, p->step, &m, GL_MODULATE, 1.0f);
    }
    dg_mat4 m = p->use_cube ? cube_matrix(&a)
                            : bordered_matrix(&a, p->copy_width, p->copy_height, p->inner_width, p->inner_height);
    bool add_stage = p->desc.mode == DG_PROJECTOR_ADD && !light_only;
    setup_unit(st, u++, p->copy, &m, add_stage ? GL_ADD : GL_MODULATE, add_stage ? 1.0f : p->copy_scale);
    glActiveTexture(GL_TEXTURE0);
    glClientActiveTexture(GL_TEXTURE0);
    glBindBuffer(GL_ARRAY_BUFFER, (GLuint)array_buffer);
    return u - first;
}

static int units_needed(const dg_projector *p) { return 1 + (p->desc.attenuation ? 1 : 0) + (p->use_cube ? 0 : 1); }

static bool fx_enabled(dg_context *ctx, const dgi_draw_state *st) {
    (void)ctx;
    return dgi_projector_applies(st);
}

static dg_result fx_check(dg_context *ctx, const dgi_draw_state *st) {
    const dg_projector *p = st->desc->projector;
    if (p->ctx != ctx) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_draw: the projector belongs to another context");
    if (!p->copy_valid)
        return dgi_fail(DG_ERR_STATE, "dg_draw: the projector's slide copy failed earlier; update the projector");
    if (dgi_projector_fixed_two_pass(p) && st->desc->blend == DG_BLEND_MULTIPLY)
        return dgi_fail(DG_ERR_UNSUPPORTED, "dg_draw: an add-mode projector with %s cannot use DG_BLEND_MULTIPLY on "
                                            "ES 1.1 (it needs a second additive pass)",
                        p->use_cube ? "attenuation" : "no cube maps");
    if (units_needed(p) > ctx->caps.max_texture_units)
        return dgi_fail(DG_ERR_UNSUPPORTED, "dg_draw: the projector needs %d texture units, the context has %d",
                        units_needed(p), ctx->caps.max_texture_units);
    return DG_OK;
}

static dg_result fx_begin(dg_context *ctx, const dgi_draw_state *st, dgi_fixed_pass *fd) {
    const dg_projector *p = st->desc->projector;
    int n = units_needed(p);
    if (fd->next_unit + n > ctx->caps.max_texture_units)
        return dgi_fail(DG_ERR_UNSUPPORTED, "dg_draw: the projector needs %d more texture units (%d in use, %d in all)",
                        n, fd->next_unit, ctx->caps.max_texture_units);
    g_draw.proj = p;
    g_draw.first_unit = fd->next_unit;
    g_draw.units = n;
    g_draw.begun = true;
    fd->next_unit += n;
    /* The two-pass form leaves the units off for the main pass and adds the
     * light in end(). */
    if (!dgi_projector_fixed_two_pass(p)) setup_units(p, st, g_draw.first_unit, false);
    return DG_OK;
}

static void reset_scales(int first, int n) {
    for (int u = first; u < first + n; ++u) {
        glActiveTexture(GL_TEXTURE0 + (GLenum)u);
        glTexEnvf(GL_TEXTURE_ENV, GL_RGB_SCALE, 1.0f);
    }
    glActiveTexture(GL_TEXTURE0);
}

/* The second pass of add mode: L alone, added over the same depth. Fog
 * blends L towards black, so the sum is fog(colour + L). */
static void light_pass(dg_context *ctx, const dgi_draw_state *st, const dg_projector *p, int first) {
    (void)ctx;
    for (int u = 0; u < first; ++u) dgi_fixed_unit_disable(u);
    glDisable(GL_LIGHTING);
    glDisableClientState(GL_COLOR_ARRAY);
    glColor4f(1, 1, 1, st->material.diffuse.w);
    setup_units(p, st, first, true);
    glEnable(GL_BLEND);
    if (st->desc->blend == DG_BLEND_ALPHA) glBlendFunc(GL_SRC_ALPHA, GL_ONE);
    else glBlendFunc(GL_ONE, GL_ONE);
    GLint depth_func = GL_LEQUAL;
    glGetIntegerv(GL_DEPTH_FUNC, &depth_func);
    glDepthFunc(GL_LEQUAL); /* the same vertices give the same depths */
    glDepthMask(GL_FALSE);
    if (st->fog) {
        const float black[4] = {0, 0, 0, 1};
        glFogfv(GL_FOG_COLOR, black);
        glEnable(GL_FOG);
    }
    dgi_draw_elements(ctx, GL_TRIANGLES, st->mesh->index_count, st->mesh->index_type, 0);
    if (st->fog) {
        const dg_vec3 c = st->render->fog.color;
        const float col[4] = {c.x, c.y, c.z, 1.0f};
        glFogfv(GL_FOG_COLOR, col);
        glDisable(GL_FOG);
    }
    glDepthFunc((GLenum)depth_func);
}

static void fx_end(dg_context *ctx, const dgi_draw_state *st, dgi_fixed_pass *fd) {
    (void)fd;
    const dg_projector *p = st->desc->projector;
    if (!g_draw.begun || g_draw.proj != p) return;
    g_draw.begun = false;
    if (dgi_projector_fixed_two_pass(p)) light_pass(ctx, st, p, g_draw.first_unit);
    reset_scales(g_draw.first_unit, g_draw.units);
}

static int fx_units(dg_context *ctx, const dgi_draw_state *st) {
    (void)ctx;
    return units_needed(st->desc->projector);
}

const dgi_fixed_feature dgi_fixed_feature_projector = {
    .name = "projector",
    .enabled = fx_enabled,
    .check = fx_check,
    .begin = fx_begin,
    .end = fx_end,
    .units = fx_units,
};

const dgi_projector_ops dgi_projector_fixed_ops = {
    .sync = dgi_projector_fixed_sync,
    .release = dgi_projector_fixed_release,
};
