/* Helpers shared by the fluid3d tests. */
#ifndef DMGL_F3TEST_H
#define DMGL_F3TEST_H

#include "dgtest.h"
#include "dmgl/dmgl.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static inline uint32_t f3t_rand(uint32_t *s) {
    *s = *s * 1664525u + 1013904223u;
    return *s >> 8;
}
static inline float f3t_randf(uint32_t *s) { return (float)f3t_rand(s) / 16777216.0f * 2.0f - 1.0f; }

/* A velocity field with energy at every scale: a few smooth modes plus
 * cell-scale noise (as face values, DG_FLUID3D_VELOCITY_FACES layout). */
static inline float *f3t_random_faces(int nx, int ny, int nz, uint32_t seed, float noise) {
    size_t n = (size_t)nx * ny * nz;
    float *v = (float *)malloc(3 * n * sizeof(float));
    uint32_t s = seed;
    float ph[9];
    for (int i = 0; i < 9; i++) ph[i] = 3.14159f * f3t_randf(&s);
    size_t e = 0;
    for (int z = 0; z < nz; z++)
        for (int y = 0; y < ny; y++)
            for (int x = 0; x < nx; x++, e++) {
                float X = 6.2831853f * (x + 0.5f) / nx, Y = 6.2831853f * (y + 0.5f) / ny, Z = 6.2831853f * (z + 0.5f) / nz;
                v[3 * e + 0] = sinf(Y + ph[0]) * cosf(Z + ph[1]) + 0.5f * sinf(2 * X + ph[2]) + noise * f3t_randf(&s);
                v[3 * e + 1] = sinf(Z + ph[3]) * cosf(X + ph[4]) + 0.5f * sinf(2 * Y + ph[5]) + noise * f3t_randf(&s);
                v[3 * e + 2] = sinf(X + ph[6]) * cosf(Y + ph[7]) + 0.5f * sinf(2 * Z + ph[8]) + noise * f3t_randf(&s);
            }
    return v;
}

static inline bool f3t_all_finite(const float *a, size_t n) {
    for (size_t i = 0; i < n; i++)
        if (!(a[i] == a[i]) || a[i] - a[i] != 0.0f) return false;
    return true;
}

static inline float f3t_max_abs(const float *a, size_t n) {
    float m = 0.0f;
    for (size_t i = 0; i < n; i++) m = fabsf(a[i]) > m ? fabsf(a[i]) : m;
    return m;
}

static inline double f3t_sum(const float *a, size_t n) {
    double s = 0.0;
    for (size_t i = 0; i < n; i++) s += a[i];
    return s;
}

#endif
