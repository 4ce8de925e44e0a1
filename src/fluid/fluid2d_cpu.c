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
#include "fluid/fluid2d_internal.h"
#include "fluid/fluid2d_color.h"

#include "core/context_internal.h"
#include "dmgl/render.h"
#include "dmgl/texture.h"

#include <float.h>
#include <stdio.h>
#include <string.h>

#define MAX_LEVELS 16

typedef struct level {
    int w, h, P;          /* size and padded stride (w + 2) */
    uint8_t *kind;        /* w*h                            */
    uint8_t *nb;          /* w*h: bit k set = neighbour k (L,R,B,T) takes part (not Neumann) */
    float *inv_cnt;       /* w*h: 1 / number of such neighbours (0 when none or not fluid) */
    float *e, *rhs;       /* padded (w+2)*(h+2); level 0 uses the engine's q and div */
} level;

typedef struct cpu_f2 {
    int w, h, P;
    size_t n, np;         /* cells, padded cells */
    float *u, *v, *fuel, *sc[4];
    float *u2, *v2, *fuel2, *sc2[4];
    float *uh, *vh, *fh, *sh[4];   /* MacCormack predictions (allocated on demand) */
    float *q, *qn, *div;           /* padded */
    /* Obstacles of the current step. */
    uint8_t *solid;
    float *ox, *oy;
    bool any_solid;
    int solid_count;
    uint8_t *kind;
    float *jm[5];                  /* obstacle Jacobi: masks of L,R,B,T neighbours (1 = Neumann), fluid */
    float *gu, *gv;                /* faces corrected by the gradient (1/0), obstacle/open path */
    bool simple;                   /* closed box without solids: the fast loops */
    bool mesh_in_kinds;            /* the solids include the last step's meshes */
    /* Mesh injection for the next step. */
    float *mdepth, *mvel;
    uint8_t *msolid;
    /* Vorticity confinement. */
    float *wc, *fcx, *fcy;
    /* Multigrid hierarchy (levels[0] aliases q/div). */
    int levels;
    level lv[MAX_LEVELS];
    bool mg_ready;
    /* Rendering. */
    dg_texture *tex;
    dg_filter tex_filter;
    uint8_t *rgba;
    dgi_f2_pool *pool;
    int threads;
    float *rowbuf[16];             /* per thread: ROW_FLOATS * w scratch for the row loops */
    float *zero_row;               /* w zeros: the faces of a closed bottom wall */
    size_t host_bytes;
} cpu_f2;

#define ROW_FLOATS 8

#define CPU(f) ((cpu_f2 *)(f)->impl)

/* min/max that compile to single instructions (libm's fminf/fmaxf are
 * calls), and a clamp built from them so that loops stay vectorisable. */
static inline float minf(float a, float b) { return a < b ? a : b; }
static inline float maxf(float a, float b) { return a > b ? a : b; }
static inline float clampf(float x, float lo, float hi) { return minf(maxf(x, lo), hi); }

/* Which coordinate of a face field has a zero wall face below sample 0:
 * the u field in x behind a closed left wall, v in y behind a closed
 * bottom wall. Samples between the wall (index -1) and sample 0 are
 * interpolated towards zero. */
enum { WALL_NONE = 0, WALL_X = 1, WALL_Y = 2 };
static inline float wall_factor(int wall, float x, float y) {
    if (wall == WALL_X) return clampf(1.0f + x, 0.0f, 1.0f);
    if (wall == WALL_Y) return clampf(1.0f + y, 0.0f, 1.0f);
    return 1.0f;
}


/* Bilinear sample of a w x h array at index-space (x, y) (sample (i, j) at
 * (i, j)), coordinates clamped to the samples: what GL's LINEAR filter
 * with CLAMP_TO_EDGE does at texel coordinate (x + 0.5, y + 0.5). */
static inline float bil(const float *a, int w, int h, float x, float y) {
    x = clampf(x, 0.0f, (float)(w - 1));
    y = clampf(y, 0.0f, (float)(h - 1));
    /* i0 <= w - 2 so that i0 + 1 is always a sample (fx = 1 at the edge). */
    int i0 = (int)x, j0 = (int)y;
    i0 = i0 < w - 2 ? i0 : w - 2;
    j0 = j0 < h - 2 ? j0 : h - 2;
    float fx = x - (float)i0, fy = y - (float)j0;
    const float *r0 = a + (size_t)j0 * (size_t)w + i0, *r1 = r0 + w;
    float a0 = r0[0] + fx * (r0[1] - r0[0]);
    float a1 = r1[0] + fx * (r1[1] - r1[0]);
    return a0 + fy * (a1 - a0);
}

static inline float bil_face(const float *a, int w, int h, float x, float y, int wall) {
    return bil(a, w, h, x, y) * wall_factor(wall, x, y);
}

/* Bilinear weights and corner indices, shared by several arrays. */
typedef struct bw {
    size_t k00, k10, k01, k11;
    float fx, fy;
} bw;

static inline bw bil_weights(int w, int h, float x, float y) {
    bw b;
    x = clampf(x, 0.0f, (float)(w - 1));
    y = clampf(y, 0.0f, (float)(h - 1));
    int i0 = (int)x, j0 = (int)y;
    i0 = i0 < w - 2 ? i0 : w - 2;
    j0 = j0 < h - 2 ? j0 : h - 2;
    b.fx = x - (float)i0;
    b.fy = y - (float)j0;
    b.k00 = (size_t)j0 * (size_t)w + (size_t)i0;
    b.k10 = b.k00 + 1;
    b.k01 = b.k00 + (size_t)w;
    b.k11 = b.k01 + 1;
    return b;
}

static inline float bil_at(const float *a, const bw *b) {
    float a0 = a[b->k00] + b->fx * (a[b->k10] - a[b->k00]);
    float a1 = a[b->k01] + b->fx * (a[b->k11] - a[b->k01]);
    return a0 + b->fy * (a1 - a0);
}

/* Bilinear samples of a at n points (x[k], y[k]) into out. The index and
 * weight computation is a loop the compiler vectorises; the gathers that
 * follow are independent of each other. The weights stay in fx/fy/idx for
 * further arrays sampled at the same points (sample_row_again). */
static void sample_row(const float *a, int w, int h, const float *x, const float *y, int n, float *out, float *fx,
                       float *fy, int32_t *idx, int wall, float *fac) {
    const float xmax = (float)(w - 1), ymax = (float)(h - 1), imax = (float)(w - 2), jmax = (float)(h - 2);
    if (wall == WALL_X)
        for (int k = 0; k < n; ++k) fac[k] = clampf(1.0f + x[k], 0.0f, 1.0f);
    else if (wall == WALL_Y)
        for (int k = 0; k < n; ++k) fac[k] = clampf(1.0f + y[k], 0.0f, 1.0f);
    for (int k = 0; k < n; ++k) {
        float xx = clampf(x[k], 0.0f, xmax), yy = clampf(y[k], 0.0f, ymax);
        float i0 = minf((float)(int32_t)xx, imax), j0 = minf((float)(int32_t)yy, jmax);
        fx[k] = xx - i0;
        fy[k] = yy - j0;
        idx[k] = (int32_t)j0 * w + (int32_t)i0;
    }
    for (int k = 0; k < n; ++k) {
        const float *p = a + idx[k];
        float a0 = p[0] + fx[k] * (p[1] - p[0]);
        float a1 = p[w] + fx[k] * (p[w + 1] - p[w]);
        out[k] = a0 + fy[k] * (a1 - a0);
    }
    if (wall != WALL_NONE)
        for (int k = 0; k < n; ++k) out[k] *= fac[k];
}

static void sample_row_again(const float *a, int w, int n, const float *fx, const float *fy, const int32_t *idx,
                             float *out) {
    for (int k = 0; k < n; ++k) {
        const float *p = a + idx[k];
        float a0 = p[0] + fx[k] * (p[1] - p[0]);
        float a1 = p[w] + fx[k] * (p[w + 1] - p[w]);
        out[k] = a0 + fy[k] * (a1 - a0);
    }
}

static inline void minmax4(const float *a, const bw *b, float *mn, float *mx) {
    float x0 = a[b->k00], x1 = a[b->k10], x2 = a[b->k01], x3 = a[b->k11];
    *mn = minf(minf(x0, x1), minf(x2, x3));
    *mx = maxf(maxf(x0, x1), maxf(x2, x3));
}

/* The staggered velocity where it is not stored: means of the nearest
 * faces. The faces of a closed left or bottom wall (not stored) are zero;
 * beyond the other edges and open edges indices are clamped to the grid.
 * wl / wb: the left / bottom edge is a closed wall. */
static inline float v_at_uface(const float *v, int w, int i, int j, bool wb) {
    const float *r1 = v + (size_t)j * (size_t)w;
    int i1 = i + 1 < w ? i + 1 : i;
    float below = j > 0 ? r1[i - w] + r1[i1 - w] : (wb ? 0.0f : r1[i] + r1[i1]);
    return 0.25f * (below + (r1[i] + r1[i1]));
}
static inline float u_at_vface(const float *u, int w, int h, int i, int j, bool wl) {
    const float *r0 = u + (size_t)j * (size_t)w, *r1 = j + 1 < h ? r0 + w : r0;
    float left = i > 0 ? r0[i - 1] + r1[i - 1] : (wl ? 0.0f : r0[0] + r1[0]);
    return 0.25f * (left + (r0[i] + r1[i]));
}
static inline float u_at_centre(const float *u, int w, int i, int j, bool wl) {
    const float *r = u + (size_t)j * (size_t)w;
    return 0.5f * ((i > 0 ? r[i - 1] : (wl ? 0.0f : r[0])) + r[i]);
}
static inline float v_at_centre(const float *v, int w, int i, int j, bool wb) {
    const float *r = v + (size_t)j * (size_t)w;
    return 0.5f * ((j > 0 ? r[i - w] : (wb ? 0.0f : r[i])) + r[i]);
}

/* ---- Allocation ---------------------------------------------------------- */

static float *falloc(cpu_f2 *c, size_t count) {
    float *p = dgi_calloc(count, sizeof(float));
    if (p) c->host_bytes += count * sizeof(float);
    return p;
}

static uint8_t *balloc(cpu_f2 *c, size_t count) {
    uint8_t *p = dgi_calloc(count, 1);
    if (p) c->host_bytes += count;
    return p;
}

static void free_levels(cpu_f2 *c) {
    for (int l = 0; l < MAX_LEVELS; ++l) {
        free(c->lv[l].kind);
        free(c->lv[l].nb);
        free(c->lv[l].inv_cnt);
        if (l > 0) {
            free(c->lv[l].e);
            free(c->lv[l].rhs);
        }
    }
    memset(c->lv, 0, sizeof c->lv);
    c->mg_ready = false;
}

static void cpu_free(cpu_f2 *c) {
    if (!c) return;
    float *fs[] = {c->u,  c->v,  c->fuel, c->u2, c->v2, c->fuel2, c->uh,  c->vh,  c->fh,  c->q,  c->qn,
                   c->div, c->ox, c->oy,  c->gu, c->gv, c->mdepth, c->mvel, c->wc, c->fcx, c->fcy};
    for (size_t k = 0; k < sizeof fs / sizeof fs[0]; ++k) free(fs[k]);
    for (int k = 0; k < 4; ++k) {
        free(c->sc[k]);
        free(c->sc2[k]);
        free(c->sh[k]);
    }
    for (int k = 0; k < 5; ++k) free(c->jm[k]);
    for (int k = 0; k < 16; ++k) free(c->rowbuf[k]);
    free(c->zero_row);
    free(c->solid);
    free(c->kind);
    free(c->msolid);
    free(c->rgba);
    free_levels(c);
    dg_texture_destroy(c->tex);
    dgi_f2_pool_destroy(c->pool);
    free(c);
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

/* ---- Step 1: velocity and fuel --------------------------------------------- */

typedef struct step_ctx {
    dg_fluid2d *f;
    cpu_f2 *c;
    float dt;
    float kv, kd, kt, kf;
    bool maccormack;
    bool vort;
    bool wl, wb;     /* closed left / bottom wall (their faces are zero) */
    int iterations;
} step_ctx;

static void rows_of(int h, int index, int count, int *j0, int *j1) {
    *j0 = (int)((long)h * index / count);
    *j1 = (int)((long)h * (index + 1) / count);
}

/* Velocity of the solid side(s) of a face, or false when both are fluid. */
static inline bool solid_face(const cpu_f2 *c, size_t a, size_t b, bool b_valid, const float *ov, float *out) {
    bool sa = c->solid[a] != 0, sb = b_valid && c->solid[b] != 0;
    if (!sa && !sb) return false;
    if (sa && sb) *out = 0.5f * (ov[a] + ov[b]);
    else *out = sa ? ov[a] : ov[b];
    return true;
}

/* Vorticity confinement force at the faces, from the velocity at the start
 * of the step. Corner curls wc(a, b) at (a+1, b+1) for a in [-1, w], b in
 * [-1, h] use faces clamped to the grid (as a clamped texture fetch). */
static void vorticity_task(void *arg, int index, int count) {
    step_ctx *s = arg;
    cpu_f2 *c = s->c;
    const int w = c->w, h = c->h;
    const int cw = w + 2; /* corner array stride: a + 1 */
    const float *u = c->u, *v = c->v;
    int j0, j1;
    /* corners rows b in [-1, h]: h + 2 rows */
    rows_of(h + 2, index, count, &j0, &j1);
    for (int bb = j0; bb < j1; ++bb) {
        int b = bb - 1;
        int b0 = b < 0 ? 0 : (b > h - 1 ? h - 1 : b), b1 = b + 1 > h - 1 ? h - 1 : (b + 1 < 0 ? 0 : b + 1);
        for (int aa = 0; aa < w + 2; ++aa) {
            int a = aa - 1;
            int a0 = a < 0 ? 0 : (a > w - 1 ? w - 1 : a), a1 = a + 1 > w - 1 ? w - 1 : (a + 1 < 0 ? 0 : a + 1);
            float dvdx = v[(size_t)b0 * (size_t)w + (size_t)a1] - v[(size_t)b0 * (size_t)w + (size_t)a0];
            float dudy = u[(size_t)b1 * (size_t)w + (size_t)a0] - u[(size_t)b0 * (size_t)w + (size_t)a0];
            c->wc[(size_t)bb * (size_t)cw + (size_t)aa] = dvdx - dudy;
        }
    }
    dgi_f2_pool_barrier(c->pool);
    /* Centre forces for cells i in [0, w], j in [0, h]. */
    const float eps = s->f->params.vorticity;
    rows_of(h + 1, index, count, &j0, &j1);
    for (int j = j0; j < j1; ++j) {
        const float *rb = c->wc + (size_t)j * (size_t)cw;       /* corner row b = j - 1 */
        const float *rt = c->wc + (size_t)(j + 1) * (size_t)cw; /* corner row b = j     */
        for (int i = 0; i <= w; ++i) {
            /* corners (i-1, j-1) (i, j-1) (i-1, j) (i, j) -> indices a+1 = i, i+1 */
            float bl = rb[i], br = rb[i + 1], tl = rt[i], tr = rt[i + 1];
            float om = 0.25f * (bl + br + tl + tr);
            float gx = 0.5f * ((fabsf(br) + fabsf(tr)) - (fabsf(bl) + fabsf(tl)));
            float gy = 0.5f * ((fabsf(tl) + fabsf(tr)) - (fabsf(bl) + fabsf(br)));
            float inv = 1.0f / (sqrtf(gx * gx + gy * gy) + 1e-5f);
            size_t k = (size_t)j * (size_t)(w + 1) + (size_t)i;
            c->fcx[k] = eps * ((gy * inv) * om);
            c->fcy[k] = -eps * ((gx * inv) * om);
        }
    }
    dgi_f2_pool_barrier(c->pool);
}

/* MacCormack predictions: plain semi-Lagrangian u, v, fuel. */
static void predict_vel_task(void *arg, int index, int count) {
    step_ctx *s = arg;
    cpu_f2 *c = s->c;
    const int w = c->w, h = c->h;
    const float dt = s->dt;
    const int wu = s->wl ? WALL_X : WALL_NONE, wv = s->wb ? WALL_Y : WALL_NONE;
    int j0, j1;
    rows_of(h, index, count, &j0, &j1);
    for (int j = j0; j < j1; ++j)
        for (int i = 0; i < w; ++i) {
            size_t k = (size_t)j * (size_t)w + (size_t)i;
            const float fi = (float)i, fj = (float)j;
            float vv = v_at_uface(c->v, w, i, j, s->wb);
            c->uh[k] = bil_face(c->u, w, h, fi - dt * c->u[k], fj - dt * vv, wu);
            float uu = u_at_vface(c->u, w, h, i, j, s->wl);
            c->vh[k] = bil_face(c->v, w, h, fi - dt * uu, fj - dt * c->v[k], wv);
            float uc = u_at_centre(c->u, w, i, j, s->wl), vc = v_at_centre(c->v, w, i, j, s->wb);
            c->fh[k] = bil(c->fuel, w, h, fi - dt * uc, fj - dt * vc);
        }
}

/* Semi-Lagrangian value at back point (x, y) in index space, or the
 * clamped MacCormack value with the prediction `hat` sampled at the
 * forward point (fx, fy). */
static inline float advect_value(const float *a, const float *hat, bool mc, int w, int h, float x, float y, float fx,
                                 float fy, float here, int wall) {
    if (!mc) return bil_face(a, w, h, x, y, wall);
    bw b = bil_weights(w, h, x, y);
    float fac = wall_factor(wall, x, y);
    float sl = bil_at(a, &b) * fac;
    float back = bil_face(hat, w, h, fx, fy, wall);
    float mn, mx;
    minmax4(a, &b, &mn, &mx);
    if (fac < 1.0f) { /* the wall's zero is one of the interpolated values */
        mn = minf(mn, 0.0f);
        mx = maxf(mx, 0.0f);
    }
    return clampf(sl + 0.5f * (here - back), mn, mx);
}

static void velocity_task_cells(void *arg, int index, int count) {
    step_ctx *s = arg;
    dg_fluid2d *f = s->f;
    cpu_f2 *c = s->c;
    const int w = c->w, h = c->h;
    const float dt = s->dt, kv = s->kv, kf = s->kf;
    const dg_fluid2d_params *p = &f->params;
    const unsigned open = p->open_edges;
    const bool right_open = (open & DG_FLUID2D_OPEN_RIGHT) != 0, top_open = (open & DG_FLUID2D_OPEN_TOP) != 0;
    const float gx = p->gravity.x, gy = p->gravity.y;
    const float beta = p->buoyancy_temperature, alpha = p->buoyancy_density * (1.0f / 3.0f);
    const float burn_prev = f->prev_burn_amount, ign_prev = f->prev_ignition;
    const bool mc = s->maccormack, vort = s->vort;
    const bool cold = p->cold_start;
    const float *u = c->u, *v = c->v, *fu = c->fuel, *T = c->sc[3];
    int j0, j1;
    rows_of(h, index, count, &j0, &j1);
    for (int j = j0; j < j1; ++j) {
        for (int i = 0; i < w; ++i) {
            size_t k = (size_t)j * (size_t)w + (size_t)i;
            float sv;
            /* u on the right face of (i, j), at (i+1, j+0.5). */
            float un;
            if (i == w - 1 && !right_open) {
                un = 0.0f;
            } else if (c->any_solid && solid_face(c, k, k + 1, i + 1 < w, c->ox, &sv)) {
                un = sv;
            } else {
                const float fi = (float)i, fj = (float)j; /* index space of the u samples */
                float vv = v_at_uface(v, w, i, j, s->wb);
                un = advect_value(u, c->uh, mc, w, h, fi - dt * u[k], fj - dt * vv, fi + dt * u[k], fj + dt * vv, u[k],
                                  s->wl ? WALL_X : WALL_NONE);
                float force = gx;
                if (vort) {
                    size_t q = (size_t)j * (size_t)(w + 1) + (size_t)i;
                    force += 0.5f * (c->fcx[q] + c->fcx[q + 1]);
                }
                un = un * kv + dt * force;
            }
            /* v on the top face of (i, j), at (i+0.5, j+1). */
            float vn;
            if (j == h - 1 && !top_open) {
                vn = 0.0f;
            } else if (c->any_solid && solid_face(c, k, k + (size_t)w, j + 1 < h, c->oy, &sv)) {
                vn = sv;
            } else {
                const float fi = (float)i, fj = (float)j;
                float uu = u_at_vface(u, w, h, i, j, s->wl);
                vn = advect_value(v, c->vh, mc, w, h, fi - dt * uu, fj - dt * v[k], fi + dt * uu, fj + dt * v[k], v[k],
                                  s->wb ? WALL_Y : WALL_NONE);
                float force = gy;
                if (beta != 0.0f || alpha != 0.0f) {
                    /* Temperature and smoke at the face: mean of the two cells. */
                    size_t kt = j + 1 < h ? k + (size_t)w : k;
                    float tf = 0.5f * (T[k] + T[kt]);
                    float df = 0.5f * ((c->sc[0][k] + c->sc[1][k] + c->sc[2][k]) +
                                       (c->sc[0][kt] + c->sc[1][kt] + c->sc[2][kt]));
                    force += beta * tf - alpha * df;
                }
                if (vort) {
                    size_t q = (size_t)j * (size_t)(w + 1) + (size_t)i;
                    force += 0.5f * (c->fcy[q] + c->fcy[q + (size_t)(w + 1)]);
                }
                vn = vn * kv + dt * force;
            }
            c->u2[k] = un;
            c->v2[k] = vn;
            /* Fuel at the centre, minus what burned in the last step. */
            float fn = 0.0f;
            if (!(c->any_solid && c->solid[k])) {
                const float fi = (float)i, fj = (float)j;
                float uc = u_at_centre(u, w, i, j, s->wl), vc = v_at_centre(v, w, i, j, s->wb);
                float fa = advect_value(fu, c->fh, mc, w, h, fi - dt * uc, fj - dt * vc, fi + dt * uc, fj + dt * vc,
                                        fu[k], WALL_NONE);
                float burned = (burn_prev > 0.0f && T[k] > ign_prev) ? minf(fu[k], burn_prev) : 0.0f;
                fn = maxf(fa - burned, 0.0f) * kf;
            }
            c->fuel2[k] = fn;
        }
    }
    /* Pressure: warm start, zero in solid and open-edge cells. */
    for (int j = j0; j < j1; ++j) {
        float *qr = c->q + (size_t)(j + 1) * (size_t)c->P + 1;
        const uint8_t *kr = c->kind + (size_t)j * (size_t)w;
        for (int i = 0; i < w; ++i)
            if (cold || kr[i] != DGI_F2_FLUID) qr[i] = 0.0f;
    }
}

/* The semi-Lagrangian velocity step in row loops (the common case). */
static void velocity_task_rows(void *arg, int index, int count) {
    step_ctx *s = arg;
    dg_fluid2d *f = s->f;
    cpu_f2 *c = s->c;
    const int w = c->w, h = c->h;
    const float dt = s->dt, kv = s->kv, kf = s->kf;
    const dg_fluid2d_params *p = &f->params;
    const unsigned open = p->open_edges;
    const bool right_open = (open & DG_FLUID2D_OPEN_RIGHT) != 0, top_open = (open & DG_FLUID2D_OPEN_TOP) != 0;
    const float gx = p->gravity.x, gy = p->gravity.y;
    const float beta = p->buoyancy_temperature, alpha = p->buoyancy_density * (1.0f / 3.0f);
    const bool buoy = beta != 0.0f || alpha != 0.0f;
    const float burn_prev = f->prev_burn_amount, ign_prev = f->prev_ignition;
    const bool vort = s->vort, cold = p->cold_start;
    const float *u = c->u, *v = c->v, *fu = c->fuel, *T = c->sc[3];
    float *buf = c->rowbuf[index];
    float *bx = buf, *by = buf + w, *fx = buf + 2 * w, *fy = buf + 3 * w, *out = buf + 4 * w, *fac = buf + 6 * w;
    int32_t *idx = (int32_t *)(void *)(buf + 5 * w);
    int j0, j1;
    rows_of(h, index, count, &j0, &j1);
    for (int j = j0; j < j1; ++j) {
        const size_t o = (size_t)j * (size_t)w;
        const float *ur = u + o, *vr = v + o;
        /* Rows below and above, clamped; below row 0 a closed wall's zero faces. */
        const float *vb = j > 0 ? vr - w : (s->wb ? c->zero_row : vr);
        const float *ut = j + 1 < h ? ur + w : ur;
        const float fj = (float)j;
        float *un = c->u2 + o, *vn = c->v2 + o, *fn = c->fuel2 + o;
        const float u_left = s->wl ? 0.0f : 1.0f; /* weight of u(-1) = u(0) when open */
        /* u faces: back-trace from (i+1, j+0.5); index space x - 1, y - 0.5. */
        for (int i = 0; i < w - 1; ++i) {
            float vv = 0.25f * ((vb[i] + vb[i + 1]) + (vr[i] + vr[i + 1]));
            bx[i] = (float)i - dt * ur[i];
            by[i] = fj - dt * vv;
        }
        {
            int i = w - 1;
            float vv = 0.25f * ((vb[i] + vb[i]) + (vr[i] + vr[i]));
            bx[i] = (float)i - dt * ur[i];
            by[i] = fj - dt * vv;
        }
        sample_row(u, w, h, bx, by, w, out, fx, fy, idx, s->wl ? WALL_X : WALL_NONE, fac);
        if (vort) {
            const float *f0 = c->fcx + (size_t)j * (size_t)(w + 1);
            for (int i = 0; i < w; ++i) un[i] = out[i] * kv + dt * (gx + 0.5f * (f0[i] + f0[i + 1]));
        } else {
            for (int i = 0; i < w; ++i) un[i] = out[i] * kv + dt * gx;
        }
        if (!right_open) un[w - 1] = 0.0f;
        /* v faces: from (i+0.5, j+1); index space x - 0.5, y - 1. */
        bx[0] = 0.0f - dt * (0.25f * (u_left * (ur[0] + ut[0]) + (ur[0] + ut[0])));
        by[0] = fj - dt * vr[0];
        for (int i = 1; i < w; ++i) {
            float uu = 0.25f * ((ur[i - 1] + ut[i - 1]) + (ur[i] + ut[i]));
            bx[i] = (float)i - dt * uu;
            by[i] = fj - dt * vr[i];
        }
        sample_row(v, w, h, bx, by, w, out, fx, fy, idx, s->wb ? WALL_Y : WALL_NONE, fac);
        {
            const float *tt = j + 1 < h ? T + o + w : T + o, *tr = T + o;
            const float *r0 = c->sc[0] + o, *g0 = c->sc[1] + o, *b0 = c->sc[2] + o;
            const float *r1 = j + 1 < h ? r0 + w : r0, *g1 = j + 1 < h ? g0 + w : g0, *b1 = j + 1 < h ? b0 + w : b0;
            const float *f0 = vort ? c->fcy + (size_t)j * (size_t)(w + 1) : NULL;
            for (int i = 0; i < w; ++i) {
                float force = gy;
                if (buoy)
                    force += beta * (0.5f * (tr[i] + tt[i])) -
                             alpha * (0.5f * ((r0[i] + g0[i] + b0[i]) + (r1[i] + g1[i] + b1[i])));
                if (vort) force += 0.5f * (f0[i] + f0[i + (w + 1)]);
                vn[i] = out[i] * kv + dt * force;
            }
        }
        if (j == h - 1 && !top_open)
            for (int i = 0; i < w; ++i) vn[i] = 0.0f;
        /* fuel at centres: index space x - 0.5, y - 0.5. */
        bx[0] = 0.0f - dt * (0.5f * (u_left * ur[0] + ur[0]));
        by[0] = fj - dt * (0.5f * (vb[0] + vr[0]));
        for (int i = 1; i < w; ++i) {
            bx[i] = (float)i - dt * (0.5f * (ur[i - 1] + ur[i]));
            by[i] = fj - dt * (0.5f * (vb[i] + vr[i]));
        }
        sample_row(fu, w, h, bx, by, w, out, fx, fy, idx, WALL_NONE, fac);
        {
            const float *fr = fu + o, *tr = T + o;
            if (burn_prev > 0.0f) {
                for (int i = 0; i < w; ++i) {
                    float burned = tr[i] > ign_prev ? minf(fr[i], burn_prev) : 0.0f;
                    fn[i] = maxf(out[i] - burned, 0.0f) * kf;
                }
            } else {
                for (int i = 0; i < w; ++i) fn[i] = maxf(out[i], 0.0f) * kf;
            }
        }
        /* Solids: faces take their velocity, cells hold no fuel. */
        if (c->any_solid) {
            const uint8_t *sr = c->solid + o, *st = j + 1 < h ? sr + w : NULL;
            float sv;
            for (int i = 0; i < w; ++i) {
                size_t k = o + (size_t)i;
                if (solid_face(c, k, k + 1, i + 1 < w, c->ox, &sv) && !(i == w - 1 && !right_open)) un[i] = sv;
                if (solid_face(c, k, k + (size_t)w, st != NULL, c->oy, &sv) && !(j == h - 1 && !top_open)) vn[i] = sv;
                if (sr[i]) fn[i] = 0.0f;
            }
        }
    }
    for (int j = j0; j < j1; ++j) {
        float *qr = c->q + (size_t)(j + 1) * (size_t)c->P + 1;
        const uint8_t *kr = c->kind + (size_t)j * (size_t)w;
        for (int i = 0; i < w; ++i)
            if (cold || kr[i] != DGI_F2_FLUID) qr[i] = 0.0f;
    }
}

static void velocity_task(void *arg, int index, int count) {
    step_ctx *s = arg;
    if (s->maccormack) velocity_task_cells(arg, index, count);
    else velocity_task_rows(arg, index, count);
}

/* Add the splats' velocity (faces) and fuel (centres) where the solver
 * computes them (not on walls, solids). Each splat touches only the cells
 * within 5 radii: beyond, exp(-25) is below float resolution of the sum. */
static void splat_bbox(const dg_fluid2d_splat_desc *s, int w, int h, int *i0, int *i1, int *j0, int *j1) {
    float r = 5.0f * s->radius + 1.0f;
    *i0 = (int)floorf(s->position.x - r);
    *i1 = (int)ceilf(s->position.x + r);
    *j0 = (int)floorf(s->position.y - r);
    *j1 = (int)ceilf(s->position.y + r);
    if (*i0 < 0) *i0 = 0;
    if (*j0 < 0) *j0 = 0;
    if (*i1 > w - 1) *i1 = w - 1;
    if (*j1 > h - 1) *j1 = h - 1;
}

static inline float gauss(const dg_fluid2d_splat_desc *s, float x, float y) {
    float dx = x - s->position.x, dy = y - s->position.y;
    return expf(-(dx * dx + dy * dy) * (1.0f / (s->radius * s->radius)));
}

static void apply_velocity_splats(dg_fluid2d *f) {
    cpu_f2 *c = CPU(f);
    const int w = c->w, h = c->h;
    const unsigned open = f->params.open_edges;
    for (int n = 0; n < f->splats.count; ++n) {
        const dg_fluid2d_splat_desc *s = &f->splats.s[n];
        if (s->velocity.x == 0.0f && s->velocity.y == 0.0f && s->fuel == 0.0f) continue;
        int i0, i1, j0, j1;
        splat_bbox(s, w, h, &i0, &i1, &j0, &j1);
        for (int j = j0; j <= j1; ++j)
            for (int i = i0; i <= i1; ++i) {
                size_t k = (size_t)j * (size_t)w + (size_t)i;
                bool sk = c->any_solid && c->solid[k];
                bool uwall = (i == w - 1 && !(open & DG_FLUID2D_OPEN_RIGHT)) ||
                             (c->any_solid && (sk || (i + 1 < w && c->solid[k + 1])));
                bool vwall = (j == h - 1 && !(open & DG_FLUID2D_OPEN_TOP)) ||
                             (c->any_solid && (sk || (j + 1 < h && c->solid[k + (size_t)w])));
                if (!uwall && s->velocity.x != 0.0f)
                    c->u2[k] += s->velocity.x * gauss(s, (float)i + 1.0f, (float)j + 0.5f);
                if (!vwall && s->velocity.y != 0.0f)
                    c->v2[k] += s->velocity.y * gauss(s, (float)i + 0.5f, (float)j + 1.0f);
                if (!sk && s->fuel != 0.0f) c->fuel2[k] += s->fuel * gauss(s, (float)i + 0.5f, (float)j + 0.5f);
            }
    }
}

/* ---- Step 2: projection ----------------------------------------------------- */

static void divergence_task(void *arg, int index, int count) {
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

static void gradient_task(void *arg, int index, int count) {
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
        float y = clampf(0.5f * (float)j - 0.25f, 0.0f, (float)(C->h - 1));
        int j0 = (int)y;
        float fy = y - (float)j0;
        int j1 = j0 + (j0 < C->h - 1);
        const float *r0 = C->e + (size_t)(j0 + 1) * (size_t)C->P + 1, *r1 = C->e + (size_t)(j1 + 1) * (size_t)C->P + 1;
        float *er = F->e + (size_t)(j + 1) * (size_t)F->P + 1;
        const uint8_t *kr = F->kind + (size_t)j * (size_t)F->w;
        for (int i = 0; i < F->w; ++i) {
            if (kr[i] != DGI_F2_FLUID) continue;
            float x = clampf(0.5f * (float)i - 0.25f, 0.0f, (float)(C->w - 1));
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

static dg_result solve_pressure(dg_fluid2d *f) {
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

/* ---- Step 3: scalars ---------------------------------------------------------- */

static void scalar_task_cells(void *arg, int index, int count) {
    step_ctx *s = arg;
    cpu_f2 *c = s->c;
    const int w = c->w, h = c->h;
    const float dt = s->dt, kd = s->kd, kt = s->kt;
    const bool mc = s->maccormack;
    int j0, j1;
    rows_of(h, index, count, &j0, &j1);
    for (int j = j0; j < j1; ++j)
        for (int i = 0; i < w; ++i) {
            size_t k = (size_t)j * (size_t)w + (size_t)i;
            if (c->any_solid && c->solid[k]) {
                for (int ch = 0; ch < 4; ++ch) c->sc2[ch][k] = 0.0f;
                continue;
            }
            const float fi = (float)i, fj = (float)j;
            float uc = u_at_centre(c->u, w, i, j, s->wl), vc = v_at_centre(c->v, w, i, j, s->wb);
            bw b = bil_weights(w, h, fi - dt * uc, fj - dt * vc);
            for (int ch = 0; ch < 4; ++ch) {
                float val = bil_at(c->sc[ch], &b);
                if (mc) {
                    float back = bil(c->sh[ch], w, h, fi + dt * uc, fj + dt * vc);
                    float mn, mx;
                    minmax4(c->sc[ch], &b, &mn, &mx);
                    val = clampf(val + 0.5f * (c->sc[ch][k] - back), mn, mx);
                }
                c->sc2[ch][k] = val * (ch < 3 ? kd : kt);
            }
        }
}

static void scalar_task_rows(void *arg, int index, int count) {
    step_ctx *s = arg;
    cpu_f2 *c = s->c;
    const int w = c->w, h = c->h;
    const float dt = s->dt, kd = s->kd, kt = s->kt;
    float *buf = c->rowbuf[index];
    float *bx = buf, *by = buf + w, *fx = buf + 2 * w, *fy = buf + 3 * w, *out = buf + 4 * w;
    int32_t *idx = (int32_t *)(void *)(buf + 5 * w);
    int j0, j1;
    rows_of(h, index, count, &j0, &j1);
    for (int j = j0; j < j1; ++j) {
        const size_t o = (size_t)j * (size_t)w;
        const float *ur = c->u + o, *vr = c->v + o, *vb = j > 0 ? vr - w : (s->wb ? c->zero_row : vr);
        const float fj = (float)j;
        bx[0] = 0.0f - dt * (0.5f * ((s->wl ? 0.0f : ur[0]) + ur[0]));
        by[0] = fj - dt * (0.5f * (vb[0] + vr[0]));
        for (int i = 1; i < w; ++i) {
            bx[i] = (float)i - dt * (0.5f * (ur[i - 1] + ur[i]));
            by[i] = fj - dt * (0.5f * (vb[i] + vr[i]));
        }
        sample_row(c->sc[0], w, h, bx, by, w, out, fx, fy, idx, WALL_NONE, NULL);
        float *d0 = c->sc2[0] + o;
        for (int i = 0; i < w; ++i) d0[i] = out[i] * kd;
        for (int ch = 1; ch < 4; ++ch) {
            float *d = c->sc2[ch] + o;
            sample_row_again(c->sc[ch], w, w, fx, fy, idx, d);
            const float k = ch < 3 ? kd : kt;
            for (int i = 0; i < w; ++i) d[i] *= k;
        }
        if (c->any_solid) {
            const uint8_t *sr = c->solid + o;
            for (int i = 0; i < w; ++i)
                if (sr[i])
                    for (int ch = 0; ch < 4; ++ch) c->sc2[ch][o + (size_t)i] = 0.0f;
        }
    }
}

static void scalar_task(void *arg, int index, int count) {
    step_ctx *s = arg;
    if (s->maccormack) scalar_task_cells(arg, index, count);
    else scalar_task_rows(arg, index, count);
}

static void predict_scalar_task(void *arg, int index, int count) {
    step_ctx *s = arg;
    cpu_f2 *c = s->c;
    const int w = c->w, h = c->h;
    const float dt = s->dt;
    int j0, j1;
    rows_of(h, index, count, &j0, &j1);
    for (int j = j0; j < j1; ++j)
        for (int i = 0; i < w; ++i) {
            size_t k = (size_t)j * (size_t)w + (size_t)i;
            const float fi = (float)i, fj = (float)j;
            float uc = u_at_centre(c->u, w, i, j, s->wl), vc = v_at_centre(c->v, w, i, j, s->wb);
            bw b = bil_weights(w, h, fi - dt * uc, fj - dt * vc);
            for (int ch = 0; ch < 4; ++ch) c->sh[ch][k] = bil_at(c->sc[ch], &b);
        }
}

static void apply_scalar_splats(dg_fluid2d *f) {
    cpu_f2 *c = CPU(f);
    const int w = c->w, h = c->h;
    for (int n = 0; n < f->splats.count; ++n) {
        const dg_fluid2d_splat_desc *s = &f->splats.s[n];
        const float amt[4] = {s->dye.x, s->dye.y, s->dye.z, s->temperature};
        if (amt[0] == 0.0f && amt[1] == 0.0f && amt[2] == 0.0f && amt[3] == 0.0f) continue;
        int i0, i1, j0, j1;
        splat_bbox(s, w, h, &i0, &i1, &j0, &j1);
        for (int j = j0; j <= j1; ++j)
            for (int i = i0; i <= i1; ++i) {
                size_t k = (size_t)j * (size_t)w + (size_t)i;
                if (c->any_solid && c->solid[k]) continue;
                float g = gauss(s, (float)i + 0.5f, (float)j + 0.5f);
                for (int ch = 0; ch < 4; ++ch)
                    c->sc2[ch][k] += amt[ch] * g;
            }
    }
}

static void combustion(dg_fluid2d *f, float dt) {
    cpu_f2 *c = CPU(f);
    const dg_fluid2d_params *p = &f->params;
    if (!(p->burn_rate > 0.0f)) return;
    const float amount = p->burn_rate * dt, ign = p->ignition_temperature, heat = p->burn_heat;
    const float sr = p->burn_smoke * p->smoke_color.x, sg = p->burn_smoke * p->smoke_color.y,
                sb = p->burn_smoke * p->smoke_color.z;
    float *T = c->sc2[3], *r = c->sc2[0], *g = c->sc2[1], *b = c->sc2[2];
    const float *fu = c->fuel;
    for (size_t k = 0; k < c->n; ++k) {
        float burn = T[k] > ign ? minf(fu[k], amount) : 0.0f;
        T[k] += heat * burn;
        r[k] += sr * burn;
        g[k] += sg * burn;
        b[k] += sb * burn;
    }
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
    dg_result r;
    if (s.maccormack && (r = ensure_mc(c)) != DG_OK) return r;
    if (s.vort && (r = ensure_vort(c)) != DG_OK) return r;

    /* 1. velocity and fuel */
    if (s.vort) dgi_f2_pool_run(c->pool, vorticity_task, &s);
    if (s.maccormack) dgi_f2_pool_run(c->pool, predict_vel_task, &s);
    dgi_f2_pool_run(c->pool, velocity_task, &s);
    apply_velocity_splats(f);
    swap(&c->u, &c->u2);
    swap(&c->v, &c->v2);
    swap(&c->fuel, &c->fuel2);
    /* 2. projection */
    dgi_f2_pool_run(c->pool, divergence_task, &s);
    r = solve_pressure(f);
    if (r != DG_OK) return r;
    dgi_f2_pool_run(c->pool, gradient_task, &s);
    /* 3. scalars */
    if (s.maccormack) dgi_f2_pool_run(c->pool, predict_scalar_task, &s);
    dgi_f2_pool_run(c->pool, scalar_task, &s);
    apply_scalar_splats(f);
    combustion(f, dt);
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
    double sum = 0.0;
    float mx = 0.0f;
    long cells = 0;
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i) {
            size_t k = (size_t)j * (size_t)w + (size_t)i;
            if (c->kind[k] != DGI_F2_FLUID) continue;
            float ul = i > 0 ? c->u[k - 1] : ((open & DG_FLUID2D_OPEN_LEFT) ? c->u[k] : 0.0f);
            float vb = j > 0 ? c->v[k - (size_t)w] : ((open & DG_FLUID2D_OPEN_BOTTOM) ? c->v[k] : 0.0f);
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
    in.fire = f->params.burn_rate > 0.0f;
    dgi_f2_colorize(&in, d, c->rgba);
    dg_result r = dg_texture_update(c->tex, 0, c->rgba);
    if (r != DG_OK) return r;
    return dgi_f2_draw_texture(f->ctx, c->tex, d, vp);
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

static const dgi_fluid2d_engine cpu_engine = {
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
    f->engine = &cpu_engine;
    build_kinds(f, false);
    return DG_OK;
}
