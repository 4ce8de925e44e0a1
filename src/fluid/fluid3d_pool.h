/* A small persistent thread pool for the fluid3d CPU engine: a task runs
 * over a range of z slices split evenly between the caller and the workers. */
#ifndef DMGL_FLUID3D_POOL_H
#define DMGL_FLUID3D_POOL_H

#include "dmgl/core.h"

typedef void (*dgi_f3_task)(void *arg, int begin, int end);

typedef struct dgi_f3_pool dgi_f3_pool;

/* threads >= 2 (the caller counts as one). Returns NULL on failure. */
dgi_f3_pool *dgi_f3_pool_create(int threads);
void dgi_f3_pool_destroy(dgi_f3_pool *pool);
/* Run task over [begin, end) and wait for it. pool may be NULL (runs inline). */
void dgi_f3_pool_run(dgi_f3_pool *pool, dgi_f3_task task, void *arg, int begin, int end);
int dgi_f3_pool_threads(const dgi_f3_pool *pool);

#endif
