/* Small helpers every layer shares, once: finite and zero checks, clamps,
 * inline vector maths for hot loops, and the error macro that names its
 * function. Header-only (static inline); GL-free. Not installed. */
#ifndef DMGL_UTIL_H
#define DMGL_UTIL_H

#include "core/internal.h"
#include "dmgl/math.h"

#include <stdbool.h>
#include <stddef.h>

/* ---- errors ----------------------------------------------------------------
 * DGI_FAIL(code, fmt, ...) is dgi_fail with the calling function's name in
 * front: "dg_fog_set: density must be > 0". Public entry points use it so a
 * message always says where it came from; dgi_fail stays for messages that
 * name another function (a helper reporting for its caller). */
#define DGI_FAIL(code, ...) dgi_fail_in(__func__, (code), __VA_ARGS__)
dg_result dgi_fail_in(const char *func, dg_result code, const char *fmt, ...) DGI_PRINTF(3, 4);

/* ---- finite and zero checks ---------------------------------------------- */

/* Neither NaN nor infinite (x - x is NaN for both). */
static inline bool dgi_finitef(float x) { return x == x && x - x == 0.0f; }
static inline bool dgi_finite3(dg_vec3 v) { return dgi_finitef(v.x) && dgi_finitef(v.y) && dgi_finitef(v.z); }
static inline bool dgi_finite4(dg_vec4 v) { return dgi_finite3(dg_v3(v.x, v.y, v.z)) && dgi_finitef(v.w); }
static inline bool dgi_finite_n(const float *v, size_t n) {
    for (size_t i = 0; i < n; ++i)
        if (!dgi_finitef(v[i])) return false;
    return true;
}
/* An all-zero matrix: what a zero-initialised desc holds, read as "default"
 * (usually the identity) by the descs that take a matrix. */
static inline bool dgi_mat4_is_zero(const dg_mat4 *m) {
    for (int i = 0; i < 16; ++i)
        if (m->m[i] != 0.0f) return false;
    return true;
}

/* ---- clamps ----------------------------------------------------------------
 * Compares only (fminf/fmaxf are library calls on x86 because of their NaN
 * rules). NaN goes to lo, so a bad value can never index outside a grid. */
static inline float dgi_clampf(float x, float lo, float hi) {
    x = x > lo ? x : lo;
    return x < hi ? x : hi;
}
static inline float dgi_clamp01(float x) { return dgi_clampf(x, 0.0f, 1.0f); }

/* ---- vector maths ----------------------------------------------------------
 * The formulas of src/core/math.c, inline for per-element loops (billboard
 * corners, sorting keys): same operations in the same order, same floats. */
static inline dg_vec3 dgi_v3_add(dg_vec3 a, dg_vec3 b) { return dg_v3(a.x + b.x, a.y + b.y, a.z + b.z); }
static inline dg_vec3 dgi_v3_sub(dg_vec3 a, dg_vec3 b) { return dg_v3(a.x - b.x, a.y - b.y, a.z - b.z); }
static inline dg_vec3 dgi_v3_scale(dg_vec3 a, float s) { return dg_v3(a.x * s, a.y * s, a.z * s); }
/* a + b * s */
static inline dg_vec3 dgi_v3_madd(dg_vec3 a, dg_vec3 b, float s) { return dg_v3(a.x + b.x * s, a.y + b.y * s, a.z + b.z * s); }
static inline float dgi_v3_dot(dg_vec3 a, dg_vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static inline dg_vec3 dgi_v3_cross(dg_vec3 a, dg_vec3 b) {
    return dg_v3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}

/* ---- sizes and rectangles --------------------------------------------------
 * (overflow-safe size and rectangle helpers go here) */

#endif
