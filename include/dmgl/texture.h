/* DMGL textures (2D and cube maps) and offscreen render targets. */
#ifndef DMGL_TEXTURE_H
#define DMGL_TEXTURE_H

#include "dmgl/context.h"
#include "dmgl/image.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum dg_format {
    DG_FORMAT_RGBA8 = 0, /**< default */
    DG_FORMAT_RGB8,
    DG_FORMAT_R8,        /**< single channel (luminance on ES 1.1) */
    DG_FORMAT_RGBA16F,
    DG_FORMAT_RGBA32F
} dg_format;

typedef enum dg_filter {
    DG_FILTER_LINEAR = 0,   /**< default: linear, trilinear when mipmapped */
    DG_FILTER_NEAREST
} dg_filter;

typedef enum dg_wrap {
    DG_WRAP_REPEAT = 0,     /**< default */
    DG_WRAP_CLAMP,
    DG_WRAP_MIRROR
} dg_wrap;

typedef enum dg_texture_type {
    DG_TEXTURE_2D = 0,
    DG_TEXTURE_CUBE
} dg_texture_type;

/** Cube faces in GL order: +X, -X, +Y, -Y, +Z, -Z. */
typedef enum dg_cube_face {
    DG_CUBE_POS_X = 0, DG_CUBE_NEG_X, DG_CUBE_POS_Y, DG_CUBE_NEG_Y, DG_CUBE_POS_Z, DG_CUBE_NEG_Z
} dg_cube_face;

typedef struct dg_texture_desc {
    dg_texture_type type;
    int width, height;      /**< cube maps: width == height */
    dg_format format;
    dg_filter filter;
    dg_wrap wrap;
    bool mipmaps;           /**< generate a mip chain (needs POT on ES 1.1/2.0 without NPOT) */
    bool render_target;     /**< will be attached to a framebuffer */
    /** Initial pixels, tightly packed rows bottom to top as GL expects
     *  (or NULL). 2D: data[0]; cube: data[0..5] in dg_cube_face order.
     *  8-bit formats: uint8_t; 16F/32F formats: float (converted as needed). */
    const void *data[6];
    /** Keep no CPU copy of the pixels. By default a texture keeps the pixels
     *  it was made or last updated with (width * height * bytes per pixel,
     *  per face: 4 MiB for a 1024x1024 RGBA8 texture; floats kept as 4
     *  bytes per channel) so dg_context_restore can upload them again after
     *  a context loss. With this set, restore brings the texture back
     *  cleared to zero and reports DG_ERR_STATE naming it. Render-target
     *  textures never keep a copy (they come back cleared, no error). */
    bool no_restore_copy;
} dg_texture_desc;

typedef struct dg_texture dg_texture;

DG_API dg_result dg_texture_create(dg_context *ctx, const dg_texture_desc *desc, dg_texture **out);
/** 2D texture from an image (rows top to bottom; flipped for GL). */
DG_API dg_result dg_texture_from_image(dg_context *ctx, const dg_image *img, const dg_texture_desc *desc, dg_texture **out);
/** Load an image file into a 2D texture (desc may be NULL: RGBA8, mipmapped where allowed). */
DG_API dg_result dg_texture_load(dg_context *ctx, const char *path, const dg_texture_desc *desc, dg_texture **out);
/** Cube map from six square images of equal size, dg_cube_face order.
 *  Images follow the usual cube-map convention (as seen from the centre). */
DG_API dg_result dg_texture_cube_from_images(dg_context *ctx, const dg_image faces[6], const dg_texture_desc *desc, dg_texture **out);
/** Replace the pixels of a 2D texture (or one cube face). */
DG_API dg_result dg_texture_update(dg_texture *tex, int face, const void *data);
DG_API void dg_texture_destroy(dg_texture *tex);
DG_API void dg_texture_size(const dg_texture *tex, int *width, int *height);
DG_API dg_format dg_texture_format(const dg_texture *tex);
DG_API dg_texture_type dg_texture_get_type(const dg_texture *tex);
/** The GL texture name, for applications that mix in their own GL. */
DG_API unsigned dg_texture_gl_name(const dg_texture *tex);

/** Offscreen framebuffer: a colour texture plus depth (and stencil). */
typedef struct dg_render_target_desc {
    int width, height;
    dg_format color_format; /**< default RGBA8 */
    bool depth;             /**< depth buffer (default true: set no_depth to drop it) */
    bool no_depth;
    bool stencil;           /**< stencil buffer (packed depth-stencil where required) */
    /** The depth buffer as a texture shaders can sample (window depth
     *  0..1 in its red channel; dg_render_target_depth_texture), e.g. for
     *  DG_VOLUME_DEPTH_TEXTURE. ES 3, or ES 2 with GL_OES_depth_texture
     *  (without stencil there); DG_ERR_UNSUPPORTED otherwise and on ES 1.1. */
    bool depth_texture;
    dg_filter filter;
    dg_wrap wrap;           /**< default CLAMP for render targets */
    dg_texture *cube;       /**< render into a face of this cube texture instead (see dg_render_target_set_face) */
    /** Anti-aliasing samples (0 or 1: none). Multisampled renderbuffers
     *  resolved into the colour texture by a blit when another framebuffer
     *  is bound or the target is read: ES 3 only, clamped to
     *  dg_caps.max_samples (1 elsewhere: the target is made without AA);
     *  not with cube or depth_texture. */
    int samples;
} dg_render_target_desc;

typedef struct dg_render_target dg_render_target;

DG_API dg_result dg_render_target_create(dg_context *ctx, const dg_render_target_desc *desc, dg_render_target **out);
DG_API void dg_render_target_destroy(dg_render_target *rt);
/** Bind for drawing and set the viewport to its size. */
DG_API dg_result dg_render_target_bind(dg_render_target *rt);
/** Select which face of the cube texture the next draws go to. */
DG_API dg_result dg_render_target_set_face(dg_render_target *rt, dg_cube_face face);
/** The colour texture (NULL for cube-face targets: use the cube). */
DG_API dg_texture *dg_render_target_texture(dg_render_target *rt);
/** The depth texture of a target made with depth_texture, else NULL. It is
 *  written by drawing only: dg_texture_update refuses it. */
DG_API const dg_texture *dg_render_target_depth_texture(const dg_render_target *rt);
DG_API void dg_render_target_size(const dg_render_target *rt, int *width, int *height);
/** Samples per pixel the target draws with (1: no anti-aliasing). */
DG_API int dg_render_target_samples(const dg_render_target *rt);

/** Read the bound framebuffer's pixels (RGBA8, rows top to bottom). */
DG_API dg_result dg_read_pixels(dg_context *ctx, int x, int y, int width, int height, dg_image *out);
/** Read the bound framebuffer as floats RGBA (rows bottom to top, as GL).
 *  Needs a float render target bound on ES 3 (or RGBA8: values / 255). */
DG_API dg_result dg_read_pixels_float(dg_context *ctx, int x, int y, int width, int height, float *out);
/** Read the bound framebuffer and save it as PNG. */
DG_API dg_result dg_save_framebuffer_png(dg_context *ctx, const char *path);

#ifdef __cplusplus
}
#endif
#endif
