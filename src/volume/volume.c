/* Host volumes, float images and the shear-warp factorisation of a view. */
#include "volume/volume_internal.h"

#include <float.h>
#include <math.h>
#include <string.h>
#include <stdatomic.h>

static _Atomic uint64_t g_volume_serial;

/* ------------------------------------------------------------------------ */
/* dg_volume                                                                  */

dg_result dg_volume_create(const dg_volume_desc *desc, dg_volume **out) {
    static const char *fn = "dg_volume_create";
    DGI_CHECK_ARG(out != NULL, fn, "out is NULL");
    *out = NULL;
    DGI_CHECK_ARG(desc != NULL, fn, "desc is NULL");
    int n[3] = {desc->nx, desc->ny, desc->nz};
    for (int a = 0; a < 3; ++a)
        if (n[a] < 1 || n[a] > DG_VOLUME_MAX_DIM)
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: size %dx%dx%d out of range (each 1..%d)", fn,
                            n[0], n[1], n[2], DG_VOLUME_MAX_DIM);
    float sp[3] = {desc->spacing[0], desc->spacing[1], desc->spacing[2]};
    if (sp[0] == 0.0f && sp[1] == 0.0f && sp[2] == 0.0f) {
        int m = n[0] > n[1] ? n[0] : n[1];
        m = m > n[2] ? m : n[2];
        sp[0] = sp[1] = sp[2] = 1.0f / (float)m;
    }
    for (int a = 0; a < 3; ++a)
        if (!dgi_finite(sp[a]) || sp[a] <= 0.0f || sp[a] > 1e6f)
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: spacing %g %g %g must be finite and > 0", fn,
                            (double)sp[0], (double)sp[1], (double)sp[2]);
    size_t count = dgi_mul_size(dgi_mul_size((size_t)n[0], (size_t)n[1]), (size_t)n[2]);
    dg_volume *v = dgi_calloc(1, sizeof *v);
    if (!v) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory", fn);
    v->density = dgi_calloc(count, sizeof(float));
    if (desc->temperature) v->temperature = dgi_calloc(count, sizeof(float));
    if (!v->density || (desc->temperature && !v->temperature)) {
        dg_volume_destroy(v);
        return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory for %dx%dx%d voxels", fn, n[0], n[1], n[2]);
    }
    memcpy(v->n, n, sizeof n);
    memcpy(v->spacing, sp, sizeof sp);
    /* versions unique across volumes: renderers cache uploads by (pointer,
     * version), and a new volume may get a destroyed one's address */
    v->version = (atomic_fetch_add(&g_volume_serial, 1) + 1) << 32;
    *out = v;
    return DG_OK;
}

void dg_volume_destroy(dg_volume *vol) {
    if (!vol) return;
    dgi_free(vol->density);
    dgi_free(vol->temperature);
    dgi_free(vol);
}

static size_t volume_count(const dg_volume *v) { return (size_t)v->n[0] * (size_t)v->n[1] * (size_t)v->n[2]; }

bool dgi_field_finite(const float *f, size_t count) {
    /* x - x is NaN for both NaN and Inf; OR-ing the test keeps the loop
     * branch-free so it vectorises. */
    int bad = 0;
    for (size_t i = 0; i < count; ++i) bad |= !(f[i] - f[i] == 0.0f);
    return !bad;
}

static dg_result set_field(dg_volume *vol, float *dst, const float *src, const char *fn, const char *what) {
    size_t count = volume_count(vol);
    if (!dgi_field_finite(src, count)) {
        for (size_t i = 0; i < count; ++i)
            if (!dgi_finite(src[i]))
                return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: %s at voxel %zu is not finite (%g)", fn, what, i,
                                (double)src[i]);
    }
    memcpy(dst, src, count * sizeof(float));
    vol->version++;
    return DG_OK;
}

dg_result dg_volume_set_density(dg_volume *vol, const float *density) {
    static const char *fn = "dg_volume_set_density";
    DGI_CHECK_ARG(vol != NULL, fn, "volume is NULL");
    DGI_CHECK_ARG(density != NULL, fn, "density is NULL");
    dg_result r = set_field(vol, vol->density, density, fn, "density");
    if (r == DG_OK) vol->density_set = true;
    return r;
}

dg_result dg_volume_set_temperature(dg_volume *vol, const float *temperature) {
    static const char *fn = "dg_volume_set_temperature";
    DGI_CHECK_ARG(vol != NULL, fn, "volume is NULL");
    DGI_CHECK_ARG(temperature != NULL, fn, "temperature is NULL");
    if (!vol->temperature)
        return dgi_fail(DG_ERR_STATE, "%s: the volume was created without a temperature field", fn);
    return set_field(vol, vol->temperature, temperature, fn, "temperature");
}

float *dg_volume_density(dg_volume *vol) { return vol ? vol->density : NULL; }
float *dg_volume_temperature(dg_volume *vol) { return vol ? vol->temperature : NULL; }

dg_result dg_volume_touch(dg_volume *vol) {
    DGI_CHECK_ARG(vol != NULL, "dg_volume_touch", "volume is NULL");
    vol->density_set = true;
    vol->version++;
    return DG_OK;
}

void dg_volume_dims(const dg_volume *vol, int *nx, int *ny, int *nz) {
    if (nx) *nx = vol ? vol->n[0] : 0;
    if (ny) *ny = vol ? vol->n[1] : 0;
    if (nz) *nz = vol ? vol->n[2] : 0;
}

dg_vec3 dg_volume_spacing(const dg_volume *vol) {
    if (!vol) return dg_v3(0, 0, 0);
    return dg_v3(vol->spacing[0], vol->spacing[1], vol->spacing[2]);
}

dg_vec3 dg_volume_extent(const dg_volume *vol) {
    if (!vol) return dg_v3(0, 0, 0);
    return dg_v3(vol->spacing[0] * (float)vol->n[0], vol->spacing[1] * (float)vol->n[1],
                 vol->spacing[2] * (float)vol->n[2]);
}

bool dg_volume_has_temperature(const dg_volume *vol) { return vol && vol->temperature; }
uint64_t dg_volume_version(const dg_volume *vol) { return vol ? vol->version : 0; }

dg_result dgi_volume_check(const dg_volume *vol, const char *fn) {
    DGI_CHECK_ARG(vol != NULL, fn, "volume is NULL");
    if (!vol->density_set)
        return dgi_fail(DG_ERR_STATE, "%s: the volume is empty (no density was set)", fn);
    return DG_OK;
}

/* ------------------------------------------------------------------------ */
/* Gradient lighting                                                          */

dg_result dgi_grad_light_resolve(const dg_volume_gradient_light *l, const dg_mat4 *model, const dg_volume *vol,
                                 const dg_transfer_function *tf, const char *fn, dgi_grad_light *out) {
    memset(out, 0, sizeof *out);
    if (!l) return DG_OK;
    dg_vec3 d = l->direction;
    if (!dgi_finite(d.x) || !dgi_finite(d.y) || !dgi_finite(d.z) || !dgi_finite(l->ambient) || l->ambient < 0.0f ||
        l->ambient > 1.0f)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: gradient light direction or ambient (0..1) is invalid", fn);
    if (dg_vec3_length(d) == 0.0f) return DG_OK;
    dg_mat4 m = model && !dgi_mat4_is_zero(model) ? *model : dg_mat4_identity(), inv;
    if (!dg_mat4_inverse(m, &inv)) inv = dg_mat4_identity();
    dg_vec3 t = dg_vec3_normalize(dg_mat4_transform_dir(inv, dg_vec3_scale(d, -1.0f)));
    out->on = true;
    out->to_light[0] = t.x;
    out->to_light[1] = t.y;
    out->to_light[2] = t.z;
    out->ambient = l->ambient == 0.0f ? 0.3f : l->ambient;
    float h = fminf(fminf(vol->spacing[0], vol->spacing[1]), vol->spacing[2]);
    out->wscale = h / (0.02f * tf->desc.density_max);
    return DG_OK;
}

float dgi_voxel_shade(const dg_volume *vol, const dgi_grad_light *g, int x, int y, int z) {
    const int *n = vol->n;
    const size_t sy = (size_t)n[0], sz = (size_t)n[0] * (size_t)n[1];
    const int p[3] = {x, y, z};
    float gr[3];
    for (int a = 0; a < 3; ++a) {
        int lo = p[a] > 0 ? p[a] - 1 : 0, hi = p[a] < n[a] - 1 ? p[a] + 1 : n[a] - 1;
        if (lo == hi) {
            gr[a] = 0.0f;
            continue;
        }
        int q0[3] = {x, y, z}, q1[3] = {x, y, z};
        q0[a] = lo;
        q1[a] = hi;
        float v0 = vol->density[(size_t)q0[0] + (size_t)q0[1] * sy + (size_t)q0[2] * sz];
        float v1 = vol->density[(size_t)q1[0] + (size_t)q1[1] * sy + (size_t)q1[2] * sz];
        v0 = v0 > 0.0f ? v0 : 0.0f;
        v1 = v1 > 0.0f ? v1 : 0.0f;
        gr[a] = (v1 - v0) / ((float)(hi - lo) * vol->spacing[a]);
    }
    return dgi_grad_shade(g, gr[0], gr[1], gr[2]);
}

/* ------------------------------------------------------------------------ */
/* Float images                                                               */

dg_result dg_volume_image_alloc(int width, int height, dg_volume_image *out) {
    static const char *fn = "dg_volume_image_alloc";
    DGI_CHECK_ARG(out != NULL, fn, "out is NULL");
    memset(out, 0, sizeof *out);
    if (width < 1 || height < 1 || width > 16384 || height > 16384)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: size %dx%d out of range (1..16384)", fn, width, height);
    out->rgba = dgi_calloc((size_t)width * (size_t)height * 4, sizeof(float));
    if (!out->rgba) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory for %dx%d", fn, width, height);
    out->width = width;
    out->height = height;
    return DG_OK;
}

void dg_volume_image_free(dg_volume_image *img) {
    if (!img) return;
    dgi_free(img->rgba);
    memset(img, 0, sizeof *img);
}

static bool image_valid(const dg_volume_image *img) {
    return img && img->rgba && img->width > 0 && img->height > 0;
}

dg_result dg_volume_image_to_image(const dg_volume_image *img, const float background[3], dg_image *out) {
    static const char *fn = "dg_volume_image_to_image";
    DGI_CHECK_ARG(out != NULL, fn, "out is NULL");
    DGI_CHECK_ARG(image_valid(img), fn, "image is NULL or empty");
    float bg[3] = {0, 0, 0};
    if (background) memcpy(bg, background, sizeof bg);
    dg_result r = dg_image_alloc(img->width, img->height, 4, out);
    if (r != DG_OK) return r;
    for (int y = 0; y < img->height; ++y) {
        const float *src = img->rgba + (size_t)y * (size_t)img->width * 4;
        uint8_t *dst = dg_image_at(out, 0, img->height - 1 - y);
        for (int x = 0; x < img->width; ++x, src += 4, dst += 4) {
            float t = 1.0f - src[3];
            for (int c = 0; c < 3; ++c) {
                float v = src[c] + t * bg[c];
                v = v < 0.0f ? 0.0f : (v > 1.0f ? 1.0f : v);
                dst[c] = (uint8_t)(v * 255.0f + 0.5f);
            }
            dst[3] = 255;
        }
    }
    return DG_OK;
}

dg_result dg_volume_image_rmse(const dg_volume_image *a, const dg_volume_image *b, double *out) {
    static const char *fn = "dg_volume_image_rmse";
    DGI_CHECK_ARG(out != NULL, fn, "out is NULL");
    DGI_CHECK_ARG(image_valid(a) && image_valid(b), fn, "image is NULL or empty");
    if (a->width != b->width || a->height != b->height)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: sizes differ (%dx%d vs %dx%d)", fn, a->width, a->height,
                        b->width, b->height);
    size_t n = (size_t)a->width * (size_t)a->height * 4;
    double s = 0.0;
    for (size_t i = 0; i < n; ++i) {
        double d = (double)a->rgba[i] - (double)b->rgba[i];
        s += d * d;
    }
    *out = sqrt(s / (double)n);
    return DG_OK;
}

void dgi_light_to_voxel(const dg_volume *vol, const dg_mat4 *model, dg_vec3 light_dir, double out[3]) {
    dg_mat4 inv_model;
    if (!dg_mat4_inverse(*model, &inv_model)) inv_model = dg_mat4_identity();
    dg_vec3 lo = dg_vec3_normalize(dg_mat4_transform_dir(inv_model, dg_vec3_scale(light_dir, -1.0f)));
    out[0] = lo.x / vol->spacing[0];
    out[1] = lo.y / vol->spacing[1];
    out[2] = lo.z / vol->spacing[2];
}

/* ------------------------------------------------------------------------ */
/* View matrices                                                              */

dg_mat4 dgi_volume_voxel_to_object(const dg_volume *vol) {
    dg_vec3 ext = dg_volume_extent(vol);
    dg_mat4 t = dg_mat4_translate(dg_v3(-0.5f * ext.x, -0.5f * ext.y, -0.5f * ext.z));
    return dg_mat4_mul(t, dg_mat4_scale(dg_v3(vol->spacing[0], vol->spacing[1], vol->spacing[2])));
}

dg_result dgi_volume_mvp(const dg_volume *vol, const dg_volume_view *view, const char *fn,
                         dg_mat4 *voxel_to_clip) {
    DGI_CHECK_ARG(view != NULL, fn, "view is NULL");
    const dg_mat4 *ms[3] = {&view->model, &view->view, &view->projection};
    static const char *names[3] = {"model", "view", "projection"};
    for (int i = 0; i < 3; ++i)
        if (!dg_mat4_is_finite(ms[i]))
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: %s matrix is not finite", fn, names[i]);
    dg_mat4 model = dgi_mat4_is_zero(&view->model) ? dg_mat4_identity() : view->model;
    dg_mat4 v = dgi_mat4_is_zero(&view->view) ? dg_mat4_identity() : view->view;
    dg_mat4 p = dgi_mat4_is_zero(&view->projection) ? dg_mat4_identity() : view->projection;
    dg_mat4 m = dg_mat4_mul(p, dg_mat4_mul(v, dg_mat4_mul(model, dgi_volume_voxel_to_object(vol))));
    if (!dg_mat4_is_finite(&m))
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: the view overflows", fn);
    *voxel_to_clip = m;
    return DG_OK;
}

/* ------------------------------------------------------------------------ */
/* Shear-warp factorisation                                                   */

/* Inverse of a column-major 4x4 in double; false when singular. */
bool dgi_inverse4d(const double m[16], double inv[16]) {
    double a[4][8];
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) {
            a[r][c] = m[c * 4 + r];
            a[r][c + 4] = r == c ? 1.0 : 0.0;
        }
    double scale = 0.0;
    for (int i = 0; i < 16; ++i) scale = fmax(scale, fabs(m[i]));
    if (scale == 0.0) return false;
    for (int c = 0; c < 4; ++c) {
        int piv = c;
        for (int r = c + 1; r < 4; ++r)
            if (fabs(a[r][c]) > fabs(a[piv][c])) piv = r;
        if (fabs(a[piv][c]) <= 1e-12 * scale) return false;
        if (piv != c)
            for (int k = 0; k < 8; ++k) {
                double t = a[c][k];
                a[c][k] = a[piv][k];
                a[piv][k] = t;
            }
        double d = a[c][c];
        for (int k = 0; k < 8; ++k) a[c][k] /= d;
        for (int r = 0; r < 4; ++r)
            if (r != c) {
                double f = a[r][c];
                if (f != 0.0)
                    for (int k = 0; k < 8; ++k) a[r][k] -= f * a[c][k];
            }
    }
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) inv[c * 4 + r] = a[r][c + 4];
    return true;
}

/* ~110 lines in one piece: the factorisation follows Lacroute's thesis
 * step by step (principal axis, slice order, base plane, image bounds,
 * warp), each step reading the previous ones' locals. */
dg_result dgi_shear_factor_compute(const dg_volume *vol, const dg_mat4 *voxel_to_clip, float scale,
                                   int max_intermediate, const char *fn, dgi_shear_factor *f) {
    memset(f, 0, sizeof *f);
    double m[16], inv[16];
    for (int i = 0; i < 16; ++i) m[i] = voxel_to_clip->m[i];
    if (!dgi_inverse4d(m, inv))
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: degenerate view (the view matrices are singular)", fn);
    f->voxel_to_clip = *voxel_to_clip;
    f->scale = scale;
    for (int a = 0; a < 3; ++a) f->spacing[a] = vol->spacing[a];
    const int *n = vol->n;
    /* The eye is the clip-space point at infinity along z: M^-1 (0,0,1,0).
     * It comes out at infinity (w = 0) for parallel projections, where its
     * xyz is the viewing direction, away from the viewer. */
    double e[4];
    for (int r = 0; r < 4; ++r) e[r] = inv[2 * 4 + r];
    double exyz = sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    double nmax = fmax(fmax(n[0], n[1]), n[2]);
    if (!(exyz > 0.0))
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: degenerate view (no viewing direction)", fn);
    f->perspective = fabs(e[3]) * 1e6 * nmax > exyz;
    int k = 0;
    if (!f->perspective) {
        for (int a = 0; a < 3; ++a) f->dir[a] = e[a];
        for (int a = 1; a < 3; ++a)
            if (fabs(e[a]) > fabs(e[k])) k = a;
    } else {
        for (int a = 0; a < 3; ++a) f->eye[a] = e[a] / e[3];
        /* The principal axis must have the eye outside the slab of the
         * volume along it, else the slices would pass through the eye. */
        double best = -1.0;
        k = -1;
        for (int a = 0; a < 3; ++a) {
            double ea = f->eye[a];
            if (ea > -1e-3 && ea < n[a] + 1e-3) continue;
            double d = fabs(ea - 0.5 * n[a]);
            if (d > best) {
                best = d;
                k = a;
            }
        }
        if (k < 0)
            return dgi_fail(DG_ERR_INVALID_ARGUMENT,
                            "%s: degenerate view (the eye is inside the volume; shear-warp needs it outside)", fn);
    }
    f->k = k;
    f->i = k == 0 ? 1 : 0;
    f->j = k == 2 ? 1 : 2;
    f->n_i = n[f->i];
    f->n_j = n[f->j];
    f->n_k = n[k];
    const int i = f->i, j = f->j;
    double umin, umax, vmin, vmax;
    if (!f->perspective) {
        double d_k = f->dir[k];
        if (fabs(d_k) < 1e-12 * exyz)
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: degenerate view direction", fn);
        bool forward = d_k > 0.0;
        f->first_slice = forward ? 0 : f->n_k - 1;
        f->slice_step = forward ? 1 : -1;
        f->base_w = 0.0;
        double si = f->dir[i] / d_k, sj = f->dir[j] / d_k;
        umin = fmin(0.0, -si * f->n_k);
        umax = f->n_i + fmax(0.0, -si * f->n_k);
        vmin = fmin(0.0, -sj * f->n_k);
        vmax = f->n_j + fmax(0.0, -sj * f->n_k);
        double len = 0.0;
        for (int a = 0; a < 3; ++a) len += (f->dir[a] * f->spacing[a]) * (f->dir[a] * f->spacing[a]);
        f->step_parallel = sqrt(len) / fabs(d_k);
    } else {
        bool forward = f->eye[k] < 0.0;
        f->first_slice = forward ? 0 : f->n_k - 1;
        f->slice_step = forward ? 1 : -1;
        f->base_w = forward ? 0.0 : (double)f->n_k;
        umin = vmin = INFINITY;
        umax = vmax = -INFINITY;
        for (int c = 0; c < 8; ++c) {
            double ai = (c & 1) ? f->n_i : 0.0, aj = (c & 2) ? f->n_j : 0.0, w = (c & 4) ? f->n_k : 0.0;
            double t = (w - f->eye[k]) / (f->base_w - f->eye[k]);
            double u = f->eye[i] + (ai - f->eye[i]) / t, v = f->eye[j] + (aj - f->eye[j]) / t;
            umin = fmin(umin, u);
            umax = fmax(umax, u);
            vmin = fmin(vmin, v);
            vmax = fmax(vmax, v);
        }
        f->step_parallel = 0.0;
    }
    double wd = ceil((umax - umin) * scale - 1e-9), hd = ceil((vmax - vmin) * scale - 1e-9);
    if (!(wd >= 1.0 && hd >= 1.0 && wd <= max_intermediate && hd <= max_intermediate))
        return dgi_fail(DG_ERR_INVALID_ARGUMENT,
                        "%s: degenerate view (intermediate image %.0fx%.0f, the slices are seen edge-on)", fn, wd,
                        hd);
    f->width = (int)wd;
    f->height = (int)hd;
    f->u_min = umin;
    f->v_min = vmin;
    /* Warp: intermediate (pc, qc, 1) -> clip (x, y, w). */
    double colI[4], colJ[4], colC[4];
    for (int r = 0; r < 4; ++r) {
        colI[r] = m[i * 4 + r] / scale;
        colJ[r] = m[j * 4 + r] / scale;
        colC[r] = m[i * 4 + r] * umin + m[j * 4 + r] * vmin + m[k * 4 + r] * f->base_w + m[12 + r];
    }
    static const int rows[3] = {0, 1, 3};
    for (int r = 0; r < 3; ++r) {
        f->warp[0 + r] = colI[rows[r]];
        f->warp[3 + r] = colJ[rows[r]];
        f->warp[6 + r] = colC[rows[r]];
    }
    return DG_OK;
}

void dgi_shear_slice(const dgi_shear_factor *f, int s, double *x0, double *dx, double *y0, double *dy) {
    double w = s + 0.5;
    double h = 0.5 / f->scale;
    if (!f->perspective) {
        double si = f->dir[f->i] / f->dir[f->k], sj = f->dir[f->j] / f->dir[f->k];
        *x0 = f->u_min + h + si * w - 0.5;
        *y0 = f->v_min + h + sj * w - 0.5;
        *dx = *dy = 1.0 / f->scale;
    } else {
        const double *e = f->eye;
        double t = (w - e[f->k]) / (f->base_w - e[f->k]);
        *x0 = e[f->i] + (f->u_min + h - e[f->i]) * t - 0.5;
        *y0 = e[f->j] + (f->v_min + h - e[f->j]) * t - 0.5;
        *dx = *dy = t / f->scale;
    }
}

void dgi_shear_intermediate_point(const dgi_shear_factor *f, double pc, double qc, double out[3]) {
    out[f->i] = f->u_min + pc / f->scale;
    out[f->j] = f->v_min + qc / f->scale;
    out[f->k] = f->base_w;
}

double dgi_shear_step(const dgi_shear_factor *f, double pc, double qc) {
    if (!f->perspective) return f->step_parallel;
    double p[3];
    dgi_shear_intermediate_point(f, pc, qc, p);
    double len = 0.0;
    for (int a = 0; a < 3; ++a) {
        double d = (p[a] - f->eye[a]) * f->spacing[a];
        len += d * d;
    }
    double dk = fabs(p[f->k] - f->eye[f->k]);
    return sqrt(len) / dk;
}

/* ------------------------------------------------------------------------ */
/* Procedural smoke                                                           */

static float lattice(int x, int y, int z) {
    uint32_t h = (uint32_t)x * 374761393u + (uint32_t)y * 668265263u + (uint32_t)z * 2147483647u;
    h = (h ^ (h >> 13)) * 1274126177u;
    h ^= h >> 16;
    return (float)(h & 0xffffffu) / 16777215.0f;
}

static float smooth_noise(float x, float y, float z) {
    float fx = floorf(x), fy = floorf(y), fz = floorf(z);
    int ix = (int)fx, iy = (int)fy, iz = (int)fz;
    float u = x - fx, v = y - fy, w = z - fz;
    u = u * u * (3 - 2 * u);
    v = v * v * (3 - 2 * v);
    w = w * w * (3 - 2 * w);
    float c[2][2];
    for (int b = 0; b < 2; ++b)
        for (int a = 0; a < 2; ++a) {
            float p = lattice(ix, iy + a, iz + b), q = lattice(ix + 1, iy + a, iz + b);
            c[b][a] = p + u * (q - p);
        }
    float e = c[0][0] + v * (c[0][1] - c[0][0]), f = c[1][0] + v * (c[1][1] - c[1][0]);
    return e + w * (f - e);
}

dg_result dg_volume_fill_smoke(dg_volume *vol, float t) {
    static const char *fn = "dg_volume_fill_smoke";
    DGI_CHECK_ARG(vol != NULL, fn, "volume is NULL");
    DGI_CHECK_ARG(dgi_finite(t), fn, "time is not finite");
    const int nx = vol->n[0], ny = vol->n[1], nz = vol->n[2];
    for (int z = 0; z < nz; ++z)
        for (int y = 0; y < ny; ++y) {
            float h = (y + 0.5f) / ny;
            float cx = 0.5f + 0.09f * sinf(5.0f * h + 1.1f * t), cz = 0.5f + 0.09f * cosf(4.0f * h + 0.8f * t);
            float r0 = 0.10f + 0.22f * h;
            /* fade in above the source and out below the top */
            float fade = fminf(1.0f, h * 8.0f) * fminf(1.0f, (1.0f - h) * 2.5f);
            for (int x = 0; x < nx; ++x) {
                float px = (x + 0.5f) / nx, pz = (z + 0.5f) / nz;
                float dx = px - cx, dz = pz - cz;
                float radial = expf(-(dx * dx + dz * dz) / (r0 * r0));
                size_t i = (size_t)x + (size_t)nx * ((size_t)y + (size_t)ny * (size_t)z);
                float d = 0.0f, temp = 0.0f;
                if (radial > 0.02f) {
                    float n = 0.0f, amp = 0.5f, fq = 4.0f;
                    for (int o = 0; o < 3; ++o) {
                        n += amp * smooth_noise(px * fq + 0.3f * t, h * fq - 1.2f * t, pz * fq);
                        amp *= 0.5f;
                        fq *= 2.0f;
                    }
                    /* noise carves wisps out of the column */
                    d = radial * (1.9f * n - 0.15f) - 0.3f;
                    d = d > 0.0f ? d * fade * 2.0f : 0.0f;
                    temp = radial * expf(-h * 3.0f) * (0.4f + 1.2f * n);
                    temp = temp > 1.0f ? 1.0f : temp;
                }
                vol->density[i] = d;
                if (vol->temperature) vol->temperature[i] = temp;
            }
        }
    vol->density_set = true;
    vol->version++;
    return DG_OK;
}
