/* fluid3d public API: argument checks, defaults, obstacles, engine choice. */
#include "fluid/fluid3d_internal.h"
#include "core/context_internal.h"
#include "fluid/fluid_restore.h"

#include <math.h>
#include <string.h>
#include <time.h>

#define F3_DEFAULT_SIZE 32
#define F3_CPU_MAX_AXIS DG_FLUID3D_MAX_SIZE
#define F3_CPU_MAX_CELLS ((size_t)DG_FLUID3D_MAX_CELLS)
#define F3_MAX_THREADS 16
/* Below this many cells a pass is too short for a thread hand-off to pay
 * (measured by the volume bench suite: 32^3 runs faster on one thread). */
#define F3_THREADS_MIN_CELLS ((size_t)48 * 48 * 48)

static double now_seconds(void) {
    struct timespec ts;
    timespec_get(&ts, TIME_UTC);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

dg_fluid3d_params dgi_fluid3d_resolve_params(const dg_fluid3d_params *in) {
    dg_fluid3d_params p;
    if (in)
        p = *in;
    else
        memset(&p, 0, sizeof p);
    bool mg = p.pressure == DG_FLUID3D_PRESSURE_MULTIGRID;
    bool adaptive = p.adaptive != DG_FLUID3D_ADAPTIVE_OFF;
    if (p.iterations == 0) p.iterations = mg ? (adaptive ? 20 : 2) : (adaptive ? 500 : 20);
    if (p.multigrid_smooth == 0) p.multigrid_smooth = 2;
    if (p.divergence_target == 0.0f) p.divergence_target = 0.01f;
    if (p.time_budget_ms == 0.0f) p.time_budget_ms = 2.0f;
    if (p.check_interval == 0) p.check_interval = mg ? 1 : 10;
    if (p.burn_heat == 0.0f) p.burn_heat = 1.0f;
    if (p.burn_smoke == 0.0f) p.burn_smoke = 1.0f;
    return p;
}

dg_fluid3d_desc dg_fluid3d_desc_default(void) {
    dg_fluid3d_desc d;
    memset(&d, 0, sizeof d);
    d.width = d.height = d.depth = F3_DEFAULT_SIZE;
    d.params = dgi_fluid3d_resolve_params(NULL);
    return d;
}

static dg_result check_params(const char *fn, const dg_fluid3d_params *p) {
    DGI_CHECK_ARG(p->pressure == DG_FLUID3D_PRESSURE_JACOBI || p->pressure == DG_FLUID3D_PRESSURE_MULTIGRID, fn,
                  "params.pressure is not a dg_fluid3d_pressure");
    DGI_CHECK_ARG(p->adaptive == DG_FLUID3D_ADAPTIVE_OFF || p->adaptive == DG_FLUID3D_ADAPTIVE_DIVERGENCE ||
                      p->adaptive == DG_FLUID3D_ADAPTIVE_TIME,
                  fn, "params.adaptive is not a dg_fluid3d_adaptive");
    DGI_CHECK_ARG(p->advection == DG_FLUID3D_ADVECT_SEMI_LAGRANGIAN || p->advection == DG_FLUID3D_ADVECT_MACCORMACK, fn,
                  "params.advection is not a dg_fluid3d_advection");
    if (p->iterations < 0 || p->iterations > 100000)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: params.iterations = %d is outside 0..100000", fn, p->iterations);
    if (p->check_interval < 0 || p->check_interval > 100000)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: params.check_interval = %d is outside 0..100000", fn,
                        p->check_interval);
    if (p->multigrid_smooth < 0 || p->multigrid_smooth > 100)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: params.multigrid_smooth = %d is outside 0..100", fn, p->multigrid_smooth);
    DGI_CHECK_ARG((p->open_faces & ~DG_FLUID3D_OPEN_ALL) == 0, fn, "params.open_faces has bits beyond DG_FLUID3D_OPEN_ALL");
    /* Bounds as fluid2d's: forces within DG_FLUID3D_MAX_FORCE (1e9 overflowed
     * float within a step), rates and amounts within 1e6. */
    const float F = DG_FLUID3D_MAX_FORCE, R = 1e6f, A = DG_FLUID3D_MAX_AMOUNT;
    struct {
        const char *name;
        float value;
        bool nonneg;
        float limit;
    } f[] = {
        {"divergence_target", p->divergence_target, true, R},
        {"time_budget_ms", p->time_budget_ms, true, R},
        {"vorticity", p->vorticity, true, F},
        {"buoyancy_density", p->buoyancy_density, false, F},
        {"buoyancy_temperature", p->buoyancy_temperature, false, F},
        {"gravity.x", p->gravity.x, false, F},
        {"gravity.y", p->gravity.y, false, F},
        {"gravity.z", p->gravity.z, false, F},
        {"velocity_dissipation", p->velocity_dissipation, true, R},
        {"density_dissipation", p->density_dissipation, true, R},
        {"temperature_dissipation", p->temperature_dissipation, true, R},
        {"fuel_dissipation", p->fuel_dissipation, true, R},
        {"burn_rate", p->burn_rate, true, R},
        {"ignition_temperature", p->ignition_temperature, false, A},
        {"burn_heat", p->burn_heat, false, A},
        {"burn_smoke", p->burn_smoke, true, A},
    };
    for (size_t i = 0; i < sizeof f / sizeof f[0]; i++) {
        if (!dgi_finite(f[i].value))
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: params.%s is not finite", fn, f[i].name);
        if (f[i].nonneg && f[i].value < 0.0f)
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: params.%s = %g must not be negative", fn, f[i].name,
                            (double)f[i].value);
        if (fabsf(f[i].value) > f[i].limit)
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: params.%s = %g is beyond +-%g", fn, f[i].name, (double)f[i].value,
                            (double)f[i].limit);
    }
    return DG_OK;
}

unsigned dgi_fluid3d_ghosts(const dg_fluid3d_params *p, float values[DG_FLUID3D_FACE_COUNT][4]) {
    unsigned mask = 0;
    for (int f = 0; f < DG_FLUID3D_FACE_COUNT; f++) {
        bool inflow = dgi_fluid3d_is_inflow(p, f);
        values[f][0] = inflow ? p->inflow[f].density : 0.0f;
        values[f][1] = inflow ? p->inflow[f].temperature : 0.0f;
        values[f][2] = values[f][3] = 0.0f;
        if (inflow || (p->open_faces & (1u << f))) mask |= 1u << f;
    }
    return mask;
}

void dgi_fluid3d_inflow_velocity(const dg_fluid3d_params *p, int face, float v[3]) {
    v[0] = v[1] = v[2] = 0.0f;
    v[face / 2] = (face & 1) ? -p->inflow[face].speed : p->inflow[face].speed;
}

bool dgi_fluid3d_boundary_differs(const dg_fluid3d_params *a, const dg_fluid3d_params *b) {
    if (a->open_faces != b->open_faces) return true;
    for (int f = 0; f < DG_FLUID3D_FACE_COUNT; f++)
        if (a->inflow[f].speed != b->inflow[f].speed) return true;
    return false;
}

static float mass_factor(double expected, double actual) {
    if (!(actual > 1e-30) || !(expected >= 0.0)) return 1.0f;
    double k = expected / actual;
    return (float)(k < 0.25 ? 0.25 : (k > 4.0 ? 4.0 : k));
}

void dgi_fluid3d_mass_scale(const dg_fluid3d_params *p, float dt, double density_before, double fuel_before,
                            double flux_density, double flux_fuel, double density_after, double fuel_after,
                            double burned, float *sd, float *sf) {
    double kd = 1.0 / (1.0 + (double)p->density_dissipation * dt), kf = 1.0 / (1.0 + (double)p->fuel_dissipation * dt);
    *sd = mass_factor(kd * (density_before - flux_density + (double)p->burn_smoke * burned), density_after);
    *sf = mass_factor(kf * (fuel_before - flux_fuel - burned), fuel_after);
}

/* Inflow faces: finite values in range, not also open, and a way out for
 * what flows in (an open face, or inflows that balance over the faces'
 * areas). */
static dg_result check_inflow(const char *fn, const dg_fluid3d_params *p, int nx, int ny, int nz) {
    const double area[3] = {(double)ny * nz, (double)nx * nz, (double)nx * ny};
    double net = 0.0, total = 0.0;
    for (int f = 0; f < DG_FLUID3D_FACE_COUNT; f++) {
        const dg_fluid_inflow *in = &p->inflow[f];
        if (!dgi_finite(in->speed) || !dgi_finite(in->density) || !dgi_finite(in->temperature))
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: params.inflow[%d] is not finite", fn, f);
        if (fabsf(in->speed) > DG_FLUID3D_MAX_FORCE || in->density < 0.0f || in->density > DG_FLUID3D_MAX_AMOUNT ||
            fabsf(in->temperature) > DG_FLUID3D_MAX_AMOUNT)
            return dgi_fail(DG_ERR_INVALID_ARGUMENT,
                            "%s: params.inflow[%d] = (speed %g, density %g, temperature %g) is outside |speed| <= %g, "
                            "0 <= density <= %g, |temperature| <= %g",
                            fn, f, (double)in->speed, (double)in->density, (double)in->temperature,
                            (double)DG_FLUID3D_MAX_FORCE, (double)DG_FLUID3D_MAX_AMOUNT, (double)DG_FLUID3D_MAX_AMOUNT);
        if (in->speed == 0.0f && (in->density != 0.0f || in->temperature != 0.0f))
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: params.inflow[%d] carries smoke or heat but has speed 0", fn, f);
        if (in->speed != 0.0f && (p->open_faces & (1u << f)))
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: face %d is both open and an inflow", fn, f);
        net += (double)in->speed * area[f / 2];
        total += fabs((double)in->speed) * area[f / 2];
    }
    if (total > 0.0 && p->open_faces == 0 && fabs(net) > 1e-6 * total)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT,
                        "%s: the inflows bring %g cells^3/s into a box with no open face (open one, or balance them)", fn,
                        net);
    return DG_OK;
}

int dg_fluid3d_field_components(dg_fluid3d_field field) {
    switch (field) {
    case DG_FLUID3D_VELOCITY:
    case DG_FLUID3D_VELOCITY_FACES:
    case DG_FLUID3D_VORTICITY: return 3;
    case DG_FLUID3D_PRESSURE:
    case DG_FLUID3D_DENSITY:
    case DG_FLUID3D_TEMPERATURE:
    case DG_FLUID3D_FUEL:
    case DG_FLUID3D_DIVERGENCE:
    case DG_FLUID3D_OBSTACLE: return 1;
    default: return 0;
    }
}

const char *dg_fluid3d_storage_name(dg_fluid3d_storage storage) {
    switch (storage) {
    case DG_FLUID3D_STORAGE_TEXTURE_3D: return "texture3d";
    case DG_FLUID3D_STORAGE_ATLAS: return "atlas";
    default: return "auto";
    }
}

const char *dg_fluid3d_engine_name(dg_fluid3d_engine engine) {
    switch (engine) {
    case DG_FLUID3D_ENGINE_CPU: return "cpu";
    case DG_FLUID3D_ENGINE_GPU: return "gpu";
    default: return "auto";
    }
}

static void free_fluid(dg_fluid3d *f) {
    if (!f) return;
    if (f->ops && f->impl) f->ops->destroy(f);
    dgi_free(f->static_solid);
    dgi_free(f->static_velocity);
    dgi_free(f->mesh_solid);
    dgi_free(f->mesh_velocity);
    dgi_free(f->combined_solid);
    dgi_free(f->combined_velocity);
    dgi_free(f->snapshot);
    dgi_context_detach(f->ctx, f); /* after the engine's last GL call */
    dgi_free(f);
}

/* ~85 lines: the desc's refusals with their documented ranges, then the engine's ops table and init. */
dg_result dg_fluid3d_create(dg_context *ctx, const dg_fluid3d_desc *desc, dg_fluid3d **out) {
    static const char *fn = "dg_fluid3d_create";
    DGI_CHECK_ARG(out, fn, "out is NULL");
    *out = NULL;
    dg_fluid3d_desc d;
    if (desc)
        d = *desc;
    else
        memset(&d, 0, sizeof d);
    if (d.width == 0) d.width = F3_DEFAULT_SIZE;
    if (d.height == 0) d.height = F3_DEFAULT_SIZE;
    if (d.depth == 0) d.depth = F3_DEFAULT_SIZE;
    if (d.width < 2 || d.height < 2 || d.depth < 2)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: grid %dx%dx%d: every axis needs at least 2 cells", fn, d.width,
                        d.height, d.depth);
    if (d.width > F3_CPU_MAX_AXIS || d.height > F3_CPU_MAX_AXIS || d.depth > F3_CPU_MAX_AXIS ||
        (size_t)d.width * (size_t)d.height * (size_t)d.depth > F3_CPU_MAX_CELLS)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: grid %dx%dx%d is too large (at most %d per axis and %zu cells)", fn,
                        d.width, d.height, d.depth, F3_CPU_MAX_AXIS, F3_CPU_MAX_CELLS);
    DGI_CHECK_ARG(d.engine == DG_FLUID3D_ENGINE_AUTO || d.engine == DG_FLUID3D_ENGINE_CPU || d.engine == DG_FLUID3D_ENGINE_GPU,
                  fn, "desc.engine is not a dg_fluid3d_engine");
    DGI_CHECK_ARG(d.storage == DG_FLUID3D_STORAGE_AUTO || d.storage == DG_FLUID3D_STORAGE_TEXTURE_3D ||
                      d.storage == DG_FLUID3D_STORAGE_ATLAS,
                  fn, "desc.storage is not a dg_fluid3d_storage");
    DGI_CHECK_ARG(d.format == DG_FLUID3D_FORMAT_AUTO || d.format == DG_FLUID3D_FORMAT_FLOAT32 ||
                      d.format == DG_FLUID3D_FORMAT_HALF,
                  fn, "desc.format is not a dg_fluid3d_format");
    if (d.threads < 0 || d.threads > F3_MAX_THREADS)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: desc.threads = %d is outside 0..%d", fn, d.threads, F3_MAX_THREADS);
    dg_result r = check_params(fn, &d.params);
    if (r == DG_OK) r = check_inflow(fn, &d.params, d.width, d.height, d.depth);
    if (r != DG_OK) return r;

    dg_fluid3d_engine engine = d.engine;
    dg_fluid3d_storage storage = d.storage;
    dg_fluid3d_format format = d.format;
    if (engine == DG_FLUID3D_ENGINE_GPU) {
        if (!ctx) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: the GPU engine needs a context (ctx is NULL)", fn);
        r = dgi_fluid3d_gpu_check(ctx, d.width, d.height, d.depth, &storage, &format);
        if (r != DG_OK) return r;
    } else if (engine == DG_FLUID3D_ENGINE_AUTO) {
        engine = DG_FLUID3D_ENGINE_CPU;
        if (ctx && dgi_is_shader(ctx)) {
            dg_fluid3d_storage s = storage;
            dg_fluid3d_format fm = format;
            if (dgi_fluid3d_gpu_check(ctx, d.width, d.height, d.depth, &s, &fm) == DG_OK) {
                engine = DG_FLUID3D_ENGINE_GPU;
                storage = s;
                format = fm;
            } else {
                dgi_log(DG_LOG_INFO, "%s: %s; using the CPU engine", fn, dg_last_error());
                dg_clear_error();
            }
        }
    }
    if (engine == DG_FLUID3D_ENGINE_CPU) {
        storage = DG_FLUID3D_STORAGE_AUTO;
        format = DG_FLUID3D_FORMAT_FLOAT32;
    }

    dg_fluid3d *f = (dg_fluid3d *)dgi_calloc(1, sizeof *f);
    if (!f) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory", fn);
    f->ctx = ctx;
    dgi_context_attach(ctx, f);
    dgi_context_on_restore(ctx, f, dgi_fluid3d_restore);
    f->nx = d.width;
    f->ny = d.height;
    f->nz = d.depth;
    f->cells = (size_t)d.width * (size_t)d.height * (size_t)d.depth;
    f->engine = engine;
    f->storage = storage;
    f->format = format;
    f->params = dgi_fluid3d_resolve_params(&d.params);
    f->threads = d.threads;
    if (f->threads == 0) f->threads = f->cells >= F3_THREADS_MIN_CELLS ? 2 : 1;
    f->combined_solid = (uint8_t *)dgi_calloc(f->cells, 1);
    f->combined_velocity = (float *)dgi_calloc(f->cells * 3, sizeof(float));
    if (!f->combined_solid || !f->combined_velocity) {
        free_fluid(f);
        return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory", fn);
    }
    r = engine == DG_FLUID3D_ENGINE_GPU ? dgi_fluid3d_gpu_create(f) : dgi_fluid3d_cpu_create(f);
    if (r != DG_OK) {
        free_fluid(f);
        return r;
    }
    *out = f;
    return DG_OK;
}

void dg_fluid3d_destroy(dg_fluid3d *fluid) { free_fluid(fluid); }

/* A GPU simulation whose context was destroyed is detached: every call but
 * destroy returns DG_ERR_NO_CONTEXT (the CPU engine runs on). */
#define CHECK_FLUID(f, fn)                                                    \
    do {                                                                      \
        DGI_CHECK_ARG((f) != NULL, fn, "fluid is NULL");                      \
        if ((f)->engine == DG_FLUID3D_ENGINE_GPU) DGI_CHECK_ALIVE((f)->ctx, fn); \
        if (!(f)->impl)                                                       \
            return dgi_fail(DG_ERR_STATE, "%s: the engine could not be made again after a context loss", fn); \
    } while (0)

dg_result dg_fluid3d_set_params(dg_fluid3d *fluid, const dg_fluid3d_params *params) {
    static const char *fn = "dg_fluid3d_set_params";
    CHECK_FLUID(fluid, fn);
    DGI_CHECK_ARG(params, fn, "params is NULL");
    dg_result r = check_params(fn, params);
    if (r == DG_OK) r = check_inflow(fn, params, fluid->nx, fluid->ny, fluid->nz);
    if (r != DG_OK) return r;
    /* New open or inflow faces change the walls' flags and velocities:
     * rebuild them with the obstacles. */
    if (dgi_fluid3d_boundary_differs(params, &fluid->params)) fluid->obstacles_dirty = true;
    fluid->params = dgi_fluid3d_resolve_params(params);
    return DG_OK;
}

dg_result dg_fluid3d_get_params(const dg_fluid3d *fluid, dg_fluid3d_params *out) {
    CHECK_FLUID(fluid, "dg_fluid3d_get_params");
    DGI_CHECK_ARG(out, "dg_fluid3d_get_params", "out is NULL");
    *out = fluid->params;
    return DG_OK;
}

void dg_fluid3d_size(const dg_fluid3d *fluid, int *width, int *height, int *depth) {
    if (width) *width = fluid ? fluid->nx : 0;
    if (height) *height = fluid ? fluid->ny : 0;
    if (depth) *depth = fluid ? fluid->nz : 0;
}

dg_fluid3d_engine dg_fluid3d_get_engine(const dg_fluid3d *fluid) {
    return fluid ? fluid->engine : DG_FLUID3D_ENGINE_AUTO;
}

dg_result dg_fluid3d_get_info(const dg_fluid3d *fluid, dg_fluid3d_info *out) {
    CHECK_FLUID(fluid, "dg_fluid3d_get_info");
    DGI_CHECK_ARG(out, "dg_fluid3d_get_info", "out is NULL");
    memset(out, 0, sizeof *out);
    out->engine = fluid->engine;
    out->storage = fluid->storage;
    out->format = fluid->format;
    out->width = fluid->nx;
    out->height = fluid->ny;
    out->depth = fluid->nz;
    out->threads = 1;
    fluid->ops->info(fluid, out);
    return DG_OK;
}

/* Combine static and mesh obstacles and hand them to the engine. */
static dg_result upload_obstacles(dg_fluid3d *f) {
    size_t n = f->cells;
    bool any = f->static_solid || f->mesh_any;
    if (any) {
        for (size_t i = 0; i < n; i++) {
            bool m = f->mesh_any && f->mesh_solid[i];
            bool s = f->static_solid && f->static_solid[i];
            f->combined_solid[i] = (uint8_t)(m || s);
            for (int c = 0; c < 3; c++)
                f->combined_velocity[3 * i + c] = m ? f->mesh_velocity[3 * i + c]
                                                    : (s && f->static_velocity ? f->static_velocity[3 * i + c] : 0.0f);
        }
    }
    dg_result r = f->ops->set_obstacles(f, any ? f->combined_solid : NULL, any ? f->combined_velocity : NULL);
    if (r == DG_OK) {
        f->obstacles_dirty = false;
        f->mesh_in_engine = f->mesh_any;
    }
    return r;
}

dg_result dg_fluid3d_step(dg_fluid3d *fluid, float dt) {
    static const char *fn = "dg_fluid3d_step";
    CHECK_FLUID(fluid, fn);
    if (!dgi_finite(dt) || dt <= 0.0f || dt > DG_FLUID3D_MAX_DT)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: dt = %g must be in (0, %g] seconds", fn, (double)dt, (double)DG_FLUID3D_MAX_DT);
    double t0 = now_seconds();
    dg_result r = DG_OK;
    if (fluid->obstacles_dirty || fluid->mesh_any != fluid->mesh_in_engine || fluid->mesh_any) r = upload_obstacles(fluid);
    if (r != DG_OK) return r;
    for (int i = 0; i < fluid->splat_count && r == DG_OK; i++) r = fluid->ops->splat(fluid, &fluid->splats[i]);
    fluid->splat_count = 0;
    if (r != DG_OK) return r;
    r = fluid->ops->step(fluid, dt);
    if (r != DG_OK) return r;
    /* Mesh obstacles last one step: the application injects them again each
     * frame with fresh transforms. */
    if (fluid->mesh_any) {
        memset(fluid->mesh_solid, 0, fluid->cells);
        memset(fluid->mesh_velocity, 0, fluid->cells * 3 * sizeof(float));
        fluid->mesh_any = false;
    }
    fluid->stats.steps++;
    fluid->stats.step_seconds = now_seconds() - t0;
    return DG_OK;
}

dg_result dg_fluid3d_splat(dg_fluid3d *fluid, const dg_fluid3d_splat_desc *s) {
    static const char *fn = "dg_fluid3d_splat";
    CHECK_FLUID(fluid, fn);
    DGI_CHECK_ARG(s, fn, "splat is NULL");
    /* as fluid2d: 1 / radius^2 stays finite, the CPU cell box within int */
    if (!dgi_finite(s->radius) || s->radius < DG_FLUID3D_SPLAT_RADIUS_MIN || s->radius > DG_FLUID3D_SPLAT_RADIUS_MAX)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: radius = %g outside %g..%g cells", fn, (double)s->radius,
                        (double)DG_FLUID3D_SPLAT_RADIUS_MIN, (double)DG_FLUID3D_SPLAT_RADIUS_MAX);
    float pos[] = {s->position.x, s->position.y, s->position.z};
    for (size_t i = 0; i < 3; i++)
        if (!dgi_finite(pos[i]) || fabsf(pos[i]) > DG_FLUID3D_MAX_COORD)
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: position is NaN, infinite or beyond +-%g cells", fn,
                            (double)DG_FLUID3D_MAX_COORD);
    float v[] = {s->velocity.x, s->velocity.y, s->velocity.z, s->density, s->temperature, s->fuel};
    for (size_t i = 0; i < sizeof v / sizeof v[0]; i++)
        if (!dgi_finite(v[i]) || fabsf(v[i]) > DG_FLUID3D_MAX_AMOUNT)
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: velocity, density, temperature or fuel is NaN, infinite or beyond +-%g",
                            fn, (double)DG_FLUID3D_MAX_AMOUNT);
    if (fluid->splat_count >= DG_FLUID3D_MAX_SPLATS)
        return dgi_fail(DG_ERR_STATE, "%s: %d splats are already queued for the next step (the most there can be)", fn,
                        DG_FLUID3D_MAX_SPLATS);
    fluid->splats[fluid->splat_count++] = *s;
    return DG_OK;
}

dg_result dg_fluid3d_set_obstacles(dg_fluid3d *fluid, const uint8_t *solid, const float *velocity) {
    static const char *fn = "dg_fluid3d_set_obstacles";
    CHECK_FLUID(fluid, fn);
    DGI_CHECK_ARG(solid || !velocity, fn, "velocity given without a solid mask");
    size_t n = fluid->cells;
    if (velocity)
        for (size_t i = 0; i < 3 * n; i++)
            if (!dgi_finite(velocity[i]))
                return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: velocity[%zu] is not finite", fn, i);
    if (!solid) {
        dgi_free(fluid->static_solid);
        dgi_free(fluid->static_velocity);
        fluid->static_solid = NULL;
        fluid->static_velocity = NULL;
    } else {
        if (!fluid->static_solid) fluid->static_solid = (uint8_t *)dgi_malloc(n);
        if (!fluid->static_solid) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory", fn);
        memcpy(fluid->static_solid, solid, n);
        if (velocity) {
            if (!fluid->static_velocity) fluid->static_velocity = (float *)dgi_malloc(3 * n * sizeof(float));
            if (!fluid->static_velocity) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory", fn);
            memcpy(fluid->static_velocity, velocity, 3 * n * sizeof(float));
        } else {
            dgi_free(fluid->static_velocity);
            fluid->static_velocity = NULL;
        }
    }
    fluid->obstacles_dirty = true;
    return upload_obstacles(fluid);
}

static bool mat_finite(const dg_mat4 *m) {
    for (int i = 0; i < 16; i++)
        if (!dgi_finite(m->m[i])) return false;
    return true;
}

dg_result dg_fluid3d_inject_mesh(dg_fluid3d *fluid, const dg_mesh_data *mesh, dg_mat4 prev_model, dg_mat4 model, float dt) {
    static const char *fn = "dg_fluid3d_inject_mesh";
    CHECK_FLUID(fluid, fn);
    DGI_CHECK_ARG(mesh, fn, "mesh is NULL");
    DGI_CHECK_ARG(mesh->vertices && mesh->vertex_count > 0, fn, "mesh has no vertices");
    DGI_CHECK_ARG(mesh->indices && mesh->index_count >= 3 && mesh->index_count % 3 == 0, fn,
                  "mesh needs a triangle list (index_count a positive multiple of 3)");
    for (uint32_t i = 0; i < mesh->index_count; i++)
        if (mesh->indices[i] >= mesh->vertex_count)
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: index %u = %u is beyond the %u vertices", fn, i,
                            mesh->indices[i], mesh->vertex_count);
    DGI_CHECK_ARG(mat_finite(&prev_model) && mat_finite(&model), fn, "a model matrix has NaN or infinite entries");
    if (!dgi_finite(dt) || dt <= 0.0f)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: dt = %g must be finite and positive", fn, (double)dt);
    size_t n = fluid->cells;
    if (!fluid->mesh_solid) {
        fluid->mesh_solid = (uint8_t *)dgi_calloc(n, 1);
        fluid->mesh_velocity = (float *)dgi_calloc(3 * n, sizeof(float));
        if (!fluid->mesh_solid || !fluid->mesh_velocity) {
            dgi_free(fluid->mesh_solid);
            dgi_free(fluid->mesh_velocity);
            fluid->mesh_solid = NULL;
            fluid->mesh_velocity = NULL;
            return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory", fn);
        }
    }
    long marked = dgi_fluid3d_voxelize(mesh, prev_model, model, dt, fluid->nx, fluid->ny, fluid->nz, fluid->mesh_solid,
                                       fluid->mesh_velocity);
    if (marked < 0) return dg_last_error_code();
    if (marked > 0) fluid->mesh_any = true;
    return DG_OK;
}

static size_t field_components(dg_fluid3d_field field) { return (size_t)dg_fluid3d_field_components(field); }

dg_result dg_fluid3d_read(dg_fluid3d *fluid, dg_fluid3d_field field, float *out, size_t count) {
    static const char *fn = "dg_fluid3d_read";
    CHECK_FLUID(fluid, fn);
    DGI_CHECK_ARG(out, fn, "out is NULL");
    DGI_CHECK_ARG((int)field >= 0 && field < DG_FLUID3D_FIELD_COUNT, fn, "field is not a dg_fluid3d_field");
    size_t need = fluid->cells * field_components(field);
    if (count < need)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: out holds %zu floats, the field needs %zu", fn, count, need);
    if (fluid->obstacles_dirty) {
        dg_result r = upload_obstacles(fluid);
        if (r != DG_OK) return r;
    }
    return fluid->ops->read(fluid, field, out);
}

dg_result dg_fluid3d_write(dg_fluid3d *fluid, dg_fluid3d_field field, const float *data, size_t count) {
    static const char *fn = "dg_fluid3d_write";
    CHECK_FLUID(fluid, fn);
    DGI_CHECK_ARG(data, fn, "data is NULL");
    DGI_CHECK_ARG((int)field >= 0 && field < DG_FLUID3D_FIELD_COUNT, fn, "field is not a dg_fluid3d_field");
    if (field == DG_FLUID3D_DIVERGENCE || field == DG_FLUID3D_VORTICITY || field == DG_FLUID3D_OBSTACLE)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: the %s field is read only%s", fn,
                        field == DG_FLUID3D_DIVERGENCE ? "divergence"
                                                       : (field == DG_FLUID3D_VORTICITY ? "vorticity" : "obstacle"),
                        field == DG_FLUID3D_OBSTACLE ? " (use dg_fluid3d_set_obstacles)" : "");
    size_t need = fluid->cells * field_components(field);
    if (count < need)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: data holds %zu floats, the field needs %zu", fn, count, need);
    for (size_t i = 0; i < need; i++)
        /* bounded as in fluid2d: a velocity near FLT_MAX overflowed the
         * CPU engine's divergence to Inf in the next step */
        if (!dgi_finite(data[i]) || fabsf(data[i]) > DG_FLUID3D_MAX_VALUE)
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: data[%zu] = %g is not finite or beyond +-%g", fn, i,
                            (double)data[i], (double)DG_FLUID3D_MAX_VALUE);
    return fluid->ops->write(fluid, field, data);
}

dg_result dg_fluid3d_clear(dg_fluid3d *fluid) {
    CHECK_FLUID(fluid, "dg_fluid3d_clear");
    fluid->splat_count = 0;
    return fluid->ops->clear(fluid);
}

dg_result dg_fluid3d_measure_divergence(dg_fluid3d *fluid, dg_fluid3d_divergence *out) {
    static const char *fn = "dg_fluid3d_measure_divergence";
    CHECK_FLUID(fluid, fn);
    DGI_CHECK_ARG(out, fn, "out is NULL");
    if (fluid->obstacles_dirty) {
        dg_result r = upload_obstacles(fluid);
        if (r != DG_OK) return r;
    }
    return fluid->ops->divergence(fluid, out);
}

dg_result dg_fluid3d_get_stats(const dg_fluid3d *fluid, dg_fluid3d_stats *out) {
    CHECK_FLUID(fluid, "dg_fluid3d_get_stats");
    DGI_CHECK_ARG(out, "dg_fluid3d_get_stats", "out is NULL");
    *out = fluid->stats;
    return DG_OK;
}

dg_result dg_fluid3d_get_texture(const dg_fluid3d *fluid, dg_fluid3d_field field, dg_fluid3d_texture_info *out) {
    static const char *fn = "dg_fluid3d_get_texture";
    CHECK_FLUID(fluid, fn);
    DGI_CHECK_ARG(out, fn, "out is NULL");
    DGI_CHECK_ARG((int)field >= 0 && field < DG_FLUID3D_FIELD_COUNT, fn, "field is not a dg_fluid3d_field");
    memset(out, 0, sizeof *out);
    return fluid->ops->texture_info(fluid, field, out);
}
