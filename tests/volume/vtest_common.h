/* Helpers shared by the volume tests: test volumes, views, analytic paths. */
#ifndef DMGL_VTEST_COMMON_H
#define DMGL_VTEST_COMMON_H

#include "dmgl/volume.h"

#include <math.h>
#include <stdlib.h>

static inline float vt_rand(uint32_t *s) {
    *s = *s * 1664525u + 1013904223u;
    return (float)(*s >> 8) / 16777216.0f;
}

/* n^3 voxels of one density, the box [-0.5, 0.5]^3. */
static inline dg_volume *vt_uniform_cube(int n, float density) {
    dg_volume_desc d = {n, n, n, {0, 0, 0}, false};
    dg_volume *v = NULL;
    if (dg_volume_create(&d, &v) != DG_OK) return NULL;
    float *f = dg_volume_density(v);
    for (int i = 0; i < n * n * n; ++i) f[i] = density;
    dg_volume_touch(v);
    return v;
}

/* Smooth smoke: a few Gaussian blobs of random place and size, density up
 * to about 1, zero near the faces; temperature (optional) follows the
 * hottest blob cores. */
static inline dg_volume *vt_blobs(int nx, int ny, int nz, bool temperature, uint32_t seed) {
    dg_volume_desc d = {nx, ny, nz, {0, 0, 0}, temperature};
    dg_volume *v = NULL;
    if (dg_volume_create(&d, &v) != DG_OK) return NULL;
    float *f = dg_volume_density(v);
    float *t = dg_volume_temperature(v);
    float c[6][4];
    for (int b = 0; b < 6; ++b) {
        for (int a = 0; a < 3; ++a) c[b][a] = 0.3f + 0.4f * vt_rand(&seed);
        c[b][3] = 0.08f + 0.1f * vt_rand(&seed);
    }
    for (int z = 0; z < nz; ++z)
        for (int y = 0; y < ny; ++y)
            for (int x = 0; x < nx; ++x) {
                float p[3] = {(x + 0.5f) / nx, (y + 0.5f) / ny, (z + 0.5f) / nz};
                float s = 0.0f, h = 0.0f;
                for (int b = 0; b < 6; ++b) {
                    float r2 = 0.0f;
                    for (int a = 0; a < 3; ++a) r2 += (p[a] - c[b][a]) * (p[a] - c[b][a]);
                    float g = expf(-r2 / (2.0f * c[b][3] * c[b][3]));
                    s += 0.7f * g;
                    if (b < 2) h += g;
                }
                size_t i = (size_t)x + (size_t)nx * ((size_t)y + (size_t)ny * (size_t)z);
                f[i] = s < 0.03f ? 0.0f : s;
                if (t) t[i] = h > 1.0f ? 1.0f : h;
            }
    dg_volume_touch(v);
    return v;
}

/* Camera on a sphere around the origin; parallel: ortho +-0.9 (the unit
 * cube's bounding sphere fits), perspective: 40 degrees. */
static inline dg_volume_view vt_orbit_view(float yaw, float pitch, float dist, bool perspective) {
    dg_volume_view v;
    v.model = dg_mat4_identity();
    dg_vec3 eye = dg_v3(dist * cosf(pitch) * sinf(yaw), dist * sinf(pitch), dist * cosf(pitch) * cosf(yaw));
    v.view = dg_mat4_look_at(eye, dg_v3(0, 0, 0), dg_v3(0, 1, 0));
    v.projection = perspective ? dg_mat4_perspective(40.0f * DG_PI / 180.0f, 1.0f, 0.1f, 20.0f)
                               : dg_mat4_ortho(-0.9f, 0.9f, -0.9f, 0.9f, 0.1f, 20.0f);
    return v;
}

/* Path length through the cube [-0.5,0.5]^3 (object space) of the ray of
 * pixel (px, py); false when the ray misses or passes within `margin` of an
 * edge of its entry or exit face, or (axis >= 0) when it does not enter and
 * leave through the two faces perpendicular to that axis. */
static inline bool vt_cube_path(const dg_volume_view *v, int px, int py, int w, int h, double margin, int axis,
                                double *len) {
    dg_mat4 m = dg_mat4_mul(v->projection, dg_mat4_mul(v->view, v->model)), inv;
    if (!dg_mat4_inverse(m, &inv)) return false;
    float nx = 2.0f * (px + 0.5f) / w - 1.0f, ny = 2.0f * (py + 0.5f) / h - 1.0f;
    dg_vec3 a = dg_mat4_transform_point(inv, dg_v3(nx, ny, -1.0f));
    dg_vec3 b = dg_mat4_transform_point(inv, dg_v3(nx, ny, 1.0f));
    double o[3] = {a.x, a.y, a.z}, d[3] = {b.x - a.x, b.y - a.y, b.z - a.z};
    double t0 = -1e30, t1 = 1e30;
    int f0 = -1, f1 = -1;
    for (int k = 0; k < 3; ++k) {
        if (fabs(d[k]) < 1e-12) {
            if (fabs(o[k]) >= 0.5) return false;
            continue;
        }
        double ta = (-0.5 - o[k]) / d[k], tb = (0.5 - o[k]) / d[k];
        if (ta > tb) {
            double t = ta;
            ta = tb;
            tb = t;
        }
        if (ta > t0) t0 = ta, f0 = k;
        if (tb < t1) t1 = tb, f1 = k;
    }
    if (!(t1 > t0) || f0 < 0 || f1 < 0) return false;
    if (axis >= 0 && (f0 != axis || f1 != axis)) return false;
    for (int e = 0; e < 2; ++e) {
        double t = e ? t1 : t0;
        int face = e ? f1 : f0;
        for (int k = 0; k < 3; ++k)
            if (k != face && fabs(o[k] + t * d[k]) > 0.5 - margin) return false;
    }
    *len = (t1 - t0) * sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    return true;
}

#endif
