/* fluid2d GPU engine: the step of dmgl/fluid2d.h in fragment shaders on
 * the shader backend (ES 2.0 and ES 3.x).
 *
 * Storage: two logical RGBA fields, VP = (u, v, q, fuel) and S = (dye r,
 * g, b, temperature), ping-ponged through a small pool of textures (a pass
 * writes a free texture and frees the one it replaced, so the pool holds
 * the fields plus one scratch texture). Float storage keeps a logical field
 * in one RGBA32F/RGBA16F texture; the FIXED8 path in two RGBA8 textures
 * (x, y and z, w as 16 bits each) and runs one draw per half it writes.
 * Obstacles live in a third texture (velocity, solid) when there are any.
 *
 * Passes per step (Jacobi with N iterations): velocity + forces + fuel (1),
 * ceil(N / 2) Jacobi passes of two sweeps each (the divergence is
 * recomputed from the texels they fetch anyway, so it needs no texture and
 * no pass), gradient subtraction (1), scalars + combustion (1), with fire
 * the burned fuel taken from VP (1). MacCormack
 * adds one prediction per advected field; the fixed-point path doubles the
 * draws that write both halves.
 *
 * Bands: llvmpipe rasterises 64x64-pixel tiles, one tile per thread, so a
 * grid within one tile (64x64 and smaller) runs every pass on one core.
 * There the field textures hold the grid in B bands of h / B rows side by
 * side (a 64x64 grid as 128x32): the same texels, over B tiles. The
 * shaders map cells to texels (DG_BANDS), and sample bilinearly by hand,
 * since the texture unit would filter across a band's edge. Measured at
 * 64x64 on 2 cores (one run): a 13-fetch pass 0.21 -> 0.15 ms, a one-fetch
 * pass unchanged at 0.11 ms; a 20-sweep step 1.2-1.8x the steps per second
 * (bench: bands_speedup). Obstacles, multigrid levels and the colour
 * target stay plain; GPUs always get one band.
 *
 * Why two sweeps per pass: on llvmpipe a pass costs ~0.1 ms before any
 * work, and a fragment's sweep fetches 5 texels; two fused sweeps fetch 13
 * (the diamond of radius 2) and save a pass. Measured at 64x64 with 20
 * sweeps (ES 3, one run): 1, 2, 3, 4 sweeps per pass gave 4.4, 3.5, 3.7,
 * 4.1 ms per step. On tiled mobile GPUs a pass also costs a tile resolve,
 * and the extra fetches hit the texture cache. */
#include "fluid/fluid2d_gpu_internal.h"
#include "fluid/fluid2d_color.h"

#include "core/texture_internal.h"

#include <float.h>
#include <stdlib.h>
#include <stdio.h>
#include <string.h>

bool dgi_f2_gpu_force_manual_filter = false;
int dgi_f2_gpu_bands = 0;
dgi_f2_gpu_pass_profile *dgi_f2_gpu_profile = NULL;
int dgi_f2_gpu_fused_sweeps = DGI_F2_FUSED_SWEEPS;

/* ---- Storage choice ------------------------------------------------------------ */

dg_result dgi_fluid2d_gpu_check(dg_context *ctx, dg_fluid2d_storage storage, dg_fluid2d_storage *resolved,
                                const char *fn) {
    const dg_caps *c = &ctx->caps;
    switch (storage) {
    case DG_FLUID2D_STORAGE_AUTO:
        if (c->float_render && c->float_texture) *resolved = DG_FLUID2D_STORAGE_FLOAT32;
        else if (c->half_float_render && c->half_float_texture) *resolved = DG_FLUID2D_STORAGE_HALF;
        else if (c->highp_fragment) {
            *resolved = DG_FLUID2D_STORAGE_FIXED8;
            dgi_log(DG_LOG_INFO, "%s: no float render target, using the 16-bit fixed-point RGBA8 path", fn);
        } else
            return dgi_fail(DG_ERR_UNSUPPORTED,
                            "%s: the GPU engine needs float or half-float render targets, or highp fragment "
                            "shaders for its fixed-point path; this context has none (use the CPU engine)",
                            fn);
        return DG_OK;
    case DG_FLUID2D_STORAGE_FLOAT32:
        if (!(c->float_render && c->float_texture))
            return dgi_fail(DG_ERR_UNSUPPORTED,
                            "%s: RGBA32F storage needs float colour buffers (ES 3 with EXT_color_buffer_float); "
                            "this %s context has none (try HALF or FIXED8)",
                            fn, dg_profile_name(ctx->profile));
        break;
    case DG_FLUID2D_STORAGE_HALF:
        if (!(c->half_float_render && c->half_float_texture))
            return dgi_fail(DG_ERR_UNSUPPORTED,
                            "%s: RGBA16F storage needs half-float render targets (ES 3, or ES 2 with "
                            "OES_texture_half_float + EXT_color_buffer_half_float); this context has none (try FIXED8)",
                            fn);
        break;
    case DG_FLUID2D_STORAGE_FIXED8:
        if (!c->highp_fragment)
            return dgi_fail(DG_ERR_UNSUPPORTED,
                            "%s: the fixed-point path decodes 16-bit values and needs highp fragment shaders", fn);
        break;
    }
    *resolved = storage;
    return DG_OK;
}

/* ---- The step ------------------------------------------------------------------------ */

typedef struct vel_args {
    float dt;
} vel_args;

static void splat_uniforms(const dg_fluid2d *f, dgi_program *p, bool scalars) {
    float pos[4 * DG_FLUID2D_MAX_SPLATS], val[4 * DG_FLUID2D_MAX_SPLATS];
    int n = f->splats.count;
    for (int k = 0; k < n; ++k) {
        const dg_fluid2d_splat_desc *s = &f->splats.s[k];
        pos[4 * k] = s->position.x;
        pos[4 * k + 1] = s->position.y;
        pos[4 * k + 2] = 1.0f / (s->radius * s->radius);
        pos[4 * k + 3] = s->fuel;
        if (scalars) {
            val[4 * k] = s->dye.x;
            val[4 * k + 1] = s->dye.y;
            val[4 * k + 2] = s->dye.z;
            val[4 * k + 3] = s->temperature;
        } else {
            val[4 * k] = s->velocity.x;
            val[4 * k + 1] = s->velocity.y;
            val[4 * k + 2] = 0.0f;
            val[4 * k + 3] = 0.0f;
        }
    }
    seti(p, "u_nsplat", n);
    if (n > 0) {
        GLint l = dgi_uniform(p, "u_sp_pos");
        if (l >= 0) glUniform4fv(l, n, pos);
        l = dgi_uniform(p, "u_sp_val");
        if (l >= 0) glUniform4fv(l, n, val);
    }
}

static void vel_uniforms(gpu_f2 *g, dg_fluid2d *f, dgi_program *p, const void *arg) {
    (void)g;
    const vel_args *a = arg;
    const dg_fluid2d_params *pr = &f->params;
    set1(p, "u_dt", a->dt);
    set1(p, "u_kv", dgi_f2_decay(pr->velocity_dissipation, a->dt));
    set1(p, "u_kf", dgi_f2_decay(pr->fuel_dissipation, a->dt));
    set1(p, "u_cold", pr->cold_start ? 1.0f : 0.0f);
    set1(p, "u_eps", pr->vorticity);
    set2(p, "u_grav", pr->gravity.x, pr->gravity.y);
    set2(p, "u_buoy", pr->buoyancy_temperature, pr->buoyancy_density * (1.0f / 3.0f));
    splat_uniforms(f, p, false);
}

static void scalar_uniforms(gpu_f2 *g, dg_fluid2d *f, dgi_program *p, const void *arg) {
    (void)g;
    const vel_args *a = arg;
    const dg_fluid2d_params *pr = &f->params;
    set1(p, "u_dt", a->dt);
    set1(p, "u_kd", dgi_f2_decay(pr->dye_dissipation, a->dt));
    set1(p, "u_kt", dgi_f2_decay(pr->temperature_dissipation, a->dt));
    const float burn[4] = {pr->burn_rate > 0.0f ? pr->burn_rate * a->dt : 0.0f, pr->ignition_temperature,
                           pr->burn_heat, 0.0f};
    set4(p, "u_burn", burn);
    GLint l = dgi_uniform(p, "u_smoke");
    if (l >= 0)
        glUniform3f(l, pr->burn_smoke * pr->smoke_color.x, pr->burn_smoke * pr->smoke_color.y,
                    pr->burn_smoke * pr->smoke_color.z);
    splat_uniforms(f, p, true);
}

static void burn_uniforms(gpu_f2 *g, dg_fluid2d *f, dgi_program *p, const void *arg) {
    (void)g;
    const vel_args *a = arg;
    const dg_fluid2d_params *pr = &f->params;
    const float burn[4] = {pr->burn_rate * a->dt, pr->ignition_temperature, pr->burn_heat, 0.0f};
    set4(p, "u_burn", burn);
}

/* Multigrid --------------------------------------------------------------------------------- */

static dg_result ensure_levels(gpu_f2 *g) {
    if (g->levels) return DG_OK;
    int levels = dgi_f2_mg_levels(g->w, g->h);
    for (int l = 1; l < levels; ++l) {
        g->lw[l] = dgi_f2_level_size(g->w, l);
        g->lh[l] = dgi_f2_level_size(g->h, l);
        for (int k = 0; k < 2; ++k) {
            g->lev[l][k] = dgi_f2_gpu_tex_new(g, g->lw[l], g->lh[l], false, false);
            if (!g->lev[l][k]) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_step: multigrid level textures");
        }
    }
    g->lw[0] = g->w;
    g->lh[0] = g->h;
    g->levels = levels;
    return DG_OK;
}

/* One multigrid pass on level l (l == 0: VP). For smoothing and
 * prolongation the result replaces the level; restriction writes level
 * l + 1 from level l. */
static dg_result mg_pass(gpu_f2 *g, dg_fluid2d *f, int pass, int l, unsigned variant) {
    dgi_program *p = dgi_f2_gpu_get_prog(g, pass, variant);
    if (!p) return dg_last_error_code();
    int tl = pass == PASS_MG_RESTRICT ? l + 1 : l; /* target level */
    dgi_f2_gpu_common_uniforms(g, f, p, g->lw[l], g->lh[l], l == 0 && pass != PASS_MG_RESTRICT, NULL, false);
    set1(p, "u_level0", l == 0 ? 1.0f : 0.0f);
    /* u_lev is an active sampler on every level (level 0 reads VP instead,
     * through a uniform branch), so its unit needs a texture that is not
     * this pass's target: unit 4 would otherwise keep a level texture of an
     * earlier pass, which a swap may have made this target (a feedback
     * loop, a draw WebGL refuses). On level 0 it gets VP's source. */
    dgi_f2_gpu_tex_unit(p, "u_lev", 4, l > 0 ? g->lev[l][0] : g->vp.h[0]);
    if (pass == PASS_MG_PROLONG) {
        dgi_f2_gpu_tex_unit(p, "u_coarse", 5, g->lev[l + 1][0]);
        set2(p, "u_csize", (float)g->lw[l + 1], (float)g->lh[l + 1]);
        set2(p, "u_cinv", 1.0f / (float)g->lw[l + 1], 1.0f / (float)g->lh[l + 1]);
    }
    gtex *target;
    if (tl == 0) {
        target = dgi_f2_gpu_acquire(g);
        if (!target) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_step: cannot allocate a render target");
    } else {
        target = g->lev[tl][1];
    }
    glBindFramebuffer(GL_FRAMEBUFFER, target->fbo);
    if (tl != l) { /* restriction draws over the coarse level */
        glViewport(0, 0, g->lw[tl], g->lh[tl]);
        g->cur_vw = g->lw[tl];
        g->cur_vh = g->lh[tl];
    }
    dgi_f2_gpu_draw_pass(g, pass);
    if (tl == 0) {
        dgi_f2_gpu_release(g->vp.h[0]);
        g->vp.h[0] = g->vp.h[1] = target;
    } else {
        gtex *t = g->lev[tl][0];
        g->lev[tl][0] = g->lev[tl][1];
        g->lev[tl][1] = t;
    }
    return DG_OK;
}

static dg_result mg_vcycle(gpu_f2 *g, dg_fluid2d *f, unsigned variant, int smooth) {
    const int L = g->levels;
    dg_result r = DG_OK;
#define RUN(x)                                                                                                         \
    do {                                                                                                               \
        if ((r = (x)) != DG_OK) return r;                                                                              \
    } while (0)
    if (L == 1) {
        for (int s = 0; s < DGI_F2_COARSE_SWEEPS; ++s) RUN(mg_pass(g, f, PASS_MG_SMOOTH, 0, variant));
        return DG_OK;
    }
    for (int l = 0; l < L - 1; ++l) {
        for (int s = 0; s < smooth; ++s) RUN(mg_pass(g, f, PASS_MG_SMOOTH, l, l == 0 ? variant : 0u));
        RUN(mg_pass(g, f, PASS_MG_RESTRICT, l, l == 0 ? variant : 0u));
    }
    for (int s = 0; s < DGI_F2_COARSE_SWEEPS; ++s) RUN(mg_pass(g, f, PASS_MG_SMOOTH, L - 1, 0u));
    for (int l = L - 2; l >= 0; --l) {
        RUN(mg_pass(g, f, PASS_MG_PROLONG, l, l == 0 ? variant : 0u));
        for (int s = 0; s < smooth; ++s) RUN(mg_pass(g, f, PASS_MG_SMOOTH, l, l == 0 ? variant : 0u));
    }
#undef RUN
    return DG_OK;
}

static int mg_work(const gpu_f2 *g, int smooth) {
    double work = 0.0, scale = 1.0;
    for (int l = 0; l < g->levels - 1; ++l) {
        work += scale * (2.0 * smooth + 2.0);
        scale *= 0.25;
    }
    work += scale * DGI_F2_COARSE_SWEEPS;
    return (int)ceil(work);
}

/* Max |residual| of the pressure equation over fluid cells, from a
 * read-back of VP (the adaptive mode's check). */
static dg_result residual_max(gpu_f2 *g, dg_fluid2d *f, float *out) {
    const int w = g->w, h = g->h;
    const size_t n = (size_t)w * (size_t)h;
    float *vp = dgi_malloc(4 * n * sizeof(float)), *solid = dgi_calloc(n, sizeof(float));
    if (!vp || !solid) {
        dgi_free(vp);
        dgi_free(solid);
        return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_step: out of memory");
    }
    dg_result r = dgi_f2_gpu_read_field(g, &g->vp, g->vp_lo, g->vp_span, vp);
    if (r == DG_OK) r = f->ops->read_solid(f, solid);
    float mx = 0.0f;
    if (r == DG_OK) {
        const unsigned open = f->params.open_edges;
        uint8_t *m = dgi_malloc(n);
        if (!m) r = dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_step: out of memory");
        for (size_t k = 0; m && k < n; ++k) m[k] = solid[k] != 0.0f;
        for (int j = 0; m && j < h; ++j)
            for (int i = 0; i < w; ++i) {
                if (dgi_f2_kind(m, w, h, open, i, j) != DGI_F2_FLUID) continue;
                size_t k = (size_t)j * (size_t)w + (size_t)i;
                float div = (vp[4 * k] - (i > 0 ? vp[4 * (k - 1)] : 0.0f)) +
                            (vp[4 * k + 1] - (j > 0 ? vp[4 * (k - (size_t)w) + 1] : 0.0f));
                float sum = 0.0f;
                int cnt = 0;
                const int di[4] = {-1, 1, 0, 0}, dj[4] = {0, 0, -1, 1};
                for (int d = 0; d < 4; ++d) {
                    int ii = i + di[d], jj = j + dj[d];
                    if (dgi_f2_kind(m, w, h, open, ii, jj) == DGI_F2_SOLID) continue;
                    sum += vp[4 * ((size_t)jj * (size_t)w + (size_t)ii) + 2];
                    cnt++;
                }
                float res = div - (sum - (float)cnt * vp[4 * k + 2]);
                mx = fmaxf(mx, fabsf(res));
            }
        dgi_free(m);
    }
    dgi_free(vp);
    dgi_free(solid);
    *out = mx;
    return r;
}

/* 2. The pressure solve: Jacobi passes (fused sweeps) or V-cycles, in
 * blocks checked against the adaptive criterion. */
static dg_result solve_pressure(gpu_f2 *g, dg_fluid2d *f, unsigned var, int *iterations, int *work) {
    const dg_fluid2d_params *p = &f->params;
    const bool mg = p->pressure == DG_FLUID2D_PRESSURE_MULTIGRID;
    int cap = p->iterations;
    int block = p->adaptive ? p->check_interval : cap;
    double t0 = dg_time_seconds();
    dg_result r = DG_OK;
    if (mg && (r = ensure_levels(g)) != DG_OK) return r;
    while (*iterations < cap) {
        int nb = block < cap - *iterations ? block : cap - *iterations;
        for (int k = 0; k < nb;) {
            int sweeps = 1;
            if (mg) r = mg_vcycle(g, f, var, p->multigrid_smooth);
            else {
                sweeps = nb - k < g->fused ? nb - k : g->fused;
                r = dgi_f2_gpu_run_pass(g, f, PASS_JACOBI, var | ((unsigned)(sweeps - 1) << V_FUSED_SHIFT), &g->vp, 2,
                                        NULL, NULL, NULL, false, true);
            }
            if (r != DG_OK) return r;
            k += sweeps;
        }
        *iterations += nb;
        *work += mg ? nb * mg_work(g, p->multigrid_smooth) : nb;
        if (p->adaptive == DG_FLUID2D_ADAPTIVE_DIVERGENCE) {
            float res = 0.0f;
            r = residual_max(g, f, &res);
            if (r != DG_OK) return r;
            if (res <= p->divergence_target) break;
        } else if (p->adaptive == DG_FLUID2D_ADAPTIVE_TIME) {
            glFinish();
            if ((dg_time_seconds() - t0) * 1000.0 >= p->time_budget_ms) break;
        }
    }
    return DG_OK;
}

/* An advection pass into *dst (VP or S), with the MacCormack prediction
 * before it when mc: the prediction takes a scratch copy of the field's
 * textures and frees it after. */
static dg_result advect_pass(gpu_f2 *g, dg_fluid2d *f, bool mc, int predict_pass, int pass, unsigned var,
                             unsigned pass_var, field *dst, uniform_fn fn, const vel_args *a, bool is_s) {
    field hat = {{NULL, NULL}};
    dg_result r;
    if (mc) {
        hat = *dst; /* becomes the prediction; dst keeps its textures */
        r = dgi_f2_gpu_run_pass(g, f, predict_pass, var, &hat, 3, NULL, fn, a, is_s, false);
        if (r != DG_OK) return r;
    }
    r = dgi_f2_gpu_run_pass(g, f, pass, pass_var, dst, 3, mc ? &hat : NULL, fn, a, is_s, true);
    if (mc) {
        dgi_f2_gpu_release(hat.h[0]);
        dgi_f2_gpu_release(hat.h[1]);
    }
    return r;
}

static dg_result gpu_step(dg_fluid2d *f, float dt) {
    gpu_f2 *g = GPU(f);
    const dg_fluid2d_params *p = &f->params;
    bool mg = p->pressure == DG_FLUID2D_PRESSURE_MULTIGRID;
    if (mg && g->fixed)
        return dgi_fail(DG_ERR_UNSUPPORTED,
                        "dg_fluid2d_step: the multigrid solver needs float storage; the FIXED8 path has Jacobi only");
    dgi_f2_gpu_begin_gl(g);
    g->passes = 0;
    g->obs_cur = g->dyn_pending ? g->obs_dyn[g->dyn_index] : g->obs_static;
    unsigned var = 0;
    if (g->obs_cur) var |= V_OBST;
    if (dgi_f2_any_inflow(p)) var |= V_INFLOW;
    bool mc = p->advection == DG_FLUID2D_ADVECT_MACCORMACK;
    /* the advection passes compile the splat loop for the count, rounded up */
    unsigned sbits = 0;
    for (int n = f->splats.count; n > 0 && sbits < 5; n = n > 1 ? (n + 1) / 2 : 0) sbits++;
    const unsigned splat_var = sbits << V_SPLAT_SHIFT;
    vel_args a = {dt};
    int iterations = 0, work = 0;
    /* 1. velocity and fuel */
    unsigned vvar = var | splat_var | (p->vorticity > 0.0f ? V_VORT : 0u) | (mc ? V_MC : 0u);
    dg_result r = advect_pass(g, f, mc, PASS_PREDICT_VEL, PASS_VEL, var, vvar, &g->vp, vel_uniforms, &a, false);
    /* 2. projection */
    if (r == DG_OK) r = solve_pressure(g, f, var, &iterations, &work);
    if (r == DG_OK) r = dgi_f2_gpu_run_pass(g, f, PASS_GRADIENT, var, &g->vp, 1, NULL, NULL, NULL, false, true);
    /* 3. scalars */
    unsigned svar = var | splat_var | (mc ? V_MC | V_HAT_S : 0u);
    if (r == DG_OK) r = advect_pass(g, f, mc, PASS_PREDICT_S, PASS_SCALARS, var, svar, &g->s, scalar_uniforms, &a, true);
    /* the fuel that burned, taken from VP (z, w: the fixed path's second half) */
    if (r == DG_OK && p->burn_rate > 0.0f)
        r = dgi_f2_gpu_run_pass(g, f, PASS_BURN, var, &g->vp, 2, NULL, burn_uniforms, &a, false, true);
    if (r == DG_OK) r = dgi_gl_check(g->ctx, "dg_fluid2d_step");
    dgi_f2_gpu_end_gl(g);
    g->dyn_pending = false;
    f->stats.iterations = iterations;
    f->stats.pressure_work = work;
    f->stats.passes = g->passes;
    return r;
}

static void gpu_info(const dg_fluid2d *f, dg_fluid2d_info *out) {
    const gpu_f2 *g = GPU(f);
    size_t bpv = g->fixed ? 2 : (g->type == GL_FLOAT ? 4 : 2);
    out->threads = 1;
    out->manual_filtering = !g->hwlin;
    out->texture_bytes = dgi_f2_gpu_texture_bytes(g);
    out->minimal_bytes = (size_t)g->w * (size_t)g->h * bpv * (8 + (g->obs_cur ? 3 : 0));
    if (g->bands > 1)
        snprintf(out->path, sizeof out->path, "gpu %s %s %s, %d bands", dg_profile_name(g->ctx->profile),
                 dg_fluid2d_storage_name(f->desc.storage), g->hwlin ? "linear" : "manual bilinear", g->bands);
    else
        snprintf(out->path, sizeof out->path, "gpu %s %s %s", dg_profile_name(g->ctx->profile),
                 dg_fluid2d_storage_name(f->desc.storage), g->hwlin ? "linear" : "manual bilinear");
}

static void gpu_destroy(dg_fluid2d *f) {
    gpu_f2 *g = GPU(f);
    if (!g) return;
    dgi_ensure_current(g->ctx);
    for (int k = 0; k < g->ntex; ++k) dgi_f2_gpu_tex_delete(&g->tex[k]);
    for (int k = 0; k < 2; ++k)
        if (g->dyn_depth[k]) glDeleteRenderbuffers(1, &g->dyn_depth[k]);
    for (int k = 0; k < g->nprog; ++k) dgi_program_destroy(&g->progs[k].p);
    if (g->mesh_ready) {
        dgi_program_destroy(&g->mesh_prog);
        glDeleteBuffers(1, &g->mesh_vbo);
        glDeleteBuffers(1, &g->mesh_ibo);
    }
    if (g->vbo) glDeleteBuffers(1, &g->vbo);
    dg_render_target_destroy(g->color_rt);
    dgi_free(g);
    f->impl = NULL;
}

const dgi_fluid2d_ops dgi_fluid2d_gpu_ops = {
    "gpu",           gpu_destroy,    gpu_step,               dgi_f2_gpu_read,   dgi_f2_gpu_write, dgi_f2_gpu_clear, dgi_f2_gpu_obstacles_changed,
    dgi_f2_gpu_inject_mesh, dgi_f2_gpu_read_solid, dgi_f2_gpu_measure_divergence, dgi_f2_gpu_render, gpu_info,
};

/* Bands of a w x h grid: enough for its field textures to cover as many
 * llvmpipe tiles as the rasteriser has threads, when the grid alone covers
 * fewer; whole rows per band, at least 4; 1 elsewhere (and on GPUs). */
static int choose_bands(const dg_context *ctx, int w, int h) {
    const int max = ctx->caps.max_texture_size;
    if (dgi_f2_gpu_bands > 0) {
        int b = dgi_f2_gpu_bands;
        return (h % b == 0 && (long)w * b <= max) ? b : 1;
    }
    if (!ctx->quirks.band_small_fluid_grids) return 1;
    const int tile = ctx->quirks.raster_tile, threads = ctx->quirks.raster_threads;
    if (tile <= 0 || threads < 2) return 1;
#define TILES(x, y) ((((x) + tile - 1) / tile) * (((y) + tile - 1) / tile))
    int best = 1, most = TILES(w, h);
    for (int b = 2; b <= 16 && most < threads; b *= 2) {
        if (h % b != 0 || h / b < 4 || (long)w * b > max) break;
        if (TILES(w * b, h / b) > most) { /* only bands that add tiles pay for their mapping */
            best = b;
            most = TILES(w * b, h / b);
        }
    }
#undef TILES
    return best;
}

/* Creation: storage format, layout, fixed-point ranges, the pool and the
 * initial fields. ~85 lines: one allocation after another, each with its
 * failure path to gpu_destroy. */
dg_result dgi_fluid2d_gpu_init(dg_fluid2d *f) {
    static const char *fn = "dg_fluid2d_create";
    gpu_f2 *g = dgi_calloc(1, sizeof *g);
    if (!g) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory", fn);
    dg_context *ctx = f->ctx;
    g->ctx = ctx;
    g->w = f->w;
    g->h = f->h;
    g->bands = choose_bands(ctx, f->w, f->h);
    g->tw = g->w * g->bands;
    g->th = g->h / g->bands;
    g->fixed = f->desc.storage == DG_FLUID2D_STORAGE_FIXED8;
    g->fused = dgi_f2_gpu_fused_sweeps >= 1 && dgi_f2_gpu_fused_sweeps <= DGI_F2_MAX_FUSED ? dgi_f2_gpu_fused_sweeps
                                                                                         : DGI_F2_FUSED_SWEEPS;
    dg_result r = DG_OK;
    if (g->fixed) {
        g->ifmt = GL_RGBA;
        g->fmt = GL_RGBA;
        g->type = GL_UNSIGNED_BYTE;
        g->texel_bytes = 4;
        g->hwlin = false;
    } else {
        bool f32 = f->desc.storage == DG_FLUID2D_STORAGE_FLOAT32;
        r = dgi_texture_gl_format(ctx, f32 ? DG_FORMAT_RGBA32F : DG_FORMAT_RGBA16F, &g->ifmt, &g->fmt, &g->type);
        if (r != DG_OK) {
            dgi_free(g);
            return r;
        }
        g->texel_bytes = f32 ? 16 : 8;
        g->hwlin = (f32 ? ctx->caps.float_linear : ctx->caps.half_float_linear) && !dgi_f2_gpu_force_manual_filter &&
                   g->bands == 1;
    }
    const dg_fluid2d_fixed_ranges *fr = &f->desc.fixed_ranges;
    const float vp_lo[4] = {-fr->velocity, -fr->velocity, -fr->pressure, 0.0f};
    const float vp_span[4] = {2 * fr->velocity, 2 * fr->velocity, 2 * fr->pressure, fr->scalar};
    const float s_lo[4] = {0.0f, 0.0f, 0.0f, -fr->scalar};
    const float s_span[4] = {fr->scalar, fr->scalar, fr->scalar, 2 * fr->scalar};
    memcpy(g->vp_lo, vp_lo, sizeof vp_lo);
    memcpy(g->vp_span, vp_span, sizeof vp_span);
    memcpy(g->s_lo, s_lo, sizeof s_lo);
    memcpy(g->s_span, s_span, sizeof s_span);
    g->obs_lo[0] = g->obs_lo[1] = -fr->velocity;
    g->obs_span[0] = g->obs_span[1] = 2 * fr->velocity;
    f->impl = g;
    f->ops = &dgi_fluid2d_gpu_ops;
    dgi_ensure_current(ctx);
    while (glGetError() != GL_NO_ERROR) {
    }
    GLint fbo;
    glGetIntegerv(GL_FRAMEBUFFER_BINDING, &fbo);
    const int halves = g->fixed ? 2 : 1;
    for (int k = 0; k < halves && r == DG_OK; ++k) {
        g->vp.h[k] = dgi_f2_gpu_acquire(g);
        g->s.h[k] = dgi_f2_gpu_acquire(g);
        if (!g->vp.h[k] || !g->s.h[k])
            r = dgi_fail(DG_ERR_UNSUPPORTED,
                         "%s: cannot create %s render targets of %d x %d on this context (framebuffer incomplete)", fn,
                         dg_fluid2d_storage_name(f->desc.storage), g->w, g->h);
    }
    if (!g->fixed) {
        g->vp.h[1] = g->vp.h[0];
        g->s.h[1] = g->s.h[0];
    }
    if (r == DG_OK) {
        static const float tri[6] = {-1, -1, 3, -1, -1, 3};
        glGenBuffers(1, &g->vbo);
        glBindBuffer(GL_ARRAY_BUFFER, g->vbo);
        glBufferData(GL_ARRAY_BUFFER, sizeof tri, tri, GL_STATIC_DRAW);
        glBindBuffer(GL_ARRAY_BUFFER, 0);
        r = dgi_f2_gpu_clear(f);
    }
    /* Compile the core passes now, so that a context that cannot run them
     * fails here with the compiler's message. */
    if (r == DG_OK && (!dgi_f2_gpu_get_prog(g, PASS_VEL, 0) || !dgi_f2_gpu_get_prog(g, PASS_JACOBI, 0) ||
                       !dgi_f2_gpu_get_prog(g, PASS_GRADIENT, 0) || !dgi_f2_gpu_get_prog(g, PASS_SCALARS, 0)))
        r = dg_last_error_code();
    glBindFramebuffer(GL_FRAMEBUFFER, (GLuint)fbo);
    if (r == DG_OK) r = dgi_gl_check_always(ctx, fn);
    if (r != DG_OK) {
        gpu_destroy(f);
        f->ops = NULL;
        return r;
    }
    return DG_OK;
}
