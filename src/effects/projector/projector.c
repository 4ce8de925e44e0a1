/* Projective texture lighting: the projector object and the shader-backend
 * feature (per-pixel q test, frustum test and slide lookup). The ES 1.1
 * implementation is in projector_fixed.c. */
#include "effects/projector/projector_internal.h"
#include "core/util.h"
#include "core/backend_ops.h"

#include <math.h>
#include <string.h>

bool dgi_projector_force_planar = false;

static bool vec3_is_zero(dg_vec3 v) { return v.x == 0 && v.y == 0 && v.z == 0; }

float dgi_projector_scale_for(dg_vec3 t) {
    float m = fmaxf(t.x, fmaxf(t.y, t.z));
    return m <= 1.0f ? 1.0f : m <= 2.0f ? 2.0f : 4.0f;
}

bool dgi_projector_fixed_two_pass(const dg_projector *p) {
    if (p->desc.mode != DG_PROJECTOR_ADD) return false;
    /* Cube path: one stage adds the (clamped) copy; attenuation needs a
     * product first. 2D path: the q step always needs a product. */
    return !p->use_cube || p->desc.attenuation;
}

/* Validate desc against the projector's current state (cur may be NULL
 * when creating) and produce the resolved parameters. */
static dg_result resolve(dg_context *ctx, const dg_projector_desc *in, const dg_projector *cur, const char *fn,
                         dg_projector *out) {
    DGI_CHECK_ARG(in, fn, "desc is NULL");
    dg_projector_desc d = *in;
    DGI_CHECK_ARG(dgi_finite3(d.position) && dgi_finite3(d.target) && dgi_finite3(d.up), fn,
                  "position, target or up has NaN or Inf");
    DGI_CHECK_ARG(dgi_finite(d.fovy_deg) && d.fovy_deg > 0 && d.fovy_deg < 180, fn,
                  "fovy_deg must be in (0, 180) degrees");
    DGI_CHECK_ARG(dgi_finite(d.aspect) && d.aspect > 0, fn, "aspect must be > 0");
    DGI_CHECK_ARG((unsigned)d.mode <= DG_PROJECTOR_ADD, fn, "unknown mode");
    DGI_CHECK_ARG(dgi_finite3(d.color) && dgi_finite(d.intensity), fn, "color or intensity has NaN or Inf");
    DGI_CHECK_ARG(dgi_finite(d.constant_attenuation) && dgi_finite(d.linear_attenuation) &&
                      dgi_finite(d.quadratic_attenuation),
                  fn, "attenuation factor has NaN or Inf");
    if (vec3_is_zero(d.up)) d.up = dg_v3(0, 1, 0);
    dg_vec3 axis = dg_vec3_sub(d.target, d.position);
    float dist = dg_vec3_length(axis);
    DGI_CHECK_ARG(dist > 0 && dgi_finite(dist), fn, "position equals target");
    dg_vec3 f = dg_vec3_scale(axis, 1.0f / dist), u = dg_vec3_normalize(d.up);
    DGI_CHECK_ARG(dg_vec3_length(dg_vec3_cross(f, u)) > 1e-6f, fn, "up is parallel to the projector's axis");
    if (vec3_is_zero(d.color)) d.color = dg_v3(1, 1, 1);
    DGI_CHECK_ARG(d.color.x >= 0 && d.color.x <= 1 && d.color.y >= 0 && d.color.y <= 1 && d.color.z >= 0 &&
                      d.color.z <= 1,
                  fn, "color channels must be in 0..1");
    if (d.intensity == 0) d.intensity = 1.0f;
    DGI_CHECK_ARG(d.intensity > 0 && d.intensity <= 4, fn, "intensity must be in 0..4");
    DGI_CHECK_ARG(d.constant_attenuation >= 0 && d.linear_attenuation >= 0 && d.quadratic_attenuation >= 0, fn,
                  "attenuation factors must be >= 0");
    if (d.constant_attenuation == 0 && d.linear_attenuation == 0 && d.quadratic_attenuation == 0)
        d.constant_attenuation = 1.0f;
    if (!d.slide) {
        if (!cur) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: desc.slide is NULL", fn);
        d.slide = cur->desc.slide;
    }
    if (d.slide->ctx != ctx) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: the slide belongs to another context", fn);
    if (d.slide->type != DG_TEXTURE_2D) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: the slide must be a 2D texture", fn);
    if (d.slide->width <= 0 || d.slide->height <= 0)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: the slide has zero size", fn);

    dg_mat4 view = dg_mat4_look_at(d.position, d.target, d.up);
    dg_mat4 proj = dg_mat4_perspective(d.fovy_deg * DG_PI / 180.0f, d.aspect, 0.05f * dist, 20.0f * dist);
    if (!dg_mat4_is_finite(&view) || !dg_mat4_is_finite(&proj))
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: the frustum is degenerate (extreme field of view or aspect)", fn);
    out->ctx = ctx;
    out->desc = d;
    out->view = view;
    out->proj = proj;
    out->tint = dg_vec3_scale(d.color, d.intensity);
    out->throw_distance = dist;
    return DG_OK;
}

/* Apply resolved parameters to p; on failure of the ES 1.1 copies p keeps
 * the new parameters but refuses to draw until a later update succeeds. */
static void assign(dg_projector *p, const dg_projector *r) {
    p->desc = r->desc;
    p->view = r->view;
    p->proj = r->proj;
    p->tint = r->tint;
    p->throw_distance = r->throw_distance;
}

static dg_result sync(dg_projector *p, bool force_copy) { return p->ops->sync(p, force_copy); }

/* dg_context_restore: the slide, the ramp and the q step are textures of
 * their own (back from their kept pixels, at the textures' stage); the
 * ES 1.1 slide copy is drawn, so it is drawn again here, into a copy made
 * anew: its black border (or the cube's five other faces) is never drawn,
 * and a drawn texture comes back with undefined texels. */
static dg_result projector_restore(void *object, dgi_restore_stage stage) {
    dg_projector *p = object;
    if (stage == DGI_RESTORE_FORGET) p->copy_valid = false;
    if (stage != DGI_RESTORE_OBJECTS || !dgi_is_fixed(p->ctx)) return DG_OK;
    p->copy_width = p->copy_height = 0; /* a new copy texture, cleared to black */
    return sync(p, true);
}

dg_result dg_projector_create(dg_context *ctx, const dg_projector_desc *desc, dg_projector **out) {
    DGI_CHECK_ARG(out, "dg_projector_create", "out is NULL");
    *out = NULL;
    DGI_CHECK_CTX(ctx, "dg_projector_create");
    dg_projector tmp;
    memset(&tmp, 0, sizeof tmp);
    dg_result r = resolve(ctx, desc, NULL, "dg_projector_create", &tmp);
    if (r != DG_OK) return r;
    if (dgi_is_fixed(ctx) && !ctx->caps.fbo)
        return DGI_FAIL(DG_ERR_UNSUPPORTED, "ES 1.1 projectors need framebuffer objects "
                                            "(GL_OES_framebuffer_object) to copy the slide");
    dg_projector *p = dgi_calloc(1, sizeof *p);
    if (!p) return DGI_FAIL(DG_ERR_OUT_OF_MEMORY, "out of memory");
    assign(p, &tmp);
    p->ctx = ctx;
    p->ops = dgi_is_fixed(ctx) ? DGI_FIXED_OPS(dgi_projector_fixed_ops) : &dgi_projector_shader_ops;
    p->use_cube = ctx->caps.cube_map && !dgi_projector_force_planar;
    dgi_ensure_current(ctx);
    r = sync(p, true);
    if (r != DG_OK) {
        dg_projector_destroy(p);
        return r;
    }
    dgi_context_attach(ctx, p); /* detached by its destroy (lifetimes: context_internal.h) */
    dgi_context_on_restore(ctx, p, projector_restore);
    *out = p;
    return DG_OK;
}

dg_result dg_projector_update(dg_projector *p, const dg_projector_desc *desc) {
    DGI_CHECK_ARG(p, "dg_projector_update", "projector is NULL");
    DGI_CHECK_ALIVE(p->ctx, "dg_projector_update");
    dg_projector tmp;
    memset(&tmp, 0, sizeof tmp);
    dg_result r = resolve(p->ctx, desc, p, "dg_projector_update", &tmp);
    if (r != DG_OK) return r;
    dgi_ensure_current(p->ctx);
    assign(p, &tmp);
    /* A slide passed again is copied again: its pixels may have changed, or
     * it may be a new texture at a freed one's address. */
    return sync(p, desc->slide != NULL);
}

dg_result dg_projector_set_pose(dg_projector *p, dg_vec3 position, dg_vec3 target, dg_vec3 up) {
    DGI_CHECK_ARG(p, "dg_projector_set_pose", "projector is NULL");
    DGI_CHECK_ALIVE(p->ctx, "dg_projector_set_pose");
    dg_projector_desc d = p->desc;
    d.position = position;
    d.target = target;
    d.up = up;
    dg_projector tmp;
    memset(&tmp, 0, sizeof tmp);
    dg_result r = resolve(p->ctx, &d, p, "dg_projector_set_pose", &tmp);
    if (r != DG_OK) return r;
    dgi_ensure_current(p->ctx);
    assign(p, &tmp);
    return sync(p, false); /* the attenuation ramp depends on the throw distance */
}

dg_result dg_projector_load_slide(dg_projector *p, const char *path) {
    DGI_CHECK_ARG(p, "dg_projector_load_slide", "projector is NULL");
    DGI_CHECK_ALIVE(p->ctx, "dg_projector_load_slide");
    DGI_CHECK_ARG(path, "dg_projector_load_slide", "path is NULL");
    dg_image img;
    memset(&img, 0, sizeof img);
    dg_result r = dg_image_load(path, 4, &img);
    if (r != DG_OK) return r;
    if (img.width <= 0 || img.height <= 0) {
        dg_image_free(&img);
        return DGI_FAIL(DG_ERR_FORMAT, "%s has zero size", path);
    }
    dg_texture_desc td;
    memset(&td, 0, sizeof td);
    td.format = DG_FORMAT_RGBA8;
    td.filter = DG_FILTER_LINEAR;
    td.wrap = DG_WRAP_CLAMP;
    dg_texture *tex = NULL;
    r = dg_texture_from_image(p->ctx, &img, &td, &tex);
    dg_image_free(&img);
    if (r != DG_OK) return r;
    dg_texture *old = p->owned_slide;
    p->owned_slide = tex;
    p->desc.slide = tex;
    r = sync(p, true);
    dg_texture_destroy(old);
    return r;
}

dg_result dg_projector_refresh_slide(dg_projector *p) {
    DGI_CHECK_ARG(p, "dg_projector_refresh_slide", "projector is NULL");
    DGI_CHECK_ALIVE(p->ctx, "dg_projector_refresh_slide");
    if (!dgi_context_has(p->ctx, p->desc.slide))
        return DGI_FAIL(DG_ERR_STATE, "the slide texture was destroyed");
    dgi_ensure_current(p->ctx);
    return sync(p, true);
}

void dg_projector_destroy(dg_projector *p) {
    if (!p) return;
    dgi_ensure_current(p->ctx);
    p->ops->release(p);
    dg_texture_destroy(p->owned_slide);
    dgi_context_detach(p->ctx, p);
    dgi_free(p);
}

dg_result dg_projector_get_desc(const dg_projector *p, dg_projector_desc *out) {
    DGI_CHECK_ARG(p, "dg_projector_get_desc", "projector is NULL");
    DGI_CHECK_ARG(out, "dg_projector_get_desc", "out is NULL");
    *out = p->desc;
    return DG_OK;
}

dg_result dg_projector_matrices(const dg_projector *p, dg_mat4 *view, dg_mat4 *projection) {
    DGI_CHECK_ARG(p, "dg_projector_matrices", "projector is NULL");
    if (view) *view = p->view;
    if (projection) *projection = p->proj;
    return DG_OK;
}

dg_mat4 dgi_projector_bias_matrix(void) {
    dg_mat4 b = dg_mat4_identity();
    b.m[0] = b.m[5] = b.m[10] = 0.5f;
    b.m[12] = b.m[13] = b.m[14] = 0.5f;
    return b;
}

dg_result dg_projector_texture_matrix(const dg_projector *p, dg_mat4 model, dg_mat4 *out) {
    DGI_CHECK_ARG(p, "dg_projector_texture_matrix", "projector is NULL");
    DGI_CHECK_ARG(out, "dg_projector_texture_matrix", "out is NULL");
    DGI_CHECK_ARG(dg_mat4_is_finite(&model), "dg_projector_texture_matrix", "model matrix has NaN or Inf");
    *out = dg_mat4_mul(dgi_projector_bias_matrix(), dg_mat4_mul(p->proj, dg_mat4_mul(p->view, model)));
    return DG_OK;
}

bool dgi_projector_misses(const dg_projector *p, const dg_mesh *mesh, const dg_mat4 *model) {
    dg_mat4 a = dg_mat4_mul(p->proj, dg_mat4_mul(p->view, *model));
    unsigned all = 31u;
    for (int i = 0; i < 8 && all; ++i) {
        dg_vec4 c = dg_v4(i & 1 ? mesh->bounds_max.x : mesh->bounds_min.x, i & 2 ? mesh->bounds_max.y : mesh->bounds_min.y,
                          i & 4 ? mesh->bounds_max.z : mesh->bounds_min.z, 1.0f);
        dg_vec4 k = dg_mat4_mul_vec4(a, c);
        /* The frustum is |x| <= w, |y| <= w, w > 0: five half-spaces. The
         * mesh lies in the box, so if every corner is outside one of them,
         * so is every point of the mesh. */
        unsigned out = (k.x > k.w ? 1u : 0u) | (k.x < -k.w ? 2u : 0u) | (k.y > k.w ? 4u : 0u) |
                       (k.y < -k.w ? 8u : 0u) | (k.w <= 0 ? 16u : 0u);
        all &= out;
    }
    return all != 0;
}

bool dgi_projector_applies(const dgi_draw_state *st) {
    const dg_projector *p = st->desc->projector;
    if (!p) return false;
    if (p->desc.mode == DG_PROJECTOR_ADD && p->ctx == st->mesh->ctx && dgi_projector_misses(p, st->mesh, &st->model))
        return false;
    return true;
}

