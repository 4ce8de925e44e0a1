/* DMGL volume rendering: shear-warp (Lacroute & Levoy 1994) on the CPU and on
 * the ES 1.1 fixed pipeline, GPU ray marching on the shader backend.
 *
 * A dg_volume is a plain host volume: dense float grids of density and,
 * optionally, temperature, nx x ny x nz voxels, x fastest, then y, then z.
 * It occupies the box of size (nx*sx, ny*sy, nz*sz) centred on the origin of
 * its object space; voxel (i,j,k) is the cell [i,i+1]x[j,j+1]x[k,k+1] in
 * voxel units, its value sits at the cell centre. Every renderer sees the
 * same field: the trilinear interpolation of the voxel values, clamped to the
 * edge inside the box and zero outside it.
 *
 * Rendering model (emission-absorption; single scattering from a light is
 * optional, dg_volume_draw_desc.light_dir): along a ray
 *   C = integral T(s) (sigma(s) c(s) + e(s)) ds,   T(s) = exp(-integral sigma),
 *   A = 1 - T(end)
 * where the transfer function gives the extinction sigma and colour c from the
 * density and the emitted radiance e from the temperature (fire). Images are
 * premultiplied RGBA: draw them with "over" (src + dst * (1 - A)).
 * A uniform volume of extinction sigma thus has transmittance exp(-sigma L)
 * along a path of length L (object units), whatever the renderer.
 */
#ifndef DMGL_VOLUME_H
#define DMGL_VOLUME_H

#include "dmgl/context.h"
#include "dmgl/image.h"
#include "dmgl/math.h"
#include "dmgl/texture.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ------------------------------------------------------------------------ */
/* Host volume                                                               */
/* ------------------------------------------------------------------------ */

/** Largest number of voxels along one axis of a dg_volume. GL renderers
 *  refuse volumes beyond their context's texture limits. */
#define DG_VOLUME_MAX_DIM 1024

typedef struct dg_volume dg_volume;

typedef struct dg_volume_desc {
    int nx, ny, nz;     /**< voxels per axis, 1..DG_VOLUME_MAX_DIM                   */
    float spacing[3];   /**< voxel size in object units; all zero: 1/max(nx,ny,nz)  */
                        /**< on every axis (the longest side of the box is 1)        */
    bool temperature;   /**< also hold a temperature field (fire)                    */
} dg_volume_desc;

DG_API dg_result dg_volume_create(const dg_volume_desc *desc, dg_volume **out);
DG_API void dg_volume_destroy(dg_volume *vol);
/** Copy nx*ny*nz densities (x fastest). Values must be finite; negative
 *  values are allowed and read as zero. Marks the volume changed. */
DG_API dg_result dg_volume_set_density(dg_volume *vol, const float *density);
/** Copy nx*ny*nz temperatures; needs a volume created with temperature. */
DG_API dg_result dg_volume_set_temperature(dg_volume *vol, const float *temperature);
/** Write access to the fields for solvers that fill them in place; call
 *  dg_volume_touch afterwards. The renderers check the values (NaN/Inf are
 *  refused at render time). Temperature is NULL without a temperature field. */
DG_API float *dg_volume_density(dg_volume *vol);
DG_API float *dg_volume_temperature(dg_volume *vol);
/** Mark the fields changed (after writing through the pointers above). */
DG_API dg_result dg_volume_touch(dg_volume *vol);
DG_API void dg_volume_dims(const dg_volume *vol, int *nx, int *ny, int *nz);
/** Voxel size in object units. */
DG_API dg_vec3 dg_volume_spacing(const dg_volume *vol);
/** Size of the volume's box in object units (dims * spacing). */
DG_API dg_vec3 dg_volume_extent(const dg_volume *vol);
DG_API bool dg_volume_has_temperature(const dg_volume *vol);
/** Incremented by every change; GL renderers re-upload when it moves. */
DG_API uint64_t dg_volume_version(const dg_volume *vol);
/** Fill the volume with an animated procedural smoke plume (fractal noise
 *  in a rising, swirling column) at time t seconds; with a temperature
 *  field, hot at the base (fire). Deterministic; for demos, tests and the
 *  bench. */
DG_API dg_result dg_volume_fill_smoke(dg_volume *vol, float t);

/* ------------------------------------------------------------------------ */
/* Transfer function                                                         */
/* ------------------------------------------------------------------------ */

#define DG_TF_MAX_POINTS 16

/** A control point of the density curve (piecewise linear between points). */
typedef struct dg_tf_point {
    float density;      /**< position in [0,1] of the density range               */
    float r, g, b;      /**< colour of the medium at this density (0..1)          */
    float opacity;      /**< extinction relative to desc.extinction, >= 0         */
} dg_tf_point;

/** A control point of the emission curve over temperature. */
typedef struct dg_tf_emission_point {
    float temperature;  /**< position in [0,1] of the temperature range           */
    float r, g, b;      /**< emitted radiance, relative to desc.emission          */
} dg_tf_emission_point;

typedef struct dg_transfer_function_desc {
    float density_max;  /**< density mapped to 1 (default 1); larger ones clamp   */
    /** Extinction coefficient sigma, per object unit, at opacity 1 (default
     *  10). The opacity of a sample taken over a step of length d is
     *  1 - exp(-sigma d): that is the opacity correction for sample spacing,
     *  so images do not depend on how finely a renderer samples. */
    float extinction;
    int point_count;    /**< 0: white, opacity = density (linear ramp)            */
    dg_tf_point points[DG_TF_MAX_POINTS]; /**< sorted by density                 */
    float temperature_min, temperature_max; /**< range mapped to [0,1] (0..1)    */
    float emission;     /**< radiance scale per object unit; 0: no emission      */
    int emission_count; /**< 0 with emission > 0: black-body-like ramp            */
    dg_tf_emission_point emission_points[DG_TF_MAX_POINTS];
    /** Blackbody emission (replaces emission_points): the normalised
     *  temperature x is a blackbody at 6500 K * x, emitting radiance
     *  emission * x^4 * dg_blackbody_rgb(6500 K * x): the colour of Planck's
     *  law through the CIE 1931 matching functions (as the 2D fire's), the
     *  brightness of Stefan-Boltzmann's T^4, sampled into DG_TF_MAX_POINTS
     *  emission points when the function is made. */
    bool emission_blackbody;
} dg_transfer_function_desc;

/** Grey smoke: opacity proportional to density, extinction sigma per unit. */
DG_API dg_transfer_function_desc dg_transfer_function_smoke(float extinction);
/** Fire: dark soot whose opacity follows density, plus blackbody emission
 *  (emission_blackbody: t_max is white-hot at 6500 K, t_min is black) from
 *  temperature in [t_min, t_max]. Meant to be drawn with a tone curve
 *  (dg_volume_draw_desc.tone), which takes the radiance above 1 in. */
DG_API dg_transfer_function_desc dg_transfer_function_fire(float extinction, float emission,
                                                           float t_min, float t_max);

typedef struct dg_transfer_function dg_transfer_function;

DG_API dg_result dg_transfer_function_create(const dg_transfer_function_desc *desc,
                                             dg_transfer_function **out);
DG_API void dg_transfer_function_destroy(dg_transfer_function *tf);
/** Replace the curves (validated like create; on error tf is unchanged). */
DG_API dg_result dg_transfer_function_set(dg_transfer_function *tf, const dg_transfer_function_desc *desc);
DG_API dg_transfer_function_desc dg_transfer_function_get(const dg_transfer_function *tf);
/** Incremented by every dg_transfer_function_set. */
DG_API uint64_t dg_transfer_function_version(const dg_transfer_function *tf);
DG_API bool dg_transfer_function_has_emission(const dg_transfer_function *tf);

/** The transfer function at one point, evaluated exactly (no tables). */
typedef struct dg_tf_sample {
    float extinction;   /**< sigma per object unit                                */
    float r, g, b;      /**< colour                                                */
    float er, eg, eb;   /**< emitted radiance per object unit                      */
} dg_tf_sample;
DG_API dg_tf_sample dg_transfer_function_eval(const dg_transfer_function *tf, float density,
                                              float temperature);
/** Opacity of a sample of this density taken over a step (object units):
 *  1 - exp(-sigma(density) * step). */
DG_API float dg_transfer_function_alpha(const dg_transfer_function *tf, float density, float step);
/** Correct an opacity defined for a reference step to another step:
 *  1 - (1 - alpha)^(step / ref_step). */
DG_API float dg_opacity_correct(float alpha, float ref_step, float step);

/* ------------------------------------------------------------------------ */
/* View and float images                                                     */
/* ------------------------------------------------------------------------ */

/** Where the volume is and how it is seen. Parallel or perspective follows
 *  from the projection. A matrix of all zeros means: identity for model; for
 *  view and projection, the context's camera (GL renderers) or identity
 *  (CPU renderers). */
typedef struct dg_volume_view {
    dg_mat4 model;       /**< volume object space to world                        */
    dg_mat4 view;        /**< world to eye                                        */
    dg_mat4 projection;  /**< eye to clip                                         */
} dg_volume_view;

/** Float image, premultiplied RGBA, rows bottom to top (as GL). */
typedef struct dg_volume_image {
    int width, height;
    float *rgba;
} dg_volume_image;

DG_API dg_result dg_volume_image_alloc(int width, int height, dg_volume_image *out);
DG_API void dg_volume_image_free(dg_volume_image *img);
/** How the emitted radiance (fire) becomes display values. The medium's
 *  colour c is a display colour, as every DMGL colour is, and composites as
 *  before; the emission part of the integral, E = integral T e ds (the
 *  smoke in front absorbing it), is radiance and may exceed 1. */
typedef enum dg_volume_tone {
    DG_VOLUME_TONE_NONE = 0,  /**< E added as it is (clamped by the target)                */
    /** exposure * E through the ACES fitted tone curve (Narkowicz 2015) and
     *  the sRGB encoding, per channel, then added (as the 2D fire's colour). */
    DG_VOLUME_TONE_ACES
} dg_volume_tone;

/** Composite over an opaque background (NULL: black) into an 8-bit RGBA image
 *  (rows top to bottom) for saving. */
DG_API dg_result dg_volume_image_to_image(const dg_volume_image *img, const float background[3],
                                          dg_image *out);
/** Root mean square difference over all four channels (0..1 scale). */
DG_API dg_result dg_volume_image_rmse(const dg_volume_image *a, const dg_volume_image *b, double *out);

/** Optional gradient lighting of the shear-warp renderers and the ray
 *  caster: the density gradient serves as a surface normal n = -grad/|grad|
 *  and the medium's colour is scaled by
 *      shade = 1 + w (ambient + (1 - ambient) max(0, n . L) - 1),
 *  L towards the light, w = min(1, |grad| h / (0.02 density_max)) (h the
 *  smallest voxel size) so that homogeneous regions, which have no surface,
 *  stay unshaded. Shear-warp shades the voxels (as in the paper), the ray
 *  caster its samples. Emission is not shaded. */
typedef struct dg_volume_gradient_light {
    dg_vec3 direction;  /**< the way the light travels, world space; zero: off */
    float ambient;      /**< 0..1 (default 0.3)                                */
} dg_volume_gradient_light;

/* ------------------------------------------------------------------------ */
/* CPU shear-warp                                                            */
/* ------------------------------------------------------------------------ */

/** Shear-warp renderer state; buffers are kept between frames. One thread. */
typedef struct dg_shear_warp dg_shear_warp;

typedef struct dg_shear_warp_desc {
    /** Early ray termination: a ray stops once its opacity reaches this
     *  (default 0.995; 1 disables termination). */
    float termination;
    /** Intermediate pixels per voxel along the slice axes (default 1, as in
     *  the paper; up to 4 for small volumes shown large). */
    float intermediate_scale;
    bool no_empty_skip;  /**< composite every voxel (for measurements)          */
    dg_volume_gradient_light light; /**< optional gradient lighting         */
} dg_shear_warp_desc;

/** What the last render did. */
typedef struct dg_shear_warp_info {
    int principal_axis;          /**< 0 = x, 1 = y, 2 = z of the volume           */
    int slice_step;              /**< +1: slices composited in increasing order   */
    bool perspective;
    int slice_count;
    int intermediate_width, intermediate_height;
    /** Warp: intermediate pixel (u, v, 1) to output pixel (x, y, 1), both
     *  with pixel centres at +0.5 and y up; 3x3, column-major. */
    float warp[9];
    double samples;              /**< samples resampled and composited           */
    double samples_possible;     /**< slices x their footprint                    */
    double encode_ms, composite_ms, warp_ms; /**< time in each stage              */
    /** This render encoded the volume. An unchanged volume is encoded once
     *  and reused: only a new volume version (dg_volume_set_density,
     *  dg_volume_touch, ...), transfer-function version, principal axis or,
     *  with gradient lighting, light direction in the volume's frame
     *  encodes again. */
    bool encoded;
    uint64_t encode_count;       /**< encodes since the renderer was created      */
} dg_shear_warp_info;

DG_API dg_result dg_shear_warp_create(const dg_shear_warp_desc *desc, dg_shear_warp **out);
DG_API void dg_shear_warp_destroy(dg_shear_warp *sw);
/** Render into out (its size is the output size): classify and encode the
 *  volume (skipped when the renderer holds this volume's encoding already,
 *  see dg_shear_warp_info.encoded), composite the sheared slices front to
 *  back into the intermediate image, warp that into out. Floating-point
 *  opacity throughout. One renderer keeps one volume's encoding: use one
 *  renderer per volume shown. Writing through dg_volume_density() needs
 *  dg_volume_touch() before the next render (as for the GL renderers). */
DG_API dg_result dg_shear_warp_render_cpu(dg_shear_warp *sw, const dg_volume *vol,
                                          const dg_transfer_function *tf,
                                          const dg_volume_view *view, dg_volume_image *out);
DG_API dg_result dg_shear_warp_get_info(const dg_shear_warp *sw, dg_shear_warp_info *out);
/** Change the gradient lighting (NULL or a zero direction: off). */
DG_API dg_result dg_shear_warp_set_light(dg_shear_warp *sw, const dg_volume_gradient_light *light);
/** Copy the last intermediate (sheared) image, the "after shear" stage, into
 *  a newly allocated image (free with dg_volume_image_free). */
DG_API dg_result dg_shear_warp_copy_intermediate(const dg_shear_warp *sw, dg_volume_image *out);

/* ------------------------------------------------------------------------ */
/* CPU ray caster (reference)                                                */
/* ------------------------------------------------------------------------ */

typedef struct dg_raycast_desc {
    /** Step along the ray in voxels of the smallest spacing (default 0.25;
     *  0.1 or less gives a converged reference). */
    float step;
    /** Opacity at which a ray stops (default 1: never, a reference). */
    float termination;
    dg_volume_gradient_light light; /**< optional gradient lighting         */
    /** Single scattering with self-shadowing, the ray marcher's model
     *  (dg_volume_draw_desc.light_dir and the three after it, same defaults):
     *  each sample's colour times ambient + light_color * exp(-tau), tau the
     *  midpoint sum of light_steps samples of the extinction on the way from
     *  the sample to where the light enters the box. Zero: off. */
    dg_vec3 light_dir;
    dg_vec3 light_color;
    dg_vec3 ambient;
    int light_steps;        /**< up to 64 (default 8)                       */
    /** Fade the field to zero over this distance from each face of the
     *  box, a fraction of the box's side (see dg_volume_draw_desc). */
    float edge_fade;
    dg_volume_tone tone;    /**< as dg_volume_draw_desc.tone               */
    float exposure;         /**< default 1                                 */
} dg_raycast_desc;

/** Reference ray cast: per pixel, the exact transfer function on the
 *  trilinearly interpolated field, midpoint rule with the exact opacity of
 *  each step. Slow; for tests, the bench and ground truth. */
DG_API dg_result dg_volume_raycast_cpu(const dg_volume *vol, const dg_transfer_function *tf,
                                       const dg_volume_view *view, const dg_raycast_desc *desc,
                                       dg_volume_image *out);

/* ------------------------------------------------------------------------ */
/* GL renderers: draw into the bound framebuffer                             */
/* ------------------------------------------------------------------------ */

typedef enum dg_volume_method {
    DG_VOLUME_AUTO = 0,         /**< ray march on shader, fixed shear-warp on ES 1.1   */
    DG_VOLUME_SHEAR_WARP_CPU,   /**< CPU shear-warp, its image drawn as a textured     */
                                /**< quad (any backend)                                 */
    DG_VOLUME_SHEAR_WARP_FIXED, /**< ES 1.1: the sheared slices as textured quads      */
                                /**< composited by the fixed pipeline into an          */
                                /**< intermediate target, then warped as a quad        */
    DG_VOLUME_RAY_MARCH         /**< shader backend: GPU ray marching                  */
} dg_volume_method;

/** How the scene's depth reaches the ray marcher. */
typedef enum dg_volume_depth {
    DG_VOLUME_DEPTH_NONE = 0,   /**< no depth compositing                              */
    /** The depth buffer of the bound framebuffer. ES 3: copied (blit) into a
     *  depth texture and read per pixel, so rays stop at the scene exactly.
     *  ES 2 (no depth blit): documented fallback, the march is split into
     *  depth_slabs slabs, each drawn at its front depth with the depth test
     *  on, so the scene hides the smoke behind it to within one slab (exact
     *  on ES 2 too: draw the scene into a render target with depth_texture
     *  and use DG_VOLUME_DEPTH_TEXTURE). */
    DG_VOLUME_DEPTH_FRAMEBUFFER,
    /** depth_texture holds window-space depth (0..1) of the scene in its
     *  red channel (a depth texture, or a float/8-bit colour texture), e.g.
     *  dg_texture_gl_name(dg_render_target_depth_texture(rt)). */
    DG_VOLUME_DEPTH_TEXTURE
} dg_volume_depth;

typedef struct dg_volume_renderer_desc {
    dg_volume_method method;
    /** Ray march step in voxels (default 0.5). */
    float step;
    /** Early ray termination opacity (default 0.99). */
    float termination;
    /** Shear-warp options for DG_VOLUME_SHEAR_WARP_CPU; its intermediate
     *  scale and gradient light also serve DG_VOLUME_SHEAR_WARP_FIXED. */
    dg_shear_warp_desc shear_warp;
} dg_volume_renderer_desc;

/** Per-draw options. Depth compositing belongs to ray marching; the
 *  shear-warp methods draw over the scene (asking them for it is
 *  DG_ERR_UNSUPPORTED). Self-shadowing: ray marching marches towards the
 *  light per sample; the ES 1.1 shear-warp makes the same light march per
 *  voxel on the CPU and classifies the lit voxels into its slices; the CPU
 *  shear-warp refuses it and lights by gradient instead. */
typedef struct dg_volume_draw_desc {
    /** Self-shadowing (single scattering): direction the light travels
     *  (world space). Each sample's colour is multiplied by ambient +
     *  light_color * exp(-tau), tau the midpoint sum of light_steps samples
     *  of the extinction from the sample to where the light enters the box.
     *  Zero: no light, the medium shows its own colour. */
    dg_vec3 light_dir;
    dg_vec3 light_color;   /**< default white                                       */
    dg_vec3 ambient;       /**< light reaching shadowed smoke (default 0.25 grey)  */
    int light_steps;       /**< steps of the light march (1..64, default 8)        */
    dg_volume_depth depth;
    unsigned depth_texture; /**< GL texture name for DG_VOLUME_DEPTH_TEXTURE        */
    int depth_slabs;       /**< ES 2 fallback slabs (default 8)                    */
    /** Tone curve of the emission (ray march; the shear-warp methods
     *  composite emission and colour in one sum, the ES 1.1 one in the
     *  blending unit, so no curve can follow: DG_ERR_UNSUPPORTED there).
     *  ES 2's depth slabs take the curve per slab (brighter than the exact
     *  curve where several slabs emit). */
    dg_volume_tone tone;
    float exposure;        /**< radiance scale before the curve (default 1)       */
    /** Hide the box: the field fades to zero (smoothstep) over this distance
     *  from each face, a fraction of the box's side (0..0.5; 0: off), so a
     *  field that reaches a face shows no flat side. Ray march, and the CPU
     *  ray cast for reference. */
    float edge_fade;
    /** Ray march: start each ray at a hashed per-pixel fraction of a step
     *  (interleaved gradient noise) instead of half a step, which turns the
     *  step's banding into fine noise. */
    bool jitter;
} dg_volume_draw_desc;

typedef struct dg_volume_renderer dg_volume_renderer;

DG_API dg_result dg_volume_renderer_create(dg_context *ctx, const dg_volume_renderer_desc *desc,
                                           dg_volume_renderer **out);
DG_API void dg_volume_renderer_destroy(dg_volume_renderer *r);
/** The method actually used (AUTO resolved). */
DG_API dg_volume_method dg_volume_renderer_method(const dg_volume_renderer *r);
/** Draw the volume into the bound framebuffer over what is there
 *  (premultiplied over), in the current viewport. Uploads the volume when
 *  its version changed. draw may be NULL. */
DG_API dg_result dg_volume_renderer_draw(dg_volume_renderer *r, const dg_volume *vol,
                                         const dg_transfer_function *tf, const dg_volume_view *view,
                                         const dg_volume_draw_desc *draw);
/** Fixed shear-warp only: draw the last intermediate image (the "after
 *  shear" stage) over the rectangle [x0,x1]x[y0,y1] of NDC. */
DG_API dg_result dg_volume_renderer_draw_intermediate(dg_volume_renderer *r, float x0, float y0,
                                                      float x1, float y1);
/* ------------------------------------------------------------------------ */
/* The smoke's shadow on the scene                                           */
/* ------------------------------------------------------------------------ */

/** A deep opacity map (Yuksel & Keyser 2008) of a volume from a directional
 *  light: across the light it covers the box's shadow; along it, four
 *  layers hold the transmittance exp(-integral of sigma) from where the
 *  light enters the box's depth range to 1/4, 2/4, 3/4 and all of it
 *  (marched on the CPU, the exact transfer function on the trilinear field,
 *  8 bits a layer). While set on the context (dg_set_volume_shadow) every
 *  lit dg_draw multiplies its direct light (diffuse and specular) by the
 *  transmittance at the surface point, interpolated between the layers, so
 *  the floor and objects under a plume darken by the smoke above them.
 *  Shader backend only (ES 1.1 has no per-pixel lookup: DG_ERR_UNSUPPORTED). */
typedef struct dg_volume_shadow dg_volume_shadow;

typedef struct dg_volume_shadow_desc {
    int size;          /**< texels per side of the map (4..1024, default 64)             */
    int steps;         /**< march steps through the box's depth, a multiple of 4 (default 64) */
    float edge_fade;   /**< as dg_volume_draw_desc.edge_fade (match the draw's)           */
} dg_volume_shadow_desc;

DG_API dg_result dg_volume_shadow_create(dg_context *ctx, const dg_volume_shadow_desc *desc,
                                         dg_volume_shadow **out);
DG_API void dg_volume_shadow_destroy(dg_volume_shadow *shadow);
/** Make the map of vol placed by model (NULL or zero: identity) for a light
 *  travelling along light_dir (world space); call it when the volume, the
 *  placement or the light change. */
DG_API dg_result dg_volume_shadow_update(dg_volume_shadow *shadow, const dg_volume *vol,
                                         const dg_transfer_function *tf, const dg_mat4 *model,
                                         dg_vec3 light_dir);
/** The transmittance the lit shader applies at a world point (the same
 *  lookup on the CPU: bilinear per layer, linear between layers); 1 outside
 *  the map. DG_ERR_STATE before the first update. */
DG_API dg_result dg_volume_shadow_transmittance(const dg_volume_shadow *shadow, dg_vec3 world, float *out);
/** Lit draws of ctx take this volume shadow (NULL: none); it stays set
 *  until replaced, cleared or destroyed. */
DG_API dg_result dg_set_volume_shadow(dg_context *ctx, dg_volume_shadow *shadow);

/** Name of a method, e.g. "ray_march". */
DG_API const char *dg_volume_method_name(dg_volume_method method);

#ifdef __cplusplus
}
#endif
#endif
