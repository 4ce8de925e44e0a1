/* Internals of the GL volume renderers (fixed shear-warp, ray marching, the
 * CPU shear-warp drawn as a quad). Not installed. */
#ifndef DMGL_VOLUME_GL_INTERNAL_H
#define DMGL_VOLUME_GL_INTERNAL_H

#include "core/context_internal.h"
#include "volume/volume_internal.h"

/* Everything a GL draw needs, resolved once per draw. */
typedef struct dgi_volume_frame {
    dg_mat4 model, view, proj;  /* context camera filled in where the view is zero */
    dg_mat4 voxel_to_clip;      /* proj * view * model * voxel_to_object           */
    int viewport[4];
    dg_volume_draw_desc draw;   /* defaults resolved                               */
} dgi_volume_frame;


/* What one renderer does (the library's ops-table pattern, see
 * docs/architecture.md). dg_volume_renderer_create picks the table of the
 * method once; after that the renderer only calls r->ops. Each table lives
 * in its renderer's file. */
typedef struct dgi_volume_renderer_ops {
    dg_volume_method method;
    /* What of the draw desc the renderer does (the others refuse it): scene
     * depth compositing (depth), self-shadowing (light_dir), the tone curve
     * and the edge fade. */
    bool scene_depth, self_shadow, tone_curve, edge_fade;
    /* Bytes of r->impl, the renderer's state: allocated zeroed before
     * create and freed after destroy by volume_gl.c. */
    size_t impl_size;
    /* Set up r->impl from r->desc (resolved); NULL: nothing to do. */
    dg_result (*create)(dg_volume_renderer *r);
    /* Free what r->impl holds (also after a failed create). */
    void (*destroy)(dg_volume_renderer *r);
    dg_result (*draw)(dg_volume_renderer *r, const dg_volume *vol, const dg_transfer_function *tf,
                      const dgi_volume_frame *fr);
    /* Draw the last intermediate image into rect (NDC x0, y0, x1, y1); NULL
     * where the renderer keeps none on the GPU. */
    dg_result (*draw_intermediate)(dg_volume_renderer *r, const float rect[4]);
} dgi_volume_renderer_ops;

/* CPU shear-warp drawn as one textured quad, any backend (shear_warp_cpu_draw.c). */
extern const dgi_volume_renderer_ops dgi_volume_renderer_cpu_ops;
/* Ray marching on the shader backend (ray_march.c). */
extern const dgi_volume_renderer_ops dgi_volume_renderer_shader_ops;
/* Shear-warp on the ES 1.1 fixed pipeline (shear_warp_fixed.c, compiled
 * only with the fixed backend). */
extern const dgi_volume_renderer_ops dgi_volume_renderer_fixed_ops;

struct dg_volume_renderer {
    dg_context *ctx;
    dg_volume_method method;
    dg_volume_renderer_desc desc;
    const dgi_volume_renderer_ops *ops;
    void *impl; /* the renderer's own state */
};

#endif
