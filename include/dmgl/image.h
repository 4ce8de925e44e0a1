/* DMGL images in host memory: load/save PNG and JPEG, procedural images,
 * comparison with tolerances. GL-free.
 */
#ifndef DMGL_IMAGE_H
#define DMGL_IMAGE_H

#include "dmgl/core.h"

#ifdef __cplusplus
extern "C" {
#endif

/** 8-bit image, rows top to bottom, channels 1 (grey), 3 (RGB) or 4 (RGBA). */
typedef struct dg_image {
    int width, height, channels;
    uint8_t *pixels;
} dg_image;

DG_API dg_result dg_image_alloc(int width, int height, int channels, dg_image *out);
DG_API void dg_image_free(dg_image *img);
/** Load PNG, JPEG, BMP, TGA... as `channels` channels (0: as stored). */
DG_API dg_result dg_image_load(const char *path, int channels, dg_image *out);
DG_API dg_result dg_image_load_memory(const void *data, size_t size, int channels, dg_image *out);
DG_API dg_result dg_image_save_png(const dg_image *img, const char *path);
DG_API dg_result dg_image_copy(const dg_image *src, dg_image *out);
/** Pointer to pixel (x, y), y from the top. */
static inline uint8_t *dg_image_at(const dg_image *img, int x, int y) {
    return img->pixels + ((size_t)y * (size_t)img->width + (size_t)x) * (size_t)img->channels;
}

/* Procedural images. */
DG_API dg_result dg_image_checker(int width, int height, int cells, const uint8_t a[4], const uint8_t b[4], dg_image *out);
DG_API dg_result dg_image_gradient(int width, int height, const uint8_t top[4], const uint8_t bottom[4], dg_image *out);
/** Tileable value noise in [0,255] grey, `octaves` >= 1, deterministic for a seed. */
DG_API dg_result dg_image_noise(int width, int height, int octaves, uint32_t seed, dg_image *out);

/** Result of comparing two images of the same size and channels. */
typedef struct dg_image_diff {
    int max_abs;             /**< largest per-channel difference, 0..255      */
    double fraction_over;    /**< fraction of pixels with a channel over tolerance */
    double rmse;             /**< root mean square error on a 0..1 scale      */
    double psnr;             /**< dB (infinity when identical)                */
} dg_image_diff;

/** Compare a and b; a pixel "differs" when a channel differs by more than
 *  per_channel_tolerance. diff_image (optional) receives |a-b| scaled x4. */
DG_API dg_result dg_image_compare(const dg_image *a, const dg_image *b, int per_channel_tolerance,
                                  dg_image_diff *out, dg_image *diff_image);

#ifdef __cplusplus
}
#endif
#endif
