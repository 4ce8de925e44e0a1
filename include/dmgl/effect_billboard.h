/* DMGL billboards: quads that turn towards the viewer, one at a time or in
 * batches of up to a million drawn by one call (particles, foliage): one GL
 * draw, or on a software rasteriser equal parts of one (see below).
 *
 * Orientation (dg_billboard_mode), with R, U the quad's right and up axes:
 *   SCREEN  screen-aligned: R, U are the camera's right and up axes, so the
 *           quad is parallel to the image plane and its edges are parallel
 *           to the framebuffer edges (before rotation). Sizes may be given
 *           in pixels of the bound framebuffer.
 *   WORLD   world-oriented (viewpoint-oriented): the normal points at the
 *           eye point, N = normalize(eye - position); R = normalize(up x N),
 *           U = N x R with `up` the style's axis (default +Y), so the quad
 *           stays upright in the world while it faces the eye.
 *   AXIAL   axial (trees, beams): U is the fixed axis and the quad turns
 *           about it to face the eye as far as the axis allows:
 *           R = normalize(axis x (eye - position)), N = R x U.
 * Where a reference vector is parallel to the view direction (WORLD with the
 * eye straight above, AXIAL looking along the axis) the camera's right axis
 * is used for R.
 *
 * A billboard's corner (cx, cy) in {-0.5, 0.5}^2 lands at
 *   position + R' * (cx - pivot.x) * width + U' * (cy - pivot.y) * height
 * where R', U' are R, U rotated by `rotation` (radians, counter-clockwise
 * as seen by the viewer; SCREEN and WORLD only, AXIAL ignores it). Texture
 * coordinates run from (u0, v0) at corner (-0.5, -0.5) to (u1, v1) at
 * (0.5, 0.5), in GL convention (v = 0 is the bottom row of the texture).
 *
 * Colour: billboards are unlit: colour = per-billboard RGBA * texture. The
 * context's fog applies with the formula of dg_fog_factor (eye depth |z_eye|
 * unless radial fog is set), except that additive batches fog towards black
 * and multiplicative ones towards white, so fogged particles fade out
 * instead of adding the fog colour again. Premultiplied batches fog towards
 * the fog colour (exact for opaque texels).
 *
 * The pipelines (how each works: docs/guide/billboards.md):
 *   ES 3 (shader): one instanced draw per batch.
 *   ES 2 (shader): one indexed draw, four vertices per billboard; sorting
 *       rewrites only the index buffer.
 *   ES 1.1 (fixed): corners computed on the CPU, only when the camera (the
 *       part of it the mode depends on) or the data changed; one indexed
 *       draw; glFog does the fog, GL_ALPHA_TEST the alpha test.
 *   Point sprites (ES 2 and ES 3, screen-aligned batches): one point per
 *       billboard with the coverage and texture coordinates of its quad,
 *       used when every visible billboard fits the driver's largest point
 *       size and the projection has no skew; otherwise quads.
 *       dg_billboard_stats.point_sprites tells.
 *   On llvmpipe a batch over 16,384 primitives is drawn in equal parts of
 *       at most that many, in the same order, so the same pixels;
 *       dg_billboard_stats.draw_calls counts the parts. GPUs always get one
 *       draw.
 * On every pipeline only the billboards that changed since the last draw are
 * re-uploaded when the order is unchanged. Batches above 16,384 billboards
 * need 32-bit indices (OES_element_index_uint on ES 1.1 / 2.0) where the
 * pipeline draws indexed; without them creation returns DG_ERR_UNSUPPORTED.
 *
 * Sorting (dg_billboard_draw_desc.sort) orders the batch back to front by
 * eye-space depth z_eye (farthest first, ties in index order) with a stable
 * radix sort, redone only when the camera or the data changed.
 *
 * Classic DMGL: dgGenBillboard (the rotation that turns an object towards
 * the viewer) is dg_billboard_matrix; batches are new.
 */
#ifndef DMGL_EFFECT_BILLBOARD_H
#define DMGL_EFFECT_BILLBOARD_H

#include "dmgl/render.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Largest batch capacity. */
#define DG_BILLBOARD_MAX_COUNT (1 << 20)

typedef enum dg_billboard_mode {
    DG_BILLBOARD_SCREEN = 0, /**< screen-aligned (default)                 */
    DG_BILLBOARD_WORLD,      /**< faces the eye point, upright             */
    DG_BILLBOARD_AXIAL       /**< turns about a fixed axis towards the eye */
} dg_billboard_mode;

/** How billboards are oriented and anchored (shared by a whole batch). */
typedef struct dg_billboard_style {
    dg_billboard_mode mode;
    dg_vec3 axis;        /**< AXIAL: the axis; WORLD: the up reference; any length, zero: +Y */
    dg_vec2 pivot;       /**< point of the quad placed at `position`, relative to its centre
                              in quad units: (0,0) centre (default), (0,-0.5) bottom centre */
    bool size_in_pixels; /**< SCREEN only: sizes are pixels of the bound framebuffer */
} dg_billboard_style;

typedef struct dg_billboard_batch_desc {
    dg_billboard_style style;
    int capacity;        /**< most billboards held, 1..DG_BILLBOARD_MAX_COUNT */
} dg_billboard_batch_desc;

/** Per-billboard data, structure of arrays; each array holds `count`
 *  entries (see dg_billboard_batch_set). positions is required; sizes is
 *  required unless `size` is set; the rest may be NULL. */
typedef struct dg_billboard_data {
    const dg_vec3 *positions;  /**< world positions of the pivots                  */
    const dg_vec2 *sizes;      /**< (width, height) > 0, world units or pixels      */
    dg_vec2 size;              /**< every billboard's size when sizes is NULL        */
    const float *rotations;    /**< radians, counter-clockwise; NULL: 0              */
    const dg_vec4 *colors;     /**< RGBA tint, clamped to 0..1; NULL: opaque white   */
    const dg_vec4 *uv_rects;   /**< (u0, v0, u1, v1) texture rectangle; NULL: uv_rect  */
    dg_vec4 uv_rect;           /**< every billboard's rectangle when uv_rects is NULL;
                                    all zero: the whole texture (0,0,1,1)             */
} dg_billboard_data;

typedef struct dg_billboard_draw_desc {
    const dg_texture *texture; /**< 2D texture or atlas (NULL: colour only)          */
    dg_blend blend;
    float alpha_test;          /**< discard fragments with alpha < alpha_test; 0: off; <= 1 */
    bool sort;                 /**< back to front by eye depth before drawing         */
    bool no_fog;               /**< ignore the context's fog                          */
    bool no_depth_test;
    bool no_depth_write;       /**< blended particles usually set this                */
} dg_billboard_draw_desc;

/** What the last dg_billboard_batch_draw did (for profiling and tests). */
typedef struct dg_billboard_stats {
    int draw_calls;            /**< GL draw calls issued by the last draw (1; 0 when
                                    empty; more on llvmpipe for big batches, see above) */
    int billboards;            /**< billboards drawn by the last draw                 */
    int rewritten;             /**< billboards whose GPU data the last draw rewrote   */
    bool sorted;               /**< the last draw sorted (or reused a sorted order)   */
    bool point_sprites;        /**< the last draw used point sprites (see above)      */
    long long total_draw_calls;/**< since the batch was created                       */
} dg_billboard_stats;

typedef struct dg_billboard_batch dg_billboard_batch;

DG_API dg_result dg_billboard_batch_create(dg_context *ctx, const dg_billboard_batch_desc *desc,
                                           dg_billboard_batch **out);
DG_API void dg_billboard_batch_destroy(dg_billboard_batch *batch);
/** Replace the contents with `count` billboards (1..capacity). On error the
 *  batch is left as it was. */
DG_API dg_result dg_billboard_batch_set(dg_billboard_batch *batch, int count, const dg_billboard_data *data);
/** Rewrite billboards first..first+count-1 (within the capacity; the batch
 *  grows to include them). Only these are re-uploaded by the next draw. */
DG_API dg_result dg_billboard_batch_update(dg_billboard_batch *batch, int first, int count,
                                           const dg_billboard_data *data);
/** Drop every billboard (the next draw draws nothing). */
DG_API void dg_billboard_batch_clear(dg_billboard_batch *batch);
DG_API int dg_billboard_batch_count(const dg_billboard_batch *batch);
/** Draw the batch with the context's current camera, viewport and fog: one
 *  GL draw, or on llvmpipe equal parts of it for batches over 16,384
 *  primitives (dg_billboard_stats.draw_calls); desc may be NULL:
 *  untextured, opaque, unsorted. */
DG_API dg_result dg_billboard_batch_draw(dg_billboard_batch *batch, const dg_billboard_draw_desc *desc);
DG_API dg_result dg_billboard_batch_stats(const dg_billboard_batch *batch, dg_billboard_stats *out);
/** The billboard indices in the order the last draw drew them (count of
 *  them, at most the number drawn). */
DG_API dg_result dg_billboard_batch_order(const dg_billboard_batch *batch, uint32_t *out, int count);

/** The model matrix that turns the unit quad [-0.5,0.5]^2 in the XY plane,
 *  facing +Z (dg_billboard_quad_data), into the billboard at `position` for
 *  ctx's current camera and viewport: columns R'*width, U'*height, the unit
 *  normal N, and the translation. Draw any mesh with it through dg_draw for
 *  a lit, fogged, effect-bearing single billboard (classic dgGenBillboard). */
DG_API dg_result dg_billboard_matrix(const dg_context *ctx, const dg_billboard_style *style, dg_vec3 position,
                                     dg_vec2 size, float rotation, dg_mat4 *out);
/** The unit quad [-0.5,0.5]^2 in the XY plane, normal +Z, uv 0..1, tangent +X. */
DG_API dg_result dg_billboard_quad_data(dg_mesh_data *out);
/** Texture rectangle of cell `index` of a columns x rows grid atlas, cells
 *  counted row by row from the top-left of the image as loaded by
 *  dg_texture_from_image (rows top to bottom). */
DG_API dg_result dg_billboard_atlas_cell(int columns, int rows, int index, dg_vec4 *out_uv_rect);

/** Sprite atlas that does not bleed (src/effects/sprite_atlas.c). Each
 *  image sits centred in a power-of-two slot whose border repeats the
 *  image's edge texels (a gutter of at least `gutter` texels a side),
 *  colours premultiplied by alpha (draw with DG_BLEND_PREMULTIPLIED).
 *  Mipmaps then never mix two slots, and with the cell rectangles inset by
 *  half a texel (dg_sprite_atlas_cell) a sprite shows none of its
 *  neighbours' colours magnified, and minified down to mip level
 *  dg_sprite_atlas_clean_levels (levels whose texels are no wider than the
 *  narrowest gutter: 3, that is 1/8 scale, with the default 8 texels);
 *  test_sprite_atlas checks this on every profile. */
typedef struct dg_sprite_atlas_desc {
    const dg_image *cells;  /**< cell_count RGBA images, rows top to bottom                 */
    int cell_count;         /**< 1..4096                                                    */
    int columns;            /**< slots per row; 0: the smallest square grid                */
    int gutter;             /**< texels of repeated edge around each image, rounded up to a
                                 power of two; 0: 8 (clean down to 1/8 scale); at most 256 */
    bool premultiplied;     /**< the images are premultiplied already (else they are multiplied) */
    bool no_mipmaps;
} dg_sprite_atlas_desc;

typedef struct dg_sprite_atlas dg_sprite_atlas;

DG_API dg_result dg_sprite_atlas_create(dg_context *ctx, const dg_sprite_atlas_desc *desc, dg_sprite_atlas **out);
DG_API void dg_sprite_atlas_destroy(dg_sprite_atlas *atlas);
/** The atlas texture (mipmapped unless no_mipmaps, clamped), owned by the atlas. */
DG_API dg_texture *dg_sprite_atlas_texture(const dg_sprite_atlas *atlas);
/** Texture rectangle (u0, v0, u1, v1) of image `index`, inset by half a texel. */
DG_API dg_result dg_sprite_atlas_cell(const dg_sprite_atlas *atlas, int index, dg_vec4 *out_uv_rect);
/** Mip levels 0..n that read only a sprite's own slot (0 without mipmaps). */
DG_API int dg_sprite_atlas_clean_levels(const dg_sprite_atlas *atlas);

#ifdef __cplusplus
}
#endif
#endif
