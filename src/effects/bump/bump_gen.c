/* Normal maps from height maps (classic dgGenBump): central differences in
 * texel units, wrapped or one-sided at the borders; GL-free except for the
 * texture helper. Encoding and conventions: include/dmgl/effect_bump.h. */
#include "core/internal.h"
#include "dmgl/effect_bump.h"
#include "dmgl/texture.h"

#include <math.h>
#include <string.h>

#define DGI_BUMP_MAX_DIM 32768 /* as dg_image_alloc */

static dg_result gen_settings(const dg_bump_gen_desc *desc, const char *fn, float *strength, dg_bump_edge *edge) {
    dg_bump_gen_desc d;
    memset(&d, 0, sizeof d);
    if (desc) d = *desc;
    if (!dgi_finite(d.strength)) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: strength is NaN or infinite", fn);
    if ((unsigned)d.edge > DG_BUMP_EDGE_CLAMP) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: unknown edge mode %d", fn, (int)d.edge);
    *strength = d.strength == 0.0f ? 1.0f : d.strength;
    *edge = d.edge;
    return DG_OK;
}

/* Derivative of row/column samples h[i * stride], i in 0..n-1, at i. */
static float diff(const float *h, size_t stride, int n, int i, dg_bump_edge edge) {
    if (n == 1) return 0.0f;
    if (edge == DG_BUMP_EDGE_WRAP) {
        int a = i == 0 ? n - 1 : i - 1, b = i == n - 1 ? 0 : i + 1;
        return 0.5f * (h[(size_t)b * stride] - h[(size_t)a * stride]);
    }
    if (i == 0) return h[stride] - h[0];
    if (i == n - 1) return h[(size_t)(n - 1) * stride] - h[(size_t)(n - 2) * stride];
    return 0.5f * (h[(size_t)(i + 1) * stride] - h[(size_t)(i - 1) * stride]);
}

static uint8_t encode(float v) {
    float c = roundf(128.0f + 127.0f * v);
    return (uint8_t)(c < 0.0f ? 0.0f : c > 255.0f ? 255.0f : c);
}

static dg_result generate(const float *h, int w, int ht, float s, dg_bump_edge edge, const char *fn, dg_image *out) {
    dg_result r = dg_image_alloc(w, ht, 3, out);
    if (r != DG_OK) return dgi_fail(r, "%s: cannot allocate the %dx%d normal map", fn, w, ht);
    for (int y = 0; y < ht; ++y) {
        const float *row = h + (size_t)y * (size_t)w;
        for (int x = 0; x < w; ++x) {
            float dx = diff(row, 1, w, x, edge);
            float dy = diff(h + x, (size_t)w, ht, y, edge);
            /* rows run down the image while +v (the bitangent) points up it */
            float nx = -s * dx, ny = s * dy, inv = 1.0f / sqrtf(nx * nx + ny * ny + 1.0f);
            uint8_t *p = dg_image_at(out, x, y);
            p[0] = encode(nx * inv);
            p[1] = encode(ny * inv);
            p[2] = encode(inv);
        }
    }
    return DG_OK;
}

static bool size_ok(int w, int h) { return w > 0 && h > 0 && w <= DGI_BUMP_MAX_DIM && h <= DGI_BUMP_MAX_DIM; }

dg_result dg_bump_normal_map_from_heights(const float *heights, int width, int height, const dg_bump_gen_desc *desc,
                                          dg_image *out) {
    static const char *fn = "dg_bump_normal_map_from_heights";
    DGI_CHECK_ARG(out, fn, "out is NULL");
    memset(out, 0, sizeof *out);
    DGI_CHECK_ARG(heights, fn, "heights is NULL");
    if (!size_ok(width, height))
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: size %dx%d out of range 1..%d", fn, width, height, DGI_BUMP_MAX_DIM);
    float s = 1.0f;
    dg_bump_edge edge = DG_BUMP_EDGE_WRAP;
    dg_result r = gen_settings(desc, fn, &s, &edge);
    if (r != DG_OK) return r;
    size_t n = (size_t)width * (size_t)height;
    for (size_t i = 0; i < n; ++i)
        if (!dgi_finite(heights[i]))
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: height %zu (x %d, y %d) is NaN or infinite", fn, i,
                            (int)(i % (size_t)width), (int)(i / (size_t)width));
    return generate(heights, width, height, s, edge, fn, out);
}

dg_result dg_bump_normal_map(const dg_image *img, const dg_bump_gen_desc *desc, dg_image *out) {
    static const char *fn = "dg_bump_normal_map";
    DGI_CHECK_ARG(out, fn, "out is NULL");
    memset(out, 0, sizeof *out);
    DGI_CHECK_ARG(img, fn, "height map is NULL");
    DGI_CHECK_ARG(img->pixels, fn, "height map has no pixels");
    if (!size_ok(img->width, img->height))
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: size %dx%d out of range 1..%d", fn, img->width, img->height,
                        DGI_BUMP_MAX_DIM);
    if (img->channels != 1 && img->channels != 3 && img->channels != 4)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: %d channels (1, 3 or 4 supported)", fn, img->channels);
    float s = 1.0f;
    dg_bump_edge edge = DG_BUMP_EDGE_WRAP;
    dg_result r = gen_settings(desc, fn, &s, &edge);
    if (r != DG_OK) return r;
    size_t n = (size_t)img->width * (size_t)img->height;
    float *h = dgi_calloc(n, sizeof *h);
    if (!h) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory", fn);
    const int c = img->channels;
    for (size_t i = 0; i < n; ++i) {
        const uint8_t *p = img->pixels + i * (size_t)c;
        float v = c == 1 ? p[0] : 0.2126f * p[0] + 0.7152f * p[1] + 0.0722f * p[2];
        h[i] = v * (1.0f / 255.0f);
    }
    r = generate(h, img->width, img->height, s, edge, fn, out);
    dgi_free(h);
    return r;
}

dg_result dg_bump_normal_texture(dg_context *ctx, const dg_image *height_map, const dg_bump_gen_desc *desc,
                                 dg_texture **out) {
    DGI_CHECK_ARG(out, "dg_bump_normal_texture", "out is NULL");
    *out = NULL;
    DGI_CHECK_ARG(ctx, "dg_bump_normal_texture", "context is NULL");
    dg_image nm;
    dg_result r = dg_bump_normal_map(height_map, desc, &nm);
    if (r != DG_OK) return r;
    dg_texture_desc td;
    memset(&td, 0, sizeof td);
    td.format = DG_FORMAT_RGB8;
    td.mipmaps = true; /* dg_texture_create drops them where NPOT forbids */
    td.wrap = desc && desc->edge == DG_BUMP_EDGE_CLAMP ? DG_WRAP_CLAMP : DG_WRAP_REPEAT;
    r = dg_texture_from_image(ctx, &nm, &td, out);
    dg_image_free(&nm);
    return r;
}

void dg_bump_decode(const uint8_t rgb[3], float n[3]) {
    if (!rgb || !n) return;
    float x = (rgb[0] - 128.0f) / 127.0f, y = (rgb[1] - 128.0f) / 127.0f, z = (rgb[2] - 128.0f) / 127.0f;
    float l = sqrtf(x * x + y * y + z * z);
    if (l < 1e-6f) {
        n[0] = 0.0f;
        n[1] = 0.0f;
        n[2] = 1.0f;
        return;
    }
    n[0] = x / l;
    n[1] = y / l;
    n[2] = z / l;
}
