/* The 2D fluid bench case ("fluid NxN iters=K"): its simulation settings
 * and the stirring splat of each step, shared by dmgl-bench's fluid2d
 * suite and the web page's ?bench mode, so that both time the same work. */
#ifndef DMGL_TOOLS_FLUID_BENCH_H
#define DMGL_TOOLS_FLUID_BENCH_H

#include "dmgl/dmgl.h"

#include <math.h>
#include <string.h>

static inline dg_fluid2d_desc dgs_bench_fluid_desc(int n, int iterations, dg_fluid2d_pressure solver,
                                                   dg_fluid2d_engine engine, dg_fluid2d_storage storage, int threads) {
    dg_fluid2d_desc d = dg_fluid2d_desc_default();
    d.width = d.height = n;
    d.engine = engine;
    d.storage = storage;
    d.threads = threads;
    d.params.iterations = iterations;
    d.params.pressure = solver;
    d.params.buoyancy_temperature = 0.3f * (float)n;
    d.params.vorticity = 0.2f;
    return d;
}

/* One warm splat rising from the bottom, swaying from step to step. */
static inline void dgs_bench_stir(dg_fluid2d *f, int step) {
    int w, h;
    dg_fluid2d_size(f, &w, &h);
    dg_fluid2d_splat_desc s;
    memset(&s, 0, sizeof s);
    s.position = (dg_vec2){(0.5f + 0.2f * sinf(0.3f * (float)step)) * (float)w, 0.2f * (float)h};
    s.radius = 0.05f * (float)w;
    s.velocity = (dg_vec2){0.1f * (float)w, 0.3f * (float)h};
    s.dye = dg_v3(0.8f, 0.6f, 0.4f);
    s.temperature = 0.5f;
    dg_fluid2d_splat(f, &s);
}

#endif
