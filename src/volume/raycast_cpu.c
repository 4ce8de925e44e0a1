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

float dgi_volume_trilinear(const float *f, const int n[3], double x, double y, double z) { return trilinear(f, n, x, y, z); }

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
    float fade;          /* edge fade, fraction of the box               */
    dg_volume_tone tone;
    float exposure;
    bool shadow;         /* single scattering with self-shadowing        */
    double to_light[3];  /* voxel units per object unit, towards the light */
    float light_color[3], ambient[3];
    int light_steps;
} ray_params;

static float fade_at(const ray_params *rp, double x, double y, double z) {
    const int *n = rp->vol->n;
    const double p[3] = {x / n[0], y / n[1], z / n[2]};
    return dgi_edge_fade(rp->fade, p);
}

/* Transmittance from voxel-space point v to where the light enters the box:
 * the ray marcher's light march (steps midpoint samples of the extinction
 * up to the box's face). to_light: voxel units per object unit. */
static double light_march(const dg_volume *vol, const dg_transfer_function *tf, const double l[3], int steps,
                          float fade, const double v[3]) {
    const int *n = vol->n;
    double s_exit = INFINITY; /* object units */
    for (int a = 0; a < 3; ++a) {
        if (fabs(l[a]) < 1e-12) continue;
        double s = ((l[a] > 0.0 ? n[a] : 0.0) - v[a]) / l[a];
        s_exit = fmin(s_exit, s);
    }
    if (!(s_exit > 0.0) || !isfinite(s_exit)) return 1.0;
    double dl = s_exit / steps, tau = 0.0;
    for (int k = 0; k < steps; ++k) {
        double q[3];
        for (int a = 0; a < 3; ++a) q[a] = v[a] + l[a] * (k + 0.5) * dl;
        float dens = trilinear(vol->density, n, q[0] - 0.5, q[1] - 0.5, q[2] - 0.5);
        const double tq[3] = {q[0] / n[0], q[1] / n[1], q[2] / n[2]};
        tau += dg_transfer_function_eval(tf, dens, 0.0f).extinction * dgi_edge_fade(fade, tq);
    }
    return exp(-tau * dl);
}

static double light_transmittance(const ray_params *rp, const double v[3]) {
    return light_march(rp->vol, rp->tf, rp->to_light, rp->light_steps, rp->fade, v);
}

void dgi_light_transmittance_volume(const dg_volume *vol, const dg_transfer_function *tf, const double to_light[3],
                                    int steps, float fade, float *out) {
    const int *n = vol->n;
    size_t i = 0;
    for (int z = 0; z < n[2]; ++z)
        for (int y = 0; y < n[1]; ++y)
            for (int x = 0; x < n[0]; ++x, ++i) {
                /* empty voxels scatter nothing: their transmittance is never read */
                if (!(dg_transfer_function_eval(tf, vol->density[i], 0.0f).extinction > 0.0f)) {
                    out[i] = 1.0f;
                    continue;
                }
                const double v[3] = {x + 0.5, y + 0.5, z + 0.5};
                out[i] = (float)light_march(vol, tf, to_light, steps, fade, v);
            }
}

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
    double T = 1.0, C[3] = {0, 0, 0}, E[3] = {0, 0, 0};
    for (int s = 0; s < steps; ++s) {
        double t = t0 + (s + 0.5) * dt;
        double x = pn[0] + t * d[0] - 0.5, y = pn[1] + t * d[1] - 0.5, z = pn[2] + t * d[2] - 0.5;
        float dens = trilinear(vol->density, n, x, y, z);
        float temp = rp->emit ? trilinear(vol->temperature, n, x, y, z) : 0.0f;
        dg_tf_sample smp = dg_transfer_function_eval(rp->tf, dens, temp);
        if (rp->fade > 0.0f) {
            float w = fade_at(rp, x + 0.5, y + 0.5, z + 0.5);
            smp.extinction *= w;
            smp.er *= w;
            smp.eg *= w;
            smp.eb *= w;
        }
        if (rp->gl->on && smp.extinction > 0.0f) {
            float sh = sample_shade(vol, rp->gl, sp, x, y, z);
            smp.r *= sh;
            smp.g *= sh;
            smp.b *= sh;
        }
        if (rp->shadow && smp.extinction > 0.0f) {
            const double v[3] = {x + 0.5, y + 0.5, z + 0.5};
            double tl = light_transmittance(rp, v);
            smp.r *= (float)(rp->ambient[0] + rp->light_color[0] * tl);
            smp.g *= (float)(rp->ambient[1] + rp->light_color[1] * tl);
            smp.b *= (float)(rp->ambient[2] + rp->light_color[2] * tl);
        }
        double sigma = smp.extinction;
        double a = -expm1(-sigma * h);
        double w = sigma > 0.0 ? a / sigma : h;
        C[0] += T * a * smp.r;
        C[1] += T * a * smp.g;
        C[2] += T * a * smp.b;
        E[0] += T * w * smp.er;
        E[1] += T * w * smp.eg;
        E[2] += T * w * smp.eb;
        T *= 1.0 - a;
        if (1.0 - T >= rp->term) break;
    }
    for (int c = 0; c < 3; ++c) {
        /* the emission's radiance to the display (the ray marcher's DG_TONE) */
        float e = (float)E[c];
        if (rp->tone == DG_VOLUME_TONE_ACES) e = dgi_aces_srgb(rp->exposure * e);
        o[c] = (float)C[c] + e;
    }
    o[3] = (float)(1.0 - T);
}

/* The self-shadowing light and edge fade of the desc, defaults as the
 * ray marcher's draw desc. */
static dg_result resolve_shadow(const dg_volume *vol, const dg_volume_view *view, const dg_raycast_desc *desc,
                                const char *fn, ray_params *rp) {
    dg_raycast_desc d;
    memset(&d, 0, sizeof d);
    if (desc) d = *desc;
    if (!dgi_finite3(d.light_dir) || !dgi_finite3(d.light_color) || !dgi_finite3(d.ambient))
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: light direction or colours are not finite", fn);
    if (d.light_steps == 0) d.light_steps = 8;
    if (d.light_steps < 1 || d.light_steps > 64)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: light_steps %d out of range 1..64", fn, d.light_steps);
    if (!dgi_finite(d.edge_fade) || d.edge_fade < 0.0f || d.edge_fade > 0.5f)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: edge_fade %g out of range [0,0.5]", fn, (double)d.edge_fade);
    rp->fade = d.edge_fade;
    if ((unsigned)d.tone > DG_VOLUME_TONE_ACES)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: unknown tone %d", fn, (int)d.tone);
    if (d.exposure == 0.0f) d.exposure = 1.0f;
    if (!dgi_finite(d.exposure) || d.exposure < 0.0f)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: exposure %g must be finite and > 0", fn, (double)d.exposure);
    rp->tone = d.tone;
    rp->exposure = d.exposure;
    if (!(dg_vec3_length(d.light_dir) > 0.0f)) return DG_OK;
    if (d.light_color.x == 0.0f && d.light_color.y == 0.0f && d.light_color.z == 0.0f) d.light_color = dg_v3(1, 1, 1);
    if (d.ambient.x == 0.0f && d.ambient.y == 0.0f && d.ambient.z == 0.0f) d.ambient = dg_v3(0.25f, 0.25f, 0.25f);
    dg_mat4 model = dgi_mat4_is_zero(&view->model) ? dg_mat4_identity() : view->model;
    dgi_light_to_voxel(vol, &model, d.light_dir, rp->to_light);
    const float lc[3] = {d.light_color.x, d.light_color.y, d.light_color.z}, am[3] = {d.ambient.x, d.ambient.y, d.ambient.z};
    for (int a = 0; a < 3; ++a) {
        rp->light_color[a] = lc[a];
        rp->ambient[a] = am[a];
    }
    rp->light_steps = d.light_steps;
    rp->shadow = true;
    return DG_OK;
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
    r = resolve_shadow(vol, view, desc, fn, &rp);
    if (r != DG_OK) return r;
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
