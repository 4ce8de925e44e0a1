/* fluid3d CPU engine internals, shared by its four files: fluid3d_cpu.c
 * (storage, obstacles, the step, splats and fields), fluid3d_cpu_advect.c
 * (semi-Lagrangian and MacCormack advection), fluid3d_cpu_forces.c
 * (vorticity confinement, buoyancy, boundaries) and fluid3d_cpu_project.c
 * (divergence, Jacobi and multigrid pressure, gradient). Each pass is a
 * task over z slices run through the pool; the loops of a pass stay in one
 * file so that its helpers inline as before. Not installed. */
#ifndef DMGL_FLUID3D_CPU_INTERNAL_H
#define DMGL_FLUID3D_CPU_INTERNAL_H

#include "core/util.h"
#include "fluid/fluid3d_internal.h"
#include "fluid/fluid3d_pool.h"

#include <stdint.h>

#define F3_MAX_LEVELS 12
#define F3_COARSEST_SWEEPS 24
/* Cells of a row processed at a time by the advection and multigrid loops
 * (stack arrays of this size). */
#define F3_CHUNK 64

typedef struct f3_level {
    int nx, ny, nz, sx, sy, sz;
    long sxy;
    size_t size;
    float *x, *b, *r, *fl, *nn, *inv_n;
    bool owns;                     /* level 0 borrows the engine's arrays */
} f3_level;

typedef struct f3_cpu {
    int nx, ny, nz;
    long sx, sy, sz;
    long sxy;
    size_t size;
    float *u, *v, *w;                    /* state: face velocities            */
    float *s;                            /* state: (density, temperature, fuel, 0) per cell,
                                            interleaved like the GPU engine's texels */
    float *u1, *v1, *w1, *s1;            /* advection output, then scratch    */
    float *u2, *v2, *w2, *s2;            /* MacCormack / vorticity scratch    */
    float *p, *p2, *div;
    float *fl, *nn, *inv_n;
    float *su, *sv, *sw;                 /* velocity of the solid in each cell */
    int solid_cells;
    dg_fluid3d_params built;             /* the boundary fl's ghosts and su's ghosts were built for */
    bool obstacles_built;
    f3_level lv[F3_MAX_LEVELS];
    int levels;
    dgi_f3_pool *pool;
} f3_cpu;

#define F3(f) ((f3_cpu *)(f)->impl)

typedef struct f3_pass {
    f3_cpu *c;
    const dg_fluid3d_params *prm;
    float dt;
    int color;                           /* red-black colour */
    bool correct;                        /* scalars: the MacCormack correction pass */
    unsigned ghosts;                     /* scalars: faces whose ghosts feed back-traces (dgi_fluid3d_ghosts) */
    float ghost[DG_FLUID3D_FACE_COUNT][4];
    f3_level *lv, *coarse;
    const float *src;                    /* generic input  */
    float *dst;                          /* generic output */
} f3_pass;

static inline void f3_run(f3_cpu *c, dgi_f3_task task, f3_pass *ps, int kb, int ke) {
    dgi_f3_pool_run(c->pool, task, ps, kb, ke);
}

static inline void vel_at_center(const f3_cpu *c, long q, float *uu, float *vv, float *ww) {
    *uu = 0.5f * (c->u[q] + c->u[q + 1]);
    *vv = 0.5f * (c->v[q] + c->v[q + c->sx]);
    *ww = 0.5f * (c->w[q] + c->w[q + c->sxy]);
}

/* fluid3d_cpu_advect.c */
void dgi_f3_cpu_advect_velocity(void *arg, int kb, int ke);
void dgi_f3_cpu_maccormack_velocity(void *arg, int kb, int ke);
void dgi_f3_cpu_advect_scalars(void *arg, int kb, int ke);
void dgi_f3_cpu_maccormack_scalars(void *arg, int kb, int ke);

/* fluid3d_cpu_forces.c */
void dgi_f3_cpu_center_velocity(void *arg, int kb, int ke);
void dgi_f3_cpu_vorticity(void *arg, int kb, int ke);
void dgi_f3_cpu_center_force(void *arg, int kb, int ke);
void dgi_f3_cpu_apply_force(void *arg, int kb, int ke);
void dgi_f3_cpu_boundary(void *arg, int kb, int ke);

/* fluid3d_detail.c */
dg_result dgi_f3_cpu_read_detail(dg_fluid3d *f, dg_fluid3d_field field, const dg_fluid3d_detail_desc *d,
                                 const float *tile, float *out);

/* fluid3d_cpu_project.c */
void dgi_f3_cpu_divergence(void *arg, int kb, int ke);
void dgi_f3_cpu_subtract_gradient(void *arg, int kb, int ke);
void dgi_f3_cpu_solve_pressure(dg_fluid3d *f);

#endif
