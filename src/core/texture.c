/* 2D and cube textures, offscreen render targets, read-back. */
#include "core/texture_internal.h"

#include <math.h>
#include <string.h>

static bool is_pot(int v) { return v > 0 && (v & (v - 1)) == 0; }
static bool is_float_format(dg_format f) { return f == DG_FORMAT_RGBA16F || f == DG_FORMAT_RGBA32F; }
static int format_channels(dg_format f) {
    switch (f) {
    case DG_FORMAT_RGB8: return 3;
    case DG_FORMAT_R8: return 1;
    default: return 4;
    }
}

uint16_t dgi_float_to_half(float f) {
    uint32_t x;
    memcpy(&x, &f, 4);
    uint32_t sign = (x >> 16) & 0x8000u;
    uint32_t mant = x & 0x7FFFFFu;
    int exp = (int)((x >> 23) & 0xFF);
    if (exp == 0xFF) return (uint16_t)(sign | 0x7C00u | (mant ? 0x200u : 0)); /* inf / nan */
    int e = exp - 127 + 15;
    if (e >= 31) return (uint16_t)(sign | 0x7C00u);                          /* overflow: inf */
    if (e <= 0) {                                                            /* subnormal or zero */
        if (e < -10) return (uint16_t)sign;
        mant |= 0x800000u;
        int shift = 14 - e;
        uint32_t half = mant >> shift;
        uint32_t rem = mant & ((1u << shift) - 1), mid = 1u << (shift - 1);
        if (rem > mid || (rem == mid && (half & 1))) half++;
        return (uint16_t)(sign | half);
    }
    uint32_t half = sign | ((uint32_t)e << 10) | (mant >> 13);
    uint32_t rem = mant & 0x1FFFu;
    if (rem > 0x1000u || (rem == 0x1000u && (half & 1))) half++; /* may carry into the exponent: correct */
    return (uint16_t)half;
}

float dgi_half_to_float(uint16_t h) {
    uint32_t sign = (uint32_t)(h & 0x8000u) << 16;
    int exp = (h >> 10) & 0x1F;
    uint32_t mant = h & 0x3FFu;
    uint32_t x;
    if (exp == 0) {
        if (mant == 0) x = sign;
        else {
            float f = ldexpf((float)mant, -24);
            return (h & 0x8000u) ? -f : f;
        }
    } else if (exp == 31) {
        x = sign | 0x7F800000u | (mant << 13);
    } else {
        x = sign | ((uint32_t)(exp - 15 + 127) << 23) | (mant << 13);
    }
    float f;
    memcpy(&f, &x, 4);
    return f;
}

dg_result dgi_texture_gl_format(const dg_context *ctx, dg_format format, GLint *internal, GLenum *fmt, GLenum *type) {
    bool es3 = ctx->caps.es3;
    switch (format) {
    case DG_FORMAT_RGBA8: *internal = GL_RGBA; *fmt = GL_RGBA; *type = GL_UNSIGNED_BYTE; return DG_OK;
    case DG_FORMAT_RGB8: *internal = GL_RGB; *fmt = GL_RGB; *type = GL_UNSIGNED_BYTE; return DG_OK;
    case DG_FORMAT_R8:
        if (es3) { *internal = GL_R8; *fmt = GL_RED; }
        else { *internal = GL_LUMINANCE; *fmt = GL_LUMINANCE; }
        *type = GL_UNSIGNED_BYTE;
        return DG_OK;
    case DG_FORMAT_RGBA16F:
        if (!ctx->caps.half_float_texture)
            return dgi_fail(DG_ERR_UNSUPPORTED, "RGBA16F textures need %s", es3 ? "ES 3" : "GL_OES_texture_half_float");
        if (es3) { *internal = GL_RGBA16F; *fmt = GL_RGBA; *type = GL_HALF_FLOAT; }
        else { *internal = GL_RGBA; *fmt = GL_RGBA; *type = GL_HALF_FLOAT_OES; }
        return DG_OK;
    case DG_FORMAT_RGBA32F:
        if (!ctx->caps.float_texture)
            return dgi_fail(DG_ERR_UNSUPPORTED, "RGBA32F textures need %s", es3 ? "ES 3" : "GL_OES_texture_float");
        *internal = es3 ? GL_RGBA32F : GL_RGBA;
        *fmt = GL_RGBA;
        *type = GL_FLOAT;
        return DG_OK;
    }
    return dgi_fail(DG_ERR_INVALID_ARGUMENT, "unknown texture format %d", (int)format);
}

/* The pixels as GL takes them: float data becomes halves where the upload
 * type is half float (*scratch then owns the copy; free it after use). */
static dg_result upload_pixels(const dg_texture *t, const void *data, uint16_t **scratch, const void **out) {
    *scratch = NULL;
    *out = data;
    if (!data || (t->gl_type != GL_HALF_FLOAT && t->gl_type != GL_HALF_FLOAT_OES)) return DG_OK;
    size_t count = (size_t)t->width * t->height * (size_t)format_channels(t->format);
    uint16_t *halves = dgi_malloc(count * sizeof *halves);
    if (!halves) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "texture upload: out of memory");
    const float *f = data;
    for (size_t i = 0; i < count; ++i) halves[i] = dgi_float_to_half(f[i]);
    *scratch = halves;
    *out = halves;
    return DG_OK;
}

/* Upload one level-0 image. */
static dg_result upload(dg_texture *t, GLenum target, const void *data) {
    uint16_t *scratch;
    const void *src;
    dg_result r = upload_pixels(t, data, &scratch, &src);
    if (r != DG_OK) return r;
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(target, 0, t->internal_format, t->width, t->height, 0, t->gl_format, t->gl_type, src);
    dgi_free(scratch);
    return dgi_gl_check_always(t->ctx, "glTexImage2D");
}

static GLint gl_wrap(dg_wrap w) {
    switch (w) {
    case DG_WRAP_CLAMP: return GL_CLAMP_TO_EDGE;
    case DG_WRAP_MIRROR: return GL_MIRRORED_REPEAT;
    default: return GL_REPEAT;
    }
}

/* ~80 lines: the desc's refusals, each naming the field at fault, then the
 * upload; they read best as one list in the order of dg_texture_desc. */
dg_result dg_texture_create(dg_context *ctx, const dg_texture_desc *desc, dg_texture **out) {
    DGI_CHECK_ARG(out, "dg_texture_create", "out is NULL");
    *out = NULL;
    DGI_CHECK_CTX(ctx, "dg_texture_create");
    DGI_CHECK_ARG(desc, "dg_texture_create", "desc is NULL");
    dgi_ensure_current(ctx);
    const dg_caps *caps = &ctx->caps;
    dg_texture_desc d = *desc;
    if ((unsigned)d.type > DG_TEXTURE_CUBE || (unsigned)d.format > DG_FORMAT_RGBA32F ||
        (unsigned)d.filter > DG_FILTER_NEAREST || (unsigned)d.wrap > DG_WRAP_MIRROR)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_texture_create: unknown type, format, filter or wrap");
    int max = d.type == DG_TEXTURE_CUBE ? caps->max_cube_map_size : caps->max_texture_size;
    if (d.width <= 0 || d.height <= 0 || d.width > max || d.height > max)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_texture_create: size %dx%d out of range 1..%d", d.width, d.height, max);
    if (d.type == DG_TEXTURE_CUBE) {
        if (!caps->cube_map) return dgi_fail(DG_ERR_UNSUPPORTED, "dg_texture_create: cube maps need GL_OES_texture_cube_map");
        if (d.width != d.height)
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_texture_create: cube faces must be square (%dx%d)", d.width, d.height);
    }
    bool pot = is_pot(d.width) && is_pot(d.height);
    if (!pot && !caps->npot && (d.mipmaps || d.wrap != DG_WRAP_CLAMP)) {
        if (dgi_is_fixed(ctx) && !pot)
            return dgi_fail(DG_ERR_UNSUPPORTED, "dg_texture_create: %dx%d is not a power of two (ES 1.1 without NPOT)", d.width, d.height);
        dgi_log(DG_LOG_WARN, "texture %dx%d is not a power of two: using clamp and no mipmaps (no full NPOT support)",
                d.width, d.height);
        d.mipmaps = false;
        d.wrap = DG_WRAP_CLAMP;
    }
    if (dgi_is_fixed(ctx) && d.wrap == DG_WRAP_MIRROR) {
        dgi_log(DG_LOG_WARN, "ES 1.1 has no mirrored repeat: using repeat");
        d.wrap = DG_WRAP_REPEAT;
    }
    if (is_float_format(d.format) && d.mipmaps) {
        dgi_log(DG_LOG_WARN, "float textures are not mipmapped");
        d.mipmaps = false;
    }
    bool linear_ok = !is_float_format(d.format) ||
                     (d.format == DG_FORMAT_RGBA32F ? caps->float_linear : caps->half_float_linear);
    if (d.filter == DG_FILTER_LINEAR && !linear_ok) {
        dgi_log(DG_LOG_WARN, "linear filtering of %s textures unsupported here: using nearest",
                d.format == DG_FORMAT_RGBA32F ? "RGBA32F" : "RGBA16F");
        d.filter = DG_FILTER_NEAREST;
    }

    dg_texture *t = dgi_calloc(1, sizeof *t);
    if (!t) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_texture_create: out of memory");
    t->ctx = ctx;
    dgi_context_attach(ctx, t);
    dgi_context_on_restore(ctx, t, dgi_texture_restore);
    t->type = d.type;
    t->target = d.type == DG_TEXTURE_CUBE ? GL_TEXTURE_CUBE_MAP : GL_TEXTURE_2D;
    t->format = d.format;
    t->width = d.width;
    t->height = d.height;
    t->mipmaps = d.mipmaps;
    dg_result r = dgi_texture_gl_format(ctx, d.format, &t->internal_format, &t->gl_format, &t->gl_type);
    if (r != DG_OK) {
        dg_texture_destroy(t);
        return r;
    }
    t->filter = d.filter;
    t->wrap = d.wrap;
    t->render_target = d.render_target;
    t->keep_copy = !d.no_restore_copy && !d.render_target;
    r = dgi_texture_build_gl(t, d.data);
    int faces = d.type == DG_TEXTURE_CUBE ? 6 : 1;
    size_t bytes = dgi_texture_face_bytes(t);
    for (int f = 0; f < faces && r == DG_OK && t->keep_copy; ++f) {
        if (!d.data[f]) continue;
        t->kept[f] = dgi_malloc(bytes);
        if (!t->kept[f]) r = dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_texture_create: out of memory for the restore copy "
                                                            "(%zu bytes; no_restore_copy keeps none)", bytes);
        else memcpy(t->kept[f], d.data[f], bytes);
    }
    if (r != DG_OK) {
        dg_texture_destroy(t);
        return r;
    }
    *out = t;
    return DG_OK;
}

size_t dgi_texture_face_bytes(const dg_texture *t) {
    size_t per = is_float_format(t->format) ? 4 * sizeof(float) : (size_t)format_channels(t->format);
    return (size_t)t->width * (size_t)t->height * per;
}

dg_result dgi_texture_build_gl(dg_texture *t, const void *const data[6]) {
    dg_context *ctx = t->ctx;
    dg_result r = DG_OK;
    while (glGetError() != GL_NO_ERROR) {
    }
    glGenTextures(1, &t->name);
    glBindTexture(t->target, t->name);
    bool mip = t->mipmaps;
    GLint minf = t->filter == DG_FILTER_NEAREST ? (mip ? GL_NEAREST_MIPMAP_NEAREST : GL_NEAREST)
                                                : (mip ? GL_LINEAR_MIPMAP_LINEAR : GL_LINEAR);
    glTexParameteri(t->target, GL_TEXTURE_MIN_FILTER, minf);
    glTexParameteri(t->target, GL_TEXTURE_MAG_FILTER, t->filter == DG_FILTER_NEAREST ? GL_NEAREST : GL_LINEAR);
    GLint wrap = t->type == DG_TEXTURE_CUBE ? GL_CLAMP_TO_EDGE : gl_wrap(t->wrap);
    glTexParameteri(t->target, GL_TEXTURE_WRAP_S, wrap);
    glTexParameteri(t->target, GL_TEXTURE_WRAP_T, wrap);
#if defined(DMGL_HAVE_FIXED)
    if (dgi_is_fixed(ctx) && mip) glTexParameteri(t->target, GL_GENERATE_MIPMAP, GL_TRUE);
#endif
    int faces = t->type == DG_TEXTURE_CUBE ? 6 : 1;
    for (int f = 0; f < faces && r == DG_OK; ++f) {
        GLenum target = t->type == DG_TEXTURE_CUBE ? (GLenum)(GL_TEXTURE_CUBE_MAP_POSITIVE_X + f) : GL_TEXTURE_2D;
        r = upload(t, target, data ? data[f] : NULL);
    }
    if (r == DG_OK && mip && !dgi_is_fixed(ctx)) {
        glGenerateMipmap(t->target);
        r = dgi_gl_check_always(ctx, "glGenerateMipmap");
    }
    glBindTexture(t->target, 0);
    return r;
}

void dg_texture_destroy(dg_texture *t) {
    if (!t) return;
    if (t->name) {
        dgi_ensure_current(t->ctx);
        glDeleteTextures(1, &t->name);
    }
    for (int f = 0; f < 6; ++f) dgi_free(t->kept[f]);
    dgi_context_detach(t->ctx, t);
    dgi_free(t);
}

dg_result dg_texture_update(dg_texture *t, int face, const void *data) {
    DGI_CHECK_ARG(t, "dg_texture_update", "texture is NULL");
    DGI_CHECK_ALIVE(t->ctx, "dg_texture_update");
    DGI_CHECK_ARG(data, "dg_texture_update", "data is NULL");
    if (t->depth) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_texture_update: a render target's depth texture is written by drawing");
    int faces = t->type == DG_TEXTURE_CUBE ? 6 : 1;
    if (face < 0 || face >= faces)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_texture_update: face %d out of range 0..%d", face, faces - 1);
    dgi_ensure_current(t->ctx);
    glBindTexture(t->target, t->name);
    GLenum target = t->type == DG_TEXTURE_CUBE ? (GLenum)(GL_TEXTURE_CUBE_MAP_POSITIVE_X + face) : GL_TEXTURE_2D;
    uint16_t *scratch;
    const void *src;
    dg_result r = upload_pixels(t, data, &scratch, &src);
    if (r != DG_OK) {
        glBindTexture(t->target, 0);
        return r;
    }
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexSubImage2D(target, 0, 0, 0, t->width, t->height, t->gl_format, t->gl_type, src);
    dgi_free(scratch);
    if (t->mipmaps && !dgi_is_fixed(t->ctx)) glGenerateMipmap(t->target);
    glBindTexture(t->target, 0);
    r = dgi_gl_check_always(t->ctx, "dg_texture_update");
    size_t bytes = dgi_texture_face_bytes(t);
    if (r == DG_OK && t->keep_copy && !t->kept[face]) t->kept[face] = dgi_malloc(bytes);
    if (r == DG_OK && t->keep_copy && !t->kept[face])
        return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_texture_update: out of memory for the restore copy (%zu bytes)", bytes);
    if (r == DG_OK && t->keep_copy) memcpy(t->kept[face], data, bytes);
    return r;
}

void dg_texture_size(const dg_texture *t, int *w, int *h) {
    if (w) *w = t ? t->width : 0;
    if (h) *h = t ? t->height : 0;
}
dg_format dg_texture_format(const dg_texture *t) { return t ? t->format : DG_FORMAT_RGBA8; }
dg_texture_type dg_texture_get_type(const dg_texture *t) { return t ? t->type : DG_TEXTURE_2D; }
unsigned dg_texture_gl_name(const dg_texture *t) { return t ? t->name : 0; }

/* Image rows top-to-bottom -> GL rows bottom-to-top, channels matched. */
static dg_result image_to_gl(const dg_image *img, int channels, uint8_t **out) {
    size_t w = (size_t)img->width, h = (size_t)img->height;
    uint8_t *buf = dgi_malloc(w * h * (size_t)channels);
    if (!buf) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "texture from image: out of memory");
    for (size_t y = 0; y < h; ++y) {
        const uint8_t *src = img->pixels + (h - 1 - y) * w * (size_t)img->channels;
        uint8_t *dst = buf + y * w * (size_t)channels;
        for (size_t x = 0; x < w; ++x) {
            const uint8_t *s = src + x * (size_t)img->channels;
            uint8_t px[4];
            if (img->channels == 1) px[0] = px[1] = px[2] = s[0], px[3] = 255;
            else if (img->channels == 3) px[0] = s[0], px[1] = s[1], px[2] = s[2], px[3] = 255;
            else memcpy(px, s, 4);
            if (channels == 1) dst[x] = img->channels == 1 ? s[0] : (uint8_t)((px[0] * 77 + px[1] * 150 + px[2] * 29) >> 8);
            else memcpy(dst + x * (size_t)channels, px, (size_t)channels);
        }
    }
    *out = buf;
    return DG_OK;
}

static bool image_ok(const dg_image *img) {
    return img && img->pixels && img->width > 0 && img->height > 0 &&
           (img->channels == 1 || img->channels == 3 || img->channels == 4);
}

dg_result dg_texture_from_image(dg_context *ctx, const dg_image *img, const dg_texture_desc *desc, dg_texture **out) {
    DGI_CHECK_ARG(out, "dg_texture_from_image", "out is NULL");
    *out = NULL;
    DGI_CHECK_CTX(ctx, "dg_texture_from_image");
    DGI_CHECK_ARG(image_ok(img), "dg_texture_from_image", "image is NULL or empty");
    dg_texture_desc d;
    memset(&d, 0, sizeof d);
    if (desc) d = *desc;
    if (is_float_format(d.format))
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_texture_from_image: 8-bit images make 8-bit textures");
    d.type = DG_TEXTURE_2D;
    d.width = img->width;
    d.height = img->height;
    uint8_t *buf = NULL;
    dg_result r = image_to_gl(img, format_channels(d.format), &buf);
    if (r != DG_OK) return r;
    d.data[0] = buf;
    r = dg_texture_create(ctx, &d, out);
    dgi_free(buf);
    return r;
}

dg_result dg_texture_load(dg_context *ctx, const char *path, const dg_texture_desc *desc, dg_texture **out) {
    DGI_CHECK_ARG(out, "dg_texture_load", "out is NULL");
    *out = NULL;
    DGI_CHECK_CTX(ctx, "dg_texture_load");
    dg_image img;
    dg_result r = dg_image_load(path, 4, &img);
    if (r != DG_OK) return r;
    dg_texture_desc d;
    memset(&d, 0, sizeof d);
    if (desc) d = *desc;
    else d.mipmaps = true;
    r = dg_texture_from_image(ctx, &img, &d, out);
    dg_image_free(&img);
    return r;
}

dg_result dg_texture_cube_from_images(dg_context *ctx, const dg_image faces[6], const dg_texture_desc *desc, dg_texture **out) {
    DGI_CHECK_ARG(out, "dg_texture_cube_from_images", "out is NULL");
    *out = NULL;
    DGI_CHECK_CTX(ctx, "dg_texture_cube_from_images");
    DGI_CHECK_ARG(faces, "dg_texture_cube_from_images", "faces is NULL");
    for (int f = 0; f < 6; ++f) {
        if (!image_ok(&faces[f]))
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_texture_cube_from_images: face %d is NULL or empty", f);
        if (faces[f].width != faces[0].width || faces[f].height != faces[0].width)
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_texture_cube_from_images: faces must be square and equal (face %d is %dx%d)",
                            f, faces[f].width, faces[f].height);
    }
    dg_texture_desc d;
    memset(&d, 0, sizeof d);
    if (desc) d = *desc;
    if (is_float_format(d.format))
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_texture_cube_from_images: 8-bit images make 8-bit textures");
    d.type = DG_TEXTURE_CUBE;
    d.width = d.height = faces[0].width;
    uint8_t *bufs[6] = {0};
    dg_result r = DG_OK;
    int c = format_channels(d.format);
    for (int f = 0; f < 6 && r == DG_OK; ++f) {
        /* Cube faces are addressed with t growing downwards in the image
         * (the RenderMan convention GL adopted), so rows go in unflipped. */
        size_t n = (size_t)faces[f].width * faces[f].height;
        bufs[f] = dgi_malloc(n * (size_t)c);
        if (!bufs[f]) { r = dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_texture_cube_from_images: out of memory"); break; }
        for (size_t i = 0; i < n; ++i) {
            const uint8_t *s = faces[f].pixels + i * (size_t)faces[f].channels;
            for (int k = 0; k < c; ++k) {
                uint8_t v = faces[f].channels == 1 ? s[0] : k < 3 ? s[k] : (faces[f].channels == 4 ? s[3] : 255);
                bufs[f][i * (size_t)c + (size_t)k] = v;
            }
        }
        d.data[f] = bufs[f];
    }
    if (r == DG_OK) r = dg_texture_create(ctx, &d, out);
    for (int f = 0; f < 6; ++f) dgi_free(bufs[f]);
    return r;
}

/* ---- render targets --------------------------------------------------- */

/* A depth (or, with stencil, depth-stencil on ES 3) texture of the target's
 * size, sampled without comparison and filtered NEAREST (depth textures
 * are not filterable on ES 3 without comparison). */
static dg_result make_depth_texture(dg_context *ctx, const dg_render_target_desc *d, dg_texture **out) {
    dg_texture *t = dgi_calloc(1, sizeof *t);
    if (!t) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_render_target_create: out of memory");
    t->ctx = ctx;
    dgi_context_attach(ctx, t);
    dgi_context_on_restore(ctx, t, dgi_texture_restore);
    t->target = GL_TEXTURE_2D;
    t->type = DG_TEXTURE_2D;
    t->format = DG_FORMAT_R8;
    t->width = d->width;
    t->height = d->height;
    t->depth = true;
    if (ctx->caps.es3) {
        t->internal_format = d->stencil ? GL_DEPTH24_STENCIL8 : GL_DEPTH_COMPONENT24;
        t->gl_format = d->stencil ? GL_DEPTH_STENCIL : GL_DEPTH_COMPONENT;
        t->gl_type = d->stencil ? GL_UNSIGNED_INT_24_8 : GL_UNSIGNED_INT;
    } else { /* GL_OES_depth_texture: unsized */
        t->internal_format = GL_DEPTH_COMPONENT;
        t->gl_format = GL_DEPTH_COMPONENT;
        t->gl_type = GL_UNSIGNED_INT;
    }
    dg_result r = dgi_depth_texture_build_gl(t);
    if (r != DG_OK) {
        dg_texture_destroy(t);
        return r;
    }
    *out = t;
    return DG_OK;
}

dg_result dgi_depth_texture_build_gl(dg_texture *t) {
    glGenTextures(1, &t->name);
    glBindTexture(GL_TEXTURE_2D, t->name);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glTexImage2D(GL_TEXTURE_2D, 0, t->internal_format, t->width, t->height, 0, t->gl_format, t->gl_type, NULL);
    glBindTexture(GL_TEXTURE_2D, 0);
    return dgi_gl_check_always(t->ctx, "dg_render_target_create (depth texture)");
}

/* ES 3 anti-aliased target: the complete single-sample FBO (colour texture)
 * becomes the resolve FBO; draws go to multisampled colour and depth
 * renderbuffers (the depth renderbuffer moves there). */
static dg_result make_multisampled(dg_context *ctx, dg_render_target *rt, int samples) {
    static const GLenum sized[] = {GL_RGBA8, GL_RGB8, GL_R8, GL_RGBA16F, GL_RGBA32F};
    rt->resolve_fbo = rt->fbo;
    rt->fbo = 0;
    glBindFramebuffer(GL_FRAMEBUFFER, rt->resolve_fbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, 0);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_STENCIL_ATTACHMENT, GL_RENDERBUFFER, 0);
    glGenRenderbuffers(1, &rt->msaa_color_rb);
    glBindRenderbuffer(GL_RENDERBUFFER, rt->msaa_color_rb);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, sized[rt->color->format], rt->width, rt->height);
    GLint granted = 0;
    glGetRenderbufferParameteriv(GL_RENDERBUFFER, GL_RENDERBUFFER_SAMPLES, &granted);
    glGenFramebuffers(1, &rt->fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, rt->fbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rt->msaa_color_rb);
    if (rt->depth_rb) {
        glBindRenderbuffer(GL_RENDERBUFFER, rt->depth_rb);
        glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, rt->has_stencil ? GL_DEPTH24_STENCIL8 : GL_DEPTH_COMPONENT24,
                                         rt->width, rt->height);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, rt->depth_rb);
        if (rt->has_stencil) glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_STENCIL_ATTACHMENT, GL_RENDERBUFFER, rt->depth_rb);
    }
    GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    dg_result r = dgi_gl_check_always(ctx, "dg_render_target_create (multisampled)");
    if (r == DG_OK && status != GL_FRAMEBUFFER_COMPLETE)
        r = dgi_fail(DG_ERR_UNSUPPORTED, "dg_render_target_create: %d-sample framebuffer incomplete (status 0x%04x) for format %d",
                     samples, status, (int)rt->color->format);
    rt->samples = granted > 1 ? granted : samples;
    return r;
}

dg_result dgi_render_target_build_gl(dg_render_target *rt) {
    dg_context *ctx = rt->ctx;
    const dg_caps *caps = &ctx->caps;
    const dg_render_target_desc d = rt->desc;
    bool want_depth = !d.no_depth;
    int samples = rt->samples_asked;
    dg_result r = DG_OK;
    dgi_fbo_api *f = &ctx->fbo;
    while (glGetError() != GL_NO_ERROR) {
    }
    dgi_fb_state saved;
    dgi_fb_save(ctx, &saved);
    f->gen_framebuffers(1, &rt->fbo);
    f->bind_framebuffer(GL_FRAMEBUFFER, rt->fbo);
    if (rt->color)
        f->framebuffer_texture_2d(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, rt->color->name, 0);
    else
        f->framebuffer_texture_2d(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_CUBE_MAP_POSITIVE_X, rt->cube->name, 0);
    if (d.depth_texture) {
        if (!rt->depth_tex) r = make_depth_texture(ctx, &d, &rt->depth_tex); /* kept by a restore */
        if (r == DG_OK) {
            f->framebuffer_texture_2d(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, rt->depth_tex->name, 0);
            if (d.stencil) {
                f->framebuffer_texture_2d(GL_FRAMEBUFFER, GL_STENCIL_ATTACHMENT, GL_TEXTURE_2D, rt->depth_tex->name, 0);
                rt->has_stencil = true;
            }
        }
    } else if (want_depth || d.stencil) {
        f->gen_renderbuffers(1, &rt->depth_rb);
        f->bind_renderbuffer(GL_RENDERBUFFER, rt->depth_rb);
        if (d.stencil && caps->fbo_packed_depth_stencil) {
            f->renderbuffer_storage(GL_RENDERBUFFER, GL_DEPTH24_STENCIL8_OES, d.width, d.height);
            f->framebuffer_renderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, rt->depth_rb);
            f->framebuffer_renderbuffer(GL_FRAMEBUFFER, GL_STENCIL_ATTACHMENT, GL_RENDERBUFFER, rt->depth_rb);
            rt->has_stencil = true;
        } else {
            f->renderbuffer_storage(GL_RENDERBUFFER, caps->fbo_depth24 ? GL_DEPTH_COMPONENT24_OES : GL_DEPTH_COMPONENT16,
                                    d.width, d.height);
            f->framebuffer_renderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, rt->depth_rb);
            if (d.stencil) {
                f->gen_renderbuffers(1, &rt->stencil_rb);
                f->bind_renderbuffer(GL_RENDERBUFFER, rt->stencil_rb);
                f->renderbuffer_storage(GL_RENDERBUFFER, GL_STENCIL_INDEX8_OES, d.width, d.height);
                f->framebuffer_renderbuffer(GL_FRAMEBUFFER, GL_STENCIL_ATTACHMENT, GL_RENDERBUFFER, rt->stencil_rb);
                rt->has_stencil = true;
            }
        }
    }
    GLenum status = f->check_framebuffer_status(GL_FRAMEBUFFER);
    if (r == DG_OK) r = dgi_gl_check_always(ctx, "dg_render_target_create");
    if (r == DG_OK && status != GL_FRAMEBUFFER_COMPLETE)
        r = dgi_fail(DG_ERR_UNSUPPORTED, "dg_render_target_create: framebuffer incomplete (status 0x%04x) for %dx%d format %d",
                     status, d.width, d.height, (int)d.color_format);
    rt->samples = 1;
    if (r == DG_OK && samples > 1) r = make_multisampled(ctx, rt, samples);
    dgi_fb_restore(ctx, &saved); /* the caller's binding and viewport, origin included */
    return r;
}

/* ~80 lines: the desc's refusals against the context's caps, each naming
 * the field at fault, then the attachments (make_multisampled and the
 * completeness check). */
dg_result dg_render_target_create(dg_context *ctx, const dg_render_target_desc *desc, dg_render_target **out) {
    DGI_CHECK_ARG(out, "dg_render_target_create", "out is NULL");
    *out = NULL;
    DGI_CHECK_CTX(ctx, "dg_render_target_create");
    DGI_CHECK_ARG(desc, "dg_render_target_create", "desc is NULL");
    dgi_ensure_current(ctx);
    const dg_caps *caps = &ctx->caps;
    if (!caps->fbo) return dgi_fail(DG_ERR_UNSUPPORTED, "dg_render_target_create: no framebuffer objects on this context");
    dg_render_target_desc d = *desc;
    if (d.cube) {
        if (d.cube->type != DG_TEXTURE_CUBE)
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_render_target_create: desc.cube is not a cube texture");
        d.width = d.cube->width;
        d.height = d.cube->height;
        d.color_format = d.cube->format;
    }
    int max = caps->max_renderbuffer_size > 0 ? caps->max_renderbuffer_size : caps->max_texture_size;
    if (max > caps->max_texture_size) max = caps->max_texture_size;
    if (d.width <= 0 || d.height <= 0 || d.width > max || d.height > max)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_render_target_create: size %dx%d out of range 1..%d", d.width, d.height, max);
    if ((unsigned)d.color_format > DG_FORMAT_RGBA32F)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_render_target_create: unknown colour format");
    if (d.color_format == DG_FORMAT_RGBA32F && !caps->float_render)
        return dgi_fail(DG_ERR_UNSUPPORTED, "dg_render_target_create: RGBA32F is not colour-renderable here (%s)",
                        caps->es3 ? "needs GL_EXT_color_buffer_float" : "ES 2 has no float render targets");
    if (d.color_format == DG_FORMAT_RGBA16F && !caps->half_float_render)
        return dgi_fail(DG_ERR_UNSUPPORTED, "dg_render_target_create: RGBA16F is not colour-renderable here (%s)",
                        caps->es3 ? "needs GL_EXT_color_buffer_(half_)float" : "needs GL_EXT_color_buffer_half_float");
    if (d.depth_texture) {
        if (d.no_depth)
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_render_target_create: depth_texture with no_depth");
        if (!caps->depth_texture)
            return dgi_fail(DG_ERR_UNSUPPORTED, "dg_render_target_create: depth textures need ES 3 or GL_OES_depth_texture%s",
                            dgi_is_fixed(ctx) ? " (and a shader pipeline to read them; this is ES 1.1)" : "");
        if (d.stencil && !caps->es3)
            return dgi_fail(DG_ERR_UNSUPPORTED,
                            "dg_render_target_create: a depth texture with stencil needs ES 3 (packed depth-stencil textures)");
    }
    if (d.stencil && !caps->fbo_packed_depth_stencil && !caps->fbo_separate_depth_stencil)
        return dgi_fail(DG_ERR_UNSUPPORTED,
                        "dg_render_target_create: stencil needs packed depth-stencil (GL_OES_packed_depth_stencil) on this context");
    if (d.samples < 0 || d.samples > 64)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_render_target_create: samples %d out of range 0..64", d.samples);
    if (d.samples > 1 && (d.cube || d.depth_texture))
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_render_target_create: samples > 1 with a cube or depth_texture target");
    /* Multisampled renderbuffers are ES 3 (max_samples is 1 elsewhere). */
    int samples = d.samples > caps->max_samples ? caps->max_samples : d.samples;

    dg_render_target *rt = dgi_calloc(1, sizeof *rt);
    if (!rt) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_render_target_create: out of memory");
    rt->ctx = ctx;
    dgi_context_attach(ctx, rt);
    dgi_context_on_restore(ctx, rt, dgi_render_target_restore);
    rt->width = d.width;
    rt->height = d.height;
    rt->cube = d.cube;
    dg_result r = DG_OK;
    if (!d.cube) {
        dg_texture_desc td;
        memset(&td, 0, sizeof td);
        td.width = d.width;
        td.height = d.height;
        td.format = d.color_format;
        td.filter = d.filter;
        td.wrap = d.wrap == DG_WRAP_REPEAT ? DG_WRAP_CLAMP : d.wrap; /* zero means clamp here */
        td.render_target = true;
        r = dg_texture_create(ctx, &td, &rt->color);
        if (r != DG_OK) {
            dgi_context_detach(ctx, rt);
            dgi_free(rt);
            return r;
        }
    }
    rt->desc = d;
    rt->samples_asked = samples;
    r = dgi_render_target_build_gl(rt);
    if (r != DG_OK) {
        dg_render_target_destroy(rt);
        return r;
    }
    *out = rt;
    return DG_OK;
}

void dg_render_target_destroy(dg_render_target *rt) {
    if (!rt) return;
    dg_context *ctx = rt->ctx;
    dgi_ensure_current(ctx);
    if (ctx->bound_fbo == rt->fbo && rt->fbo) dgi_bind_framebuffer(ctx, 0, ctx->width, ctx->height);
    if (ctx->bound_fbo == rt->fbo && rt->fbo) ctx->bound_resolve_fbo = 0; /* nothing left to resolve into */
    if (rt->fbo) ctx->fbo.delete_framebuffers(1, &rt->fbo);
    if (rt->resolve_fbo) ctx->fbo.delete_framebuffers(1, &rt->resolve_fbo);
    if (rt->msaa_color_rb) ctx->fbo.delete_renderbuffers(1, &rt->msaa_color_rb);
    if (rt->depth_rb) ctx->fbo.delete_renderbuffers(1, &rt->depth_rb);
    if (rt->stencil_rb) ctx->fbo.delete_renderbuffers(1, &rt->stencil_rb);
    dg_texture_destroy(rt->color);
    dg_texture_destroy(rt->depth_tex);
    dgi_context_detach(ctx, rt);
    dgi_free(rt);
}

dg_result dg_render_target_bind(dg_render_target *rt) {
    DGI_CHECK_ARG(rt, "dg_render_target_bind", "render target is NULL");
    DGI_CHECK_ALIVE(rt->ctx, "dg_render_target_bind");
    dgi_ensure_current(rt->ctx);
    dgi_bind_framebuffer(rt->ctx, rt->fbo, rt->width, rt->height);
    rt->ctx->bound_format = rt->color ? (int)rt->color->format : (int)rt->cube->format;
    rt->ctx->bound_resolve_fbo = rt->resolve_fbo;
    rt->ctx->bound_resolve_size[0] = rt->width;
    rt->ctx->bound_resolve_size[1] = rt->height;
    return dgi_gl_check(rt->ctx, "dg_render_target_bind");
}

dg_result dg_render_target_set_face(dg_render_target *rt, dg_cube_face face) {
    DGI_CHECK_ARG(rt, "dg_render_target_set_face", "render target is NULL");
    DGI_CHECK_ALIVE(rt->ctx, "dg_render_target_set_face");
    if (!rt->cube) return dgi_fail(DG_ERR_STATE, "dg_render_target_set_face: not a cube-map target");
    if ((unsigned)face > DG_CUBE_NEG_Z) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_render_target_set_face: face %d", (int)face);
    dgi_ensure_current(rt->ctx);
    dgi_bind_framebuffer(rt->ctx, rt->fbo, rt->width, rt->height);
    rt->ctx->fbo.framebuffer_texture_2d(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_CUBE_MAP_POSITIVE_X + (GLenum)face,
                                        rt->cube->name, 0);
    rt->ctx->bound_format = (int)rt->cube->format;
    return dgi_gl_check(rt->ctx, "dg_render_target_set_face");
}

dg_texture *dg_render_target_texture(dg_render_target *rt) {
    if (rt && rt->resolve_fbo && rt->ctx->bound_fbo == rt->fbo) dgi_resolve_bound(rt->ctx); /* the texture as drawn so far */
    return rt ? rt->color : NULL;
}
int dg_render_target_samples(const dg_render_target *rt) { return rt ? rt->samples : 0; }
const dg_texture *dg_render_target_depth_texture(const dg_render_target *rt) { return rt ? rt->depth_tex : NULL; }

void dg_render_target_size(const dg_render_target *rt, int *w, int *h) {
    if (w) *w = rt ? rt->width : 0;
    if (h) *h = rt ? rt->height : 0;
}

/* ---- read-back --------------------------------------------------------- */

static dg_result check_rect(dg_context *ctx, const char *fn, int x, int y, int w, int h) {
    int vw = ctx->viewport[2] / dgi_fb_scale(ctx), vh = ctx->viewport[3] / dgi_fb_scale(ctx); /* the caller's pixels */
    if (!dgi_rect_in_bounds(x, y, w, h, vw, vh))
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: rectangle %d,%d %dx%d outside the %dx%d framebuffer", fn, x, y, w, h, vw, vh);
    return DG_OK;
}

dg_result dg_read_pixels(dg_context *ctx, int x, int y, int w, int h, dg_image *out) {
    DGI_CHECK_ARG(out, "dg_read_pixels", "out is NULL");
    memset(out, 0, sizeof *out);
    DGI_CHECK_CTX(ctx, "dg_read_pixels");
    dgi_ensure_current(ctx);
    dg_result r = check_rect(ctx, "dg_read_pixels", x, y, w, h);
    if (r != DG_OK) return r;
    r = dg_image_alloc(w, h, 4, out);
    if (r != DG_OK) return r;
    uint8_t *tmp = dgi_calloc((size_t)w * h, 4); /* zeroed: never uninitialised bytes, whatever the GL did */
    if (!tmp) {
        dg_image_free(out);
        return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_read_pixels: out of memory");
    }
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    bool resolved = dgi_read_begin(ctx); /* multisampled: read the resolved image */
    glReadPixels(x, y, w, h, GL_RGBA, GL_UNSIGNED_BYTE, tmp);
    if (resolved) dgi_read_end(ctx);
    for (int row = 0; row < h; ++row) memcpy(out->pixels + (size_t)row * w * 4, tmp + (size_t)(h - 1 - row) * w * 4, (size_t)w * 4);
    dgi_free(tmp);
    r = dgi_gl_check_always(ctx, "dg_read_pixels");
    if (r != DG_OK) dg_image_free(out);
    return r;
}

static dg_result read_pixels_float(dg_context *ctx, int x, int y, int w, int h, float *out);

dg_result dg_read_pixels_float(dg_context *ctx, int x, int y, int w, int h, float *out) {
    DGI_CHECK_CTX(ctx, "dg_read_pixels_float");
    DGI_CHECK_ARG(out, "dg_read_pixels_float", "out is NULL");
    dgi_ensure_current(ctx);
    dg_result r = check_rect(ctx, "dg_read_pixels_float", x, y, w, h);
    if (r != DG_OK) return r;
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    if (dgi_read_begin(ctx)) {
        dg_result rr = read_pixels_float(ctx, x, y, w, h, out);
        dgi_read_end(ctx);
        return rr;
    }
    return read_pixels_float(ctx, x, y, w, h, out);
}

static dg_result read_pixels_float(dg_context *ctx, int x, int y, int w, int h, float *out) {
    size_t n = (size_t)w * h * 4;
    bool is_float = ctx->bound_fbo && (ctx->bound_format == DG_FORMAT_RGBA32F || ctx->bound_format == DG_FORMAT_RGBA16F);
    if (is_float) {
        if (ctx->caps.es3) {
            glReadPixels(x, y, w, h, GL_RGBA, GL_FLOAT, out);
            return dgi_gl_check_always(ctx, "dg_read_pixels_float");
        }
        GLint fmt = 0, type = 0;
        glGetIntegerv(GL_IMPLEMENTATION_COLOR_READ_FORMAT, &fmt);
        glGetIntegerv(GL_IMPLEMENTATION_COLOR_READ_TYPE, &type);
        if (fmt == GL_RGBA && type == GL_FLOAT) {
            glReadPixels(x, y, w, h, GL_RGBA, GL_FLOAT, out);
            return dgi_gl_check_always(ctx, "dg_read_pixels_float");
        }
        if (fmt == GL_RGBA && (type == GL_HALF_FLOAT_OES || type == GL_HALF_FLOAT)) {
            uint16_t *tmp = dgi_calloc(n, sizeof *tmp);
            if (!tmp) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_read_pixels_float: out of memory");
            glReadPixels(x, y, w, h, GL_RGBA, (GLenum)type, tmp);
            for (size_t i = 0; i < n; ++i) out[i] = dgi_half_to_float(tmp[i]);
            dgi_free(tmp);
            return dgi_gl_check_always(ctx, "dg_read_pixels_float");
        }
        return dgi_fail(DG_ERR_UNSUPPORTED, "dg_read_pixels_float: float read-back unsupported on this context");
    }
    uint8_t *tmp = dgi_calloc(n, 1);
    if (!tmp) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_read_pixels_float: out of memory");
    glReadPixels(x, y, w, h, GL_RGBA, GL_UNSIGNED_BYTE, tmp);
    for (size_t i = 0; i < n; ++i) out[i] = tmp[i] / 255.0f;
    dgi_free(tmp);
    return dgi_gl_check_always(ctx, "dg_read_pixels_float");
}

dg_result dg_save_framebuffer_png(dg_context *ctx, const char *path) {
    DGI_CHECK_CTX(ctx, "dg_save_framebuffer_png");
    DGI_CHECK_ARG(path, "dg_save_framebuffer_png", "path is NULL");
    dg_image img;
    int scale = dgi_fb_scale(ctx); /* a supersampled default framebuffer is saved at its real size */
    dg_result r = dg_read_pixels(ctx, 0, 0, ctx->viewport[2] / scale, ctx->viewport[3] / scale, &img);
    if (r != DG_OK) return r;
    r = dg_image_save_png(&img, path);
    dg_image_free(&img);
    return r;
}
