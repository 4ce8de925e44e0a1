/* Host images: stb_image / stb_image_write (Debian libstb) for files. */
#include "core/internal.h"
#include "dmgl/image.h"

#include <math.h>
#include <stdio.h>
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
    size_t count;
    if (!dgi_size_mul_ok((size_t)w, (size_t)h, &count) || !dgi_size_mul_ok(count, (size_t)c, &count))
        return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_image_alloc: %dx%dx%d does not fit in memory here", w, h, c);
    out->pixels = dgi_calloc(count, 1);
    if (!out->pixels) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_image_alloc: %dx%dx%d: out of memory", w, h, c);
    out->width = w;
    out->height = h;
    out->channels = c;
    return DG_OK;
}

void dg_image_free(dg_image *img) {
    if (!img) return;
    dgi_free(img->pixels);
    memset(img, 0, sizeof *img);
}

/* ---- loading: PNG and JPEG only --------------------------------------- */

/* stb decodes a dozen formats and trusts their headers; DMGL promises PNG
 * and JPEG, so everything else is refused by its magic bytes, and the two
 * are walked here (chunks, markers) before stb sees them: truncated files,
 * corrupt Huffman tables and images over the pixel budget never reach its
 * allocator. */

static uint64_t g_pixel_budget = DG_IMAGE_DEFAULT_PIXEL_BUDGET;

void dg_set_image_pixel_budget(uint64_t max_pixels) {
    g_pixel_budget = max_pixels ? max_pixels : DG_IMAGE_DEFAULT_PIXEL_BUDGET;
}
uint64_t dg_image_pixel_budget(void) { return g_pixel_budget; }

static uint32_t be32(const uint8_t *p) { return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3]; }
static uint32_t be16(const uint8_t *p) { return (uint32_t)p[0] << 8 | p[1]; }

/* The format the magic bytes name, for the refusal message. */
static const char *sniff_format(const uint8_t *d, size_t n) {
    if (n >= 8 && !memcmp(d, "\x89PNG\r\n\x1a\n", 8)) return "PNG";
    if (n >= 3 && d[0] == 0xFF && d[1] == 0xD8 && d[2] == 0xFF) return "JPEG";
    if (n >= 4 && (!memcmp(d, "GIF8", 4))) return "GIF";
    if (n >= 2 && d[0] == 'B' && d[1] == 'M') return "BMP";
    if (n >= 4 && !memcmp(d, "8BPS", 4)) return "PSD";
    if (n >= 4 && !memcmp(d, "\x53\x80\xF6\x34", 4)) return "Softimage PIC";
    if (n >= 2 && d[0] == '#' && d[1] == '?') return "Radiance HDR";
    if (n >= 2 && d[0] == 'P' && d[1] >= '1' && d[1] <= '7') return "PNM/PGM/PPM";
    if (n >= 4 && !memcmp(d, "RIFF", 4)) return "RIFF (WebP?)";
    if (n >= 4 && (!memcmp(d, "II*", 4) || !memcmp(d, "MM\0*", 4))) return "TIFF";
    if (n >= 4 && !memcmp(d, "qoif", 4)) return "QOI";
    return NULL;
}

/* Refuse an image over the budget from its header alone, before the rest
 * of the file is even walked (a bomb is often truncated as well). */
static dg_result check_budget(const char *fn, const char *what, const char *format, uint32_t w, uint32_t h) {
    uint64_t pixels = (uint64_t)w * h;
    if (pixels > g_pixel_budget)
        return dgi_fail(DG_ERR_UNSUPPORTED,
                        "%s: %s: %s of %ux%u pixels (%llu) exceeds the image pixel budget of %llu (dg_set_image_pixel_budget)", fn,
                        what, format, w, h, (unsigned long long)pixels, (unsigned long long)g_pixel_budget);
    if (w > DGI_MAX_IMAGE_DIM || h > DGI_MAX_IMAGE_DIM)
        return dgi_fail(DG_ERR_UNSUPPORTED, "%s: %s: %s of %ux%u pixels: a side exceeds %d", fn, what, format, w, h, DGI_MAX_IMAGE_DIM);
    return DG_OK;
}

/* PNG: signature, IHDR first, then chunks up to IEND inside the data. */
static dg_result walk_png(const char *fn, const char *what, const uint8_t *d, size_t n, uint32_t *w, uint32_t *h) {
    if (n < 8 + 25 || be32(d + 8) != 13 || memcmp(d + 12, "IHDR", 4))
        return dgi_fail(DG_ERR_FORMAT, "%s: %s: PNG without a valid IHDR header (corrupt or truncated)", fn, what);
    *w = be32(d + 16);
    *h = be32(d + 20);
    if (*w == 0 || *h == 0) return dgi_fail(DG_ERR_FORMAT, "%s: %s: PNG of %ux%u pixels", fn, what, *w, *h);
    dg_result r = check_budget(fn, what, "PNG", *w, *h);
    if (r != DG_OK) return r;
    size_t pos = 8;
    while (pos + 12 <= n) {
        uint32_t len = be32(d + pos);
        if (len > 0x7FFFFFFFu || (size_t)len > n - pos - 12)
            return dgi_fail(DG_ERR_FORMAT, "%s: %s: PNG truncated (chunk \"%.4s\" of %u bytes at offset %zu runs past the %zu-byte file)",
                            fn, what, (const char *)d + pos + 4, len, pos, n);
        if (!memcmp(d + pos + 4, "IEND", 4)) return DG_OK;
        pos += 12 + (size_t)len;
    }
    return dgi_fail(DG_ERR_FORMAT, "%s: %s: PNG truncated (no IEND chunk in %zu bytes)", fn, what, n);
}

/* JPEG: markers up to the first scan, the frame size from SOFn, Huffman
 * tables within their bounds (counts over 256 overflow stb's tables), and
 * an EOI after the scan data (where 0xFF is always stuffed or a marker). */
static dg_result walk_jpeg(const char *fn, const char *what, const uint8_t *d, size_t n, uint32_t *w, uint32_t *h) {
    size_t pos = 2;
    bool have_frame = false;
    while (pos + 4 <= n) {
        if (d[pos] != 0xFF) return dgi_fail(DG_ERR_FORMAT, "%s: %s: JPEG corrupt (no marker at offset %zu)", fn, what, pos);
        uint8_t m = d[pos + 1];
        if (m == 0xFF) { /* fill byte */
            pos += 1;
            continue;
        }
        if (m == 0x01 || (m >= 0xD0 && m <= 0xD8)) { /* markers without a length */
            pos += 2;
            continue;
        }
        if (m == 0xD9) return dgi_fail(DG_ERR_FORMAT, "%s: %s: JPEG ends before its image data", fn, what);
        uint32_t len = be16(d + pos + 2);
        if (len < 2 || (size_t)len > n - pos - 2)
            return dgi_fail(DG_ERR_FORMAT, "%s: %s: JPEG truncated (segment 0x%02X of %u bytes at offset %zu runs past the %zu-byte file)",
                            fn, what, m, len, pos, n);
        const uint8_t *seg = d + pos + 4;
        size_t seg_n = len - 2;
        if (m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC) {
            if (seg_n < 6) return dgi_fail(DG_ERR_FORMAT, "%s: %s: JPEG frame header too short", fn, what);
            *h = be16(seg + 1);
            *w = be16(seg + 3);
            if (*w == 0 || *h == 0)
                return dgi_fail(DG_ERR_FORMAT, "%s: %s: JPEG frame of %ux%u pixels (height from a DNL marker is not supported)", fn,
                                what, *w, *h);
            dg_result r = check_budget(fn, what, "JPEG", *w, *h);
            if (r != DG_OK) return r;
            have_frame = true;
        } else if (m == 0xC4) {
            size_t k = 0;
            while (k < seg_n) {
                if (seg_n - k < 17) return dgi_fail(DG_ERR_FORMAT, "%s: %s: JPEG Huffman table truncated", fn, what);
                if ((seg[k] >> 4) > 1 || (seg[k] & 15) > 3)
                    return dgi_fail(DG_ERR_FORMAT, "%s: %s: JPEG Huffman table class/id 0x%02X invalid", fn, what, seg[k]);
                size_t codes = 0;
                for (int i = 1; i <= 16; ++i) codes += seg[k + (size_t)i];
                if (codes > 256 || codes > seg_n - k - 17)
                    return dgi_fail(DG_ERR_FORMAT, "%s: %s: JPEG Huffman table with %zu codes (at most 256, inside its segment)", fn,
                                    what, codes);
                k += 17 + codes;
            }
        } else if (m == 0xDA) {
            if (!have_frame) return dgi_fail(DG_ERR_FORMAT, "%s: %s: JPEG scan before any frame header", fn, what);
            for (size_t q = pos + 2 + len; q + 1 < n; ++q)
                if (d[q] == 0xFF && d[q + 1] == 0xD9) return DG_OK;
            return dgi_fail(DG_ERR_FORMAT, "%s: %s: JPEG truncated (no end-of-image marker after the scan data)", fn, what);
        }
        pos += 2 + (size_t)len;
    }
    return dgi_fail(DG_ERR_FORMAT, "%s: %s: JPEG truncated (ends in its headers, offset %zu of %zu)", fn, what, pos, n);
}

static dg_result decode(const char *fn, const char *what, const uint8_t *data, size_t size, int channels, dg_image *out) {
    if (size > (size_t)INT32_MAX)
        return dgi_fail(DG_ERR_UNSUPPORTED, "%s: %s: %zu bytes is more than an image file may have (2 GiB)", fn, what, size);
    const char *format = sniff_format(data, size);
    bool png = format && !strcmp(format, "PNG"), jpeg = format && !strcmp(format, "JPEG");
    if (!png && !jpeg) {
        if (format) return dgi_fail(DG_ERR_FORMAT, "%s: %s is a %s file: DMGL loads only PNG and JPEG", fn, what, format);
        return dgi_fail(DG_ERR_FORMAT, "%s: %s is not a PNG or JPEG file (unrecognised first bytes; DMGL loads only PNG and JPEG)", fn,
                        what);
    }
    uint32_t w = 0, h = 0;
    dg_result r = png ? walk_png(fn, what, data, size, &w, &h) : walk_jpeg(fn, what, data, size, &w, &h);
    if (r != DG_OK) return r;
    int iw, ih, n;
    if (!stbi_info_from_memory(data, (int)size, &iw, &ih, &n))
        return dgi_fail(DG_ERR_FORMAT, "%s: %s: unreadable %s (%s)", fn, what, format, stbi_failure_reason());
    /* stb_image's memory (its own malloc): released by stbi_image_free only */
    unsigned char *pix = stbi_load_from_memory(data, (int)size, &iw, &ih, &n, channels);
    if (!pix) return dgi_fail(DG_ERR_FORMAT, "%s: %s: corrupt %s (%s)", fn, what, format, stbi_failure_reason());
    if ((uint32_t)iw != w || (uint32_t)ih != h) {
        stbi_image_free(pix);
        return dgi_fail(DG_ERR_FORMAT, "%s: %s: %s decoded as %dx%d, its header says %ux%u", fn, what, format, iw, ih, w, h);
    }
    int c = channels ? channels : n;
    if (c == 2) c = 4; /* grey+alpha has no format of ours: expand */
    r = dg_image_alloc(iw, ih, c, out);
    if (r != DG_OK) {
        stbi_image_free(pix);
        return r;
    }
    int src_c = channels ? channels : n;
    size_t count = (size_t)iw * (size_t)ih;
    if (src_c == c) {
        memcpy(out->pixels, pix, count * (size_t)c);
    } else { /* grey+alpha -> RGBA */
        for (size_t i = 0; i < count; ++i) {
            out->pixels[i * 4 + 0] = out->pixels[i * 4 + 1] = out->pixels[i * 4 + 2] = pix[i * 2];
            out->pixels[i * 4 + 3] = pix[i * 2 + 1];
        }
    }
    stbi_image_free(pix);
    return DG_OK;
}

dg_result dg_image_load(const char *path, int channels, dg_image *out) {
    static const char *fn = "dg_image_load";
    DGI_CHECK_ARG(out, fn, "out is NULL");
    memset(out, 0, sizeof *out);
    DGI_CHECK_ARG(path, fn, "path is NULL");
    DGI_CHECK_ARG(channels == 0 || channels == 1 || channels == 3 || channels == 4, fn, "channels must be 0, 1, 3 or 4");
    FILE *f = fopen(path, "rb");
    if (!f) return dgi_fail(DG_ERR_IO, "%s: cannot open \"%s\"", fn, path);
    long size = -1;
    if (fseek(f, 0, SEEK_END) == 0) size = ftell(f);
    if (size < 0 || fseek(f, 0, SEEK_SET) != 0) {
        fclose(f);
        return dgi_fail(DG_ERR_IO, "%s: cannot read \"%s\" (not a regular file?)", fn, path);
    }
    if (size == 0) {
        fclose(f);
        return dgi_fail(DG_ERR_FORMAT, "%s: \"%s\" is empty", fn, path);
    }
    if ((unsigned long)size > (unsigned long)INT32_MAX) {
        fclose(f);
        return dgi_fail(DG_ERR_UNSUPPORTED, "%s: \"%s\" is %ld bytes, more than an image file may have (2 GiB)", fn, path, size);
    }
    uint8_t *data = dgi_malloc((size_t)size);
    if (!data) {
        fclose(f);
        return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: \"%s\": out of memory for %ld bytes", fn, path, size);
    }
    size_t got = fread(data, 1, (size_t)size, f);
    fclose(f);
    if (got != (size_t)size) {
        dgi_free(data);
        return dgi_fail(DG_ERR_IO, "%s: short read of \"%s\"", fn, path);
    }
    char what[300];
    snprintf(what, sizeof what, "\"%s\"", path);
    dg_result r = decode(fn, what, data, (size_t)size, channels, out);
    dgi_free(data);
    return r;
}

dg_result dg_image_load_memory(const void *mem, size_t size, int channels, dg_image *out) {
    static const char *fn = "dg_image_load_memory";
    DGI_CHECK_ARG(out, fn, "out is NULL");
    memset(out, 0, sizeof *out);
    DGI_CHECK_ARG(mem && size > 0, fn, "data is NULL or empty");
    DGI_CHECK_ARG(channels == 0 || channels == 1 || channels == 3 || channels == 4, fn, "channels must be 0, 1, 3 or 4");
    return decode(fn, "the data", mem, size, channels, out);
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
            memcpy(dg_image_at(out, x, y), ((cx ^ cy) & 1) ? b : a, 4); /* parity without cx + cy, which overflows */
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
