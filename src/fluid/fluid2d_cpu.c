/* fluid2d CPU engine: the reference implementation of the step described
 * in dmgl/fluid2d.h, written for speed (planar float arrays, inner loops
 * without branches where the compiler can vectorise them, optional worker
 * threads over rows). The GPU engine's shaders follow these formulas. */
/* The row loops are written for the vectoriser; GCC's -O2 default cost
 * model ("very cheap") refuses loops that need a scalar epilogue, which is
 * every loop over a grid row, so ask for the dynamic model here. */
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("tree-vectorize", "vect-cost-model=dynamic")
#endif
#include "fluid/fluid2d_cpu_internal.h"
#include "fluid/fluid2d_color.h"

#include "core/context_internal.h"
#include "dmgl/render.h"
#include "dmgl/texture.h"

#include <float.h>
#include <stdio.h>
#include <string.h>

/* ---- Allocation ---------------------------------------------------------- */

static void free_levels(cpu_f2 *c) {
    for (int l = 0; l < MAX_LEVELS; ++l) {
        dgi_free(c->lv[l].kind);
        dgi_free(c->lv[l].nb);
        dgi_free(c->lv[l].inv_cnt);
        if (l > 0) {
            dgi_free(c->lv[l].e);
            dgi_free(c->lv[l].rhs);
        }
    }
    memset(c->lv, 0, sizeof c->lv);
    c->mg_ready = false;
}

static void cpu_free(cpu_f2 *c) {
    if (!c) return;
    float *fs[] = {c->u,  c->v,  c->fuel, c->u2, c->v2, c->fuel2, c->uh,  c->vh,  c->fh,  c->q,  c->qn,
                   c->div, c->ox, c->oy,  c->gu, c->gv, c->mdepth, c->mvel, c->wc, c->fcx, c->fcy};
    for (size_t k = 0; k < sizeof fs / sizeof fs[0]; ++k) dgi_free(fs[k]);
    for (int k = 0; k < 4; ++k) {
        dgi_free(c->sc[k]);
        dgi_free(c->sc2[k]);
        dgi_free(c->sh[k]);
    }
    for (int k = 0; k < 5; ++k) dgi_free(c->jm[k]);
    for (int k = 0; k < 16; ++k) dgi_free(c->rowbuf[k]);
    dgi_free(c->zero_row);
    dgi_free(c->inflow_row);
    dgi_free(c->solid);
    dgi_free(c->kind);
    dgi_free(c->msolid);
    dgi_free(c->rgba);
    free_levels(c);
    dg_texture_destroy(c->tex);
    dgi_f2_pool_destroy(c->pool);
    dgi_free(c);
}

/* ---- Obstacles and cell kinds -------------------------------------------- */

/* Combine static obstacles and injected meshes into the step's solids and
 * derive the cell kinds, Jacobi masks and gradient masks. */
static void build_kinds(dg_fluid2d *f, bool with_mesh) {
    cpu_f2 *c = CPU(f);
    const int w = c->w, h = c->h;
    const size_t n = c->n;
    const unsigned open = f->params.open_edges;
    int count = 0;
    for (size_t k = 0; k < n; ++k) {
        uint8_t s = f->static_solid ? f->static_solid[k] : 0;
        float vx = 0.0f, vy = 0.0f;
        if (s && f->static_vel) {
            vx = f->static_vel[2 * k];
            vy = f->static_vel[2 * k + 1];
        }
        if (with_mesh && c->msolid && c->msolid[k]) {
            s = 1;
            vx = c->mvel[2 * k];
            vy = c->mvel[2 * k + 1];
        }
        c->solid[k] = s;
        c->ox[k] = vx;
        c->oy[k] = vy;
        count += s;
    }
    c->any_solid = count > 0;
    c->solid_count = count;
    c->simple = !c->any_solid && open == 0;
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i) c->kind[(size_t)j * (size_t)w + (size_t)i] = (uint8_t)dgi_f2_kind(c->solid, w, h, open, i, j);
    if (!c->simple) {
        /* Masks for the general Jacobi sweep and the gradient. */
        for (int j = 0; j < h; ++j)
            for (int i = 0; i < w; ++i) {
                size_t k = (size_t)j * (size_t)w + (size_t)i;
                int self = c->kind[k];
                int kl = dgi_f2_kind(c->solid, w, h, open, i - 1, j), kr = dgi_f2_kind(c->solid, w, h, open, i + 1, j);
                int kb = dgi_f2_kind(c->solid, w, h, open, i, j - 1), kt = dgi_f2_kind(c->solid, w, h, open, i, j + 1);
                c->jm[0][k] = kl == DGI_F2_SOLID ? 1.0f : 0.0f;
                c->jm[1][k] = kr == DGI_F2_SOLID ? 1.0f : 0.0f;
                c->jm[2][k] = kb == DGI_F2_SOLID ? 1.0f : 0.0f;
                c->jm[3][k] = kt == DGI_F2_SOLID ? 1.0f : 0.0f;
                c->jm[4][k] = self == DGI_F2_FLUID ? 1.0f : 0.0f;
                /* A face is corrected when neither side is solid or wall and
                 * at least one side is fluid. */
                bool gu = self != DGI_F2_SOLID && kr != DGI_F2_SOLID &&
                          (self == DGI_F2_FLUID || kr == DGI_F2_FLUID);
                bool gv = self != DGI_F2_SOLID && kt != DGI_F2_SOLID &&
                          (self == DGI_F2_FLUID || kt == DGI_F2_FLUID);
                c->gu[k] = gu ? 1.0f : 0.0f;
                c->gv[k] = gv ? 1.0f : 0.0f;
            }
    }
    c->mg_ready = false;
}

static dg_result cpu_obstacles_changed(dg_fluid2d *f) {
    build_kinds(f, false);
    return DG_OK;
}

/* ---- The step ------------------------------------------------------------------ */

static dg_result ensure_mc(cpu_f2 *c) {
    if (c->uh) return DG_OK;
    c->uh = falloc(c, c->n);
    c->vh = falloc(c, c->n);
    c->fh = falloc(c, c->n);
    for (int k = 0; k < 4; ++k) c->sh[k] = falloc(c, c->n);
    if (!c->uh || !c->vh || !c->fh || !c->sh[0] || !c->sh[1] || !c->sh[2] || !c->sh[3])
        return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_step: out of memory for MacCormack");
    return DG_OK;
}

static dg_result ensure_vort(cpu_f2 *c) {
    if (c->wc) return DG_OK;
    c->wc = falloc(c, (size_t)(c->w + 2) * (size_t)(c->h + 2));
    c->fcx = falloc(c, (size_t)(c->w + 1) * (size_t)(c->h + 1));
    c->fcy = falloc(c, (size_t)(c->w + 1) * (size_t)(c->h + 1));
    if (!c->wc || !c->fcx || !c->fcy)
        return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_step: out of memory for vorticity");
    return DG_OK;
}

static void swap(float **a, float **b) {
    float *t = *a;
    *a = *b;
    *b = t;
}

static dg_result cpu_step(dg_fluid2d *f, float dt) {
    cpu_f2 *c = CPU(f);
    const dg_fluid2d_params *p = &f->params;
    if (f->mesh_injected) {
        build_kinds(f, true);
        /* The mesh layer is used once. */
        memset(c->msolid, 0, c->n);
        for (size_t k = 0; k < c->n; ++k) c->mdepth[k] = FLT_MAX;
        c->mesh_in_kinds = true;
    } else if (c->mesh_in_kinds) {
        build_kinds(f, false);
        c->mesh_in_kinds = false;
    }
    step_ctx s;
    memset(&s, 0, sizeof s);
    s.f = f;
    s.c = c;
    s.dt = dt;
    s.kv = dgi_f2_decay(p->velocity_dissipation, dt);
    s.kd = dgi_f2_decay(p->dye_dissipation, dt);
    s.kt = dgi_f2_decay(p->temperature_dissipation, dt);
    s.kf = dgi_f2_decay(p->fuel_dissipation, dt);
    s.maccormack = p->advection == DG_FLUID2D_ADVECT_MACCORMACK;
    s.vort = p->vorticity > 0.0f;
    s.wl = !(p->open_edges & DG_FLUID2D_OPEN_LEFT);
    s.wb = !(p->open_edges & DG_FLUID2D_OPEN_BOTTOM);
    s.gl = dgi_f2_inflow_face(p, 0);
    s.gr = dgi_f2_inflow_face(p, 1);
    s.gb = dgi_f2_inflow_face(p, 2);
    s.gt = dgi_f2_inflow_face(p, 3);
    s.inflow = dgi_f2_any_inflow(p);
    s.ghosts = dgi_f2_ghosts(p, s.ghost);
    for (int i = 0; i < c->w; ++i) c->inflow_row[i] = s.gb;
    dg_result r;
    if (s.maccormack && (r = ensure_mc(c)) != DG_OK) return r;
    if (s.vort && (r = ensure_vort(c)) != DG_OK) return r;

    /* 1. velocity and fuel */
    if (s.vort) dgi_f2_pool_run(c->pool, dgi_f2_cpu_vorticity_task, &s);
    if (s.maccormack) dgi_f2_pool_run(c->pool, dgi_f2_cpu_predict_vel_task, &s);
    dgi_f2_pool_run(c->pool, dgi_f2_cpu_velocity_task, &s);
    dgi_f2_cpu_apply_velocity_splats(f);
    swap(&c->u, &c->u2);
    swap(&c->v, &c->v2);
    swap(&c->fuel, &c->fuel2);
    /* 2. projection */
    dgi_f2_pool_run(c->pool, dgi_f2_cpu_divergence_task, &s);
    r = dgi_f2_cpu_solve_pressure(f);
    if (r != DG_OK) return r;
    dgi_f2_pool_run(c->pool, dgi_f2_cpu_gradient_task, &s);
    /* 3. scalars */
    if (s.maccormack) dgi_f2_pool_run(c->pool, dgi_f2_cpu_predict_scalar_task, &s);
    dgi_f2_pool_run(c->pool, dgi_f2_cpu_scalar_task, &s);
    dgi_f2_cpu_apply_scalar_splats(f);
    dgi_f2_cpu_combustion(f, dt);
    for (int k = 0; k < 4; ++k) swap(&c->sc[k], &c->sc2[k]);
    f->stats.passes = 0;
    f->stats.solid_cells = c->solid_count;
    return DG_OK;
}

/* ---- Fields ---------------------------------------------------------------------- */

static dg_result cpu_read(dg_fluid2d *f, dg_fluid2d_field field, float *out) {
    cpu_f2 *c = CPU(f);
    const size_t n = c->n;
    switch (field) {
    case DG_FLUID2D_VELOCITY_FACES:
        for (size_t k = 0; k < n; ++k) {
            out[2 * k] = c->u[k];
            out[2 * k + 1] = c->v[k];
        }
        return DG_OK;
    case DG_FLUID2D_PRESSURE:
        for (int j = 0; j < c->h; ++j)
            memcpy(out + (size_t)j * (size_t)c->w, c->q + (size_t)(j + 1) * (size_t)c->P + 1,
                   (size_t)c->w * sizeof(float));
        return DG_OK;
    case DG_FLUID2D_DYE:
        for (size_t k = 0; k < n; ++k)
            for (int ch = 0; ch < 3; ++ch) out[3 * k + (size_t)ch] = c->sc[ch][k];
        return DG_OK;
    case DG_FLUID2D_TEMPERATURE: memcpy(out, c->sc[3], n * sizeof(float)); return DG_OK;
    case DG_FLUID2D_FUEL: memcpy(out, c->fuel, n * sizeof(float)); return DG_OK;
    default: break;
    }
    return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_fluid2d_read: field %d is not stored", (int)field);
}

static dg_result cpu_write(dg_fluid2d *f, dg_fluid2d_field field, const float *data) {
    cpu_f2 *c = CPU(f);
    const size_t n = c->n;
    switch (field) {
    case DG_FLUID2D_VELOCITY_FACES:
        for (size_t k = 0; k < n; ++k) {
            c->u[k] = data[2 * k];
            c->v[k] = data[2 * k + 1];
        }
        return DG_OK;
    case DG_FLUID2D_PRESSURE:
        for (int j = 0; j < c->h; ++j)
            memcpy(c->q + (size_t)(j + 1) * (size_t)c->P + 1, data + (size_t)j * (size_t)c->w,
                   (size_t)c->w * sizeof(float));
        return DG_OK;
    case DG_FLUID2D_DYE:
        for (size_t k = 0; k < n; ++k)
            for (int ch = 0; ch < 3; ++ch) c->sc[ch][k] = data[3 * k + (size_t)ch];
        return DG_OK;
    case DG_FLUID2D_TEMPERATURE: memcpy(c->sc[3], data, n * sizeof(float)); return DG_OK;
    case DG_FLUID2D_FUEL: memcpy(c->fuel, data, n * sizeof(float)); return DG_OK;
    default: break;
    }
    return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_fluid2d_write: field %d cannot be written", (int)field);
}

static dg_result cpu_clear(dg_fluid2d *f) {
    cpu_f2 *c = CPU(f);
    float *fs[] = {c->u, c->v, c->fuel, c->sc[0], c->sc[1], c->sc[2], c->sc[3]};
    for (size_t k = 0; k < sizeof fs / sizeof fs[0]; ++k) memset(fs[k], 0, c->n * sizeof(float));
    memset(c->q, 0, c->np * sizeof(float));
    memset(c->qn, 0, c->np * sizeof(float));
    return DG_OK;
}

static dg_result cpu_read_solid(dg_fluid2d *f, float *out) {
    cpu_f2 *c = CPU(f);
    for (size_t k = 0; k < c->n; ++k) out[k] = c->solid[k] ? 1.0f : 0.0f;
    return DG_OK;
}

static dg_result cpu_inject_mesh(dg_fluid2d *f, const dg_mesh_data *mesh, const dg_mat4 *prev, const dg_mat4 *cur,
                                 float dt) {
    cpu_f2 *c = CPU(f);
    if (!c->msolid) {
        c->msolid = balloc(c, c->n);
        c->mdepth = falloc(c, c->n);
        c->mvel = falloc(c, 2 * c->n);
        if (!c->msolid || !c->mdepth || !c->mvel)
            return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_inject_mesh: out of memory");
        for (size_t k = 0; k < c->n; ++k) c->mdepth[k] = FLT_MAX;
    }
    return dgi_f2_raster_mesh(c->w, c->h, mesh, prev, cur, dt, c->mdepth, c->msolid, c->mvel);
}

static dg_result cpu_measure_divergence(dg_fluid2d *f, dg_fluid2d_divergence *out) {
    cpu_f2 *c = CPU(f);
    const int w = c->w, h = c->h;
    const unsigned open = f->params.open_edges;
    const float in_left = dgi_f2_inflow_face(&f->params, 0), in_bottom = dgi_f2_inflow_face(&f->params, 2);
    double sum = 0.0;
    float mx = 0.0f;
    long cells = 0;
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i) {
            size_t k = (size_t)j * (size_t)w + (size_t)i;
            if (c->kind[k] != DGI_F2_FLUID) continue;
            float ul = i > 0 ? c->u[k - 1] : ((open & DG_FLUID2D_OPEN_LEFT) ? c->u[k] : in_left);
            float vb = j > 0 ? c->v[k - (size_t)w] : ((open & DG_FLUID2D_OPEN_BOTTOM) ? c->v[k] : in_bottom);
            float d = (c->u[k] - ul) + (c->v[k] - vb);
            sum += (double)d * (double)d;
            mx = maxf(mx, fabsf(d));
            cells++;
        }
    out->rms = cells ? (float)sqrt(sum / (double)cells) : 0.0f;
    out->max_abs = mx;
    return DG_OK;
}

/* ---- Rendering: colours on the CPU, drawn as a texture (any backend) ---------------- */

static dg_result cpu_render(dg_fluid2d *f, const dg_fluid2d_render_desc *d, const int vp[4]) {
    cpu_f2 *c = CPU(f);
    const int w = c->w, h = c->h;
    dg_filter filter = d->nearest ? DG_FILTER_NEAREST : DG_FILTER_LINEAR;
    if (!c->rgba) {
        c->rgba = balloc(c, 4 * c->n);
        if (!c->rgba) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_render: out of memory");
    }
    if (c->tex && c->tex_filter != filter) {
        dg_texture_destroy(c->tex);
        c->tex = NULL;
    }
    if (!c->tex) {
        dg_texture_desc td;
        memset(&td, 0, sizeof td);
        td.width = w;
        td.height = h;
        td.format = DG_FORMAT_RGBA8;
        td.filter = filter;
        td.wrap = DG_WRAP_CLAMP;
        dg_result r = dg_texture_create(f->ctx, &td, &c->tex);
        if (r != DG_OK) return r;
        c->tex_filter = filter;
    }
    dgi_f2_color_in in;
    memset(&in, 0, sizeof in);
    in.w = w;
    in.h = h;
    in.u = c->u;
    in.v = c->v;
    in.q_padded = c->q;
    in.q_stride = c->P;
    for (int k = 0; k < 4; ++k) in.sc[k] = c->sc[k];
    in.solid = c->solid;
    in.open_edges = f->params.open_edges;
    in.in_left = dgi_f2_inflow_face(&f->params, 0);
    in.in_bottom = dgi_f2_inflow_face(&f->params, 2);
    in.fire = f->params.burn_rate > 0.0f;
    dgi_f2_colorize(&in, d, c->rgba);
    dg_result r = dg_texture_update(c->tex, 0, c->rgba);
    if (r != DG_OK) return r;
    return dgi_f2_light_draw(f, c->tex, d, vp);
}

static void cpu_info(const dg_fluid2d *f, dg_fluid2d_info *out) {
    const cpu_f2 *c = CPU(f);
    out->threads = c->threads;
    out->storage = DG_FLUID2D_STORAGE_FLOAT32;
    out->host_bytes = c->host_bytes;
    out->texture_bytes = c->tex ? 4 * c->n : 0;
    out->minimal_bytes = 8 * sizeof(float) * c->n;
    snprintf(out->path, sizeof out->path, "cpu %d thread%s", c->threads, c->threads == 1 ? "" : "s");
}

static void cpu_destroy(dg_fluid2d *f) {
    cpu_free(CPU(f));
    f->impl = NULL;
}

const dgi_fluid2d_ops dgi_fluid2d_cpu_ops = {
    "cpu",           cpu_destroy, cpu_step,       cpu_read,   cpu_write, cpu_clear, cpu_obstacles_changed,
    cpu_inject_mesh, cpu_read_solid, cpu_measure_divergence, cpu_render, cpu_info,
};

dg_result dgi_fluid2d_cpu_init(dg_fluid2d *f) {
    cpu_f2 *c = dgi_calloc(1, sizeof *c);
    if (!c) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_create: out of memory");
    c->w = f->w;
    c->h = f->h;
    c->P = f->w + 2;
    c->n = (size_t)f->w * (size_t)f->h;
    c->np = (size_t)(f->w + 2) * (size_t)(f->h + 2);
    bool ok = true;
    float **arrays[] = {&c->u, &c->v, &c->fuel, &c->u2, &c->v2, &c->fuel2, &c->ox, &c->oy, &c->gu, &c->gv};
    for (size_t k = 0; k < sizeof arrays / sizeof arrays[0]; ++k) ok &= (*arrays[k] = falloc(c, c->n)) != NULL;
    for (int k = 0; k < 4; ++k) {
        ok &= (c->sc[k] = falloc(c, c->n)) != NULL;
        ok &= (c->sc2[k] = falloc(c, c->n)) != NULL;
    }
    for (int k = 0; k < 5; ++k) ok &= (c->jm[k] = falloc(c, c->n)) != NULL;
    ok &= (c->q = falloc(c, c->np)) != NULL;
    ok &= (c->qn = falloc(c, c->np)) != NULL;
    ok &= (c->div = falloc(c, c->np)) != NULL;
    ok &= (c->solid = balloc(c, c->n)) != NULL;
    ok &= (c->kind = balloc(c, c->n)) != NULL;
    ok &= (c->zero_row = falloc(c, (size_t)c->w)) != NULL;
    ok &= (c->inflow_row = falloc(c, (size_t)c->w)) != NULL;
    if (!ok) {
        cpu_free(c);
        return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_create: out of memory for a %d x %d grid", f->w, f->h);
    }
    int threads = f->desc.threads;
    if (threads == 0) threads = c->n >= (size_t)(160 * 160) ? 2 : 1;
    c->threads = threads;
    if (threads > 1) {
        dg_result r = dgi_f2_pool_create(threads, &c->pool);
        if (r != DG_OK) {
            cpu_free(c);
            return r;
        }
        c->threads = dgi_f2_pool_threads(c->pool);
    }
    for (int t = 0; t < c->threads; ++t)
        if (!(c->rowbuf[t] = falloc(c, (size_t)ROW_FLOATS * (size_t)c->w))) {
            cpu_free(c);
            return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_create: out of memory");
        }
    f->impl = c;
    f->ops = &dgi_fluid2d_cpu_ops;
    build_kinds(f, false);
    return DG_OK;
}
