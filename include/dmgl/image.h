/* DMGL images in host memory: load PNG and JPEG, save PNG, procedural images,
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
/** Load a PNG or JPEG file as `channels` channels (0, 1, 3 or 4; 0: as
 *  stored, grey+alpha becomes RGBA). Other formats (BMP, TGA, GIF, PNM...)
 *  are refused with DG_ERR_FORMAT naming the format found; truncated or
 *  corrupt files give DG_ERR_FORMAT; an image whose header claims more
 *  pixels than the pixel budget (or a side over 32768) is refused with
 *  DG_ERR_UNSUPPORTED before anything is decoded or allocated. */
DG_API dg_result dg_image_load(const char *path, int channels, dg_image *out);
/** dg_image_load from `size` bytes in memory (the same checks). */
DG_API dg_result dg_image_load_memory(const void *data, size_t size, int channels, dg_image *out);

/** Default of the image pixel budget: 64 Mpixel (e.g. 8192x8192), 256 MiB
 *  as RGBA. */
#define DG_IMAGE_DEFAULT_PIXEL_BUDGET ((uint64_t)64 << 20)
/** Largest width x height dg_image_load / dg_image_load_memory decode (for
 *  every thread); 0 restores DG_IMAGE_DEFAULT_PIXEL_BUDGET. */
DG_API void dg_set_image_pixel_budget(uint64_t max_pixels);
DG_API uint64_t dg_image_pixel_budget(void);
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
