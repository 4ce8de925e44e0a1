/* DMGL fluid2d: 2D Stable Fluids (smoke and fire) on a uniform grid, pushed
 * by splats, obstacles and moving 3D meshes.
 *
 * One API, two engines with the same discretisation and the same numbers
 * (within float tolerance):
 *   - GPU engine (shader backend, ES 2.0 and ES 3.x): every step in fragment
 *     shaders over ping-pong render targets, fields packed four to an RGBA
 *     texel, no read-back inside a step. Storage RGBA32F or RGBA16F where the
 *     context can render to it (ES 2.0: OES_texture_half_float +
 *     EXT_color_buffer_half_float), with manual bilinear filtering where
 *     float linear filtering is missing; otherwise (or when forced with
 *     DG_FLUID2D_STORAGE_FIXED8) a fixed-point path that packs each value in
 *     16 bits, two values per RGBA8 texel (precision: range / 65535, see
 *     dg_fluid2d_fixed_ranges).
 *   - CPU engine: the reference, the engine of ES 1.1 contexts and of
 *     context-free use (ctx == NULL), and on a machine without a GPU the
 *     fast one: cache-friendly loops the compiler vectorises, optionally
 *     two threads. With a context it renders by uploading its fields to a
 *     texture each frame (this is how the ES 1.1 backend shows them).
 *
 * Discretisation (Stam 1999; Harris, GPU Gems ch. 38; Fedkiw, Stam & Jensen
 * 2001): a staggered (MAC) grid of width x height cells of unit size.
 * Grid space: cell (i, j) covers [i, i+1] x [j, j+1], its centre is at
 * (i+0.5, j+0.5); +Y is up (buoyancy pushes along +Y). Scalars (dye RGB,
 * temperature above ambient, fuel) and pressure live at cell centres; the
 * x velocity u(i, j) on the right face of cell (i, j), at (i+1, j+0.5),
 * the y velocity v(i, j) on its top face, at (i+0.5, j+1). Velocities are
 * in cells per second, divergence in 1/s:
 *     div(i, j) = u(i, j) - u(i-1, j) + v(i, j) - v(i, j-1).
 * Pressure is stored premultiplied by dt (the solve finds q = p dt / rho
 * with laplacian(q) = div, then u -= grad q), so the 5-point Poisson
 * operator is exactly the divergence of the gradient and a converged solve
 * leaves zero discrete divergence.
 *
 * One step of dt seconds:
 *   1. velocity: semi-Lagrangian advection (bilinear; MacCormack with
 *      clamping as an option) plus the forces evaluated on the state at the
 *      start of the step: buoyancy, gravity, vorticity confinement, splats;
 *      faces of solid cells take the solid's velocity (free slip), closed
 *      walls have zero normal velocity; fuel is advected with the velocity
 *      (what burns is taken away in step 3, where it burns);
 *   2. projection: pressure solve (Jacobi, warm-started from the previous
 *      pressure; or multigrid V-cycles with red-black Gauss-Seidel
 *      smoothing; optionally adaptive) and gradient subtraction;
 *   3. scalars: dye and temperature advected with the projected velocity,
 *      splats, combustion (fuel in a cell hotter than the ignition
 *      temperature burns at burn_rate into heat and smoke), dissipation.
 */
#ifndef DMGL_FLUID2D_H
#define DMGL_FLUID2D_H

#include "dmgl/context.h"
#include "dmgl/fluid_boundary.h"
#include "dmgl/math.h"
#include "dmgl/mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct dg_fluid2d dg_fluid2d;

/** Largest grid side the CPU engine accepts without a context (the GPU
 *  engine: the context's max texture size). */
#define DG_FLUID2D_MAX_SIZE 8192
/** Splats queued between two steps, at most. */
#define DG_FLUID2D_MAX_SPLATS 16

/* Ranges the API accepts (beyond them a call fails with
 * DG_ERR_INVALID_ARGUMENT and changes nothing). Inside them one step gives
 * finite fields, and the GPU engine agrees with the CPU engine (the
 * reference) to the storage's precision: float32 exactly up to rounding;
 * half floats hold at most 65504 (larger values become infinite) and
 * FIXED8 saturates at its dg_fluid2d_fixed_ranges. */
#define DG_FLUID2D_MAX_DT 1000.0f            /**< seconds per step: 0 < dt <= this           */
#define DG_FLUID2D_SPLAT_RADIUS_MIN 0.01f    /**< cells                                       */
#define DG_FLUID2D_SPLAT_RADIUS_MAX 10000.0f /**< cells                                       */
#define DG_FLUID2D_MAX_COORD 1e6f            /**< |splat position| in cells                   */
#define DG_FLUID2D_MAX_AMOUNT 1e8f           /**< |splat velocity, dye, temperature, fuel|    */
#define DG_FLUID2D_MAX_FORCE 1e4f            /**< vorticity, |buoyancy_*|, |gravity.*|        */
#define DG_FLUID2D_MAX_NDC 1e4f              /**< |x/w|, |y/w| of an injected mesh's vertices */

typedef enum dg_fluid2d_engine {
    DG_FLUID2D_ENGINE_AUTO = 0, /**< GPU on a shader-backend context that can run a GPU path, else CPU */
    DG_FLUID2D_ENGINE_CPU,
    DG_FLUID2D_ENGINE_GPU       /**< needs a shader-backend context; DG_ERR_UNSUPPORTED otherwise */
} dg_fluid2d_engine;

/** GPU engine: how the fields are stored. */
typedef enum dg_fluid2d_storage {
    DG_FLUID2D_STORAGE_AUTO = 0, /**< RGBA32F if renderable, else RGBA16F, else FIXED8           */
    DG_FLUID2D_STORAGE_FLOAT32,  /**< RGBA32F render targets (ES 3 with float colour buffers)    */
    DG_FLUID2D_STORAGE_HALF,     /**< RGBA16F (ES 3, or ES 2.0 half-float extensions)            */
    DG_FLUID2D_STORAGE_FIXED8    /**< 16-bit fixed point packed in RGBA8: works on any ES 2.0    */
} dg_fluid2d_storage;

typedef enum dg_fluid2d_pressure {
    DG_FLUID2D_PRESSURE_JACOBI = 0, /**< default: `iterations` Jacobi sweeps, warm start        */
    DG_FLUID2D_PRESSURE_MULTIGRID   /**< `iterations` V-cycles, red-black Gauss-Seidel smoothing */
} dg_fluid2d_pressure;

/** Adaptive pressure solve: iterate (in blocks of check_interval
 *  iterations) until the target is met or `iterations` is reached. */
typedef enum dg_fluid2d_adaptive {
    DG_FLUID2D_ADAPTIVE_OFF = 0,
    DG_FLUID2D_ADAPTIVE_DIVERGENCE, /**< until max |div| <= divergence_target (GPU: one small read-back per block) */
    DG_FLUID2D_ADAPTIVE_TIME        /**< until time_budget_ms of solve time is spent (GPU: a glFinish per block)  */
} dg_fluid2d_adaptive;

typedef enum dg_fluid2d_advection {
    DG_FLUID2D_ADVECT_SEMI_LAGRANGIAN = 0, /**< default: one bilinear back-trace               */
    DG_FLUID2D_ADVECT_MACCORMACK           /**< forward + backward, error-corrected, clamped   */
} dg_fluid2d_advection;

/** Open edges of the box (bit mask); every other edge is a closed wall (or
 *  an inflow, params.inflow). An open edge holds pressure zero outside, so
 *  fluid may leave and enter. */
#define DG_FLUID2D_OPEN_LEFT   (1u << 0)
#define DG_FLUID2D_OPEN_RIGHT  (1u << 1)
#define DG_FLUID2D_OPEN_BOTTOM (1u << 2)
#define DG_FLUID2D_OPEN_TOP    (1u << 3)
#define DG_FLUID2D_OPEN_ALL    0xfu
/** Index of an edge in dg_fluid2d_params.inflow: the bit index of its
 *  DG_FLUID2D_OPEN_* flag (left, right, bottom, top). */
#define DG_FLUID2D_EDGE_COUNT 4

/** Simulation parameters; may change between steps (dg_fluid2d_set_params).
 *  Zero means the default named for each field. Rates are per second;
 *  dissipation multiplies a field by 1 / (1 + rate * dt) each step. */
typedef struct dg_fluid2d_params {
    /* Pressure solve. */
    dg_fluid2d_pressure pressure;
    int iterations;              /**< Jacobi sweeps (default 20) or V-cycles (default 2) per step;
                                      the cap in adaptive modes (default 500 sweeps / 20 cycles); at most 100000 */
    int multigrid_smooth;        /**< red-black sweeps before and after each coarse correction, default 2 */
    bool cold_start;             /**< start each solve from q = 0 (default: warm start from the last pressure) */
    dg_fluid2d_adaptive adaptive;
    float divergence_target;     /**< ADAPTIVE_DIVERGENCE: max |div| in 1/s, default 0.01             */
    float time_budget_ms;        /**< ADAPTIVE_TIME: default 2 ms                                     */
    int check_interval;          /**< adaptive: iterations between checks, default 10 sweeps / 1 cycle */
    /* Transport. */
    dg_fluid2d_advection advection;
    float velocity_dissipation;  /**< default 0 (none) */
    float dye_dissipation;
    float temperature_dissipation; /**< cooling towards ambient (temperature 0) */
    float fuel_dissipation;
    /* Forces. */
    float vorticity;             /**< confinement strength epsilon (cells), default 0 (off)          */
    float buoyancy_temperature;  /**< beta: upward acceleration per unit temperature, cells/s^2      */
    float buoyancy_density;      /**< alpha: downward acceleration per unit smoke (mean of dye RGB)  */
    dg_vec2 gravity;             /**< constant acceleration, cells/s^2, default none                 */
    /* Fire: fuel in a cell hotter than ignition_temperature burns. After
     * the scalars are advected, each cell whose temperature T is above
     * ignition_temperature burns b = min(fuel, burn_rate * dt) of the fuel
     * advected there in the same step: fuel -= b, T += burn_heat * b,
     * dye += burn_smoke * smoke_color * b, all from that one b (both engines). */
    float burn_rate;             /**< fuel burned per second in a burning cell; default 0 (no fire)  */
    float ignition_temperature;  /**< default 0: any cell warmer than ambient burns                  */
    float burn_heat;             /**< temperature gained per unit of fuel burned, default 1          */
    float burn_smoke;            /**< dye gained per unit of fuel burned (times smoke_color), default 1 */
    dg_vec3 smoke_color;         /**< colour of the smoke fire releases, default (0.25, 0.25, 0.25)  */
    /* Boundaries. */
    unsigned open_edges;         /**< DG_FLUID2D_OPEN_* mask, default 0 (closed box)                 */
    /** Inflow edges (dmgl/fluid_boundary.h), indexed as the open bits: the
     *  normal velocity on the edge is speed into the box (the edge is a
     *  wall that moves the fluid, so the pressure solve treats it as a
     *  wall), and a back-trace that leaves the box through it reads dye of
     *  the given density in each of R, G and B and the given temperature
     *  one cell outside (no fuel). Refused: an edge both open and an
     *  inflow, density or temperature with speed 0, and inflows into a box
     *  with no open edge that do not balance over the edges' lengths.
     *  Default all zero (none). */
    dg_fluid_inflow inflow[DG_FLUID2D_EDGE_COUNT];
} dg_fluid2d_params;

/** Fixed-point storage (DG_FLUID2D_STORAGE_FIXED8): each value is stored in
 *  16 bits over a fixed range and saturates outside it; the precision is
 *  range / 65535 (velocity and pressure are signed: [-range, range]). */
typedef struct dg_fluid2d_fixed_ranges {
    float velocity;              /**< cells/s, default 512 (precision 0.016 cells/s)    */
    float pressure;              /**< q units (cells^2/s), default 256 (precision 0.008) */
    float scalar;                /**< dye, temperature, fuel in [0, scalar], default 8  */
} dg_fluid2d_fixed_ranges;

typedef struct dg_fluid2d_desc {
    int width, height;           /**< cells, required: 2..DG_FLUID2D_MAX_SIZE (GPU: at most the max texture size) */
    dg_fluid2d_engine engine;
    dg_fluid2d_storage storage;  /**< GPU engine only                                     */
    int threads;                 /**< CPU engine: 0 picks (2 where it pays), 1 single-threaded, at most 16 */
    dg_fluid2d_fixed_ranges fixed_ranges; /**< GPU FIXED8 storage only                    */
    dg_fluid2d_params params;
} dg_fluid2d_desc;

/** Fields that can be read or written, one or more floats per cell, x
 *  fastest, rows bottom to top (index = x + width * y). */
typedef enum dg_fluid2d_field {
    DG_FLUID2D_VELOCITY = 0,     /**< 2 floats: (u, v) interpolated to the cell centre;
                                      write: face values become averages of the given centre values */
    DG_FLUID2D_VELOCITY_FACES,   /**< 2 floats: u on the right face, v on the top face (the stored values) */
    DG_FLUID2D_PRESSURE,         /**< 1 float: q = p dt / rho                              */
    DG_FLUID2D_DYE,              /**< 3 floats: RGB smoke                                  */
    DG_FLUID2D_TEMPERATURE,      /**< 1 float: above ambient                               */
    DG_FLUID2D_FUEL,             /**< 1 float                                              */
    DG_FLUID2D_DIVERGENCE,       /**< read only, 1 float: of the current velocity (0 in solids) */
    DG_FLUID2D_VORTICITY,        /**< read only, 1 float: curl dv/dx - du/dy at the centre */
    DG_FLUID2D_OBSTACLE,         /**< read only, 1 float: 1 in solid cells, 0 in fluid     */
    DG_FLUID2D_FIELD_COUNT
} dg_fluid2d_field;

/** Floats per cell of a field (0 for an unknown field). */
DG_API int dg_fluid2d_field_components(dg_fluid2d_field field);

/** An additive Gaussian source, applied in the next step: each value gains
 *  amount * exp(-|x - position|^2 / radius^2). */
typedef struct dg_fluid2d_splat {
    dg_vec2 position;            /**< grid space                                   */
    float radius;                /**< cells, DG_FLUID2D_SPLAT_RADIUS_MIN..MAX      */
    dg_vec2 velocity;            /**< cells/s added at the centre                  */
    dg_vec3 dye;                 /**< RGB added at the centre                      */
    float temperature;
    float fuel;
} dg_fluid2d_splat_desc;

/** Divergence of the velocity over the fluid cells, in 1/s. */
typedef struct dg_fluid2d_divergence {
    float rms;                   /**< sqrt(mean of div^2): the "L2" norm per cell  */
    float max_abs;
} dg_fluid2d_divergence;

typedef struct dg_fluid2d_stats {
    long steps;                  /**< steps taken                                          */
    double step_seconds;         /**< host wall time of the last step (GPU: to submission) */
    int iterations;              /**< Jacobi sweeps or V-cycles of the last solve           */
    int pressure_work;           /**< fine-grid sweep equivalents of the last solve         */
    int passes;                  /**< GPU: full-screen passes of the last step (0 on CPU)   */
    int solid_cells;             /**< obstacle cells in the last step                       */
} dg_fluid2d_stats;

typedef struct dg_fluid2d_info {
    dg_fluid2d_engine engine;    /**< never AUTO                                       */
    dg_fluid2d_storage storage;  /**< GPU: the storage in use; CPU: FLOAT32            */
    int width, height;
    int threads;                 /**< CPU engine threads (1 on the GPU engine)          */
    bool manual_filtering;       /**< GPU: bilinear done in the shader                  */
    size_t texture_bytes;        /**< GPU: simulation textures (CPU: the render texture) */
    size_t host_bytes;           /**< CPU engine field arrays                           */
    size_t minimal_bytes;        /**< the fields' values stored once at the storage's precision */
    char path[96];               /**< e.g. "gpu es3 rgba32f linear", "cpu 2 threads"    */
} dg_fluid2d_info;

/** The default desc values (what zeroed fields mean; width and height 64). */
DG_API dg_fluid2d_desc dg_fluid2d_desc_default(void);

/** Create a simulation. ctx may be NULL for the CPU engine (it then cannot
 *  render). desc must name the grid size; its other zero fields mean the
 *  defaults. */
DG_API dg_result dg_fluid2d_create(dg_context *ctx, const dg_fluid2d_desc *desc, dg_fluid2d **out);
/** NULL is ignored. */
DG_API void dg_fluid2d_destroy(dg_fluid2d *fluid);

DG_API dg_result dg_fluid2d_set_params(dg_fluid2d *fluid, const dg_fluid2d_params *params);
/** Current parameters with defaults filled in. */
DG_API dg_result dg_fluid2d_get_params(const dg_fluid2d *fluid, dg_fluid2d_params *out);
DG_API dg_result dg_fluid2d_get_info(const dg_fluid2d *fluid, dg_fluid2d_info *out);
DG_API void dg_fluid2d_size(const dg_fluid2d *fluid, int *width, int *height);
/** Which engine runs the simulation (never AUTO). */
DG_API dg_fluid2d_engine dg_fluid2d_get_engine(const dg_fluid2d *fluid);
DG_API const char *dg_fluid2d_engine_name(dg_fluid2d_engine engine);
DG_API const char *dg_fluid2d_storage_name(dg_fluid2d_storage storage);

/** Advance by dt seconds (0 < dt <= DG_FLUID2D_MAX_DT; the scheme is
 *  unconditionally stable, the bound keeps forces * dt finite). Splats and mesh obstacles given since the last
 *  step take part in it and are cleared afterwards. */
DG_API dg_result dg_fluid2d_step(dg_fluid2d *fluid, float dt);

/** Queue a Gaussian source for the next step (at most DG_FLUID2D_MAX_SPLATS). */
DG_API dg_result dg_fluid2d_splat(dg_fluid2d *fluid, const dg_fluid2d_splat_desc *splat);

/** Static obstacles: solid[i] != 0 makes cell i solid (width*height bytes,
 *  x fastest, rows bottom to top), moving with velocity[2*i], velocity[2*i+1]
 *  cells/s (velocity may be NULL for resting obstacles). The faces of a
 *  solid cell take its velocity (free slip: only the normal component is
 *  imposed). solid == NULL removes them. */
DG_API dg_result dg_fluid2d_set_obstacles(dg_fluid2d *fluid, const uint8_t *solid, const float *velocity);

/** Rasterise a moving mesh into the grid as an obstacle for the next step.
 *  Clip space maps onto the grid: NDC (-1,-1) is the grid's bottom-left
 *  corner, (1,1) its top-right, as a viewport of width x height pixels
 *  would. Each vertex is projected with prev_mvp (where it was dt seconds
 *  ago) and cur_mvp (where it is now); its velocity in cells per second is
 *      (grid(cur_mvp * v) - grid(prev_mvp * v)) / dt,
 *  i.e. current minus previous (the physical direction of motion; the
 *  original DMGL paper writes previous minus current). The velocity is
 *  interpolated across each triangle (perspective-correct, as GL varyings
 *  are); the nearest surface (smallest current depth) wins; cells whose
 *  centre a triangle covers become solid and move with that velocity. No
 *  face culling. Several meshes may be injected before one step; cells
 *  that are not covered keep the static obstacles. The GPU engine draws the
 *  mesh with a vertex shader, the CPU engine with a CPU rasteriser. Every
 *  vertex must be in front of the eye (clip w > 0) and project within
 *  +-DG_FLUID2D_MAX_NDC under both matrices (the engines rasterised a mesh
 *  crossing the eye plane, or scaled 1e10, differently): otherwise
 *  DG_ERR_INVALID_ARGUMENT; clip such a mesh first. */
DG_API dg_result dg_fluid2d_inject_mesh(dg_fluid2d *fluid, const dg_mesh_data *mesh,
                                        dg_mat4 prev_mvp, dg_mat4 cur_mvp, float dt);

/** Copy a field into out (count floats available, at least width*height *
 *  dg_fluid2d_field_components(field)). The GPU engine reads back. */
DG_API dg_result dg_fluid2d_read(dg_fluid2d *fluid, dg_fluid2d_field field, float *out, size_t count);
/** Replace a field (velocity, velocity faces, pressure, dye, temperature, fuel);
 *  each value finite and within +-1e12. HALF storage holds +-65504: values
 *  written beyond it, and what the passes produce beyond it, saturate there
 *  (the CPU engine, the reference, does not; compare within 65504). */
DG_API dg_result dg_fluid2d_write(dg_fluid2d *fluid, dg_fluid2d_field field, const float *data, size_t count);
/** Zero every field (obstacles stay). */
DG_API dg_result dg_fluid2d_clear(dg_fluid2d *fluid);
/** Keep a CPU copy of the stored fields (VELOCITY_FACES, PRESSURE, DYE, TEMPERATURE and FUEL; (2+1+3+1+1) = 8 floats
 *  per cell) in the simulation, for dg_context_restore after a context loss:
 *  a GPU engine's fields come back from the last snapshot (zero without
 *  one). A read-back of every field, so call it when a loss is likely
 *  (Android onPause, before a long stall), not every step. The CPU engine
 *  keeps its fields on the CPU and needs none (DG_OK, nothing kept). */
DG_API dg_result dg_fluid2d_snapshot(dg_fluid2d *fluid);

/** Divergence of the current velocity field (fluid cells only). */
DG_API dg_result dg_fluid2d_measure_divergence(dg_fluid2d *fluid, dg_fluid2d_divergence *out);
DG_API dg_result dg_fluid2d_get_stats(const dg_fluid2d *fluid, dg_fluid2d_stats *out);

/* ---- Rendering ---------------------------------------------------------- */

typedef enum dg_fluid2d_view {
    DG_FLUID2D_VIEW_SMOKE = 0,   /**< dye as a layer blended over what is drawn, plus fire emission */
    DG_FLUID2D_VIEW_VELOCITY,    /**< opaque: x -> red, y -> green, 0.5 = still                    */
    DG_FLUID2D_VIEW_PRESSURE,    /**< opaque: positive red, negative blue                          */
    DG_FLUID2D_VIEW_TEMPERATURE, /**< opaque: the blackbody-like emission colour at full strength    */
    DG_FLUID2D_VIEW_OBSTACLES    /**< opaque: solids white, fluid black                             */
} dg_fluid2d_view;

/** How dg_fluid2d_render draws. Zero means the default named for each field. */
typedef struct dg_fluid2d_render_desc {
    dg_fluid2d_view view;
    int x, y, width, height;     /**< pixel rectangle of the bound framebuffer, default its viewport */
    float density_scale;         /**< smoke opacity: alpha = 1 - exp(-scale * density), default 2 */
    bool shade;                  /**< darken smoke along the density gradient towards the light     */
    dg_vec2 light_direction;     /**< towards the light, grid space (normalised), for shade and rays;
                                      default (0, 1): light from the top                               */
    float fire_intensity;        /**< emission scale, default 1                                    */
    float fire_temperature;      /**< temperature that maps to white-hot emission, default 4       */
    float velocity_scale;        /**< VIEW_VELOCITY: cells/s for full colour, default 0.5 * max(w, h) */
    float pressure_scale;        /**< VIEW_PRESSURE: q for full colour, default 1                   */
    bool nearest;                /**< nearest-cell magnification instead of bilinear                */
    /* Light stages of VIEW_SMOKE (ES 2.0 and 3.x, either engine; on ES 1.1
     * a non-zero bloom or rays is DG_ERR_UNSUPPORTED). Both work on the
     * colour image at grid resolution (one texel per cell), after the
     * smoke and fire colours, see dg_fluid2d_render. */
    float bloom;                 /**< glow added around bright pixels, default 0 (off), at most 16   */
    float bloom_threshold;       /**< displayed brightness (max of R, G, B) where bloom starts, default 0.6 */
    float bloom_radius;          /**< Gaussian sigma in cells, default 2, at most 5                  */
    float rays;                  /**< light shafts: shadow strength 0..1, default 0 (off)            */
    float rays_length;           /**< cells marched towards the light, default max(w, h) / 4         */
} dg_fluid2d_render_desc;

/** Draw the simulation over the framebuffer that is bound (desc may be NULL
 *  for VIEW_SMOKE over the whole viewport). SMOKE blends with premultiplied
 *  alpha (GL_ONE, GL_ONE_MINUS_SRC_ALPHA) over what is there; the other
 *  views are opaque. Needs the context the simulation was created with.
 *
 *  VIEW_SMOKE per cell, with m the largest dye component and L the light
 *  direction: alpha = 1 - exp(-density_scale m); colour = dye alpha / m,
 *  times (with shade) s = clamp(1 - density_scale dot(grad m, L), 0.35, 1)
 *  where grad m is the central difference (edges clamped); plus the fire
 *  emission. Then on the colour image C (premultiplied RGBA, 8 bits):
 *    rays:  r = 1 - rays * mean_k C.a(p + k rays_length / 16 L), k = 1..16
 *           (outside the grid: 0, clear air); C.rgb *= r and
 *           C.a = 1 - (1 - C.a) r, so the smoke shadows itself and what is
 *           behind it along L;
 *    bloom: from C as it was before the rays,
 *           B = C.rgb max(M - bloom_threshold, 0) / M, M = max(C.rgb),
 *           blurred by a separable Gaussian of sigma bloom_radius (taps out
 *           to ceil(3 sigma), edges clamped, weights normalised, the
 *           horizontal pass stored in 8 bits); C.rgb += bloom * blur(B). */
DG_API dg_result dg_fluid2d_render(dg_fluid2d *fluid, const dg_fluid2d_render_desc *desc);

/** The fire colour of temperature t as displayed (0..1 each, sRGB-encoded;
 *  the temperature view shows it): x = t / t_white is a blackbody at
 *  6500 K * x (t_white is white-hot), emission x * dg_blackbody_rgb(6500 x)
 *  (a 17-entry ramp made once, interpolated linearly), then the ACES fitted
 *  tone curve (Narkowicz 2015) and the sRGB encoding. The smoke view scales
 *  the emission by fire_intensity (the exposure) and by exp(-0.5 *
 *  density_scale * density) (the half of the smoke in front absorbs) before
 *  the tone curve, and adds it to the smoke's premultiplied colour. */
DG_API dg_vec3 dg_fluid2d_fire_color(float t, float t_white);

/** The colour of a blackbody at `kelvin` (Planck's law integrated against
 *  the CIE 1931 colour matching functions in the analytic fit of Wyman,
 *  Sloan & Shirley 2013, converted to linear sRGB): chromaticity only,
 *  components outside the sRGB gamut clipped to 0 and the largest scaled
 *  to 1 (1000 K: red-orange; 6500 K: near white). Black for kelvin outside
 *  (0, 1e6] or NaN. */
DG_API dg_vec3 dg_blackbody_rgb(float kelvin);

#ifdef __cplusplus
}
#endif
#endif
