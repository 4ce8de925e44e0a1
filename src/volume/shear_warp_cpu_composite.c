/* CPU shear-warp, step 2 (see shear_warp_cpu.c): the sheared slices
 * composited front to back into the intermediate image, scanline by
 * scanline over the voxel runs, with early ray termination through skip
 * links over opaque pixels. */
#include "volume/shear_warp_cpu_internal.h"

#include <math.h>
#include <string.h>

#if defined(__SSE__) || defined(_M_X64)
#include <xmmintrin.h>
#define DGI_SSE 1
#endif

/* Four-channel helpers (RGBA in one SSE register where there is SSE). */
/* out = a + t (b - a) */
static inline void lerp4(const float *a, const float *b, float t, float *out) {
#ifdef DGI_SSE
    __m128 va = _mm_loadu_ps(a), vb = _mm_loadu_ps(b);
    _mm_storeu_ps(out, _mm_add_ps(va, _mm_mul_ps(_mm_set1_ps(t), _mm_sub_ps(vb, va))));
#else
    for (int c = 0; c < 4; ++c) out[c] = a[c] + t * (b[c] - a[c]);
#endif
}
/* px += (1 - px.a) v, the front-to-back "under" operator */
static inline float under4(float *px, const float *v) {
#ifdef DGI_SSE
    __m128 p = _mm_loadu_ps(px);
    __m128 t = _mm_set1_ps(1.0f - px[3]);
    p = _mm_add_ps(p, _mm_mul_ps(t, _mm_loadu_ps(v)));
    _mm_storeu_ps(px, p);
    return px[3];
#else
    float t = 1.0f - px[3];
    for (int c = 0; c < 4; ++c) px[c] += t * v[c];
    return px[3];
#endif
}
static inline int32_t find_open(int32_t *next, int32_t p) {
    int32_t r = p;
    while (next[r] != r) r = next[r];
    while (next[p] != r) { /* path compression */
        int32_t t = next[p];
        next[p] = r;
        p = t;
    }
    return r;
}

typedef struct row_job {
    const float *r0, *r1;     /* density scanlines (table positions)        */
    const float *t0, *t1;     /* temperature scanlines (emission only)      */
    const float *s0, *s1;     /* shade scanlines (gradient light only)      */
    float fy;
    double x0, dx;
    int p_lo, p_hi;
    float xmax;               /* n_i - 1                                    */
    float *pix;               /* intermediate row, pixel 0                  */
    int32_t *next;
    const uint8_t *level;
    const float *tab, *wtab, *etab;
    float thr_d, thr_t, term;
} row_job;

/* Sample position of pixel p along the slice's x, clamped to the voxels:
 * the voxel index (returned) and the fraction towards the next one. */
static inline int sample_x(double x0, float dx, int32_t p, float xmax, float *fx) {
    float x = (float)(x0 + (double)p * dx);
    x = x > 0.0f ? (x < xmax ? x : xmax) : 0.0f;
    int xi = (int)x;
    *fx = x - (float)xi;
    return xi;
}

/* Bilinear sample between scanlines r0 and r1 at (xi + fx, fy). */
static inline float row_sample(const float *r0, const float *r1, int xi, float fx, float fy) {
    float a = r0[xi] + fx * (r0[xi + 1] - r0[xi]);
    float b = r1[xi] + fx * (r1[xi + 1] - r1[xi]);
    return a + fy * (b - a);
}

/* The row loops copy everything into locals: the stores into the image are
 * floats and could otherwise alias the job's fields. */
static long composite_row_absorb(const row_job *J) {
    const float *r0 = J->r0, *r1 = J->r1;
    const float fy = J->fy, xmax = J->xmax, thr = J->thr_d, term = J->term;
    const float dx = (float)J->dx;
    const double x0 = J->x0;
    const int32_t p_hi = J->p_hi;
    int32_t *next = J->next;
    const uint8_t *level = J->level;
    const float *tab = J->tab;
    float *pix = J->pix;
    const size_t lev_stride = (size_t)(DGI_TF_N + 1) * 4;
    long samples = 0;
    for (int32_t p = J->p_lo; p <= p_hi; ++p) {
        if (next[p] != p) {
            p = find_open(next, p);
            if (p > p_hi) break;
        }
        float fx;
        int xi = sample_x(x0, dx, p, xmax, &fx);
        float d = row_sample(r0, r1, xi, fx, fy);
        ++samples;
        if (d <= thr) continue;
        int ti = (int)d;
        float tf = d - (float)ti;
        const float *T = tab + (size_t)level[p] * lev_stride + (size_t)ti * 4;
        float v[4];
        lerp4(T, T + 4, tf, v);
        if (under4(pix + (size_t)p * 4, v) >= term) next[p] = p + 1;
    }
    return samples;
}

/* Emission and/or gradient shading (t0 / s0 NULL when off). */
static long composite_row_general(const row_job *J) {
    const float *r0 = J->r0, *r1 = J->r1, *t0 = J->t0, *t1 = J->t1, *s0 = J->s0, *s1 = J->s1;
    const float fy = J->fy, xmax = J->xmax, term = J->term, thr_d = J->thr_d, thr_t = J->thr_t;
    const float dx = (float)J->dx;
    const double x0 = J->x0;
    const int32_t p_hi = J->p_hi;
    int32_t *next = J->next;
    const uint8_t *level = J->level;
    const float *tab = J->tab, *wtab = J->wtab, *etab = J->etab;
    float *pix = J->pix;
    const size_t lev_stride = (size_t)(DGI_TF_N + 1) * 4, wlev_stride = (size_t)(DGI_TF_N + 1);
    long samples = 0;
    for (int32_t p = J->p_lo; p <= p_hi; ++p) {
        if (next[p] != p) {
            p = find_open(next, p);
            if (p > p_hi) break;
        }
        float fx;
        int xi = sample_x(x0, dx, p, xmax, &fx);
        float d = row_sample(r0, r1, xi, fx, fy);
        float tt = -1.0f;
        if (t0) tt = row_sample(t0, t1, xi, fx, fy);
        ++samples;
        if (d <= thr_d && tt <= thr_t) continue;
        int ti = (int)d;
        float tf = d - (float)ti;
        const float *T = tab + (size_t)level[p] * lev_stride + (size_t)ti * 4;
        float v[4];
        lerp4(T, T + 4, tf, v);
        if (s0) {
            float sh = row_sample(s0, s1, xi, fx, fy);
            for (int k = 0; k < 3; ++k) v[k] *= sh;
        }
        if (t0) {
            const float *Wt = wtab + (size_t)level[p] * wlev_stride + (size_t)ti;
            float w = Wt[0] + tf * (Wt[1] - Wt[0]);
            int ei = (int)tt;
            float ef = tt - (float)ei;
            const float *E = etab + (size_t)ei * 4;
            float em[4];
            lerp4(E, E + 4, ef, em);
            for (int k = 0; k < 3; ++k) v[k] += w * em[k];
        }
        if (under4(pix + (size_t)p * 4, v) >= term) next[p] = p + 1;
    }
    return samples;
}

/* Composite slice s into the intermediate image, scanline by scanline over
 * the rows that hold non-empty voxels; adds to the sample counts. */
static void composite_slice(dg_shear_warp *sw, const sw_frame *fr, row_job *J, int s, double *samples,
                            double *possible) {
    const dgi_shear_factor *f = &sw->f;
    const int n_i = f->n_i, n_j = f->n_j, W = f->width, H = f->height;
    const size_t rw = (size_t)n_i + 1, ss = rw * ((size_t)n_j + 1), istride = (size_t)W + 2;
    double x0, dx, y0, dy;
    dgi_shear_slice(f, s, &x0, &dx, &y0, &dy);
    /* Pixels whose sample lies inside the box: x in [-0.5, n - 0.5]. */
    int p_box_lo = (int)ceil((-0.5 - x0) / dx), p_box_hi = (int)floor((n_i - 0.5 - x0) / dx);
    int q_box_lo = (int)ceil((-0.5 - y0) / dy), q_box_hi = (int)floor((n_j - 0.5 - y0) / dy);
    if (p_box_lo < 0) p_box_lo = 0;
    if (q_box_lo < 0) q_box_lo = 0;
    if (p_box_hi > W - 1) p_box_hi = W - 1;
    if (q_box_hi > H - 1) q_box_hi = H - 1;
    if (p_box_lo > p_box_hi || q_box_lo > q_box_hi) return;
    *possible += (double)(p_box_hi - p_box_lo + 1) * (double)(q_box_hi - q_box_lo + 1);
    const float *slice = sw->enc_d + (size_t)s * ss;
    const float *tslice = fr->emit ? sw->enc_t + (size_t)s * ss : NULL;
    const float *sslice = fr->light.on ? sw->enc_s + (size_t)s * ss : NULL;
    const int32_t *lo = sw->row_lo + (size_t)s * (size_t)n_j, *hi = sw->row_hi + (size_t)s * (size_t)n_j;
    J->x0 = x0;
    J->dx = dx;
    const float ymax = (float)(n_j - 1);
    for (int q = q_box_lo; q <= q_box_hi; ++q) {
        float y = (float)(y0 + (double)q * dy);
        y = y > 0.0f ? (y < ymax ? y : ymax) : 0.0f;
        int yi = (int)y;
        int yi1 = yi + 1 < n_j ? yi + 1 : yi;
        int rlo = lo[yi] < lo[yi1] ? lo[yi] : lo[yi1];
        int rhi = hi[yi] > hi[yi1] ? hi[yi] : hi[yi1];
        if (rlo > rhi) continue;
        J->fy = y - (float)yi;
        J->r0 = slice + (size_t)yi * rw;
        J->r1 = J->r0 + rw;
        if (fr->emit) {
            J->t0 = tslice + (size_t)yi * rw;
            J->t1 = J->t0 + rw;
        }
        if (sslice) {
            J->s0 = sslice + (size_t)yi * rw;
            J->s1 = J->s0 + rw;
        }
        J->pix = sw->inter + (((size_t)q + 1) * istride + 1) * 4;
        J->next = sw->next + (size_t)q * ((size_t)W + 1);
        J->level = sw->level + (size_t)q * (size_t)W;
        /* the voxel runs of this scanline pair, or its one range */
        const int32_t *run, *run_end;
        const int32_t one[2] = {rlo, rhi};
        if (sw->runs_valid) {
            const size_t r = (size_t)s * (size_t)n_j + (size_t)yi;
            run = sw->runs + 2 * (size_t)sw->run_start[r];
            run_end = sw->runs + 2 * (size_t)sw->run_start[r + 1];
        } else {
            run = one;
            run_end = one + 2;
        }
        int p_done = p_box_lo - 1; /* no pixel twice where two runs' pixels meet */
        for (; run < run_end; run += 2) {
            /* x must reach into (L - 1, R + 1) for a non-empty sample. */
            int p_lo = (int)ceil((run[0] - 1 - x0) / dx), p_hi = (int)floor((run[1] + 1 - x0) / dx);
            if (p_lo <= p_done) p_lo = p_done + 1;
            if (p_hi > p_box_hi) p_hi = p_box_hi;
            if (p_lo > p_hi) continue;
            J->p_lo = p_lo;
            J->p_hi = p_hi;
            p_done = p_hi;
            *samples += (double)(fr->emit || sslice ? composite_row_general(J) : composite_row_absorb(J));
        }
    }
}

void dgi_sw_composite(dg_shear_warp *sw, const sw_frame *fr, double *samples, double *possible) {
    const dgi_shear_factor *f = &sw->f;
    row_job J;
    memset(&J, 0, sizeof J);
    J.tab = sw->tab;
    J.wtab = sw->wtab;
    J.etab = sw->etab;
    J.thr_d = fr->thr_d;
    J.thr_t = fr->thr_t;
    J.term = sw->desc.termination;
    J.xmax = (float)(f->n_i - 1);
    *samples = *possible = 0.0;
    for (int c = 0, s = f->first_slice; c < f->n_k; ++c, s += f->slice_step)
        composite_slice(sw, fr, &J, s, samples, possible);
}
