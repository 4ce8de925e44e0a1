/* Internal helpers shared by every DMGL layer. Not installed. */
#ifndef DMGL_INTERNAL_H
#define DMGL_INTERNAL_H

#include "dmgl/core.h"

#include <stdarg.h>
#include <stdbool.h>
#include <stdlib.h>

#if defined(__GNUC__)
#define DGI_PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define DGI_PRINTF(a, b)
#endif

/* Record an error (message + code) for this thread, send it to the log and
 * return the code, so call sites read: return dgi_fail(DG_ERR_..., "...");  */
dg_result dgi_fail(dg_result code, const char *fmt, ...) DGI_PRINTF(2, 3);
/* Log without raising an error. */
void dgi_log(dg_log_level level, const char *fmt, ...) DGI_PRINTF(2, 3);

/* Argument checks that raise DG_ERR_INVALID_ARGUMENT naming the function. */
#define DGI_CHECK_ARG(cond, fn, what)                                          \
    do {                                                                       \
        if (!(cond))                                                           \
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: %s", fn, what);      \
    } while (0)

/* Host memory through the dg_set_allocator hook (malloc/free without one).
 * Zero sizes give NULL; dgi_calloc never returns uninitialised memory and
 * fails on count * size overflow; dgi_realloc needs the old size because a
 * hook has no realloc (p stays valid when it fails). Memory from these goes
 * back through dgi_free. */
void *dgi_malloc(size_t size);
void *dgi_calloc(size_t count, size_t size);
void *dgi_realloc(void *p, size_t old_size, size_t new_size);
void dgi_free(void *p);

/* Internal consistency check (a DMGL bug, never bad input): calls the
 * dg_set_assert_hook hook, which aborts by default. Kept in release builds. */
#define DGI_ASSERT(cond) ((cond) ? (void)0 : dgi_assert_failed(#cond, __FILE__, __LINE__))
void dgi_assert_failed(const char *expr, const char *file, int line);

/* count * size without overflow; returns 0 on overflow. */
static inline size_t dgi_mul_size(size_t a, size_t b) {
    if (a != 0 && b > (size_t)-1 / a) return 0;
    return a * b;
}

/* a * b into *out when it fits in a size_t (false on overflow): every size
 * computed from caller-given counts goes through this or dgi_mul_size. */
static inline bool dgi_size_mul_ok(size_t a, size_t b, size_t *out) {
    if (a != 0 && b > (size_t)-1 / a) return false;
    *out = a * b;
    return true;
}

/* The rectangle x,y w x h is non-empty and lies inside 0,0 bound_w x bound_h.
 * Sums are taken in 64 bits: `x + w > W` in int overflows near INT_MAX and
 * lets a huge rectangle through. The one check for every rectangle. */
static inline bool dgi_rect_in_bounds(int x, int y, int w, int h, int bound_w, int bound_h) {
    return w > 0 && h > 0 && x >= 0 && y >= 0 && (long long)x + w <= bound_w && (long long)y + h <= bound_h;
}

/* A float that is neither NaN nor infinite. */
static inline int dgi_finite(float x) { return x == x && x - x == 0.0f; }

#endif
