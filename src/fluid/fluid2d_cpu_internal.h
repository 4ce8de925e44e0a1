/* fluid2d CPU engine internals, shared by its three files: fluid2d_cpu.c
 * (allocation, obstacles, the step, fields, rendering),
 * fluid2d_cpu_advect.c (steps 1 and 3: velocity, fuel, scalars) and
 * fluid2d_cpu_project.c (step 2: divergence, Jacobi, multigrid, gradient).
 * The sampling helpers are static inline so that the loops of each file
 * keep them inlined as they were in one translation unit. Not installed. */
#ifndef DMGL_FLUID2D_CPU_INTERNAL_H
#define DMGL_FLUID2D_CPU_INTERNAL_H

#include "core/util.h"
#include "fluid/fluid2d_internal.h"
#include "dmgl/texture.h"

#include <stdint.h>
#include <stdlib.h>

#define MAX_LEVELS 16

typedef struct level {
    int w, h, P;          /* size and padded stride (w + 2) */
    uint8_t *kind;        /* w*h                            */
    uint8_t *nb;          /* w*h: bit k set = neighbour k (L,R,B,T) takes part (not Neumann) */
    float *inv_cnt;       /* w*h: 1 / number of such neighbours (0 when none or not fluid) */
    float *e, *rhs;       /* padded (w+2)*(h+2); level 0 uses the engine's q and div */
} level;

typedef struct cpu_f2 {
    int w, h, P;
    size_t n, np;         /* cells, padded cells */
    float *u, *v, *fuel, *sc[4];
    float *u2, *v2, *fuel2, *sc2[4];
    float *uh, *vh, *fh, *sh[4];   /* MacCormack predictions (allocated on demand) */
    float *q, *qn, *div;           /* padded */
    /* Obstacles of the current step. */
    uint8_t *solid;
    float *ox, *oy;
    bool any_solid;
    int solid_count;
    uint8_t *kind;
    float *jm[5];                  /* obstacle Jacobi: masks of L,R,B,T neighbours (1 = Neumann), fluid */
    float *gu, *gv;                /* faces corrected by the gradient (1/0), obstacle/open path */
    bool simple;                   /* closed box without solids: the fast loops */
    bool mesh_in_kinds;            /* the solids include the last step's meshes */
    /* Mesh injection for the next step. */
    float *mdepth, *mvel;
    uint8_t *msolid;
    /* Vorticity confinement. */
    float *wc, *fcx, *fcy;
    /* Multigrid hierarchy (levels[0] aliases q/div). */
    int levels;
    level lv[MAX_LEVELS];
    bool mg_ready;
    /* Rendering. */
    dg_texture *tex;
    dg_filter tex_filter;
    uint8_t *rgba;
    dgi_f2_pool *pool;
    int threads;
    float *rowbuf[16];             /* per thread: ROW_FLOATS * w scratch for the row loops */
    float *zero_row;               /* w zeros: the faces of a closed bottom wall */
    float *inflow_row;             /* w faces of an inflow bottom edge (its speed) */
    size_t host_bytes;
} cpu_f2;

#define ROW_FLOATS 8

#define CPU(f) ((cpu_f2 *)(f)->impl)

/* min/max that compile to single instructions (libm's fminf/fmaxf are
 * calls); dgi_clampf (core/util.h) is built the same way, so the loops
 * stay vectorisable. */
static inline float minf(float a, float b) { return a < b ? a : b; }
static inline float maxf(float a, float b) { return a > b ? a : b; }

/* Which coordinate of a face field has a zero wall face below sample 0:
 * the u field in x behind a closed left wall, v in y behind a closed
 * bottom wall. Samples between the wall (index -1) and sample 0 are
 * interpolated towards zero. */
enum { WALL_NONE = 0, WALL_X = 1, WALL_Y = 2 };
static inline float wall_factor(int wall, float x, float y) {
    if (wall == WALL_X) return dgi_clampf(1.0f + x, 0.0f, 1.0f);
    if (wall == WALL_Y) return dgi_clampf(1.0f + y, 0.0f, 1.0f);
    return 1.0f;
}

/* Bilinear sample of a w x h array at index-space (x, y) (sample (i, j) at
 * (i, j)), coordinates clamped to the samples: what GL's LINEAR filter
 * with CLAMP_TO_EDGE does at texel coordinate (x + 0.5, y + 0.5). */
static inline float bil(const float *a, int w, int h, float x, float y) {
    x = dgi_clampf(x, 0.0f, (float)(w - 1));
    y = dgi_clampf(y, 0.0f, (float)(h - 1));
    /* i0 <= w - 2 so that i0 + 1 is always a sample (fx = 1 at the edge). */
    int i0 = (int)x, j0 = (int)y;
    i0 = i0 < w - 2 ? i0 : w - 2;
    j0 = j0 < h - 2 ? j0 : h - 2;
    float fx = x - (float)i0, fy = y - (float)j0;
    const float *r0 = a + (size_t)j0 * (size_t)w + i0, *r1 = r0 + w;
    float a0 = r0[0] + fx * (r0[1] - r0[0]);
    float a1 = r1[0] + fx * (r1[1] - r1[0]);
    return a0 + fy * (a1 - a0);
}

static inline float bil_face(const float *a, int w, int h, float x, float y, int wall) {
    return bil(a, w, h, x, y) * wall_factor(wall, x, y);
}
/* As bil_face, with the wall face moving at g (an inflow edge's speed):
 * samples between it and sample 0 are interpolated towards g. */
static inline float bil_face_g(const float *a, int w, int h, float x, float y, int wall, float g) {
    if (g == 0.0f) return bil_face(a, w, h, x, y, wall);
    return g + wall_factor(wall, x, y) * (bil(a, w, h, x, y) - g);
}

/* Bilinear weights and corner indices, shared by several arrays. */
typedef struct bw {
    size_t k00, k10, k01, k11;
    float fx, fy;
} bw;

static inline bw bil_weights(int w, int h, float x, float y) {
    bw b;
    x = dgi_clampf(x, 0.0f, (float)(w - 1));
    y = dgi_clampf(y, 0.0f, (float)(h - 1));
    int i0 = (int)x, j0 = (int)y;
    i0 = i0 < w - 2 ? i0 : w - 2;
    j0 = j0 < h - 2 ? j0 : h - 2;
    b.fx = x - (float)i0;
    b.fy = y - (float)j0;
    b.k00 = (size_t)j0 * (size_t)w + (size_t)i0;
    b.k10 = b.k00 + 1;
    b.k01 = b.k00 + (size_t)w;
    b.k11 = b.k01 + 1;
    return b;
}

static inline float bil_at(const float *a, const bw *b) {
    float a0 = a[b->k00] + b->fx * (a[b->k10] - a[b->k00]);
    float a1 = a[b->k01] + b->fx * (a[b->k11] - a[b->k01]);
    return a0 + b->fy * (a1 - a0);
}

static inline void minmax4(const float *a, const bw *b, float *mn, float *mx) {
    float x0 = a[b->k00], x1 = a[b->k10], x2 = a[b->k01], x3 = a[b->k11];
    *mn = minf(minf(x0, x1), minf(x2, x3));
    *mx = maxf(maxf(x0, x1), maxf(x2, x3));
}

/* The staggered velocity where it is not stored: means of the nearest
 * faces. The faces of a closed left or bottom wall (not stored) are zero,
 * or g on an inflow edge (g is 0.0f otherwise); beyond the other edges and
 * open edges indices are clamped to the grid. wl / wb: the left / bottom
 * edge is a closed wall. */
static inline float v_at_uface(const float *v, int w, int i, int j, bool wb, float g) {
    const float *r1 = v + (size_t)j * (size_t)w;
    int i1 = i + 1 < w ? i + 1 : i;
    float below = j > 0 ? r1[i - w] + r1[i1 - w] : (wb ? g + g : r1[i] + r1[i1]);
    return 0.25f * (below + (r1[i] + r1[i1]));
}
static inline float u_at_vface(const float *u, int w, int h, int i, int j, bool wl, float g) {
    const float *r0 = u + (size_t)j * (size_t)w, *r1 = j + 1 < h ? r0 + w : r0;
    float left = i > 0 ? r0[i - 1] + r1[i - 1] : (wl ? g + g : r0[0] + r1[0]);
    return 0.25f * (left + (r0[i] + r1[i]));
}
static inline float u_at_centre(const float *u, int w, int i, int j, bool wl, float g) {
    const float *r = u + (size_t)j * (size_t)w;
    return 0.5f * ((i > 0 ? r[i - 1] : (wl ? g : r[0])) + r[i]);
}
static inline float v_at_centre(const float *v, int w, int i, int j, bool wb, float g) {
    const float *r = v + (size_t)j * (size_t)w;
    return 0.5f * ((j > 0 ? r[i - w] : (wb ? g : r[i])) + r[i]);
}

/* Allocation that counts the engine's host bytes. */
static inline float *falloc(cpu_f2 *c, size_t count) {
    float *p = dgi_calloc(count, sizeof(float));
    if (p) c->host_bytes += count * sizeof(float);
    return p;
}

static inline uint8_t *balloc(cpu_f2 *c, size_t count) {
    uint8_t *p = dgi_calloc(count, 1);
    if (p) c->host_bytes += count;
    return p;
}

typedef struct step_ctx {
    dg_fluid2d *f;
    cpu_f2 *c;
    float dt;
    float kv, kd, kt, kf;
    bool maccormack;
    bool vort;
    bool wl, wb;     /* closed left / bottom wall (their faces are zero, or an inflow's speed) */
    float gl, gr, gb, gt; /* face velocity of the left, right, bottom, top edge when closed (dgi_f2_inflow_face) */
    bool inflow;     /* some edge is an inflow */
    unsigned ghosts; /* scalars: edges whose ghosts feed back-traces (dgi_f2_ghosts) */
    float ghost[DG_FLUID2D_EDGE_COUNT][4];
    int iterations;
} step_ctx;

static inline void rows_of(int h, int index, int count, int *j0, int *j1) {
    *j0 = (int)((long)h * index / count);
    *j1 = (int)((long)h * (index + 1) / count);
}

/* Step 1 and 3 (fluid2d_cpu_advect.c); tasks run through dgi_f2_pool_run. */
void dgi_f2_cpu_vorticity_task(void *arg, int index, int count);
void dgi_f2_cpu_predict_vel_task(void *arg, int index, int count);
void dgi_f2_cpu_velocity_task(void *arg, int index, int count);
void dgi_f2_cpu_apply_velocity_splats(dg_fluid2d *f);
void dgi_f2_cpu_predict_scalar_task(void *arg, int index, int count);
void dgi_f2_cpu_scalar_task(void *arg, int index, int count);
void dgi_f2_cpu_apply_scalar_splats(dg_fluid2d *f);
void dgi_f2_cpu_combustion(dg_fluid2d *f, float dt);

/* Step 2 (fluid2d_cpu_project.c). */
void dgi_f2_cpu_divergence_task(void *arg, int index, int count);
dg_result dgi_f2_cpu_solve_pressure(dg_fluid2d *f);
void dgi_f2_cpu_gradient_task(void *arg, int index, int count);

#endif
