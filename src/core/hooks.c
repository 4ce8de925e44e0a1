/* The allocator and assert hooks (dmgl/hooks.h) and DGI_FAIL's helper. */
#include "core/util.h"
#include "dmgl/hooks.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* No header in front of the blocks: with no hook set, dgi_malloc is
 * malloc and dgi_free is free, so memory from either pair may meet the
 * other (code not converted yet keeps working). The price: a hook must be
 * set before the objects it should serve are made (dmgl/hooks.h). */
static dg_allocator g_allocator; /* alloc == NULL: malloc/free */
static dg_assert_fn g_assert_fn;
static void *g_assert_user;

void dg_set_allocator(const dg_allocator *a) {
    if (a && a->alloc && a->free) g_allocator = *a;
    else memset(&g_allocator, 0, sizeof g_allocator);
}

void *dgi_malloc(size_t size) {
    if (size == 0) return NULL;
    return g_allocator.alloc ? g_allocator.alloc(size, g_allocator.user) : malloc(size);
}

void *dgi_calloc(size_t count, size_t size) {
    size_t bytes = dgi_mul_size(count, size); /* 0 also on overflow */
    if (bytes == 0) return NULL;
    if (!g_allocator.alloc) return calloc(count, size);
    void *p = g_allocator.alloc(bytes, g_allocator.user);
    if (p) memset(p, 0, bytes);
    return p;
}

void dgi_free(void *p) {
    if (!p) return;
    if (g_allocator.alloc) g_allocator.free(p, g_allocator.user);
    else free(p);
}

void *dgi_realloc(void *p, size_t old_size, size_t new_size) {
    if (!g_allocator.alloc) return realloc(p, new_size);
    if (new_size == 0) {
        dgi_free(p);
        return NULL;
    }
    void *n = g_allocator.alloc(new_size, g_allocator.user);
    if (!n) return NULL; /* p stays valid, as with realloc */
    if (p) memcpy(n, p, old_size < new_size ? old_size : new_size);
    dgi_free(p);
    return n;
}

void dg_set_assert_hook(dg_assert_fn fn, void *user) {
    g_assert_fn = fn;
    g_assert_user = user;
}

void dgi_assert_failed(const char *expr, const char *file, int line) {
    if (g_assert_fn) {
        g_assert_fn(expr, file, line, g_assert_user);
        return;
    }
    fprintf(stderr, "dmgl: internal check failed: %s (%s:%d)\n", expr, file, line);
    abort();
}

dg_result dgi_fail_in(const char *func, dg_result code, const char *fmt, ...) {
    char msg[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    return dgi_fail(code, "%s: %s", func, msg);
}
