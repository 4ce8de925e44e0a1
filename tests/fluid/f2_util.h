/* Helpers shared by the fluid2d tests. */
#ifndef F2_UTIL_H
#define F2_UTIL_H

#include "dgtest.h"
#include "dmgl/dmgl.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static inline dg_fluid2d_desc f2_desc(int w, int h) {
    dg_fluid2d_desc d;
    memset(&d, 0, sizeof d);
    d.width = w;
    d.height = h;
    d.engine = DG_FLUID2D_ENGINE_CPU;
    d.threads = 1;
    return d;
}

static inline float *f2_read(dg_fluid2d *f, dg_fluid2d_field field) {
    int w, h;
    dg_fluid2d_size(f, &w, &h);
    size_t n = (size_t)w * (size_t)h * (size_t)dg_fluid2d_field_components(field);
    float *p = calloc(n, sizeof(float));
    dg_result r = dg_fluid2d_read(f, field, p, n);
    DGT_CHECK_MSG(r == DG_OK, "read field %d: %s", (int)field, dg_last_error());
    return p;
}

static inline double f2_sum(dg_fluid2d *f, dg_fluid2d_field field) {
    int w, h;
    dg_fluid2d_size(f, &w, &h);
    float *p = f2_read(f, field);
    size_t n = (size_t)w * (size_t)h * (size_t)dg_fluid2d_field_components(field);
    double s = 0.0;
    for (size_t k = 0; k < n; ++k) s += p[k];
    free(p);
    return s;
}

/* Kinetic energy 0.5 * sum(u^2 + v^2) over the stored faces. */
static inline double f2_energy(dg_fluid2d *f) {
    int w, h;
    dg_fluid2d_size(f, &w, &h);
    float *p = f2_read(f, DG_FLUID2D_VELOCITY_FACES);
    double e = 0.0;
    for (size_t k = 0; k < 2 * (size_t)w * (size_t)h; ++k) e += 0.5 * (double)p[k] * (double)p[k];
    free(p);
    return e;
}

static inline float f2_max_abs(dg_fluid2d *f, dg_fluid2d_field field) {
    int w, h;
    dg_fluid2d_size(f, &w, &h);
    float *p = f2_read(f, field);
    size_t n = (size_t)w * (size_t)h * (size_t)dg_fluid2d_field_components(field);
    float m = 0.0f;
    for (size_t k = 0; k < n; ++k) {
        if (!(p[k] == p[k]) || isinf(p[k])) {
            free(p);
            return INFINITY;
        }
        m = fmaxf(m, fabsf(p[k]));
    }
    free(p);
    return m;
}

/* A deterministic divergent velocity field: a few Gaussian sources, sinks
 * and jets of different sizes (smooth and sharp features). */
static inline void f2_divergent_field(dg_fluid2d *f, float speed) {
    int w, h;
    dg_fluid2d_size(f, &w, &h);
    float *vel = calloc(2 * (size_t)w * (size_t)h, sizeof(float));
    const float src[5][4] = {{0.3f, 0.3f, 0.12f, 1.0f}, {0.7f, 0.6f, 0.2f, -0.8f}, {0.45f, 0.75f, 0.06f, 0.6f},
                             {0.8f, 0.2f, 0.1f, 0.5f}, {0.2f, 0.8f, 0.15f, -0.7f}};
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i) {
            float x = (i + 0.5f) / w, y = (j + 0.5f) / h;
            float vx = 0.0f, vy = 0.0f;
            for (int s = 0; s < 5; ++s) {
                float dx = x - src[s][0], dy = y - src[s][1];
                float g = expf(-(dx * dx + dy * dy) / (src[s][2] * src[s][2]));
                vx += src[s][3] * dx / src[s][2] * g;
                vy += src[s][3] * dy / src[s][2] * g;
            }
            vx += 0.3f * sinf(6.0f * y); /* a shear layer too */
            size_t k = (size_t)j * (size_t)w + (size_t)i;
            vel[2 * k] = speed * vx;
            vel[2 * k + 1] = speed * vy;
        }
    DGT_CHECK_OK(dg_fluid2d_write(f, DG_FLUID2D_VELOCITY, vel, 2 * (size_t)w * (size_t)h));
    free(vel);
}

static inline bool f2_all_finite(dg_fluid2d *f, dg_fluid2d_field field, float bound) {
    return f2_max_abs(f, field) <= bound;
}

#endif
