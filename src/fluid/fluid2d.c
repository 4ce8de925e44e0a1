/* fluid2d public entry points: argument validation, defaults, engine
 * choice, and the derived fields (centre velocity, divergence, vorticity)
 * computed from the stored ones the same way for both engines. */
#include "fluid/fluid2d_internal.h"

#include "fluid/blackbody.h"
#include "fluid/fluid2d_color.h"

#include "core/context_internal.h"
#include "fluid/fluid_restore.h"

#include <float.h>
#include <stdio.h>
#include <string.h>

#define F2_MAX_ITER 100000
#define F2_MAX_RATE 1e6f

const char *dg_fluid2d_engine_name(dg_fluid2d_engine e) {
    switch (e) {
    case DG_FLUID2D_ENGINE_AUTO: return "auto";
    case DG_FLUID2D_ENGINE_CPU: return "cpu";
    case DG_FLUID2D_ENGINE_GPU: return "gpu";
    }
    return "unknown";
}

const char *dg_fluid2d_storage_name(dg_fluid2d_storage s) {
    switch (s) {
    case DG_FLUID2D_STORAGE_AUTO: return "auto";
    case DG_FLUID2D_STORAGE_FLOAT32: return "rgba32f";
    case DG_FLUID2D_STORAGE_HALF: return "rgba16f";
    case DG_FLUID2D_STORAGE_FIXED8: return "fixed8";
    }
    return "unknown";
}

int dg_fluid2d_field_components(dg_fluid2d_field field) {
    switch (field) {
    case DG_FLUID2D_VELOCITY:
    case DG_FLUID2D_VELOCITY_FACES: return 2;
    case DG_FLUID2D_DYE: return 3;
    case DG_FLUID2D_PRESSURE:
    case DG_FLUID2D_TEMPERATURE:
    case DG_FLUID2D_FUEL:
    case DG_FLUID2D_DIVERGENCE:
    case DG_FLUID2D_VORTICITY:
    case DG_FLUID2D_OBSTACLE: return 1;
    case DG_FLUID2D_FIELD_COUNT: break;
    }
    return 0;
}

/* The fire ramp: entry k holds x * dg_blackbody_rgb(DGI_F2_WHITE_KELVIN * x)
 * at x = k / (DGI_F2_FIRE_RAMP - 1) (x = t / t_white, so t_white is white-hot),
 * made once; the CPU colourizer and the GPU colour pass interpolate the same
 * entries. */
const float (*dgi_f2_fire_ramp(void))[3] {
    static float ramp[DGI_F2_FIRE_RAMP][3];
    static bool made;
    if (!made) {
        for (int k = 1; k < DGI_F2_FIRE_RAMP; ++k) {
            float x = (float)k / (float)(DGI_F2_FIRE_RAMP - 1), rgb[3];
            dgi_blackbody_rgb((double)(DGI_F2_WHITE_KELVIN * x), rgb);
            for (int c = 0; c < 3; ++c) ramp[k][c] = x * rgb[c];
        }
        made = true;
    }
    return (const float(*)[3])ramp;
}

dg_vec3 dgi_f2_fire_emission(float t, float t_white) {
    dg_vec3 c = {0.0f, 0.0f, 0.0f};
    if (!(t_white > 0.0f) || !(t > 0.0f)) return c;
    const float(*ramp)[3] = dgi_f2_fire_ramp();
    float x = t / t_white;
    if (x >= 1.0f) /* hotter than white: brighter, the same colour */
        return dg_v3(ramp[DGI_F2_FIRE_RAMP - 1][0] * x, ramp[DGI_F2_FIRE_RAMP - 1][1] * x,
                     ramp[DGI_F2_FIRE_RAMP - 1][2] * x);
    float fk = x * (float)(DGI_F2_FIRE_RAMP - 1);
    int k = (int)fk;
    float a = fk - (float)k;
    c.x = ramp[k][0] + a * (ramp[k + 1][0] - ramp[k][0]);
    c.y = ramp[k][1] + a * (ramp[k + 1][1] - ramp[k][1]);
    c.z = ramp[k][2] + a * (ramp[k + 1][2] - ramp[k][2]);
    return c;
}

/* ACES filmic curve, the fit of Narkowicz (2015), then the sRGB encoding. */
static float aces_srgb(float v) {
    v = v > 0.0f ? v : 0.0f;
    float a = (v * (2.51f * v + 0.03f)) / (v * (2.43f * v + 0.59f) + 0.14f);
    a = a < 0.0f ? 0.0f : (a > 1.0f ? 1.0f : a);
    return a <= 0.0031308f ? 12.92f * a : 1.055f * powf(a, 1.0f / 2.4f) - 0.055f;
}

dg_vec3 dgi_f2_fire_display(dg_vec3 e) { return dg_v3(aces_srgb(e.x), aces_srgb(e.y), aces_srgb(e.z)); }

dg_vec3 dgi_f2_fire_color(float t, float t_white) { return dgi_f2_fire_display(dgi_f2_fire_emission(t, t_white)); }

dg_vec3 dg_fluid2d_fire_color(float t, float t_white) {
    if (!dgi_finite(t)) t = 0.0f;
    if (!dgi_finite(t_white) || t_white <= 0.0f) t_white = 4.0f;
    return dgi_f2_fire_color(t, t_white);
}

int dgi_f2_mg_levels(int w, int h) {
    /* Coarsen while both sides stay above 4 cells (the coarsest level is
     * solved by DGI_F2_COARSE_SWEEPS red-black sweeps). */
    int levels = 1;
    while (levels < 16) {
        int lw = dgi_f2_level_size(w, levels - 1), lh = dgi_f2_level_size(h, levels - 1);
        if (lw <= 4 || lh <= 4) break;
        levels++;
    }
    return levels;
}

static bool rate_ok(float x) { return dgi_finite(x) && x >= 0.0f && x <= F2_MAX_RATE; }

unsigned dgi_f2_ghosts(const dg_fluid2d_params *p, float values[DG_FLUID2D_EDGE_COUNT][4]) {
    unsigned mask = 0;
    for (int e = 0; e < DG_FLUID2D_EDGE_COUNT; ++e) {
        bool inflow = p->inflow[e].speed != 0.0f;
        float d = inflow ? p->inflow[e].density : 0.0f;
        values[e][0] = values[e][1] = values[e][2] = d;
        values[e][3] = inflow ? p->inflow[e].temperature : 0.0f;
        if (inflow || (p->open_edges & (1u << e))) mask |= 1u << e;
    }
    return mask;
}

/* Inflow edges: finite values in range, not also open, and a way out for
 * what flows in (an open edge, or inflows that balance over the edges'
 * lengths). Messages as fluid3d's check_inflow. */
dg_result dgi_f2_check_inflow(const char *fn, const dg_fluid2d_params *p, int w, int h) {
    const double length[2] = {(double)h, (double)w};
    double net = 0.0, total = 0.0;
    for (int e = 0; e < DG_FLUID2D_EDGE_COUNT; ++e) {
        const dg_fluid_inflow *in = &p->inflow[e];
        if (!dgi_finite(in->speed) || !dgi_finite(in->density) || !dgi_finite(in->temperature))
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: params.inflow[%d] is not finite", fn, e);
        if (fabsf(in->speed) > DG_FLUID2D_MAX_FORCE || in->density < 0.0f || in->density > DG_FLUID2D_MAX_AMOUNT ||
            fabsf(in->temperature) > DG_FLUID2D_MAX_AMOUNT)
            return dgi_fail(DG_ERR_INVALID_ARGUMENT,
                            "%s: params.inflow[%d] = (speed %g, density %g, temperature %g) is outside |speed| <= %g, "
                            "0 <= density <= %g, |temperature| <= %g",
                            fn, e, (double)in->speed, (double)in->density, (double)in->temperature,
                            (double)DG_FLUID2D_MAX_FORCE, (double)DG_FLUID2D_MAX_AMOUNT, (double)DG_FLUID2D_MAX_AMOUNT);
        if (in->speed == 0.0f && (in->density != 0.0f || in->temperature != 0.0f))
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: params.inflow[%d] carries smoke or heat but has speed 0", fn, e);
        if (in->speed != 0.0f && (p->open_edges & (1u << e)))
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: edge %d is both open and an inflow", fn, e);
        net += (double)in->speed * length[e / 2];
        total += fabs((double)in->speed) * length[e / 2];
    }
    if (total > 0.0 && p->open_edges == 0 && fabs(net) > 1e-6 * total)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT,
                        "%s: the inflows bring %g cells^2/s into a box with no open edge (open one, or balance them)", fn,
                        net);
    return DG_OK;
}

dg_result dgi_f2_resolve_params(const dg_fluid2d_params *in, dg_fluid2d_params *out, const char *fn) {
    dg_fluid2d_params p;
    if (in) p = *in;
    else memset(&p, 0, sizeof p);
    if ((int)p.pressure < 0 || p.pressure > DG_FLUID2D_PRESSURE_MULTIGRID)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: unknown pressure solver %d", fn, (int)p.pressure);
    if ((int)p.adaptive < 0 || p.adaptive > DG_FLUID2D_ADAPTIVE_TIME)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: unknown adaptive mode %d", fn, (int)p.adaptive);
    if ((int)p.advection < 0 || p.advection > DG_FLUID2D_ADVECT_MACCORMACK)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: unknown advection scheme %d", fn, (int)p.advection);
    if (p.iterations < 0 || p.iterations > F2_MAX_ITER)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: iterations %d out of range 0..%d (0 = default)", fn,
                        p.iterations, F2_MAX_ITER);
    if (p.multigrid_smooth < 0 || p.multigrid_smooth > 64)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: multigrid_smooth %d out of range 0..64", fn,
                        p.multigrid_smooth);
    if (p.check_interval < 0 || p.check_interval > F2_MAX_ITER)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: check_interval %d is negative or huge", fn, p.check_interval);
    if (!rate_ok(p.divergence_target) || !rate_ok(p.time_budget_ms))
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: divergence_target / time_budget_ms must be finite and >= 0",
                        fn);
    const float rates[] = {p.velocity_dissipation, p.dye_dissipation, p.temperature_dissipation,
                           p.fuel_dissipation,     p.burn_rate,       p.burn_heat,
                           p.burn_smoke};
    for (size_t k = 0; k < sizeof rates / sizeof rates[0]; ++k)
        if (!rate_ok(rates[k]))
            return dgi_fail(DG_ERR_INVALID_ARGUMENT,
                            "%s: dissipation rates and burn_rate/burn_heat/burn_smoke must be finite and >= 0", fn);
    const float any[] = {p.vorticity,   p.buoyancy_temperature, p.buoyancy_density, p.gravity.x,
                         p.gravity.y,   p.ignition_temperature, p.smoke_color.x,    p.smoke_color.y,
                         p.smoke_color.z};
    for (size_t k = 0; k < sizeof any / sizeof any[0]; ++k)
        if (!dgi_finite(any[k]) || fabsf(any[k]) > 1e9f)
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: a force, ignition or colour parameter is NaN, Inf or huge",
                            fn);
    /* Forces beyond DG_FLUID2D_MAX_FORCE overflow float within a step (1e9
     * gave NaN on the GPU and 1e27 on the CPU). */
    const float forces[] = {p.vorticity, p.buoyancy_temperature, p.buoyancy_density, p.gravity.x, p.gravity.y};
    for (size_t k = 0; k < sizeof forces / sizeof forces[0]; ++k)
        if (fabsf(forces[k]) > DG_FLUID2D_MAX_FORCE)
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: vorticity, buoyancy and gravity must be within +-%g (got %g)", fn,
                            (double)DG_FLUID2D_MAX_FORCE, (double)forces[k]);
    if (fabsf(p.ignition_temperature) > DG_FLUID2D_MAX_AMOUNT || p.burn_heat > DG_FLUID2D_MAX_AMOUNT ||
        p.burn_smoke > DG_FLUID2D_MAX_AMOUNT)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: ignition_temperature, burn_heat and burn_smoke must be within %g", fn,
                        (double)DG_FLUID2D_MAX_AMOUNT);
    if (p.vorticity < 0.0f)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: vorticity strength must be >= 0", fn);
    if (p.open_edges & ~DG_FLUID2D_OPEN_ALL)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: open_edges has unknown bits 0x%x", fn, p.open_edges);
    bool mg = p.pressure == DG_FLUID2D_PRESSURE_MULTIGRID;
    if (p.iterations == 0) p.iterations = p.adaptive ? (mg ? 20 : 500) : (mg ? 2 : 20);
    if (p.multigrid_smooth == 0) p.multigrid_smooth = 2;
    if (p.divergence_target == 0.0f) p.divergence_target = 0.01f;
    if (p.time_budget_ms == 0.0f) p.time_budget_ms = 2.0f;
    if (p.check_interval == 0) p.check_interval = mg ? 1 : 10;
    if (p.burn_heat == 0.0f) p.burn_heat = 1.0f;
    if (p.burn_smoke == 0.0f) p.burn_smoke = 1.0f;
    if (p.smoke_color.x == 0.0f && p.smoke_color.y == 0.0f && p.smoke_color.z == 0.0f)
        p.smoke_color = dg_v3(0.25f, 0.25f, 0.25f);
    *out = p;
    return DG_OK;
}

dg_fluid2d_desc dg_fluid2d_desc_default(void) {
    dg_fluid2d_desc d;
    memset(&d, 0, sizeof d);
    d.width = 64;
    d.height = 64;
    d.fixed_ranges.velocity = 512.0f;
    d.fixed_ranges.pressure = 256.0f;
    d.fixed_ranges.scalar = 8.0f;
    dgi_f2_resolve_params(NULL, &d.params, "dg_fluid2d_desc_default");
    return d;
}

/* ~85 lines: the desc's refusals with their documented ranges, then the engine's ops table and init. */
dg_result dg_fluid2d_create(dg_context *ctx, const dg_fluid2d_desc *desc_in, dg_fluid2d **out) {
    static const char *fn = "dg_fluid2d_create";
    if (!out) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: out is NULL", fn);
    *out = NULL;
    if (!desc_in) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: desc is NULL (it must name the grid size)", fn);
    dg_fluid2d_desc d = *desc_in;
    if (d.width < 2 || d.height < 2)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: grid %d x %d is too small (at least 2 x 2)", fn, d.width,
                        d.height);
    if (d.width > DG_FLUID2D_MAX_SIZE || d.height > DG_FLUID2D_MAX_SIZE)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: grid %d x %d exceeds the maximum side %d", fn, d.width,
                        d.height, DG_FLUID2D_MAX_SIZE);
    if ((int)d.engine < 0 || d.engine > DG_FLUID2D_ENGINE_GPU)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: unknown engine %d", fn, (int)d.engine);
    if ((int)d.storage < 0 || d.storage > DG_FLUID2D_STORAGE_FIXED8)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: unknown storage %d", fn, (int)d.storage);
    if (d.threads < 0 || d.threads > 16)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: threads %d out of range 0..16", fn, d.threads);
    float *ranges[3] = {&d.fixed_ranges.velocity, &d.fixed_ranges.pressure, &d.fixed_ranges.scalar};
    const float range_default[3] = {512.0f, 256.0f, 8.0f};
    for (int k = 0; k < 3; ++k) {
        if (!dgi_finite(*ranges[k]) || *ranges[k] < 0.0f || *ranges[k] > 1e9f)
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: fixed_ranges must be finite and >= 0", fn);
        if (*ranges[k] == 0.0f) *ranges[k] = range_default[k];
    }
    dg_fluid2d_params params;
    dg_result r = dgi_f2_resolve_params(&d.params, &params, fn);
    if (r == DG_OK) r = dgi_f2_check_inflow(fn, &params, d.width, d.height);
    if (r != DG_OK) return r;
    d.params = params;

    dg_fluid2d_engine kind = d.engine;
    if (kind == DG_FLUID2D_ENGINE_GPU) {
        if (!ctx) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: the GPU engine needs a context (ctx is NULL)", fn);
        if (!dgi_is_shader(ctx))
            return dgi_fail(DG_ERR_UNSUPPORTED,
                            "%s: the GPU engine needs the shader backend (ES 2.0+); this %s context has the fixed "
                            "backend, use the CPU engine",
                            fn, dg_profile_name(ctx->profile));
        r = dgi_fluid2d_gpu_check(ctx, d.storage, &d.storage, fn);
        if (r != DG_OK) return r;
    } else if (kind == DG_FLUID2D_ENGINE_AUTO) {
        kind = DG_FLUID2D_ENGINE_CPU;
        if (ctx && dgi_is_shader(ctx)) {
            dg_fluid2d_storage s = d.storage;
            bool quiet_ok = dgi_fluid2d_gpu_check(ctx, d.storage, &s, fn) == DG_OK;
            if (quiet_ok) {
                kind = DG_FLUID2D_ENGINE_GPU;
                d.storage = s;
            } else {
                dg_clear_error();
                dgi_log(DG_LOG_INFO, "%s: no GPU storage path on this context, using the CPU engine", fn);
            }
        }
    }
    if (kind == DG_FLUID2D_ENGINE_GPU) {
        if (d.storage == DG_FLUID2D_STORAGE_FIXED8 && params.pressure == DG_FLUID2D_PRESSURE_MULTIGRID)
            return dgi_fail(DG_ERR_UNSUPPORTED,
                            "%s: the multigrid solver needs float storage; the FIXED8 path has Jacobi only", fn);
        int max = ctx->caps.max_texture_size;
        if (d.width > max || d.height > max)
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: grid %d x %d exceeds the max texture size %d", fn,
                            d.width, d.height, max);
    } else {
        d.storage = DG_FLUID2D_STORAGE_FLOAT32;
        if (ctx && !dgi_is_shader(ctx) && !dgi_is_fixed(ctx))
            return dgi_fail(DG_ERR_STATE, "%s: context has no backend", fn);
    }
    d.engine = kind;

    dg_fluid2d *f = dgi_calloc(1, sizeof *f);
    if (!f) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory", fn);
    f->ctx = ctx;
    dgi_context_attach(ctx, f);
    dgi_context_on_restore(ctx, f, dgi_fluid2d_restore);
    f->w = d.width;
    f->h = d.height;
    f->desc = d;
    f->params = params;
    f->engine_kind = kind;
    r = kind == DG_FLUID2D_ENGINE_GPU ? dgi_fluid2d_gpu_init(f) : dgi_fluid2d_cpu_init(f);
    if (r != DG_OK) {
        dgi_context_detach(ctx, f);
        dgi_free(f);
        return r;
    }
    *out = f;
    return DG_OK;
}

void dg_fluid2d_destroy(dg_fluid2d *f) {
    if (!f) return;
    dgi_f2_light_destroy(f->light);
    if (f->ops) f->ops->destroy(f);
    dgi_free(f->static_solid);
    dgi_free(f->static_vel);
    dgi_free(f->snapshot);
    dgi_context_detach(f->ctx, f); /* after the engine's last GL call */
    dgi_free(f);
}

/* A GPU simulation whose context was destroyed is detached: its calls
 * return DG_ERR_NO_CONTEXT (the CPU engine runs on, without rendering). */
static dg_result dgi_f2_detached(const dg_fluid2d *f, const char *fn) {
    if (f->engine_kind == DG_FLUID2D_ENGINE_GPU && dgi_context_gone(f->ctx))
        return dgi_fail(DG_ERR_NO_CONTEXT, "%s: the simulation's context was destroyed", fn);
    if (f->engine_kind == DG_FLUID2D_ENGINE_GPU && dgi_context_lost(f->ctx))
        return dgi_fail(DG_ERR_CONTEXT_LOST, "%s: the GL context was lost", fn);
    if (!f->ops) return dgi_fail(DG_ERR_STATE, "%s: the engine could not be made again after a context loss", fn);
    return DG_OK;
}
#define F2_CHECK_ATTACHED(f, fn)                        \
    do {                                                \
        dg_result attached_ = dgi_f2_detached((f), fn); \
        if (attached_ != DG_OK) return attached_;       \
    } while (0)

dg_result dg_fluid2d_set_params(dg_fluid2d *f, const dg_fluid2d_params *params) {
    static const char *fn = "dg_fluid2d_set_params";
    if (!f) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: fluid is NULL", fn);
    if (!params) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: params is NULL", fn);
    dg_fluid2d_params p;
    dg_result r = dgi_f2_resolve_params(params, &p, fn);
    if (r == DG_OK) r = dgi_f2_check_inflow(fn, &p, f->w, f->h);
    if (r != DG_OK) return r;
    if (f->engine_kind == DG_FLUID2D_ENGINE_GPU && f->desc.storage == DG_FLUID2D_STORAGE_FIXED8 &&
        p.pressure == DG_FLUID2D_PRESSURE_MULTIGRID)
        return dgi_fail(DG_ERR_UNSUPPORTED, "%s: the multigrid solver needs float storage; the FIXED8 path has Jacobi only",
                        fn);
    bool open_changed = p.open_edges != f->params.open_edges;
    f->params = p;
    f->desc.params = p;
    if (open_changed) return f->ops->obstacles_changed(f);
    return DG_OK;
}

dg_result dg_fluid2d_get_params(const dg_fluid2d *f, dg_fluid2d_params *out) {
    if (!f || !out) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_fluid2d_get_params: fluid or out is NULL");
    *out = f->params;
    return DG_OK;
}

dg_result dg_fluid2d_get_info(const dg_fluid2d *f, dg_fluid2d_info *out) {
    if (!f || !out) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_fluid2d_get_info: fluid or out is NULL");
    memset(out, 0, sizeof *out);
    out->engine = f->engine_kind;
    out->storage = f->desc.storage;
    out->width = f->w;
    out->height = f->h;
    out->threads = 1;
    if (f->ops) f->ops->info(f, out); /* NULL: not made again after a context loss */
    return DG_OK;
}

void dg_fluid2d_size(const dg_fluid2d *f, int *width, int *height) {
    if (width) *width = f ? f->w : 0;
    if (height) *height = f ? f->h : 0;
}

dg_fluid2d_engine dg_fluid2d_get_engine(const dg_fluid2d *f) {
    return f ? f->engine_kind : DG_FLUID2D_ENGINE_AUTO;
}

dg_result dg_fluid2d_step(dg_fluid2d *f, float dt) {
    static const char *fn = "dg_fluid2d_step";
    if (!f) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: fluid is NULL", fn);
    F2_CHECK_ATTACHED(f, fn);
    if (!dgi_finite(dt) || dt <= 0.0f || dt > DG_FLUID2D_MAX_DT)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: dt %g must be in (0, %g] seconds", fn, (double)dt, (double)DG_FLUID2D_MAX_DT);
    double t0 = dg_time_seconds();
    dg_result r = f->ops->step(f, dt);
    f->splats.count = 0;
    f->mesh_injected = false;
    if (r != DG_OK) return r;
    f->stats.steps++;
    f->stats.step_seconds = dg_time_seconds() - t0;
    return DG_OK;
}

dg_result dg_fluid2d_splat(dg_fluid2d *f, const dg_fluid2d_splat_desc *s) {
    static const char *fn = "dg_fluid2d_splat";
    if (!f || !s) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: fluid or splat is NULL", fn);
    /* The radius bounds keep 1 / radius^2 finite (1e-30 filled the fields
     * with NaN) and the CPU engine's cell box within int (1e9 was dropped
     * there and applied on the GPU). */
    if (!dgi_finite(s->radius) || s->radius < DG_FLUID2D_SPLAT_RADIUS_MIN || s->radius > DG_FLUID2D_SPLAT_RADIUS_MAX)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: radius %g outside %g..%g cells", fn, (double)s->radius,
                        (double)DG_FLUID2D_SPLAT_RADIUS_MIN, (double)DG_FLUID2D_SPLAT_RADIUS_MAX);
    const float pos[] = {s->position.x, s->position.y};
    for (size_t k = 0; k < 2; ++k)
        if (!dgi_finite(pos[k]) || fabsf(pos[k]) > DG_FLUID2D_MAX_COORD)
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: position is NaN, infinite or beyond +-%g cells", fn,
                            (double)DG_FLUID2D_MAX_COORD);
    const float v[] = {s->velocity.x, s->velocity.y, s->dye.x, s->dye.y, s->dye.z, s->temperature, s->fuel};
    for (size_t k = 0; k < sizeof v / sizeof v[0]; ++k)
        if (!dgi_finite(v[k]) || fabsf(v[k]) > DG_FLUID2D_MAX_AMOUNT)
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: velocity, dye, temperature or fuel is NaN, infinite or beyond +-%g",
                            fn, (double)DG_FLUID2D_MAX_AMOUNT);
    if (f->splats.count >= DG_FLUID2D_MAX_SPLATS)
        return dgi_fail(DG_ERR_STATE, "%s: more than %d splats before one step", fn, DG_FLUID2D_MAX_SPLATS);
    f->splats.s[f->splats.count++] = *s;
    return DG_OK;
}

dg_result dg_fluid2d_set_obstacles(dg_fluid2d *f, const uint8_t *solid, const float *velocity) {
    static const char *fn = "dg_fluid2d_set_obstacles";
    if (!f) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: fluid is NULL", fn);
    F2_CHECK_ATTACHED(f, fn);
    size_t n = (size_t)f->w * (size_t)f->h;
    if (!solid) {
        if (velocity) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: velocity given without a solid mask", fn);
        dgi_free(f->static_solid);
        dgi_free(f->static_vel);
        f->static_solid = NULL;
        f->static_vel = NULL;
        return f->ops->obstacles_changed(f);
    }
    if (velocity)
        for (size_t i = 0; i < 2 * n; ++i)
            if (!dgi_finite(velocity[i]) || fabsf(velocity[i]) > 1e9f)
                return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: obstacle velocity %zu is NaN, Inf or huge", fn, i);
    uint8_t *m = dgi_malloc(n);
    float *vel = velocity ? dgi_malloc(2 * n * sizeof(float)) : NULL;
    if (!m || (velocity && !vel)) {
        dgi_free(m);
        dgi_free(vel);
        return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory", fn);
    }
    for (size_t i = 0; i < n; ++i) m[i] = solid[i] ? 1 : 0;
    if (vel) memcpy(vel, velocity, 2 * n * sizeof(float));
    dgi_free(f->static_solid);
    dgi_free(f->static_vel);
    f->static_solid = m;
    f->static_vel = vel;
    return f->ops->obstacles_changed(f);
}

dg_result dg_fluid2d_inject_mesh(dg_fluid2d *f, const dg_mesh_data *mesh, dg_mat4 prev_mvp, dg_mat4 cur_mvp,
                                 float dt) {
    static const char *fn = "dg_fluid2d_inject_mesh";
    if (!f || !mesh) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: fluid or mesh is NULL", fn);
    F2_CHECK_ATTACHED(f, fn);
    if (!mesh->vertices || !mesh->indices || mesh->vertex_count == 0 || mesh->index_count == 0)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: mesh has no vertices or indices", fn);
    if (mesh->index_count % 3 != 0)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: index_count %u is not a multiple of 3", fn, mesh->index_count);
    for (uint32_t k = 0; k < mesh->index_count; ++k)
        if (mesh->indices[k] >= mesh->vertex_count)
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: index %u = %u is out of range (%u vertices)", fn, k,
                            mesh->indices[k], mesh->vertex_count);
    if (!dg_mat4_is_finite(&prev_mvp) || !dg_mat4_is_finite(&cur_mvp))
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: a matrix has NaN or infinite entries", fn);
    /* The GPU clips what crosses the eye plane and the CPU rasteriser does
     * not, and coordinates of 1e10 overflow the CPU's cell arithmetic: both
     * rasterised such meshes differently. Refused, the same on both. */
    const dg_mat4 *mats[2] = {&prev_mvp, &cur_mvp};
    for (uint32_t v = 0; v < mesh->vertex_count; ++v) {
        const float *p = mesh->vertices[v].position;
        for (int k = 0; k < 2; ++k) {
            const float *m = mats[k]->m;
            double c[4];
            for (int r = 0; r < 4; ++r)
                c[r] = (double)m[r] * p[0] + (double)m[4 + r] * p[1] + (double)m[8 + r] * p[2] + (double)m[12 + r];
            if (!(c[3] > 0.0))
                return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: vertex %u is on or behind the eye plane (clip w %g under %s_mvp): clip the mesh first",
                                fn, v, c[3], k ? "cur" : "prev");
            if (!(fabs(c[0]) <= DG_FLUID2D_MAX_NDC * c[3]) || !(fabs(c[1]) <= DG_FLUID2D_MAX_NDC * c[3]))
                return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: vertex %u projects beyond +-%g of the grid (NDC) under %s_mvp", fn, v,
                                (double)DG_FLUID2D_MAX_NDC, k ? "cur" : "prev");
        }
    }
    if (!dgi_finite(dt) || dt <= 0.0f)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: dt %g must be finite and > 0", fn, (double)dt);
    dg_result r = f->ops->inject_mesh(f, mesh, &prev_mvp, &cur_mvp, dt);
    if (r == DG_OK) f->mesh_injected = true;
    return r;
}

/* ---- Fields ------------------------------------------------------------- */

dg_result dgi_f2_read_raw(dg_fluid2d *f, dg_fluid2d_field field, float *out) {
    return f->ops->read(f, field, out);
}

static dg_result derived_field(dg_fluid2d *f, dg_fluid2d_field field, float *out) {
    const int w = f->w, h = f->h;
    const size_t n = (size_t)w * (size_t)h;
    const unsigned open = f->params.open_edges;
    float *faces = dgi_malloc(2 * n * sizeof(float));
    float *solid = dgi_malloc(n * sizeof(float));
    if (!faces || !solid) {
        dgi_free(faces);
        dgi_free(solid);
        return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_read: out of memory");
    }
    dg_result r = f->ops->read(f, DG_FLUID2D_VELOCITY_FACES, faces);
    if (r == DG_OK) r = f->ops->read_solid(f, solid);
    if (r != DG_OK) {
        dgi_free(faces);
        dgi_free(solid);
        return r;
    }
    const float in_left = dgi_f2_inflow_face(&f->params, 0), in_bottom = dgi_f2_inflow_face(&f->params, 2);
#define U(i, j) faces[2 * ((size_t)(j) * (size_t)w + (size_t)(i))]
#define V(i, j) faces[2 * ((size_t)(j) * (size_t)w + (size_t)(i)) + 1]
    for (int j = 0; j < h; ++j) {
        for (int i = 0; i < w; ++i) {
            size_t c = (size_t)j * (size_t)w + (size_t)i;
            /* The left face of column 0 and bottom face of row 0 are walls
             * (zero, or an inflow's speed) when closed; open, the flow
             * continues. */
            float ul = i > 0 ? U(i - 1, j) : ((open & DG_FLUID2D_OPEN_LEFT) ? U(0, j) : in_left);
            float vb = j > 0 ? V(i, j - 1) : ((open & DG_FLUID2D_OPEN_BOTTOM) ? V(i, 0) : in_bottom);
            if (field == DG_FLUID2D_VELOCITY) {
                out[2 * c] = 0.5f * (U(i, j) + ul);
                out[2 * c + 1] = 0.5f * (V(i, j) + vb);
            } else if (field == DG_FLUID2D_DIVERGENCE) {
                int kind = solid[c] != 0.0f ? DGI_F2_SOLID : dgi_f2_kind(NULL, w, h, open, i, j);
                out[c] = kind == DGI_F2_FLUID ? (U(i, j) - ul) + (V(i, j) - vb) : 0.0f;
            } else if (field == DG_FLUID2D_VORTICITY) {
                /* Mean of the curls at the four corners, with the faces
                 * beyond the grid clamped as in the solver. */
                float acc = 0.0f;
                for (int b = j - 1; b <= j; ++b)
                    for (int a = i - 1; a <= i; ++a) {
                        int a0 = a < 0 ? 0 : a, a1 = a + 1 > w - 1 ? w - 1 : a + 1;
                        int b0 = b < 0 ? 0 : b, b1 = b + 1 > h - 1 ? h - 1 : b + 1;
                        acc += (V(a1, b0) - V(a0, b0)) - (U(a0, b1) - U(a0, b0));
                    }
                out[c] = 0.25f * acc;
            } else { /* OBSTACLE */
                out[c] = solid[c] != 0.0f ? 1.0f : 0.0f;
            }
        }
    }
#undef U
#undef V
    dgi_free(faces);
    dgi_free(solid);
    return DG_OK;
}

dg_result dg_fluid2d_read(dg_fluid2d *f, dg_fluid2d_field field, float *out, size_t count) {
    static const char *fn = "dg_fluid2d_read";
    if (!f || !out) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: fluid or out is NULL", fn);
    F2_CHECK_ATTACHED(f, fn);
    int comps = dg_fluid2d_field_components(field);
    if (comps == 0) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: unknown field %d", fn, (int)field);
    size_t need = (size_t)f->w * (size_t)f->h * (size_t)comps;
    if (count < need)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: out holds %zu floats, field needs %zu", fn, count, need);
    switch (field) {
    case DG_FLUID2D_VELOCITY:
    case DG_FLUID2D_DIVERGENCE:
    case DG_FLUID2D_VORTICITY: return derived_field(f, field, out);
    case DG_FLUID2D_OBSTACLE: return f->ops->read_solid(f, out);
    default: return f->ops->read(f, field, out);
    }
}

dg_result dg_fluid2d_write(dg_fluid2d *f, dg_fluid2d_field field, const float *data, size_t count) {
    static const char *fn = "dg_fluid2d_write";
    if (!f || !data) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: fluid or data is NULL", fn);
    F2_CHECK_ATTACHED(f, fn);
    int comps = dg_fluid2d_field_components(field);
    if (comps == 0) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: unknown field %d", fn, (int)field);
    if (field == DG_FLUID2D_DIVERGENCE || field == DG_FLUID2D_VORTICITY || field == DG_FLUID2D_OBSTACLE)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: field %d is read only (use dg_fluid2d_set_obstacles for solids)",
                        fn, (int)field);
    const int w = f->w, h = f->h;
    size_t n = (size_t)w * (size_t)h, need = n * (size_t)comps;
    if (count < need)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: data holds %zu floats, field needs %zu", fn, count, need);
    for (size_t k = 0; k < need; ++k)
        if (!dgi_finite(data[k]) || fabsf(data[k]) > 1e12f)
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: value %zu is NaN, infinite or huge", fn, k);
    if (field != DG_FLUID2D_VELOCITY) return f->ops->write(f, field, data);
    float *faces = dgi_malloc(2 * n * sizeof(float));
    if (!faces) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory", fn);
    const unsigned open = f->params.open_edges;
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i) {
            size_t c = (size_t)j * (size_t)w + (size_t)i;
            float u, v;
            if (i + 1 < w) u = 0.5f * (data[2 * c] + data[2 * (c + 1)]);
            else u = (open & DG_FLUID2D_OPEN_RIGHT) ? data[2 * c] : dgi_f2_inflow_face(&f->params, 1);
            if (j + 1 < h) v = 0.5f * (data[2 * c + 1] + data[2 * (c + (size_t)w) + 1]);
            else v = (open & DG_FLUID2D_OPEN_TOP) ? data[2 * c + 1] : dgi_f2_inflow_face(&f->params, 3);
            faces[2 * c] = u;
            faces[2 * c + 1] = v;
        }
    dg_result r = f->ops->write(f, DG_FLUID2D_VELOCITY_FACES, faces);
    dgi_free(faces);
    return r;
}

dg_result dg_fluid2d_clear(dg_fluid2d *f) {
    if (!f) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_fluid2d_clear: fluid is NULL");
    F2_CHECK_ATTACHED(f, "dg_fluid2d_clear");
    f->splats.count = 0;
    return f->ops->clear(f);
}

dg_result dg_fluid2d_measure_divergence(dg_fluid2d *f, dg_fluid2d_divergence *out) {
    if (!f || !out) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_fluid2d_measure_divergence: fluid or out is NULL");
    F2_CHECK_ATTACHED(f, "dg_fluid2d_measure_divergence");
    return f->ops->measure_divergence(f, out);
}

dg_result dg_fluid2d_get_stats(const dg_fluid2d *f, dg_fluid2d_stats *out) {
    if (!f || !out) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_fluid2d_get_stats: fluid or out is NULL");
    *out = f->stats;
    return DG_OK;
}

/* The light direction and the light stages of a render desc: ranges,
 * defaults, and the pipelines that run them. */
static dg_result resolve_light(const dg_fluid2d *f, dg_fluid2d_render_desc *d, const char *fn) {
    const float vals[] = {d->bloom, d->bloom_threshold, d->bloom_radius, d->rays, d->rays_length};
    const float max[] = {16.0f, 1.0f, 5.0f, 1.0f, 1e4f};
    static const char *const names[] = {"bloom", "bloom_threshold", "bloom_radius", "rays", "rays_length"};
    for (size_t k = 0; k < sizeof vals / sizeof vals[0]; ++k)
        if (!dgi_finite(vals[k]) || vals[k] < 0.0f || vals[k] > max[k])
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: %s %g is outside 0..%g", fn, names[k], (double)vals[k],
                            (double)max[k]);
    float lx = d->light_direction.x, ly = d->light_direction.y;
    if (!dgi_finite(lx) || !dgi_finite(ly) || fabsf(lx) > 1e6f || fabsf(ly) > 1e6f)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: light_direction must be finite", fn);
    float len = sqrtf(lx * lx + ly * ly);
    d->light_direction = len > 1e-6f ? (dg_vec2){lx / len, ly / len} : (dg_vec2){0.0f, 1.0f};
    if (d->bloom_threshold == 0.0f) d->bloom_threshold = 0.6f;
    if (d->bloom_radius == 0.0f) d->bloom_radius = 2.0f;
    if (d->rays_length == 0.0f) d->rays_length = 0.25f * (float)(f->w > f->h ? f->w : f->h);
    if ((d->bloom > 0.0f || d->rays > 0.0f) && dg_context_backend(f->ctx) == DG_BACKEND_FIXED)
        return dgi_fail(DG_ERR_UNSUPPORTED, "%s: bloom and rays need ES 2.0 or 3.x (this context is ES 1.1)", fn);
    return DG_OK;
}

dg_result dg_fluid2d_render(dg_fluid2d *f, const dg_fluid2d_render_desc *desc_in) {
    static const char *fn = "dg_fluid2d_render";
    if (!f) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: fluid is NULL", fn);
    if (!f->ctx)
        return dgi_fail(DG_ERR_STATE, "%s: the simulation was created without a context, so it cannot render", fn);
    DGI_CHECK_ALIVE(f->ctx, fn);
    dg_fluid2d_render_desc d;
    if (desc_in) d = *desc_in;
    else memset(&d, 0, sizeof d);
    if ((int)d.view < 0 || d.view > DG_FLUID2D_VIEW_OBSTACLES)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: unknown view %d", fn, (int)d.view);
    const float vals[] = {d.density_scale, d.fire_intensity, d.fire_temperature, d.velocity_scale, d.pressure_scale};
    for (size_t k = 0; k < sizeof vals / sizeof vals[0]; ++k)
        if (!dgi_finite(vals[k]) || vals[k] < 0.0f || vals[k] > 1e9f)
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: scales must be finite and >= 0", fn);
    if (d.width < 0 || d.height < 0 || d.width > 65536 || d.height > 65536)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: rectangle %d x %d is negative or huge", fn, d.width, d.height);
    if (d.density_scale == 0.0f) d.density_scale = 2.0f;
    if (d.fire_intensity == 0.0f) d.fire_intensity = 1.0f;
    if (d.fire_temperature == 0.0f) d.fire_temperature = 4.0f;
    if (d.velocity_scale == 0.0f) d.velocity_scale = 0.5f * (float)(f->w > f->h ? f->w : f->h);
    if (d.pressure_scale == 0.0f) d.pressure_scale = 1.0f;
    dg_result lr = resolve_light(f, &d, fn);
    if (lr != DG_OK) return lr;
    dgi_ensure_current(f->ctx);
    int vp[4];
    if (d.width == 0 || d.height == 0) {
        glGetIntegerv(GL_VIEWPORT, vp);
    } else { /* the caller's pixels; a supersampled default framebuffer has scale x as many */
        int scale = dgi_fb_scale(f->ctx);
        vp[0] = d.x * scale;
        vp[1] = d.y * scale;
        vp[2] = d.width * scale;
        vp[3] = d.height * scale;
    }
    return f->ops->render(f, &d, vp);
}
