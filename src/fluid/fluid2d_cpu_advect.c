/* fluid2d CPU engine, steps 1 and 3: the velocity with its forces
 * (gravity, buoyancy, vorticity confinement) and the fuel, then the dye
 * and temperature, advected semi-Lagrangian or MacCormack. */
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

/* Bilinear samples of a at n points (x[k], y[k]) into out. The index and
 * weight computation is a loop the compiler vectorises; the gathers that
 * follow are independent of each other. The weights stay in fx/fy/idx for
 * further arrays sampled at the same points (sample_row_again). */
static void sample_row(const float *a, int w, int h, const float *x, const float *y, int n, float *out, float *fx,
                       float *fy, int32_t *idx, int wall, float *fac, float g) {
    const float xmax = (float)(w - 1), ymax = (float)(h - 1), imax = (float)(w - 2), jmax = (float)(h - 2);
    if (wall == WALL_X)
        for (int k = 0; k < n; ++k) fac[k] = dgi_clampf(1.0f + x[k], 0.0f, 1.0f);
    else if (wall == WALL_Y)
        for (int k = 0; k < n; ++k) fac[k] = dgi_clampf(1.0f + y[k], 0.0f, 1.0f);
    for (int k = 0; k < n; ++k) {
        float xx = dgi_clampf(x[k], 0.0f, xmax), yy = dgi_clampf(y[k], 0.0f, ymax);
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
    if (wall != WALL_NONE && g != 0.0f) /* an inflow edge's moving wall */
        for (int k = 0; k < n; ++k) out[k] = g + fac[k] * (out[k] - g);
    else if (wall != WALL_NONE)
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

/* ---- Step 1: velocity and fuel --------------------------------------------- */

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
void dgi_f2_cpu_vorticity_task(void *arg, int index, int count) {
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
void dgi_f2_cpu_predict_vel_task(void *arg, int index, int count) {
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
            float vv = v_at_uface(c->v, w, i, j, s->wb, s->gb);
            c->uh[k] = bil_face_g(c->u, w, h, fi - dt * c->u[k], fj - dt * vv, wu, s->gl);
            float uu = u_at_vface(c->u, w, h, i, j, s->wl, s->gl);
            c->vh[k] = bil_face_g(c->v, w, h, fi - dt * uu, fj - dt * c->v[k], wv, s->gb);
            float uc = u_at_centre(c->u, w, i, j, s->wl, s->gl), vc = v_at_centre(c->v, w, i, j, s->wb, s->gb);
            c->fh[k] = bil(c->fuel, w, h, fi - dt * uc, fj - dt * vc);
        }
}

/* Semi-Lagrangian value at back point (x, y) in index space, or the
 * clamped MacCormack value with the prediction `hat` sampled at the
 * forward point (fx, fy). */
static inline float advect_value(const float *a, const float *hat, bool mc, int w, int h, float x, float y, float fx,
                                 float fy, float here, int wall, float g) {
    if (!mc) return bil_face_g(a, w, h, x, y, wall, g);
    bw b = bil_weights(w, h, x, y);
    float fac = wall_factor(wall, x, y);
    float sl = g == 0.0f ? bil_at(a, &b) * fac : g + fac * (bil_at(a, &b) - g);
    float back = bil_face_g(hat, w, h, fx, fy, wall, g);
    float mn, mx;
    minmax4(a, &b, &mn, &mx);
    if (fac < 1.0f) { /* the wall's face (0, or an inflow's g) is one of the interpolated values */
        mn = minf(mn, g);
        mx = maxf(mx, g);
    }
    return dgi_clampf(sl + 0.5f * (here - back), mn, mx);
}

/* The velocity step cell by cell (MacCormack, obstacles). Longer than 80
 * lines on purpose: u, v and fuel of a cell share its neighbourhood reads
 * and the solid tests, and the loop is the step's hot path; split into
 * per-field functions it would pass a dozen locals each. */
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
                un = s->gr;
            } else if (c->any_solid && solid_face(c, k, k + 1, i + 1 < w, c->ox, &sv)) {
                un = sv;
            } else {
                const float fi = (float)i, fj = (float)j; /* index space of the u samples */
                float vv = v_at_uface(v, w, i, j, s->wb, s->gb);
                un = advect_value(u, c->uh, mc, w, h, fi - dt * u[k], fj - dt * vv, fi + dt * u[k], fj + dt * vv, u[k],
                                  s->wl ? WALL_X : WALL_NONE, s->gl);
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
                vn = s->gt;
            } else if (c->any_solid && solid_face(c, k, k + (size_t)w, j + 1 < h, c->oy, &sv)) {
                vn = sv;
            } else {
                const float fi = (float)i, fj = (float)j;
                float uu = u_at_vface(u, w, h, i, j, s->wl, s->gl);
                vn = advect_value(v, c->vh, mc, w, h, fi - dt * uu, fj - dt * v[k], fi + dt * uu, fj + dt * v[k], v[k],
                                  s->wb ? WALL_Y : WALL_NONE, s->gb);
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
            /* Fuel at the centre (combustion takes what burns, at the end of the step). */
            float fn = 0.0f;
            if (!(c->any_solid && c->solid[k])) {
                const float fi = (float)i, fj = (float)j;
                float uc = u_at_centre(u, w, i, j, s->wl, s->gl), vc = v_at_centre(v, w, i, j, s->wb, s->gb);
                float fa = advect_value(fu, c->fh, mc, w, h, fi - dt * uc, fj - dt * vc, fi + dt * uc, fj + dt * vc,
                                        fu[k], WALL_NONE, 0.0f);
                fn = maxf(fa, 0.0f) * kf;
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

/* The semi-Lagrangian velocity step in row loops (the common case). One
 * function of ~110 lines on purpose: it is the CPU engine's hot loop, each
 * row's u, v and fuel share the row pointers and the per-thread scratch
 * rows (bx, by, out, ...), and the vectoriser sees the loops whole. */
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
        const float *vb = j > 0 ? vr - w : (s->wb ? (s->gb != 0.0f ? c->inflow_row : c->zero_row) : vr);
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
        sample_row(u, w, h, bx, by, w, out, fx, fy, idx, s->wl ? WALL_X : WALL_NONE, fac, s->gl);
        if (vort) {
            const float *f0 = c->fcx + (size_t)j * (size_t)(w + 1);
            for (int i = 0; i < w; ++i) un[i] = out[i] * kv + dt * (gx + 0.5f * (f0[i] + f0[i + 1]));
        } else {
            for (int i = 0; i < w; ++i) un[i] = out[i] * kv + dt * gx;
        }
        if (!right_open) un[w - 1] = s->gr;
        /* v faces: from (i+0.5, j+1); index space x - 0.5, y - 1. */
        if (s->gl != 0.0f) bx[0] = 0.0f - dt * (0.25f * ((s->gl + s->gl) + (ur[0] + ut[0])));
        else bx[0] = 0.0f - dt * (0.25f * (u_left * (ur[0] + ut[0]) + (ur[0] + ut[0])));
        by[0] = fj - dt * vr[0];
        for (int i = 1; i < w; ++i) {
            float uu = 0.25f * ((ur[i - 1] + ut[i - 1]) + (ur[i] + ut[i]));
            bx[i] = (float)i - dt * uu;
            by[i] = fj - dt * vr[i];
        }
        sample_row(v, w, h, bx, by, w, out, fx, fy, idx, s->wb ? WALL_Y : WALL_NONE, fac, s->gb);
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
            for (int i = 0; i < w; ++i) vn[i] = s->gt;
        /* fuel at centres: index space x - 0.5, y - 0.5. */
        if (s->gl != 0.0f) bx[0] = 0.0f - dt * (0.5f * (s->gl + ur[0]));
        else bx[0] = 0.0f - dt * (0.5f * (u_left * ur[0] + ur[0]));
        by[0] = fj - dt * (0.5f * (vb[0] + vr[0]));
        for (int i = 1; i < w; ++i) {
            bx[i] = (float)i - dt * (0.5f * (ur[i - 1] + ur[i]));
            by[i] = fj - dt * (0.5f * (vb[i] + vr[i]));
        }
        sample_row(fu, w, h, bx, by, w, out, fx, fy, idx, WALL_NONE, fac, 0.0f);
        for (int i = 0; i < w; ++i) fn[i] = maxf(out[i], 0.0f) * kf;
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

void dgi_f2_cpu_velocity_task(void *arg, int index, int count) {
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

void dgi_f2_cpu_apply_velocity_splats(dg_fluid2d *f) {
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

/* ---- Step 3: scalars ---------------------------------------------------------- */

/* Inflow through an open edge brings ambient air (no dye, ambient
 * temperature): a back-trace beyond an open edge reads a ghost cell of 0
 * one cell outside, bilinearly (x, y in index space, cell centres at
 * integers). Zero-gradient inflow re-entrained the edge's own smoke and
 * built a layer under an open top (test_boundary_open_2d). */
static inline float inflow_fade(unsigned open, int w, int h, float x, float y) {
    float a = 1.0f;
    if (open & DG_FLUID2D_OPEN_LEFT) a *= dgi_clampf(1.0f + x, 0.0f, 1.0f);
    if (open & DG_FLUID2D_OPEN_RIGHT) a *= dgi_clampf((float)w - x, 0.0f, 1.0f);
    if (open & DG_FLUID2D_OPEN_BOTTOM) a *= dgi_clampf(1.0f + y, 0.0f, 1.0f);
    if (open & DG_FLUID2D_OPEN_TOP) a *= dgi_clampf((float)h - y, 0.0f, 1.0f);
    return a;
}

/* With inflow edges: a back-trace beyond an open or inflow edge reads
 * that edge's ghost (0, or the inflow's dye and temperature) one cell
 * outside, bilinearly, as fluid3d's inflow_mix; edges in the order left,
 * right, bottom, top, as the GPU engine's. */
static inline void ghost_mix(const step_ctx *s, int w, int h, float x, float y, float v[4]) {
    const float a[4] = {1.0f + x, (float)w - x, 1.0f + y, (float)h - y};
    for (int e = 0; e < DG_FLUID2D_EDGE_COUNT; ++e) {
        if (!(s->ghosts & (1u << e))) continue;
        float t = dgi_clampf(a[e], 0.0f, 1.0f);
        const float *g = s->ghost[e];
        for (int ch = 0; ch < 4; ++ch) v[ch] = g[ch] + t * (v[ch] - g[ch]);
    }
}

static void scalar_task_cells(void *arg, int index, int count) {
    step_ctx *s = arg;
    cpu_f2 *c = s->c;
    const int w = c->w, h = c->h;
    const float dt = s->dt, kd = s->kd, kt = s->kt;
    const bool mc = s->maccormack;
    const unsigned open = s->f->params.open_edges;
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
            float uc = u_at_centre(c->u, w, i, j, s->wl, s->gl), vc = v_at_centre(c->v, w, i, j, s->wb, s->gb);
            bw b = bil_weights(w, h, fi - dt * uc, fj - dt * vc);
            const float fade = open && !s->inflow ? inflow_fade(open, w, h, fi - dt * uc, fj - dt * vc) : 1.0f;
            for (int ch = 0; ch < 4; ++ch) {
                float val = bil_at(c->sc[ch], &b);
                if (mc) {
                    float back = bil(c->sh[ch], w, h, fi + dt * uc, fj + dt * vc);
                    float mn, mx;
                    minmax4(c->sc[ch], &b, &mn, &mx);
                    val = dgi_clampf(val + 0.5f * (c->sc[ch][k] - back), mn, mx);
                }
                c->sc2[ch][k] = val * (ch < 3 ? kd : kt) * fade;
            }
            if (s->inflow) {
                float vv[4] = {c->sc2[0][k], c->sc2[1][k], c->sc2[2][k], c->sc2[3][k]};
                ghost_mix(s, w, h, fi - dt * uc, fj - dt * vc, vv);
                for (int ch = 0; ch < 4; ++ch) c->sc2[ch][k] = vv[ch];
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
    const unsigned open = s->f->params.open_edges;
    int j0, j1;
    rows_of(h, index, count, &j0, &j1);
    for (int j = j0; j < j1; ++j) {
        const size_t o = (size_t)j * (size_t)w;
        const float *ur = c->u + o, *vr = c->v + o,
                    *vb = j > 0 ? vr - w : (s->wb ? (s->gb != 0.0f ? c->inflow_row : c->zero_row) : vr);
        const float fj = (float)j;
        bx[0] = 0.0f - dt * (0.5f * ((s->wl ? s->gl : ur[0]) + ur[0]));
        by[0] = fj - dt * (0.5f * (vb[0] + vr[0]));
        for (int i = 1; i < w; ++i) {
            bx[i] = (float)i - dt * (0.5f * (ur[i - 1] + ur[i]));
            by[i] = fj - dt * (0.5f * (vb[i] + vr[i]));
        }
        sample_row(c->sc[0], w, h, bx, by, w, out, fx, fy, idx, WALL_NONE, NULL, 0.0f);
        float *d0 = c->sc2[0] + o;
        for (int i = 0; i < w; ++i) d0[i] = out[i] * kd;
        for (int ch = 1; ch < 4; ++ch) {
            float *d = c->sc2[ch] + o;
            sample_row_again(c->sc[ch], w, w, fx, fy, idx, d);
            const float k = ch < 3 ? kd : kt;
            for (int i = 0; i < w; ++i) d[i] *= k;
        }
        if (s->inflow) {
            for (int i = 0; i < w; ++i) {
                size_t k = o + (size_t)i;
                float vv[4] = {c->sc2[0][k], c->sc2[1][k], c->sc2[2][k], c->sc2[3][k]};
                ghost_mix(s, w, h, bx[i], by[i], vv);
                for (int ch = 0; ch < 4; ++ch) c->sc2[ch][k] = vv[ch];
            }
        } else if (open) {
            for (int i = 0; i < w; ++i) out[i] = inflow_fade(open, w, h, bx[i], by[i]);
            for (int ch = 0; ch < 4; ++ch)
                for (int i = 0; i < w; ++i) c->sc2[ch][o + (size_t)i] *= out[i];
        }
        if (c->any_solid) {
            const uint8_t *sr = c->solid + o;
            for (int i = 0; i < w; ++i)
                if (sr[i])
                    for (int ch = 0; ch < 4; ++ch) c->sc2[ch][o + (size_t)i] = 0.0f;
        }
    }
}

void dgi_f2_cpu_scalar_task(void *arg, int index, int count) {
    step_ctx *s = arg;
    if (s->maccormack) scalar_task_cells(arg, index, count);
    else scalar_task_rows(arg, index, count);
}

void dgi_f2_cpu_predict_scalar_task(void *arg, int index, int count) {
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
            float uc = u_at_centre(c->u, w, i, j, s->wl, s->gl), vc = v_at_centre(c->v, w, i, j, s->wb, s->gb);
            bw b = bil_weights(w, h, fi - dt * uc, fj - dt * vc);
            for (int ch = 0; ch < 4; ++ch) c->sh[ch][k] = bil_at(c->sc[ch], &b);
            if (s->inflow) { /* the prediction reads the ghosts as the final value does */
                float vv[4] = {c->sh[0][k], c->sh[1][k], c->sh[2][k], c->sh[3][k]};
                ghost_mix(s, w, h, fi - dt * uc, fj - dt * vc, vv);
                for (int ch = 0; ch < 4; ++ch) c->sh[ch][k] = vv[ch];
            }
        }
}

void dgi_f2_cpu_apply_scalar_splats(dg_fluid2d *f) {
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

void dgi_f2_cpu_combustion(dg_fluid2d *f, float dt) {
    cpu_f2 *c = CPU(f);
    const dg_fluid2d_params *p = &f->params;
    if (!(p->burn_rate > 0.0f)) return;
    const float amount = p->burn_rate * dt, ign = p->ignition_temperature, heat = p->burn_heat;
    const float sr = p->burn_smoke * p->smoke_color.x, sg = p->burn_smoke * p->smoke_color.y,
                sb = p->burn_smoke * p->smoke_color.z;
    float *T = c->sc2[3], *r = c->sc2[0], *g = c->sc2[1], *b = c->sc2[2];
    float *fu = c->fuel;
    /* The fuel that burns is taken away here, in the cell and step where
     * it gives its heat and smoke (taken a step later from the advected
     * fuel, the heat release pulsed every other step: issue 15's rings). */
    for (size_t k = 0; k < c->n; ++k) {
        float burn = T[k] > ign ? minf(fu[k], amount) : 0.0f;
        fu[k] -= burn;
        T[k] += heat * burn;
        r[k] += sr * burn;
        g[k] += sg * burn;
        b[k] += sb * burn;
    }
}
