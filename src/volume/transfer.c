/* Transfer functions: density -> extinction and colour, temperature ->
 * emission, as piecewise-linear curves, plus their tables. */
#include "volume/volume_internal.h"

#include "dmgl/fluid2d.h" /* dg_blackbody_rgb, the public colour function the 2D fire uses too */

#include <math.h>
#include <string.h>
#include <stdatomic.h>

static _Atomic uint64_t g_tf_serial;

dg_transfer_function_desc dg_transfer_function_smoke(float extinction) {
    dg_transfer_function_desc d;
    memset(&d, 0, sizeof d);
    d.extinction = extinction;
    d.point_count = 2;
    d.points[0] = (dg_tf_point){0.0f, 0.85f, 0.85f, 0.88f, 0.0f};
    d.points[1] = (dg_tf_point){1.0f, 0.85f, 0.85f, 0.88f, 1.0f};
    return d;
}

/* Black-body-like ramp: dark red, orange, yellow, near white. */
static const dg_tf_emission_point fire_ramp[5] = {
    {0.00f, 0.00f, 0.00f, 0.00f},
    {0.25f, 0.50f, 0.05f, 0.00f},
    {0.50f, 1.00f, 0.30f, 0.02f},
    {0.75f, 1.00f, 0.70f, 0.20f},
    {1.00f, 1.00f, 1.00f, 0.80f},
};

dg_transfer_function_desc dg_transfer_function_fire(float extinction, float emission, float t_min, float t_max) {
    dg_transfer_function_desc d;
    memset(&d, 0, sizeof d);
    d.extinction = extinction;
    d.point_count = 2;
    d.points[0] = (dg_tf_point){0.0f, 0.12f, 0.11f, 0.10f, 0.0f};
    d.points[1] = (dg_tf_point){1.0f, 0.12f, 0.11f, 0.10f, 1.0f};
    d.temperature_min = t_min;
    d.temperature_max = t_max;
    d.emission = emission;
    d.emission_blackbody = true;
    return d;
}

/* The blackbody ramp: DG_TF_MAX_POINTS points x^4 dg_blackbody_rgb(6500 K x)
 * at x = k / (DG_TF_MAX_POINTS - 1) (x = 0: black). x^4: the radiance of a
 * blackbody grows as T^4 (Stefan-Boltzmann), so a flame's cooler edges and
 * the gas above it glow far less than its core. */
static void blackbody_points(dg_transfer_function_desc *d) {
    d->emission_count = DG_TF_MAX_POINTS;
    for (int k = 0; k < DG_TF_MAX_POINTS; ++k) {
        float x = (float)k / (float)(DG_TF_MAX_POINTS - 1), x4 = x * x * x * x;
        dg_vec3 c = dg_blackbody_rgb(6500.0f * x);
        d->emission_points[k] = (dg_tf_emission_point){x, x4 * c.x, x4 * c.y, x4 * c.z};
    }
}

/* Fill defaults and validate; writes the resolved desc to out. */
static dg_result resolve_desc(const dg_transfer_function_desc *in, const char *fn, dg_transfer_function_desc *out) {
    DGI_CHECK_ARG(in != NULL, fn, "desc is NULL");
    dg_transfer_function_desc d = *in;
    if (d.density_max == 0.0f) d.density_max = 1.0f;
    if (d.extinction == 0.0f) d.extinction = 10.0f;
    if (!dgi_finite(d.density_max) || d.density_max <= 0.0f)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: density_max %g must be finite and > 0", fn,
                        (double)d.density_max);
    if (!dgi_finite(d.extinction) || d.extinction < 0.0f || d.extinction > 1e9f)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: extinction %g must be finite and >= 0", fn,
                        (double)d.extinction);
    if (d.point_count < 0 || d.point_count > DG_TF_MAX_POINTS)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: point_count %d out of range (0..%d)", fn, d.point_count,
                        DG_TF_MAX_POINTS);
    if (d.point_count == 0) {
        d.point_count = 2;
        d.points[0] = (dg_tf_point){0.0f, 1.0f, 1.0f, 1.0f, 0.0f};
        d.points[1] = (dg_tf_point){1.0f, 1.0f, 1.0f, 1.0f, 1.0f};
    }
    for (int p = 0; p < d.point_count; ++p) {
        const dg_tf_point *q = &d.points[p];
        float v[5] = {q->density, q->r, q->g, q->b, q->opacity};
        for (int c = 0; c < 5; ++c)
            if (!dgi_finite(v[c]) || v[c] < 0.0f)
                return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: point %d has a negative or non-finite value", fn, p);
        if (q->density > 1.0f || (p > 0 && q->density < d.points[p - 1].density))
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: point densities must rise within [0,1] (point %d)", fn, p);
    }
    if (d.temperature_min == 0.0f && d.temperature_max == 0.0f) d.temperature_max = 1.0f;
    if (!dgi_finite(d.temperature_min) || !dgi_finite(d.temperature_max) || d.temperature_max <= d.temperature_min)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: temperature range [%g, %g] is empty or not finite", fn,
                        (double)d.temperature_min, (double)d.temperature_max);
    if (!dgi_finite(d.emission) || d.emission < 0.0f || d.emission > 1e9f)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: emission %g must be finite and >= 0", fn, (double)d.emission);
    if (d.emission_count < 0 || d.emission_count > DG_TF_MAX_POINTS)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: emission_count %d out of range (0..%d)", fn, d.emission_count,
                        DG_TF_MAX_POINTS);
    if (d.emission_blackbody) blackbody_points(&d);
    if (d.emission > 0.0f && d.emission_count == 0) {
        d.emission_count = 5;
        memcpy(d.emission_points, fire_ramp, sizeof fire_ramp);
    }
    for (int p = 0; p < d.emission_count; ++p) {
        const dg_tf_emission_point *q = &d.emission_points[p];
        float v[4] = {q->temperature, q->r, q->g, q->b};
        for (int c = 0; c < 4; ++c)
            if (!dgi_finite(v[c]) || v[c] < 0.0f)
                return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: emission point %d has a negative or non-finite value",
                                fn, p);
        if (q->temperature > 1.0f || (p > 0 && q->temperature < d.emission_points[p - 1].temperature))
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: emission temperatures must rise within [0,1] (point %d)",
                            fn, p);
    }
    *out = d;
    return DG_OK;
}

/* Piecewise-linear curve through n points (pos, v[0..m-1]), stride in floats. */
static void curve_eval(const float *pts, int n, int stride, int m, float x, float *out) {
    if (x <= pts[0]) {
        for (int c = 0; c < m; ++c) out[c] = pts[1 + c];
        return;
    }
    for (int p = 1; p < n; ++p) {
        const float *a = pts + (p - 1) * stride, *b = pts + p * stride;
        if (x <= b[0]) {
            float span = b[0] - a[0];
            float t = span > 0.0f ? (x - a[0]) / span : 1.0f;
            for (int c = 0; c < m; ++c) out[c] = a[1 + c] + t * (b[1 + c] - a[1 + c]);
            return;
        }
    }
    const float *last = pts + (n - 1) * stride;
    for (int c = 0; c < m; ++c) out[c] = last[1 + c];
}

static float clamp01(float x) { return x > 0.0f ? (x < 1.0f ? x : 1.0f) : 0.0f; }

/* Exact curves at normalised positions. */
static void eval_density(const dg_transfer_function_desc *d, float x, float *sigma, float rgb[3]) {
    float v[4]; /* r g b opacity */
    curve_eval(&d->points[0].density, d->point_count, 5, 4, x, v);
    rgb[0] = v[0];
    rgb[1] = v[1];
    rgb[2] = v[2];
    *sigma = d->extinction * v[3];
}

static void eval_emission(const dg_transfer_function_desc *d, float y, float rgb[3]) {
    if (d->emission <= 0.0f || d->emission_count == 0) {
        rgb[0] = rgb[1] = rgb[2] = 0.0f;
        return;
    }
    curve_eval(&d->emission_points[0].temperature, d->emission_count, 4, 3, y, rgb);
    for (int c = 0; c < 3; ++c) rgb[c] *= d->emission;
}

static void build_tables(dg_transfer_function *tf) {
    const dg_transfer_function_desc *d = &tf->desc;
    for (int i = 0; i < DGI_TF_N; ++i) {
        float x = (float)i / (float)(DGI_TF_N - 1);
        eval_density(d, x, &tf->sigma[i], tf->color[i]);
        eval_emission(d, x, tf->emission[i]);
    }
    tf->sigma[DGI_TF_N] = tf->sigma[DGI_TF_N - 1];
    memcpy(tf->color[DGI_TF_N], tf->color[DGI_TF_N - 1], sizeof tf->color[0]);
    memcpy(tf->emission[DGI_TF_N], tf->emission[DGI_TF_N - 1], sizeof tf->emission[0]);
    int z = 0;
    while (z < DGI_TF_N && tf->sigma[z] == 0.0f) ++z;
    tf->zero_density_entries = z;
    z = 0;
    while (z < DGI_TF_N && tf->emission[z][0] == 0.0f && tf->emission[z][1] == 0.0f && tf->emission[z][2] == 0.0f)
        ++z;
    tf->zero_emission_entries = z;
    tf->has_emission = z < DGI_TF_N;
}

dg_result dg_transfer_function_create(const dg_transfer_function_desc *desc, dg_transfer_function **out) {
    static const char *fn = "dg_transfer_function_create";
    DGI_CHECK_ARG(out != NULL, fn, "out is NULL");
    *out = NULL;
    dg_transfer_function_desc d;
    dg_result r = resolve_desc(desc, fn, &d);
    if (r != DG_OK) return r;
    dg_transfer_function *tf = dgi_calloc(1, sizeof *tf);
    if (!tf) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory", fn);
    tf->desc = d;
    /* unique across transfer functions (renderers cache by pointer and
     * version; a new one may reuse a destroyed one's address) */
    tf->version = (atomic_fetch_add(&g_tf_serial, 1) + 1) << 32;
    build_tables(tf);
    *out = tf;
    return DG_OK;
}

void dg_transfer_function_destroy(dg_transfer_function *tf) { dgi_free(tf); }

dg_result dg_transfer_function_set(dg_transfer_function *tf, const dg_transfer_function_desc *desc) {
    static const char *fn = "dg_transfer_function_set";
    DGI_CHECK_ARG(tf != NULL, fn, "transfer function is NULL");
    dg_transfer_function_desc d;
    dg_result r = resolve_desc(desc, fn, &d);
    if (r != DG_OK) return r;
    tf->desc = d;
    tf->version++;
    build_tables(tf);
    return DG_OK;
}

dg_transfer_function_desc dg_transfer_function_get(const dg_transfer_function *tf) {
    dg_transfer_function_desc d;
    if (tf) return tf->desc;
    memset(&d, 0, sizeof d);
    return d;
}

uint64_t dg_transfer_function_version(const dg_transfer_function *tf) { return tf ? tf->version : 0; }
bool dg_transfer_function_has_emission(const dg_transfer_function *tf) { return tf && tf->has_emission; }

dg_tf_sample dg_transfer_function_eval(const dg_transfer_function *tf, float density, float temperature) {
    dg_tf_sample s;
    memset(&s, 0, sizeof s);
    if (!tf) return s;
    const dg_transfer_function_desc *d = &tf->desc;
    float rgb[3], e[3];
    eval_density(d, clamp01(density / d->density_max), &s.extinction, rgb);
    s.r = rgb[0];
    s.g = rgb[1];
    s.b = rgb[2];
    if (tf->has_emission) {
        eval_emission(d, clamp01((temperature - d->temperature_min) / (d->temperature_max - d->temperature_min)), e);
        s.er = e[0];
        s.eg = e[1];
        s.eb = e[2];
    }
    return s;
}

float dg_transfer_function_alpha(const dg_transfer_function *tf, float density, float step) {
    if (!tf || !(step > 0.0f)) return 0.0f;
    dg_tf_sample s = dg_transfer_function_eval(tf, density, 0.0f);
    return (float)(1.0 - exp(-(double)s.extinction * (double)step));
}

float dg_opacity_correct(float alpha, float ref_step, float step) {
    if (!(ref_step > 0.0f) || !(step >= 0.0f)) return alpha;
    float a = clamp01(alpha);
    if (a >= 1.0f) return 1.0f;
    return (float)(1.0 - pow(1.0 - (double)a, (double)step / (double)ref_step));
}
