/* CPU shear-warp, step 1 and the tables (see shear_warp_cpu.c): the fields
 * copied into slice order as table positions with each scanline's
 * non-empty range, the shade of gradient lighting, whether a kept encoding
 * still serves and its voxel runs, and the classification tables of the
 * view's sample spacings. */
#include "volume/shear_warp_cpu_internal.h"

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

/* ------------------------------------------------------------------------ */
/* The encoding a render keeps, its runs and the tables of its view         */

bool dgi_sw_encoding_current(const dg_shear_warp *sw, const sw_frame *fr) {
    const dgi_grad_light *a = &sw->enc_key.light, *b = &fr->light;
    bool same_light = a->on == b->on && (!b->on || (a->to_light[0] == b->to_light[0] &&
                                                     a->to_light[1] == b->to_light[1] &&
                                                     a->to_light[2] == b->to_light[2] && a->ambient == b->ambient &&
                                                     a->wscale == b->wscale));
    return sw->enc_key.valid && same_light && sw->enc_key.vol == fr->vol && sw->enc_key.vol_version == fr->vol->version &&
           sw->enc_key.tf == fr->tf && sw->enc_key.tf_version == fr->tf->version && sw->enc_key.k == sw->f.k &&
           sw->enc_key.emit == fr->emit && sw->enc_key.thr_d == fr->thr_d && sw->enc_key.thr_t == fr->thr_t;
}

dg_result dgi_sw_encode_volume(dg_shear_warp *sw, const sw_frame *fr) {
    sw->enc_key.valid = false; /* a failed encode leaves nothing to reuse */
    sw->runs_valid = false;
    const dgi_shear_factor *f = &sw->f;
    const dg_volume *vol = fr->vol;
    const char *fn = fr->fn;
    const int n_i = f->n_i, n_j = f->n_j, n_k = f->n_k;
    const size_t rw = (size_t)n_i + 1, ss = rw * ((size_t)n_j + 1);
    const size_t enc_count = ss * (size_t)n_k, rows = (size_t)n_j * (size_t)n_k;
    bool ok = true;
    RESERVE(sw->enc_d, sw->enc_cap, enc_count, ok);
    if (fr->emit) RESERVE(sw->enc_t, sw->enc_t_cap, enc_count, ok);
    if (fr->light.on) RESERVE(sw->enc_s, sw->enc_s_cap, enc_count, ok);
    RESERVE(sw->row_lo, sw->lo_cap, rows, ok);
    RESERVE(sw->row_hi, sw->hi_cap, rows, ok);
    if (!ok)
        return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory", fn);
    const dg_transfer_function_desc *td = &fr->tf->desc;
    const float top = (float)(DGI_TF_N - 1);
    for (size_t q = 0; q < rows; ++q) {
        sw->row_lo[q] = n_i;
        sw->row_hi[q] = -1;
    }
    if (!dgi_sw_encode_field(vol, f, vol->density, sw->enc_d, 0.0f, top / td->density_max, fr->thr_d, sw->row_lo,
                      sw->row_hi))
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: the density field holds NaN or Inf", fn);
    if (fr->emit && !dgi_sw_encode_field(vol, f, vol->temperature, sw->enc_t, td->temperature_min,
                                  top / (td->temperature_max - td->temperature_min), fr->thr_t, sw->row_lo,
                                  sw->row_hi))
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: the temperature field holds NaN or Inf", fn);
    if (fr->light.on) dgi_sw_encode_shade(vol, f, &fr->light, sw->enc_s);
    sw->enc_key.valid = true;
    sw->enc_key.vol = vol;
    sw->enc_key.vol_version = vol->version;
    sw->enc_key.tf = fr->tf;
    sw->enc_key.tf_version = fr->tf->version;
    sw->enc_key.k = f->k;
    sw->enc_key.emit = fr->emit;
    sw->enc_key.thr_d = fr->thr_d;
    sw->enc_key.thr_t = fr->thr_t;
    sw->enc_key.light = fr->light;
    sw->encode_count++;
    return DG_OK;
}

/* Empty gaps shorter than this stay inside a run: a few empty samples cost
 * less than starting a run. */
#define RUN_MERGE_GAP 4

/* Append the run lo..hi as run *count, growing the list (first to one run
 * per scanline pair); false when out of memory. */
static bool push_run(dg_shear_warp *sw, size_t *count, size_t rows, int32_t lo, int32_t hi) {
    if (*count + 1 > sw->runs_cap) {
        size_t cap = sw->runs_cap ? sw->runs_cap * 2 : rows;
        int32_t *p = dgi_realloc(sw->runs, sw->runs_cap * 2 * sizeof(int32_t), dgi_mul_size(cap, 2 * sizeof(int32_t)));
        if (!p) return false;
        sw->runs = p;
        sw->runs_cap = cap;
    }
    sw->runs[2 * *count] = lo;
    sw->runs[2 * *count + 1] = hi;
    ++*count;
    return true;
}

bool dgi_sw_build_runs(dg_shear_warp *sw, const sw_frame *fr) {
    const dgi_shear_factor *f = &sw->f;
    const int n_i = f->n_i, n_j = f->n_j, n_k = f->n_k;
    const size_t rw = (size_t)n_i + 1, ss = rw * ((size_t)n_j + 1), rows = (size_t)n_j * (size_t)n_k;
    bool ok = true;
    RESERVE(sw->run_start, sw->run_start_cap, rows + 1, ok);
    if (!ok) return false;
    size_t count = 0;
    const float thr_d = fr->thr_d, thr_t = fr->thr_t;
    for (int s = 0; s < n_k; ++s)
        for (int j = 0; j < n_j; ++j) {
            const size_t r = (size_t)s * (size_t)n_j + (size_t)j;
            sw->run_start[r] = (int32_t)count;
            const int j1 = j + 1 < n_j ? j + 1 : j;
            const size_t r1 = (size_t)s * (size_t)n_j + (size_t)j1;
            int lo = sw->row_lo[r] < sw->row_lo[r1] ? sw->row_lo[r] : sw->row_lo[r1];
            int hi = sw->row_hi[r] > sw->row_hi[r1] ? sw->row_hi[r] : sw->row_hi[r1];
            const float *d0 = sw->enc_d + (size_t)s * ss + (size_t)j * rw, *d1 = sw->enc_d + (size_t)s * ss + (size_t)j1 * rw;
            const float *t0 = fr->emit ? sw->enc_t + (size_t)s * ss + (size_t)j * rw : NULL;
            const float *t1 = fr->emit ? sw->enc_t + (size_t)s * ss + (size_t)j1 * rw : NULL;
            int run_lo = -1, run_hi = -1;
            for (int x = lo; x <= hi + 1; ++x) {
                bool live = x <= hi && (d0[x] > thr_d || d1[x] > thr_d || (t0 && (t0[x] > thr_t || t1[x] > thr_t)));
                if (live) {
                    if (run_lo < 0) run_lo = x;
                    else if (x - run_hi - 1 >= RUN_MERGE_GAP) {
                        /* close the run before the gap */
                        if (!push_run(sw, &count, rows, run_lo, run_hi)) return false;
                        run_lo = x;
                    }
                    run_hi = x;
                } else if (x > hi && run_lo >= 0) {
                    if (!push_run(sw, &count, rows, run_lo, run_hi)) return false;
                }
            }
        }
    sw->run_start[rows] = (int32_t)count;
    return true;
}

/* Perspective: the step of a ray is the same through every slice; it
 * changes slowly across the image, so a few tables serve all rays. Finds
 * the step range and each pixel's level; returns the level count. */
static int perspective_levels(dg_shear_warp *sw, double *step_lo, double *step_hi) {
    const dgi_shear_factor *f = &sw->f;
    const int W = f->width, H = f->height;
    *step_lo = INFINITY;
    *step_hi = 0.0;
    for (int q = 0; q < H; q += (H > 1 ? H - 1 : 1))
        for (int p = 0; p < W; p += (W > 1 ? W - 1 : 1)) {
            double s = dgi_shear_step(f, p + 0.5, q + 0.5);
            *step_lo = fmin(*step_lo, s);
            *step_hi = fmax(*step_hi, s);
        }
    /* the nearest point of the base plane may lie inside the image */
    double foot[2] = {(f->eye[f->i] - f->u_min) * f->scale, (f->eye[f->j] - f->v_min) * f->scale};
    if (foot[0] >= 0 && foot[0] <= W && foot[1] >= 0 && foot[1] <= H)
        *step_lo = fmin(*step_lo, dgi_shear_step(f, foot[0], foot[1]));
    double ratio = *step_hi / *step_lo;
    int levels = (int)ceil(log(ratio) / log(1.0 + LEVEL_RATIO)) + 1;
    if (levels > DGI_SW_MAX_LEVELS) levels = DGI_SW_MAX_LEVELS;
    if (levels > 1) {
        double lr = log(ratio) / (levels - 1);
        for (int q = 0; q < H; ++q)
            for (int p = 0; p < W; ++p) {
                double s = dgi_shear_step(f, p + 0.5, q + 0.5);
                int l = (int)floor(log(s / *step_lo) / lr + 0.5);
                sw->level[(size_t)q * W + p] = (uint8_t)(l < 0 ? 0 : (l >= levels ? levels - 1 : l));
            }
    }
    return levels;
}

dg_result dgi_sw_build_tables(dg_shear_warp *sw, const sw_frame *fr) {
    const dgi_shear_factor *f = &sw->f;
    double step_lo = f->step_parallel, step_hi = f->step_parallel;
    int levels = f->perspective ? perspective_levels(sw, &step_lo, &step_hi) : 1;
    const size_t lev_entries = (size_t)(DGI_TF_N + 1);
    bool ok = true;
    RESERVE(sw->tab, sw->tab_cap, lev_entries * 4 * (size_t)levels, ok);
    if (fr->emit) RESERVE(sw->wtab, sw->wtab_cap, lev_entries * (size_t)levels, ok);
    if (!ok)
        return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory", fr->fn);
    for (int l = 0; l < levels; ++l) {
        double s = levels > 1 ? step_lo * pow(step_hi / step_lo, (double)l / (levels - 1)) : step_lo;
        if (f->perspective && levels == 1) s = 0.5 * (step_lo + step_hi);
        dgi_sw_build_level(fr->tf, s, sw->tab + (size_t)l * lev_entries * 4, fr->emit ? sw->wtab + (size_t)l * lev_entries : NULL);
    }
    sw->levels = levels;
    if (fr->emit)
        for (int e = 0; e <= DGI_TF_N; ++e) {
            for (int c = 0; c < 3; ++c) sw->etab[e * 4 + c] = fr->tf->emission[e][c];
            sw->etab[e * 4 + 3] = 0.0f;
        }
    return DG_OK;
}
