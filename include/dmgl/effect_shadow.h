/* DMGL shadows.
 *
 * 1. Projected planar shadows (both backends; the ES 1.1 path). The shadow
 *    matrix (classic dgGeMatrix) flattens a caster onto a receiver plane
 *    along the rays from the light. dg_draw_planar_shadows draws the
 *    flattened casters over receivers that are already drawn:
 *      - per receiver, the receiver's visible pixels are marked in the
 *        stencil buffer (its mesh or a rectangle on its plane, depth-tested
 *        against the scene so casters in front of it keep their pixels);
 *      - the flattened casters are blended only where the mark is, and
 *        each pixel clears its mark when darkened, so overlapping triangles
 *        darken once and nothing falls off the receiver;
 *      - polygon offset pulls both passes towards the eye (no z-fighting).
 *    The stencil buffer of the bound framebuffer is overwritten (left 0 or
 *    at receiver marks); destination alpha is left as it was.
 *    Fog: the shadow colour is fogged as the receiver under it is, so a
 *    shadow on a fogged receiver equals fog(receiver darkened), exactly, on
 *    the shader backend, and on ES 1.1 for directional lights. ES 1.1 with
 *    a point light draws the shadow unfogged (glFog takes the eye z of the
 *    flattened vertex before the division by its w, which the point-light
 *    matrix makes vary), so in fog it darkens the fog colour too.
 *
 * 2. Shadow maps (shader backend only; ES 1.1 returns DG_ERR_UNSUPPORTED:
 *    use planar shadows there). Casters' depth is rendered from the light
 *    into a depth texture (ES 3 or OES_depth_texture) or, where the context
 *    has no depth textures, into an RGBA8 texture with the depth packed in
 *    three 8-bit channels (the documented ES 2 fallback, 24 bits of depth
 *    in highp). dg_set_shadow_map makes it context state: every lit dg_draw
 *    on the context then scales its direct light by the percentage-closer
 *    filtered (PCF) lit fraction, so curved receivers get shadows too.
 *    Directional lights use an orthographic light camera fitted to a
 *    bounding sphere of the scene, point lights a perspective one looking
 *    at it from outside. The shadow map is per-context state kept by this
 *    module (dg_draw_desc has no field for it), like dg_set_fog; it applies
 *    to every lit draw until unset, and its lookup combines with the other
 *    effects of a draw (fog, bump, projector, envmap).
 *
 * Cost: the planar pass draws each caster once per receiver it can reach
 * (receivers a caster's bounding box cannot shadow are skipped, and the
 * stencil passes are scissored to where its shadow can fall), so on a
 * vertex-bound renderer it costs about one extra draw of the caster per
 * receiver.
 */
#ifndef DMGL_EFFECT_SHADOW_H
#define DMGL_EFFECT_SHADOW_H

#include "dmgl/render.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- Planes and the shadow matrix ------------------------------------- */

/** The plane through point with the given normal, as (a, b, c, d) with
 *  a*x + b*y + c*z + d = 0 and (a, b, c) = normalize(normal). */
DG_API dg_vec4 dg_plane_from_point_normal(dg_vec3 point, dg_vec3 normal);

/** Shadow matrix (classic dgGeMatrix): maps a world point p to where the
 *  ray from the light through p meets the plane (point light), or where
 *  the line through p along the light's direction meets it (directional).
 *  M = (P.L) I - L P^T with P the normalised plane and L = (position, 1)
 *  or (-direction, 0), scaled so that w > 0 for points between the light
 *  and the plane (homogeneous clipping then removes the rest); for a
 *  directional light the scale makes w = 1 (M is affine).
 *  Errors (DG_ERR_INVALID_ARGUMENT): NULL light or out, NaN/Inf, a plane
 *  with zero normal, a point light on the plane, a directional light
 *  parallel to it, a zero direction. */
DG_API dg_result dg_shadow_matrix_make(dg_vec4 plane, const dg_light *light, dg_mat4 *out);
/** The same matrix returned by value; all zeros on bad input (the error is
 *  recorded for dg_last_error()). */
DG_API dg_mat4 dg_shadow_matrix(dg_vec4 plane, const dg_light *light);

/* ---- Casters and receivers --------------------------------------------- */

typedef struct dg_shadow_caster {
    const dg_mesh *mesh;
    dg_mat4 model;           /**< object to world; all zeros means identity */
    /** Planar shadows: the mesh is closed (or its triangles of either
     *  facing cover its outline from the light), so its shadow is drawn
     *  from the half of its triangles that keep one winding once flattened:
     *  about half the work. Leave it false for open meshes (a single-sided
     *  quad, a shell seen through a hole), whose shadow would lose parts. */
    bool closed;
} dg_shadow_caster;

/** A receiver plane and where on it shadows may fall. The normal of plane
 *  points to the side that faces the light (up for a floor, into the room
 *  for a wall); a receiver whose plane has the light behind it gets no
 *  shadow. Bounds: mesh (the receiver as drawn, e.g. the floor), else the
 *  parallelogram origin + s*edge_u + t*edge_v (0 <= s, t <= 1) lying on
 *  the plane, else (both unset) the whole visible plane. */
typedef struct dg_shadow_receiver {
    dg_vec4 plane;
    const dg_mesh *mesh;     /**< optional receiver geometry                   */
    dg_mat4 model;           /**< its model matrix; all zeros means identity   */
    dg_vec3 origin, edge_u, edge_v; /**< optional rectangle (used without mesh) */
} dg_shadow_receiver;

/* ---- Planar shadows ---------------------------------------------------- */

typedef struct dg_planar_shadow_desc {
    const dg_shadow_caster *casters;
    int caster_count;                   /**< >= 1                                  */
    const dg_shadow_receiver *receivers;
    int receiver_count;                 /**< >= 1                                  */
    const dg_light *light;              /**< NULL: the context's light (dg_set_light) */
    dg_vec3 color;                      /**< shadow colour, default black          */
    float opacity;                      /**< 0..1 blend weight of the colour; 0 means the default 0.5 */
    float offset_factor, offset_units;  /**< glPolygonOffset; 0 means the default -1, -2 */
    bool no_fog;                        /**< ignore the context's fog (see below)   */
} dg_planar_shadow_desc;

/** Draw the casters' shadows on the receivers (drawn before, with depth),
 *  with the current camera. Casters should lie between the light and the
 *  receiver; parts on the far side of the light are clipped. Needs a
 *  stencil buffer in the bound framebuffer (DG_ERR_UNSUPPORTED otherwise).
 *  Classic: dgDrawObject with the dgGeMatrix shadow pass. */
DG_API dg_result dg_draw_planar_shadows(dg_context *ctx, const dg_planar_shadow_desc *desc);

/* ---- Shadow maps (shader backend) -------------------------------------- */

typedef enum dg_shadow_map_storage {
    DG_SHADOW_MAP_AUTO = 0,       /**< depth texture where available, else packed RGBA8 */
    DG_SHADOW_MAP_DEPTH_TEXTURE,  /**< ES 3 or OES_depth_texture; unsupported otherwise  */
    DG_SHADOW_MAP_PACKED_RGBA8    /**< depth packed into RGBA8 (the ES 2 fallback)       */
} dg_shadow_map_storage;

typedef struct dg_shadow_map_desc {
    int size;                      /**< square size in texels, default 1024, 16..max texture size */
    dg_shadow_map_storage storage;
    int pcf_width;                 /**< width in texels of the PCF box filter, 1..7, default 3.
                                        The box is integrated exactly over the texels it
                                        covers ((width+1)^2 depth lookups), so the lit
                                        fraction ramps linearly over `width` texels across
                                        an axis-aligned edge (up to sqrt(2) times that
                                        across a diagonal one). */
    bool hard_edges;               /**< no filtering: one nearest lookup per pixel        */
    float darkness;                /**< fraction of the direct light removed in full shadow,
                                        0..1; 0 means the default 1 (ambient only) */
    float bias_scale;              /**< scales the depth bias (slope-scaled, in texels); 0 means 1 */
} dg_shadow_map_desc;

typedef struct dg_shadow_view {
    const dg_light *light;   /**< NULL: the context's light at render time            */
    dg_vec3 center;          /**< bounding sphere of the casters and receivers that    */
    float radius;            /**< should get shadows (> 0); outside it there are none  */
} dg_shadow_view;

typedef struct dg_shadow_map dg_shadow_map;

typedef struct dg_shadow_map_info {
    int size;
    int pcf_width;                  /**< 0 with hard edges                   */
    dg_shadow_map_storage storage;  /**< what was actually used (never AUTO) */
    bool rendered;
    bool perspective;               /**< point light                         */
    dg_mat4 light_view, light_proj; /**< light camera of the last render      */
    float texel_world;              /**< world size of a texel at the view centre */
} dg_shadow_map_info;

/** Create a shadow map on a shader-backend context (ES 1.1:
 *  DG_ERR_UNSUPPORTED; storage DEPTH_TEXTURE without depth textures:
 *  DG_ERR_UNSUPPORTED). desc may be NULL for the defaults. */
DG_API dg_result dg_shadow_map_create(dg_context *ctx, const dg_shadow_map_desc *desc, dg_shadow_map **out);
/** Destroy (NULL-safe); also unsets it where it is the context's shadow map. */
DG_API void dg_shadow_map_destroy(dg_shadow_map *map);
/** Render the casters' depth from the light. Uses its own framebuffer and
 *  restores the bound framebuffer and viewport. A point light must lie
 *  outside the view sphere. */
DG_API dg_result dg_shadow_map_render(dg_shadow_map *map, const dg_shadow_view *view,
                                      const dg_shadow_caster *casters, int caster_count);
/** Lit draws on ctx receive shadows from map (NULL turns shadow mapping
 *  off). Context state like the light and fog; the map must belong to ctx.
 *  Draws before the map's first render get no shadows. The light of the
 *  draws should be the one the map was rendered with. */
DG_API dg_result dg_set_shadow_map(dg_context *ctx, dg_shadow_map *map);
/** The context's shadow map, or NULL. */
DG_API dg_shadow_map *dg_get_shadow_map(const dg_context *ctx);
DG_API dg_result dg_shadow_map_get_info(const dg_shadow_map *map, dg_shadow_map_info *out);

#ifdef __cplusplus
}
#endif
#endif
