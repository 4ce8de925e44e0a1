/* CPU shear-warp, step 3 (see shear_warp_cpu.c): the intermediate image
 * warped into the output by the 2D (projective) warp, bilinear. */
#include "volume/shear_warp_cpu_internal.h"

#include <math.h>
#include <string.h>

#if defined(__SSE__) || defined(_M_X64)
#include <xmmintrin.h>
#define DGI_SSE 1
#endif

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

dg_result dgi_sw_warp_to_output(dg_shear_warp *sw, dg_volume_image *out, const char *fn, double g[9]) {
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
