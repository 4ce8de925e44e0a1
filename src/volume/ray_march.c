/* GPU ray marching on the shader backend.
 *
 * One full-screen pass: per pixel the ray is clipped to the volume's box
 * (and to the scene's depth), then marched front to back at a fixed step
 * with early termination. Each sample reads the density (and temperature)
 * with hardware trilinear filtering from a 3D texture (ES 3) or, on ES 2,
 * from the slices tiled in a 2D atlas (bilinear within a slice, linear
 * between the two nearest slices); the transfer function is a small 2-row
 * texture (density -> colour and extinction, temperature -> emission); the
 * opacity of a step of length h is 1 - exp(-sigma h), as on the CPU.
 * Optional light march: a few samples towards the light give each sample
 * its transmittance to the light (self-shadowing).
 *
 * Scene depth: a depth texture (given, or on ES 3 blitted from the bound
 * framebuffer) ends each ray at the scene. ES 2 cannot copy a depth buffer
 * into a texture, so there the march is split into view-aligned slabs drawn
 * back to front, each at its front depth with the depth test on: the scene
 * hides what lies behind it to within one slab (documented fallback).
 */
#include "volume/volume_gl_internal.h"

#include "core/texture_internal.h"
#include "shader/shader_backend.h"

#include "dgi_shaders.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define TF_WIDTH 256
#define MAX_PROGRAMS 48

enum {
    KEY_ATLAS = 1,
    KEY_EMISSION = 2,
    KEY_LIGHT = 4,
    KEY_DEPTH_TEX = 8,
    KEY_SLAB = 16,
    KEY_FADE = 32,
    KEY_TONE = 64,
    KEY_JITTER = 128,
    KEY_STEPS_SHIFT = 8 /* bucket index of MAX_STEPS */
};

typedef struct march_program {
    unsigned key;
    dgi_program prog;
} march_program;

typedef struct dgi_ray_march {
    march_program programs[MAX_PROGRAMS];
    int program_count;
    /* volume textures */
    GLuint vol_tex, temp_tex;
    bool atlas;
    int n[3], tiles[2];
    float vol_scale, temp_scale; /* texel value * scale = field value (8-bit fallback) */
    const dg_volume *vol_src;
    uint64_t vol_version;
    bool vol_has_temp;
    float *staging;
    size_t staging_cap;
    /* transfer function */
    GLuint tf_tex;
    const dg_transfer_function *tf_src;
    uint64_t tf_version;
    /* bounding box (texture space) of the voxels that are not empty under
     * the transfer function: rays are clipped to it (empty-space skipping) */
    float box[6];
    const dg_transfer_function *box_tf;
    uint64_t box_tf_version, box_vol_version;
    const dg_volume *box_vol;
    float sigma_max, emit_max;
    /* depth copy (ES 3) */
    GLuint depth_tex, depth_fbo;
    int depth_w, depth_h;
    GLenum depth_internal;
    bool blit_warned;
} dgi_ray_march;

/* The GLSL: src/volume/shaders/vol_ray_march*. */
static const int k_step_buckets[] = {128, 256, 512, 1024, 2048, 4096};

static void march_destroy(dg_volume_renderer *r) {
    dgi_ray_march *m = r->impl;
    for (int i = 0; i < m->program_count; ++i) dgi_program_destroy(&m->programs[i].prog);
    GLuint tex[4] = {m->vol_tex, m->temp_tex, m->tf_tex, m->depth_tex};
    for (int i = 0; i < 4; ++i)
        if (tex[i]) glDeleteTextures(1, &tex[i]);
    if (m->depth_fbo) glDeleteFramebuffers(1, &m->depth_fbo);
    dgi_free(m->staging);
}

static dg_result get_program(dg_context *ctx, dgi_ray_march *m, unsigned key, dgi_program **out) {
    for (int i = 0; i < m->program_count; ++i)
        if (m->programs[i].key == key) {
            *out = &m->programs[i].prog;
            return DG_OK;
        }
    if (m->program_count == MAX_PROGRAMS) {
        dgi_program_destroy(&m->programs[0].prog);
        memmove(&m->programs[0], &m->programs[1], sizeof m->programs[0] * (MAX_PROGRAMS - 1));
        m->program_count--;
    }
    char defs[320];
    snprintf(defs, sizeof defs, "#define DG_MAX_STEPS %d\n%s%s%s%s%s%s%s%s", k_step_buckets[key >> KEY_STEPS_SHIFT],
             key & KEY_ATLAS ? "#define DG_ATLAS 1\n" : "", key & KEY_EMISSION ? "#define DG_EMISSION 1\n" : "",
             key & KEY_LIGHT ? "#define DG_LIGHT 1\n" : "", key & KEY_DEPTH_TEX ? "#define DG_DEPTH_TEX 1\n" : "",
             key & KEY_SLAB ? "#define DG_SLAB 1\n" : "", key & KEY_FADE ? "#define DG_FADE 1\n" : "",
             key & KEY_TONE ? "#define DG_TONE 1\n" : "", key & KEY_JITTER ? "#define DG_JITTER 1\n" : "");
    march_program *p = &m->programs[m->program_count];
    dg_result r = dgi_program_build_parts(ctx, "volume ray march", DGI_GLSL(dgi_shader_vol_ray_march_vert),
                                          DGI_GLSL(dgi_shader_vol_ray_march_decl_glsl, dgi_shader_vol_ray_march_main_glsl),
                                          defs, &p->prog);
    if (r != DG_OK) return r;
    p->key = key;
    m->program_count++;
    *out = &p->prog;
    return DG_OK;
}

static void set_filtering(GLenum target, GLint filter) {
    glTexParameteri(target, GL_TEXTURE_MIN_FILTER, filter);
    glTexParameteri(target, GL_TEXTURE_MAG_FILTER, filter);
    glTexParameteri(target, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(target, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
}

/* ---- volume upload -------------------------------------------------------- */

static bool staging(dgi_ray_march *m, size_t floats) {
    if (floats <= m->staging_cap) return true;
    float *p = dgi_malloc(dgi_mul_size(floats, sizeof(float)));
    if (!p) return false;
    dgi_free(m->staging);
    m->staging = p;
    m->staging_cap = floats;
    return true;
}

static float field_max(const float *f, size_t count) {
    float mx = 0.0f;
    for (size_t i = 0; i < count; ++i) mx = f[i] > mx ? f[i] : mx;
    return mx;
}

/* ES 2: tile the slices into one 2D texture. Formats by preference: 32F
 * and 16F luminance with linear filtering, else 8-bit (documented loss:
 * the field is quantised to 1/255 of its maximum). */
static dg_result upload_atlas(dg_context *ctx, dgi_ray_march *m, const float *field, GLuint *tex, float *scale,
                              bool realloc_tex, const char *fn) {
    const int nx = m->n[0], ny = m->n[1], nz = m->n[2];
    const int tx = m->tiles[0], ty = m->tiles[1];
    const int aw = tx * nx, ah = ty * ny;
    const size_t count = (size_t)aw * (size_t)ah;
    const dg_caps *c = &ctx->caps;
    bool use_float = c->float_texture && c->float_linear;
    bool use_half = !use_float && c->half_float_texture && c->half_float_linear;
    if (!staging(m, count)) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory for the slice atlas", fn);
    float *a = m->staging;
    memset(a, 0, count * sizeof(float));
    float mx = 1.0f;
    if (!use_float && !use_half) {
        mx = field_max(field, (size_t)nx * ny * nz);
        if (!(mx > 0.0f)) mx = 1.0f;
    }
    for (int z = 0; z < nz; ++z) {
        int ox = (z % tx) * nx, oy = (z / tx) * ny;
        for (int y = 0; y < ny; ++y)
            memcpy(a + (size_t)(oy + y) * aw + ox, field + ((size_t)z * ny + y) * nx, (size_t)nx * sizeof(float));
    }
    if (!*tex) {
        glGenTextures(1, tex);
        realloc_tex = true;
    }
    glBindTexture(GL_TEXTURE_2D, *tex);
    set_filtering(GL_TEXTURE_2D, GL_LINEAR);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    if (use_float) {
        if (realloc_tex)
            glTexImage2D(GL_TEXTURE_2D, 0, GL_LUMINANCE, aw, ah, 0, GL_LUMINANCE, GL_FLOAT, a);
        else
            glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, aw, ah, GL_LUMINANCE, GL_FLOAT, a);
        *scale = 1.0f;
    } else if (use_half) {
        uint16_t *h = (uint16_t *)a; /* in place: halves are narrower */
        for (size_t i = 0; i < count; ++i) {
            float v = a[i];
            h[i] = dgi_float_to_half(v);
        }
        if (realloc_tex)
            glTexImage2D(GL_TEXTURE_2D, 0, GL_LUMINANCE, aw, ah, 0, GL_LUMINANCE, GL_HALF_FLOAT_OES, h);
        else
            glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, aw, ah, GL_LUMINANCE, GL_HALF_FLOAT_OES, h);
        *scale = 1.0f;
    } else {
        uint8_t *b = (uint8_t *)a;
        for (size_t i = 0; i < count; ++i) {
            float v = a[i] / mx;
            v = v < 0.0f ? 0.0f : (v > 1.0f ? 1.0f : v);
            b[i] = (uint8_t)(v * 255.0f + 0.5f);
        }
        if (realloc_tex)
            glTexImage2D(GL_TEXTURE_2D, 0, GL_LUMINANCE, aw, ah, 0, GL_LUMINANCE, GL_UNSIGNED_BYTE, b);
        else
            glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, aw, ah, GL_LUMINANCE, GL_UNSIGNED_BYTE, b);
        *scale = mx;
    }
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    glBindTexture(GL_TEXTURE_2D, 0);
    return dgi_gl_check_always(ctx, fn);
}

static dg_result upload_3d(dg_context *ctx, dgi_ray_march *m, const float *field, GLuint *tex, bool realloc_tex,
                           const char *fn) {
    if (!*tex) {
        glGenTextures(1, tex);
        realloc_tex = true;
    }
    glBindTexture(GL_TEXTURE_3D, *tex);
    set_filtering(GL_TEXTURE_3D, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_WRAP_R, GL_CLAMP_TO_EDGE);
    /* R16F is filterable in core ES 3; uploading floats converts them */
    if (realloc_tex)
        glTexImage3D(GL_TEXTURE_3D, 0, GL_R16F, m->n[0], m->n[1], m->n[2], 0, GL_RED, GL_FLOAT, field);
    else
        glTexSubImage3D(GL_TEXTURE_3D, 0, 0, 0, 0, m->n[0], m->n[1], m->n[2], GL_RED, GL_FLOAT, field);
    glBindTexture(GL_TEXTURE_3D, 0);
    return dgi_gl_check_always(ctx, fn);
}

static dg_result upload_volume(dg_context *ctx, dgi_ray_march *m, const dg_volume *vol, bool want_temp, const char *fn) {
    const bool same = m->vol_src == vol && m->vol_version == vol->version && (m->vol_has_temp || !want_temp);
    if (same && (m->vol_tex != 0)) return DG_OK;
    const size_t count = (size_t)vol->n[0] * vol->n[1] * vol->n[2];
    if (!dgi_field_finite(vol->density, count))
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: the density field holds NaN or Inf", fn);
    if (want_temp && !dgi_field_finite(vol->temperature, count))
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: the temperature field holds NaN or Inf", fn);
    const dg_caps *c = &ctx->caps;
    bool atlas = !c->texture_3d;
    int tiles[2] = {1, 1};
    if (!atlas) {
        for (int a = 0; a < 3; ++a)
            if (vol->n[a] > c->max_3d_texture_size)
                return dgi_fail(DG_ERR_UNSUPPORTED, "%s: volume %dx%dx%d exceeds the 3D texture limit %d", fn,
                                vol->n[0], vol->n[1], vol->n[2], c->max_3d_texture_size);
    } else {
        const int nx = vol->n[0], ny = vol->n[1], nz = vol->n[2], mt = c->max_texture_size;
        int per_row = mt / nx, rows = mt / ny;
        if (per_row < 1 || rows < 1 || (long)per_row * rows < nz)
            return dgi_fail(DG_ERR_UNSUPPORTED,
                            "%s: volume %dx%dx%d does not fit a 2D slice atlas within the texture limit %d", fn, nx,
                            ny, nz, mt);
        int tx = (int)ceil(sqrt((double)nz * ny / nx));
        if (tx < 1) tx = 1;
        if (tx > per_row) tx = per_row;
        if (tx > nz) tx = nz;
        int ty = (nz + tx - 1) / tx;
        tiles[0] = tx;
        tiles[1] = ty;
    }
    bool realloc_tex = m->atlas != atlas || memcmp(m->n, vol->n, sizeof m->n) != 0 || tiles[0] != m->tiles[0] ||
                       tiles[1] != m->tiles[1];
    m->atlas = atlas;
    memcpy(m->n, vol->n, sizeof m->n);
    m->tiles[0] = tiles[0];
    m->tiles[1] = tiles[1];
    dg_result r;
    bool realloc_temp = realloc_tex || !m->vol_has_temp;
    if (atlas) {
        r = upload_atlas(ctx, m, vol->density, &m->vol_tex, &m->vol_scale, realloc_tex, fn);
        if (r == DG_OK && want_temp) r = upload_atlas(ctx, m, vol->temperature, &m->temp_tex, &m->temp_scale, realloc_temp, fn);
    } else {
        m->vol_scale = m->temp_scale = 1.0f;
        r = upload_3d(ctx, m, vol->density, &m->vol_tex, realloc_tex, fn);
        if (r == DG_OK && want_temp) r = upload_3d(ctx, m, vol->temperature, &m->temp_tex, realloc_temp, fn);
    }
    if (r != DG_OK) {
        m->vol_src = NULL;
        return r;
    }
    m->vol_src = vol;
    m->vol_version = vol->version;
    m->vol_has_temp = want_temp;
    return DG_OK;
}

/* ---- transfer function ---------------------------------------------------- */

static dg_result upload_tf(dg_context *ctx, dgi_ray_march *m, const dg_transfer_function *tf, const char *fn) {
    if (m->tf_src == tf && m->tf_version == tf->version && m->tf_tex) return DG_OK;
    const dg_transfer_function_desc *d = &tf->desc;
    float rows[2][TF_WIDTH][4];
    float smax = 0.0f, emax = 0.0f;
    dg_tf_sample s[2][TF_WIDTH];
    for (int e = 0; e < TF_WIDTH; ++e) {
        float x = (float)e / (TF_WIDTH - 1);
        s[0][e] = dg_transfer_function_eval(tf, x * d->density_max, 0.0f);
        s[1][e] = dg_transfer_function_eval(tf, 0.0f, d->temperature_min + x * (d->temperature_max - d->temperature_min));
        smax = fmaxf(smax, s[0][e].extinction);
        emax = fmaxf(emax, fmaxf(s[1][e].er, fmaxf(s[1][e].eg, s[1][e].eb)));
    }
    if (!(smax > 0.0f)) smax = 1.0f;
    if (!(emax > 0.0f)) emax = 1.0f;
    for (int e = 0; e < TF_WIDTH; ++e) {
        rows[0][e][0] = s[0][e].r;
        rows[0][e][1] = s[0][e].g;
        rows[0][e][2] = s[0][e].b;
        rows[0][e][3] = s[0][e].extinction / smax;
        rows[1][e][0] = s[1][e].er / emax;
        rows[1][e][1] = s[1][e].eg / emax;
        rows[1][e][2] = s[1][e].eb / emax;
        rows[1][e][3] = 1.0f;
    }
    const dg_caps *c = &ctx->caps;
    if (!m->tf_tex) glGenTextures(1, &m->tf_tex);
    glBindTexture(GL_TEXTURE_2D, m->tf_tex);
    set_filtering(GL_TEXTURE_2D, GL_LINEAR);
    if (c->es3) {
        glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA16F, TF_WIDTH, 2, 0, GL_RGBA, GL_FLOAT, rows);
    } else if (c->float_texture && c->float_linear) {
        glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, TF_WIDTH, 2, 0, GL_RGBA, GL_FLOAT, rows);
    } else if (c->half_float_texture && c->half_float_linear) {
        uint16_t h[2][TF_WIDTH][4];
        for (int i = 0; i < 2 * TF_WIDTH * 4; ++i) (&h[0][0][0])[i] = dgi_float_to_half((&rows[0][0][0])[i]);
        glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, TF_WIDTH, 2, 0, GL_RGBA, GL_HALF_FLOAT_OES, h);
    } else {
        uint8_t b[2][TF_WIDTH][4];
        for (int i = 0; i < 2 * TF_WIDTH * 4; ++i) {
            float v = (&rows[0][0][0])[i];
            (&b[0][0][0])[i] = (uint8_t)(fminf(fmaxf(v, 0.0f), 1.0f) * 255.0f + 0.5f);
        }
        glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, TF_WIDTH, 2, 0, GL_RGBA, GL_UNSIGNED_BYTE, b);
    }
    glBindTexture(GL_TEXTURE_2D, 0);
    dg_result r = dgi_gl_check_always(ctx, fn);
    if (r != DG_OK) return r;
    m->tf_src = tf;
    m->tf_version = tf->version;
    m->sigma_max = smax;
    m->emit_max = emax;
    return DG_OK;
}

/* Occupied box: voxels whose density has non-zero extinction (or whose
 * temperature emits), grown by one voxel for the trilinear reach. */
static void update_box(dgi_ray_march *m, const dg_volume *vol, const dg_transfer_function *tf, bool emit) {
    if (m->box_vol == vol && m->box_vol_version == vol->version && m->box_tf == tf && m->box_tf_version == tf->version)
        return;
    const dg_transfer_function_desc *d = &tf->desc;
    /* largest density (and temperature) the tables map to zero */
    float dthr = tf->zero_density_entries > 0
                     ? (float)(tf->zero_density_entries - 1) / (DGI_TF_N - 1) * d->density_max
                     : -INFINITY;
    float tthr = tf->zero_emission_entries > 0
                     ? d->temperature_min + (float)(tf->zero_emission_entries - 1) / (DGI_TF_N - 1) *
                                                (d->temperature_max - d->temperature_min)
                     : -INFINITY;
    const int nx = vol->n[0], ny = vol->n[1], nz = vol->n[2];
    int lo[3] = {nx, ny, nz}, hi[3] = {-1, -1, -1};
    for (int z = 0; z < nz; ++z)
        for (int y = 0; y < ny; ++y) {
            const size_t row = ((size_t)z * ny + y) * nx;
            const float *dr = vol->density + row, *tr = emit ? vol->temperature + row : NULL;
            int a = 0, b = nx - 1;
            while (a < nx && !(dr[a] > dthr) && !(tr && tr[a] > tthr)) ++a;
            if (a == nx) continue;
            while (b > a && !(dr[b] > dthr) && !(tr && tr[b] > tthr)) --b;
            if (a < lo[0]) lo[0] = a;
            if (b > hi[0]) hi[0] = b;
            if (y < lo[1]) lo[1] = y;
            if (y > hi[1]) hi[1] = y;
            if (z < lo[2]) lo[2] = z;
            if (z > hi[2]) hi[2] = z;
        }
    for (int a = 0; a < 3; ++a) {
        if (hi[a] < 0) { /* empty: a box no ray enters */
            m->box[a] = 0.5f;
            m->box[3 + a] = 0.5f;
            continue;
        }
        int l = lo[a] - 1, h = hi[a] + 2;
        m->box[a] = l <= 0 ? 0.0f : (float)l / (float)vol->n[a];
        m->box[3 + a] = h >= vol->n[a] ? 1.0f : (float)h / (float)vol->n[a];
    }
    m->box_vol = vol;
    m->box_vol_version = vol->version;
    m->box_tf = tf;
    m->box_tf_version = tf->version;
}

/* ---- scene depth ---------------------------------------------------------- */

/* ES 3: copy the bound framebuffer's depth (viewport region) into a depth
 * texture of the same format. False (with a warning once) when the copy is
 * impossible; the caller then uses the slab fallback. (81 lines: the
 * format query, the texture and framebuffer, the blit and its error check
 * are one sequence of GL calls.) */
static bool copy_depth(dg_context *ctx, dgi_ray_march *m, const int vp[4], const char *fn) {
    GLuint src = ctx->bound_fbo ? ctx->bound_fbo : ctx->default_fbo;
    glBindFramebuffer(GL_READ_FRAMEBUFFER, src);
    GLenum att = src ? GL_DEPTH_ATTACHMENT : GL_DEPTH;
    GLint type = GL_NONE, dbits = 0, sbits = 0, ctype = GL_NONE;
    glGetFramebufferAttachmentParameteriv(GL_READ_FRAMEBUFFER, att, GL_FRAMEBUFFER_ATTACHMENT_OBJECT_TYPE, &type);
    if (type != GL_NONE) {
        glGetFramebufferAttachmentParameteriv(GL_READ_FRAMEBUFFER, att, GL_FRAMEBUFFER_ATTACHMENT_DEPTH_SIZE, &dbits);
        glGetFramebufferAttachmentParameteriv(GL_READ_FRAMEBUFFER, att, GL_FRAMEBUFFER_ATTACHMENT_COMPONENT_TYPE, &ctype);
        GLint stype = GL_NONE;
        GLenum satt = src ? GL_STENCIL_ATTACHMENT : GL_STENCIL;
        glGetFramebufferAttachmentParameteriv(GL_READ_FRAMEBUFFER, satt, GL_FRAMEBUFFER_ATTACHMENT_OBJECT_TYPE, &stype);
        if (stype != GL_NONE)
            glGetFramebufferAttachmentParameteriv(GL_READ_FRAMEBUFFER, satt, GL_FRAMEBUFFER_ATTACHMENT_STENCIL_SIZE,
                                                  &sbits);
    }
    while (glGetError() != GL_NO_ERROR) {
    }
    if (type == GL_NONE || dbits == 0) {
        if (!m->blit_warned)
            dgi_log(DG_LOG_WARN, "%s: the bound framebuffer has no depth buffer: no depth compositing", fn);
        m->blit_warned = true;
        glBindFramebuffer(GL_FRAMEBUFFER, src);
        return false;
    }
    GLenum internal, format, gtype, attach = GL_DEPTH_ATTACHMENT;
    if (sbits > 0 && dbits == 24) {
        internal = GL_DEPTH24_STENCIL8;
        format = GL_DEPTH_STENCIL;
        gtype = GL_UNSIGNED_INT_24_8;
        attach = GL_DEPTH_STENCIL_ATTACHMENT;
    } else if (sbits > 0) {
        internal = GL_DEPTH32F_STENCIL8;
        format = GL_DEPTH_STENCIL;
        gtype = GL_FLOAT_32_UNSIGNED_INT_24_8_REV;
        attach = GL_DEPTH_STENCIL_ATTACHMENT;
    } else if (ctype == GL_FLOAT) {
        internal = GL_DEPTH_COMPONENT32F;
        format = GL_DEPTH_COMPONENT;
        gtype = GL_FLOAT;
    } else if (dbits == 16) {
        internal = GL_DEPTH_COMPONENT16;
        format = GL_DEPTH_COMPONENT;
        gtype = GL_UNSIGNED_SHORT;
    } else {
        internal = GL_DEPTH_COMPONENT24;
        format = GL_DEPTH_COMPONENT;
        gtype = GL_UNSIGNED_INT;
    }
    const int w = vp[2], h = vp[3];
    if (!m->depth_tex || m->depth_w != w || m->depth_h != h || m->depth_internal != internal) {
        if (!m->depth_tex) glGenTextures(1, &m->depth_tex);
        if (!m->depth_fbo) glGenFramebuffers(1, &m->depth_fbo);
        glBindTexture(GL_TEXTURE_2D, m->depth_tex);
        glTexImage2D(GL_TEXTURE_2D, 0, (GLint)internal, w, h, 0, format, gtype, NULL);
        set_filtering(GL_TEXTURE_2D, GL_NEAREST);
        glBindTexture(GL_TEXTURE_2D, 0);
        glBindFramebuffer(GL_DRAW_FRAMEBUFFER, m->depth_fbo);
        glFramebufferTexture2D(GL_DRAW_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, 0, 0);
        glFramebufferTexture2D(GL_DRAW_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_TEXTURE_2D, 0, 0);
        glFramebufferTexture2D(GL_DRAW_FRAMEBUFFER, attach, GL_TEXTURE_2D, m->depth_tex, 0);
        m->depth_w = w;
        m->depth_h = h;
        m->depth_internal = internal;
    }
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, m->depth_fbo);
    bool ok = glCheckFramebufferStatus(GL_DRAW_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
    if (ok) {
        glBlitFramebuffer(vp[0], vp[1], vp[0] + w, vp[1] + h, 0, 0, w, h, GL_DEPTH_BUFFER_BIT, GL_NEAREST);
        ok = glGetError() == GL_NO_ERROR;
    }
    glBindFramebuffer(GL_FRAMEBUFFER, src);
    if (!ok) {
        while (glGetError() != GL_NO_ERROR) {
        }
        if (!m->blit_warned)
            dgi_log(DG_LOG_WARN, "%s: cannot copy the scene depth (format mismatch): falling back to depth slabs", fn);
        m->blit_warned = true;
    }
    return ok;
}

/* ---- draw ------------------------------------------------------------------ */

static void mat4_to_double(const dg_mat4 *m, double out[16]) {
    for (int i = 0; i < 16; ++i) out[i] = m->m[i];
}

/* Texture space [0,1]^3 -> eye space of this frame. */
static dg_mat4 tex_to_eye(const dg_volume *vol, const dgi_volume_frame *fr) {
    dg_vec3 ext = dg_volume_extent(vol);
    dg_mat4 tex_to_obj = dg_mat4_mul(dg_mat4_translate(dg_v3(-0.5f * ext.x, -0.5f * ext.y, -0.5f * ext.z)),
                                     dg_mat4_scale(ext));
    return dg_mat4_mul(fr->view, dg_mat4_mul(fr->model, tex_to_obj));
}

/* How the rays end at the scene: a depth texture (given, or the bound
 * framebuffer's depth copied on ES 3), or depth slabs (ES 2, or when the
 * copy failed once). */
static void choose_depth(dg_context *ctx, dgi_ray_march *m, const dgi_volume_frame *fr, const char *fn,
                         bool *depth_tex, bool *slabs, GLuint *depth_name) {
    const dg_volume_draw_desc *dd = &fr->draw;
    *depth_tex = *slabs = false;
    *depth_name = 0;
    if (dd->depth == DG_VOLUME_DEPTH_TEXTURE) {
        *depth_tex = true;
        *depth_name = dd->depth_texture;
    } else if (dd->depth == DG_VOLUME_DEPTH_FRAMEBUFFER) {
        if (ctx->caps.es3 && copy_depth(ctx, m, fr->viewport, fn)) {
            *depth_tex = true;
            *depth_name = m->depth_tex;
        } else if (!ctx->caps.es3 || m->blit_warned) {
            *slabs = true;
        }
    }
}

/* The program variant: layout, emission, light, depth mode and the step
 * bucket that covers the volume's diagonal. */
static unsigned program_key(const dg_volume_renderer *r, const dgi_ray_march *m, const dg_volume *vol,
                            const dgi_volume_frame *fr, bool emit, bool light, bool depth_tex, bool slabs) {
    double diag = sqrt((double)vol->n[0] * vol->n[0] + (double)vol->n[1] * vol->n[1] + (double)vol->n[2] * vol->n[2]);
    int need = (int)ceil(diag / r->desc.step) + 2, bucket = 0;
    while (bucket < 5 && k_step_buckets[bucket] < need) ++bucket;
    const dg_volume_draw_desc *dd = &fr->draw;
    return (m->atlas ? KEY_ATLAS : 0u) | (emit ? KEY_EMISSION : 0u) | (light ? KEY_LIGHT : 0u) |
           (depth_tex ? KEY_DEPTH_TEX : 0u) | (slabs ? KEY_SLAB : 0u) | (dd->edge_fade > 0.0f ? KEY_FADE : 0u) |
           (dd->tone != DG_VOLUME_TONE_NONE ? KEY_TONE : 0u) | (dd->jitter ? KEY_JITTER : 0u) |
           ((unsigned)bucket << KEY_STEPS_SHIFT);
}

/* Uniforms and textures of the march; returns the texture units bound. */
static int bind_march(dg_volume_renderer *r, dgi_ray_march *m, dgi_program *p, const dg_volume *vol,
                      const dg_transfer_function *tf, const dgi_volume_frame *fr, const dg_mat4 *inv, bool emit,
                      GLuint depth_name) {
    dg_vec3 ext = dg_volume_extent(vol);
    dgi_set_mat4(p, "u_inv", inv);
    dgi_set_vec3(p, "u_box_min", dg_v3(m->box[0], m->box[1], m->box[2]));
    dgi_set_vec3(p, "u_box_max", dg_v3(m->box[3], m->box[4], m->box[5]));
    dgi_set_vec4(p, "u_viewport",
                 dg_v4((float)fr->viewport[0], (float)fr->viewport[1], (float)fr->viewport[2], (float)fr->viewport[3]));
    dgi_set_vec3(p, "u_dims", dg_v3((float)vol->n[0], (float)vol->n[1], (float)vol->n[2]));
    dgi_set_vec3(p, "u_extent", ext);
    dgi_set_float(p, "u_step", r->desc.step);
    dgi_set_float(p, "u_term", r->desc.termination);
    dgi_set_float(p, "u_dscale", m->vol_scale / tf->desc.density_max);
    dgi_set_float(p, "u_sigma_max", m->sigma_max);
    dgi_set_float(p, "u_fade", fr->draw.edge_fade);
    dgi_set_float(p, "u_exposure", fr->draw.exposure);
    int unit = 0;
    GLenum vtarget = m->atlas ? GL_TEXTURE_2D : GL_TEXTURE_3D;
    glActiveTexture(GL_TEXTURE0 + (GLenum)unit);
    glBindTexture(vtarget, m->vol_tex);
    dgi_set_int(p, "u_vol", unit++);
    glActiveTexture(GL_TEXTURE0 + (GLenum)unit);
    glBindTexture(GL_TEXTURE_2D, m->tf_tex);
    dgi_set_int(p, "u_tf", unit++);
    if (emit) {
        glActiveTexture(GL_TEXTURE0 + (GLenum)unit);
        glBindTexture(vtarget, m->temp_tex);
        dgi_set_int(p, "u_temp", unit++);
        float span = tf->desc.temperature_max - tf->desc.temperature_min;
        dgi_set_float(p, "u_emit_max", m->emit_max);
        GLint l = dgi_uniform(p, "u_tnorm");
        if (l >= 0) glUniform2f(l, m->temp_scale / span, -tf->desc.temperature_min / span);
    }
    if (m->atlas) {
        GLint l = dgi_uniform(p, "u_tiles");
        if (l >= 0) glUniform2f(l, (float)m->tiles[0], (float)m->tiles[1]);
    }
    if (depth_name) {
        glActiveTexture(GL_TEXTURE0 + (GLenum)unit);
        glBindTexture(GL_TEXTURE_2D, depth_name);
        dgi_set_int(p, "u_depth", unit++);
    }
    glActiveTexture(GL_TEXTURE0);
    return unit;
}

/* The light march: towards the light, world -> object -> texture space,
 * per object unit. */
static void bind_light(dgi_program *p, const dg_volume *vol, const dgi_volume_frame *fr) {
    const dg_volume_draw_desc *dd = &fr->draw;
    dg_vec3 ext = dg_volume_extent(vol);
    dg_vec3 to_light = dg_vec3_normalize(dg_vec3_scale(dd->light_dir, -1.0f));
    dg_mat4 inv_model;
    if (!dg_mat4_inverse(fr->model, &inv_model)) inv_model = dg_mat4_identity();
    dg_vec3 lo = dg_vec3_normalize(dg_mat4_transform_dir(inv_model, to_light));
    dgi_set_vec3(p, "u_light_tex", dg_v3(lo.x / ext.x, lo.y / ext.y, lo.z / ext.z));
    dgi_set_vec3(p, "u_light_color", dd->light_color);
    dgi_set_vec3(p, "u_ambient", dd->ambient);
    dgi_set_float(p, "u_light_steps", (float)dd->light_steps);
}

/* ES 2 scene depth: the box's eye-depth range split into slabs drawn back
 * to front, each at its front depth with the depth test on. */
static void draw_slabs(dg_context *ctx, dgi_program *p, const dg_mat4 *model_view, const dgi_volume_frame *fr) {
    double zmin = INFINITY, zmax = -INFINITY;
    for (int c = 0; c < 8; ++c) {
        dg_vec3 q = dg_mat4_transform_point(*model_view, dg_v3((float)(c & 1), (float)((c >> 1) & 1), (float)(c >> 2)));
        zmin = fmin(zmin, -q.z);
        zmax = fmax(zmax, -q.z);
    }
    dg_mat4 inv_proj;
    double znear = 0.0;
    if (dg_mat4_inverse(fr->proj, &inv_proj)) {
        dg_vec4 nq = dg_mat4_mul_vec4(inv_proj, dg_v4(0, 0, -1, 1));
        if (nq.w != 0.0f) znear = -nq.z / nq.w;
    }
    zmin = fmax(zmin, znear + 1e-6 * fabs(znear));
    const dg_mat4 *mv = model_view;
    dgi_set_vec4(p, "u_eye_row", dg_v4(-mv->m[2], -mv->m[6], -mv->m[10], -mv->m[14]));
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LEQUAL);
    const int K = fr->draw.depth_slabs;
    for (int k = K - 1; k >= 0 && zmax > zmin; --k) {
        double a = zmin + (zmax - zmin) * k / K, b = zmin + (zmax - zmin) * (k + 1) / K;
        dg_vec4 cq = dg_mat4_mul_vec4(fr->proj, dg_v4(0, 0, (float)-a, 1));
        float ndc_z = cq.w != 0.0f ? cq.z / cq.w : 0.0f;
        ndc_z = ndc_z < -1.0f ? -1.0f : (ndc_z > 1.0f ? 1.0f : ndc_z);
        dgi_set_float(p, "u_ndc_z", ndc_z);
        GLint l = dgi_uniform(p, "u_slab");
        if (l >= 0) glUniform2f(l, (float)a, (float)b);
        dgi_draw_fullscreen(ctx);
    }
    glDepthFunc(GL_LESS);
}

/* Leave the state as the rest of DMGL expects it. */
static void unbind_march(dg_context *ctx, int units) {
    for (int u = units - 1; u >= 0; --u) {
        glActiveTexture(GL_TEXTURE0 + (GLenum)u);
        glBindTexture(GL_TEXTURE_2D, 0);
        if (ctx->caps.es3) glBindTexture(GL_TEXTURE_3D, 0);
    }
    glActiveTexture(GL_TEXTURE0);
    glUseProgram(0);
    glDisable(GL_BLEND);
    glDepthMask(GL_TRUE);
    glEnable(GL_DEPTH_TEST);
}

static dg_result march_draw(dg_volume_renderer *r, const dg_volume *vol, const dg_transfer_function *tf,
                            const dgi_volume_frame *fr) {
    static const char *fn = "dg_volume_renderer_draw";
    dg_context *ctx = r->ctx;
    dgi_ray_march *m = r->impl;
    const bool emit = tf->has_emission && vol->temperature != NULL;
    dg_result res = upload_volume(ctx, m, vol, emit, fn);
    if (res != DG_OK) return res;
    res = upload_tf(ctx, m, tf, fn);
    if (res != DG_OK) return res;
    update_box(m, vol, tf, emit);

    /* texture space [0,1]^3 -> clip, and its inverse in double */
    dg_mat4 model_view = tex_to_eye(vol, fr);
    dg_mat4 tex_to_clip = dg_mat4_mul(fr->proj, model_view);
    double md[16], inv[16];
    mat4_to_double(&tex_to_clip, md);
    if (!dgi_inverse4d(md, inv))
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: degenerate view (the view matrices are singular)", fn);
    dg_mat4 invf;
    for (int i = 0; i < 16; ++i) invf.m[i] = (float)inv[i];

    bool depth_tex, slabs;
    GLuint depth_name;
    choose_depth(ctx, m, fr, fn, &depth_tex, &slabs, &depth_name);
    const bool light = dg_vec3_length(fr->draw.light_dir) > 0.0f;
    dgi_program *p = NULL;
    res = get_program(ctx, m, program_key(r, m, vol, fr, emit, light, depth_tex, slabs), &p);
    if (res != DG_OK) return res;

    dgi_program_use(p);
    int units = bind_march(r, m, p, vol, tf, fr, &invf, emit, depth_tex ? depth_name : 0);
    if (light) bind_light(p, vol, fr);
    glEnable(GL_BLEND);
    glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    glDisable(GL_CULL_FACE);
    glDepthMask(GL_FALSE);
    if (!slabs) {
        glDisable(GL_DEPTH_TEST);
        dgi_set_float(p, "u_ndc_z", 0.0f);
        dgi_draw_fullscreen(ctx);
    } else {
        draw_slabs(ctx, p, &model_view, fr);
    }
    unbind_march(ctx, units);
    return dgi_gl_check(ctx, fn);
}

const dgi_volume_renderer_ops dgi_volume_renderer_shader_ops = {
    DG_VOLUME_RAY_MARCH, true, true, true, true, sizeof(dgi_ray_march), NULL, march_destroy, march_draw, NULL};
