/* What the fuzz targets share: a finding is an abort with a message (ASan
 * and UBSan abort on their own). */
#ifndef DMGL_FUZZ_COMMON_H
#define DMGL_FUZZ_COMMON_H

#include "dmgl/dmgl.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#define FUZZ_CHECK(cond, ...)                                                  \
    do {                                                                       \
        if (!(cond)) {                                                         \
            fprintf(stderr, "finding: %s:%d: %s: ", __FILE__, __LINE__, #cond); \
            fprintf(stderr, __VA_ARGS__);                                      \
            fputc('\n', stderr);                                               \
            abort();                                                           \
        }                                                                      \
    } while (0)

static inline void fuzz_ignore_log(dg_log_level level, const char *message, void *user) {
    (void)level, (void)message, (void)user;
}
/* Refusals are what most inputs get: keep them out of the output (the
 * message stays in dg_last_error for the checks). */
static inline void fuzz_quiet_log(void) { dg_set_log_callback(fuzz_ignore_log, NULL, DG_LOG_ERROR); }

/* A loaded mesh must be usable as DMGL documents it: a triangle list,
 * every index in range, every attribute finite. */
static inline void fuzz_check_mesh(const dg_mesh_data *m, const char *what) {
    FUZZ_CHECK(m->vertices && m->indices && m->vertex_count > 0, "%s: empty mesh returned as DG_OK", what);
    FUZZ_CHECK(m->index_count > 0 && m->index_count % 3 == 0, "%s: %u indices", what, m->index_count);
    for (uint32_t i = 0; i < m->index_count; ++i)
        FUZZ_CHECK(m->indices[i] < m->vertex_count, "%s: index %u = %u of %u vertices", what, i, m->indices[i],
                   m->vertex_count);
    for (uint32_t i = 0; i < m->vertex_count; ++i) {
        const dg_vertex *v = &m->vertices[i];
        const float *a = v->position;
        for (int k = 0; k < 12; ++k) /* position, normal, uv, tangent: 12 floats in a row */
            FUZZ_CHECK(isfinite(a[k]), "%s: vertex %u attribute float %d is %g", what, i, k, (double)a[k]);
    }
}

#endif
