/* The smoke's shadow on the scene: a deep opacity map (Yuksel & Keyser
 * 2008, "Deep Opacity Maps") of the volume from a directional light, four
 * layers in one RGBA texture, looked up by the lit shader's `volume_shadow`
 * feature (volume_shadow_shader.c).
 *
 * The map lies in the light's frame: u, v across the light, w towards it.
 * It covers the box's projection on (u, v); its depth runs from where the
 * light enters the box's extent along w (depth 0) to where it leaves
 * (depth D). Texel (a, b) holds in channel k the transmittance
 * exp(-integral of sigma) along its light ray from depth 0 to depth
 * (k + 1) D / 4, marched on the CPU (midpoint rule, the exact transfer
 * function on the trilinear field, zero outside the box). A surface point
 * at depth d takes the transmittance interpolated linearly between the
 * layers (1 at depth 0; the last layer beyond D), multiplying the direct
 * light as a depth shadow map's test does. */
#include "volume/volume_shadow_internal.h"

#include <math.h>
#include <string.h>

static void slot_destroy(dg_context *ctx, void *data) { (void)ctx, (void)data; }

dgi_volume_shadow_slot *dgi_volume_shadow_slot_get(dg_context *ctx) {
    return dgi_context_slot(ctx, DGI_SLOT_VOLUME_SHADOW, sizeof(dgi_volume_shadow_slot), slot_destroy);
}

dg_volume_shadow *dgi_volume_shadow_active(const dg_context *ctx) {
    const dgi_volume_shadow_slot *s = dgi_context_slot_peek(ctx, DGI_SLOT_VOLUME_SHADOW);
    return s ? s->active : NULL;
}

dg_result dg_volume_shadow_create(dg_context *ctx, const dg_volume_shadow_desc *desc, dg_volume_shadow **out) {
    static const char *fn = "dg_volume_shadow_create";
    DGI_CHECK_ARG(out != NULL, fn, "out is NULL");
    *out = NULL;
    DGI_CHECK_ARG(ctx != NULL, fn, "context is NULL");
    DGI_CHECK_ALIVE(ctx, fn);
    if (!dgi_is_shader(ctx))
        return dgi_fail(DG_ERR_UNSUPPORTED, "%s: the smoke's shadow on the scene needs the shader backend (ES 2.0+); "
                        "ES 1.1 has no per-pixel lookup of it", fn);
    dg_volume_shadow_desc d;
    memset(&d, 0, sizeof d);
    if (desc) d = *desc;
    if (d.size == 0) d.size = 64;
    if (d.steps == 0) d.steps = 64;
    if (d.size < 4 || d.size > 1024)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: size %d out of range 4..1024", fn, d.size);
    if (d.steps < 4 || d.steps > 1024 || d.steps % 4 != 0)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: steps %d must be a multiple of 4 in 4..1024", fn, d.steps);
    if (!dgi_finite(d.edge_fade) || d.edge_fade < 0.0f || d.edge_fade > 0.5f)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: edge_fade %g out of range [0,0.5]", fn, (double)d.edge_fade);
    if (d.size > ctx->caps.max_texture_size)
        return dgi_fail(DG_ERR_UNSUPPORTED, "%s: size %d exceeds the texture limit %d", fn, d.size,
                        ctx->caps.max_texture_size);
    dg_volume_shadow *s = dgi_calloc(1, sizeof *s);
    uint8_t *texels = dgi_malloc(dgi_mul_size((size_t)d.size * (size_t)d.size, 4));
    if (!s || !texels) {
        dgi_free(s);
        dgi_free(texels);
        return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory", fn);
    }
    s->ctx = ctx;
    s->desc = d;
    s->texels = texels;
    dgi_ensure_current(ctx);
    glGenTextures(1, &s->tex);
    glBindTexture(GL_TEXTURE_2D, s->tex);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, d.size, d.size, 0, GL_RGBA, GL_UNSIGNED_BYTE, NULL);
    glBindTexture(GL_TEXTURE_2D, 0);
    dg_result r = dgi_gl_check_always(ctx, fn);
    if (r != DG_OK) {
        dg_volume_shadow_destroy(s);
        return r;
    }
    *out = s;
    return DG_OK;
}

void dg_volume_shadow_destroy(dg_volume_shadow *s) {
    if (!s) return;
    dgi_volume_shadow_slot *slot = dgi_context_slot_peek(s->ctx, DGI_SLOT_VOLUME_SHADOW);
    if (slot && slot->active == s) slot->active = NULL;
    if (s->tex && !s->ctx->lost) {
        dgi_ensure_current(s->ctx);
        glDeleteTextures(1, &s->tex);
    }
    dgi_free(s->texels);
    dgi_free(s);
}

/* The light's frame: w towards the light, u and v across it. */
static void light_frame(dg_vec3 light_dir, dg_vec3 *u, dg_vec3 *v, dg_vec3 *w) {
    *w = dg_vec3_normalize(dg_vec3_scale(light_dir, -1.0f));
    dg_vec3 a = fabsf(w->y) < 0.9f ? dg_v3(0, 1, 0) : dg_v3(1, 0, 0);
    *u = dg_vec3_normalize(dg_vec3_cross(a, *w));
    *v = dg_vec3_cross(*w, *u);
}

/* Transmittance layers of one texel's light ray: entry point e (voxel
 * space), step h (voxel space per step), step length in object units. */
static void march_texel(const dg_volume *vol, const dg_transfer_function *tf, float fade, int steps,
                        const double e[3], const double h[3], double len, uint8_t out[4]) {
    const int *n = vol->n;
    double tau = 0.0;
    for (int k = 0; k < steps; ++k) {
        double q[3] = {e[0] + (k + 0.5) * h[0], e[1] + (k + 0.5) * h[1], e[2] + (k + 0.5) * h[2]};
        if (q[0] >= 0.0 && q[1] >= 0.0 && q[2] >= 0.0 && q[0] <= n[0] && q[1] <= n[1] && q[2] <= n[2]) {
            float dens = dgi_volume_trilinear(vol->density, n, q[0] - 0.5, q[1] - 0.5, q[2] - 0.5);
            const double tq[3] = {q[0] / n[0], q[1] / n[1], q[2] / n[2]};
            tau += dg_transfer_function_eval(tf, dens, 0.0f).extinction * dgi_edge_fade(fade, tq) * len;
        }
        if ((k + 1) % (steps / 4) == 0) {
            double t = exp(-tau);
            out[(k + 1) / (steps / 4) - 1] = (uint8_t)(t * 255.0 + 0.5);
        }
    }
}

dg_result dg_volume_shadow_update(dg_volume_shadow *s, const dg_volume *vol, const dg_transfer_function *tf,
                                  const dg_mat4 *model, dg_vec3 light_dir) {
    static const char *fn = "dg_volume_shadow_update";
    DGI_CHECK_ARG(s != NULL, fn, "volume shadow is NULL");
    DGI_CHECK_ALIVE(s->ctx, fn);
    DGI_CHECK_ARG(tf != NULL, fn, "transfer function is NULL");
    dg_result r = dgi_volume_check(vol, fn);
    if (r != DG_OK) return r;
    if (!dgi_finite3(light_dir) || !(dg_vec3_length(light_dir) > 0.0f))
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: light direction is zero or not finite", fn);
    const size_t count = (size_t)vol->n[0] * vol->n[1] * vol->n[2];
    if (!dgi_field_finite(vol->density, count))
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: the density field holds NaN or Inf", fn);
    dg_mat4 m = model && !dgi_mat4_is_zero(model) ? *model : dg_mat4_identity();
    dg_mat4 vox_to_world = dg_mat4_mul(m, dgi_volume_voxel_to_object(vol)), world_to_vox;
    if (!dg_mat4_inverse(vox_to_world, &world_to_vox))
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: the model matrix is singular", fn);
    dg_vec3 u, v, w;
    light_frame(light_dir, &u, &v, &w);
    /* the box's extent in the light's frame */
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int c = 0; c < 8; ++c) {
        dg_vec3 p = dg_mat4_transform_point(vox_to_world, dg_v3((float)((c & 1) * vol->n[0]),
                                                                 (float)(((c >> 1) & 1) * vol->n[1]),
                                                                 (float)((c >> 2) * vol->n[2])));
        const double q[3] = {dg_vec3_dot(p, u), dg_vec3_dot(p, v), dg_vec3_dot(p, w)};
        for (int a = 0; a < 3; ++a) {
            lo[a] = fmin(lo[a], q[a]);
            hi[a] = fmax(hi[a], q[a]);
        }
    }
    const int N = s->desc.size, steps = s->desc.steps;
    const double depth = hi[2] - lo[2], hstep = depth / steps;
    /* one step in world units, in voxel space and in object units */
    dg_vec3 hw = dg_vec3_scale(w, (float)-hstep);
    dg_vec3 hv = dg_mat4_transform_dir(world_to_vox, hw);
    const double h[3] = {hv.x, hv.y, hv.z};
    dg_mat4 inv_m;
    double len = hstep;
    if (dg_mat4_inverse(m, &inv_m)) len = dg_vec3_length(dg_mat4_transform_dir(inv_m, hw));
    for (int b = 0; b < N; ++b)
        for (int a = 0; a < N; ++a) {
            double su = lo[0] + (a + 0.5) / N * (hi[0] - lo[0]), sv = lo[1] + (b + 0.5) / N * (hi[1] - lo[1]);
            dg_vec3 p = dg_vec3_add(dg_vec3_add(dg_vec3_scale(u, (float)su), dg_vec3_scale(v, (float)sv)),
                                    dg_vec3_scale(w, (float)hi[2]));
            dg_vec3 e = dg_mat4_transform_point(world_to_vox, p);
            const double ev[3] = {e.x, e.y, e.z};
            march_texel(vol, tf, s->desc.edge_fade, steps, ev, h, len, s->texels + ((size_t)b * N + a) * 4);
        }
    /* world -> (s, t, depth / D): the lit shader's lookup */
    double su = hi[0] - lo[0] > 0 ? 1.0 / (hi[0] - lo[0]) : 0.0, sv = hi[1] - lo[1] > 0 ? 1.0 / (hi[1] - lo[1]) : 0.0;
    double sd = depth > 0 ? 1.0 / depth : 0.0;
    dg_mat4 t;
    memset(&t, 0, sizeof t);
    const dg_vec3 rows[3] = {u, v, w};
    const double sc[3] = {su, sv, -sd}, off[3] = {-lo[0] * su, -lo[1] * sv, hi[2] * sd};
    for (int r3 = 0; r3 < 3; ++r3) {
        t.m[0 + r3] = (float)(rows[r3].x * sc[r3]);
        t.m[4 + r3] = (float)(rows[r3].y * sc[r3]);
        t.m[8 + r3] = (float)(rows[r3].z * sc[r3]);
        t.m[12 + r3] = (float)off[r3];
    }
    t.m[15] = 1.0f;
    s->world_to_map = t;
    dgi_ensure_current(s->ctx);
    glBindTexture(GL_TEXTURE_2D, s->tex);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, N, N, GL_RGBA, GL_UNSIGNED_BYTE, s->texels);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    glBindTexture(GL_TEXTURE_2D, 0);
    s->ready = true;
    return dgi_gl_check_always(s->ctx, fn);
}

dg_result dg_volume_shadow_transmittance(const dg_volume_shadow *s, dg_vec3 world, float *out) {
    static const char *fn = "dg_volume_shadow_transmittance";
    DGI_CHECK_ARG(s != NULL && out != NULL, fn, "volume shadow or out is NULL");
    DGI_CHECK_ARG(dgi_finite3(world), fn, "point is not finite");
    if (!s->ready) return dgi_fail(DG_ERR_STATE, "%s: the map was never updated", fn);
    dg_vec3 q = dg_mat4_transform_point(s->world_to_map, world);
    *out = 1.0f;
    if (q.x < 0.0f || q.x > 1.0f || q.y < 0.0f || q.y > 1.0f || q.z <= 0.0f) return DG_OK;
    /* bilinear over texel centres, per layer, then the layers in depth */
    const int N = s->desc.size;
    float fx = q.x * N - 0.5f, fy = q.y * N - 0.5f;
    int x0 = (int)floorf(fx), y0 = (int)floorf(fy);
    float ax = fx - (float)x0, ay = fy - (float)y0;
    float layer[4];
    for (int k = 0; k < 4; ++k) {
        float acc = 0.0f;
        for (int j = 0; j < 2; ++j)
            for (int i = 0; i < 2; ++i) {
                int x = x0 + i < 0 ? 0 : (x0 + i >= N ? N - 1 : x0 + i);
                int y = y0 + j < 0 ? 0 : (y0 + j >= N ? N - 1 : y0 + j);
                float wgt = (i ? ax : 1.0f - ax) * (j ? ay : 1.0f - ay);
                acc += wgt * (float)s->texels[((size_t)y * N + x) * 4 + k] / 255.0f;
            }
        layer[k] = acc;
    }
    float x = q.z * 4.0f, t = 1.0f;
    for (int k = 0; k < 4; ++k) {
        float c = x - (float)k;
        c = c < 0.0f ? 0.0f : (c > 1.0f ? 1.0f : c);
        t += c * (layer[k] - t);
    }
    *out = t;
    return DG_OK;
}

dg_result dg_set_volume_shadow(dg_context *ctx, dg_volume_shadow *s) {
    static const char *fn = "dg_set_volume_shadow";
    DGI_CHECK_ARG(ctx != NULL, fn, "context is NULL");
    if (s && s->ctx != ctx)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: the volume shadow belongs to another context", fn);
    if (!s) {
        dgi_volume_shadow_slot *slot = dgi_context_slot_peek(ctx, DGI_SLOT_VOLUME_SHADOW);
        if (slot) slot->active = NULL;
        return DG_OK;
    }
    dgi_volume_shadow_slot *slot = dgi_volume_shadow_slot_get(ctx);
    if (!slot) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory", fn);
    slot->active = s;
    return DG_OK;
}
