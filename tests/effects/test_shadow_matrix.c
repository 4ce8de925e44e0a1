/* The shadow matrix (dgGeMatrix) against the analytic ray-plane
 * intersection, for point and directional lights on arbitrary planes, and
 * its argument checks. CPU only. */
#include "dgtest.h"
#include "dmgl/effect_shadow.h"

#include <string.h>

static unsigned g_seed = 12345u;
static float frand(float lo, float hi) {
    g_seed = g_seed * 1664525u + 1013904223u;
    return lo + (hi - lo) * (float)(g_seed >> 8) / 16777216.0f;
}

static dg_vec4 apply(dg_mat4 m, dg_vec3 p) { return dg_mat4_mul_vec4(m, dg_v4(p.x, p.y, p.z, 1.0f)); }

static bool is_zero(const dg_mat4 *m) {
    for (int i = 0; i < 16; ++i)
        if (m->m[i] != 0.0f) return false;
    return true;
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);

    /* dg_plane_from_point_normal: unit normal, point on the plane. */
    dg_vec4 pl = dg_plane_from_point_normal(dg_v3(1, 2, 3), dg_v3(0, 0, 5));
    DGT_CHECK_NEAR(pl.z, 1.0, 1e-6);
    DGT_CHECK_NEAR(pl.w, -3.0, 1e-6);

    /* Random planes, lights and points. The point must land where the ray
     * from the light (or along the direction) meets the plane; tolerance
     * 1e-4 relative to the scene size (float matrix products). */
    int checked = 0;
    for (int trial = 0; trial < 200; ++trial) {
        dg_vec3 n = dg_vec3_normalize(dg_v3(frand(-1, 1), frand(-1, 1), frand(-1, 1)));
        dg_vec3 on = dg_v3(frand(-2, 2), frand(-2, 2), frand(-2, 2));
        float scale = frand(0.2f, 5.0f) * (trial % 2 ? -1.0f : 1.0f); /* any scale and either orientation */
        dg_vec4 plane = dg_plane_from_point_normal(on, n);
        plane = dg_v4(plane.x * scale, plane.y * scale, plane.z * scale, plane.w * scale);
        float nd = dg_vec3_dot(n, on);
        dg_light light;
        memset(&light, 0, sizeof light);
        bool point = trial % 3 != 0;
        if (point) {
            light.type = DG_LIGHT_POINT;
            /* light 1..4 above the plane */
            light.position = dg_vec3_add(dg_vec3_add(on, dg_v3(frand(-1, 1), frand(-1, 1), frand(-1, 1))),
                                         dg_vec3_scale(n, frand(1, 4)));
            float h = dg_vec3_dot(n, light.position) - nd;
            if (h < 0.5f) continue;
        } else {
            light.type = DG_LIGHT_DIRECTIONAL;
            light.direction = dg_vec3_add(dg_vec3_scale(n, -1.0f), dg_v3(frand(-0.6f, 0.6f), frand(-0.6f, 0.6f), 0));
        }
        dg_mat4 m;
        DGT_CHECK_OK(dg_shadow_matrix_make(plane, &light, &m));
        dg_mat4 m2 = dg_shadow_matrix(plane, &light);
        DGT_CHECK(memcmp(&m, &m2, sizeof m) == 0);
        for (int k = 0; k < 5; ++k) {
            /* a point between the light and the plane */
            float hl = point ? dg_vec3_dot(n, light.position) - nd : 3.0f;
            dg_vec3 p = dg_vec3_add(dg_vec3_add(on, dg_v3(frand(-1, 1), frand(-1, 1), frand(-1, 1))),
                                    dg_vec3_scale(n, frand(0.05f, 0.9f) * hl));
            if (dg_vec3_dot(n, p) - nd <= 0.01f || dg_vec3_dot(n, p) - nd >= 0.95f * hl) continue;
            dg_vec3 expect;
            if (point) {
                dg_vec3 dir = dg_vec3_sub(p, light.position);
                float t = -(dg_vec3_dot(n, light.position) - nd) / dg_vec3_dot(n, dir);
                expect = dg_vec3_add(light.position, dg_vec3_scale(dir, t));
            } else {
                float s = -(dg_vec3_dot(n, p) - nd) / dg_vec3_dot(n, light.direction);
                expect = dg_vec3_add(p, dg_vec3_scale(light.direction, s));
            }
            dg_vec4 h = apply(m, p);
            DGT_CHECK_MSG(h.w > 0, "w = %g should be > 0 between light and plane", (double)h.w);
            dg_vec3 got = dg_v3(h.x / h.w, h.y / h.w, h.z / h.w);
            float err = dg_vec3_length(dg_vec3_sub(got, expect));
            float size = 1.0f + dg_vec3_length(expect);
            DGT_CHECK_MSG(err <= 1e-4f * size, "trial %d: projected point off by %g", trial, (double)err);
            /* points on the plane are fixed points */
            dg_vec4 hq = apply(m, expect);
            dg_vec3 q = dg_v3(hq.x / hq.w, hq.y / hq.w, hq.z / hq.w);
            DGT_CHECK(dg_vec3_length(dg_vec3_sub(q, expect)) <= 1e-4f * size);
            ++checked;
        }
        if (point) {
            /* beyond the light (farther from the plane than it): w < 0, clipped */
            dg_vec3 beyond = dg_vec3_add(light.position, dg_vec3_scale(n, 0.5f));
            DGT_CHECK(apply(m, beyond).w < 0);
        }
    }
    DGT_CHECK_MSG(checked > 300, "only %d points checked", checked);

    /* A floor and a light straight above: the classic matrix. */
    dg_light top;
    memset(&top, 0, sizeof top);
    top.type = DG_LIGHT_POINT;
    top.position = dg_v3(0, 4, 0);
    dg_mat4 m = dg_shadow_matrix(dg_v4(0, 1, 0, 0), &top);
    dg_vec4 h = apply(m, dg_v3(1, 2, 0)); /* halfway up: shadow twice as far out */
    DGT_CHECK_NEAR(h.x / h.w, 2.0, 1e-6);
    DGT_CHECK_NEAR(h.y / h.w, 0.0, 1e-6);

    /* Bad input. */
    dg_mat4 out;
    DGT_CHECK_ERR(dg_shadow_matrix_make(dg_v4(0, 0, 0, 1), &top, &out), DG_ERR_INVALID_ARGUMENT); /* degenerate */
    DGT_CHECK(is_zero(&out));
    DGT_CHECK_ERR(dg_shadow_matrix_make(dg_v4(0, 1, 0, -4), &top, &out), DG_ERR_INVALID_ARGUMENT); /* light on plane */
    DGT_CHECK_ERR(dg_shadow_matrix_make(dg_v4(0, NAN, 0, 0), &top, &out), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_shadow_matrix_make(dg_v4(0, 1, 0, INFINITY), &top, &out), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_shadow_matrix_make(dg_v4(0, 1, 0, 0), NULL, &out), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_shadow_matrix_make(dg_v4(0, 1, 0, 0), &top, NULL), DG_ERR_INVALID_ARGUMENT);
    dg_light bad = top;
    bad.position.x = NAN;
    DGT_CHECK_ERR(dg_shadow_matrix_make(dg_v4(0, 1, 0, 0), &bad, &out), DG_ERR_INVALID_ARGUMENT);
    dg_light sun;
    memset(&sun, 0, sizeof sun);
    sun.type = DG_LIGHT_DIRECTIONAL;
    sun.direction = dg_v3(1, 0, 0); /* parallel to the floor */
    DGT_CHECK_ERR(dg_shadow_matrix_make(dg_v4(0, 1, 0, 0), &sun, &out), DG_ERR_INVALID_ARGUMENT);
    sun.direction = dg_v3(0, 0, 0);
    DGT_CHECK_ERR(dg_shadow_matrix_make(dg_v4(0, 1, 0, 0), &sun, &out), DG_ERR_INVALID_ARGUMENT);
    bad.type = (dg_light_type)7;
    DGT_CHECK_ERR(dg_shadow_matrix_make(dg_v4(0, 1, 0, 0), &bad, &out), DG_ERR_INVALID_ARGUMENT);
    m = dg_shadow_matrix(dg_v4(0, 0, 0, 0), &top);
    DGT_CHECK(is_zero(&m));
    DGT_CHECK(strstr(dg_last_error(), "degenerate") != NULL);
    return dgt_end();
}
