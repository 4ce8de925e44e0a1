/* fluid3d CPU engine: the projection: divergence, the pressure solve
 * (Jacobi sweeps or multigrid V-cycles with red-black Gauss-Seidel) and the
 * gradient subtraction. */
#if defined(__GNUC__) && !defined(__clang__)
/* -O2 on GCC 12 only vectorises loops whose trip count is a known multiple
 * of the vector width; the stencil rows here are not. */
#pragma GCC optimize("O3")
#endif

#include "fluid/fluid3d_cpu_internal.h"

#include <math.h>
#include <string.h>

#include <time.h>

void dgi_f3_cpu_divergence(void *arg, int kb, int ke) {
    f3_pass *ps = (f3_pass *)arg;
    f3_cpu *c = ps->c;
    long sx = c->sx;
    long sxy = c->sxy;
    for (int k = kb; k < ke; k++)
        for (int j = 1; j <= c->ny; j++) {
            long row = (long)j * sx + (long)k * sxy;
            const float *restrict u = c->u + row, *restrict v = c->v + row, *restrict w = c->w + row;
            const float *restrict vn = c->v + row + sx, *restrict wn = c->w + row + sxy;
            const float *restrict fl = c->fl + row;
            float *restrict div = ps->dst + row;
            for (int i = 1; i <= c->nx; i++)
                div[i] = fl[i] * ((u[i + 1] - u[i]) + (vn[i] - v[i]) + (wn[i] - w[i]));
        }
}

void dgi_f3_cpu_subtract_gradient(void *arg, int kb, int ke) {
    f3_pass *ps = (f3_pass *)arg;
    f3_cpu *c = ps->c;
    long sx = c->sx;
    long sxy = c->sxy;
    for (int k = kb; k < ke; k++)
        for (int j = 1; j <= c->ny + 1; j++) {
            long row = (long)j * sx + (long)k * sxy;
            const float *restrict p = c->p + row, *restrict fl = c->fl + row;
            if (j <= c->ny && k <= c->nz) {
                float *restrict u = c->u + row;
                for (int i = 1; i <= c->nx + 1; i++) u[i] -= fl[i] * fl[i - 1] * (p[i] - p[i - 1]);
            }
            if (k <= c->nz) {
                float *restrict v = c->v + row;
                const float *restrict pb = p - sx, *restrict flb = fl - sx;
                for (int i = 1; i <= c->nx; i++) v[i] -= fl[i] * flb[i] * (p[i] - pb[i]);
            }
            if (j <= c->ny) {
                float *restrict w = c->w + row;
                const float *restrict pb = p - sxy, *restrict flb = fl - sxy;
                for (int i = 1; i <= c->nx; i++) w[i] -= fl[i] * flb[i] * (p[i] - pb[i]);
            }
        }
}

/* ------------------------------------------------------------------------ */
/* Pressure: Jacobi and multigrid                                           */

static void task_jacobi(void *arg, int kb, int ke) {
    f3_pass *ps = (f3_pass *)arg;
    f3_level *L = ps->lv;
    long sx = L->sx;
    long sxy = L->sxy;
    for (int k = kb; k < ke; k++)
        for (int j = 1; j <= L->ny; j++) {
            long row = (long)j * sx + (long)k * sxy;
            const float *restrict p = ps->src + row;
            const float *restrict b = L->b + row, *restrict inv = L->inv_n + row;
            float *restrict out = ps->dst + row;
            for (int i = 1; i <= L->nx; i++)
                out[i] = inv[i] * (p[i - 1] + p[i + 1] + p[i - sx] + p[i + sx] + p[i - sxy] + p[i + sxy] - b[i]);
        }
}

/* The Jacobi update of n cells from x (read only) into out. */
static void relax_row(int n, long sx, long sxy, const float *x, const float *restrict b, const float *restrict inv,
                      float *restrict out) {
    for (int i = 0; i < n; i++)
        out[i] = inv[i] * (x[i - 1] + x[i + 1] + x[i - sx] + x[i + sx] + x[i - sxy] + x[i + sxy] - b[i]);
}

/* One colour of red-black Gauss-Seidel in place: cells with
 * (i + j + k) % 2 == color. Same-colour cells never neighbour each other,
 * so slices may f3_run in parallel, and a row chunk can be computed for every
 * cell at once (vectorised, from cells of the other colour only) before the
 * cells of this colour are stored. */
static void task_rbgs(void *arg, int kb, int ke) {
    f3_pass *ps = (f3_pass *)arg;
    f3_level *L = ps->lv;
    long sx = L->sx;
    long sxy = L->sxy;
    float tmp[F3_CHUNK];
    for (int k = kb; k < ke; k++)
        for (int j = 1; j <= L->ny; j++) {
            long row = (long)j * sx + (long)k * sxy;
            int first = 1 + ((ps->color + j + k + 1) & 1);
            for (int i0 = 1; i0 <= L->nx; i0 += F3_CHUNK) {
                int n = L->nx + 1 - i0 < F3_CHUNK ? L->nx + 1 - i0 : F3_CHUNK;
                long q0 = row + i0;
                relax_row(n, sx, sxy, L->x + q0, L->b + q0, L->inv_n + q0, tmp);
                float *x = L->x + q0;
                for (int q = ((first - i0) & 1); q < n; q += 2) x[q] = tmp[q];
            }
        }
}

/* r = b - A x in fluid cells (A x = sum of neighbours - n x). */
static void task_residual(void *arg, int kb, int ke) {
    f3_pass *ps = (f3_pass *)arg;
    f3_level *L = ps->lv;
    long sx = L->sx;
    long sxy = L->sxy;
    for (int k = kb; k < ke; k++)
        for (int j = 1; j <= L->ny; j++) {
            long row = (long)j * sx + (long)k * sxy;
            const float *restrict p = L->x + row, *restrict b = L->b + row, *restrict nn = L->nn + row;
            const float *restrict fl = L->fl + row;
            float *restrict r = L->r + row;
            for (int i = 1; i <= L->nx; i++)
                r[i] = fl[i] * (b[i] - (p[i - 1] + p[i + 1] + p[i - sx] + p[i + sx] + p[i - sxy] + p[i + sxy] - nn[i] * p[i]));
        }
}

/* Coarse right-hand side: the coarse operator with spacing 2h is four times
 * the fine one, so b_c = 4 * mean of the 8 children's residuals. Also clears
 * the coarse solution. Runs over coarse slices. */
static void task_restrict(void *arg, int kb, int ke) {
    f3_pass *ps = (f3_pass *)arg;
    f3_level *F = ps->lv, *C = ps->coarse;
    for (int K = kb; K < ke; K++)
        for (int J = 1; J <= C->ny; J++)
            for (int I = 1; I <= C->nx; I++) {
                float s = 0.0f;
                for (int dk = 0; dk < 2; dk++) {
                    int k = 2 * K - 1 + dk;
                    if (k > F->nz) continue;
                    for (int dj = 0; dj < 2; dj++) {
                        int j = 2 * J - 1 + dj;
                        if (j > F->ny) continue;
                        const float *r = F->r + (long)j * F->sx + (long)k * F->sxy;
                        int i = 2 * I - 1;
                        s += r[i];
                        if (i + 1 <= F->nx) s += r[i + 1];
                    }
                }
                long q = I + (long)J * C->sx + (long)K * C->sxy;
                C->b[q] = 0.5f * s * C->fl[q];
                C->x[q] = 0.0f;
            }
}

/* Fine x += trilinear interpolation of the coarse correction over the coarse
 * fluid cells (weights renormalised; closed-wall ghosts weigh nothing, open
 * ones contribute zero). Runs over fine slices. */
static void task_prolong(void *arg, int kb, int ke) {
    f3_pass *ps = (f3_pass *)arg;
    f3_level *F = ps->lv, *C = ps->coarse;
    for (int k = kb; k < ke; k++) {
        int K0 = (k + 1) / 2, K1 = (k & 1) ? K0 - 1 : K0 + 1;
        for (int j = 1; j <= F->ny; j++) {
            int J0 = (j + 1) / 2, J1 = (j & 1) ? J0 - 1 : J0 + 1;
            for (int i = 1; i <= F->nx; i++) {
                long q = i + (long)j * F->sx + (long)k * F->sxy;
                if (F->fl[q] == 0.0f) continue;
                int I0 = (i + 1) / 2, I1 = (i & 1) ? I0 - 1 : I0 + 1;
                float num = 0.0f, den = 0.0f;
                for (int a = 0; a < 8; a++) {
                    int I = (a & 1) ? I1 : I0, J = (a & 2) ? J1 : J0, K = (a & 4) ? K1 : K0;
                    float wgt = ((a & 1) ? 0.25f : 0.75f) * ((a & 2) ? 0.25f : 0.75f) * ((a & 4) ? 0.25f : 0.75f);
                    long qc = I + (long)J * C->sx + (long)K * C->sxy;
                    float fw = wgt * C->fl[qc];
                    num += fw * C->x[qc];
                    den += fw;
                }
                if (den > 0.0f) F->x[q] += num / den;
            }
        }
    }
}

static void smooth(f3_cpu *c, f3_level *L, int sweeps) {
    f3_pass ps = {0};
    ps.c = c;
    ps.lv = L;
    for (int s = 0; s < sweeps; s++)
        for (int color = 0; color < 2; color++) {
            ps.color = color;
            f3_run(c, task_rbgs, &ps, 1, L->nz + 1);
        }
}

static void vcycle(f3_cpu *c, int l, int nu) {
    f3_level *L = &c->lv[l];
    if (l == c->levels - 1) {
        smooth(c, L, F3_COARSEST_SWEEPS);
        return;
    }
    f3_level *C = &c->lv[l + 1];
    smooth(c, L, nu);
    f3_pass ps = {0};
    ps.c = c;
    ps.lv = L;
    ps.coarse = C;
    f3_run(c, task_residual, &ps, 1, L->nz + 1);
    f3_run(c, task_restrict, &ps, 1, C->nz + 1);
    vcycle(c, l + 1, nu);
    f3_run(c, task_prolong, &ps, 1, L->nz + 1);
    smooth(c, L, nu);
}

/* Fine-grid sweep equivalents of one V-cycle (for stats and fair
 * comparisons): smoothing sweeps plus residual, restriction and
 * prolongation, each level weighted by its size. */
static int vcycle_work(const f3_cpu *c, int nu) {
    double w = 0.0, fine = (double)c->lv[0].nx * c->lv[0].ny * c->lv[0].nz;
    for (int l = 0; l < c->levels; l++) {
        double cells = (double)c->lv[l].nx * c->lv[l].ny * c->lv[l].nz;
        double sweeps = l == c->levels - 1 ? F3_COARSEST_SWEEPS : 2.0 * nu + 2.0;
        w += sweeps * cells / fine;
    }
    return (int)ceil(w);
}

static double now_ms(void) {
    struct timespec ts;
    timespec_get(&ts, TIME_UTC);
    return 1e3 * (double)ts.tv_sec + 1e-6 * (double)ts.tv_nsec;
}

/* Largest |b - A x| over the fluid cells: the divergence the velocity will
 * have once the gradient of the current pressure is subtracted. */
static float max_residual(f3_cpu *c) {
    f3_level *L = &c->lv[0];
    f3_pass ps = {0};
    ps.c = c;
    ps.lv = L;
    f3_run(c, task_residual, &ps, 1, L->nz + 1);
    float mx = 0.0f;
    for (int k = 1; k <= L->nz; k++)
        for (int j = 1; j <= L->ny; j++) {
            const float *r = L->r + (long)j * L->sx + (long)k * L->sxy;
            for (int i = 1; i <= L->nx; i++) {
                float a = fabsf(r[i]);
                mx = a > mx ? a : mx;
            }
        }
    return mx;
}

static void jacobi_sweeps(f3_cpu *c, int sweeps) {
    f3_pass ps = {0};
    ps.c = c;
    ps.lv = &c->lv[0];
    for (int it = 0; it < sweeps; it++) {
        ps.src = c->p;
        ps.dst = c->p2;
        f3_run(c, task_jacobi, &ps, 1, c->nz + 1);
        float *tmp = c->p;
        c->p = c->p2;
        c->p2 = tmp;
    }
    c->lv[0].x = c->p;
    c->lv[0].r = c->p2;
}

void dgi_f3_cpu_solve_pressure(dg_fluid3d *f) {
    f3_cpu *c = F3(f);
    const dg_fluid3d_params *prm = &f->params;
    f3_level *L0 = &c->lv[0];
    if (prm->cold_start) memset(c->p, 0, sizeof(float) * c->size);
    bool mg = prm->pressure == DG_FLUID3D_PRESSURE_MULTIGRID;
    int cap = prm->iterations;
    int block = prm->adaptive == DG_FLUID3D_ADAPTIVE_OFF ? cap : prm->check_interval;
    if (block < 1) block = 1;
    /* Fine-grid sweep equivalents of one iteration. */
    int work = mg ? (c->levels > 1 ? vcycle_work(c, prm->multigrid_smooth) : 2 * prm->multigrid_smooth + 1) : 1;
    double t0 = now_ms();
    int done = 0;
    if (prm->adaptive == DG_FLUID3D_ADAPTIVE_DIVERGENCE && max_residual(c) <= prm->divergence_target) cap = 0;
    while (done < cap) {
        int n = block < cap - done ? block : cap - done;
        if (!mg)
            jacobi_sweeps(c, n);
        else if (c->levels > 1)
            for (int cyc = 0; cyc < n; cyc++) vcycle(c, 0, prm->multigrid_smooth);
        else
            smooth(c, L0, n * (2 * prm->multigrid_smooth + 1));
        done += n;
        if (prm->adaptive == DG_FLUID3D_ADAPTIVE_DIVERGENCE && max_residual(c) <= prm->divergence_target) break;
        if (prm->adaptive == DG_FLUID3D_ADAPTIVE_TIME && now_ms() - t0 >= prm->time_budget_ms) break;
    }
    f->stats.pressure_seconds = 1e-3 * (now_ms() - t0);
    f->stats.iterations = done;
    f->stats.pressure_work = done * work;
}

/* ------------------------------------------------------------------------ */
