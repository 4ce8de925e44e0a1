/* fluid2d internals: the simulation object, the engine interface both
 * engines implement, and the numerics they share. Not installed.
 *
 * The GPU engine's shaders (src/fluid/shaders/f2_*) spell out the same
 * formulas as the CPU engine (fluid2d_cpu.c); where one changes, so must
 * the other (test_fluid2d_gpu compares them). */
#ifndef DMGL_FLUID2D_INTERNAL_H
#define DMGL_FLUID2D_INTERNAL_H

#include "core/internal.h"
#include "dmgl/fluid2d.h"

#include <math.h>
#include <stddef.h>

struct dg_fluid2d;

/* Cell kinds for the pressure solve. */
enum {
    DGI_F2_FLUID = 0,
    DGI_F2_SOLID = 1,    /* obstacle: Neumann for the pressure, faces take its velocity */
    DGI_F2_DIRICHLET = 2 /* cell on an open edge: q = 0, outside air */
};

/* Inflow edges (dg_fluid2d_params.inflow): edge e is the bit index of its
 * DG_FLUID2D_OPEN_* flag (left, right, bottom, top). The velocity of the
 * edge's face along its axis (u on the left and right edges, v on the
 * bottom and top), speed along the inward normal, and exactly 0.0f (not
 * -0.0f) where the edge has no inflow, so that a box without inflows
 * computes what it did before. */
static inline float dgi_f2_inflow_face(const dg_fluid2d_params *p, int edge) {
    float s = p->inflow[edge].speed;
    if (s == 0.0f) return 0.0f;
    return (edge & 1) ? -s : s;
}
static inline bool dgi_f2_any_inflow(const dg_fluid2d_params *p) {
    for (int e = 0; e < DG_FLUID2D_EDGE_COUNT; ++e)
        if (p->inflow[e].speed != 0.0f) return true;
    return false;
}
/* Edges whose ghost cells feed back-traces that leave the box (open edges:
 * ambient air, 0; inflow edges: their density as dye in R, G, B and their
 * temperature), as a mask of edge bits, and each edge's ghost value of
 * the four scalars (R, G, B, temperature). */
unsigned dgi_f2_ghosts(const dg_fluid2d_params *p, float values[DG_FLUID2D_EDGE_COUNT][4]);
/* Refuses inflows out of range, on open edges, with smoke or heat at speed
 * 0, or not balanced in a box with no open edge (w x h cells). */
dg_result dgi_f2_check_inflow(const char *fn, const dg_fluid2d_params *p, int w, int h);

/* What an engine does (the library's ops-table pattern, see
 * docs/architecture.md): picked once at creation, dgi_fluid2d_cpu_ops or
 * dgi_fluid2d_gpu_ops; the public functions validate arguments and then
 * call these. Fields are exchanged as planar float arrays in the public
 * layout (x fastest, rows bottom to top). */
typedef struct dgi_fluid2d_ops {
    const char *name;
    void (*destroy)(struct dg_fluid2d *f);
    dg_result (*step)(struct dg_fluid2d *f, float dt);
    /* Read/write the stored fields: VELOCITY_FACES, PRESSURE, DYE,
     * TEMPERATURE, FUEL (derived fields are computed in fluid2d.c). */
    dg_result (*read)(struct dg_fluid2d *f, dg_fluid2d_field field, float *out);
    dg_result (*write)(struct dg_fluid2d *f, dg_fluid2d_field field, const float *data);
    dg_result (*clear)(struct dg_fluid2d *f);
    /* Static obstacles changed (f->static_solid / f->static_vel). */
    dg_result (*obstacles_changed)(struct dg_fluid2d *f);
    dg_result (*inject_mesh)(struct dg_fluid2d *f, const dg_mesh_data *mesh, const dg_mat4 *prev_mvp,
                             const dg_mat4 *cur_mvp, float dt);
    /* The obstacle kind of each cell for the next/last step (1 = solid). */
    dg_result (*read_solid)(struct dg_fluid2d *f, float *out);
    dg_result (*measure_divergence)(struct dg_fluid2d *f, dg_fluid2d_divergence *out);
    dg_result (*render)(struct dg_fluid2d *f, const dg_fluid2d_render_desc *desc, const int viewport[4]);
    void (*info)(const struct dg_fluid2d *f, dg_fluid2d_info *out);
} dgi_fluid2d_ops;

/* The queued splats of the next step. */
typedef struct dgi_f2_splats {
    int count;
    dg_fluid2d_splat_desc s[DG_FLUID2D_MAX_SPLATS];
} dgi_f2_splats;

struct dg_fluid2d {
    dg_context *ctx;          /* may be NULL for the CPU engine */
    const dgi_fluid2d_ops *ops;
    dg_fluid2d_engine engine_kind;
    int w, h;
    dg_fluid2d_desc desc;     /* resolved */
    dg_fluid2d_params params; /* resolved */
    dgi_f2_splats splats;
    /* Combustion of the last step, for the fuel it consumed (see step 1 in
     * the header: the fuel a cell burned is removed in the next step). */
    /* Static obstacles as given (NULL when none). */
    uint8_t *static_solid;
    float *static_vel;        /* 2 per cell, may be NULL */
    bool mesh_injected;       /* mesh obstacles are waiting for the next step */
    dg_fluid2d_stats stats;
    struct dgi_f2_light *light; /* bloom and rays targets, made at the first lit render (fluid2d_light.c) */
    void *impl;               /* engine data */
    float *snapshot;          /* dg_fluid2d_snapshot: the stored fields, for dg_context_restore */
};

/* Engines: their ops tables and creation (which sets f->ops). */
extern const dgi_fluid2d_ops dgi_fluid2d_cpu_ops, dgi_fluid2d_gpu_ops;
dg_result dgi_fluid2d_cpu_init(struct dg_fluid2d *f);
dg_result dgi_fluid2d_gpu_init(struct dg_fluid2d *f);
/* Can the GPU engine run on ctx with this storage? (reason for the error) */
dg_result dgi_fluid2d_gpu_check(dg_context *ctx, dg_fluid2d_storage storage, dg_fluid2d_storage *resolved,
                                const char *fn);

/* ---- Shared numerics ---------------------------------------------------- */

/* Dissipation factor of a rate over dt. */
static inline float dgi_f2_decay(float rate, float dt) { return 1.0f / (1.0f + rate * dt); }

/* Cell kind of (i, j) for the pressure solve, from the solid mask (may be
 * NULL) and the open edges. Out-of-range cells are walls (returned as
 * SOLID, i.e. Neumann). */
static inline int dgi_f2_kind(const uint8_t *solid, int w, int h, unsigned open, int i, int j) {
    if (i < 0 || j < 0 || i >= w || j >= h) return DGI_F2_SOLID;
    if (solid && solid[(size_t)j * (size_t)w + (size_t)i]) return DGI_F2_SOLID;
    if (((open & DG_FLUID2D_OPEN_LEFT) && i == 0) || ((open & DG_FLUID2D_OPEN_RIGHT) && i == w - 1) ||
        ((open & DG_FLUID2D_OPEN_BOTTOM) && j == 0) || ((open & DG_FLUID2D_OPEN_TOP) && j == h - 1))
        return DGI_F2_DIRICHLET;
    return DGI_F2_FLUID;
}

/* The blackbody-like emission ramp shared by both engines' renderers. */
/* Fire colour: x = t / t_white maps to DGI_F2_WHITE_KELVIN * x kelvin;
 * emission = x * dg_blackbody_rgb(kelvin) (linear, from a ramp of
 * DGI_F2_FIRE_RAMP entries made once); display = ACES fit (Narkowicz 2015)
 * then sRGB encoding; fire_color = display(emission). */
#define DGI_F2_FIRE_RAMP 17
#define DGI_F2_WHITE_KELVIN 6500.0f
const float (*dgi_f2_fire_ramp(void))[3];
dg_vec3 dgi_f2_fire_emission(float t, float t_white);
dg_vec3 dgi_f2_fire_display(dg_vec3 e);
dg_vec3 dgi_f2_fire_color(float t, float t_white);

/* Number of multigrid levels for a w x h grid and the size of level l. */
int dgi_f2_mg_levels(int w, int h);
static inline int dgi_f2_level_size(int n, int level) {
    for (int l = 0; l < level; ++l) n = (n + 1) / 2;
    return n;
}
/* RBGS sweeps on the coarsest level. */
#define DGI_F2_COARSE_SWEEPS 8

/* Resolve zeros to defaults; validate ranges. fn names the caller. */
dg_result dgi_f2_resolve_params(const dg_fluid2d_params *in, dg_fluid2d_params *out, const char *fn);

/* Fields through the engine. */
dg_result dgi_f2_read_raw(struct dg_fluid2d *f, dg_fluid2d_field field, float *out);

/* The plain C Jacobi sweep the bench measures the CPU engine against (the
 * engine's own limit): dst = (four neighbours - rhs) / 4 over the w x h
 * interior of padded (w+2) x (h+2) arrays, compiled like the engine. */
void dgi_f2_plain_sweep(float *dst, const float *src, const float *rhs, int w, int h);
/* Seconds the CPU engine takes for `sweeps` of its Jacobi sweeps on its
 * current pressure (-1 on the GPU engine); for the bench. */
double dgi_f2_cpu_sweep_seconds(struct dg_fluid2d *f, int sweeps);

/* ---- CPU rasteriser for mesh injection (fluid2d_raster.c) --------------- */

/* Rasterise mesh into a w x h grid (cell centres sampled, as GL samples
 * pixel centres): where a triangle is nearer than depth[] (cleared to +inf
 * by the caller), write depth, solid = 1 and the velocity. */
dg_result dgi_f2_raster_mesh(int w, int h, const dg_mesh_data *mesh, const dg_mat4 *prev_mvp, const dg_mat4 *cur_mvp,
                             float dt, float *depth, uint8_t *solid, float *vel);

/* ---- Threads (fluid2d_threads.c) ---------------------------------------- */

typedef struct dgi_f2_pool dgi_f2_pool;
/* Runs fn(arg, thread_index, thread_count) on thread_count threads (the
 * caller is thread 0) and returns when all are done. */
typedef void (*dgi_f2_task)(void *arg, int index, int count);
dg_result dgi_f2_pool_create(int threads, dgi_f2_pool **out);
void dgi_f2_pool_destroy(dgi_f2_pool *pool);
int dgi_f2_pool_threads(const dgi_f2_pool *pool);
void dgi_f2_pool_run(dgi_f2_pool *pool, dgi_f2_task fn, void *arg);
/* Barrier among the pool's threads inside a task. */
void dgi_f2_pool_barrier(dgi_f2_pool *pool);

#endif
