/* fluid3d CPU engine: advection of the face velocities and the interleaved
 * scalars, semi-Lagrangian or MacCormack (see fluid3d_cpu.c for the storage). */
#if defined(__GNUC__) && !defined(__clang__)
/* -O2 on GCC 12 only vectorises loops whose trip count is a known multiple
 * of the vector width; the stencil rows here are not. */
#pragma GCC optimize("O3")
#endif

#include "fluid/fluid3d_cpu_internal.h"

#include <math.h>
#include <string.h>

/* min/max as compares (fminf/fmaxf are library calls on x86 because of
 * their NaN rules); dgi_clampf (core/util.h) sends NaN to lo, so a bad
 * value can never index outside the grid. */
static inline float minf(float a, float b) { return a < b ? a : b; }
static inline float maxf(float a, float b) { return a > b ? a : b; }

static inline float lerpf(float a, float b, float t) { return a + t * (b - a); }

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
 * fraction towards the upper corner (F3_CHUNK positions at a time). */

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
        float x = dgi_clampf(i0 + (float)q - s * uu[q], 1.0f, hx);
        float y = dgi_clampf(j - s * vv[q], 1.0f, hy);
        float z = dgi_clampf(k - s * ww[q], 1.0f, hz);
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
                        out[q] = dgi_clampf(b[q0 + q] + 0.5f * (a[q0 + q] - back), lo, hi);
                    }
                }
            }
        }
}

void dgi_f3_cpu_advect_velocity(void *arg, int kb, int ke) {
    f3_pass *ps = (f3_pass *)arg;
    f3_cpu *c = ps->c;
    /* u and v faces span z cells 1..nz, w faces 1..nz+1: the last slice of
     * the range also takes the top w wall. */
    int kw = ke + (ke == c->nz + 1);
    advect_fields(ps, F3_U, 1, (const float *const[]){c->u}, NULL, (float *const[]){c->u1}, kb, ke);
    advect_fields(ps, F3_V, 1, (const float *const[]){c->v}, NULL, (float *const[]){c->v1}, kb, ke);
    advect_fields(ps, F3_W, 1, (const float *const[]){c->w}, NULL, (float *const[]){c->w1}, kb, kw);
}

void dgi_f3_cpu_maccormack_velocity(void *arg, int kb, int ke) {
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

/* The fourth channel keeps the fuel burned in the cell this step (read by
 * the mass-conserving correction). */
static inline void react(const f3_react *r, const float *in, float fl, float *out) {
    float T = in[1], F = in[2];
    float burned = T > r->ign ? (F < r->burn_max ? F : r->burn_max) : 0.0f;
    out[0] = (in[0] + r->smoke * burned) * r->kd * fl;
    out[1] = (T + r->heat * burned) * r->kt * fl;
    out[2] = (F - burned) * r->kf * fl;
    out[3] = burned;
}

/* A back-trace that ends beyond an open or inflow face reads that face's
 * ghost value (ambient air, or the inflow's smoke and heat) one cell
 * outside, linearly: (x, y, z) is the unclamped position in padded index
 * coordinates (interior centres 1..n, ghosts at 0 and n + 1). Faces in
 * order -x, +x, -y, +y, -z, +z, as the GPU engine's inflow_mix. */
static inline void inflow_mix(const f3_pass *ps, float x, float y, float z, float *v) {
    const float p[3] = {x, y, z}, n1[3] = {(float)ps->c->nx + 1.0f, (float)ps->c->ny + 1.0f, (float)ps->c->nz + 1.0f};
    for (int face = 0; face < DG_FLUID3D_FACE_COUNT; face++) {
        if (!(ps->ghosts & (1u << face))) continue;
        int a = face / 2;
        float w = dgi_clampf((face & 1) ? n1[a] - p[a] : p[a], 0.0f, 1.0f);
        const float *g = ps->ghost[face];
        for (int ch = 0; ch < 4; ch++) v[ch] = g[ch] + w * (v[ch] - g[ch]);
    }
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
                        if (maccormack) {
                            memcpy(out + 4 * q, v, sizeof v);
                        } else {
                            if (ps->ghosts)
                                inflow_mix(ps, (float)(i0 + q) - dt * uu[q], (float)j - dt * vv[q], (float)k - dt * ww[q], v);
                            react(&rc, v, fl[q], out + 4 * q);
                        }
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
                        v[ch] = dgi_clampf(fwd[4 * q + ch] + 0.5f * (src[4 * q + ch] - back[ch]), lo[ch], hi[ch]);
                    if (ps->ghosts)
                        inflow_mix(ps, (float)(i0 + q) - dt * uu[q], (float)j - dt * vv[q], (float)k - dt * ww[q], v);
                    react(&rc, v, fl[q], out + 4 * q);
                }
            }
        }
}

void dgi_f3_cpu_advect_scalars(void *arg, int kb, int ke) {
    f3_pass *ps = (f3_pass *)arg;
    advect_scalars(ps, ps->prm->advection == DG_FLUID3D_ADVECT_MACCORMACK, kb, ke);
}

void dgi_f3_cpu_maccormack_scalars(void *arg, int kb, int ke) {
    f3_pass ps = *(f3_pass *)arg;
    ps.correct = true;
    advect_scalars(&ps, true, kb, ke);
}
