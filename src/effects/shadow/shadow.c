/* Projected planar shadows: the shadow matrix and the stencil-bounded
 * shadow pass, on both backends. The two backends run the same passes; only
 * how a mesh is sent with a matrix and a flat colour differs (a tiny GLSL
 * program on ES 2/3, matrices + glColor on ES 1.1). */
#include "effects/shadow/shadow_internal.h"
#include "core/backend_ops.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

dg_vec4 dg_plane_from_point_normal(dg_vec3 point, dg_vec3 normal) {
    dg_vec3 n = dg_vec3_normalize(normal);
    return dg_v4(n.x, n.y, n.z, -dg_vec3_dot(n, point));
}

/* Plane scaled to a unit normal; false if the normal is (near) zero. */
static bool plane_normalize(dg_vec4 p, dg_vec4 *out) {
    double len = sqrt((double)p.x * p.x + (double)p.y * p.y + (double)p.z * p.z);
    if (!(len > 1e-20) || !dgi_finite((float)(1.0 / len))) return false;
    *out = dg_v4((float)(p.x / len), (float)(p.y / len), (float)(p.z / len), (float)(p.w / len));
    return true;
}

/* Homogeneous light: (position, 1) or (towards the light, 0). */
static dg_result light_homogeneous(const dg_light *l, const char *fn, double out[4]) {
    if ((unsigned)l->type > DG_LIGHT_POINT) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: unknown light type", fn);
    if (l->type == DG_LIGHT_POINT) {
        if (!dgi_finite3(l->position)) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: light position has NaN or Inf", fn);
        out[0] = l->position.x, out[1] = l->position.y, out[2] = l->position.z, out[3] = 1.0;
        return DG_OK;
    }
    if (!dgi_finite3(l->direction)) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: light direction has NaN or Inf", fn);
    double len = sqrt((double)l->direction.x * l->direction.x + (double)l->direction.y * l->direction.y +
                      (double)l->direction.z * l->direction.z);
    if (!(len > 1e-20)) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: directional light has a zero direction", fn);
    out[0] = -l->direction.x / len, out[1] = -l->direction.y / len, out[2] = -l->direction.z / len, out[3] = 0.0;
    return DG_OK;
}

/* Signed P.L of the normalised plane and homogeneous light, with the
 * degenerate cases (light on the plane / parallel to it) rejected. */
static dg_result plane_light_dot(dg_vec4 pn, const double L[4], const char *fn, const char *what, double *dot) {
    double d = pn.x * L[0] + pn.y * L[1] + pn.z * L[2] + pn.w * L[3];
    /* Relative tolerance: a point light within 1e-6 of the plane (scaled by
     * the scene's magnitude) or a direction within ~1e-6 rad of parallel. */
    double scale = L[3] != 0.0 ? 1.0 + fabs(L[0]) + fabs(L[1]) + fabs(L[2]) + fabs(pn.w) : 1.0;
    if (fabs(d) <= 1e-6 * scale) {
        if (L[3] != 0.0) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: the point light lies on %s", fn, what);
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: the directional light is parallel to %s", fn, what);
    }
    *dot = d;
    return DG_OK;
}

static void shadow_matrix_from(dg_vec4 pn, const double L[4], double dot, dg_mat4 *out) {
    const double P[4] = {pn.x, pn.y, pn.z, pn.w};
    /* w > 0 between the light and the plane; for a directional light w is
     * the constant |P.L|, scaled to 1 (an affine matrix, which fixed-function
     * fog needs). */
    double s = dot < 0 ? -1.0 : 1.0;
    if (L[3] == 0.0) s /= fabs(dot);
    for (int col = 0; col < 4; ++col)
        for (int row = 0; row < 4; ++row)
            out->m[col * 4 + row] = (float)(s * ((row == col ? dot : 0.0) - L[row] * P[col]));
}

dg_result dg_shadow_matrix_make(dg_vec4 plane, const dg_light *light, dg_mat4 *out) {
    DGI_CHECK_ARG(out, "dg_shadow_matrix", "out is NULL");
    memset(out, 0, sizeof *out);
    DGI_CHECK_ARG(light, "dg_shadow_matrix", "light is NULL");
    DGI_CHECK_ARG(dgi_finite4(plane), "dg_shadow_matrix", "plane has NaN or Inf");
    dg_vec4 pn;
    if (!plane_normalize(plane, &pn))
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_shadow_matrix: degenerate plane (zero normal)");
    double L[4], dot;
    dg_result r = light_homogeneous(light, "dg_shadow_matrix", L);
    if (r != DG_OK) return r;
    r = plane_light_dot(pn, L, "dg_shadow_matrix", "the plane", &dot);
    if (r != DG_OK) return r;
    shadow_matrix_from(pn, L, dot, out);
    return DG_OK;
}

dg_mat4 dg_shadow_matrix(dg_vec4 plane, const dg_light *light) {
    dg_mat4 m;
    if (dg_shadow_matrix_make(plane, light, &m) != DG_OK) memset(&m, 0, sizeof m);
    return m;
}

/* ---- The shadow pass ---------------------------------------------------- */

/* world: the object-to-world transform (shadow matrix included). */
static void flat_draw_mesh(flat_pass *fp, const dg_mesh *mesh, dg_mat4 world) {
    glBindBuffer(GL_ARRAY_BUFFER, mesh->vbo);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, mesh->ibo);
    fp->ops->draw_mesh(fp, mesh, world);
}

static void flat_draw_rect(flat_pass *fp, dg_vec3 o, dg_vec3 u, dg_vec3 v) {
    dg_vec3 c[4] = {o, dg_vec3_add(o, u), dg_vec3_add(o, v), dg_vec3_add(dg_vec3_add(o, u), v)};
    float xyz[12];
    for (int i = 0; i < 4; ++i) xyz[3 * i] = c[i].x, xyz[3 * i + 1] = c[i].y, xyz[3 * i + 2] = c[i].z;
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);
    fp->ops->draw_rect(fp, xyz);
}

typedef struct receiver_plan {
    dg_mat4 shadow;      /* world -> flattened world                        */
    dg_mat4 model;       /* receiver mesh model                             */
    bool skip;           /* nothing to draw: light behind, or no caster hits */
    int rect[4];         /* window-space scissor x0, y0, x1, y1 (exclusive)  */
} receiver_plan;

/* ---- Culling and scissoring ------------------------------------------------
 * Work is cut to where a shadow can be: a caster's bounding box is
 * flattened through the shadow matrix; with every corner at w <= 0 it lies
 * beyond the light (no shadow, w is affine so the whole box does); with
 * every corner at w > 0 its shadow lies in the hull of the flattened
 * corners, so it can be tested against the receiver's bounds and gives a
 * screen rectangle for the scissor. Mixed signs mean an unbounded shadow. */

typedef struct bounds3 {
    dg_vec3 lo, hi;
    bool empty;
} bounds3;

static void bounds_add(bounds3 *b, dg_vec3 p) {
    if (b->empty) {
        b->lo = b->hi = p;
        b->empty = false;
        return;
    }
    b->lo = dg_v3(fminf(b->lo.x, p.x), fminf(b->lo.y, p.y), fminf(b->lo.z, p.z));
    b->hi = dg_v3(fmaxf(b->hi.x, p.x), fmaxf(b->hi.y, p.y), fmaxf(b->hi.z, p.z));
}

static void box_corners(dg_vec3 lo, dg_vec3 hi, dg_mat4 model, dg_vec3 out[8]) {
    for (int i = 0; i < 8; ++i)
        out[i] = dg_mat4_transform_point(model, dg_v3(i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z));
}

/* Window-space rectangle of world points; false if one is behind the eye. */
static bool screen_rect(const dg_mat4 *view_proj, const int vp[4], const dg_vec3 *pts, int n, float r[4]) {
    r[0] = r[1] = 1e30f;
    r[2] = r[3] = -1e30f;
    for (int i = 0; i < n; ++i) {
        dg_vec4 c = dg_mat4_mul_vec4(*view_proj, dg_v4(pts[i].x, pts[i].y, pts[i].z, 1));
        if (!(c.w > 1e-6f)) return false;
        float x = (float)vp[0] + (c.x / c.w * 0.5f + 0.5f) * (float)vp[2];
        float y = (float)vp[1] + (c.y / c.w * 0.5f + 0.5f) * (float)vp[3];
        r[0] = fminf(r[0], x), r[1] = fminf(r[1], y), r[2] = fmaxf(r[2], x), r[3] = fmaxf(r[3], y);
    }
    return true;
}

static void rect_intersect(float a[4], const float b[4]) {
    a[0] = fmaxf(a[0], b[0]), a[1] = fmaxf(a[1], b[1]), a[2] = fminf(a[2], b[2]), a[3] = fminf(a[3], b[3]);
}

/* Decide which receivers get work and their scissor rectangles (82 lines:
 * per receiver its bounds, the union of its casters' flattened boxes, then
 * its scissor, which share the receiver's bounds and screen rectangle). */
static void cull_receivers(dg_context *ctx, const dg_planar_shadow_desc *d, receiver_plan *plans) {
    const dg_mat4 view_proj = dg_mat4_mul(ctx->render.proj, ctx->render.view);
    const int *vp = ctx->viewport;
    const float full[4] = {(float)vp[0], (float)vp[1], (float)(vp[0] + vp[2]), (float)(vp[1] + vp[3])};
    for (int i = 0; i < d->receiver_count; ++i) {
        receiver_plan *pl = &plans[i];
        const dg_shadow_receiver *rc = &d->receivers[i];
        if (pl->skip) continue;
        /* the receiver's own bounds */
        dg_vec3 rpts[8];
        int rn = 0;
        if (rc->mesh) {
            box_corners(rc->mesh->bounds_min, rc->mesh->bounds_max, pl->model, rpts);
            rn = 8;
        } else if (dg_vec3_length(rc->edge_u) > 0 || dg_vec3_length(rc->edge_v) > 0) {
            rpts[0] = rc->origin;
            rpts[1] = dg_vec3_add(rc->origin, rc->edge_u);
            rpts[2] = dg_vec3_add(rc->origin, rc->edge_v);
            rpts[3] = dg_vec3_add(rpts[1], rc->edge_v);
            rn = 4;
        }
        bounds3 rb = {{0, 0, 0}, {0, 0, 0}, true};
        for (int k = 0; k < rn; ++k) bounds_add(&rb, rpts[k]);
        float rect[4];
        memcpy(rect, full, sizeof rect);
        float rr[4];
        if (rn && screen_rect(&view_proj, vp, rpts, rn, rr)) rect_intersect(rect, rr);
        /* the union of the casters' shadows */
        bool any = false, unbounded = false;
        float shadow_rect[4] = {1e30f, 1e30f, -1e30f, -1e30f};
        for (int c = 0; c < d->caster_count && !unbounded; ++c) {
            const dg_shadow_caster *cs = &d->casters[c];
            dg_mat4 model = dgi_mat4_is_zero(&cs->model) ? dg_mat4_identity() : cs->model;
            dg_vec3 corners[8], flat[8];
            box_corners(cs->mesh->bounds_min, cs->mesh->bounds_max, model, corners);
            int pos = 0;
            for (int k = 0; k < 8; ++k) {
                dg_vec4 h = dg_mat4_mul_vec4(pl->shadow, dg_v4(corners[k].x, corners[k].y, corners[k].z, 1));
                if (h.w > 0) {
                    flat[pos < 8 ? pos : 7] = dg_v3(h.x / h.w, h.y / h.w, h.z / h.w);
                    ++pos;
                }
            }
            if (pos == 0) continue; /* beyond the light */
            if (pos < 8) {
                unbounded = any = true;
                break;
            }
            bounds3 sb = {{0, 0, 0}, {0, 0, 0}, true};
            for (int k = 0; k < 8; ++k) bounds_add(&sb, flat[k]);
            if (!rb.empty) { /* disjoint from the receiver (1e-3 relative slack)? */
                float slack = 1e-3f * (1.0f + dg_vec3_length(dg_vec3_sub(rb.hi, rb.lo)));
                if (sb.lo.x > rb.hi.x + slack || sb.hi.x < rb.lo.x - slack || sb.lo.y > rb.hi.y + slack ||
                    sb.hi.y < rb.lo.y - slack || sb.lo.z > rb.hi.z + slack || sb.hi.z < rb.lo.z - slack)
                    continue;
            }
            any = true;
            float cr[4];
            if (!screen_rect(&view_proj, vp, flat, 8, cr)) {
                unbounded = true;
                break;
            }
            shadow_rect[0] = fminf(shadow_rect[0], cr[0]), shadow_rect[1] = fminf(shadow_rect[1], cr[1]);
            shadow_rect[2] = fmaxf(shadow_rect[2], cr[2]), shadow_rect[3] = fmaxf(shadow_rect[3], cr[3]);
        }
        if (!any) {
            pl->skip = true;
            continue;
        }
        if (!unbounded) rect_intersect(rect, shadow_rect);
        /* whole pixels, one pixel of margin for rasterisation at the edges */
        pl->rect[0] = (int)floorf(fmaxf(rect[0], full[0]) - 1.0f);
        pl->rect[1] = (int)floorf(fmaxf(rect[1], full[1]) - 1.0f);
        pl->rect[2] = (int)ceilf(fminf(rect[2], full[2]) + 1.0f);
        pl->rect[3] = (int)ceilf(fminf(rect[3], full[3]) + 1.0f);
        if (pl->rect[0] < vp[0]) pl->rect[0] = vp[0];
        if (pl->rect[1] < vp[1]) pl->rect[1] = vp[1];
        if (pl->rect[2] > vp[0] + vp[2]) pl->rect[2] = vp[0] + vp[2];
        if (pl->rect[3] > vp[1] + vp[3]) pl->rect[3] = vp[1] + vp[3];
        if (pl->rect[2] <= pl->rect[0] || pl->rect[3] <= pl->rect[1]) pl->skip = true;
    }
}

static dg_result validate(dg_context *ctx, const dg_planar_shadow_desc *d, const dg_light **light_out) {
    const char *fn = "dg_draw_planar_shadows";
    DGI_CHECK_ARG(d, fn, "desc is NULL");
    DGI_CHECK_ARG(d->casters && d->caster_count >= 1, fn, "needs casters and caster_count >= 1");
    DGI_CHECK_ARG(d->receivers && d->receiver_count >= 1, fn, "needs receivers and receiver_count >= 1");
    DGI_CHECK_ARG(d->caster_count <= 1 << 20 && d->receiver_count <= 1 << 16, fn, "caster or receiver count is huge");
    DGI_CHECK_ARG(dgi_finite3(d->color), fn, "color has NaN or Inf");
    DGI_CHECK_ARG(dgi_finite(d->opacity) && d->opacity >= 0.0f && d->opacity <= 1.0f, fn, "opacity must be in 0..1");
    DGI_CHECK_ARG(dgi_finite(d->offset_factor) && dgi_finite(d->offset_units), fn, "polygon offset has NaN or Inf");
    for (int i = 0; i < d->caster_count; ++i) {
        const dg_shadow_caster *c = &d->casters[i];
        if (!c->mesh) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: casters[%d].mesh is NULL", fn, i);
        if (c->mesh->ctx != ctx)
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: casters[%d].mesh belongs to another context", fn, i);
        if (!dg_mat4_is_finite(&c->model))
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: casters[%d].model has NaN or Inf", fn, i);
    }
    const dg_light *light = d->light;
    if (!light) {
        if (!ctx->render.light_set)
            return dgi_fail(DG_ERR_STATE, "%s: desc.light is NULL and the context has no light (dg_set_light)", fn);
        light = &ctx->render.light;
    }
    *light_out = light;
    return DG_OK;
}

static dg_result plan_receiver(dg_context *ctx, const dg_shadow_receiver *rc, int i, const double L[4],
                               receiver_plan *plan) {
    const char *fn = "dg_draw_planar_shadows";
    char what[64];
    snprintf(what, sizeof what, "receivers[%d].plane", i);
    if (!dgi_finite4(rc->plane)) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: %s has NaN or Inf", fn, what);
    dg_vec4 pn;
    if (!plane_normalize(rc->plane, &pn))
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: %s is degenerate (zero normal)", fn, what);
    double dot;
    dg_result r = plane_light_dot(pn, L, fn, what, &dot);
    if (r != DG_OK) return r;
    plan->skip = dot < 0; /* the light is behind the receiving side */
    shadow_matrix_from(pn, L, dot, &plan->shadow);
    plan->model = dgi_mat4_is_zero(&rc->model) ? dg_mat4_identity() : rc->model;
    bool has_rect = dg_vec3_length(rc->edge_u) > 0 || dg_vec3_length(rc->edge_v) > 0;
    if (rc->mesh) {
        if (has_rect)
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: receivers[%d] sets both a mesh and a rectangle", fn, i);
        if (rc->mesh->ctx != ctx)
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: receivers[%d].mesh belongs to another context", fn, i);
        if (!dg_mat4_is_finite(&plan->model))
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: receivers[%d].model has NaN or Inf", fn, i);
    } else if (has_rect || dg_vec3_length(rc->origin) > 0) {
        if (!dgi_finite3(rc->origin) || !dgi_finite3(rc->edge_u) || !dgi_finite3(rc->edge_v))
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: receivers[%d] rectangle has NaN or Inf", fn, i);
        float area = dg_vec3_length(dg_vec3_cross(rc->edge_u, rc->edge_v));
        float size = dg_vec3_length(rc->edge_u) + dg_vec3_length(rc->edge_v);
        if (!(area > 1e-12f * size * size) || !(size > 0))
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: receivers[%d] rectangle is degenerate (zero or parallel edges)",
                            fn, i);
        /* The corners must lie on the plane (relative tolerance 1e-3). */
        dg_vec3 corners[3] = {rc->origin, dg_vec3_add(rc->origin, rc->edge_u), dg_vec3_add(rc->origin, rc->edge_v)};
        float tol = 1e-3f * (size + fabsf(pn.w) + 1.0f);
        for (int k = 0; k < 3; ++k) {
            float dist = pn.x * corners[k].x + pn.y * corners[k].y + pn.z * corners[k].z + pn.w;
            if (fabsf(dist) > tol)
                return dgi_fail(DG_ERR_INVALID_ARGUMENT,
                                "%s: receivers[%d] rectangle does not lie on its plane (corner %d is %g away)", fn, i, k,
                                (double)dist);
        }
    }
    return DG_OK;
}

static bool receiver_bounded(const dg_shadow_receiver *rc) {
    return rc->mesh || dg_vec3_length(rc->edge_u) > 0 || dg_vec3_length(rc->edge_v) > 0;
}

/* Clip each receiver's scissor to the caller's scissor (dropping receivers
 * left with nothing) and gather the union of the rest into clear_rect. */
static void scissor_plans(receiver_plan *plans, int count, bool user_scissor, const GLint user_box[4],
                          int clear_rect[4]) {
    clear_rect[0] = clear_rect[1] = 1 << 30;
    clear_rect[2] = clear_rect[3] = -(1 << 30);
    for (int i = 0; i < count; ++i) {
        if (plans[i].skip) continue;
        if (user_scissor) {
            if (plans[i].rect[0] < user_box[0]) plans[i].rect[0] = user_box[0];
            if (plans[i].rect[1] < user_box[1]) plans[i].rect[1] = user_box[1];
            if (plans[i].rect[2] > user_box[0] + user_box[2]) plans[i].rect[2] = user_box[0] + user_box[2];
            if (plans[i].rect[3] > user_box[1] + user_box[3]) plans[i].rect[3] = user_box[1] + user_box[3];
            if (plans[i].rect[2] <= plans[i].rect[0] || plans[i].rect[3] <= plans[i].rect[1]) {
                plans[i].skip = true;
                continue;
            }
        }
        for (int k = 0; k < 2; ++k) {
            if (plans[i].rect[k] < clear_rect[k]) clear_rect[k] = plans[i].rect[k];
            if (plans[i].rect[k + 2] > clear_rect[k + 2]) clear_rect[k + 2] = plans[i].rect[k + 2];
        }
    }
}

static void scissor_to(const int rect[4]) {
    glScissor(rect[0], rect[1], rect[2] - rect[0], rect[3] - rect[1]);
}

/* One receiver: mark where shadows may fall in the stencil, then draw every
 * caster flattened onto it. */
static void draw_receiver(flat_pass *fp, const dg_planar_shadow_desc *desc, int i, const receiver_plan *plan,
                          GLuint value, const dg_fog *fog, bool directional, float opacity) {
    const dg_shadow_receiver *rc = &desc->receivers[i];
    scissor_to(plan->rect);
    if (receiver_bounded(rc)) {
        /* Mark the receiver's visible pixels with `value`. */
        glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
        glDisable(GL_BLEND);
        glStencilFunc(GL_ALWAYS, (GLint)value, 0xFF);
        glStencilOp(GL_KEEP, GL_KEEP, GL_REPLACE);
        if (rc->mesh) flat_draw_mesh(fp, rc->mesh, plan->model);
        else flat_draw_rect(fp, rc->origin, rc->edge_u, rc->edge_v);
        /* Darken marked pixels once: the first shadow fragment clears the mark. */
        glStencilFunc(GL_EQUAL, (GLint)value, 0xFF);
        glStencilOp(GL_KEEP, GL_KEEP, GL_ZERO);
    } else {
        /* Whole plane: the first shadow fragment sets the mark, later ones skip. */
        glStencilFunc(GL_NOTEQUAL, (GLint)value, 0xFF);
        glStencilOp(GL_KEEP, GL_KEEP, GL_REPLACE);
    }
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_FALSE); /* keep destination alpha */
    glEnable(GL_BLEND);
    fp->ops->color(fp, desc->color.x, desc->color.y, desc->color.z, opacity);
    fp->ops->receiver_begin(fp, fog, directional);
    for (int c = 0; c < desc->caster_count; ++c) {
        const dg_shadow_caster *cs = &desc->casters[c];
        dg_mat4 model = dgi_mat4_is_zero(&cs->model) ? dg_mat4_identity() : cs->model;
        /* Flattened from the light, a closed mesh's light-facing and
         * light-averted triangles each cover the whole shadow, with
         * opposite windings: keeping one winding (whichever it is from
         * this side of the plane) halves the triangles to set up. */
        if (cs->closed) {
            glEnable(GL_CULL_FACE);
            glCullFace(GL_BACK);
            glFrontFace(GL_CCW);
        } else {
            glDisable(GL_CULL_FACE);
        }
        flat_draw_mesh(fp, cs->mesh, dg_mat4_mul(plan->shadow, model));
    }
    glDisable(GL_CULL_FACE);
    fp->ops->receiver_end(fp);
}

/* The GL state the draws expect, back after the pass. */
static void restore_state(flat_pass *fp, bool user_scissor, const GLint user_box[4]) {
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glScissor(user_box[0], user_box[1], user_box[2], user_box[3]);
    if (!user_scissor) glDisable(GL_SCISSOR_TEST);
    glDisable(GL_STENCIL_TEST);
    glStencilFunc(GL_ALWAYS, 0, 0xFF);
    glStencilOp(GL_KEEP, GL_KEEP, GL_KEEP);
    glDisable(GL_POLYGON_OFFSET_FILL);
    glPolygonOffset(0, 0);
    glDisable(GL_BLEND);
    glDepthMask(GL_TRUE);
    glDepthFunc(GL_LEQUAL);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);
    fp->ops->end(fp);
}

/* Validate and plan every receiver (culled and scissored); NULL on error. */
static receiver_plan *plan_receivers(dg_context *ctx, const dg_planar_shadow_desc *desc, double L[4], dg_result *res) {
    const dg_light *light = NULL;
    dg_result r = validate(ctx, desc, &light);
    if (r == DG_OK) r = light_homogeneous(light, "dg_draw_planar_shadows", L);
    *res = r;
    if (r != DG_OK) return NULL;
    receiver_plan *plans = dgi_calloc((size_t)desc->receiver_count, sizeof *plans);
    if (!plans) {
        *res = dgi_fail_in("dg_draw_planar_shadows", DG_ERR_OUT_OF_MEMORY, "out of memory");
        return NULL;
    }
    for (int i = 0; i < desc->receiver_count && r == DG_OK; ++i)
        r = plan_receiver(ctx, &desc->receivers[i], i, L, &plans[i]);
    *res = r;
    if (r != DG_OK) {
        dgi_free(plans);
        return NULL;
    }
    cull_receivers(ctx, desc, plans);
    return plans;
}

dg_result dg_draw_planar_shadows(dg_context *ctx, const dg_planar_shadow_desc *desc) {
    DGI_CHECK_CTX(ctx, "dg_draw_planar_shadows");
    double L[4];
    dg_result r;
    receiver_plan *plans = plan_receivers(ctx, desc, L, &r);
    if (!plans) return r;
    dgi_ensure_current(ctx);
    while (glGetError() != GL_NO_ERROR) {
    }
    GLint stencil_bits = 0;
    glGetIntegerv(GL_STENCIL_BITS, &stencil_bits);
    if (stencil_bits < 1) {
        dgi_free(plans);
        return dgi_fail(DG_ERR_UNSUPPORTED,
                        "dg_draw_planar_shadows: the bound framebuffer has no stencil buffer (create the render "
                        "target with stencil = true)");
    }
    flat_pass fp;
    memset(&fp, 0, sizeof fp);
    fp.ctx = ctx;
    fp.ops = dgi_is_fixed(ctx) ? DGI_FIXED_OPS(dgi_planar_shadow_fixed_ops) : &dgi_planar_shadow_shader_ops;
    fp.view = ctx->render.view;
    fp.proj = ctx->render.proj;
    const dg_fog *fog = ctx->render.fog_enabled && !desc->no_fog ? &ctx->render.fog : NULL;
    r = fp.ops->begin(&fp, fog);
    if (r != DG_OK) {
        dgi_free(plans);
        return r;
    }

    const float opacity = desc->opacity > 0 ? desc->opacity : 0.5f;
    const float factor = desc->offset_factor != 0 ? desc->offset_factor : -1.0f;
    const float units = desc->offset_units != 0 ? desc->offset_units : -2.0f;
    const GLuint max_value = stencil_bits >= 8 ? 255u : (1u << stencil_bits) - 1u;

    /* Scissor to where shadows can fall (within the caller's scissor, if any). */
    GLboolean user_scissor = glIsEnabled(GL_SCISSOR_TEST);
    GLint user_box[4] = {0, 0, 0, 0};
    glGetIntegerv(GL_SCISSOR_BOX, user_box);
    int clear_rect[4];
    scissor_plans(plans, desc->receiver_count, user_scissor, user_box, clear_rect);
    glEnable(GL_SCISSOR_TEST);
    if (clear_rect[2] > clear_rect[0]) scissor_to(clear_rect);
    glStencilMask(0xFF);
    glClearStencil(0);
    glClear(GL_STENCIL_BUFFER_BIT);
    glEnable(GL_STENCIL_TEST);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LEQUAL);
    glDepthMask(GL_FALSE);
    glDisable(GL_CULL_FACE);
    glEnable(GL_POLYGON_OFFSET_FILL);
    glPolygonOffset(factor, units);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);

    GLuint value = 0;
    for (int i = 0; i < desc->receiver_count; ++i) {
        if (plans[i].skip) continue;
        if (++value > max_value) { /* out of distinct marks: start over */
            if (clear_rect[2] > clear_rect[0]) scissor_to(clear_rect);
            glClear(GL_STENCIL_BUFFER_BIT);
            value = 1;
        }
        draw_receiver(&fp, desc, i, &plans[i], value, fog, L[3] == 0.0, opacity);
    }
    restore_state(&fp, user_scissor, user_box);
    dgi_free(plans);
    return dgi_gl_check(ctx, "dg_draw_planar_shadows");
}
