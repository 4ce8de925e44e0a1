/* CPU shear-warp volume rendering (Lacroute & Levoy 1994).
 *
 * Per frame, for a volume that may change every frame:
 *  1. encode: copy the fields into slice order for the principal axis (one
 *     padded 2D grid per slice, densities pre-scaled to table positions) and
 *     record per voxel scanline the range of non-empty voxels (min-max per
 *     scanline, the empty-run skipping of the paper);
 *  2. composite the sheared slices front to back into the intermediate
 *     image: bilinear resampling within the slice, classification through
 *     precomputed tables of opacity and premultiplied colour for the sample
 *     spacing of the view (post-classification, float opacity), early ray
 *     termination through per-scanline skip links over opaque pixels;
 *  3. warp the intermediate image into the output with the 2D (projective)
 *     warp, bilinear.
 */
#include "volume/volume_internal.h"

#include <float.h>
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
/* bilinear of the four RGBA texels p00, p00 + 4, p01, p01 + 4 */
static inline void bilerp4(const float *p00, const float *p01, float fu, float fv, float *out) {
#ifdef DGI_SSE
    __m128 u = _mm_set1_ps(fu);
    __m128 a = _mm_loadu_ps(p00), b = _mm_loadu_ps(p00 + 4), c = _mm_loadu_ps(p01), d = _mm_loadu_ps(p01 + 4);
    __m128 top = _mm_add_ps(a, _mm_mul_ps(u, _mm_sub_ps(b, a)));
    __m128 bot = _mm_add_ps(c, _mm_mul_ps(u, _mm_sub_ps(d, c)));
    _mm_storeu_ps(out, _mm_add_ps(top, _mm_mul_ps(_mm_set1_ps(fv), _mm_sub_ps(bot, top))));
#else
    for (int c = 0; c < 4; ++c) {
        float top = p00[c] + fu * (p00[c + 4] - p00[c]);
        float bot = p01[c] + fu * (p01[c + 4] - p01[c]);
        out[c] = top + fv * (bot - top);
    }
#endif
}

#define MAX_LEVELS 32
#define MAX_INTERMEDIATE 8192
/* Relative spacing between two perspective step levels: a sample's step is
 * off by at most half of this (0.5% of its optical depth). */
#define LEVEL_RATIO 0.01

struct dg_shear_warp {
    dg_shear_warp_desc desc;
    /* Encoded volume (slice order, one padding row and column per slice). */
    float *enc_d, *enc_t, *enc_s; /* density, temperature, shade */
    size_t enc_cap, enc_t_cap, enc_s_cap;
    int32_t *row_lo, *row_hi; /* per (slice, scanline); lo > hi: empty */
    size_t lo_cap, hi_cap;
    /* Intermediate image with a one-pixel zero border; stride width + 2. */
    float *inter;
    size_t inter_cap;
    int32_t *next; /* skip links, (width + 1) per scanline */
    size_t next_cap;
    uint8_t *level;
    size_t level_cap;
    /* Classification tables per step level: (DGI_TF_N + 1) x {a*r, a*g, a*b, a}
     * (premultiplied, in pixel order), the emission weight
     * (1 - exp(-sigma d)) / sigma, and the emission as {r, g, b, 0}. */
    float *tab, *wtab;
    size_t tab_cap, wtab_cap;
    float etab[(DGI_TF_N + 1) * 4];
    int levels;
    bool valid;
    /* What the encoded fields hold: an unchanged volume is not encoded again
     * (versions are unique across objects, so pointer + version names one
     * state of one volume or transfer function). */
    struct {
        bool valid;
        const dg_volume *vol;
        const dg_transfer_function *tf;
        uint64_t vol_version, tf_version;
        int k;
        bool emit;
        float thr_d, thr_t;
        dgi_grad_light light;
    } enc_key;
    uint64_t encode_count;
    /* Runs of non-empty voxels per (slice, scanline pair j, j + 1), start
     * offsets (rows + 1) into L, R pairs: the finer skipping of the paper's
     * run-length encoding, built when an encoding is first reused (a volume
     * changing every frame never pays for it). */
    int32_t *run_start, *runs;
    size_t run_start_cap, runs_cap;
    bool runs_valid;
    dgi_shear_factor f;
    dg_shear_warp_info info;
};

dg_result dg_shear_warp_create(const dg_shear_warp_desc *desc, dg_shear_warp **out) {
    static const char *fn = "dg_shear_warp_create";
    DGI_CHECK_ARG(out != NULL, fn, "out is NULL");
    *out = NULL;
    dg_shear_warp_desc d;
    memset(&d, 0, sizeof d);
    if (desc) d = *desc;
    if (d.termination == 0.0f) d.termination = 0.995f;
    if (d.intermediate_scale == 0.0f) d.intermediate_scale = 1.0f;
    if (!dgi_finite(d.termination) || d.termination <= 0.0f || d.termination > 1.0f)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: termination %g out of range (0,1]", fn, (double)d.termination);
    if (!dgi_finite(d.intermediate_scale) || d.intermediate_scale < 0.25f || d.intermediate_scale > 4.0f)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: intermediate_scale %g out of range [0.25,4]", fn,
                        (double)d.intermediate_scale);
    dg_vec3 ld = d.light.direction;
    if (!dgi_finite(ld.x) || !dgi_finite(ld.y) || !dgi_finite(ld.z) || !dgi_finite(d.light.ambient) ||
        d.light.ambient < 0.0f || d.light.ambient > 1.0f)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: gradient light direction or ambient (0..1) is invalid", fn);
    dg_shear_warp *sw = dgi_calloc(1, sizeof *sw);
    if (!sw) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory", fn);
    sw->desc = d;
    *out = sw;
    return DG_OK;
}

dg_result dg_shear_warp_set_light(dg_shear_warp *sw, const dg_volume_gradient_light *light) {
    static const char *fn = "dg_shear_warp_set_light";
    DGI_CHECK_ARG(sw != NULL, fn, "renderer is NULL");
    dg_volume_gradient_light l;
    memset(&l, 0, sizeof l);
    if (light) l = *light;
    if (!dgi_finite(l.direction.x) || !dgi_finite(l.direction.y) || !dgi_finite(l.direction.z) ||
        !dgi_finite(l.ambient) || l.ambient < 0.0f || l.ambient > 1.0f)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: direction or ambient (0..1) is invalid", fn);
    sw->desc.light = l;
    return DG_OK;
}

void dg_shear_warp_destroy(dg_shear_warp *sw) {
    if (!sw) return;
    dgi_free(sw->enc_d);
    dgi_free(sw->enc_t);
    dgi_free(sw->enc_s);
    dgi_free(sw->row_lo);
    dgi_free(sw->row_hi);
    dgi_free(sw->inter);
    dgi_free(sw->next);
    dgi_free(sw->level);
    dgi_free(sw->tab);
    dgi_free(sw->wtab);
    dgi_free(sw->run_start);
    dgi_free(sw->runs);
    dgi_free(sw);
}

/* A buffer of at least count elements of size bytes (contents not kept);
 * on failure the old buffer stays and *ok turns false. */
static void *reserve(void *buf, size_t *cap, size_t count, size_t size, bool *ok) {
    if (buf && count <= *cap) return buf;
    size_t bytes = dgi_mul_size(count, size);
    void *p = bytes ? dgi_malloc(bytes) : NULL;
    if (!p) {
        *ok = false;
        return buf;
    }
    dgi_free(buf);
    *cap = count;
    return p;
}
#define RESERVE(ptr, cap, count, ok) ((ptr) = reserve((ptr), &(cap), (count), sizeof *(ptr), &(ok)))

/* ------------------------------------------------------------------------ */
/* 2. Composite                                                               */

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

/* ------------------------------------------------------------------------ */

static bool invert3(const double m[9], double inv[9]) {
    /* column-major: m[c*3 + r] */
#define M(r, c) m[(c) * 3 + (r)]
    double c00 = M(1, 1) * M(2, 2) - M(1, 2) * M(2, 1);
    double c01 = M(1, 2) * M(2, 0) - M(1, 0) * M(2, 2);
    double c02 = M(1, 0) * M(2, 1) - M(1, 1) * M(2, 0);
    double det = M(0, 0) * c00 + M(0, 1) * c01 + M(0, 2) * c02;
    if (!(fabs(det) > 1e-300)) return false;
    double id = 1.0 / det;
    double r[3][3];
    r[0][0] = c00 * id;
    r[0][1] = (M(0, 2) * M(2, 1) - M(0, 1) * M(2, 2)) * id;
    r[0][2] = (M(0, 1) * M(1, 2) - M(0, 2) * M(1, 1)) * id;
    r[1][0] = c01 * id;
    r[1][1] = (M(0, 0) * M(2, 2) - M(0, 2) * M(2, 0)) * id;
    r[1][2] = (M(0, 2) * M(1, 0) - M(0, 0) * M(1, 2)) * id;
    r[2][0] = c02 * id;
    r[2][1] = (M(0, 1) * M(2, 0) - M(0, 0) * M(2, 1)) * id;
    r[2][2] = (M(0, 0) * M(1, 1) - M(0, 1) * M(1, 0)) * id;
#undef M
    for (int rr = 0; rr < 3; ++rr)
        for (int cc = 0; cc < 3; ++cc) inv[cc * 3 + rr] = r[rr][cc];
    return true;
}

/* ------------------------------------------------------------------------ */
/* 3. Warp                                                                    */

/* Open interval of x where c0 + c1 x > 0, intersected into (*lo, *hi). */
static void clip_halfline(double c0, double c1, double *lo, double *hi) {
    if (c1 == 0.0) {
        if (!(c0 > 0.0)) *hi = -INFINITY;
        return;
    }
    double r = -c0 / c1;
    if (c1 > 0.0) {
        if (r > *lo) *lo = r;
    } else if (r < *hi) {
        *hi = r;
    }
}

/* out(x, y) = bilinear intermediate at gi * (x + 0.5, y + 0.5, 1). Per
 * output row, the pixels that reach the intermediate image (plus its
 * one-pixel zero border) form one interval, solved from the linear
 * constraints; the rest of the row is cleared. */
static void warp_image(const float *I, int W, int H, const double gi[9], dg_volume_image *out) {
    const int OW = out->width, OH = out->height;
    const size_t istride = (size_t)W + 2;
    const float umax = (float)W - 1e-3f, vmax = (float)H - 1e-3f;
    for (int y = 0; y < OH; ++y) {
        float *o = out->rgba + (size_t)y * (size_t)OW * 4;
        const double yc = y + 0.5;
        const double A0 = gi[3] * yc + gi[6], A1 = gi[0];
        const double B0 = gi[4] * yc + gi[7], B1 = gi[1];
        const double H0 = gi[5] * yc + gi[8], H1 = gi[2];
        /* in x centre coordinates xc: h > 0, -0.5 < a/h < W + 0.5, same for b */
        double lo = -INFINITY, hi = INFINITY;
        clip_halfline(H0, H1, &lo, &hi);
        clip_halfline(A0 + 0.5 * H0, A1 + 0.5 * H1, &lo, &hi);
        clip_halfline((W + 0.5) * H0 - A0, (W + 0.5) * H1 - A1, &lo, &hi);
        clip_halfline(B0 + 0.5 * H0, B1 + 0.5 * H1, &lo, &hi);
        clip_halfline((H + 0.5) * H0 - B0, (H + 0.5) * H1 - B1, &lo, &hi);
        int x0 = 0, x1 = -1;
        if (lo < hi) {
            double a = fmax(lo - 0.5, -1.0), b = fmin(hi - 0.5, (double)OW);
            x0 = (int)ceil(a);
            x1 = (int)floor(b);
            if (x0 < 0) x0 = 0;
            if (x1 > OW - 1) x1 = OW - 1;
        }
        if (x0 > x1) {
            memset(o, 0, (size_t)OW * 4 * sizeof(float));
            continue;
        }
        if (x0 > 0) memset(o, 0, (size_t)x0 * 4 * sizeof(float));
        if (x1 < OW - 1) memset(o + (size_t)(x1 + 1) * 4, 0, (size_t)(OW - 1 - x1) * 4 * sizeof(float));
        const bool affine = H1 == 0.0;
        const double ih = affine ? 1.0 / H0 : 0.0;
        /* affine: u, v linear in x, from the row start in float */
        const double xs = x0 + 0.5;
        const float ua = (float)((A0 + A1 * xs) * ih - 0.5), va = (float)((B0 + B1 * xs) * ih - 0.5);
        const float du = (float)(A1 * ih), dv = (float)(B1 * ih);
        for (int x = x0; x <= x1; ++x) {
            float u, v;
            if (affine) {
                u = ua + (float)(x - x0) * du;
                v = va + (float)(x - x0) * dv;
            } else {
                const double xc = x + 0.5;
                double h = 1.0 / (H0 + H1 * xc);
                u = (float)((A0 + A1 * xc) * h - 0.5);
                v = (float)((B0 + B1 * xc) * h - 0.5);
            }
            /* the interval is exact up to rounding: clamp into the border */
            u = u > -1.0f ? (u < umax ? u : umax) : -1.0f;
            v = v > -1.0f ? (v < vmax ? v : vmax) : -1.0f;
            int ui = (int)(u + 1.0f), vi = (int)(v + 1.0f); /* padded indices, floor */
            float fu = u + 1.0f - (float)ui, fv = v + 1.0f - (float)vi;
            const float *p00 = I + ((size_t)vi * istride + (size_t)ui) * 4;
            bilerp4(p00, p00 + istride * 4, fu, fv, o + (size_t)x * 4);
        }
    }
}

/* What the steps of one render share. */
typedef struct sw_frame {
    const dg_volume *vol;
    const dg_transfer_function *tf;
    const char *fn;
    bool emit;                /* emission from the temperature */
    dgi_grad_light light;
    float thr_d, thr_t;       /* table positions at or below which a sample is empty */
} sw_frame;

/* Whether the encoded fields already hold this volume, transfer function,
 * principal axis and shading. */
static bool encoding_current(const dg_shear_warp *sw, const sw_frame *fr) {
    const dgi_grad_light *a = &sw->enc_key.light, *b = &fr->light;
    bool same_light = a->on == b->on && (!b->on || (a->to_light[0] == b->to_light[0] &&
                                                     a->to_light[1] == b->to_light[1] &&
                                                     a->to_light[2] == b->to_light[2] && a->ambient == b->ambient &&
                                                     a->wscale == b->wscale));
    return sw->enc_key.valid && same_light && sw->enc_key.vol == fr->vol && sw->enc_key.vol_version == fr->vol->version &&
           sw->enc_key.tf == fr->tf && sw->enc_key.tf_version == fr->tf->version && sw->enc_key.k == sw->f.k &&
           sw->enc_key.emit == fr->emit && sw->enc_key.thr_d == fr->thr_d && sw->enc_key.thr_t == fr->thr_t;
}

/* 1. Encode the volume in slice order as table positions, with each
 * scanline's non-empty range. */
static dg_result encode_volume(dg_shear_warp *sw, const sw_frame *fr) {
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

/* The runs of the encoded fields (see runs_valid); false when out of
 * memory (the scanline ranges still serve). */
static bool build_runs(dg_shear_warp *sw, const sw_frame *fr) {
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
                        if (count + 1 > sw->runs_cap) {
                            size_t cap = sw->runs_cap ? sw->runs_cap * 2 : rows;
                            int32_t *p = dgi_realloc(sw->runs, sw->runs_cap * 2 * sizeof(int32_t), dgi_mul_size(cap, 2 * sizeof(int32_t)));
                            if (!p) return false;
                            sw->runs = p;
                            sw->runs_cap = cap;
                        }
                        sw->runs[2 * count] = run_lo;
                        sw->runs[2 * count + 1] = run_hi;
                        ++count;
                        run_lo = x;
                    }
                    run_hi = x;
                } else if (x > hi && run_lo >= 0) {
                    if (count + 1 > sw->runs_cap) {
                        size_t cap = sw->runs_cap ? sw->runs_cap * 2 : rows;
                        int32_t *p = dgi_realloc(sw->runs, sw->runs_cap * 2 * sizeof(int32_t), dgi_mul_size(cap, 2 * sizeof(int32_t)));
                        if (!p) return false;
                        sw->runs = p;
                        sw->runs_cap = cap;
                    }
                    sw->runs[2 * count] = run_lo;
                    sw->runs[2 * count + 1] = run_hi;
                    ++count;
                }
            }
        }
    sw->run_start[rows] = (int32_t)count;
    return true;
}

/* The intermediate image (cleared) and its skip links (all open). */
static dg_result clear_intermediate(dg_shear_warp *sw, const char *fn) {
    const int W = sw->f.width, H = sw->f.height;
    const size_t icount = ((size_t)W + 2) * ((size_t)H + 2) * 4;
    const size_t ncount = ((size_t)W + 1) * (size_t)H;
    bool ok = true;
    RESERVE(sw->inter, sw->inter_cap, icount, ok);
    RESERVE(sw->next, sw->next_cap, ncount, ok);
    RESERVE(sw->level, sw->level_cap, (size_t)W * (size_t)H, ok);
    if (!ok)
        return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory for a %dx%d intermediate image", fn, W, H);
    memset(sw->inter, 0, icount * sizeof(float));
    for (int q = 0; q < H; ++q) {
        int32_t *nx = sw->next + (size_t)q * ((size_t)W + 1);
        for (int p = 0; p <= W; ++p) nx[p] = p;
    }
    memset(sw->level, 0, (size_t)W * (size_t)H);
    return DG_OK;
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
    if (levels > MAX_LEVELS) levels = MAX_LEVELS;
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

/* The classification tables of every step level (and the emission table). */
static dg_result build_tables(dg_shear_warp *sw, const sw_frame *fr) {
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

/* 2. Composite the slices front to back. */
static void composite(dg_shear_warp *sw, const sw_frame *fr, double *samples, double *possible) {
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

/* 3. Warp: output pixel -> intermediate pixel through the inverse of
 * viewport * warp. g receives viewport * warp. */
static dg_result warp_to_output(dg_shear_warp *sw, dg_volume_image *out, const char *fn, double g[9]) {
    const dgi_shear_factor *f = &sw->f;
    const int OW = out->width, OH = out->height;
    double vp[9] = {OW * 0.5, 0, 0, 0, OH * 0.5, 0, OW * 0.5, OH * 0.5, 1}; /* column-major */
    for (int c = 0; c < 3; ++c)
        for (int rr = 0; rr < 3; ++rr) {
            double s = 0.0;
            for (int k = 0; k < 3; ++k) s += vp[k * 3 + rr] * f->warp[c * 3 + k];
            g[c * 3 + rr] = s;
        }
    double gi[9];
    if (!invert3(g, gi)) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: degenerate view (warp is singular)", fn);
    warp_image(sw->inter, f->width, f->height, gi, out);
    return DG_OK;
}

dg_result dg_shear_warp_render_cpu(dg_shear_warp *sw, const dg_volume *vol, const dg_transfer_function *tf,
                                   const dg_volume_view *view, dg_volume_image *out) {
    static const char *fn = "dg_shear_warp_render_cpu";
    DGI_CHECK_ARG(sw != NULL, fn, "renderer is NULL");
    DGI_CHECK_ARG(tf != NULL, fn, "transfer function is NULL");
    DGI_CHECK_ARG(out != NULL && out->rgba != NULL && out->width > 0 && out->height > 0, fn,
                  "output image is NULL or empty");
    dg_result r = dgi_volume_check(vol, fn);
    if (r != DG_OK) return r;
    sw->valid = false;
    dg_mat4 mvp;
    r = dgi_volume_mvp(vol, view, fn, &mvp);
    if (r != DG_OK) return r;
    dgi_shear_factor *f = &sw->f;
    r = dgi_shear_factor_compute(vol, &mvp, sw->desc.intermediate_scale, MAX_INTERMEDIATE, fn, f);
    if (r != DG_OK) return r;
    sw_frame fr;
    memset(&fr, 0, sizeof fr);
    fr.vol = vol;
    fr.tf = tf;
    fr.fn = fn;
    fr.emit = tf->has_emission && vol->temperature != NULL;
    const bool skip = !sw->desc.no_empty_skip;
    r = dgi_grad_light_resolve(&sw->desc.light, &view->model, vol, tf, fn, &fr.light);
    if (r != DG_OK) return r;
    /* A sample is empty when every table entry it interpolates is zero. */
    fr.thr_d = skip ? (float)tf->zero_density_entries - 1.0f : -1.0f;
    fr.thr_t = fr.emit && skip ? (float)tf->zero_emission_entries - 1.0f : -1.0f;
    dg_shear_warp_info *info = &sw->info;
    memset(info, 0, sizeof *info);
    double t_start = dg_time_seconds();
    const bool reencode = !encoding_current(sw, &fr);
    if (reencode) {
        r = encode_volume(sw, &fr);
        if (r != DG_OK) return r;
    } else if (!sw->runs_valid) {
        sw->runs_valid = build_runs(sw, &fr);
    }
    double t_encoded = dg_time_seconds();
    r = clear_intermediate(sw, fn);
    if (r == DG_OK) r = build_tables(sw, &fr);
    if (r != DG_OK) return r;
    double samples, possible;
    composite(sw, &fr, &samples, &possible);
    double t_composited = dg_time_seconds();
    double g[9];
    r = warp_to_output(sw, out, fn, g);
    if (r != DG_OK) return r;
    double t_end = dg_time_seconds();

    info->principal_axis = f->k;
    info->slice_step = f->slice_step;
    info->perspective = f->perspective;
    info->slice_count = f->n_k;
    info->intermediate_width = f->width;
    info->intermediate_height = f->height;
    for (int c = 0; c < 9; ++c) info->warp[c] = (float)g[c];
    info->samples = samples;
    info->samples_possible = possible;
    info->encoded = reencode;
    info->encode_count = sw->encode_count;
    info->encode_ms = (t_encoded - t_start) * 1e3;
    info->composite_ms = (t_composited - t_encoded) * 1e3;
    info->warp_ms = (t_end - t_composited) * 1e3;
    sw->valid = true;
    return DG_OK;
}

dg_result dg_shear_warp_get_info(const dg_shear_warp *sw, dg_shear_warp_info *out) {
    static const char *fn = "dg_shear_warp_get_info";
    DGI_CHECK_ARG(sw != NULL && out != NULL, fn, "renderer or out is NULL");
    if (!sw->valid) return dgi_fail(DG_ERR_STATE, "%s: nothing rendered yet", fn);
    *out = sw->info;
    return DG_OK;
}

dg_result dg_shear_warp_copy_intermediate(const dg_shear_warp *sw, dg_volume_image *out) {
    static const char *fn = "dg_shear_warp_copy_intermediate";
    DGI_CHECK_ARG(sw != NULL && out != NULL, fn, "renderer or out is NULL");
    if (!sw->valid) return dgi_fail(DG_ERR_STATE, "%s: nothing rendered yet", fn);
    const int W = sw->f.width, H = sw->f.height;
    dg_result r = dg_volume_image_alloc(W, H, out);
    if (r != DG_OK) return r;
    const size_t istride = (size_t)W + 2;
    for (int q = 0; q < H; ++q)
        memcpy(out->rgba + (size_t)q * W * 4, sw->inter + (((size_t)q + 1) * istride + 1) * 4,
               (size_t)W * 4 * sizeof(float));
    return DG_OK;
}
