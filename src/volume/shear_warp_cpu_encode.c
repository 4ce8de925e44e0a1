/* CPU shear-warp, step 1 and the tables (see shear_warp_cpu.c): the fields
 * copied into slice order as table positions with each scanline's
 * non-empty range, the shade of gradient lighting, and the classification
 * table of one sample spacing. */
#include "volume/volume_internal.h"

#include <math.h>
#include <string.h>

#if defined(__SSE__) || defined(_M_X64)
#include <xmmintrin.h>
#define DGI_SSE 1
#endif

/* ------------------------------------------------------------------------ */
/* 1. Encode                                                                  */

/* One contiguous scanline: out = clamp((in - offset) * scale, 0, top);
 * returns false on NaN/Inf; *first / *last get the first and last entry
 * above thr (untouched when none). */
static bool encode_row(const float *in, float *out, int n, float offset, float scale, float top, float thr,
                       int *first, int *last) {
    int i = 0, lo = -1, hi = -1;
    bool finite = true;
#ifdef DGI_SSE
    const __m128 off4 = _mm_set1_ps(offset), sc4 = _mm_set1_ps(scale), top4 = _mm_set1_ps(top);
    const __m128 zero = _mm_setzero_ps(), thr4 = _mm_set1_ps(thr);
    __m128 ord = _mm_cmpeq_ps(zero, zero); /* all ones */
    for (; i + 4 <= n; i += 4) {
        __m128 v = _mm_loadu_ps(in + i);
        __m128 z = _mm_sub_ps(v, v); /* 0, or NaN for NaN and Inf */
        ord = _mm_and_ps(ord, _mm_cmpord_ps(z, z));
        __m128 x = _mm_min_ps(_mm_max_ps(_mm_mul_ps(_mm_sub_ps(v, off4), sc4), zero), top4);
        _mm_storeu_ps(out + i, x);
        int m = _mm_movemask_ps(_mm_cmpgt_ps(x, thr4));
        if (m) {
            int b0 = (m & 1) ? 0 : (m & 2) ? 1 : (m & 4) ? 2 : 3;
            int b1 = (m & 8) ? 3 : (m & 4) ? 2 : (m & 2) ? 1 : 0;
            if (lo < 0) lo = i + b0;
            hi = i + b1;
        }
    }
    finite = _mm_movemask_ps(ord) == 0xf;
#endif
    int bad = 0;
    for (; i < n; ++i) {
        float v = in[i];
        bad |= !(v - v == 0.0f);
        float x = (v - offset) * scale;
        x = x > 0.0f ? x : 0.0f;
        x = x < top ? x : top;
        out[i] = x;
        if (x > thr) {
            if (lo < 0) lo = i;
            hi = i;
        }
    }
    if (lo >= 0) {
        if (lo < *first) *first = lo;
        if (hi > *last) *last = hi;
    }
    return finite && !bad;
}

/* Copy one field into slice order, pre-scaled to table positions, and merge
 * the range of entries above thr of each scanline into lo/hi (which the
 * caller initialises to empty). False when the field holds NaN/Inf. */
bool dgi_sw_encode_field(const dg_volume *vol, const dgi_shear_factor *f, const float *src, float *dst, float offset,
                         float scale, float thr, int32_t *row_lo, int32_t *row_hi) {
    const int n_i = f->n_i, n_j = f->n_j, n_k = f->n_k;
    const size_t rw = (size_t)n_i + 1, ss = rw * ((size_t)n_j + 1);
    const size_t st[3] = {1, (size_t)vol->n[0], (size_t)vol->n[0] * (size_t)vol->n[1]};
    const size_t si = st[f->i], sj = st[f->j], sk = st[f->k];
    const float top = (float)(DGI_TF_N - 1);
    bool finite = true;
    if (si == 1) {
        /* Principal axis y or z: source scanlines are contiguous. */
        for (int s = 0; s < n_k; ++s)
            for (int j = 0; j < n_j; ++j) {
                size_t r = (size_t)s * (size_t)n_j + (size_t)j;
                int lo = row_lo[r], hi = row_hi[r];
                finite &= encode_row(src + (size_t)s * sk + (size_t)j * sj, dst + (size_t)s * ss + (size_t)j * rw,
                                     n_i, offset, scale, top, thr, &lo, &hi);
                row_lo[r] = lo;
                row_hi[r] = hi;
            }
    } else {
        /* Principal axis x: read source rows along x, scatter into slices
         * (the writes of one row hit n_k slices; consecutive rows fill the
         * neighbouring entries of the same cache lines). i rises, so the
         * last entry above thr is the current one. */
        int bad = 0;
        for (int j = 0; j < n_j; ++j)
            for (int i = 0; i < n_i; ++i) {
                const float *in = src + (size_t)j * sj + (size_t)i * si;
                float *o = dst + (size_t)j * rw + (size_t)i;
                for (int s = 0; s < n_k; ++s) {
                    float v = in[(size_t)s * sk];
                    bad |= !(v - v == 0.0f);
                    float x = (v - offset) * scale;
                    x = x > 0.0f ? x : 0.0f;
                    x = x < top ? x : top;
                    o[(size_t)s * ss] = x;
                    if (x > thr) {
                        size_t r = (size_t)s * (size_t)n_j + (size_t)j;
                        if (i < row_lo[r]) row_lo[r] = i;
                        if (i > row_hi[r]) row_hi[r] = i;
                    }
                }
            }
        finite = !bad;
    }
    /* Padding: the extra column and row repeat the last ones, so bilinear
     * reads of index + 1 stay inside and clamp to the edge. */
    for (int s = 0; s < n_k; ++s) {
        float *sl = dst + (size_t)s * ss;
        for (int j = 0; j < n_j; ++j) sl[(size_t)j * rw + (size_t)n_i] = sl[(size_t)j * rw + (size_t)n_i - 1];
        memcpy(sl + (size_t)n_j * rw, sl + (size_t)(n_j - 1) * rw, rw * sizeof(float));
    }
    return finite;
}

/* The voxels' gradient-light shade in slice order (same padded layout). */
void dgi_sw_encode_shade(const dg_volume *vol, const dgi_shear_factor *f, const dgi_grad_light *g, float *dst) {
    const int n_i = f->n_i, n_j = f->n_j, n_k = f->n_k;
    const size_t rw = (size_t)n_i + 1, ss = rw * ((size_t)n_j + 1);
    int pos[3];
    for (int s = 0; s < n_k; ++s) {
        float *sl = dst + (size_t)s * ss;
        pos[f->k] = s;
        for (int j = 0; j < n_j; ++j) {
            pos[f->j] = j;
            for (int i = 0; i < n_i; ++i) {
                pos[f->i] = i;
                sl[(size_t)j * rw + (size_t)i] = dgi_voxel_shade(vol, g, pos[0], pos[1], pos[2]);
            }
            sl[(size_t)j * rw + (size_t)n_i] = sl[(size_t)j * rw + (size_t)n_i - 1];
        }
        memcpy(sl + (size_t)n_j * rw, sl + (size_t)(n_j - 1) * rw, rw * sizeof(float));
    }
}

/* ------------------------------------------------------------------------ */
/* Classification tables                                                      */

void dgi_sw_build_level(const dg_transfer_function *tf, double step, float *tab, float *wtab) {
    for (int e = 0; e <= DGI_TF_N; ++e) {
        double sigma = tf->sigma[e];
        double a = -expm1(-sigma * step);
        tab[e * 4 + 0] = (float)(a * tf->color[e][0]);
        tab[e * 4 + 1] = (float)(a * tf->color[e][1]);
        tab[e * 4 + 2] = (float)(a * tf->color[e][2]);
        tab[e * 4 + 3] = (float)a;
        if (wtab) wtab[e] = (float)(sigma > 0.0 ? a / sigma : step);
    }
}

