/* Reference CPU ray caster: exact transfer function on the trilinear field,
 * midpoint rule, exact opacity per step. Slow by design; ground truth for
 * the tests and the bench. */
#include "volume/volume_internal.h"

#include <math.h>
#include <string.h>

static float trilinear(const float *f, const int n[3], double x, double y, double z) {
    /* voxel index coordinates (cell centres at integers), clamped to the edge */
    double c[3] = {x, y, z};
    int i0[3], i1[3];
    double w[3];
    for (int a = 0; a < 3; ++a) {
        double v = c[a] < 0.0 ? 0.0 : (c[a] > n[a] - 1 ? n[a] - 1 : c[a]);
        int i = (int)v;
        if (i > n[a] - 1) i = n[a] - 1;
        i0[a] = i;
        i1[a] = i + 1 < n[a] ? i + 1 : i;
        w[a] = v - i;
    }
    const size_t sy = (size_t)n[0], sz = (size_t)n[0] * (size_t)n[1];
#define V(X, Y, Z) (double)f[(size_t)(X) + (size_t)(Y) * sy + (size_t)(Z) * sz]
    double c00 = V(i0[0], i0[1], i0[2]) * (1 - w[0]) + V(i1[0], i0[1], i0[2]) * w[0];
    double c10 = V(i0[0], i1[1], i0[2]) * (1 - w[0]) + V(i1[0], i1[1], i0[2]) * w[0];
    double c01 = V(i0[0], i0[1], i1[2]) * (1 - w[0]) + V(i1[0], i0[1], i1[2]) * w[0];
    double c11 = V(i0[0], i1[1], i1[2]) * (1 - w[0]) + V(i1[0], i1[1], i1[2]) * w[0];
#undef V
    double c0 = c00 * (1 - w[1]) + c10 * w[1], c1 = c01 * (1 - w[1]) + c11 * w[1];
    return (float)(c0 * (1 - w[2]) + c1 * w[2]);
}

/* The ray through pixel centre ndc: near and far points (voxel space) of
 * the clip-space segment; false where the inverse maps it to infinity. */
static bool pixel_ray(const double inv[16], const double ndc[2], double pn[3], double pf[3]) {
    double a[4], b[4];
    for (int rr = 0; rr < 4; ++rr) {
        double base = inv[0 + rr] * ndc[0] + inv[4 + rr] * ndc[1] + inv[12 + rr];
        a[rr] = base - inv[8 + rr];
        b[rr] = base + inv[8 + rr];
    }
    if (a[3] == 0.0 || b[3] == 0.0) return false;
    for (int c = 0; c < 3; ++c) {
        pn[c] = a[c] / a[3];
        pf[c] = b[c] / b[3];
    }
    return true;
}

/* Clip pn + t d, t in [0, 1], to the box [0, n]; false when it misses. */
static bool clip_to_box(const int n[3], const double pn[3], const double d[3], double *t0_out, double *t1_out) {
    double t0 = 0.0, t1 = 1.0;
    for (int a = 0; a < 3 && t0 < t1; ++a) {
        if (fabs(d[a]) < 1e-30) {
            if (pn[a] < 0.0 || pn[a] > n[a]) t1 = -1.0;
            continue;
        }
        double ta = (0.0 - pn[a]) / d[a], tb = (n[a] - pn[a]) / d[a];
        if (ta > tb) {
            double t = ta;
            ta = tb;
            tb = t;
        }
        t0 = fmax(t0, ta);
        t1 = fmin(t1, tb);
    }
    *t0_out = t0;
    *t1_out = t1;
    return t1 > t0;
}

/* Shade of gradient lighting at voxel-index point (x, y, z): the gradient
 * of the trilinear field, central differences of one voxel. */
static float sample_shade(const dg_volume *vol, const dgi_grad_light *gl, const double sp[3], double x, double y,
                          double z) {
    float g[3];
    for (int a = 0; a < 3; ++a) {
        double o[3] = {0, 0, 0};
        o[a] = 1.0;
        float fp = trilinear(vol->density, vol->n, x + o[0], y + o[1], z + o[2]);
        float fm = trilinear(vol->density, vol->n, x - o[0], y - o[1], z - o[2]);
        g[a] = (float)((fmax(fp, 0.0) - fmax(fm, 0.0)) / (2.0 * sp[a]));
    }
    return dgi_grad_shade(gl, g[0], g[1], g[2]);
}

typedef struct ray_params {
    const dg_volume *vol;
    const dg_transfer_function *tf;
    const dgi_grad_light *gl;
    double sp[3], hmin;
    float term;
    bool emit;
} ray_params;

/* March the ray through pixel centre ndc front to back into o (RGBA,
 * premultiplied; zero where it misses the volume). */
static void march_ray(const ray_params *rp, const double inv[16], const double ndc[2], float *o) {
    const dg_volume *vol = rp->vol;
    const int *n = vol->n;
    const double *sp = rp->sp;
    o[0] = o[1] = o[2] = o[3] = 0.0f;
    double pn[3], pf[3], t0, t1;
    if (!pixel_ray(inv, ndc, pn, pf)) return;
    double d[3] = {pf[0] - pn[0], pf[1] - pn[1], pf[2] - pn[2]};
    if (!clip_to_box(n, pn, d, &t0, &t1)) return;
    double len = sqrt(d[0] * sp[0] * d[0] * sp[0] + d[1] * sp[1] * d[1] * sp[1] + d[2] * sp[2] * d[2] * sp[2]) *
                 (t1 - t0);
    int steps = (int)ceil(len / rp->hmin);
    if (steps < 1) steps = 1;
    double h = len / steps, dt = (t1 - t0) / steps;
    double T = 1.0, C[3] = {0, 0, 0};
    for (int s = 0; s < steps; ++s) {
        double t = t0 + (s + 0.5) * dt;
        double x = pn[0] + t * d[0] - 0.5, y = pn[1] + t * d[1] - 0.5, z = pn[2] + t * d[2] - 0.5;
        float dens = trilinear(vol->density, n, x, y, z);
        float temp = rp->emit ? trilinear(vol->temperature, n, x, y, z) : 0.0f;
        dg_tf_sample smp = dg_transfer_function_eval(rp->tf, dens, temp);
        if (rp->gl->on && smp.extinction > 0.0f) {
            float sh = sample_shade(vol, rp->gl, sp, x, y, z);
            smp.r *= sh;
            smp.g *= sh;
            smp.b *= sh;
        }
        double sigma = smp.extinction;
        double a = -expm1(-sigma * h);
        double w = sigma > 0.0 ? a / sigma : h;
        C[0] += T * (a * smp.r + w * smp.er);
        C[1] += T * (a * smp.g + w * smp.eg);
        C[2] += T * (a * smp.b + w * smp.eb);
        T *= 1.0 - a;
        if (1.0 - T >= rp->term) break;
    }
    o[0] = (float)C[0];
    o[1] = (float)C[1];
    o[2] = (float)C[2];
    o[3] = (float)(1.0 - T);
}

dg_result dg_volume_raycast_cpu(const dg_volume *vol, const dg_transfer_function *tf, const dg_volume_view *view,
                                const dg_raycast_desc *desc, dg_volume_image *out) {
    static const char *fn = "dg_volume_raycast_cpu";
    DGI_CHECK_ARG(tf != NULL, fn, "transfer function is NULL");
    DGI_CHECK_ARG(out != NULL && out->rgba != NULL && out->width > 0 && out->height > 0, fn,
                  "output image is NULL or empty");
    dg_result r = dgi_volume_check(vol, fn);
    if (r != DG_OK) return r;
    float step = desc && desc->step != 0.0f ? desc->step : 0.25f;
    float term = desc && desc->termination != 0.0f ? desc->termination : 1.0f;
    if (!dgi_finite(step) || step < 0.001f || step > 16.0f)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: step %g out of range [0.001,16] voxels", fn, (double)step);
    if (!dgi_finite(term) || term <= 0.0f || term > 1.0f)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: termination %g out of range (0,1]", fn, (double)term);
    size_t count = (size_t)vol->n[0] * (size_t)vol->n[1] * (size_t)vol->n[2];
    if (!dgi_field_finite(vol->density, count))
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: the density field holds NaN or Inf", fn);
    const bool emit = tf->has_emission && vol->temperature;
    if (emit && !dgi_field_finite(vol->temperature, count))
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: the temperature field holds NaN or Inf", fn);
    dg_mat4 mvp;
    r = dgi_volume_mvp(vol, view, fn, &mvp);
    if (r != DG_OK) return r;
    dgi_grad_light gl;
    r = dgi_grad_light_resolve(desc ? &desc->light : NULL, &view->model, vol, tf, fn, &gl);
    if (r != DG_OK) return r;
    double m[16], inv[16];
    for (int i = 0; i < 16; ++i) m[i] = mvp.m[i];
    if (!dgi_inverse4d(m, inv))
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: degenerate view (the view matrices are singular)", fn);
    ray_params rp;
    memset(&rp, 0, sizeof rp);
    rp.vol = vol;
    rp.tf = tf;
    rp.gl = &gl;
    for (int c = 0; c < 3; ++c) rp.sp[c] = vol->spacing[c];
    rp.hmin = step * fmin(fmin(rp.sp[0], rp.sp[1]), rp.sp[2]);
    rp.term = term;
    rp.emit = emit;
    const int W = out->width, H = out->height;
    for (int py = 0; py < H; ++py)
        for (int px = 0; px < W; ++px) {
            double ndc[2] = {2.0 * (px + 0.5) / W - 1.0, 2.0 * (py + 0.5) / H - 1.0};
            march_ray(&rp, inv, ndc, out->rgba + ((size_t)py * W + px) * 4);
        }
    return DG_OK;
}
