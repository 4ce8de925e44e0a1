/* DMGL hooks: where the library takes its memory from and what it does
 * when an internal assertion fails. Both are optional and process-wide;
 * set them before creating the first context (stb / sokol style). */
#ifndef DMGL_HOOKS_H
#define DMGL_HOOKS_H

#include "dmgl/core.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Host memory for every DMGL allocation. `alloc` returns size bytes
 *  aligned for any type (NULL when out of memory; DMGL then fails the call
 *  with DG_ERR_OUT_OF_MEMORY); `free` releases what alloc returned (never
 *  called with NULL). `user` is passed to both. */
typedef struct dg_allocator {
    void *(*alloc)(size_t size, void *user);
    void (*free)(void *ptr, void *user);
    void *user;
} dg_allocator;

/** Use `allocator` for the memory DMGL allocates from now on; NULL (or a
 *  desc with alloc or free NULL) restores malloc/free. Memory is released
 *  through the allocator set at the time, so set it before creating the
 *  first context and change it only when no DMGL object is alive. Not
 *  thread-safe against running DMGL calls. */
DG_API void dg_set_allocator(const dg_allocator *allocator);

/** Called when an internal consistency check fails (a DMGL bug, not bad
 *  input: bad input always gets a dg_result). `expr` is the failed check,
 *  `file`/`line` where it is. The default prints the check and aborts; a
 *  hook that returns lets DMGL go on (the check is then skipped). NULL
 *  restores the default. */
typedef void (*dg_assert_fn)(const char *expr, const char *file, int line, void *user);
DG_API void dg_set_assert_hook(dg_assert_fn fn, void *user);

#ifdef __cplusplus
}
#endif
#endif
