/* Shadow mapping, the API (shadowmap_shader.c holds the depth programs and
 * the lit-shader feature). On the shader backend only: depth from the light into a depth
 * texture (or packed into RGBA8 without one), looked up with PCF in the lit
 * shader through the `shadowmap` feature (fs_shadow hook).
 *
 * The shadow map is context state (dg_set_shadow_map), kept in the
 * context's resource slot with the depth programs, because dg_draw_desc
 * has no field for it.
 *
 * PCF: a box of `width` texels centred on the lookup point, integrated
 * exactly over the texels it overlaps: (width+1)^2 nearest comparisons
 * weighted by the overlap (1 - frac, 1, ..., 1, frac per axis), which is
 * what bilinear PCF generalises to; the result is a linear ramp across the
 * edge rather than the stipple of point taps.
 *
 * Depth comparison happens in linear light-space depth (world units), so
 * one bias formula serves orthographic and perspective light cameras:
 *   bias = texel * bias_scale * (1 + 0.75 (width + 1) tan(theta))
 * with texel the world size of a shadow-map texel at that depth and theta
 * the angle between the geometric normal and the light: a texel whose
 * centre is k texels away on a surface sloped by theta holds the surface
 * k*texel*tan(theta) nearer, and the box reaches (width+1)/2 texels each
 * way (sqrt(2) times that diagonally). */
#include "effects/shadowmap/shadowmap_internal.h"

#include <math.h>
#include <string.h>

/* ---- Objects ------------------------------------------------------------------- */

static bool make_targets(dg_shadow_map *m);

/* dg_context_restore: the depth target made again, empty until the next
 * dg_shadow_map_render. */
static dg_result shadow_map_restore(void *object, dgi_restore_stage stage) {
    dg_shadow_map *m = object;
    if (stage == DGI_RESTORE_FORGET) {
        m->fbo = m->depth_rb = m->tex = 0;
        return DG_OK;
    }
    if (stage != DGI_RESTORE_OBJECTS) return DG_OK;
    if (!make_targets(m))
        return dgi_fail(DG_ERR_UNSUPPORTED, "dg_context_restore: the shadow map's %dx%d framebuffer is incomplete on the new context",
                        m->size, m->size);
    return DG_OK;
}

static void release_gl(dg_shadow_map *m) {
    dg_context *ctx = m->ctx;
    if (m->fbo) ctx->fbo.delete_framebuffers(1, &m->fbo);
    if (m->depth_rb) ctx->fbo.delete_renderbuffers(1, &m->depth_rb);
    if (m->tex) glDeleteTextures(1, &m->tex);
    m->fbo = m->depth_rb = m->tex = 0;
}

/* Texture + framebuffer for the storage; false (GL objects released) when
 * the framebuffer is incomplete. */
static bool make_targets(dg_shadow_map *m) {
    dg_context *ctx = m->ctx;
    const dgi_fbo_api *f = &ctx->fbo;
    bool depth_tex = m->storage == DG_SHADOW_MAP_DEPTH_TEXTURE;
    glGenTextures(1, &m->tex);
    glBindTexture(GL_TEXTURE_2D, m->tex);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    if (depth_tex)
        glTexImage2D(GL_TEXTURE_2D, 0, dgi_es3(ctx) ? GL_DEPTH_COMPONENT24 : GL_DEPTH_COMPONENT, m->size, m->size, 0,
                     GL_DEPTH_COMPONENT, GL_UNSIGNED_INT, NULL);
    else
        glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, m->size, m->size, 0, GL_RGBA, GL_UNSIGNED_BYTE, NULL);
    glBindTexture(GL_TEXTURE_2D, 0);
    f->gen_framebuffers(1, &m->fbo);
    f->bind_framebuffer(GL_FRAMEBUFFER, m->fbo);
    if (depth_tex) {
        f->framebuffer_texture_2d(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, m->tex, 0);
    } else {
        f->framebuffer_texture_2d(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, m->tex, 0);
        f->gen_renderbuffers(1, &m->depth_rb);
        f->bind_renderbuffer(GL_RENDERBUFFER, m->depth_rb);
        f->renderbuffer_storage(GL_RENDERBUFFER, ctx->caps.fbo_depth24 ? GL_DEPTH_COMPONENT24_OES : GL_DEPTH_COMPONENT16,
                                m->size, m->size);
        f->bind_renderbuffer(GL_RENDERBUFFER, 0);
        f->framebuffer_renderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, m->depth_rb);
    }
    bool ok = f->check_framebuffer_status(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
    while (glGetError() != GL_NO_ERROR) ok = false;
    if (!ok) release_gl(m);
    return ok;
}

dg_result dg_shadow_map_create(dg_context *ctx, const dg_shadow_map_desc *desc, dg_shadow_map **out) {
    const char *fn = "dg_shadow_map_create";
    DGI_CHECK_ARG(out, fn, "out is NULL");
    *out = NULL;
    DGI_CHECK_CTX(ctx, fn);
    if (!dgi_is_shader(ctx))
        return dgi_fail(DG_ERR_UNSUPPORTED,
                        "%s: shadow maps need the shader backend (ES 2.0+); on ES 1.1 use dg_draw_planar_shadows", fn);
    dg_shadow_map_desc d;
    memset(&d, 0, sizeof d);
    if (desc) d = *desc;
    if (d.size == 0) d.size = 1024;
    if (d.pcf_width == 0) d.pcf_width = 3;
    DGI_CHECK_ARG((unsigned)d.storage <= DG_SHADOW_MAP_PACKED_RGBA8, fn, "unknown storage");
    DGI_CHECK_ARG(d.size >= 16 && d.size <= ctx->caps.max_texture_size && d.size <= ctx->caps.max_renderbuffer_size, fn,
                  "size must be 16..the context's maximum texture size");
    DGI_CHECK_ARG(d.pcf_width >= 1 && d.pcf_width <= 7, fn, "pcf_width must be 1..7 texels");
    DGI_CHECK_ARG(dgi_finite(d.darkness) && d.darkness >= 0 && d.darkness <= 1, fn, "darkness must be in 0..1");
    DGI_CHECK_ARG(dgi_finite(d.bias_scale) && d.bias_scale >= 0 && d.bias_scale <= 1000, fn,
                  "bias_scale must be in 0..1000");
    if (!ctx->caps.fbo) return dgi_fail(DG_ERR_UNSUPPORTED, "%s: the context has no framebuffer objects", fn);
    if (d.storage == DG_SHADOW_MAP_DEPTH_TEXTURE && !ctx->caps.depth_texture)
        return dgi_fail(DG_ERR_UNSUPPORTED,
                        "%s: depth textures need ES 3 or GL_OES_depth_texture (use DG_SHADOW_MAP_AUTO or PACKED_RGBA8)", fn);
    dg_shadow_map *m = dgi_calloc(1, sizeof *m);
    if (!m) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory", fn);
    m->ctx = ctx;
    m->size = d.size;
    m->width = d.hard_edges ? 0 : d.pcf_width;
    m->darkness = d.darkness > 0 ? d.darkness : 1.0f;
    m->bias_scale = d.bias_scale > 0 ? d.bias_scale : 1.0f;
    m->storage = d.storage == DG_SHADOW_MAP_AUTO
                     ? (ctx->caps.depth_texture ? DG_SHADOW_MAP_DEPTH_TEXTURE : DG_SHADOW_MAP_PACKED_RGBA8)
                     : d.storage;
    dgi_ensure_current(ctx);
    while (glGetError() != GL_NO_ERROR) {
    }
    dgi_fb_state saved;
    dgi_fb_save(ctx, &saved);
    bool ok = make_targets(m);
    if (!ok && d.storage == DG_SHADOW_MAP_AUTO && m->storage == DG_SHADOW_MAP_DEPTH_TEXTURE) {
        m->storage = DG_SHADOW_MAP_PACKED_RGBA8; /* a depth-only framebuffer some drivers refuse */
        ok = make_targets(m);
    }
    dgi_fb_restore(ctx, &saved);
    if (!ok) {
        dgi_free(m);
        return dgi_fail(DG_ERR_UNSUPPORTED, "%s: the shadow-map framebuffer (%dx%d) is incomplete on this context", fn,
                        d.size, d.size);
    }
    if (!dgi_shadow_map_depth_program(ctx, m->storage == DG_SHADOW_MAP_PACKED_RGBA8)) { /* compiled now: errors show here */
        dg_result r = dg_last_error_code();
        release_gl(m);
        dgi_free(m);
        return r;
    }
    dgi_context_attach(ctx, m); /* detached by its destroy (lifetimes: context_internal.h) */
    dgi_context_on_restore(ctx, m, shadow_map_restore);
    *out = m;
    return DG_OK;
}

void dg_shadow_map_destroy(dg_shadow_map *m) {
    if (!m) return;
    sm_slot *slot = dgi_context_slot_peek(m->ctx, DGI_SLOT_SHADOW_MAP);
    if (slot && slot->active == m) slot->active = NULL;
    dgi_ensure_current(m->ctx);
    release_gl(m);
    dgi_context_detach(m->ctx, m);
    dgi_free(m);
}

/* Light camera fitted to the view sphere. */
static dg_result light_camera(dg_shadow_map *m, const dg_light *l, dg_vec3 c, float r) {
    const char *fn = "dg_shadow_map_render";
    if ((unsigned)l->type > DG_LIGHT_POINT) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: unknown light type", fn);
    dg_vec3 axis;
    dg_vec3 eye;
    if (l->type == DG_LIGHT_DIRECTIONAL) {
        if (!dgi_finite3(l->direction) || !(dg_vec3_length(l->direction) > 0))
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: light direction is zero, NaN or Inf", fn);
        axis = dg_vec3_normalize(l->direction);
        eye = dg_vec3_sub(c, dg_vec3_scale(axis, 2.0f * r));
    } else {
        if (!dgi_finite3(l->position)) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: light position has NaN or Inf", fn);
        dg_vec3 to = dg_vec3_sub(c, l->position);
        float dist = dg_vec3_length(to);
        if (!(dist > r * 1.001f))
            return dgi_fail(DG_ERR_INVALID_ARGUMENT,
                            "%s: the point light lies inside the view sphere (distance %g, radius %g); a point light "
                            "needs what it shadows in front of it",
                            fn, (double)dist, (double)r);
        axis = dg_vec3_scale(to, 1.0f / dist);
        eye = l->position;
    }
    dg_vec3 up = fabsf(axis.y) < 0.99f ? dg_v3(0, 1, 0) : dg_v3(0, 0, 1);
    m->view = dg_mat4_look_at(eye, c, up);
    if (l->type == DG_LIGHT_DIRECTIONAL) {
        m->perspective = false;
        m->znear = r;
        m->zfar = 3.0f * r;
        m->proj = dg_mat4_ortho(-r, r, -r, r, m->znear, m->zfar);
        m->texel_const = 2.0f * r / (float)m->size;
        m->texel_per_depth = 0.0f;
        m->texel_world = m->texel_const;
    } else {
        float dist = dg_vec3_length(dg_vec3_sub(c, eye));
        float half = asinf(r / dist);
        m->perspective = true;
        m->znear = fmaxf(dist - r, dist * 1e-3f);
        m->zfar = dist + r;
        m->proj = dg_mat4_perspective(2.0f * half, 1.0f, m->znear, m->zfar);
        m->texel_const = 0.0f;
        m->texel_per_depth = 2.0f * tanf(half) / (float)m->size;
        m->texel_world = m->texel_per_depth * dist;
    }
    dg_mat4 bias = dg_mat4_identity();
    bias.m[0] = bias.m[5] = 0.5f;
    bias.m[12] = bias.m[13] = 0.5f;
    m->tex_proj = dg_mat4_mul(bias, m->proj);
    return DG_OK;
}

dg_result dg_shadow_map_render(dg_shadow_map *m, const dg_shadow_view *view, const dg_shadow_caster *casters,
                               int count) {
    const char *fn = "dg_shadow_map_render";
    DGI_CHECK_ARG(m, fn, "shadow map is NULL");
    DGI_CHECK_ALIVE(m->ctx, fn);
    DGI_CHECK_ARG(view, fn, "view is NULL");
    DGI_CHECK_ARG(casters && count >= 1 && count <= 1 << 20, fn, "needs casters and 1 <= count <= 2^20");
    DGI_CHECK_ARG(dgi_finite3(view->center) && dgi_finite(view->radius) && view->radius > 0, fn,
                  "view needs a finite center and radius > 0");
    dg_context *ctx = m->ctx;
    for (int i = 0; i < count; ++i) {
        if (!casters[i].mesh) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: casters[%d].mesh is NULL", fn, i);
        if (casters[i].mesh->ctx != ctx)
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: casters[%d].mesh belongs to another context", fn, i);
        if (!dg_mat4_is_finite(&casters[i].model))
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: casters[%d].model has NaN or Inf", fn, i);
    }
    const dg_light *light = view->light;
    if (!light) {
        if (!ctx->render.light_set)
            return dgi_fail(DG_ERR_STATE, "%s: view.light is NULL and the context has no light (dg_set_light)", fn);
        light = &ctx->render.light;
    }
    dg_shadow_map tmp = *m; /* compute into a copy: a failed call leaves the map as it was */
    dg_result r = light_camera(&tmp, light, view->center, view->radius);
    if (r != DG_OK) return r;
    *m = tmp;

    dgi_ensure_current(ctx);
    bool packed = m->storage == DG_SHADOW_MAP_PACKED_RGBA8;
    dgi_program *dp = dgi_shadow_map_depth_program(ctx, packed);
    if (!dp) return dg_last_error_code();
    dgi_fb_state saved;
    dgi_fb_save(ctx, &saved);
    GLfloat clear[4];
    glGetFloatv(GL_COLOR_CLEAR_VALUE, clear);
    dgi_bind_framebuffer(ctx, m->fbo, m->size, m->size);
    glDisable(GL_BLEND);
    glDisable(GL_CULL_FACE);
    glDisable(GL_STENCIL_TEST);
    glDisable(GL_POLYGON_OFFSET_FILL);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LEQUAL);
    glDepthMask(GL_TRUE);
    glColorMask(packed, packed, packed, packed);
    glClearColor(1, 1, 1, 1);
    glClear(GL_DEPTH_BUFFER_BIT | (packed ? GL_COLOR_BUFFER_BIT : 0));
    dgi_program_use(dp);
    dg_mat4 vp = dg_mat4_mul(m->proj, m->view);
    glEnableVertexAttribArray(DGI_ATTR_POSITION);
    for (int i = 0; i < count; ++i) {
        const dg_mesh *mesh = casters[i].mesh;
        dg_mat4 model = dgi_mat4_is_zero(&casters[i].model) ? dg_mat4_identity() : casters[i].model;
        dg_mat4 mvp = dg_mat4_mul(vp, model);
        dgi_set_mat4(dp, "u_mvp", &mvp);
        glBindBuffer(GL_ARRAY_BUFFER, mesh->vbo);
        glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, mesh->ibo);
        glVertexAttribPointer(DGI_ATTR_POSITION, 3, GL_FLOAT, GL_FALSE, DGI_VERTEX_STRIDE, DGI_OFFSET_POSITION);
        dgi_draw_elements(ctx, GL_TRIANGLES, mesh->index_count, mesh->index_type, 0);
    }
    glDisableVertexAttribArray(DGI_ATTR_POSITION);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);
    glUseProgram(0);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glClearColor(clear[0], clear[1], clear[2], clear[3]);
    dgi_fb_restore(ctx, &saved);
    m->rendered = true;
    return dgi_gl_check(ctx, fn);
}

dg_result dg_set_shadow_map(dg_context *ctx, dg_shadow_map *map) {
    DGI_CHECK_CTX(ctx, "dg_set_shadow_map");
    if (map && map->ctx != ctx)
        return DGI_FAIL(DG_ERR_INVALID_ARGUMENT, "the shadow map belongs to another context");
    if (map && !dgi_is_shader(ctx))
        return DGI_FAIL(DG_ERR_UNSUPPORTED, "shadow maps need the shader backend (ES 2.0+)");
    if (!map) {
        sm_slot *s = dgi_context_slot_peek(ctx, DGI_SLOT_SHADOW_MAP);
        if (s) s->active = NULL;
        return DG_OK;
    }
    sm_slot *s = dgi_shadow_map_slot(ctx);
    if (!s) return DGI_FAIL(DG_ERR_OUT_OF_MEMORY, "out of memory");
    s->active = map;
    return DG_OK;
}

dg_shadow_map *dg_get_shadow_map(const dg_context *ctx) { return ctx ? dgi_shadow_map_active(ctx) : NULL; }

dg_result dg_shadow_map_get_info(const dg_shadow_map *m, dg_shadow_map_info *out) {
    DGI_CHECK_ARG(m, "dg_shadow_map_get_info", "shadow map is NULL");
    DGI_CHECK_ARG(out, "dg_shadow_map_get_info", "out is NULL");
    memset(out, 0, sizeof *out);
    out->size = m->size;
    out->pcf_width = m->width;
    out->storage = m->storage;
    out->rendered = m->rendered;
    out->perspective = m->perspective;
    out->light_view = m->view;
    out->light_proj = m->proj;
    out->texel_world = m->texel_world;
    return DG_OK;
}
