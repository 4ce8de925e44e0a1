/* fluid2d CPU engine, step 2: the projection (divergence, Jacobi sweeps
 * or the multigrid V-cycles, gradient subtraction). */
/* The row loops are written for the vectoriser; GCC's -O2 default cost
 * model ("very cheap") refuses loops that need a scalar epilogue, which is
 * every loop over a grid row, so ask for the dynamic model here. */
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("tree-vectorize", "vect-cost-model=dynamic")
#endif
#include "fluid/fluid2d_cpu_internal.h"

#include <float.h>
#include <math.h>
#include <string.h>

/* ---- Step 2: projection ----------------------------------------------------- */

void dgi_f2_cpu_divergence_task(void *arg, int index, int count) {
    step_ctx *s = arg;
    cpu_f2 *c = s->c;
    const int w = c->w, h = c->h, P = c->P;
    int j0, j1;
    rows_of(h, index, count, &j0, &j1);
    for (int j = j0; j < j1; ++j) {
        const float *ur = c->u + (size_t)j * (size_t)w, *vr = c->v + (size_t)j * (size_t)w;
        const float *vb = j > 0 ? vr - w : NULL;
        float *dr = c->div + (size_t)(j + 1) * (size_t)P + 1;
        dr[0] = ur[0] + vr[0] - (vb ? vb[0] : 0.0f);
        if (vb) {
            for (int i = 1; i < w; ++i) dr[i] = (ur[i] - ur[i - 1]) + (vr[i] - vb[i]);
        } else {
            for (int i = 1; i < w; ++i) dr[i] = (ur[i] - ur[i - 1]) + vr[i];
        }
        /* Inflow edges: the closed left / bottom faces move at their speed. */
        if (s->gl != 0.0f) dr[0] -= s->gl;
        if (!vb && s->gb != 0.0f)
            for (int i = 0; i < w; ++i) dr[i] -= s->gb;
        if (!c->simple) {
            const uint8_t *kr = c->kind + (size_t)j * (size_t)w;
            for (int i = 0; i < w; ++i)
                if (kr[i] != DGI_F2_FLUID) dr[i] = 0.0f;
        }
    }
}

/* Walls are Neumann: the ghost next to a wall holds the cell's own value,
 * so the sweep's neighbour across the wall is the cell itself. */
static void set_ghosts_rows(cpu_f2 *c, float *q, int j0, int j1) {
    const int w = c->w, h = c->h, P = c->P;
    for (int j = j0; j < j1; ++j) {
        float *r = q + (size_t)(j + 1) * (size_t)P;
        r[0] = r[1];
        r[w + 1] = r[w];
    }
    if (j0 == 0) memcpy(q + 1, q + P + 1, (size_t)w * sizeof(float));
    if (j1 == h) memcpy(q + (size_t)(h + 1) * (size_t)P + 1, q + (size_t)h * (size_t)P + 1, (size_t)w * sizeof(float));
}

/* One Jacobi sweep over rows [j0, j1) of src into dst. */
static void jacobi_rows(cpu_f2 *c, const float *src, float *dst, int j0, int j1) {
    const int w = c->w, P = c->P;
    const float *dv = c->div;
    if (c->simple) {
        for (int j = j0; j < j1; ++j) {
            size_t o = (size_t)(j + 1) * (size_t)P + 1;
            const float *s = src + o, *sb = s - P, *st = s + P, *d = dv + o;
            float *out = dst + o;
            for (int i = 0; i < w; ++i) out[i] = ((s[i - 1] + s[i + 1]) + (sb[i] + st[i]) - d[i]) * 0.25f;
        }
        return;
    }
    for (int j = j0; j < j1; ++j) {
        size_t o = (size_t)(j + 1) * (size_t)P + 1;
        size_t m = (size_t)j * (size_t)w;
        const float *s = src + o, *sb = s - P, *st = s + P, *d = dv + o;
        const float *ml = c->jm[0] + m, *mr = c->jm[1] + m, *mb = c->jm[2] + m, *mt = c->jm[3] + m,
                    *fm = c->jm[4] + m;
        float *out = dst + o;
        for (int i = 0; i < w; ++i) {
            float qc = s[i];
            float l = ml[i] != 0.0f ? qc : s[i - 1];
            float r = mr[i] != 0.0f ? qc : s[i + 1];
            float b = mb[i] != 0.0f ? qc : sb[i];
            float t = mt[i] != 0.0f ? qc : st[i];
            float q = ((l + r) + (b + t) - d[i]) * 0.25f;
            out[i] = fm[i] != 0.0f ? q : 0.0f;
        }
    }
}

void dgi_f2_plain_sweep(float *dst, const float *src, const float *rhs, int w, int h) {
    const int P = w + 2;
    for (int j = 1; j <= h; ++j)
        for (int i = 1; i <= w; ++i) {
            int k = j * P + i;
            dst[k] = (src[k - 1] + src[k + 1] + src[k - P] + src[k + P] - rhs[k]) * 0.25f;
        }
}

typedef struct jacobi_ctx {
    cpu_f2 *c;
    int iterations;
    float *result; /* which buffer holds the result */
} jacobi_ctx;

static void jacobi_task(void *arg, int index, int count) {
    jacobi_ctx *jc = arg;
    cpu_f2 *c = jc->c;
    int j0, j1;
    rows_of(c->h, index, count, &j0, &j1);
    float *src = c->q, *dst = c->qn;
    for (int it = 0; it < jc->iterations; ++it) {
        jacobi_rows(c, src, dst, j0, j1);
        if (c->simple) set_ghosts_rows(c, dst, j0, j1);
        dgi_f2_pool_barrier(c->pool);
        float *t = src;
        src = dst;
        dst = t;
    }
    if (index == 0) jc->result = src;
}

static void run_jacobi(cpu_f2 *c, int iterations) {
    if (iterations <= 0) return;
    if (c->simple) set_ghosts_rows(c, c->q, 0, c->h);
    jacobi_ctx jc = {c, iterations, NULL};
    dgi_f2_pool_run(c->pool, jacobi_task, &jc);
    if (jc.result != c->q) {
        float *t = c->q;
        c->q = c->qn;
        c->qn = t;
        c->lv[0].e = c->q;
    }
}

double dgi_f2_cpu_sweep_seconds(dg_fluid2d *f, int sweeps) {
    if (!f || f->engine_kind != DG_FLUID2D_ENGINE_CPU || sweeps <= 0) return -1.0;
    cpu_f2 *c = CPU(f);
    double t0 = dg_time_seconds();
    run_jacobi(c, sweeps);
    return dg_time_seconds() - t0;
}

void dgi_f2_cpu_gradient_task(void *arg, int index, int count) {
    step_ctx *s = arg;
    cpu_f2 *c = s->c;
    const int w = c->w, h = c->h, P = c->P;
    int j0, j1;
    rows_of(h, index, count, &j0, &j1);
    for (int j = j0; j < j1; ++j) {
        const float *qr = c->q + (size_t)(j + 1) * (size_t)P + 1, *qt = qr + P;
        float *ur = c->u + (size_t)j * (size_t)w, *vr = c->v + (size_t)j * (size_t)w;
        if (c->simple) {
            for (int i = 0; i < w - 1; ++i) ur[i] -= qr[i + 1] - qr[i];
            if (j < h - 1)
                for (int i = 0; i < w; ++i) vr[i] -= qt[i] - qr[i];
        } else {
            const float *gu = c->gu + (size_t)j * (size_t)w, *gv = c->gv + (size_t)j * (size_t)w;
            for (int i = 0; i < w - 1; ++i) ur[i] -= gu[i] * (qr[i + 1] - qr[i]);
            if (j < h - 1)
                for (int i = 0; i < w; ++i) vr[i] -= gv[i] * (qt[i] - qr[i]);
        }
    }
}

/* ---- Multigrid ------------------------------------------------------------ */

static void level_masks(level *L) {
    for (int j = 0; j < L->h; ++j)
        for (int i = 0; i < L->w; ++i) {
            size_t k = (size_t)j * (size_t)L->w + (size_t)i;
            uint8_t bits = 0;
            int cnt = 0;
            const int di[4] = {-1, 1, 0, 0}, dj[4] = {0, 0, -1, 1};
            for (int d = 0; d < 4; ++d) {
                int ii = i + di[d], jj = j + dj[d];
                if (ii < 0 || jj < 0 || ii >= L->w || jj >= L->h) continue;
                if (L->kind[(size_t)jj * (size_t)L->w + (size_t)ii] == DGI_F2_SOLID) continue;
                bits |= (uint8_t)(1u << d);
                cnt++;
            }
            L->nb[k] = bits;
            L->inv_cnt[k] = (L->kind[k] == DGI_F2_FLUID && cnt > 0) ? 1.0f / (float)cnt : 0.0f;
        }
}

static dg_result build_levels(dg_fluid2d *f) {
    cpu_f2 *c = CPU(f);
    int levels = dgi_f2_mg_levels(c->w, c->h);
    for (int l = 0; l < levels; ++l) {
        level *L = &c->lv[l];
        int lw = dgi_f2_level_size(c->w, l), lh = dgi_f2_level_size(c->h, l);
        if (!L->kind) {
            L->w = lw;
            L->h = lh;
            L->P = lw + 2;
            size_t n = (size_t)lw * (size_t)lh, np = (size_t)(lw + 2) * (size_t)(lh + 2);
            L->kind = balloc(c, n);
            L->nb = balloc(c, n);
            L->inv_cnt = falloc(c, n);
            if (l > 0) {
                L->e = falloc(c, np);
                L->rhs = falloc(c, np);
            }
            if (!L->kind || !L->nb || !L->inv_cnt || (l > 0 && (!L->e || !L->rhs)))
                return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_step: out of memory for the multigrid levels");
        }
        if (l == 0) {
            memcpy(L->kind, c->kind, c->n);
        } else {
            const level *F = &c->lv[l - 1];
            for (int j = 0; j < lh; ++j)
                for (int i = 0; i < lw; ++i) {
                    bool any_dir = false, any_fluid = false;
                    for (int b = 0; b < 2; ++b)
                        for (int a = 0; a < 2; ++a) {
                            int fi = 2 * i + a, fj = 2 * j + b;
                            if (fi >= F->w || fj >= F->h) continue;
                            int k = F->kind[(size_t)fj * (size_t)F->w + (size_t)fi];
                            any_dir |= k == DGI_F2_DIRICHLET;
                            any_fluid |= k == DGI_F2_FLUID;
                        }
                    L->kind[(size_t)j * (size_t)lw + (size_t)i] =
                        any_dir ? DGI_F2_DIRICHLET : (any_fluid ? DGI_F2_FLUID : DGI_F2_SOLID);
                }
        }
        level_masks(L);
    }
    c->levels = levels;
    c->lv[0].e = c->q;
    c->lv[0].rhs = c->div;
    c->mg_ready = true;
    return DG_OK;
}

/* Red-black Gauss-Seidel sweep of one colour, in place. */
static void rbgs_color(level *L, int color) {
    const int w = L->w, h = L->h, P = L->P;
    for (int j = 0; j < h; ++j) {
        float *er = L->e + (size_t)(j + 1) * (size_t)P + 1;
        const float *rr = L->rhs + (size_t)(j + 1) * (size_t)P + 1;
        const uint8_t *nb = L->nb + (size_t)j * (size_t)w;
        const float *ic = L->inv_cnt + (size_t)j * (size_t)w;
        for (int i = (j + color) & 1; i < w; i += 2) {
            uint8_t m = nb[i];
            float sum = 0.0f;
            if (m & 1) sum += er[i - 1];
            if (m & 2) sum += er[i + 1];
            if (m & 4) sum += er[i - P];
            if (m & 8) sum += er[i + P];
            er[i] = (sum - rr[i]) * ic[i];
        }
    }
}

static void rbgs(level *L, int sweeps) {
    for (int s = 0; s < sweeps; ++s) {
        rbgs_color(L, 0);
        rbgs_color(L, 1);
    }
}

/* Residual of fluid cell (i, j): rhs - (sum of neighbours - count * e). */
static inline float residual_at(const level *L, int i, int j) {
    size_t k = (size_t)j * (size_t)L->w + (size_t)i;
    if (L->kind[k] != DGI_F2_FLUID) return 0.0f;
    const float *e = L->e + (size_t)(j + 1) * (size_t)L->P + 1 + i;
    uint8_t m = L->nb[k];
    float sum = 0.0f;
    int cnt = 0;
    if (m & 1) { sum += e[-1]; cnt++; }
    if (m & 2) { sum += e[1]; cnt++; }
    if (m & 4) { sum += e[-L->P]; cnt++; }
    if (m & 8) { sum += e[L->P]; cnt++; }
    float rhs = L->rhs[(size_t)(j + 1) * (size_t)L->P + 1 + (size_t)i];
    return rhs - (sum - (float)cnt * e[0]);
}

static void restrict_residual(const level *F, level *C) {
    for (int j = 0; j < C->h; ++j)
        for (int i = 0; i < C->w; ++i) {
            float sum = 0.0f;
            for (int b = 0; b < 2; ++b)
                for (int a = 0; a < 2; ++a) {
                    int fi = 2 * i + a, fj = 2 * j + b;
                    if (fi < F->w && fj < F->h) sum += residual_at(F, fi, fj);
                }
            size_t p = (size_t)(j + 1) * (size_t)C->P + 1 + (size_t)i;
            C->rhs[p] = C->kind[(size_t)j * (size_t)C->w + (size_t)i] == DGI_F2_FLUID ? sum : 0.0f;
        }
    memset(C->e, 0, (size_t)C->P * (size_t)(C->h + 2) * sizeof(float));
}

/* e_fine += bilinear interpolation of the coarse correction (cell centred). */
static void prolong_correct(level *F, const level *C) {
    for (int j = 0; j < F->h; ++j) {
        float y = dgi_clampf(0.5f * (float)j - 0.25f, 0.0f, (float)(C->h - 1));
        int j0 = (int)y;
        float fy = y - (float)j0;
        int j1 = j0 + (j0 < C->h - 1);
        const float *r0 = C->e + (size_t)(j0 + 1) * (size_t)C->P + 1, *r1 = C->e + (size_t)(j1 + 1) * (size_t)C->P + 1;
        float *er = F->e + (size_t)(j + 1) * (size_t)F->P + 1;
        const uint8_t *kr = F->kind + (size_t)j * (size_t)F->w;
        for (int i = 0; i < F->w; ++i) {
            if (kr[i] != DGI_F2_FLUID) continue;
            float x = dgi_clampf(0.5f * (float)i - 0.25f, 0.0f, (float)(C->w - 1));
            int i0 = (int)x;
            float fx = x - (float)i0;
            int i1 = i0 + (i0 < C->w - 1);
            float a0 = r0[i0] + fx * (r0[i1] - r0[i0]);
            float a1 = r1[i0] + fx * (r1[i1] - r1[i0]);
            er[i] += a0 + fy * (a1 - a0);
        }
    }
}

static void vcycle(cpu_f2 *c, int smooth) {
    const int L = c->levels;
    if (L == 1) {
        rbgs(&c->lv[0], DGI_F2_COARSE_SWEEPS);
        return;
    }
    for (int l = 0; l < L - 1; ++l) {
        rbgs(&c->lv[l], smooth);
        restrict_residual(&c->lv[l], &c->lv[l + 1]);
    }
    rbgs(&c->lv[L - 1], DGI_F2_COARSE_SWEEPS);
    for (int l = L - 2; l >= 0; --l) {
        prolong_correct(&c->lv[l], &c->lv[l + 1]);
        rbgs(&c->lv[l], smooth);
    }
}

/* Fine-grid sweep equivalents of one V-cycle. */
static int vcycle_work(const cpu_f2 *c, int smooth) {
    double work = 0.0, scale = 1.0;
    for (int l = 0; l < c->levels - 1; ++l) {
        work += scale * (2.0 * smooth + 2.0); /* smoothing, residual + restriction, prolongation */
        scale *= 0.25;
    }
    work += scale * DGI_F2_COARSE_SWEEPS;
    return (int)ceil(work);
}

/* Max |residual| over the fluid cells of level 0 (= the divergence the
 * gradient subtraction would leave). */
static float residual_max(cpu_f2 *c) {
    level *L = &c->lv[0];
    if (!c->mg_ready || L->kind == NULL) return 0.0f;
    float mx = 0.0f;
    for (int j = 0; j < L->h; ++j)
        for (int i = 0; i < L->w; ++i) mx = maxf(mx, fabsf(residual_at(L, i, j)));
    return mx;
}

dg_result dgi_f2_cpu_solve_pressure(dg_fluid2d *f) {
    cpu_f2 *c = CPU(f);
    const dg_fluid2d_params *p = &f->params;
    bool mg = p->pressure == DG_FLUID2D_PRESSURE_MULTIGRID;
    if ((mg || p->adaptive) && !c->mg_ready) {
        dg_result r = build_levels(f);
        if (r != DG_OK) return r;
    }
    c->lv[0].e = c->q;
    c->lv[0].rhs = c->div;
    int done = 0, work = 0;
    double t0 = dg_time_seconds();
    int cap = p->iterations;
    int block = p->adaptive ? p->check_interval : cap;
    while (done < cap) {
        int n = block < cap - done ? block : cap - done;
        if (mg) {
            for (int k = 0; k < n; ++k) vcycle(c, p->multigrid_smooth);
            work += n * vcycle_work(c, p->multigrid_smooth);
        } else {
            run_jacobi(c, n);
            work += n;
        }
        done += n;
        if (p->adaptive == DG_FLUID2D_ADAPTIVE_DIVERGENCE) {
            c->lv[0].e = c->q;
            if (residual_max(c) <= p->divergence_target) break;
        } else if (p->adaptive == DG_FLUID2D_ADAPTIVE_TIME) {
            if ((dg_time_seconds() - t0) * 1000.0 >= p->time_budget_ms) break;
        }
    }
    f->stats.iterations = done;
    f->stats.pressure_work = work;
    return DG_OK;
}
