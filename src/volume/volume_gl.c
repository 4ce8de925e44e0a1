/* dg_volume_renderer: the API and validation of the GL volume renderers;
 * each method is one ops table (volume_gl_internal.h) picked at creation:
 * shear_warp_cpu_draw.c, shear_warp_fixed.c, ray_march.c. */
#include "volume/volume_gl_internal.h"

#include "core/util.h"

#include <math.h>
#include <string.h>

const char *dg_volume_method_name(dg_volume_method m) {
    switch (m) {
    case DG_VOLUME_AUTO: return "auto";
    case DG_VOLUME_SHEAR_WARP_CPU: return "shear_warp_cpu";
    case DG_VOLUME_SHEAR_WARP_FIXED: return "shear_warp_fixed";
    case DG_VOLUME_RAY_MARCH: return "ray_march";
    }
    return "unknown";
}

dg_volume_method dg_volume_renderer_method(const dg_volume_renderer *r) { return r ? r->method : DG_VOLUME_AUTO; }

/* The ops table of a method, NULL where this build has none. */
static const dgi_volume_renderer_ops *method_ops(dg_volume_method m) {
    switch (m) {
    case DG_VOLUME_SHEAR_WARP_CPU: return &dgi_volume_renderer_cpu_ops;
    case DG_VOLUME_RAY_MARCH: return &dgi_volume_renderer_shader_ops;
    case DG_VOLUME_SHEAR_WARP_FIXED:
#if defined(DMGL_HAVE_FIXED) /* the one place that knows which backends were built */
        return &dgi_volume_renderer_fixed_ops;
#else
        return NULL;
#endif
    default: return NULL;
    }
}

/* dg_context_restore: the renderer's GL state (programs, volume and
 * transfer-function textures, intermediate images) is a cache made from
 * the volumes and functions it is given: dropped, and made again, empty,
 * so the next draw fills it. */
static dg_result renderer_restore(void *object, dgi_restore_stage stage) {
    dg_volume_renderer *r = object;
    if (stage == DGI_RESTORE_FORGET) {
        r->ops->destroy(r); /* nothing is current: its deletes reach no context */
        memset(r->impl, 0, r->ops->impl_size);
        return DG_OK;
    }
    if (stage != DGI_RESTORE_OBJECTS) return DG_OK;
    return r->ops->create ? r->ops->create(r) : DG_OK;
}

dg_result dg_volume_renderer_create(dg_context *ctx, const dg_volume_renderer_desc *desc, dg_volume_renderer **out) {
    static const char *fn = "dg_volume_renderer_create";
    DGI_CHECK_ARG(out != NULL, fn, "out is NULL");
    *out = NULL;
    DGI_CHECK_CTX(ctx, fn);
    dg_volume_renderer_desc d;
    memset(&d, 0, sizeof d);
    if (desc) d = *desc;
    if ((unsigned)d.method > DG_VOLUME_RAY_MARCH)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: unknown method %d", fn, (int)d.method);
    if (d.step == 0.0f) d.step = 0.5f;
    if (d.termination == 0.0f) d.termination = 0.99f;
    if (!dgi_finite(d.step) || d.step < 0.05f || d.step > 4.0f)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: step %g out of range [0.05,4] voxels", fn, (double)d.step);
    if (!dgi_finite(d.termination) || d.termination <= 0.0f || d.termination > 1.0f)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: termination %g out of range (0,1]", fn, (double)d.termination);
    dg_volume_method m = d.method;
    if (m == DG_VOLUME_AUTO) m = dgi_is_shader(ctx) ? DG_VOLUME_RAY_MARCH : DG_VOLUME_SHEAR_WARP_FIXED;
    if (m == DG_VOLUME_RAY_MARCH && !dgi_is_shader(ctx))
        return dgi_fail(DG_ERR_UNSUPPORTED, "%s: ray marching needs the shader backend (ES 2.0+); this is %s", fn,
                        dg_backend_name(ctx->backend));
    if (m == DG_VOLUME_SHEAR_WARP_FIXED && !dgi_is_fixed(ctx))
        return dgi_fail(DG_ERR_UNSUPPORTED,
                        "%s: the fixed-pipeline shear-warp runs on the fixed backend (ES 1.1); use ray marching or "
                        "the CPU shear-warp here",
                        fn);
    const dgi_volume_renderer_ops *ops = method_ops(m);
    if (!ops) return dgi_fail(DG_ERR_UNSUPPORTED, "%s: DMGL was built without the fixed backend", fn);
    dg_volume_renderer *r = dgi_calloc(1, sizeof *r);
    if (!r) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory", fn);
    r->ctx = ctx;
    r->desc = d;
    r->method = m;
    r->ops = ops;
    r->impl = dgi_calloc(1, ops->impl_size);
    if (!r->impl) {
        dgi_free(r);
        return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory", fn);
    }
    dgi_ensure_current(ctx);
    dg_result res = ops->create ? ops->create(r) : DG_OK;
    if (res != DG_OK) {
        dg_volume_renderer_destroy(r);
        return res;
    }
    dgi_context_attach(ctx, r); /* detached by its destroy (lifetimes: context_internal.h) */
    dgi_context_on_restore(ctx, r, renderer_restore);
    *out = r;
    return DG_OK;
}

void dg_volume_renderer_destroy(dg_volume_renderer *r) {
    if (!r) return;
    dgi_ensure_current(r->ctx);
    r->ops->destroy(r);
    dgi_free(r->impl);
    dgi_context_detach(r->ctx, r);
    dgi_free(r);
}

static dg_result resolve_frame(dg_volume_renderer *r, const dg_volume *vol, const dg_volume_view *view,
                               const dg_volume_draw_desc *draw, const char *fn, dgi_volume_frame *fr) {
    dg_context *ctx = r->ctx;
    memset(fr, 0, sizeof *fr);
    DGI_CHECK_ARG(view != NULL, fn, "view is NULL");
    dg_mat4 cam_view, cam_proj;
    dg_get_camera(ctx, &cam_view, &cam_proj);
    dg_volume_view v = *view;
    if (dgi_mat4_is_zero(&v.view)) v.view = cam_view;
    if (dgi_mat4_is_zero(&v.projection)) v.projection = cam_proj;
    dg_result res = dgi_volume_mvp(vol, &v, fn, &fr->voxel_to_clip);
    if (res != DG_OK) return res;
    fr->model = dgi_mat4_is_zero(&v.model) ? dg_mat4_identity() : v.model;
    fr->view = v.view;
    fr->proj = v.projection;
    memcpy(fr->viewport, ctx->viewport, sizeof fr->viewport);
    if (fr->viewport[2] <= 0 || fr->viewport[3] <= 0)
        return dgi_fail(DG_ERR_STATE, "%s: the viewport is empty (%dx%d)", fn, fr->viewport[2], fr->viewport[3]);
    dg_volume_draw_desc d;
    memset(&d, 0, sizeof d);
    if (draw) d = *draw;
    if (!dgi_finite3(d.light_dir) || !dgi_finite3(d.light_color) || !dgi_finite3(d.ambient))
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: light direction or colours are not finite", fn);
    if (d.light_color.x == 0.0f && d.light_color.y == 0.0f && d.light_color.z == 0.0f) d.light_color = dg_v3(1, 1, 1);
    if (d.ambient.x == 0.0f && d.ambient.y == 0.0f && d.ambient.z == 0.0f) d.ambient = dg_v3(0.25f, 0.25f, 0.25f);
    if (d.light_steps == 0) d.light_steps = 8;
    if (d.depth_slabs == 0) d.depth_slabs = 8;
    if (d.light_steps < 1 || d.light_steps > 64)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: light_steps %d out of range 1..64", fn, d.light_steps);
    if (d.depth_slabs < 1 || d.depth_slabs > 64)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: depth_slabs %d out of range 1..64", fn, d.depth_slabs);
    if ((unsigned)d.depth > DG_VOLUME_DEPTH_TEXTURE)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: unknown depth mode %d", fn, (int)d.depth);
    if (d.depth == DG_VOLUME_DEPTH_TEXTURE && (d.depth_texture == 0 || !glIsTexture(d.depth_texture)))
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: depth_texture %u is not a texture", fn, d.depth_texture);
    if (!r->ops->scene_depth && d.depth != DG_VOLUME_DEPTH_NONE)
        return dgi_fail(DG_ERR_UNSUPPORTED,
                        "%s: scene depth compositing needs ray marching (shader backend); %s draws over the scene",
                        fn, dg_volume_method_name(r->method));
    if (!r->ops->self_shadow && dg_vec3_length(d.light_dir) > 0.0f)
        return dgi_fail(DG_ERR_UNSUPPORTED,
                        "%s: self-shadowing needs ray marching or the fixed shear-warp; %s lights by gradient "
                        "(desc.shear_warp.light)",
                        fn, dg_volume_method_name(r->method));
    if ((unsigned)d.tone > DG_VOLUME_TONE_ACES)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: unknown tone %d", fn, (int)d.tone);
    if (d.exposure == 0.0f) d.exposure = 1.0f;
    if (!dgi_finite(d.exposure) || d.exposure < 0.0f)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: exposure %g must be finite and > 0", fn, (double)d.exposure);
    if (!dgi_finite(d.edge_fade) || d.edge_fade < 0.0f || d.edge_fade > 0.5f)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: edge_fade %g out of range [0,0.5]", fn, (double)d.edge_fade);
    if (!r->ops->tone_curve && d.tone != DG_VOLUME_TONE_NONE)
        return dgi_fail(DG_ERR_UNSUPPORTED,
                        "%s: %s composites emission and colour in one sum, to which no tone curve can apply; "
                        "scale the emission instead (ray marching has the curve)",
                        fn, dg_volume_method_name(r->method));
    if (!r->ops->edge_fade && d.edge_fade > 0.0f)
        return dgi_fail(DG_ERR_UNSUPPORTED, "%s: %s has no edge fade (ray march and the fixed shear-warp have)", fn,
                        dg_volume_method_name(r->method));
    fr->draw = d;
    return DG_OK;
}

dg_result dg_volume_renderer_draw(dg_volume_renderer *r, const dg_volume *vol, const dg_transfer_function *tf,
                                  const dg_volume_view *view, const dg_volume_draw_desc *draw) {
    static const char *fn = "dg_volume_renderer_draw";
    DGI_CHECK_ARG(r != NULL, fn, "renderer is NULL");
    DGI_CHECK_ALIVE(r->ctx, fn);
    DGI_CHECK_ARG(tf != NULL, fn, "transfer function is NULL");
    dg_result res = dgi_volume_check(vol, fn);
    if (res != DG_OK) return res;
    dgi_ensure_current(r->ctx);
    dgi_volume_frame fr;
    res = resolve_frame(r, vol, view, draw, fn, &fr);
    if (res != DG_OK) return res;
    return r->ops->draw(r, vol, tf, &fr);
}

dg_result dg_volume_renderer_draw_intermediate(dg_volume_renderer *r, float x0, float y0, float x1, float y1) {
    static const char *fn = "dg_volume_renderer_draw_intermediate";
    DGI_CHECK_ARG(r != NULL, fn, "renderer is NULL");
    DGI_CHECK_ALIVE(r->ctx, fn);
    DGI_CHECK_ARG(dgi_finite(x0) && dgi_finite(y0) && dgi_finite(x1) && dgi_finite(y1), fn,
                  "rectangle is not finite");
    dgi_ensure_current(r->ctx);
    const float rect[4] = {x0, y0, x1, y1};
    if (r->ops->draw_intermediate) return r->ops->draw_intermediate(r, rect);
    return dgi_fail(DG_ERR_UNSUPPORTED, "%s: only the fixed shear-warp keeps its intermediate image on the GPU "
                    "(the CPU one: dg_shear_warp_copy_intermediate)", fn);
}
