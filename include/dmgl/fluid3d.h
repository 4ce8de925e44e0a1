/* DMGL fluid3d: 3D Stable Fluids (smoke and fire) on a uniform grid.
 *
 * One API, two engines with the same discretisation:
 *   - CPU engine: the reference, the engine of ES 1.1 contexts (and of
 *     context-free use, ctx == NULL), and on a machine without a GPU the
 *     fast one: cache-friendly loops, optionally two threads.
 *   - GPU engine (shader backend): every step in fragment shaders over
 *     floating-point render targets. On ES 3.x the fields are 3D textures
 *     updated slice by slice (glFramebufferTextureLayer); on ES 2.0 the
 *     slices are tiled side by side in a 2D atlas texture.
 *
 * Discretisation (Stam 1999; Fedkiw, Stam & Jensen 2001): a staggered (MAC)
 * grid of width x height x depth cells of unit size. Grid space: cell
 * (i, j, k) covers [i, i+1] x [j, j+1] x [k, k+1], its centre is at
 * (i+0.5, j+0.5, k+0.5); +Y is up (buoyancy pushes along +Y). Velocities
 * are in cells per second. Scalars (smoke density, temperature above
 * ambient, fuel) and pressure live at cell centres, velocity components on
 * the cell faces. One step:
 *   1. semi-Lagrangian advection of velocity and scalars (trilinear;
 *      optionally MacCormack with clamping),
 *   2. combustion: fuel above the ignition temperature burns into heat and
 *      smoke; dissipation of each field,
 *   3. forces: buoyancy (-alpha * density + beta * temperature) along +Y,
 *      gravity, vorticity confinement,
 *   4. obstacles: faces touching a solid cell take the solid's velocity
 *      (free slip), walls are closed unless marked open,
 *   5. projection: divergence, pressure Poisson solve (Jacobi, or multigrid
 *      V-cycles with red-black Gauss-Seidel smoothing), gradient subtraction.
 *
 * Handing fields to the volume renderers (dmgl/volume.h): read a field as
 * floats with dg_fluid3d_read(), e.g. DG_FLUID3D_DENSITY gives
 * width*height*depth floats, x fastest, then y, then z
 * (index = x + width * (y + height * z)), which is the layout a dg_volume is
 * filled from. The GPU engine's textures are also described by
 * dg_fluid3d_texture_info() for renderers that sample them directly.
 */
#ifndef DMGL_FLUID3D_H
#define DMGL_FLUID3D_H

#include "dmgl/context.h"
#include "dmgl/math.h"
#include "dmgl/mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct dg_fluid3d dg_fluid3d;

typedef enum dg_fluid3d_engine {
    DG_FLUID3D_ENGINE_AUTO = 0, /**< GPU engine on a shader context that can run it, else CPU */
    DG_FLUID3D_ENGINE_CPU,
    DG_FLUID3D_ENGINE_GPU       /**< needs a shader-backend context with float render targets */
} dg_fluid3d_engine;

/** GPU engine: how a 3D field is stored. */
typedef enum dg_fluid3d_storage {
    DG_FLUID3D_STORAGE_AUTO = 0,   /**< 3D textures where the context has them, else the atlas */
    DG_FLUID3D_STORAGE_TEXTURE_3D, /**< 3D textures, one layer rendered per draw (ES 3)        */
    DG_FLUID3D_STORAGE_ATLAS       /**< the z slices tiled in one 2D texture (ES 2.0)          */
} dg_fluid3d_storage;

typedef enum dg_fluid3d_solver {
    DG_FLUID3D_SOLVER_JACOBI = 0,  /**< default: pressure_iterations Jacobi sweeps              */
    DG_FLUID3D_SOLVER_MULTIGRID    /**< multigrid_cycles V-cycles, red-black Gauss-Seidel      */
} dg_fluid3d_solver;

typedef enum dg_fluid3d_advection {
    DG_FLUID3D_ADVECT_SEMI_LAGRANGIAN = 0, /**< default: one trilinear back-trace              */
    DG_FLUID3D_ADVECT_MACCORMACK           /**< forward + backward, error-corrected, clamped    */
} dg_fluid3d_advection;

/** Open faces of the box (bit mask); every other face is a closed wall. An
 *  open face holds pressure zero outside, so fluid may leave and enter. */
#define DG_FLUID3D_OPEN_NEG_X (1u << 0)
#define DG_FLUID3D_OPEN_POS_X (1u << 1)
#define DG_FLUID3D_OPEN_NEG_Y (1u << 2)
#define DG_FLUID3D_OPEN_POS_Y (1u << 3)
#define DG_FLUID3D_OPEN_NEG_Z (1u << 4)
#define DG_FLUID3D_OPEN_POS_Z (1u << 5)
#define DG_FLUID3D_OPEN_ALL   0x3fu

/** Simulation parameters; may change between steps (dg_fluid3d_set_params).
 *  Zero means the default named for each field. Rates are per second. */
typedef struct dg_fluid3d_params {
    dg_fluid3d_solver solver;
    int pressure_iterations;     /**< Jacobi sweeps per step, default 20, at most 10000       */
    int multigrid_cycles;        /**< V-cycles per step, default 2, at most 1000              */
    int multigrid_smooth;        /**< red-black sweeps before and after the coarse correction, default 2 */
    bool cold_start;             /**< start the solve from p = 0 (default: warm start from the last pressure) */
    dg_fluid3d_advection advection;
    float vorticity;             /**< confinement strength epsilon, default 0 (off)           */
    float buoyancy_density;      /**< alpha: smoke weighs down, default 0                     */
    float buoyancy_temperature;  /**< beta: heat lifts, default 0                             */
    dg_vec3 gravity;             /**< constant acceleration, cells/s^2, default none          */
    float velocity_dissipation;  /**< field *= 1 / (1 + rate * dt); default 0 (none)          */
    float density_dissipation;
    float temperature_dissipation; /**< cooling towards ambient (temperature 0)               */
    float fuel_dissipation;
    float burn_rate;             /**< fuel burned per second in a cell above ignition; default 0 (no fire) */
    float ignition_temperature;  /**< default 0: any cell warmer than ambient burns           */
    float burn_heat;             /**< temperature gained per unit of fuel burned, default 1   */
    float burn_smoke;            /**< smoke density gained per unit of fuel burned, default 1 */
    unsigned open_faces;         /**< DG_FLUID3D_OPEN_* mask, default 0 (closed box)          */
} dg_fluid3d_params;

typedef struct dg_fluid3d_desc {
    int width, height, depth;    /**< cells per axis, default 32 each, at least 2 (the GPU engine: up to what its textures allow) */
    dg_fluid3d_engine engine;
    dg_fluid3d_storage storage;  /**< GPU engine only */
    int threads;                 /**< CPU engine: 0 picks (2 where it pays), 1 single-threaded, at most 16 */
    dg_fluid3d_params params;
} dg_fluid3d_desc;

/** Fields that can be read or written. Scalars hold one float per cell,
 *  DG_FLUID3D_VELOCITY three (x, y, z) interpolated to the cell centre. */
typedef enum dg_fluid3d_field {
    DG_FLUID3D_DENSITY = 0,      /**< smoke                                        */
    DG_FLUID3D_TEMPERATURE,      /**< above ambient                                */
    DG_FLUID3D_FUEL,
    DG_FLUID3D_VELOCITY,         /**< write: face values become averages of the given centre values */
    DG_FLUID3D_PRESSURE,
    DG_FLUID3D_DIVERGENCE,       /**< read only: divergence of the current velocity (0 in solids) */
    DG_FLUID3D_OBSTACLE,         /**< read only: 1 in solid cells, 0 in fluid      */
    DG_FLUID3D_FIELD_COUNT
} dg_fluid3d_field;

/** An additive Gaussian source at a point: each cell gains
 *  amount * exp(-|x - position|^2 / radius^2). */
typedef struct dg_fluid3d_splat {
    dg_vec3 position;   /**< grid space */
    float radius;       /**< cells, > 0 */
    dg_vec3 velocity;   /**< cells/s added at the centre                  */
    float density;      /**< smoke added at the centre                    */
    float temperature;
    float fuel;
} dg_fluid3d_splat;

/** Divergence of the velocity over the fluid cells, in 1/s (cells/s per cell). */
typedef struct dg_fluid3d_divergence {
    float rms;
    float max_abs;
} dg_fluid3d_divergence;

typedef struct dg_fluid3d_stats {
    long steps;                  /**< steps taken                                          */
    double step_seconds;         /**< wall time of the last step on the host (GPU: to submission) */
    int pressure_work;           /**< fine-grid sweep equivalents of the last solve         */
    int solid_cells;             /**< obstacle cells in the last step                       */
} dg_fluid3d_stats;

/** GPU engine textures, for renderers that sample the fields in place. The
 *  textures include a one-cell border: interior cell (i, j, k) is texel
 *  (i+1, j+1, k+1) of a (width+2) x (height+2) x (depth+2) volume. */
typedef struct dg_fluid3d_texture_info {
    unsigned gl_name;            /**< 0 on the CPU engine                                   */
    unsigned gl_target;          /**< GL_TEXTURE_3D, or GL_TEXTURE_2D for the atlas         */
    int channel;                 /**< 0..3: which of R, G, B, A holds the field              */
    int atlas_columns;           /**< atlas: slice k+1 is tile (k+1) % columns, (k+1) / columns */
    int tile_width, tile_height; /**< atlas: texels per tile (width+2, height+2)            */
    int texture_width, texture_height, texture_depth;
} dg_fluid3d_texture_info;

/** The default desc values (what a zeroed desc means). */
DG_API dg_fluid3d_desc dg_fluid3d_desc_default(void);

/** Create a simulation. ctx may be NULL for the CPU engine. desc may be NULL
 *  for the defaults. */
DG_API dg_result dg_fluid3d_create(dg_context *ctx, const dg_fluid3d_desc *desc, dg_fluid3d **out);
/** NULL is ignored. */
DG_API void dg_fluid3d_destroy(dg_fluid3d *fluid);

DG_API dg_result dg_fluid3d_set_params(dg_fluid3d *fluid, const dg_fluid3d_params *params);
/** Current parameters with defaults filled in. */
DG_API dg_result dg_fluid3d_get_params(const dg_fluid3d *fluid, dg_fluid3d_params *out);
DG_API void dg_fluid3d_size(const dg_fluid3d *fluid, int *width, int *height, int *depth);
/** Which engine runs the simulation (never AUTO). */
DG_API dg_fluid3d_engine dg_fluid3d_get_engine(const dg_fluid3d *fluid);
/** Which storage the GPU engine uses (AUTO on the CPU engine). */
DG_API dg_fluid3d_storage dg_fluid3d_get_storage(const dg_fluid3d *fluid);
DG_API const char *dg_fluid3d_engine_name(dg_fluid3d_engine engine);

/** Advance by dt seconds (finite, > 0; no upper bound, the scheme is
 *  unconditionally stable). Mesh obstacles injected since the last step
 *  take part in it and are cleared afterwards. */
DG_API dg_result dg_fluid3d_step(dg_fluid3d *fluid, float dt);

/** Add a Gaussian source now. */
DG_API dg_result dg_fluid3d_splat(dg_fluid3d *fluid, const dg_fluid3d_splat *splat);

/** Static obstacles: solid[i] != 0 makes cell i solid (width*height*depth
 *  bytes, x fastest), moving with velocity[3*i..3*i+2] cells/s (velocity
 *  may be NULL for resting obstacles). solid == NULL removes them. */
DG_API dg_result dg_fluid3d_set_obstacles(dg_fluid3d *fluid, const uint8_t *solid, const float *velocity);

/** Voxelise a mesh as a moving obstacle for the next step. model maps
 *  object space to grid space now, prev_model one step (dt seconds) ago;
 *  every solid cell moves with the velocity (x - prev_model * model^-1 * x) / dt
 *  that the mesh's per-vertex motion implies. Cells whose centre lies
 *  inside the mesh (majority of parity votes along x, y and z, so small
 *  holes do not matter) or that a triangle passes through become solid.
 *  Several meshes may be injected before one step. */
DG_API dg_result dg_fluid3d_inject_mesh(dg_fluid3d *fluid, const dg_mesh_data *mesh,
                                        dg_mat4 prev_model, dg_mat4 model, float dt);

/** Copy a field into out (count floats available: width*height*depth for
 *  scalars, 3x that for velocity), x fastest. The GPU engine reads back. */
DG_API dg_result dg_fluid3d_read(dg_fluid3d *fluid, dg_fluid3d_field field, float *out, size_t count);
/** Replace a field (density, temperature, fuel, velocity, pressure). */
DG_API dg_result dg_fluid3d_write(dg_fluid3d *fluid, dg_fluid3d_field field, const float *data, size_t count);
/** Zero every field (obstacles stay). */
DG_API dg_result dg_fluid3d_clear(dg_fluid3d *fluid);

/** Divergence of the current velocity field (fluid cells only). */
DG_API dg_result dg_fluid3d_measure_divergence(dg_fluid3d *fluid, dg_fluid3d_divergence *out);
DG_API dg_result dg_fluid3d_get_stats(const dg_fluid3d *fluid, dg_fluid3d_stats *out);

/** GPU engine: the texture that holds field (DG_ERR_STATE on the CPU engine). */
DG_API dg_result dg_fluid3d_texture_info(const dg_fluid3d *fluid, dg_fluid3d_field field,
                                         dg_fluid3d_texture_info *out);

#ifdef __cplusplus
}
#endif
#endif
