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
 *   0. the queued splats are added,
 *   1. semi-Lagrangian advection of velocity and scalars by the velocity
 *      of the last step (trilinear; optionally MacCormack with clamping),
 *   2. combustion: fuel in a cell hotter than the ignition temperature
 *      burns at burn_rate into heat and smoke; dissipation of each field,
 *   3. forces on the advected state: buoyancy (beta * temperature - alpha *
 *      density) along +Y, gravity, vorticity confinement,
 *   4. obstacles: faces touching a solid cell take the solid's velocity
 *      (free slip), walls are closed unless marked open,
 *   5. projection: divergence
 *          div(i,j,k) = u(i+1) - u(i) + v(j+1) - v(j) + w(k+1) - w(k),
 *      pressure Poisson solve (Jacobi warm-started from the last pressure,
 *      or multigrid V-cycles with red-black Gauss-Seidel smoothing,
 *      optionally adaptive), gradient subtraction. Pressure is stored
 *      premultiplied by dt (q = p dt / rho, laplacian(q) = div, u -= grad q),
 *      so the 7-point operator is exactly the divergence of the gradient and
 *      a converged solve leaves zero discrete divergence.
 *
 * Handing fields to the volume renderers (dmgl/volume.h): a dg_volume of
 * the same dimensions has the same layout (x fastest, then y, then z), so
 *     dg_fluid3d_read(fluid, DG_FLUID3D_DENSITY, dg_volume_density(vol), n);
 *     dg_fluid3d_read(fluid, DG_FLUID3D_TEMPERATURE, dg_volume_temperature(vol), n);
 *     dg_volume_touch(vol);
 * with n = width * height * depth hands a frame over (the GPU engine reads
 * back). The GPU engine's textures are also described by
 * dg_fluid3d_get_texture() for renderers that sample them in place.
 */
#ifndef DMGL_FLUID3D_H
#define DMGL_FLUID3D_H

#include "dmgl/context.h"
#include "dmgl/fluid_boundary.h"
#include "dmgl/math.h"
#include "dmgl/mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct dg_fluid3d dg_fluid3d;

/** Largest grid side, and most cells, a simulation may have (the GPU engine
 *  is further limited by its context's texture sizes). */
#define DG_FLUID3D_MAX_SIZE 32768
#define DG_FLUID3D_MAX_CELLS (256 * 256 * 256)
/** Splats queued between two steps, at most. */
#define DG_FLUID3D_MAX_SPLATS 16

/* Ranges the API accepts, the same as fluid2d's (beyond them a call fails
 * with DG_ERR_INVALID_ARGUMENT and changes nothing). Inside them one step
 * gives finite fields, and the GPU engine agrees with the CPU engine (the
 * reference) to the storage's precision (half floats hold at most 65504). */
#define DG_FLUID3D_MAX_DT 1000.0f            /**< seconds per step: 0 < dt <= this           */
#define DG_FLUID3D_SPLAT_RADIUS_MIN 0.01f    /**< cells                                       */
#define DG_FLUID3D_SPLAT_RADIUS_MAX 10000.0f /**< cells                                       */
#define DG_FLUID3D_MAX_COORD 1e6f            /**< |splat position| in cells                   */
#define DG_FLUID3D_MAX_AMOUNT 1e8f           /**< |splat velocity, density, temperature, fuel| */
#define DG_FLUID3D_MAX_FORCE 1e4f            /**< vorticity, |buoyancy_*|, |gravity.*|        */
#define DG_FLUID3D_MAX_VALUE 1e12f           /**< |each value given to dg_fluid3d_write| (as fluid2d) */

typedef enum dg_fluid3d_engine {
    DG_FLUID3D_ENGINE_AUTO = 0, /**< GPU engine on a shader context that can run it, else CPU */
    DG_FLUID3D_ENGINE_CPU,
    DG_FLUID3D_ENGINE_GPU       /**< needs a shader-backend context with float or half-float
                                     render targets; DG_ERR_UNSUPPORTED otherwise */
} dg_fluid3d_engine;

/** GPU engine: how a 3D field is laid out in textures. */
typedef enum dg_fluid3d_storage {
    DG_FLUID3D_STORAGE_AUTO = 0,   /**< the atlas where it fits the 2D texture size (one draw per
                                        pass), else 3D textures (ES 3)                          */
    DG_FLUID3D_STORAGE_TEXTURE_3D, /**< 3D textures, up to 8 layers rendered per draw (ES 3, MRT) */
    DG_FLUID3D_STORAGE_ATLAS       /**< the z slices tiled in one 2D texture (ES 2.0 and up)   */
} dg_fluid3d_storage;

/** GPU engine: texel format of the fields. */
typedef enum dg_fluid3d_format {
    DG_FLUID3D_FORMAT_AUTO = 0,    /**< RGBA32F where renderable, else RGBA16F                 */
    DG_FLUID3D_FORMAT_FLOAT32,
    DG_FLUID3D_FORMAT_HALF         /**< RGBA16F (ES 3, or ES 2.0 half-float extensions)        */
} dg_fluid3d_format;

typedef enum dg_fluid3d_pressure {
    DG_FLUID3D_PRESSURE_JACOBI = 0, /**< default: `iterations` Jacobi sweeps, warm start        */
    DG_FLUID3D_PRESSURE_MULTIGRID   /**< `iterations` V-cycles, red-black Gauss-Seidel smoothing */
} dg_fluid3d_pressure;

/** Adaptive pressure solve: iterate (in blocks of check_interval
 *  iterations) until the target is met or `iterations` is reached. */
typedef enum dg_fluid3d_adaptive {
    DG_FLUID3D_ADAPTIVE_OFF = 0,
    DG_FLUID3D_ADAPTIVE_DIVERGENCE, /**< until max |div| <= divergence_target (GPU: a read-back per block) */
    DG_FLUID3D_ADAPTIVE_TIME        /**< until time_budget_ms of solve time is spent (GPU: a glFinish per block) */
} dg_fluid3d_adaptive;

typedef enum dg_fluid3d_advection {
    DG_FLUID3D_ADVECT_SEMI_LAGRANGIAN = 0, /**< default: one trilinear back-trace              */
    DG_FLUID3D_ADVECT_MACCORMACK           /**< forward + backward, error-corrected, clamped   */
} dg_fluid3d_advection;

/** Open faces of the box (bit mask); every other face is a closed wall. An
 *  open face holds pressure zero outside, so fluid may leave and enter. */
#define DG_FLUID3D_OPEN_NEG_X (1u << 0)
#define DG_FLUID3D_OPEN_POS_X (1u << 1)
#define DG_FLUID3D_OPEN_NEG_Y (1u << 2) /**< the floor   */
#define DG_FLUID3D_OPEN_POS_Y (1u << 3) /**< the ceiling */
#define DG_FLUID3D_OPEN_NEG_Z (1u << 4)
#define DG_FLUID3D_OPEN_POS_Z (1u << 5)
#define DG_FLUID3D_OPEN_ALL   0x3fu
/** Index of a face in dg_fluid3d_params.inflow: the bit index of its
 *  DG_FLUID3D_OPEN_* flag (-x, +x, -y, +y, -z, +z). */
#define DG_FLUID3D_FACE_COUNT 6

/** Simulation parameters; may change between steps (dg_fluid3d_set_params).
 *  Zero means the default named for each field. Rates are per second;
 *  dissipation multiplies a field by 1 / (1 + rate * dt) each step. */
typedef struct dg_fluid3d_params {
    /* Pressure solve. */
    dg_fluid3d_pressure pressure;
    int iterations;              /**< Jacobi sweeps (default 20) or V-cycles (default 2) per step;
                                      the cap in adaptive modes (default 500 sweeps / 20 cycles); at most 100000 */
    int multigrid_smooth;        /**< red-black sweeps before and after each coarse correction, default 2 */
    bool cold_start;             /**< start each solve from q = 0 (default: warm start from the last pressure) */
    dg_fluid3d_adaptive adaptive;
    float divergence_target;     /**< ADAPTIVE_DIVERGENCE: max |div| in 1/s, default 0.01             */
    float time_budget_ms;        /**< ADAPTIVE_TIME: default 2 ms                                     */
    int check_interval;          /**< adaptive: iterations between checks, default 10 sweeps / 1 cycle */
    /* Transport. */
    dg_fluid3d_advection advection;
    float velocity_dissipation;  /**< default 0 (none) */
    float density_dissipation;
    float temperature_dissipation; /**< cooling towards ambient (temperature 0) */
    float fuel_dissipation;
    /* Forces. */
    float vorticity;             /**< confinement strength epsilon (cells), default 0 (off)          */
    float buoyancy_temperature;  /**< beta: upward acceleration per unit temperature, cells/s^2      */
    float buoyancy_density;      /**< alpha: downward acceleration per unit smoke density            */
    dg_vec3 gravity;             /**< constant acceleration, cells/s^2, default none                 */
    /* Fire: fuel in a cell hotter than ignition_temperature burns. */
    float burn_rate;             /**< fuel burned per second in a burning cell; default 0 (no fire)  */
    float ignition_temperature;  /**< default 0: any cell warmer than ambient burns                  */
    float burn_heat;             /**< temperature gained per unit of fuel burned, default 1          */
    float burn_smoke;            /**< smoke density gained per unit of fuel burned, default 1        */
    /* Boundaries. */
    unsigned open_faces;         /**< DG_FLUID3D_OPEN_* mask, default 0 (closed box)                 */
    /** Inflow faces (dmgl/fluid_boundary.h), indexed as the open bits: the
     *  normal velocity on the face is speed into the box, and a back-trace
     *  that leaves the box through it reads the given density and
     *  temperature (no fuel). Default all zero (none). */
    dg_fluid_inflow inflow[DG_FLUID3D_FACE_COUNT];
    /** Mass-conserving correction of the smoke and fuel after advection,
     *  default false. Semi-Lagrangian and MacCormack advection do not
     *  conserve mass: where the flow meets a wall (a plume under a closed
     *  ceiling) the back-traces of neighbouring cells crowd into the same
     *  smoke, and a closed 24^3 box with a hot plume gains 70 % over what
     *  was emitted (docs/guide/volume.md). With the correction, each step
     *  scales the advected smoke (and fuel) by one factor so that their
     *  totals equal the totals before the step, minus the upwind flux out
     *  through open faces, plus the flux in through inflow faces, plus the
     *  smoke made by burning (minus the fuel burned), dissipated as the
     *  cells are. The factor is global, so the smoke's shape is the
     *  scheme's. GPU engine: one more pass that sums columns of the grid and
     *  a read-back of width x height texels per step, and one scaling pass. */
    bool conserve_mass;
} dg_fluid3d_params;

typedef struct dg_fluid3d_desc {
    int width, height, depth;    /**< cells per axis, default 32 each, at least 2 (GPU: within the
                                      context's 3D texture size, or atlas within the 2D texture size) */
    dg_fluid3d_engine engine;
    dg_fluid3d_storage storage;  /**< GPU engine only */
    dg_fluid3d_format format;    /**< GPU engine only */
    int threads;                 /**< CPU engine: 0 picks (2 where it pays), 1 single-threaded, at most 16 */
    dg_fluid3d_params params;
} dg_fluid3d_desc;

/** Fields that can be read or written, one or more floats per cell, x
 *  fastest, then y, then z (index = x + width * (y + height * z)). */
typedef enum dg_fluid3d_field {
    DG_FLUID3D_VELOCITY = 0,     /**< 3 floats: (u, v, w) interpolated to the cell centre;
                                      write: face values become averages of the given centre values */
    DG_FLUID3D_VELOCITY_FACES,   /**< 3 floats: u on the +x face, v on the +y face, w on the +z face
                                      (the stored values)                                             */
    DG_FLUID3D_PRESSURE,         /**< 1 float: q = p dt / rho                              */
    DG_FLUID3D_DENSITY,          /**< 1 float: smoke                                       */
    DG_FLUID3D_TEMPERATURE,      /**< 1 float: above ambient                               */
    DG_FLUID3D_FUEL,             /**< 1 float                                              */
    DG_FLUID3D_DIVERGENCE,       /**< read only, 1 float: of the current velocity (0 in solids) */
    DG_FLUID3D_VORTICITY,        /**< read only, 3 floats: curl of the centred velocity    */
    DG_FLUID3D_OBSTACLE,         /**< read only, 1 float: 1 in solid cells, 0 in fluid     */
    DG_FLUID3D_FIELD_COUNT
} dg_fluid3d_field;

/** Floats per cell of a field (0 for an unknown field). */
DG_API int dg_fluid3d_field_components(dg_fluid3d_field field);

/** An additive Gaussian source, applied at the start of the next step: each
 *  value gains amount * exp(-|x - position|^2 / radius^2). */
typedef struct dg_fluid3d_splat {
    dg_vec3 position;            /**< grid space                                   */
    float radius;                /**< cells, DG_FLUID3D_SPLAT_RADIUS_MIN..MAX      */
    dg_vec3 velocity;            /**< cells/s added at the centre                  */
    float density;               /**< smoke added at the centre                    */
    float temperature;
    float fuel;
} dg_fluid3d_splat_desc;

/** Divergence of the velocity over the fluid cells, in 1/s. */
typedef struct dg_fluid3d_divergence {
    float rms;                   /**< sqrt(mean of div^2): the "L2" norm per cell  */
    float max_abs;
} dg_fluid3d_divergence;

typedef struct dg_fluid3d_stats {
    long steps;                  /**< steps taken                                          */
    double step_seconds;         /**< host wall time of the last step (GPU: to submission) */
    double pressure_seconds;     /**< of which the pressure solve (GPU: to submission)      */
    int iterations;              /**< Jacobi sweeps or V-cycles of the last solve           */
    int pressure_work;           /**< fine-grid sweep equivalents of the last solve         */
    int passes;                  /**< GPU: draws (slices x passes) of the last step (0 on CPU) */
    int solid_cells;             /**< obstacle cells in the last step                       */
} dg_fluid3d_stats;

typedef struct dg_fluid3d_info {
    dg_fluid3d_engine engine;    /**< never AUTO                                       */
    dg_fluid3d_storage storage;  /**< GPU: TEXTURE_3D or ATLAS; CPU: AUTO             */
    dg_fluid3d_format format;    /**< GPU: FLOAT32 or HALF; CPU: FLOAT32              */
    int width, height, depth;
    int threads;                 /**< CPU engine threads (1 on the GPU engine)          */
    size_t texture_bytes;        /**< GPU: simulation textures                          */
    size_t host_bytes;           /**< CPU engine field arrays                           */
    size_t minimal_bytes;        /**< the fields' values stored once at the storage's precision */
    char path[96];               /**< e.g. "gpu es3 texture3d rgba32f", "cpu 2 threads" */
} dg_fluid3d_info;

/** GPU engine textures, for renderers that sample the fields in place. The
 *  textures include a one-cell border: interior cell (i, j, k) is texel
 *  (i+1, j+1, k+1) of a (width+2) x (height+2) x (depth+2) volume; in the
 *  atlas, slice s = k+1 is the tile at column s % atlas_columns, row
 *  s / atlas_columns, each tile_width x tile_height texels. Scalars sit at
 *  the cell centres; the velocity texture holds (u, v, w) of each cell's
 *  low faces (texel (i+1, j+1, k+1): u at x = i, v at y = j, w at z = k).
 *  Sample with texelFetch / NEAREST: the border and the tiles make linear
 *  filtering across slices wrong. The names change as the engine ping-pongs:
 *  ask again after each step. */
typedef struct dg_fluid3d_texture_info {
    unsigned gl_name;
    unsigned gl_target;          /**< GL_TEXTURE_3D, or GL_TEXTURE_2D for the atlas         */
    int channel;                 /**< 0..3: which of R, G, B, A holds the (first) component */
    int atlas_columns;
    int tile_width, tile_height;
    int texture_width, texture_height, texture_depth;
} dg_fluid3d_texture_info;

/** Render-time detail finer than the grid (Kim et al. 2008, "Wavelet
 *  Turbulence for Fluid Simulation", in its render-time form): a scalar
 *  field at factor x the resolution on each axis, made from the simulated
 *  one by displacing its trilinear upsampling with band-limited,
 *  divergence-free noise scaled by the local unresolved energy:
 *      fine(x) = S(x - a(x) n(x)),
 *  S the trilinear sample of the field, n a curl noise of unit RMS whose
 *  lattice is one cell (so its energy lies between the grid's Nyquist
 *  wavenumber and the fine grid's), tiled every 8 cells, and
 *      a = min(1 cell, strength * |u - mean of u over the cell and its six neighbours|),
 *  the speed of the velocity's finest resolved band (Kim's estimate of the
 *  energy cascading below the grid), trilinear between cell centres. Where
 *  the flow is smooth there is no detail; a still field is only upsampled.
 *  Zero means the default named for each field. */
typedef struct dg_fluid3d_detail_desc {
    int factor;                  /**< fine cells per cell per axis, 2 (default) to 4          */
    float strength;              /**< seconds, default 0.25; at most 100                      */
    float phase;                 /**< the noise's phase (e.g. the simulated time); the pattern
                                      changes smoothly with it, one new pattern per unit      */
} dg_fluid3d_detail_desc;

/** The detail field of DENSITY, TEMPERATURE or FUEL into out (count floats
 *  available, at least factor^3 * width * height * depth), x fastest over
 *  (factor * width) x (factor * height) x (factor * depth); desc may be NULL
 *  for the defaults. A dg_volume of those dimensions takes it as the
 *  fields of dg_fluid3d_read do. The GPU engine renders it slice by slice
 *  (four slices per draw) and reads it back. */
DG_API dg_result dg_fluid3d_read_detail(dg_fluid3d *fluid, dg_fluid3d_field field, const dg_fluid3d_detail_desc *desc,
                                        float *out, size_t count);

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
DG_API dg_result dg_fluid3d_get_info(const dg_fluid3d *fluid, dg_fluid3d_info *out);
DG_API void dg_fluid3d_size(const dg_fluid3d *fluid, int *width, int *height, int *depth);
/** Which engine runs the simulation (never AUTO). */
DG_API dg_fluid3d_engine dg_fluid3d_get_engine(const dg_fluid3d *fluid);
DG_API const char *dg_fluid3d_engine_name(dg_fluid3d_engine engine);
DG_API const char *dg_fluid3d_storage_name(dg_fluid3d_storage storage);

/** Advance by dt seconds (0 < dt <= DG_FLUID3D_MAX_DT; the scheme is
 *  unconditionally stable, the bound keeps forces * dt finite). Splats and mesh obstacles given since the last
 *  step take part in it and are cleared afterwards. */
DG_API dg_result dg_fluid3d_step(dg_fluid3d *fluid, float dt);

/** Queue a Gaussian source for the next step (at most DG_FLUID3D_MAX_SPLATS). */
DG_API dg_result dg_fluid3d_splat(dg_fluid3d *fluid, const dg_fluid3d_splat_desc *splat);

/** Static obstacles: solid[i] != 0 makes cell i solid (width*height*depth
 *  bytes, x fastest), moving with velocity[3*i..3*i+2] cells/s (velocity
 *  may be NULL for resting obstacles). The faces of a solid cell take its
 *  velocity (free slip: only the normal component is imposed). solid ==
 *  NULL removes them. */
DG_API dg_result dg_fluid3d_set_obstacles(dg_fluid3d *fluid, const uint8_t *solid, const float *velocity);

/** Voxelise a moving mesh as an obstacle for the next step. model maps
 *  object space to grid space now, prev_model dt seconds ago. Each vertex
 *  moves with (model * v - prev_model * v) / dt, current minus previous
 *  (the physical direction of motion). Since both transforms are affine,
 *  these per-vertex velocities span the field
 *      u(x) = (x - prev_model * model^-1 * x) / dt,
 *  and each solid cell takes its value at the cell centre. Solid cells:
 *  those whose centre lies inside the mesh (the majority of parity votes
 *  along x, y and z, so small holes do not matter) and those a triangle
 *  passes through (so thin parts block the flow; a closed mesh thus comes
 *  out up to one cell thicker than its volume). Several meshes may be
 *  injected before one step; cells not covered keep the static obstacles.
 *  Both engines voxelise on the host (the GPU engine uploads the result). */
DG_API dg_result dg_fluid3d_inject_mesh(dg_fluid3d *fluid, const dg_mesh_data *mesh,
                                        dg_mat4 prev_model, dg_mat4 model, float dt);

/** Copy a field into out (count floats available, at least
 *  width*height*depth * dg_fluid3d_field_components(field)). The GPU
 *  engine reads back. */
DG_API dg_result dg_fluid3d_read(dg_fluid3d *fluid, dg_fluid3d_field field, float *out, size_t count);
/** Replace a field (velocity, velocity faces, pressure, density, temperature, fuel);
 *  each value finite and within +-DG_FLUID3D_MAX_VALUE. HALF format: values
 *  written beyond +-65000, and what the passes produce beyond it, saturate
 *  there (the CPU engine, the reference, does not). */
DG_API dg_result dg_fluid3d_write(dg_fluid3d *fluid, dg_fluid3d_field field, const float *data, size_t count);
/** Zero every field (obstacles stay). */
DG_API dg_result dg_fluid3d_clear(dg_fluid3d *fluid);
/** Keep a CPU copy of the stored fields (VELOCITY_FACES, PRESSURE, DENSITY, TEMPERATURE and FUEL; (3+1+1+1+1) = 7 floats
 *  per cell) in the simulation, for dg_context_restore after a context loss:
 *  a GPU engine's fields come back from the last snapshot (zero without
 *  one). A read-back of every field, so call it when a loss is likely
 *  (Android onPause, before a long stall), not every step. The CPU engine
 *  keeps its fields on the CPU and needs none (DG_OK, nothing kept). */
DG_API dg_result dg_fluid3d_snapshot(dg_fluid3d *fluid);

/** Divergence of the current velocity field (fluid cells only). */
DG_API dg_result dg_fluid3d_measure_divergence(dg_fluid3d *fluid, dg_fluid3d_divergence *out);
DG_API dg_result dg_fluid3d_get_stats(const dg_fluid3d *fluid, dg_fluid3d_stats *out);

/** GPU engine: the texture that holds field (DG_ERR_STATE on the CPU
 *  engine; DIVERGENCE, VORTICITY and OBSTACLE are not kept as textures). */
DG_API dg_result dg_fluid3d_get_texture(const dg_fluid3d *fluid, dg_fluid3d_field field,
                                        dg_fluid3d_texture_info *out);

#ifdef __cplusplus
}
#endif
#endif
