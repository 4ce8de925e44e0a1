/* Camera, light, material defaults and the backend-neutral part of dg_draw. */
#include "core/draw_internal.h"
#include "core/util.h"

#include <math.h>
#include <string.h>

dg_material dg_material_default(void) {
    dg_material m;
    memset(&m, 0, sizeof m);
    m.diffuse = dg_v4(0.8f, 0.8f, 0.8f, 1.0f);
    m.shininess = 32.0f;
    return m;
}

dg_result dg_set_camera(dg_context *ctx, dg_mat4 view, dg_mat4 proj) {
    DGI_CHECK_CTX(ctx, "dg_set_camera");
    DGI_CHECK_ARG(dg_mat4_is_finite(&view) && dg_mat4_is_finite(&proj), "dg_set_camera", "matrix has NaN or Inf");
    dg_mat4 inv;
    if (!dg_mat4_inverse(view, &inv)) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_set_camera: view matrix is singular");
    ctx->render.view = view;
    ctx->render.proj = proj;
    ctx->render.eye = dg_v3(inv.m[12], inv.m[13], inv.m[14]);
    return DG_OK;
}

dg_result dg_set_camera_look_at(dg_context *ctx, dg_vec3 eye, dg_vec3 target, dg_vec3 up, float fovy_deg, float aspect,
                                float znear, float zfar) {
    DGI_CHECK_CTX(ctx, "dg_set_camera_look_at");
    DGI_CHECK_ARG(dgi_finite(fovy_deg) && fovy_deg > 0 && fovy_deg < 180, "dg_set_camera_look_at",
                  "field of view must be in (0, 180) degrees");
    DGI_CHECK_ARG(dgi_finite(aspect) && aspect > 0, "dg_set_camera_look_at", "aspect must be > 0");
    DGI_CHECK_ARG(dgi_finite(znear) && dgi_finite(zfar) && znear > 0 && zfar > znear, "dg_set_camera_look_at",
                  "need 0 < znear < zfar");
    dg_vec3 fwd = dg_vec3_sub(target, eye);
    DGI_CHECK_ARG(dg_vec3_length(fwd) > 0 && dg_vec3_length(dg_vec3_cross(fwd, up)) > 0, "dg_set_camera_look_at",
                  "eye equals target or up is parallel to the view direction");
    return dg_set_camera(ctx, dg_mat4_look_at(eye, target, up),
                         dg_mat4_perspective(fovy_deg * DG_PI / 180.0f, aspect, znear, zfar));
}

void dg_get_camera(const dg_context *ctx, dg_mat4 *view, dg_mat4 *proj) {
    if (view) *view = ctx ? ctx->render.view : dg_mat4_identity();
    if (proj) *proj = ctx ? ctx->render.proj : dg_mat4_identity();
}

dg_result dg_set_light(dg_context *ctx, const dg_light *light) {
    DGI_CHECK_CTX(ctx, "dg_set_light");
    if (!light) {
        ctx->render.light_set = false;
        return DG_OK;
    }
    dg_light l = *light;
    DGI_CHECK_ARG((unsigned)l.type <= DG_LIGHT_POINT, "dg_set_light", "unknown light type");
    DGI_CHECK_ARG(dgi_finite3(l.direction) && dgi_finite3(l.position) && dgi_finite3(l.color) && dgi_finite3(l.ambient),
                  "dg_set_light", "light has NaN or Inf");
    if (l.direction.x == 0 && l.direction.y == 0 && l.direction.z == 0) l.direction = dg_v3(0, -1, 0);
    if (l.color.x == 0 && l.color.y == 0 && l.color.z == 0) l.color = dg_v3(1, 1, 1);
    if (l.constant_attenuation == 0 && l.linear_attenuation == 0 && l.quadratic_attenuation == 0)
        l.constant_attenuation = 1.0f;
    DGI_CHECK_ARG(l.constant_attenuation >= 0 && l.linear_attenuation >= 0 && l.quadratic_attenuation >= 0,
                  "dg_set_light", "attenuation factors must be >= 0");
    ctx->render.light = l;
    ctx->render.light_set = true;
    return DG_OK;
}

bool dg_get_light(const dg_context *ctx, dg_light *out) {
    if (!ctx || !ctx->render.light_set) return false;
    if (out) *out = ctx->render.light;
    return true;
}

dg_result dgi_draw_state_init(dg_context *ctx, const dg_draw_desc *d, dgi_draw_state *st) {
    memset(st, 0, sizeof *st);
    DGI_CHECK_ARG(d, "dg_draw", "desc is NULL");
    DGI_CHECK_ARG(d->mesh, "dg_draw", "desc.mesh is NULL");
    if (d->mesh->ctx != ctx) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_draw: the mesh belongs to another context");
    DGI_CHECK_ARG((unsigned)d->blend <= DG_BLEND_MULTIPLY, "dg_draw", "unknown blend mode");
    st->desc = d;
    st->mesh = d->mesh;
    st->model = dgi_mat4_is_zero(&d->model) ? dg_mat4_identity() : d->model;
    DGI_CHECK_ARG(dg_mat4_is_finite(&st->model), "dg_draw", "model matrix has NaN or Inf");
    st->view = ctx->render.view;
    st->proj = ctx->render.proj;
    st->model_view = dg_mat4_mul(st->view, st->model);
    st->view_proj = dg_mat4_mul(st->proj, st->view);
    st->mvp = dg_mat4_mul(st->proj, st->model_view);
    st->normal_matrix = dg_mat3_normal_matrix(st->model);
    st->material = d->material ? *d->material : dg_material_default();
    dg_material *m = &st->material;
    DGI_CHECK_ARG(dgi_finite(m->diffuse.x) && dgi_finite(m->diffuse.y) && dgi_finite(m->diffuse.z) &&
                      dgi_finite(m->diffuse.w) && dgi_finite3(m->specular) && dgi_finite3(m->emission) &&
                      dgi_finite(m->shininess),
                  "dg_draw", "material has NaN or Inf");
    if (m->shininess <= 0) m->shininess = 32.0f;
    if (m->shininess > 128) m->shininess = 128.0f; /* the ES 1.1 limit */
    if (m->texture && m->texture->ctx != ctx)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_draw: the material texture belongs to another context");
    if (m->texture && m->texture->type != DG_TEXTURE_2D)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_draw: the material texture must be 2D");
    st->render = &ctx->render;
    st->lit = ctx->render.light_set && !d->unlit;
    st->fog = ctx->render.fog_enabled && !d->no_fog;
    return DG_OK;
}

void dgi_apply_blend(dg_blend blend) {
    switch (blend) {
    case DG_BLEND_NONE: glDisable(GL_BLEND); return;
    case DG_BLEND_ALPHA: glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA); break;
    case DG_BLEND_PREMULTIPLIED: glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA); break;
    case DG_BLEND_ADD: glBlendFunc(GL_ONE, GL_ONE); break;
    case DG_BLEND_MULTIPLY: glBlendFunc(GL_DST_COLOR, GL_ZERO); break;
    }
    glEnable(GL_BLEND);
}

dg_result dg_draw(dg_context *ctx, const dg_draw_desc *desc) {
    DGI_CHECK_CTX(ctx, "dg_draw");
    dgi_ensure_current(ctx);
    dgi_draw_state st;
    dg_result r = dgi_draw_state_init(ctx, desc, &st);
    if (r != DG_OK) return r;
#if defined(DMGL_HAVE_FIXED)
    if (dgi_is_fixed(ctx)) return dgi_fixed_draw(ctx, &st);
#endif
    return dgi_shader_draw(ctx, &st);
}

dg_result dg_draw_texture_rect(dg_context *ctx, const dg_texture *tex, float x0, float y0, float x1, float y1,
                               const float rgba[4], dg_blend blend) {
    DGI_CHECK_CTX(ctx, "dg_draw_texture_rect");
    DGI_CHECK_ARG(tex, "dg_draw_texture_rect", "texture is NULL");
    DGI_CHECK_ARG(tex->ctx == ctx, "dg_draw_texture_rect", "the texture belongs to another context");
    DGI_CHECK_ARG(tex->type == DG_TEXTURE_2D, "dg_draw_texture_rect", "the texture must be 2D");
    DGI_CHECK_ARG(dgi_finite(x0) && dgi_finite(y0) && dgi_finite(x1) && dgi_finite(y1), "dg_draw_texture_rect",
                  "rectangle has NaN or Inf");
    DGI_CHECK_ARG((unsigned)blend <= DG_BLEND_MULTIPLY, "dg_draw_texture_rect", "unknown blend mode");
    dgi_ensure_current(ctx);
    const float white[4] = {1, 1, 1, 1};
    const float rect[4] = {x0, y0, x1, y1};
    if (!rgba) rgba = white;
#if defined(DMGL_HAVE_FIXED)
    if (dgi_is_fixed(ctx)) return dgi_fixed_draw_texture_rect(ctx, tex, rect, rgba, blend);
#endif
    return dgi_shader_draw_texture_rect(ctx, tex, rect, rgba, blend);
}
