/* DMGL bump mapping: tangent-space normal maps made from height maps
 * (classic dgGenBump) and applied to a draw through dg_draw_desc.bump.
 *
 * Normal map encoding (what the generator writes and both backends read):
 * a unit tangent-space normal n = (x along the tangent T = dP/du, y along
 * the bitangent B = dP/dv, z along the surface normal N) is stored as
 * c = round(128 + 127 * n) in 0..255 per channel, so a flat normal is
 * exactly (128, 128, 255). Images follow dg_image: rows top to bottom,
 * so the image's upward direction is +v (textures are flipped for GL).
 *
 * Generation: heights h (grey / 255 for images, as given for floats) are
 * differentiated with central differences in texel units; the normal is
 *   n = normalize(-s * dh/dx, +s * dh/dy, 1)      (x right, y down the rows)
 * where s is the strength. Edges either wrap (tileable maps: neighbours
 * come from the opposite border) or clamp (the map ends at its borders:
 * one-sided differences on the border texels).
 *
 * Shading, per backend:
 *  - Shader backend (ES 2.0 / 3.x): per pixel, through the TBN frame of
 *    each vertex; the bumped normal replaces the lit shader's normal,
 *    specular included, and combines with fog, projectors and environment
 *    maps (reflections use the bumped normal).
 *  - Fixed backend (ES 1.1): per-vertex light vector, per-pixel N.L with the
 *    DOT3 texture combiner; diffuse only (no specular term). It takes 1 to
 *    6 texture units depending on material and light, leaving one free for
 *    each attached projector or environment map; a draw that cannot fit
 *    fails with DG_ERR_UNSUPPORTED, as does a context without DOT3 combine
 *    (caps.texture_dot3). How the combiner chain computes the lighting:
 *    docs/guide/bump.md, "Inside the ES 1.1 combiner chain".
 *
 * Bump maps change lit draws; on ES 1.1 an unlit draw (or one with no light
 * set) ignores the bump map; on the shader backend it only changes the
 * normal seen by an environment map.
 * Meshes: every DMGL mesh has tangents (procedural shapes and loaded models
 * compute them). A vertex whose tangent is zero or parallel to its normal
 * gets an arbitrary tangent perpendicular to the normal (the same rule as
 * dg_mesh_data_compute_tangents), so a mesh without tangents or uvs draws
 * without error; without uvs the whole mesh samples one texel of the map.
 */
#ifndef DMGL_EFFECT_BUMP_H
#define DMGL_EFFECT_BUMP_H

#include "dmgl/image.h"
#include "dmgl/render.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum dg_bump_edge {
    DG_BUMP_EDGE_WRAP = 0, /**< the height map tiles (default)                       */
    DG_BUMP_EDGE_CLAMP     /**< the height map ends at its borders (one-sided there)  */
} dg_bump_edge;

typedef struct dg_bump_gen_desc {
    /** Height of a full-range step (h from 0 to 1) in texel widths; default
     *  (0) is 1. Negative values invert the relief. Must be finite. */
    float strength;
    dg_bump_edge edge;
} dg_bump_gen_desc;

/** Tangent-space normal map (RGB, encoding above) from a height map.
 *  Grey images use their value; RGB/RGBA images use the Rec. 709 luma of
 *  their colour (alpha ignored). desc may be NULL (defaults). */
DG_API dg_result dg_bump_normal_map(const dg_image *height_map, const dg_bump_gen_desc *desc, dg_image *out);
/** The same from width*height floats, rows top to bottom (any finite range). */
DG_API dg_result dg_bump_normal_map_from_heights(const float *heights, int width, int height,
                                                 const dg_bump_gen_desc *desc, dg_image *out);
/** A normal-map texture from a height map: RGB8, linear, mipmapped where
 *  the context allows, repeating for WRAP edges and clamped for CLAMP. */
DG_API dg_result dg_bump_normal_texture(dg_context *ctx, const dg_image *height_map, const dg_bump_gen_desc *desc,
                                        dg_texture **out);
/** Decode one texel of a normal map to a unit vector (the backends' rule). */
DG_API void dg_bump_decode(const uint8_t rgb[3], float n[3]);

typedef struct dg_bumpmap_desc {
    /** A tangent-space normal map (2D, 8-bit RGB or RGBA, encoding above);
     *  not owned, must outlive the bump map. Or: */
    const dg_texture *normal_map;
    /** a height map to generate one from with `gen` (the bump map owns it). */
    const dg_image *height_map;
    dg_bump_gen_desc gen;
    /** Ignore the material's base texture in bump-mapped lit draws (default:
     *  the lit colour is modulated by it, as without bump mapping). */
    bool no_base_texture;
} dg_bumpmap_desc;

DG_API dg_result dg_bumpmap_create(dg_context *ctx, const dg_bumpmap_desc *desc, dg_bumpmap **out);
DG_API void dg_bumpmap_destroy(dg_bumpmap *bump);
/** The normal map the bump map samples. */
DG_API const dg_texture *dg_bumpmap_normal_map(const dg_bumpmap *bump);

#ifdef __cplusplus
}
#endif
#endif
