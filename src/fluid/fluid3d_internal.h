/* fluid3d internals: the simulation object and the engine interface. */
#ifndef DMGL_FLUID3D_INTERNAL_H
#define DMGL_FLUID3D_INTERNAL_H

#include "core/internal.h"

#include <math.h>
#include "dmgl/fluid3d.h"

/* What an engine does (the library's ops-table pattern, see
 * docs/architecture.md): picked once at creation, dgi_fluid3d_cpu_ops or
 * dgi_fluid3d_gpu_ops. */
typedef struct dgi_fluid3d_ops {
    void (*destroy)(dg_fluid3d *f);
    /* Obstacles changed: solid (interior cells, 1 = solid) and velocity
     * (3 floats per interior cell) are the combined static + mesh sets. */
    dg_result (*set_obstacles)(dg_fluid3d *f, const uint8_t *solid, const float *velocity);
    dg_result (*step)(dg_fluid3d *f, float dt);
    dg_result (*splat)(dg_fluid3d *f, const dg_fluid3d_splat_desc *s); /* apply now */
    dg_result (*read)(dg_fluid3d *f, dg_fluid3d_field field, float *out);
    dg_result (*write)(dg_fluid3d *f, dg_fluid3d_field field, const float *data);
    dg_result (*clear)(dg_fluid3d *f);
    dg_result (*divergence)(dg_fluid3d *f, dg_fluid3d_divergence *out);
    dg_result (*texture_info)(const dg_fluid3d *f, dg_fluid3d_field field, dg_fluid3d_texture_info *out);
    void (*info)(const dg_fluid3d *f, dg_fluid3d_info *out); /* engine part of the info */
    /* The detail field (dg_fluid3d_read_detail; desc resolved) with the noise
     * tile of dgi_fluid3d_detail_tile. */
    dg_result (*read_detail)(dg_fluid3d *f, dg_fluid3d_field field, const dg_fluid3d_detail_desc *d, const float *tile,
                             float *out);
} dgi_fluid3d_ops;

/* The detail noise: a periodic tile of DGI_F3_DETAIL_TILE_CELLS cells
 * (factor * that fine cells) per axis, 3 floats per fine cell (x fastest):
 * the curl of a vector potential on a lattice of one cell, smoothly
 * interpolated, in cells per unit, with unit RMS. */
#define DGI_F3_DETAIL_TILE_CELLS 8
void dgi_fluid3d_detail_tile(int factor, float phase, float *tile);
/* The cells' detail amplitude a (dg_fluid3d_detail_desc) from the centred
 * velocity at the cell and its six neighbours (edges clamped). */
static inline float dgi_fluid3d_detail_amp(const float c[3], float nb[6][3], float strength) {
    float m[3] = {c[0], c[1], c[2]};
    for (int k = 0; k < 6; k++)
        for (int a = 0; a < 3; a++) m[a] += nb[k][a];
    float e = 0.0f;
    for (int a = 0; a < 3; a++) {
        float d = c[a] - m[a] * (1.0f / 7.0f);
        e += d * d;
    }
    float amp = strength * sqrtf(e);
    return amp < 1.0f ? amp : 1.0f;
}

struct dg_fluid3d {
    dg_context *ctx;
    int nx, ny, nz;
    size_t cells;                 /* nx * ny * nz */
    dg_fluid3d_engine engine;
    dg_fluid3d_storage storage;
    dg_fluid3d_format format;
    int threads;
    dg_fluid3d_params params;     /* defaults resolved */
    dg_fluid3d_stats stats;
    const dgi_fluid3d_ops *ops;
    void *impl;
    dg_fluid3d_splat_desc splats[DG_FLUID3D_MAX_SPLATS];
    int splat_count;

    /* Obstacles kept on the host for both engines: static ones from
     * dg_fluid3d_set_obstacles, mesh ones injected for the next step. */
    uint8_t *static_solid;        /* NULL when none */
    float *static_velocity;
    uint8_t *mesh_solid;          /* NULL until the first injection */
    float *mesh_velocity;
    bool mesh_any;                /* mesh obstacles pending for the next step */
    bool mesh_in_engine;          /* the engine holds mesh obstacles from the last step */
    bool obstacles_dirty;
    uint8_t *combined_solid;      /* scratch for the engine upload */
    float *combined_velocity;
    float *snapshot;              /* dg_fluid3d_snapshot: the stored fields, for dg_context_restore */
};

/* Parameters with zero fields replaced by their defaults. */
dg_fluid3d_params dgi_fluid3d_resolve_params(const dg_fluid3d_params *in);

/* Boundary kinds (dmgl/fluid_boundary.h), shared by both engines. Face f
 * is the bit index of its DG_FLUID3D_OPEN_* flag: axis f / 2, low side
 * when f is even. */
static inline bool dgi_fluid3d_is_inflow(const dg_fluid3d_params *p, int face) {
    return p->inflow[face].speed != 0.0f;
}
/* Faces whose ghost cells feed back-traces that leave the box (open
 * faces: ambient air, 0; inflow faces: their density and temperature),
 * as a mask of face bits, and the ghost value of each face's scalars. */
unsigned dgi_fluid3d_ghosts(const dg_fluid3d_params *p, float values[DG_FLUID3D_FACE_COUNT][4]);
/* The velocity the ghost cells of an inflow face move with (speed along
 * the inward normal; zero for other faces). */
void dgi_fluid3d_inflow_velocity(const dg_fluid3d_params *p, int face, float v[3]);
/* The boundary conditions changed since the engine built its walls. */
bool dgi_fluid3d_boundary_differs(const dg_fluid3d_params *a, const dg_fluid3d_params *b);

/* The mass-conserving correction's factors for smoke (sd) and fuel (sf),
 * both engines: the expected totals after the step,
 *     density: kd (before - flux_density + burn_smoke * burned),
 *     fuel:    kf (before - flux_fuel - burned),
 * over the advected totals (1 where a total is 0; within [1/4, 4], so a
 * step can never blow a field up). */
void dgi_fluid3d_mass_scale(const dg_fluid3d_params *p, float dt, double density_before, double fuel_before,
                            double flux_density, double flux_fuel, double density_after, double fuel_after,
                            double burned, float *sd, float *sf);

/* Engines. */
extern const dgi_fluid3d_ops dgi_fluid3d_cpu_ops, dgi_fluid3d_gpu_ops;

/* Multigrid, both engines: coarse cell flags from the fine level's (padded
 * arrays, strides sx and sxy, interior n cells per axis): a coarse cell is
 * fluid (1) when any of its up to eight children is. */
void dgi_f3_coarse_flags(const float *fine, long fsx, long fsxy, const int fine_n[3], float *coarse, long csx, long csxy,
                         const int coarse_n[3]);
dg_result dgi_fluid3d_cpu_create(dg_fluid3d *f);
dg_result dgi_fluid3d_gpu_create(dg_fluid3d *f);
dg_result dgi_f3_gpu_read_detail(dg_fluid3d *f, dg_fluid3d_field field, const dg_fluid3d_detail_desc *d,
                                 const float *tile, float *out);
/* GPU engine, 3D textures: layers written per draw for simulations created
 * from now on (0: as many as the context has colour attachments, up to 8;
 * the bench compares 1). */
extern int dgi_f3_gpu_layers_per_draw;
/* Can the GPU engine hold this grid on ctx with this storage and format?
 * Resolves AUTO storage and format. Returns DG_ERR_UNSUPPORTED (with a message) when
 * the context cannot run the GPU engine at all. */
dg_result dgi_fluid3d_gpu_check(dg_context *ctx, int nx, int ny, int nz, dg_fluid3d_storage *storage,
                                dg_fluid3d_format *format);

/* Voxelise mesh (object space) under model (object -> grid) into solid /
 * velocity (interior cells, x fastest), ORing into what is there. Velocity
 * per vertex is (model*v - prev*v) / dt; interior cells use the affine map
 * prev * model^-1. Returns the number of cells marked, or -1 (error raised). */
long dgi_fluid3d_voxelize(const dg_mesh_data *mesh, dg_mat4 prev_model, dg_mat4 model, float dt,
                          int nx, int ny, int nz, uint8_t *solid, float *velocity);

#endif
