/* DMGL projective texture lighting: a slide projector that throws an image
 * onto whatever it lights, attached to a draw through dg_draw_desc.projector.
 *
 * Geometry. A projector has its own pose (position, target, up), vertical
 * field of view and aspect ratio, independent of the camera and of any
 * shadow camera. For an object point p (object space) drawn with model
 * matrix M, the projective texture coordinates are
 *     (s, t, r, q) = B * P * V * M * (p, 1)
 * with V the projector's look-at view, P its perspective projection and B
 * the bias (scale 0.5, offset 0.5). The slide texel seen at p is
 * (u, v) = (s / q, t / q); u = 0 is the slide's left edge, v = 0 its first
 * (bottom, GL order) row, so an image loaded top-to-bottom appears upright
 * when the projector's up vector points up. The model matrix comes from each
 * draw and the pose from the projector's current state, so moving either
 * moves the slide (classic dgTrackMotion); dg_projector_texture_matrix gives
 * B*P*V*M for a model matrix.
 *
 * Light. With d = q the depth of p along the projector's axis,
 *     L = intensity * color * slide(u, v) * att(d)
 * where p is inside the frustum (0 <= u, v <= 1 and d > 0), else L = 0:
 * nothing outside the frustum (the slide does not repeat: it behaves as if
 * clamped with a black border, classic dgMakeBorder) and nothing behind the
 * projector. The optional attenuation is
 *     att(d) = min(1, 1 / (c + l*d + k*d^2)),
 * 1 when off. The draw's colour (lighting, base texture, environment map,
 * bump mapping: everything before fog) becomes
 *     modulate:  clamp(color * L)   (the slide lets the scene be seen)
 *     add:       clamp(color + L)   (the slide adds light on top)
 * per channel; alpha is unchanged; fog then applies to the result. The
 * slide's edges are clamped (as CLAMP_TO_EDGE) whatever the slide
 * texture's own wrap mode. The shader backend samples the slide with its
 * own filtering; ES 1.1 samples a linear, unmipmapped copy. An add-mode
 * projector whose frustum misses a draw's mesh bounds is skipped for that
 * draw (it would add nothing). The projector throws no shadows: surfaces
 * behind others, or facing away, get the slide too (as in the classic
 * technique); combine with the shadow effect for occlusion.
 *
 * Backends.
 *  - Shader (ES 2.0 / 3.x): the frustum test and the border are exact per
 *    pixel and the slide texture is sampled itself (pixel updates show at
 *    once).
 *  - Fixed (ES 1.1): the same light from a copy of the slide, made at
 *    create/update and by dg_projector_refresh_slide; one or two texture
 *    units; intensity up to 4; with cube maps the border and the q > 0 cut
 *    are exact, without them the slide edge fades over half a slide texel.
 *    Add mode with attenuation takes a second, additive pass (where
 *    DG_BLEND_MULTIPLY is DG_ERR_UNSUPPORTED). Needs framebuffer objects
 *    (DG_ERR_UNSUPPORTED otherwise). Lighting is per vertex, the projector
 *    factor per pixel; the two backends agree to 8-bit precision.
 *  How each backend does it: docs/guide/projector.md.
 *
 * Classic DMGL names: dgLoadProjectionTexture = dg_projector_load_slide,
 * dgMakeBorder = the border/clamp handling above (automatic),
 * dgTrackMotion = the per-draw texture matrix (dg_projector_texture_matrix,
 * dg_projector_set_pose for a moving projector), dgDrawObject = dg_draw with
 * desc.projector set.
 */
#ifndef DMGL_EFFECT_PROJECTOR_H
#define DMGL_EFFECT_PROJECTOR_H

#include "dmgl/render.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum dg_projector_mode {
    DG_PROJECTOR_MODULATE = 0, /**< colour * L (default) */
    DG_PROJECTOR_ADD           /**< colour + L           */
} dg_projector_mode;

typedef struct dg_projector_desc {
    dg_vec3 position;      /**< where the projector is (world space)                  */
    dg_vec3 target;        /**< a point it looks at; != position                       */
    dg_vec3 up;            /**< up of the slide (default (0,1,0)); not along the axis  */
    float fovy_deg;        /**< vertical field of view, required, in (0, 180) degrees  */
    float aspect;          /**< width / height of the projected image, required, > 0   */
    dg_texture *slide;     /**< 2D slide image (not owned: it must outlive the projector);
                                NULL in dg_projector_update keeps the current one        */
    dg_projector_mode mode;
    dg_vec3 color;         /**< tint, each channel 0..1 (all zero means white)          */
    float intensity;       /**< 0..4, scales the tint (0 means 1)                        */
    bool attenuation;      /**< enable att(d) with the factors below                     */
    float constant_attenuation;  /**< c >= 0 (all three zero means c = 1)                */
    float linear_attenuation;    /**< l >= 0                                             */
    float quadratic_attenuation; /**< k >= 0                                             */
} dg_projector_desc;

/** Create a projector. Errors: NULL ctx/desc/out, NaN or Inf anywhere, field
 *  of view outside (0, 180), aspect <= 0, position == target, up parallel to
 *  the axis, NULL or non-2D slide or one of another context, intensity
 *  outside 0..4, tint outside 0..1, negative attenuation factors. */
DG_API dg_result dg_projector_create(dg_context *ctx, const dg_projector_desc *desc, dg_projector **out);
/** Replace all parameters (same rules; desc->slide NULL keeps the slide).
 *  On failure the projector keeps its previous state. */
DG_API dg_result dg_projector_update(dg_projector *proj, const dg_projector_desc *desc);
/** Move the projector (per frame): only the pose changes. */
DG_API dg_result dg_projector_set_pose(dg_projector *proj, dg_vec3 position, dg_vec3 target, dg_vec3 up);
/** Load an image file as the slide (RGBA8, clamped, linear), owned by the
 *  projector from now on (classic dgLoadProjectionTexture). */
DG_API dg_result dg_projector_load_slide(dg_projector *proj, const char *path);
/** The slide's pixels changed (dg_texture_update, a render target): copy
 *  them again for ES 1.1. A no-op on the shader backend. */
DG_API dg_result dg_projector_refresh_slide(dg_projector *proj);
DG_API void dg_projector_destroy(dg_projector *proj);

/** The current parameters (slide: the slide in use, possibly owned). */
DG_API dg_result dg_projector_get_desc(const dg_projector *proj, dg_projector_desc *out);
/** The projector's view (look-at) and projection (perspective) matrices.
 *  The projection's near and far planes (0.05 and 20 times the distance
 *  from position to target) do not matter: only s, t and q are used. */
DG_API dg_result dg_projector_matrices(const dg_projector *proj, dg_mat4 *view, dg_mat4 *projection);
/** B * P * V * model: object positions to projective slide coordinates
 *  (s, t, r, q); (s/q, t/q) is the slide position when q > 0. */
DG_API dg_result dg_projector_texture_matrix(const dg_projector *proj, dg_mat4 model, dg_mat4 *out);

#ifdef __cplusplus
}
#endif
#endif
