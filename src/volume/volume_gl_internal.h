/* Internals of the GL volume renderers (fixed shear-warp, ray marching, the
 * CPU shear-warp drawn as a quad). Not installed. */
#ifndef DMGL_VOLUME_GL_INTERNAL_H
#define DMGL_VOLUME_GL_INTERNAL_H

#include "core/context_internal.h"
#include "volume/volume_internal.h"

typedef struct dgi_fixed_sw dgi_fixed_sw;
typedef struct dgi_ray_march dgi_ray_march;

struct dg_volume_renderer {
    dg_context *ctx;
    dg_volume_method method;
    dg_volume_renderer_desc desc;
    /* DG_VOLUME_SHEAR_WARP_CPU */
    dg_shear_warp *sw;
    dg_volume_image image;
    dg_texture *image_tex;
    bool image_float;
    uint8_t *image_bytes;
    /* the others */
    dgi_fixed_sw *fixed;
    dgi_ray_march *march;
};

/* Everything a GL draw needs, resolved once per draw. */
typedef struct dgi_volume_frame {
    dg_mat4 model, view, proj;  /* context camera filled in where the view is zero */
    dg_mat4 voxel_to_clip;      /* proj * view * model * voxel_to_object           */
    int viewport[4];
    dg_volume_draw_desc draw;   /* defaults resolved                               */
} dgi_volume_frame;


#if defined(DMGL_HAVE_FIXED)
dg_result dgi_fixed_sw_create(dg_volume_renderer *r, dgi_fixed_sw **out);
void dgi_fixed_sw_destroy(dg_context *ctx, dgi_fixed_sw *f);
dg_result dgi_fixed_sw_draw(dg_volume_renderer *r, const dg_volume *vol, const dg_transfer_function *tf,
                            const dgi_volume_frame *fr);
dg_result dgi_fixed_sw_draw_intermediate(dg_volume_renderer *r, const float rect[4]);
#endif

dg_result dgi_ray_march_create(dg_volume_renderer *r, dgi_ray_march **out);
void dgi_ray_march_destroy(dg_context *ctx, dgi_ray_march *m);
dg_result dgi_ray_march_draw(dg_volume_renderer *r, const dg_volume *vol, const dg_transfer_function *tf,
                             const dgi_volume_frame *fr);

#endif
