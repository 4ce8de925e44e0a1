/* Host images: stb_image / stb_image_write (Debian libstb) for files. */
#include "core/internal.h"
#include "dmgl/image.h"

#include <math.h>
#include <stb_image.h>
#include <stb_image_write.h>
#include <string.h>

#define DGI_MAX_IMAGE_DIM 32768

dg_result dg_image_alloc(int w, int h, int c, dg_image *out) {
    DGI_CHECK_ARG(out, "dg_image_alloc", "out is NULL");
    memset(out, 0, sizeof *out);
    if (w <= 0 || h <= 0 || w > DGI_MAX_IMAGE_DIM || h > DGI_MAX_IMAGE_DIM)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_image_alloc: size %dx%d out of range 1..%d", w, h, DGI_MAX_IMAGE_DIM);
    if (c != 1 && c != 3 && c != 4)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_image_alloc: %d channels (1, 3 or 4 supported)", c);
    out->pixels = dgi_calloc((size_t)w * (size_t)h, (size_t)c);
    if (!out->pixels) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_image_alloc: %dx%dx%d: out of memory", w, h, c);
    out->width = w;
    out->height = h;
    out->channels = c;
    return DG_OK;
}

void dg_image_free(dg_image *img) {
    if (!img) return;
    free(img->pixels);
    memset(img, 0, sizeof *img);
}

static dg_result from_stb(unsigned char *data, int w, int h, int n, int want, const char *what, dg_image *out) {
    if (!data) return dgi_fail(DG_ERR_FORMAT, "dg_image_load: %s: %s", what, stbi_failure_reason());
    int c = want ? want : n;
    if (c == 2) c = 4; /* grey+alpha has no format of ours: expand */
    dg_result r = dg_image_alloc(w, h, c, out);
    if (r != DG_OK) {
        stbi_image_free(data);
        return r;
    }
    int src_c = want ? want : n;
    if (src_c == c) {
        memcpy(out->pixels, data, (size_t)w * h * c);
    } else { /* grey+alpha -> RGBA */
        for (size_t i = 0; i < (size_t)w * h; ++i) {
            out->pixels[i * 4 + 0] = out->pixels[i * 4 + 1] = out->pixels[i * 4 + 2] = data[i * 2];
            out->pixels[i * 4 + 3] = data[i * 2 + 1];
        }
    }
    stbi_image_free(data);
    return DG_OK;
}

dg_result dg_image_load(const char *path, int channels, dg_image *out) {
    DGI_CHECK_ARG(out, "dg_image_load", "out is NULL");
    memset(out, 0, sizeof *out);
    DGI_CHECK_ARG(path, "dg_image_load", "path is NULL");
    DGI_CHECK_ARG(channels == 0 || channels == 1 || channels == 3 || channels == 4, "dg_image_load",
                  "channels must be 0, 1, 3 or 4");
    FILE *f = fopen(path, "rb");
    if (!f) return dgi_fail(DG_ERR_IO, "dg_image_load: cannot open \"%s\"", path);
    int w, h, n;
    if (!stbi_info_from_file(f, &w, &h, &n)) {
        fclose(f);
        return dgi_fail(DG_ERR_FORMAT, "dg_image_load: \"%s\" is not a readable image (%s)", path, stbi_failure_reason());
    }
    if (w > DGI_MAX_IMAGE_DIM || h > DGI_MAX_IMAGE_DIM) {
        fclose(f);
        return dgi_fail(DG_ERR_FORMAT, "dg_image_load: \"%s\" is %dx%d, larger than %d", path, w, h, DGI_MAX_IMAGE_DIM);
    }
    unsigned char *data = stbi_load_from_file(f, &w, &h, &n, channels);
    fclose(f);
    return from_stb(data, w, h, n, channels, path, out);
}

dg_result dg_image_load_memory(const void *mem, size_t size, int channels, dg_image *out) {
    DGI_CHECK_ARG(out, "dg_image_load_memory", "out is NULL");
    memset(out, 0, sizeof *out);
    DGI_CHECK_ARG(mem && size > 0 && size < (size_t)1 << 31, "dg_image_load_memory", "data is NULL or size out of range");
    DGI_CHECK_ARG(channels == 0 || channels == 1 || channels == 3 || channels == 4, "dg_image_load_memory",
                  "channels must be 0, 1, 3 or 4");
    int w, h, n;
    if (!stbi_info_from_memory(mem, (int)size, &w, &h, &n))
        return dgi_fail(DG_ERR_FORMAT, "dg_image_load_memory: not a readable image (%s)", stbi_failure_reason());
    if (w > DGI_MAX_IMAGE_DIM || h > DGI_MAX_IMAGE_DIM)
        return dgi_fail(DG_ERR_FORMAT, "dg_image_load_memory: %dx%d larger than %d", w, h, DGI_MAX_IMAGE_DIM);
    unsigned char *data = stbi_load_from_memory(mem, (int)size, &w, &h, &n, channels);
    return from_stb(data, w, h, n, channels, "memory", out);
}

static bool image_valid(const dg_image *img) {
    return img && img->pixels && img->width > 0 && img->height > 0 &&
           (img->channels == 1 || img->channels == 3 || img->channels == 4);
}

dg_result dg_image_save_png(const dg_image *img, const char *path) {
    DGI_CHECK_ARG(image_valid(img), "dg_image_save_png", "image is NULL or empty");
    DGI_CHECK_ARG(path, "dg_image_save_png", "path is NULL");
    if (!stbi_write_png(path, img->width, img->height, img->channels, img->pixels, img->width * img->channels))
        return dgi_fail(DG_ERR_IO, "dg_image_save_png: cannot write \"%s\"", path);
    return DG_OK;
}

dg_result dg_image_copy(const dg_image *src, dg_image *out) {
    DGI_CHECK_ARG(out, "dg_image_copy", "out is NULL");
    memset(out, 0, sizeof *out);
    DGI_CHECK_ARG(image_valid(src), "dg_image_copy", "source image is NULL or empty");
    dg_result r = dg_image_alloc(src->width, src->height, src->channels, out);
    if (r == DG_OK) memcpy(out->pixels, src->pixels, (size_t)src->width * src->height * src->channels);
    return r;
}

dg_result dg_image_checker(int w, int h, int cells, const uint8_t a[4], const uint8_t b[4], dg_image *out) {
    DGI_CHECK_ARG(out, "dg_image_checker", "out is NULL");
    memset(out, 0, sizeof *out);
    DGI_CHECK_ARG(a && b, "dg_image_checker", "colours are NULL");
    DGI_CHECK_ARG(cells > 0, "dg_image_checker", "cells must be > 0");
    dg_result r = dg_image_alloc(w, h, 4, out);
    if (r != DG_OK) return r;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            int cx = (int)((long long)x * cells / w), cy = (int)((long long)y * cells / h);
            memcpy(dg_image_at(out, x, y), ((cx + cy) & 1) ? b : a, 4);
        }
    return DG_OK;
}

dg_result dg_image_gradient(int w, int h, const uint8_t top[4], const uint8_t bottom[4], dg_image *out) {
    DGI_CHECK_ARG(out, "dg_image_gradient", "out is NULL");
    memset(out, 0, sizeof *out);
    DGI_CHECK_ARG(top && bottom, "dg_image_gradient", "colours are NULL");
    dg_result r = dg_image_alloc(w, h, 4, out);
    if (r != DG_OK) return r;
    for (int y = 0; y < h; ++y) {
        float t = h > 1 ? (float)y / (float)(h - 1) : 0.0f;
        uint8_t c[4];
        for (int k = 0; k < 4; ++k) c[k] = (uint8_t)lroundf(top[k] + (bottom[k] - top[k]) * t);
        for (int x = 0; x < w; ++x) memcpy(dg_image_at(out, x, y), c, 4);
    }
    return DG_OK;
}

static uint32_t hash2(int x, int y, uint32_t seed) {
    uint32_t h = (uint32_t)x * 374761393u + (uint32_t)y * 668265263u + seed * 2246822519u;
    h = (h ^ (h >> 13)) * 1274126177u;
    return h ^ (h >> 16);
}

dg_result dg_image_noise(int w, int h, int octaves, uint32_t seed, dg_image *out) {
    DGI_CHECK_ARG(out, "dg_image_noise", "out is NULL");
    memset(out, 0, sizeof *out);
    DGI_CHECK_ARG(octaves >= 1 && octaves <= 16, "dg_image_noise", "octaves must be 1..16");
    dg_result r = dg_image_alloc(w, h, 1, out);
    if (r != DG_OK) return r;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float sum = 0.0f, amp = 0.5f, norm = 0.0f;
            for (int o = 0; o < octaves; ++o) {
                int period = 4 << o; /* lattice cells across the image: tileable */
                float fx = (float)x * period / w, fy = (float)y * period / h;
                int ix = (int)fx, iy = (int)fy;
                float tx = fx - ix, ty = fy - iy;
                tx = tx * tx * (3 - 2 * tx);
                ty = ty * ty * (3 - 2 * ty);
                float v00 = (hash2(ix % period, iy % period, seed + o) & 0xFFFF) / 65535.0f;
                float v10 = (hash2((ix + 1) % period, iy % period, seed + o) & 0xFFFF) / 65535.0f;
                float v01 = (hash2(ix % period, (iy + 1) % period, seed + o) & 0xFFFF) / 65535.0f;
                float v11 = (hash2((ix + 1) % period, (iy + 1) % period, seed + o) & 0xFFFF) / 65535.0f;
                float v = (v00 * (1 - tx) + v10 * tx) * (1 - ty) + (v01 * (1 - tx) + v11 * tx) * ty;
                sum += v * amp;
                norm += amp;
                amp *= 0.5f;
            }
            out->pixels[(size_t)y * w + x] = (uint8_t)lroundf(255.0f * sum / norm);
        }
    return DG_OK;
}

dg_result dg_image_compare(const dg_image *a, const dg_image *b, int tol, dg_image_diff *out, dg_image *diff) {
    DGI_CHECK_ARG(out, "dg_image_compare", "out is NULL");
    memset(out, 0, sizeof *out);
    if (diff) memset(diff, 0, sizeof *diff);
    DGI_CHECK_ARG(image_valid(a) && image_valid(b), "dg_image_compare", "image is NULL or empty");
    if (a->width != b->width || a->height != b->height || a->channels != b->channels)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_image_compare: %dx%dx%d vs %dx%dx%d", a->width, a->height,
                        a->channels, b->width, b->height, b->channels);
    if (diff) {
        dg_result r = dg_image_alloc(a->width, a->height, a->channels, diff);
        if (r != DG_OK) return r;
    }
    size_t n = (size_t)a->width * a->height, over = 0;
    double sq = 0.0;
    int c = a->channels, maxd = 0;
    for (size_t i = 0; i < n; ++i) {
        int pix_over = 0;
        for (int k = 0; k < c; ++k) {
            int d = abs((int)a->pixels[i * c + k] - (int)b->pixels[i * c + k]);
            if (d > maxd) maxd = d;
            if (d > tol) pix_over = 1;
            sq += (double)d * d;
            if (diff) diff->pixels[i * c + k] = (uint8_t)(d * 4 > 255 ? 255 : d * 4);
        }
        if (diff && c == 4) diff->pixels[i * c + 3] = 255;
        over += (size_t)pix_over;
    }
    out->max_abs = maxd;
    out->fraction_over = (double)over / (double)n;
    out->rmse = sqrt(sq / ((double)n * c)) / 255.0;
    out->psnr = out->rmse > 0 ? 20.0 * log10(1.0 / out->rmse) : INFINITY;
    return DG_OK;
}
