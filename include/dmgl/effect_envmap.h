/* DMGL environment mapping: reflections from a lat-long, sphere or cube
 * map, static or rendered every frame, and a sky background from the same
 * map. The same calls run on both backends.
 *
 * Reflection: r = e - 2(n.e)n with e the unit vector from the eye to the
 * surface point and n the unit world normal. The drawn colour is
 *   c = (1 - s) * lit + s * env(r)      (s = strength, 0..1)
 * with lit the colour of the plain draw (lighting, base texture); alpha
 * stays that of the plain draw.
 *
 * Map conventions (all directions in WORLD space unless said otherwise):
 *  - Cube map (Greene): the OpenGL convention. A direction selects the
 *    face of its largest component, and the face coordinates (s, t) of the
 *    GL specification's table (dg_envmap_cube_coords); face images are
 *    stored as in dg_texture_cube_from_images (row 0 is t = 0). The face
 *    camera of dg_envmap_face_camera (looking along the face's axis with up
 *    -Y for the X and Z faces, +Z for +Y, -Z for -Y) renders exactly that
 *    layout into a framebuffer (GL rows bottom to top = t).
 *  - Lat-long (Blinn & Newell): the map's POLE IS WORLD +Y. Blinn and
 *    Newell's formulas rho = acos(r_z), phi = atan2(r_y, r_x) are applied
 *    in the map frame (x, y, z) = (world X, world Z, world Y), that is
 *      rho = acos(r.Y)          angle from straight up, 0..pi
 *      phi = atan2(r.Z, r.X)    azimuth from +X towards +Z
 *    and the image pixel is column u = phi / 2pi (mod 1, so u = 0 at the
 *    left edge is phi = 0, world +X) and row v = rho / pi from the top
 *    (the top row is the zenith). A panorama seen from the inside is not
 *    mirrored. The seam phi = 0 leaves no line (see Backends).
 *  - Sphere map: the classic OpenGL GL_SPHERE_MAP convention in EYE space
 *    (the image of a mirror ball photographed by the current camera, a
 *    "matcap"): with r_e the eye-space reflection,
 *      m = 2 sqrt(r_e.x^2 + r_e.y^2 + (r_e.z + 1)^2),
 *      s = r_e.x / m + 1/2,  t = r_e.y / m + 1/2   (t = 1 is the top row).
 *    A sphere map therefore moves with the camera.
 *
 * Backends (how each works: docs/guide/envmap.md):
 *  - Shader (ES 2/3): r per pixel from the interpolated normal (after bump
 *    mapping, if any) and the true eye direction; lat-long maps show no
 *    line at their seam or at atan2's branch cut (on the ES 2 profile they
 *    are not mipmapped).
 *  - Fixed (ES 1.1): r per vertex (cube maps through
 *    GL_OES_texture_cube_map texgen), looked up per pixel. Lat-long images
 *    become a cube map on the CPU at creation; sphere-map coordinates are
 *    computed on the CPU per vertex every frame. Where the context has no
 *    cube maps, lat-long images are resampled on the CPU into a sphere map
 *    whenever the camera rotates, and cube maps are DG_ERR_UNSUPPORTED.
 *  - The two backends differ where per-vertex and per-pixel reflection
 *    differ (large curvature per triangle, silhouettes).
 *
 * Classic DMGL names: dgTexGen (reflection texture coordinates: texgen or
 * CPU), dgComputationCubemap (dg_envmap_update), dgBackground_gen
 * (dg_envmap_draw_background).
 */
#ifndef DMGL_EFFECT_ENVMAP_H
#define DMGL_EFFECT_ENVMAP_H

#include "dmgl/render.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum dg_envmap_kind {
    DG_ENVMAP_CUBE = 0, /**< cube map: six images, a converted lat-long image, a cube texture, or dynamic */
    DG_ENVMAP_LATLONG,  /**< latitude-longitude (equirectangular) image, 2:1 typically          */
    DG_ENVMAP_SPHERE    /**< sphere map in eye space (OpenGL convention)                         */
} dg_envmap_kind;

/** Draws the scene for one face of a dynamic cube map. The camera (view,
 *  proj) is already set with dg_set_camera and the face cleared; the
 *  callback draws with dg_draw etc. It must not draw with the envmap being
 *  updated (dg_draw then fails with DG_ERR_STATE). */
typedef void (*dg_envmap_scene_fn)(dg_context *ctx, const dg_mat4 *view, const dg_mat4 *proj, void *user);

typedef struct dg_envmap_desc {
    dg_envmap_kind kind;
    /** CUBE from images: six square images of equal size, dg_cube_face order. */
    const dg_image *faces;
    /** LATLONG, SPHERE: the map. CUBE: a lat-long image converted to a cube map. */
    const dg_image *image;
    /** Instead of images: a cube texture (CUBE) or a 2D texture (LATLONG, SPHERE);
     *  not owned, must outlive the envmap. A LATLONG texture needs the shader backend. */
    dg_texture *texture;
    /** CUBE: rendered by dg_envmap_update through draw_scene. */
    bool dynamic;
    /** CUBE: face size of a dynamic map (default 128) or of a converted
     *  lat-long image (default: the power of two >= image width / 4, halved
     *  until it fits). A size given is never clamped: beyond the context's
     *  max_cube_map_size, or when the six faces exceed the image pixel
     *  budget (dg_set_image_pixel_budget, 64 Mpixel: faces up to 3344), it
     *  is refused with DG_ERR_INVALID_ARGUMENT. */
    int size;
    dg_envmap_scene_fn draw_scene; /**< dynamic: required                       */
    void *user;                    /**< dynamic: handed to draw_scene            */
    float znear, zfar;             /**< dynamic: face camera clip distances (default 0.05, 100) */
    dg_vec4 clear_color;           /**< dynamic: faces are cleared to this first */
    float strength;                /**< 0..1; 0 means the default 1 (a mirror)   */
    /** Blend two mip levels (GL_LINEAR_MIPMAP_LINEAR). Default: bilinear in
     *  the nearest level (GL_LINEAR_MIPMAP_NEAREST), the cheaper lookup
     *  (docs/guide/envmap.md); maps given as a texture keep their own
     *  filter. */
    bool trilinear;
} dg_envmap_desc;

/** Create an environment map. Static maps from images are mipmapped where
 *  the context allows (see the lat-long note above); dynamic ones are not. */
DG_API dg_result dg_envmap_create(dg_context *ctx, const dg_envmap_desc *desc, dg_envmap **out);
DG_API void dg_envmap_destroy(dg_envmap *env);
/** Reflection strength s in 0..1 (0 leaves the lit colour, 1 a mirror). */
DG_API dg_result dg_envmap_set_strength(dg_envmap *env, float strength);
DG_API float dg_envmap_get_strength(const dg_envmap *env);
DG_API dg_envmap_kind dg_envmap_get_kind(const dg_envmap *env);
/** The texture sampled: the cube map (CUBE, and LATLONG on the fixed
 *  backend, where it is converted), else the 2D map. */
DG_API dg_texture *dg_envmap_texture(const dg_envmap *env);

/** Render the six faces of a dynamic cube map from `centre` (classic
 *  dgComputationCubemap): each face is cleared to clear_color, the face
 *  camera set (dg_envmap_face_camera) and draw_scene called. Call it every
 *  frame, or only when the scene changed. The bound framebuffer, viewport,
 *  camera, light and fog are restored afterwards. */
DG_API dg_result dg_envmap_update(dg_envmap *env, dg_vec3 centre);

/** Fill the background with the map as seen along each pixel's view ray
 *  for the current camera (perspective or orthographic projection; the ray
 *  is interpolated from the screen corners, exact when the projection's w
 *  depends on depth only) (classic dgBackground_gen): the sky is at
 *  infinity (camera translation ignored), drawn at the far plane with
 *  depth test LEQUAL and no depth write, so it may be drawn first or after
 *  the opaque geometry. Where the sky is magnified (a pixel spans less
 *  than a texel, the usual case) it samples the top level bilinearly.
 *  Cube and lat-long maps; sphere maps are refused (DG_ERR_UNSUPPORTED:
 *  their singular point lies at the view centre). */
DG_API dg_result dg_envmap_draw_background(dg_context *ctx, const dg_envmap *env);

/** The view and projection (90 degree square frustum) of cube face `face`
 *  seen from centre, as dg_envmap_update uses them. */
DG_API dg_result dg_envmap_face_camera(dg_cube_face face, dg_vec3 centre, float znear, float zfar, dg_mat4 *view,
                                       dg_mat4 *proj);

/** Convert a lat-long image (convention above) into six cube faces of
 *  size x size (bilinear, wrapped in u), each allocated in faces[0..5]
 *  with the image's channel count; free them with dg_image_free. GL-free.
 *  6 * size^2 must be within the image pixel budget (dg_image_pixel_budget). */
DG_API dg_result dg_envmap_cube_from_latlong(const dg_image *latlong, int size, dg_image faces[6]);

/** The documented mappings, for building and checking maps (GL-free).
 *  dir need not be unit length; u, v are image coordinates 0..1 (v from
 *  the top for lat-long; t = 1 at the top for sphere maps). */
DG_API void dg_envmap_latlong_coords(dg_vec3 dir, float *u, float *v);
DG_API dg_vec3 dg_envmap_latlong_direction(float u, float v);
DG_API void dg_envmap_sphere_coords(dg_vec3 eye_reflection, float *s, float *t);
/** Cube face of a direction and the face coordinates (s to the right, t
 *  down in the face image, 0..1). */
DG_API dg_cube_face dg_envmap_cube_coords(dg_vec3 dir, float *s, float *t);

#ifdef __cplusplus
}
#endif
#endif
