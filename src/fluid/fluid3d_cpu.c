/* fluid3d CPU engine: the reference discretisation (see dmgl/fluid3d.h).
 *
 * Storage: every field is a float array over the grid padded by one ghost
 * cell on each side, x fastest: index(i, j, k) = i + sx * (j + sy * k) with
 * interior cells 1..n. The three scalars are interleaved four floats per
 * cell (density, temperature, fuel, unused), so one trilinear tap serves
 * them all with 4-wide loads. Cell i's centre is at padded coordinate i, the x face
 * u[i] lies between cells i-1 and i (coordinate i - 0.5), so u runs over
 * 1..nx+1 (the two walls included); likewise v in y and w in z.
 *
 * Obstacles and walls: fl = 1 in fluid cells and in the ghosts of open faces,
 * 0 in solid cells and the ghosts of closed walls. Pressure is kept 0 in solid
 * cells and in every ghost, so the Jacobi update over all six neighbours,
 *     p = inv_n * (sum of neighbour p - div),   inv_n = 1 / (fluid neighbours),
 * is the Neumann condition at solids and walls and p = 0 outside open faces.
 *
 * Loops run over contiguous x rows with restrict pointers so the compiler
 * vectorises them; passes split their z range between threads where the
 * engine has more than one.
 */
#if defined(__GNUC__) && !defined(__clang__)
/* -O2 on GCC 12 only vectorises loops whose trip count is a known multiple
 * of the vector width; the stencil rows here are not. */
#pragma GCC optimize("O3")
#endif

#include "fluid/fluid3d_internal.h"
#include "fluid/fluid3d_pool.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#define F3_MAX_LEVELS 12
#define F3_COARSEST_SWEEPS 24

typedef struct f3_level {
    int nx, ny, nz, sx, sy, sz;
    long sxy;
    size_t size;
    float *x, *b, *r, *fl, *nn, *inv_n;
    bool owns;                     /* level 0 borrows the engine's arrays */
} f3_level;

typedef struct f3_cpu {
    int nx, ny, nz;
    long sx, sy, sz;
    long sxy;
    size_t size;
    float *u, *v, *w;                    /* state: face velocities            */
    float *s;                            /* state: (density, temperature, fuel, 0) per cell,
                                            interleaved like the GPU engine's texels */
    float *u1, *v1, *w1, *s1;            /* advection output, then scratch    */
    float *u2, *v2, *w2, *s2;            /* MacCormack / vorticity scratch    */
    float *p, *p2, *div;
    float *fl, *nn, *inv_n;
    float *su, *sv, *sw;                 /* velocity of the solid in each cell */
    int solid_cells;
    unsigned open_faces;                 /* the mask fl's ghosts were built for */
    bool obstacles_built;
    f3_level lv[F3_MAX_LEVELS];
    int levels;
    dgi_f3_pool *pool;
} f3_cpu;

#define F3(f) ((f3_cpu *)(f)->impl)

/* ------------------------------------------------------------------------ */
/* Helpers                                                                   */

/* min/max as compares (fminf/fmaxf are library calls on x86 because of
 * their NaN rules). clampf sends NaN to lo, so a bad value can never index
 * outside the grid. */
static inline float minf(float a, float b) { return a < b ? a : b; }
static inline float maxf(float a, float b) { return a > b ? a : b; }
static inline float clampf(float x, float lo, float hi) {
    x = x > lo ? x : lo;
    return x < hi ? x : hi;
}

/* Fill the ghosts of a (comps floats per cell), outside the index box
 * [lo, hi] per axis, with the nearest value inside (clamp to edge). */
static void fill_clamp_n(float *a, int comps, long sx, long sy, long sz, int lox, int hix, int loy, int hiy, int loz,
                         int hiz) {
    long sxy = sx * sy;
    size_t cs = (size_t)comps * sizeof(float);
    for (int k = loz; k <= hiz; k++)
        for (int j = loy; j <= hiy; j++) {
            float *row = a + ((long)k * sxy + (long)j * sx) * comps;
            for (int i = 0; i < lox; i++) memcpy(row + (long)i * comps, row + (long)lox * comps, cs);
            for (int i = hix + 1; i < sx; i++) memcpy(row + (long)i * comps, row + (long)hix * comps, cs);
        }
    for (int k = loz; k <= hiz; k++) {
        float *plane = a + (long)k * sxy * comps;
        for (int j = 0; j < loy; j++) memcpy(plane + (long)j * sx * comps, plane + (long)loy * sx * comps, cs * (size_t)sx);
        for (int j = hiy + 1; j < sy; j++) memcpy(plane + (long)j * sx * comps, plane + (long)hiy * sx * comps, cs * (size_t)sx);
    }
    for (int k = 0; k < loz; k++) memcpy(a + (long)k * sxy * comps, a + (long)loz * sxy * comps, cs * (size_t)sxy);
    for (int k = hiz + 1; k < sz; k++) memcpy(a + (long)k * sxy * comps, a + (long)hiz * sxy * comps, cs * (size_t)sxy);
}

static void fill_clamp(float *a, long sx, long sy, long sz, int lox, int hix, int loy, int hiy, int loz, int hiz) {
    fill_clamp_n(a, 1, sx, sy, sz, lox, hix, loy, hiy, loz, hiz);
}

static inline float lerpf(float a, float b, float t) { return a + t * (b - a); }

/* 1 / sqrt(x) for x >= 0 to float precision: a bit-level estimate refined
 * by three Newton steps. Unlike sqrtf (which may set errno, so compilers
 * keep it scalar) it vectorises. x = 0 gives a large finite value. */
static inline float rsqrtf(float x) {
    union {
        float f;
        uint32_t i;
    } u;
    x += 1e-30f;
    u.f = x;
    u.i = 0x5f375a86u - (u.i >> 1);
    float y = u.f, h = 0.5f * x;
    y = y * (1.5f - h * y * y);
    y = y * (1.5f - h * y * y);
    y = y * (1.5f - h * y * y);
    return y;
}

/* ------------------------------------------------------------------------ */
/* Passes. Each runs over z slices [kb, ke) of its own range.               */

typedef struct f3_pass {
    f3_cpu *c;
    const dg_fluid3d_params *prm;
    float dt;
    int color;                           /* red-black colour */
    bool correct;                        /* scalars: the MacCormack correction pass */
    f3_level *lv, *coarse;
    const float *src;                    /* generic input  */
    float *dst;                          /* generic output */
} f3_pass;

static inline void vel_at_center(const f3_cpu *c, long q, float *uu, float *vv, float *ww) {
    *uu = 0.5f * (c->u[q] + c->u[q + 1]);
    *vv = 0.5f * (c->v[q] + c->v[q + c->sx]);
    *ww = 0.5f * (c->w[q] + c->w[q + c->sxy]);
}

/* Sampling ranges (index coordinates) of each staggered component. */
typedef enum f3_comp { F3_U = 0, F3_V, F3_W, F3_C } f3_comp;

static inline void comp_range(const f3_cpu *c, f3_comp comp, int *hx, int *hy, int *hz) {
    *hx = c->nx + (comp == F3_U);
    *hy = c->ny + (comp == F3_V);
    *hz = c->nz + (comp == F3_W);
}

/* Advection works on chunks of a row: first the back-traced positions of
 * the chunk (plain arithmetic on contiguous arrays, which vectorises), then
 * the gathers of the trilinear samples. A position is kept as the lower
 * corner index per axis (clamped so the upper corner stays inside) and the
 * fraction towards the upper corner. */
#define F3_CHUNK 64

typedef struct f3_trace {
    float fx[F3_CHUNK], fy[F3_CHUNK], fz[F3_CHUNK]; /* fractions                 */
    int32_t base[F3_CHUNK];                         /* index of the lower corner */
} f3_trace;

/* Positions (x, y, z) = (i - s*uu, j - s*vv, k - s*ww) for the chunk,
 * clamped to [1, h] per axis. */
static inline void trace_chunk(f3_trace *restrict t, int n, float i0, float j, float k, float s, const float *restrict uu,
                               const float *restrict vv, const float *restrict ww, float hx, float hy, float hz,
                               int32_t sx, int32_t sxy) {
    for (int q = 0; q < n; q++) {
        float x = clampf(i0 + (float)q - s * uu[q], 1.0f, hx);
        float y = clampf(j - s * vv[q], 1.0f, hy);
        float z = clampf(k - s * ww[q], 1.0f, hz);
        /* x >= 1, so truncation is the floor. */
        float xi = minf((float)(int)x, hx - 1.0f), yi = minf((float)(int)y, hy - 1.0f), zi = minf((float)(int)z, hz - 1.0f);
        t->base[q] = (int32_t)xi + (int32_t)yi * sx + (int32_t)zi * sxy;
        t->fx[q] = x - xi;
        t->fy[q] = y - yi;
        t->fz[q] = z - zi;
    }
}

static inline long trace_base(const f3_trace *t, int q) { return t->base[q]; }

static inline float trilerp(const float *p, int sx, long sxy, float fx, float fy, float fz) {
    float c00 = lerpf(p[0], p[1], fx);
    float c10 = lerpf(p[sx], p[sx + 1], fx);
    float c01 = lerpf(p[sxy], p[sxy + 1], fx);
    float c11 = lerpf(p[sxy + sx], p[sxy + sx + 1], fx);
    return lerpf(lerpf(c00, c10, fy), lerpf(c01, c11, fy), fz);
}

static inline void corner_minmax(const float *p, int sx, long sxy, float *lo, float *hi) {
    float a = minf(minf(p[0], p[1]), minf(p[sx], p[sx + 1]));
    float b = minf(minf(p[sxy], p[sxy + 1]), minf(p[sxy + sx], p[sxy + sx + 1]));
    float c = maxf(maxf(p[0], p[1]), maxf(p[sx], p[sx + 1]));
    float d = maxf(maxf(p[sxy], p[sxy + 1]), maxf(p[sxy + sx], p[sxy + sx + 1]));
    *lo = minf(a, b);
    *hi = maxf(c, d);
}

/* The velocity at the chunk's sample points (faces of `comp`, or centres)
 * into the buffers bu, bv, bw; the component stored at the faces
 * themselves is pointed to in place rather than copied. */
static inline void chunk_velocity(const f3_cpu *c, f3_comp comp, long q0, int n, float *restrict bu, float *restrict bv,
                                  float *restrict bw, const float **uu, const float **vv, const float **ww) {
    const long sx = c->sx;
    const long sxy = c->sxy;
    const float *restrict u = c->u + q0, *restrict v = c->v + q0, *restrict w = c->w + q0;
    *uu = bu;
    *vv = bv;
    *ww = bw;
    switch (comp) {
    case F3_U:
        *uu = u;
        for (int q = 0; q < n; q++) {
            bv[q] = 0.25f * (v[q - 1] + v[q] + v[q - 1 + sx] + v[q + sx]);
            bw[q] = 0.25f * (w[q - 1] + w[q] + w[q - 1 + sxy] + w[q + sxy]);
        }
        break;
    case F3_V:
        *vv = v;
        for (int q = 0; q < n; q++) {
            bu[q] = 0.25f * (u[q - sx] + u[q] + u[q - sx + 1] + u[q + 1]);
            bw[q] = 0.25f * (w[q - sx] + w[q] + w[q - sx + sxy] + w[q + sxy]);
        }
        break;
    case F3_W:
        *ww = w;
        for (int q = 0; q < n; q++) {
            bu[q] = 0.25f * (u[q - sxy] + u[q] + u[q - sxy + 1] + u[q + 1]);
            bv[q] = 0.25f * (v[q - sxy] + v[q] + v[q - sxy + sx] + v[q + sx]);
        }
        break;
    default:
        for (int q = 0; q < n; q++) {
            bu[q] = 0.5f * (u[q] + u[q + 1]);
            bv[q] = 0.5f * (v[q] + v[q + sx]);
            bw[q] = 0.5f * (w[q] + w[q + sxy]);
        }
        break;
    }
}

/* Semi-Lagrangian advection of fields (one velocity component, or the
 * scalars sharing the centre back-trace): dst[f] = src[f] at x - dt u(x).
 * With fwd (MacCormack), the result is instead
 *     clamp(fwd + (src - fwd(x + dt u)) / 2, corners of src at x - dt u). */
static void advect_fields(f3_pass *ps, f3_comp comp, int nf, const float *const *src, const float *const *fwd,
                          float *const *dst, int kb, int ke) {
    f3_cpu *c = ps->c;
    int hx, hy, hz;
    comp_range(c, comp, &hx, &hy, &hz);
    const long sx = c->sx;
    const long sxy = c->sxy;
    const float dt = ps->dt;
    f3_trace tf, tb;
    float bu[F3_CHUNK], bv[F3_CHUNK], bw[F3_CHUNK];
    const float *uu, *vv, *ww;
    for (int k = kb; k < ke; k++)
        for (int j = 1; j <= hy; j++) {
            long row = (long)j * sx + (long)k * sxy;
            for (int i0 = 1; i0 <= hx; i0 += F3_CHUNK) {
                int n = hx + 1 - i0 < F3_CHUNK ? hx + 1 - i0 : F3_CHUNK;
                long q0 = row + i0;
                chunk_velocity(c, comp, q0, n, bu, bv, bw, &uu, &vv, &ww);
                trace_chunk(&tf, n, (float)i0, (float)j, (float)k, dt, uu, vv, ww, (float)hx, (float)hy, (float)hz, sx, (int32_t)sxy);
                if (!fwd) {
                    for (int f = 0; f < nf; f++) {
                        const float *a = src[f];
                        float *out = dst[f] + q0;
                        for (int q = 0; q < n; q++)
                            out[q] = trilerp(a + trace_base(&tf, q), sx, sxy, tf.fx[q], tf.fy[q], tf.fz[q]);
                    }
                    continue;
                }
                trace_chunk(&tb, n, (float)i0, (float)j, (float)k, -dt, uu, vv, ww, (float)hx, (float)hy, (float)hz, sx,
                            (int32_t)sxy);
                for (int f = 0; f < nf; f++) {
                    const float *a = src[f], *b = fwd[f];
                    float *out = dst[f] + q0;
                    for (int q = 0; q < n; q++) {
                        float lo, hi;
                        corner_minmax(a + trace_base(&tf, q), sx, sxy, &lo, &hi);
                        float back = trilerp(b + trace_base(&tb, q), sx, sxy, tb.fx[q], tb.fy[q], tb.fz[q]);
                        out[q] = clampf(b[q0 + q] + 0.5f * (a[q0 + q] - back), lo, hi);
                    }
                }
            }
        }
}

static void task_advect_velocity(void *arg, int kb, int ke) {
    f3_pass *ps = (f3_pass *)arg;
    f3_cpu *c = ps->c;
    /* u and v faces span z cells 1..nz, w faces 1..nz+1: the last slice of
     * the range also takes the top w wall. */
    int kw = ke + (ke == c->nz + 1);
    advect_fields(ps, F3_U, 1, (const float *const[]){c->u}, NULL, (float *const[]){c->u1}, kb, ke);
    advect_fields(ps, F3_V, 1, (const float *const[]){c->v}, NULL, (float *const[]){c->v1}, kb, ke);
    advect_fields(ps, F3_W, 1, (const float *const[]){c->w}, NULL, (float *const[]){c->w1}, kb, kw);
}

static void task_maccormack_velocity(void *arg, int kb, int ke) {
    f3_pass *ps = (f3_pass *)arg;
    f3_cpu *c = ps->c;
    int kw = ke + (ke == c->nz + 1);
    advect_fields(ps, F3_U, 1, (const float *const[]){c->u}, (const float *const[]){c->u1}, (float *const[]){c->u2}, kb, ke);
    advect_fields(ps, F3_V, 1, (const float *const[]){c->v}, (const float *const[]){c->v1}, (float *const[]){c->v2}, kb, ke);
    advect_fields(ps, F3_W, 1, (const float *const[]){c->w}, (const float *const[]){c->w1}, (float *const[]){c->w2}, kb, kw);
}

/* Trilinear sample of the interleaved scalars (4 floats per cell). */
static inline void trilerp4(const float *restrict p, long sx4, long sxy4, float fx, float fy, float fz, float *restrict out) {
    for (int c = 0; c < 4; c++) {
        float c00 = lerpf(p[c], p[4 + c], fx);
        float c10 = lerpf(p[sx4 + c], p[sx4 + 4 + c], fx);
        float c01 = lerpf(p[sxy4 + c], p[sxy4 + 4 + c], fx);
        float c11 = lerpf(p[sxy4 + sx4 + c], p[sxy4 + sx4 + 4 + c], fx);
        out[c] = lerpf(lerpf(c00, c10, fy), lerpf(c01, c11, fy), fz);
    }
}

static inline void minmax4(const float *restrict p, long sx4, long sxy4, float *restrict lo, float *restrict hi) {
    for (int c = 0; c < 4; c++) {
        float a = minf(minf(p[c], p[4 + c]), minf(p[sx4 + c], p[sx4 + 4 + c]));
        float b = minf(minf(p[sxy4 + c], p[sxy4 + 4 + c]), minf(p[sxy4 + sx4 + c], p[sxy4 + sx4 + 4 + c]));
        float d = maxf(maxf(p[c], p[4 + c]), maxf(p[sx4 + c], p[sx4 + 4 + c]));
        float e = maxf(maxf(p[sxy4 + c], p[sxy4 + 4 + c]), maxf(p[sxy4 + sx4 + c], p[sxy4 + sx4 + 4 + c]));
        lo[c] = minf(a, b);
        hi[c] = maxf(d, e);
    }
}

/* Combustion and dissipation of one cell's scalars (after advection):
 * fuel in a cell hotter than the ignition temperature burns; nothing stays
 * inside solids. */
typedef struct f3_react {
    float kd, kt, kf, burn_max, ign, heat, smoke;
} f3_react;

static inline f3_react react_params(const dg_fluid3d_params *prm, float dt) {
    f3_react r;
    r.kd = 1.0f / (1.0f + prm->density_dissipation * dt);
    r.kt = 1.0f / (1.0f + prm->temperature_dissipation * dt);
    r.kf = 1.0f / (1.0f + prm->fuel_dissipation * dt);
    r.burn_max = prm->burn_rate * dt;
    r.ign = prm->ignition_temperature;
    r.heat = prm->burn_heat;
    r.smoke = prm->burn_smoke;
    return r;
}

static inline void react(const f3_react *r, const float *in, float fl, float *out) {
    float T = in[1], F = in[2];
    float burned = T > r->ign ? (F < r->burn_max ? F : r->burn_max) : 0.0f;
    out[0] = (in[0] + r->smoke * burned) * r->kd * fl;
    out[1] = (T + r->heat * burned) * r->kt * fl;
    out[2] = (F - burned) * r->kf * fl;
    out[3] = 0.0f;
}

/* Scalars: one back-trace per cell for all three. Semi-Lagrangian writes
 * s1 (reacted unless MacCormack follows); MacCormack corrects s1 into s2
 * and reacts. */
static void advect_scalars(f3_pass *ps, bool maccormack, int kb, int ke) {
    f3_cpu *c = ps->c;
    const long sx = c->sx, sxy = c->sxy, sx4 = 4 * sx, sxy4 = 4 * sxy;
    const float dt = ps->dt;
    const f3_react rc = react_params(ps->prm, dt);
    const bool mc = ps->correct;
    f3_trace tf, tb;
    float bu[F3_CHUNK], bv[F3_CHUNK], bw[F3_CHUNK];
    const float *uu, *vv, *ww;
    for (int k = kb; k < ke; k++)
        for (int j = 1; j <= c->ny; j++) {
            long row = (long)j * sx + (long)k * sxy;
            for (int i0 = 1; i0 <= c->nx; i0 += F3_CHUNK) {
                int n = c->nx + 1 - i0 < F3_CHUNK ? c->nx + 1 - i0 : F3_CHUNK;
                long q0 = row + i0;
                chunk_velocity(c, F3_C, q0, n, bu, bv, bw, &uu, &vv, &ww);
                trace_chunk(&tf, n, (float)i0, (float)j, (float)k, dt, uu, vv, ww, (float)c->nx, (float)c->ny,
                            (float)c->nz, (int32_t)sx, (int32_t)sxy);
                const float *fl = c->fl + q0;
                if (!mc) {
                    float *out = c->s1 + 4 * q0;
                    for (int q = 0; q < n; q++) {
                        float v[4];
                        trilerp4(c->s + 4 * (long)tf.base[q], sx4, sxy4, tf.fx[q], tf.fy[q], tf.fz[q], v);
                        if (maccormack)
                            memcpy(out + 4 * q, v, sizeof v);
                        else
                            react(&rc, v, fl[q], out + 4 * q);
                    }
                    continue;
                }
                trace_chunk(&tb, n, (float)i0, (float)j, (float)k, -dt, uu, vv, ww, (float)c->nx, (float)c->ny,
                            (float)c->nz, (int32_t)sx, (int32_t)sxy);
                const float *src = c->s + 4 * q0, *fwd = c->s1 + 4 * q0;
                float *out = c->s2 + 4 * q0;
                for (int q = 0; q < n; q++) {
                    float lo[4], hi[4], back[4], v[4];
                    minmax4(c->s + 4 * (long)tf.base[q], sx4, sxy4, lo, hi);
                    trilerp4(c->s1 + 4 * (long)tb.base[q], sx4, sxy4, tb.fx[q], tb.fy[q], tb.fz[q], back);
                    for (int ch = 0; ch < 4; ch++)
                        v[ch] = clampf(fwd[4 * q + ch] + 0.5f * (src[4 * q + ch] - back[ch]), lo[ch], hi[ch]);
                    react(&rc, v, fl[q], out + 4 * q);
                }
            }
        }
}

static void task_advect_scalars(void *arg, int kb, int ke) {
    f3_pass *ps = (f3_pass *)arg;
    advect_scalars(ps, ps->prm->advection == DG_FLUID3D_ADVECT_MACCORMACK, kb, ke);
}

static void task_maccormack_scalars(void *arg, int kb, int ke) {
    f3_pass ps = *(f3_pass *)arg;
    ps.correct = true;
    advect_scalars(&ps, true, kb, ke);
}

static void center_velocity_row(int nx, long sx, long sxy, const float *restrict u, const float *restrict v,
                                const float *restrict w, float *restrict cu, float *restrict cv, float *restrict cw) {
    for (int i = 1; i <= nx; i++) {
        cu[i] = 0.5f * (u[i] + u[i + 1]);
        cv[i] = 0.5f * (v[i] + v[i + sx]);
        cw[i] = 0.5f * (w[i] + w[i + sxy]);
    }
}

/* Centred velocity (for vorticity) into u1, v1, w1. */
static void task_center_velocity(void *arg, int kb, int ke) {
    f3_pass *ps = (f3_pass *)arg;
    f3_cpu *c = ps->c;
    for (int k = kb; k < ke; k++)
        for (int j = 1; j <= c->ny; j++) {
            long row = (long)j * c->sx + (long)k * c->sxy;
            center_velocity_row(c->nx, c->sx, c->sxy, c->u + row, c->v + row, c->w + row, c->u1 + row, c->v1 + row,
                                c->w1 + row);
        }
}

static void vorticity_row(int nx, long sx, long sxy, const float *restrict cu, const float *restrict cv,
                          const float *restrict cw, float *restrict o4) {
    for (int i = 1; i <= nx; i++) {
        float wx = 0.5f * ((cw[i + sx] - cw[i - sx]) - (cv[i + sxy] - cv[i - sxy]));
        float wy = 0.5f * ((cu[i + sxy] - cu[i - sxy]) - (cw[i + 1] - cw[i - 1]));
        float wz = 0.5f * ((cv[i + 1] - cv[i - 1]) - (cu[i + sx] - cu[i - sx]));
        float q = wx * wx + wy * wy + wz * wz;
        o4[4 * i] = wx;
        o4[4 * i + 1] = wy;
        o4[4 * i + 2] = wz;
        o4[4 * i + 3] = q * rsqrtf(q);
    }
}

/* Vorticity (central differences of the centred velocity) and its
 * magnitude into s1, interleaved (wx, wy, wz, |w|). */
static void task_vorticity(void *arg, int kb, int ke) {
    f3_pass *ps = (f3_pass *)arg;
    f3_cpu *c = ps->c;
    for (int k = kb; k < ke; k++)
        for (int j = 1; j <= c->ny; j++) {
            long row = (long)j * c->sx + (long)k * c->sxy;
            vorticity_row(c->nx, c->sx, c->sxy, c->u1 + row, c->v1 + row, c->w1 + row, c->s1 + 4 * row);
        }
}

/* One row of the centred force (restrict parameters let the compiler
 * vectorise it): o4 interleaved vorticity, s4 interleaved scalars. */
static void force_row(int nx, long sx, long sxy, float eps, float alpha, float beta, const float *restrict o4,
                      const float *restrict s4, const float *restrict fl, float *restrict fx, float *restrict fy,
                      float *restrict fz) {
    const long sx4 = 4 * sx, sxy4 = 4 * sxy;
    for (int i = 1; i <= nx; i++) {
        const float *o = o4 + 4 * i;
        float gx = 0.5f * (o[4 + 3] - o[-4 + 3]);
        float gy = 0.5f * (o[sx4 + 3] - o[-sx4 + 3]);
        float gz = 0.5f * (o[sxy4 + 3] - o[-sxy4 + 3]);
        float inv = rsqrtf(gx * gx + gy * gy + gz * gz);
        gx *= inv;
        gy *= inv;
        gz *= inv;
        float s = eps * fl[i];
        fx[i] = s * (gy * o[2] - gz * o[1]);
        fy[i] = s * (gz * o[0] - gx * o[2]) + (beta * s4[4 * i + 1] - alpha * s4[4 * i]) * fl[i];
        fz[i] = s * (gx * o[1] - gy * o[0]);
    }
}

static void buoyancy_row(int nx, float alpha, float beta, const float *restrict s4, const float *restrict fl,
                         float *restrict fx, float *restrict fy, float *restrict fz) {
    for (int i = 1; i <= nx; i++) {
        fx[i] = 0.0f;
        fy[i] = (beta * s4[4 * i + 1] - alpha * s4[4 * i]) * fl[i];
        fz[i] = 0.0f;
    }
}

/* Centred force: vorticity confinement eps * (N x omega), N = grad|w|/|grad|w||,
 * plus buoyancy along +Y; into u1, v1, w1 (zero in solids). */
static void task_center_force(void *arg, int kb, int ke) {
    f3_pass *ps = (f3_pass *)arg;
    f3_cpu *c = ps->c;
    const dg_fluid3d_params *prm = ps->prm;
    float eps = prm->vorticity, alpha = prm->buoyancy_density, beta = prm->buoyancy_temperature;
    long sx = c->sx;
    long sxy = c->sxy;
    for (int k = kb; k < ke; k++)
        for (int j = 1; j <= c->ny; j++) {
            long row = (long)j * sx + (long)k * sxy;
            if (eps != 0.0f)
                force_row(c->nx, sx, sxy, eps, alpha, beta, c->s1 + 4 * row, c->s + 4 * row, c->fl + row, c->u1 + row,
                          c->v1 + row, c->w1 + row);
            else
                buoyancy_row(c->nx, alpha, beta, c->s + 4 * row, c->fl + row, c->u1 + row, c->v1 + row, c->w1 + row);
        }
}

/* Faces between two interior cells gain dt * (average of the centred
 * forces on both sides + gravity). */
static void task_apply_force(void *arg, int kb, int ke) {
    f3_pass *ps = (f3_pass *)arg;
    f3_cpu *c = ps->c;
    float dt = ps->dt;
    const dg_fluid3d_params *prm = ps->prm;
    float gx = prm->gravity.x * dt, gy = prm->gravity.y * dt, gz = prm->gravity.z * dt;
    float h = 0.5f * dt;
    long sx = c->sx;
    long sxy = c->sxy;
    for (int k = kb; k < ke; k++)
        for (int j = 1; j <= c->ny; j++) {
            long row = (long)j * sx + (long)k * sxy;
            float *restrict u = c->u + row, *restrict v = c->v + row, *restrict w = c->w + row;
            const float *restrict fx = c->u1 + row, *restrict fy = c->v1 + row, *restrict fz = c->w1 + row;
            for (int i = 2; i <= c->nx; i++) u[i] += h * (fx[i - 1] + fx[i]) + gx;
            if (j >= 2)
                for (int i = 1; i <= c->nx; i++) v[i] += h * (fy[i - sx] + fy[i]) + gy;
            if (k >= 2)
                for (int i = 1; i <= c->nx; i++) w[i] += h * (fz[i - sxy] + fz[i]) + gz;
        }
}

/* Faces touching a solid cell or a closed wall take the solid's velocity. */
static void task_boundary(void *arg, int kb, int ke) {
    f3_pass *ps = (f3_pass *)arg;
    f3_cpu *c = ps->c;
    long sx = c->sx;
    long sxy = c->sxy;
    for (int k = kb; k < ke; k++) {
        for (int j = 1; j <= c->ny + 1; j++) {
            long row = (long)j * sx + (long)k * sxy;
            const float *restrict fl = c->fl + row;
            if (j <= c->ny && k <= c->nz) {
                float *restrict u = c->u + row;
                const float *restrict s = c->su + row;
                for (int i = 1; i <= c->nx + 1; i++) {
                    float open = fl[i] * fl[i - 1];
                    float sv = (1.0f - fl[i]) * s[i] + fl[i] * s[i - 1];
                    u[i] = open * u[i] + (1.0f - open) * sv;
                }
            }
            if (k <= c->nz) {
                float *restrict v = c->v + row;
                const float *restrict s = c->sv + row;
                const float *restrict flb = c->fl + row - sx;
                const float *restrict sb = c->sv + row - sx;
                for (int i = 1; i <= c->nx; i++) {
                    float open = fl[i] * flb[i];
                    float sv = (1.0f - fl[i]) * s[i] + fl[i] * sb[i];
                    v[i] = open * v[i] + (1.0f - open) * sv;
                }
            }
            if (j <= c->ny) {
                float *restrict w = c->w + row;
                const float *restrict s = c->sw + row;
                const float *restrict flb = c->fl + row - sxy;
                const float *restrict sb = c->sw + row - sxy;
                for (int i = 1; i <= c->nx; i++) {
                    float open = fl[i] * flb[i];
                    float sv = (1.0f - fl[i]) * s[i] + fl[i] * sb[i];
                    w[i] = open * w[i] + (1.0f - open) * sv;
                }
            }
        }
    }
}

static void task_divergence(void *arg, int kb, int ke) {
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

static void task_subtract_gradient(void *arg, int kb, int ke) {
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
 * so slices may run in parallel, and a row chunk can be computed for every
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

static void run(f3_cpu *c, dgi_f3_task task, f3_pass *ps, int kb, int ke) {
    dgi_f3_pool_run(c->pool, task, ps, kb, ke);
}

static void smooth(f3_cpu *c, f3_level *L, int sweeps) {
    f3_pass ps = {0};
    ps.c = c;
    ps.lv = L;
    for (int s = 0; s < sweeps; s++)
        for (int color = 0; color < 2; color++) {
            ps.color = color;
            run(c, task_rbgs, &ps, 1, L->nz + 1);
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
    run(c, task_residual, &ps, 1, L->nz + 1);
    run(c, task_restrict, &ps, 1, C->nz + 1);
    vcycle(c, l + 1, nu);
    run(c, task_prolong, &ps, 1, L->nz + 1);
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
    run(c, task_residual, &ps, 1, L->nz + 1);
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
        run(c, task_jacobi, &ps, 1, c->nz + 1);
        float *tmp = c->p;
        c->p = c->p2;
        c->p2 = tmp;
    }
    c->lv[0].x = c->p;
    c->lv[0].r = c->p2;
}

static void solve_pressure(dg_fluid3d *f) {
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
/* Obstacles                                                                 */

static void level_flags(f3_level *L, unsigned open) {
    int sx = L->sx, sy = L->sy, sz = L->sz;
    long sxy = L->sxy;
    /* Ghost faces. */
    for (int k = 0; k < sz; k++)
        for (int j = 0; j < sy; j++) {
            L->fl[(long)j * sx + (long)k * sxy] = (open & DG_FLUID3D_OPEN_NEG_X) ? 1.0f : 0.0f;
            L->fl[sx - 1 + (long)j * sx + (long)k * sxy] = (open & DG_FLUID3D_OPEN_POS_X) ? 1.0f : 0.0f;
        }
    for (int k = 0; k < sz; k++)
        for (int i = 0; i < sx; i++) {
            L->fl[i + (long)k * sxy] = (open & DG_FLUID3D_OPEN_NEG_Y) ? 1.0f : 0.0f;
            L->fl[i + (long)(sy - 1) * sx + (long)k * sxy] = (open & DG_FLUID3D_OPEN_POS_Y) ? 1.0f : 0.0f;
        }
    for (int j = 0; j < sy; j++)
        for (int i = 0; i < sx; i++) {
            L->fl[i + (long)j * sx] = (open & DG_FLUID3D_OPEN_NEG_Z) ? 1.0f : 0.0f;
            L->fl[i + (long)j * sx + (long)(sz - 1) * sxy] = (open & DG_FLUID3D_OPEN_POS_Z) ? 1.0f : 0.0f;
        }
    for (int k = 1; k <= L->nz; k++)
        for (int j = 1; j <= L->ny; j++)
            for (int i = 1; i <= L->nx; i++) {
                long q = i + (long)j * sx + (long)k * sxy;
                float n = 0.0f;
                if (L->fl[q] != 0.0f)
                    n = L->fl[q - 1] + L->fl[q + 1] + L->fl[q - sx] + L->fl[q + sx] + L->fl[q - sxy] + L->fl[q + sxy];
                L->nn[q] = n;
                L->inv_n[q] = n > 0.0f ? 1.0f / n : 0.0f;
            }
}

static void build_obstacles(dg_fluid3d *f, const uint8_t *solid, const float *velocity) {
    f3_cpu *c = F3(f);
    unsigned open = f->params.open_faces;
    int solid_cells = 0;
    for (int k = 1; k <= c->nz; k++)
        for (int j = 1; j <= c->ny; j++)
            for (int i = 1; i <= c->nx; i++) {
                long q = i + (long)j * c->sx + (long)k * c->sxy;
                size_t e = (size_t)(i - 1) + (size_t)c->nx * ((size_t)(j - 1) + (size_t)c->ny * (size_t)(k - 1));
                bool s = solid && solid[e];
                c->fl[q] = s ? 0.0f : 1.0f;
                c->su[q] = s && velocity ? velocity[3 * e + 0] : 0.0f;
                c->sv[q] = s && velocity ? velocity[3 * e + 1] : 0.0f;
                c->sw[q] = s && velocity ? velocity[3 * e + 2] : 0.0f;
                if (s) {
                    /* Pressure must be 0 in solids for the Jacobi form; the
                     * scalars are emptied after the next advection. */
                    solid_cells++;
                    c->p[q] = 0.0f;
                }
            }
    level_flags(&c->lv[0], open);
    for (int l = 1; l < c->levels; l++) {
        f3_level *F = &c->lv[l - 1], *C = &c->lv[l];
        for (int K = 1; K <= C->nz; K++)
            for (int J = 1; J <= C->ny; J++)
                for (int I = 1; I <= C->nx; I++) {
                    float any = 0.0f;
                    for (int a = 0; a < 8; a++) {
                        int i = 2 * I - 1 + (a & 1), j = 2 * J - 1 + ((a >> 1) & 1), k = 2 * K - 1 + ((a >> 2) & 1);
                        if (i > F->nx || j > F->ny || k > F->nz) continue;
                        if (F->fl[i + (long)j * F->sx + (long)k * F->sxy] != 0.0f) any = 1.0f;
                    }
                    C->fl[I + (long)J * C->sx + (long)K * C->sxy] = any;
                }
        level_flags(C, open);
    }
    c->solid_cells = solid_cells;
    c->open_faces = open;
    c->obstacles_built = true;
}

static dg_result cpu_set_obstacles(dg_fluid3d *f, const uint8_t *solid, const float *velocity) {
    build_obstacles(f, solid, velocity);
    return DG_OK;
}

/* ------------------------------------------------------------------------ */
/* Step                                                                      */

/* Vorticity of the centred velocity into s1 (wx, wy, wz, |w|). */
static void compute_vorticity(f3_cpu *c, f3_pass *ps) {
    run(c, task_center_velocity, ps, 1, c->nz + 1);
    fill_clamp(c->u1, c->sx, c->sy, c->sz, 1, c->nx, 1, c->ny, 1, c->nz);
    fill_clamp(c->v1, c->sx, c->sy, c->sz, 1, c->nx, 1, c->ny, 1, c->nz);
    fill_clamp(c->w1, c->sx, c->sy, c->sz, 1, c->nx, 1, c->ny, 1, c->nz);
    run(c, task_vorticity, ps, 1, c->nz + 1);
}

static void swap(float **a, float **b) {
    float *t = *a;
    *a = *b;
    *b = t;
}

static void fill_velocity_ghosts(f3_cpu *c) {
    fill_clamp(c->u, c->sx, c->sy, c->sz, 1, c->nx + 1, 1, c->ny, 1, c->nz);
    fill_clamp(c->v, c->sx, c->sy, c->sz, 1, c->nx, 1, c->ny + 1, 1, c->nz);
    fill_clamp(c->w, c->sx, c->sy, c->sz, 1, c->nx, 1, c->ny, 1, c->nz + 1);
}

static void enforce_boundary(f3_cpu *c, f3_pass *ps) {
    run(c, task_boundary, ps, 1, c->nz + 2);
}

static dg_result cpu_step(dg_fluid3d *f, float dt) {
    f3_cpu *c = F3(f);
    const dg_fluid3d_params *prm = &f->params;
    if (!c->obstacles_built || c->open_faces != prm->open_faces) build_obstacles(f, NULL, NULL);
    f3_pass ps = {0};
    ps.c = c;
    ps.prm = prm;
    ps.dt = dt;

    /* 1. Advection by the current (projected) velocity. */
    fill_velocity_ghosts(c);
    run(c, task_advect_velocity, &ps, 1, c->nz + 1);
    run(c, task_advect_scalars, &ps, 1, c->nz + 1);
    if (prm->advection == DG_FLUID3D_ADVECT_MACCORMACK) {
        /* The forward results are in u1.. / d1..; the corrected ones go to u2.. / d2.. */
        run(c, task_maccormack_velocity, &ps, 1, c->nz + 1);
        run(c, task_maccormack_scalars, &ps, 1, c->nz + 1);
        swap(&c->u, &c->u2);
        swap(&c->v, &c->v2);
        swap(&c->w, &c->w2);
        swap(&c->s, &c->s2);
    } else {
        swap(&c->u, &c->u1);
        swap(&c->v, &c->v1);
        swap(&c->w, &c->w1);
        swap(&c->s, &c->s1);
    }

    /* 2. Combustion and dissipation of the scalars happened in their
     * advection; the velocity's dissipation: */
    if (prm->velocity_dissipation > 0.0f) {
        float kv = 1.0f / (1.0f + prm->velocity_dissipation * dt);
        for (size_t q = 0; q < c->size; q++) {
            c->u[q] *= kv;
            c->v[q] *= kv;
            c->w[q] *= kv;
        }
    }

    /* 3. Forces. */
    bool buoyant = prm->buoyancy_density != 0.0f || prm->buoyancy_temperature != 0.0f;
    bool gravity = prm->gravity.x != 0.0f || prm->gravity.y != 0.0f || prm->gravity.z != 0.0f;
    if (prm->vorticity != 0.0f) {
        compute_vorticity(c, &ps);
        fill_clamp_n(c->s1, 4, c->sx, c->sy, c->sz, 1, c->nx, 1, c->ny, 1, c->nz);
    }
    if (prm->vorticity != 0.0f || buoyant || gravity) {
        run(c, task_center_force, &ps, 1, c->nz + 1);
        run(c, task_apply_force, &ps, 1, c->nz + 1);
    }

    /* 4. Obstacles and walls, 5. projection. */
    enforce_boundary(c, &ps);
    ps.dst = c->div;
    run(c, task_divergence, &ps, 1, c->nz + 1);
    c->lv[0].x = c->p;
    c->lv[0].r = c->p2;
    solve_pressure(f);
    run(c, task_subtract_gradient, &ps, 1, c->nz + 2);
    f->stats.solid_cells = c->solid_cells;
    return DG_OK;
}

/* ------------------------------------------------------------------------ */
/* Splats, fields                                                            */

static void splat_array(f3_cpu *c, float *a, int stride, float amount, float px, float py, float pz, float r,
                        int ilo, int ihi, int jlo, int jhi, int klo, int khi) {
    /* (px, py, pz): the splat centre in this array's index coordinates. The
     * Gaussian is separable: one exp per axis and cell index, not per cell. */
    float reach = 3.0f * r, inv_r2 = 1.0f / (r * r);
    int i0 = (int)floorf(px - reach), i1 = (int)ceilf(px + reach);
    int j0 = (int)floorf(py - reach), j1 = (int)ceilf(py + reach);
    int k0 = (int)floorf(pz - reach), k1 = (int)ceilf(pz + reach);
    if (i0 < ilo) i0 = ilo;
    if (j0 < jlo) j0 = jlo;
    if (k0 < klo) k0 = klo;
    if (i1 > ihi) i1 = ihi;
    if (j1 > jhi) j1 = jhi;
    if (k1 > khi) k1 = khi;
    if (i0 > i1 || j0 > j1 || k0 > k1) return;
    float *g = (float *)malloc(sizeof(float) * (size_t)((i1 - i0 + 1) + (j1 - j0 + 1) + (k1 - k0 + 1)));
    if (!g) return;
    float *gx = g, *gy = gx + (i1 - i0 + 1), *gz = gy + (j1 - j0 + 1);
    for (int i = i0; i <= i1; i++) gx[i - i0] = expf(-((float)i - px) * ((float)i - px) * inv_r2);
    for (int j = j0; j <= j1; j++) gy[j - j0] = expf(-((float)j - py) * ((float)j - py) * inv_r2);
    for (int k = k0; k <= k1; k++) gz[k - k0] = amount * expf(-((float)k - pz) * ((float)k - pz) * inv_r2);
    for (int k = k0; k <= k1; k++)
        for (int j = j0; j <= j1; j++) {
            float w = gz[k - k0] * gy[j - j0];
            float *row = a + ((long)j * c->sx + (long)k * c->sxy) * stride;
            for (int i = i0; i <= i1; i++) row[(long)i * stride] += w * gx[i - i0];
        }
    free(g);
}

static dg_result cpu_splat(dg_fluid3d *f, const dg_fluid3d_splat_desc *s) {
    f3_cpu *c = F3(f);
    /* Grid x -> centre index coordinate x + 0.5, x-face index coordinate x + 1. */
    float cx = s->position.x + 0.5f, cy = s->position.y + 0.5f, cz = s->position.z + 0.5f;
    int nx = c->nx, ny = c->ny, nz = c->nz;
    if (s->density != 0.0f) splat_array(c, c->s, 4, s->density, cx, cy, cz, s->radius, 1, nx, 1, ny, 1, nz);
    if (s->temperature != 0.0f) splat_array(c, c->s + 1, 4, s->temperature, cx, cy, cz, s->radius, 1, nx, 1, ny, 1, nz);
    if (s->fuel != 0.0f) splat_array(c, c->s + 2, 4, s->fuel, cx, cy, cz, s->radius, 1, nx, 1, ny, 1, nz);
    if (s->velocity.x != 0.0f) splat_array(c, c->u, 1, s->velocity.x, cx + 0.5f, cy, cz, s->radius, 1, nx + 1, 1, ny, 1, nz);
    if (s->velocity.y != 0.0f) splat_array(c, c->v, 1, s->velocity.y, cx, cy + 0.5f, cz, s->radius, 1, nx, 1, ny + 1, 1, nz);
    if (s->velocity.z != 0.0f) splat_array(c, c->w, 1, s->velocity.z, cx, cy, cz + 0.5f, s->radius, 1, nx, 1, ny, 1, nz + 1);
    return DG_OK;
}

/* Where a one-float field lives: base pointer and floats per cell. */
static float *scalar_array(f3_cpu *c, dg_fluid3d_field field, int *stride) {
    *stride = 4;
    switch (field) {
    case DG_FLUID3D_DENSITY: return c->s;
    case DG_FLUID3D_TEMPERATURE: return c->s + 1;
    case DG_FLUID3D_FUEL: return c->s + 2;
    case DG_FLUID3D_PRESSURE: *stride = 1; return c->p;
    default: *stride = 1; return NULL;
    }
}

static dg_result cpu_read(dg_fluid3d *f, dg_fluid3d_field field, float *out) {
    f3_cpu *c = F3(f);
    if (!c->obstacles_built) build_obstacles(f, NULL, NULL);
    f3_pass ps = {0};
    ps.c = c;
    int stride;
    const float *a = scalar_array(c, field, &stride);
    if (field == DG_FLUID3D_DIVERGENCE) {
        ps.dst = c->p2;
        run(c, task_divergence, &ps, 1, c->nz + 1);
        a = ps.dst;
    } else if (field == DG_FLUID3D_OBSTACLE) {
        a = c->fl;
    } else if (field == DG_FLUID3D_VORTICITY) {
        compute_vorticity(c, &ps);
    }
    size_t e = 0;
    for (int k = 1; k <= c->nz; k++)
        for (int j = 1; j <= c->ny; j++)
            for (int i = 1; i <= c->nx; i++, e++) {
                long q = i + (long)j * c->sx + (long)k * c->sxy;
                switch (field) {
                case DG_FLUID3D_VELOCITY: vel_at_center(c, q, &out[3 * e], &out[3 * e + 1], &out[3 * e + 2]); break;
                case DG_FLUID3D_VELOCITY_FACES:
                    out[3 * e] = c->u[q + 1];
                    out[3 * e + 1] = c->v[q + c->sx];
                    out[3 * e + 2] = c->w[q + c->sxy];
                    break;
                case DG_FLUID3D_VORTICITY:
                    for (int m = 0; m < 3; m++) out[3 * e + m] = c->s1[4 * q + m];
                    break;
                case DG_FLUID3D_OBSTACLE: out[e] = 1.0f - a[q]; break;
                default: out[e] = a[stride * q]; break;
                }
            }
    return DG_OK;
}

static dg_result cpu_write(dg_fluid3d *f, dg_fluid3d_field field, const float *data) {
    f3_cpu *c = F3(f);
    if (field == DG_FLUID3D_VELOCITY_FACES) {
        size_t e = 0;
        for (int k = 1; k <= c->nz; k++)
            for (int j = 1; j <= c->ny; j++)
                for (int i = 1; i <= c->nx; i++, e++) {
                    long q = i + (long)j * c->sx + (long)k * c->sxy;
                    c->u[q + 1] = data[3 * e];
                    c->v[q + c->sx] = data[3 * e + 1];
                    c->w[q + c->sxy] = data[3 * e + 2];
                }
        return DG_OK;
    }
    if (field == DG_FLUID3D_VELOCITY) {
        /* Each face gets the mean of the centre values on both sides (the
         * single side at the walls). */
        int nx = c->nx, ny = c->ny, nz = c->nz;
#define CEL(i, j, k, m) data[3 * ((size_t)((i) - 1) + (size_t)nx * ((size_t)((j) - 1) + (size_t)ny * (size_t)((k) - 1))) + (m)]
        for (int k = 1; k <= nz + 1; k++)
            for (int j = 1; j <= ny + 1; j++)
                for (int i = 1; i <= nx + 1; i++) {
                    long q = i + (long)j * c->sx + (long)k * c->sxy;
                    int ic = i > nx ? nx : i, jc = j > ny ? ny : j, kc = k > nz ? nz : k;
                    if (j <= ny && k <= nz) c->u[q] = 0.5f * (CEL(i > 1 ? i - 1 : 1, j, k, 0) + CEL(ic, j, k, 0));
                    if (i <= nx && k <= nz) c->v[q] = 0.5f * (CEL(i, j > 1 ? j - 1 : 1, k, 1) + CEL(i, jc, k, 1));
                    if (i <= nx && j <= ny) c->w[q] = 0.5f * (CEL(i, j, k > 1 ? k - 1 : 1, 2) + CEL(i, j, kc, 2));
                }
#undef CEL
        return DG_OK;
    }
    int stride;
    float *a = scalar_array(c, field, &stride);
    size_t e = 0;
    for (int k = 1; k <= c->nz; k++)
        for (int j = 1; j <= c->ny; j++)
            for (int i = 1; i <= c->nx; i++, e++) a[stride * (i + (long)j * c->sx + (long)k * c->sxy)] = data[e];
    return DG_OK;
}

static dg_result cpu_clear(dg_fluid3d *f) {
    f3_cpu *c = F3(f);
    float *arrays[] = {c->u, c->v, c->w, c->p, c->p2, c->div};
    for (size_t a = 0; a < sizeof arrays / sizeof arrays[0]; a++) memset(arrays[a], 0, sizeof(float) * c->size);
    memset(c->s, 0, 4 * sizeof(float) * c->size);
    return DG_OK;
}

static dg_result cpu_divergence(dg_fluid3d *f, dg_fluid3d_divergence *out) {
    f3_cpu *c = F3(f);
    if (!c->obstacles_built) build_obstacles(f, NULL, NULL);
    f3_pass ps = {0};
    ps.c = c;
    ps.dst = c->p2;
    run(c, task_divergence, &ps, 1, c->nz + 1);
    double s2 = 0.0, mx = 0.0;
    long fluid = 0;
    for (int k = 1; k <= c->nz; k++)
        for (int j = 1; j <= c->ny; j++)
            for (int i = 1; i <= c->nx; i++) {
                long q = i + (long)j * c->sx + (long)k * c->sxy;
                if (c->fl[q] == 0.0f) continue;
                double dv = c->p2[q];
                s2 += dv * dv;
                if (fabs(dv) > mx || dv != dv) mx = dv != dv ? (double)NAN : fabs(dv);
                fluid++;
            }
    out->rms = fluid ? (float)sqrt(s2 / (double)fluid) : 0.0f;
    out->max_abs = (float)mx;
    return DG_OK;
}

static void cpu_destroy(dg_fluid3d *f) {
    f3_cpu *c = F3(f);
    if (!c) return;
    float *arrays[] = {c->u, c->v, c->w, c->s, c->u1, c->v1, c->w1, c->s1, c->u2, c->v2, c->w2, c->s2,
                       c->p, c->p2, c->div, c->fl, c->nn, c->inv_n, c->su, c->sv, c->sw};
    for (size_t a = 0; a < sizeof arrays / sizeof arrays[0]; a++) free(arrays[a]);
    for (int l = 1; l < c->levels; l++) {
        f3_level *L = &c->lv[l];
        free(L->x);
        free(L->b);
        free(L->r);
        free(L->fl);
        free(L->nn);
        free(L->inv_n);
    }
    dgi_f3_pool_destroy(c->pool);
    free(c);
    f->impl = NULL;
}

static dg_result cpu_texture_info(const dg_fluid3d *f, dg_fluid3d_field field, dg_fluid3d_texture_info *out) {
    (void)f;
    (void)field;
    (void)out;
    return dgi_fail(DG_ERR_STATE, "dg_fluid3d_texture_info: the CPU engine keeps its fields in host memory (use dg_fluid3d_read)");
}

static void cpu_info(const dg_fluid3d *f, dg_fluid3d_info *out) {
    const f3_cpu *c = F3(f);
    size_t bytes = (21 + 3 * 3) * c->size * sizeof(float);
    for (int l = 1; l < c->levels; l++) bytes += 6 * c->lv[l].size * sizeof(float);
    out->threads = dgi_f3_pool_threads(c->pool);
    out->host_bytes = bytes;
    /* velocity (3), density, temperature, fuel, pressure */
    out->minimal_bytes = f->cells * 7 * sizeof(float);
    snprintf(out->path, sizeof out->path, "cpu %d thread%s", out->threads, out->threads == 1 ? "" : "s");
}

static const dgi_fluid3d_ops cpu_ops = {
    cpu_destroy, cpu_set_obstacles, cpu_step, cpu_splat, cpu_read, cpu_write, cpu_clear, cpu_divergence, cpu_texture_info,
    cpu_info,
};

static float *alloc_field(size_t n) { return (float *)dgi_calloc(n, sizeof(float)); }

static bool level_alloc(f3_level *L, int nx, int ny, int nz, bool own) {
    L->nx = nx;
    L->ny = ny;
    L->nz = nz;
    L->sx = nx + 2;
    L->sy = ny + 2;
    L->sz = nz + 2;
    L->sxy = (long)L->sx * L->sy;
    L->size = (size_t)L->sxy * (size_t)L->sz;
    L->owns = own;
    if (!own) return true;
    L->x = alloc_field(L->size);
    L->b = alloc_field(L->size);
    L->r = alloc_field(L->size);
    L->fl = alloc_field(L->size);
    L->nn = alloc_field(L->size);
    L->inv_n = alloc_field(L->size);
    return L->x && L->b && L->r && L->fl && L->nn && L->inv_n;
}

dg_result dgi_fluid3d_cpu_create(dg_fluid3d *f) {
    f3_cpu *c = (f3_cpu *)calloc(1, sizeof *c);
    if (!c) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid3d_create: out of memory");
    f->impl = c;
    f->ops = &cpu_ops;
    c->nx = f->nx;
    c->ny = f->ny;
    c->nz = f->nz;
    c->sx = c->nx + 2;
    c->sy = c->ny + 2;
    c->sz = c->nz + 2;
    c->sxy = (long)c->sx * c->sy;
    c->size = (size_t)c->sxy * (size_t)c->sz;
    float **arrays[] = {&c->u, &c->v, &c->w, &c->u1, &c->v1, &c->w1, &c->u2, &c->v2, &c->w2, &c->p, &c->p2, &c->div,
                        &c->fl, &c->nn, &c->inv_n, &c->su, &c->sv, &c->sw};
    bool ok = true;
    for (size_t a = 0; a < sizeof arrays / sizeof arrays[0]; a++) {
        *arrays[a] = alloc_field(c->size);
        ok = ok && *arrays[a];
    }
    c->s = alloc_field(4 * c->size);
    c->s1 = alloc_field(4 * c->size);
    c->s2 = alloc_field(4 * c->size);
    ok = ok && c->s && c->s1 && c->s2;
    /* Multigrid hierarchy: halve (rounding up) while every axis has 8 cells or more. */
    ok = ok && level_alloc(&c->lv[0], c->nx, c->ny, c->nz, false);
    c->levels = 1;
    if (ok) {
        f3_level *L0 = &c->lv[0];
        L0->x = c->p;
        L0->b = c->div;
        L0->r = c->p2;
        L0->fl = c->fl;
        L0->nn = c->nn;
        L0->inv_n = c->inv_n;
        while (ok && c->levels < F3_MAX_LEVELS) {
            f3_level *F = &c->lv[c->levels - 1];
            if (F->nx < 8 || F->ny < 8 || F->nz < 8) break;
            ok = level_alloc(&c->lv[c->levels], (F->nx + 1) / 2, (F->ny + 1) / 2, (F->nz + 1) / 2, true);
            c->levels++;
        }
    }
    if (!ok) {
        cpu_destroy(f);
        return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid3d_create: out of memory for a %dx%dx%d grid", f->nx, f->ny, f->nz);
    }
    if (f->threads > 1) {
        c->pool = dgi_f3_pool_create(f->threads);
        if (!c->pool) dgi_log(DG_LOG_WARN, "dg_fluid3d_create: could not start %d threads, running on one", f->threads);
    }
    return DG_OK;
}
