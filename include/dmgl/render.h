/* DMGL rendering: camera, light, materials and drawing meshes.
 *
 * The same calls run on both backends. Lighting is the Blinn-Phong model
 *   c = tex * (Ke + att * (La*Kd + Ld*Kd*max(N.L,0) + Ls*Ks*max(N.H,0)^n))
 * evaluated per vertex (Gouraud) on the fixed backend and per pixel on the
 * shader backend. ES 1.1 has no local viewer, so the fixed backend's H uses
 * the viewer at infinity (eye direction +Z in eye space); the shader backend
 * uses the true eye direction. Both agree where the surface faces the eye.
 * att = 1/(c + l*d + q*d^2) for point lights (it scales the light's ambient
 * too, as in OpenGL), 1 for directional lights; the lit colour is clamped
 * to 0..1 before the texture modulates it.
 */
#ifndef DMGL_RENDER_H
#define DMGL_RENDER_H

#include "dmgl/math.h"
#include "dmgl/mesh.h"
#include "dmgl/texture.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum dg_light_type {
    DG_LIGHT_DIRECTIONAL = 0,
    DG_LIGHT_POINT
} dg_light_type;

typedef struct dg_light {
    dg_light_type type;
    dg_vec3 direction;   /**< directional: the way the light travels (default (0,-1,0)) */
    dg_vec3 position;    /**< point: world position                                      */
    dg_vec3 color;       /**< diffuse and specular colour (default white)                */
    dg_vec3 ambient;     /**< ambient colour (default none)                              */
    float constant_attenuation;  /**< point: 1/(c + l*d + q*d^2); default c=1, l=q=0     */
    float linear_attenuation;
    float quadratic_attenuation;
} dg_light;

typedef struct dg_material {
    dg_vec4 diffuse;     /**< Kd (also the ambient reflectance); default (0.8,0.8,0.8,1) */
    dg_vec3 specular;    /**< Ks, default none                                          */
    dg_vec3 emission;    /**< Ke, default none                                          */
    float shininess;     /**< n, 1..128; default 32                                     */
    dg_texture *texture; /**< base colour texture, modulates the lit colour (optional)   */
} dg_material;

typedef enum dg_blend {
    DG_BLEND_NONE = 0,
    DG_BLEND_ALPHA,      /**< src*a + dst*(1-a) */
    DG_BLEND_PREMULTIPLIED, /**< src + dst*(1-a) */
    DG_BLEND_ADD,        /**< src + dst          */
    DG_BLEND_MULTIPLY    /**< src * dst          */
} dg_blend;

/* Effects attach to a draw; their types are defined in dmgl/effect_*.h. */
typedef struct dg_projector dg_projector;
typedef struct dg_envmap dg_envmap;
typedef struct dg_bumpmap dg_bumpmap;

typedef struct dg_draw_desc {
    const dg_mesh *mesh;
    dg_mat4 model;               /**< object to world; all zeros means identity */
    const dg_material *material; /**< NULL: default material                     */
    const dg_projector *projector; /**< projective texture light (optional)      */
    const dg_envmap *envmap;     /**< environment reflection (optional)          */
    const dg_bumpmap *bump;      /**< bump mapping (optional)                    */
    bool unlit;                  /**< colour = Kd * tex, no lighting             */
    bool no_fog;                 /**< ignore the context's fog for this draw     */
    bool no_shadow_map;          /**< ignore the context's shadow map (dg_set_shadow_map)
                                      for this draw: a lamp, a sky dome, a gizmo     */
    dg_blend blend;
    bool no_depth_test;
    bool no_depth_write;
    bool cull_back;              /**< cull back faces                            */
} dg_draw_desc;

/** Camera used by subsequent draws. The eye position is derived from view. */
DG_API dg_result dg_set_camera(dg_context *ctx, dg_mat4 view, dg_mat4 proj);
/** Convenience: look-at view and perspective (vertical fov in degrees). */
DG_API dg_result dg_set_camera_look_at(dg_context *ctx, dg_vec3 eye, dg_vec3 target, dg_vec3 up,
                                       float fovy_deg, float aspect, float znear, float zfar);
DG_API void dg_get_camera(const dg_context *ctx, dg_mat4 *view, dg_mat4 *proj);
/** The scene light (NULL: no lighting light; draws are then lit by emission only). */
DG_API dg_result dg_set_light(dg_context *ctx, const dg_light *light);
DG_API bool dg_get_light(const dg_context *ctx, dg_light *out);

/** Draw a mesh with the current camera, light, fog and the attached effects. */
DG_API dg_result dg_draw(dg_context *ctx, const dg_draw_desc *desc);

/** Draw tex over the rectangle [x0,x1]x[y0,y1] in normalised device
 *  coordinates (-1..1), tinted by rgba, with blending; no depth test. */
DG_API dg_result dg_draw_texture_rect(dg_context *ctx, const dg_texture *tex, float x0, float y0,
                                      float x1, float y1, const float rgba[4], dg_blend blend);

/** The default material values (what a NULL material means). */
DG_API dg_material dg_material_default(void);

#ifdef __cplusplus
}
#endif
#endif
