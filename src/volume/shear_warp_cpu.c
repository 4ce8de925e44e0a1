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
 * This file: the API and the order of one render; step 1 and the tables
 * are in shear_warp_cpu_encode.c, step 2 in shear_warp_cpu_composite.c,
 * step 3 in shear_warp_cpu_warp.c.
 */
#include "volume/shear_warp_cpu_internal.h"

#include <math.h>
#include <string.h>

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

void *dgi_sw_reserve(void *buf, size_t *cap, size_t count, size_t size, bool *ok) {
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
    r = dgi_shear_factor_compute(vol, &mvp, sw->desc.intermediate_scale, DGI_SW_MAX_INTERMEDIATE, fn, f);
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
    const bool reencode = !dgi_sw_encoding_current(sw, &fr);
    if (reencode) {
        r = dgi_sw_encode_volume(sw, &fr);
        if (r != DG_OK) return r;
    } else if (!sw->runs_valid) {
        sw->runs_valid = dgi_sw_build_runs(sw, &fr);
    }
    double t_encoded = dg_time_seconds();
    r = clear_intermediate(sw, fn);
    if (r == DG_OK) r = dgi_sw_build_tables(sw, &fr);
    if (r != DG_OK) return r;
    double samples, possible;
    dgi_sw_composite(sw, &fr, &samples, &possible);
    double t_composited = dg_time_seconds();
    double g[9];
    r = dgi_sw_warp_to_output(sw, out, fn, g);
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
