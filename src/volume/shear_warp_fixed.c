/* Shear-warp on the ES 1.1 fixed pipeline.
 *
 * The CPU classifies the volume slice by slice along the principal axis
 * into premultiplied RGBA8 textures (pre-classification, with the opacity
 * corrected for the view's sample spacing). The fixed pipeline then draws
 * the slices front to back as textured quads at their sheared (and, for
 * perspective, scaled) places into an intermediate render target, with the
 * front-to-back "under" blend (ONE_MINUS_DST_ALPHA, ONE) and bilinear
 * texture filtering doing the resampling. Last, the intermediate image is
 * warped into the bound framebuffer as one textured quad whose projection
 * matrix is the 2D warp (perspective-correct texturing makes it exact).
 *
 * Perspective: the sample spacing differs from ray to ray (it is constant
 * along each). The slices are classified for a middle spacing d_c; a second
 * texture unit holds r = d / d_c per intermediate pixel and the combiner
 * scales each sample's opacity and colour by r (GL_COMBINE MODULATE, scale
 * 2), the first-order form of the correction 1 - (1 - a)^r.
 *
 * Limits of the hardware path, against the CPU renderer: opacities and
 * colours are 8-bit per slice and in the blending (thin smoke below about
 * 1/255 per slice is rounded; the CPU path keeps float opacity); the
 * perspective correction is first order (exact for thin slices).
 */
#include "volume/volume_gl_internal.h"

#include "core/texture_internal.h"

#include <math.h>
#include <string.h>

typedef struct dgi_fixed_sw {
    GLuint *slice_tex;
    bool *slice_used;
    int slice_cap;
    int tex_w, tex_h, tex_count; /* size of the allocated slice textures */
    uint8_t *rgba;
    size_t rgba_cap;
    float tab[(DGI_TF_N + 1) * 4];
    float wtab[DGI_TF_N + 1];
    GLuint rmap;          /* perspective spacing ratio per intermediate pixel */
    int rmap_w, rmap_h;
    float ruv[8];         /* unit 1 coordinates of the quad being drawn */
    uint8_t *rbytes;
    size_t rbytes_cap;
    float *light_t;       /* self-shadowing: transmittance per voxel */
    size_t light_cap;
    dg_render_target *inter;
    int inter_w, inter_h; /* allocated */
    int used_w, used_h;   /* last intermediate image */
    bool valid;
} dgi_fixed_sw;

static int next_pot(int v) {
    int p = 1;
    while (p < v) p <<= 1;
    return p;
}

static void free_slices(dgi_fixed_sw *f) {
    if (f->tex_count) glDeleteTextures(f->tex_count, f->slice_tex);
    f->tex_count = 0;
}

static void fixed_destroy(dg_volume_renderer *r) {
    dgi_fixed_sw *f = r->impl;
    free_slices(f);
    dgi_free(f->slice_tex);
    dgi_free(f->slice_used);
    dgi_free(f->rgba);
    dgi_free(f->rbytes);
    dgi_free(f->light_t);
    if (f->rmap) glDeleteTextures(1, &f->rmap);
    dg_render_target_destroy(f->inter);
}

/* Slice textures: one per slice of the principal axis, reused while the
 * sizes stay. */
static dg_result ensure_slices(dg_context *ctx, dgi_fixed_sw *f, int n_i, int n_j, int n_k, const char *fn) {
    int tw = ctx->caps.npot ? n_i : next_pot(n_i + 1), th = ctx->caps.npot ? n_j : next_pot(n_j + 1);
    if (tw > ctx->caps.max_texture_size || th > ctx->caps.max_texture_size)
        return dgi_fail(DG_ERR_UNSUPPORTED, "%s: slices of %dx%d exceed the texture limit %d", fn, n_i, n_j,
                        ctx->caps.max_texture_size);
    if (n_k > f->slice_cap) {
        free_slices(f);
        GLuint *t = dgi_realloc(f->slice_tex, sizeof *t * (size_t)f->slice_cap, sizeof *t * (size_t)n_k);
        if (!t) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory", fn);
        f->slice_tex = t;
        bool *u = dgi_realloc(f->slice_used, sizeof *u * (size_t)f->slice_cap, sizeof *u * (size_t)n_k);
        if (!u) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory", fn);
        f->slice_used = u;
        f->slice_cap = n_k;
    }
    if (tw != f->tex_w || th != f->tex_h || f->tex_count < n_k) {
        free_slices(f);
        glGenTextures(n_k, f->slice_tex);
        for (int s = 0; s < n_k; ++s) {
            glBindTexture(GL_TEXTURE_2D, f->slice_tex[s]);
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
            glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, tw, th, 0, GL_RGBA, GL_UNSIGNED_BYTE, NULL);
        }
        glBindTexture(GL_TEXTURE_2D, 0);
        f->tex_count = n_k;
        f->tex_w = tw;
        f->tex_h = th;
    }
    size_t need = (size_t)tw * (size_t)th * 4;
    if (need > f->rgba_cap) {
        uint8_t *p = dgi_realloc(f->rgba, f->rgba_cap, need);
        if (!p) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory", fn);
        f->rgba = p;
        f->rgba_cap = need;
    }
    return dgi_gl_check_always(ctx, fn);
}

static dg_result ensure_intermediate(dg_context *ctx, dgi_fixed_sw *f, int w, int h, const char *fn) {
    if (f->inter && w <= f->inter_w && h <= f->inter_h) return DG_OK;
    int aw = ctx->caps.npot ? ((w + 63) / 64) * 64 : next_pot(w);
    int ah = ctx->caps.npot ? ((h + 63) / 64) * 64 : next_pot(h);
    int mx = ctx->caps.max_texture_size;
    if (ctx->caps.max_renderbuffer_size > 0 && ctx->caps.max_renderbuffer_size < mx) mx = ctx->caps.max_renderbuffer_size;
    if (aw > mx) aw = w;
    if (ah > mx) ah = h;
    if (aw > mx || ah > mx)
        return dgi_fail(DG_ERR_UNSUPPORTED, "%s: intermediate image %dx%d exceeds the render target limit %d", fn, w,
                        h, mx);
    dg_render_target_destroy(f->inter);
    f->inter = NULL;
    dg_render_target_desc d;
    memset(&d, 0, sizeof d);
    d.width = aw;
    d.height = ah;
    d.color_format = DG_FORMAT_RGBA8;
    d.no_depth = true;
    d.filter = DG_FILTER_LINEAR;
    d.wrap = DG_WRAP_CLAMP;
    dg_result r = dg_render_target_create(ctx, &d, &f->inter);
    if (r != DG_OK) return r;
    f->inter_w = aw;
    f->inter_h = ah;
    return DG_OK;
}

static void build_table(dgi_fixed_sw *f, const dg_transfer_function *tf, double step) {
    for (int e = 0; e <= DGI_TF_N; ++e) {
        double sigma = tf->sigma[e];
        double a = -expm1(-sigma * step);
        f->tab[e * 4 + 0] = (float)(a * tf->color[e][0]);
        f->tab[e * 4 + 1] = (float)(a * tf->color[e][1]);
        f->tab[e * 4 + 2] = (float)(a * tf->color[e][2]);
        f->tab[e * 4 + 3] = (float)a;
        f->wtab[e] = (float)(sigma > 0.0 ? a / sigma : step);
    }
}

/* 8 bits with a dither threshold d in [0,1) instead of 0.5: the rounding
 * errors of neighbouring voxels cancel in the bilinear filter and across
 * slices, so the average is kept, thin smoke below 1/255 per slice
 * included, where plain rounding would bias it or drop it. */
static inline uint8_t to_byte_dither(float v, float d) {
    v = v < 0.0f ? 0.0f : (v > 1.0f ? 1.0f : v);
    float b = v * 255.0f + d;
    return (uint8_t)(b < 255.0f ? b : 255.0f);
}

/* The threshold of texel (i, j) of slice s: a per-texel hash h(i, j) in
 * [0,1) advanced by the golden ratio from slice to slice, frac(h + 0.618 s).
 * A ray that crosses the same texel of every slice meets a low-discrepancy
 * sequence of thresholds, whose rounding errors cancel; a sheared ray,
 * which crosses texel (i + a s, j + b s), meets hashed ones: noise, without
 * a period. The ordered (Bayer 4x4) pattern used before was periodic in
 * (i, j), so the error of every ray repeated 4 voxels over whatever the
 * shear: the crosshatch in es1's magnified smoke. */
static inline float dither_at(int i, int j, int s) {
    uint32_t h = (uint32_t)i * 0x8da6b343u ^ (uint32_t)j * 0xd8163841u;
    h ^= h >> 15;
    h *= 0x2c1b3c6du;
    h ^= h >> 12;
    h *= 0x297a2d39u;
    h ^= h >> 15;
    float d = (float)(h >> 8) * (1.0f / 16777216.0f) + 0.618034f * (float)(s & 1023);
    return d - floorf(d);
}

/* Edge fade along one axis at the centres of its n voxels (the factors of
 * dgi_edge_fade, so a voxel's fade is a product of three table entries). */
static void fade_axis(float f, int n, float *out) {
    for (int v = 0; v < n; ++v) out[v] = dgi_edge_fade_1d(f, (v + 0.5) / n);
}

/* How the voxels are lit and faded, resolved once per draw. */
typedef struct classify_opts {
    bool emit;
    const dgi_grad_light *gl;
    float fade;            /* edge fade, 0: off                                  */
    const float *light_t;  /* self-shadowing: transmittance per voxel, or NULL   */
    float ambient[3], light_color[3];
} classify_opts;

/* Classify slice s into f->rgba (tex_w x tex_h, edge replicated into the
 * padding); false when the slice is empty. */
static bool classify_slice(dgi_fixed_sw *f, const dg_volume *vol, const dg_transfer_function *tf,
                           const dgi_shear_factor *fa, int s, const classify_opts *co) {
    const bool emit = co->emit;
    const dgi_grad_light *gl = co->gl;
    const float fade = co->fade;
    float fade_i[DG_VOLUME_MAX_DIM], fade_j[DG_VOLUME_MAX_DIM], fade_k = 1.0f;
    if (fade > 0.0f) {
        fade_axis(fade, fa->n_i, fade_i);
        fade_axis(fade, fa->n_j, fade_j);
        fade_k = dgi_edge_fade_1d(fade, (s + 0.5) / fa->n_k);
    }
    const size_t st[3] = {1, (size_t)vol->n[0], (size_t)vol->n[0] * (size_t)vol->n[1]};
    const size_t si = st[fa->i], sj = st[fa->j], sk = st[fa->k];
    const dg_transfer_function_desc *d = &tf->desc;
    const float top = (float)(DGI_TF_N - 1), dsc = top / d->density_max;
    const float tsc = top / (d->temperature_max - d->temperature_min), toff = d->temperature_min;
    const int n_i = fa->n_i, n_j = fa->n_j, tw = f->tex_w;
    bool any = false;
    for (int j = 0; j < n_j; ++j) {
        const float *src = vol->density + (size_t)s * sk + (size_t)j * sj;
        const float *tsrc = emit ? vol->temperature + (size_t)s * sk + (size_t)j * sj : NULL;
        uint8_t *o = f->rgba + (size_t)j * (size_t)tw * 4;
        for (int i = 0; i < n_i; ++i, o += 4) {
            float x = src[(size_t)i * si] * dsc;
            x = x > 0.0f ? (x < top ? x : top) : 0.0f;
            int e = (int)x;
            float t = x - (float)e;
            const float *T = f->tab + (size_t)e * 4;
            float v[4];
            for (int c = 0; c < 4; ++c) v[c] = T[c] + t * (T[c + 4] - T[c]);
            if (gl->on && v[3] > 0.0f) {
                int pos[3];
                pos[fa->i] = i;
                pos[fa->j] = j;
                pos[fa->k] = s;
                float sh = dgi_voxel_shade(vol, gl, pos[0], pos[1], pos[2]);
                for (int c = 0; c < 3; ++c) v[c] *= sh;
            }
            if (co->light_t && v[3] > 0.0f) {
                /* single scattering: the light that reaches the voxel */
                float tl = co->light_t[(size_t)s * sk + (size_t)j * sj + (size_t)i * si];
                for (int c = 0; c < 3; ++c) v[c] *= co->ambient[c] + co->light_color[c] * tl;
            }
            float ew = 1.0f; /* the emission's share of the fade */
            if (fade > 0.0f) {
                /* extinction scaled by the fade w: opacity 1 - (1 - a)^w,
                 * colour and emission weight (a / sigma) by its ratio to a */
                float w = fade_k * fade_j[j] * fade_i[i];
                if (w < 1.0f) {
                    float a = v[3] < 0.999999f ? v[3] : 0.999999f;
                    float k = a > 0.0f ? (float)(-expm1((double)w * log1p(-(double)a)) / a) : w;
                    for (int c = 0; c < 4; ++c) v[c] *= k;
                    ew = k;
                }
            }
            if (emit) {
                float y = (tsrc[(size_t)i * si] - toff) * tsc;
                y = y > 0.0f ? (y < top ? y : top) : 0.0f;
                int g = (int)y;
                float u = y - (float)g;
                float w = ew * (f->wtab[e] + t * (f->wtab[e + 1] - f->wtab[e]));
                for (int c = 0; c < 3; ++c)
                    v[c] += w * (tf->emission[g][c] + u * (tf->emission[g + 1][c] - tf->emission[g][c]));
            }
            float dth = dither_at(i, j, s);
            for (int c = 0; c < 4; ++c) o[c] = to_byte_dither(v[c], dth);
            any |= (o[0] | o[1] | o[2] | o[3]) != 0;
        }
        if (tw > n_i) memcpy(f->rgba + ((size_t)j * tw + n_i) * 4, f->rgba + ((size_t)j * tw + n_i - 1) * 4, 4);
    }
    if (f->tex_h > n_j)
        memcpy(f->rgba + (size_t)n_j * tw * 4, f->rgba + (size_t)(n_j - 1) * tw * 4, (size_t)tw * 4);
    return any;
}

/* Perspective: r = step / step_c of each intermediate pixel, stored as r/2
 * in a texture the size of the intermediate image. Returns step_c. */
static dg_result build_rmap(dg_context *ctx, dgi_fixed_sw *f, const dgi_shear_factor *fa, double *step_c,
                            const char *fn) {
    const int W = fa->width, H = fa->height;
    double lo = INFINITY, hi = 0.0;
    for (int q = 0; q < H; ++q)
        for (int p = 0; p < W; ++p) {
            double s = dgi_shear_step(fa, p + 0.5, q + 0.5);
            lo = fmin(lo, s);
            hi = fmax(hi, s);
        }
    *step_c = sqrt(lo * hi);
    int tw = ctx->caps.npot ? W : next_pot(W), th = ctx->caps.npot ? H : next_pot(H);
    size_t need = (size_t)tw * (size_t)th * 4;
    if (need > f->rbytes_cap) {
        uint8_t *b = dgi_realloc(f->rbytes, f->rbytes_cap, need);
        if (!b) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory", fn);
        f->rbytes = b;
        f->rbytes_cap = need;
    }
    memset(f->rbytes, 0, need);
    for (int q = 0; q < H; ++q)
        for (int p = 0; p < W; ++p) {
            double r = dgi_shear_step(fa, p + 0.5, q + 0.5) / *step_c;
            uint8_t b = to_byte_dither((float)(0.5 * r), dither_at(p, q, 0));
            memset(f->rbytes + ((size_t)q * tw + p) * 4, b, 4);
        }
    if (!f->rmap) glGenTextures(1, &f->rmap);
    glBindTexture(GL_TEXTURE_2D, f->rmap);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    if (tw != f->rmap_w || th != f->rmap_h) {
        glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, tw, th, 0, GL_RGBA, GL_UNSIGNED_BYTE, f->rbytes);
        f->rmap_w = tw;
        f->rmap_h = th;
    } else {
        glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, tw, th, GL_RGBA, GL_UNSIGNED_BYTE, f->rbytes);
    }
    glBindTexture(GL_TEXTURE_2D, 0);
    return dgi_gl_check_always(ctx, fn);
}

/* Texture unit 1 scales unit 0's result by 2 * rmap (opacity and colour). */
static void begin_rmap(const dgi_fixed_sw *f) {
    glActiveTexture(GL_TEXTURE1);
    glEnable(GL_TEXTURE_2D);
    glBindTexture(GL_TEXTURE_2D, f->rmap);
    glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_COMBINE);
    glTexEnvi(GL_TEXTURE_ENV, GL_COMBINE_RGB, GL_MODULATE);
    glTexEnvi(GL_TEXTURE_ENV, GL_SRC0_RGB, GL_PREVIOUS);
    glTexEnvi(GL_TEXTURE_ENV, GL_OPERAND0_RGB, GL_SRC_COLOR);
    glTexEnvi(GL_TEXTURE_ENV, GL_SRC1_RGB, GL_TEXTURE);
    glTexEnvi(GL_TEXTURE_ENV, GL_OPERAND1_RGB, GL_SRC_COLOR);
    glTexEnvi(GL_TEXTURE_ENV, GL_COMBINE_ALPHA, GL_MODULATE);
    glTexEnvi(GL_TEXTURE_ENV, GL_SRC0_ALPHA, GL_PREVIOUS);
    glTexEnvi(GL_TEXTURE_ENV, GL_OPERAND0_ALPHA, GL_SRC_ALPHA);
    glTexEnvi(GL_TEXTURE_ENV, GL_SRC1_ALPHA, GL_TEXTURE);
    glTexEnvi(GL_TEXTURE_ENV, GL_OPERAND1_ALPHA, GL_SRC_ALPHA);
    glTexEnvf(GL_TEXTURE_ENV, GL_RGB_SCALE, 2.0f);
    glTexEnvf(GL_TEXTURE_ENV, GL_ALPHA_SCALE, 2.0f);
    glClientActiveTexture(GL_TEXTURE1);
    glEnableClientState(GL_TEXTURE_COORD_ARRAY);
    glClientActiveTexture(GL_TEXTURE0);
    glActiveTexture(GL_TEXTURE0);
}

static void end_rmap(void) {
    glActiveTexture(GL_TEXTURE1);
    glTexEnvf(GL_TEXTURE_ENV, GL_RGB_SCALE, 1.0f);
    glTexEnvf(GL_TEXTURE_ENV, GL_ALPHA_SCALE, 1.0f);
    glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
    glBindTexture(GL_TEXTURE_2D, 0);
    glDisable(GL_TEXTURE_2D);
    glClientActiveTexture(GL_TEXTURE1);
    glDisableClientState(GL_TEXTURE_COORD_ARRAY);
    glClientActiveTexture(GL_TEXTURE0);
    glActiveTexture(GL_TEXTURE0);
}

static void draw_quad(const float xy[8], const float uv[8]) {
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    glVertexPointer(2, GL_FLOAT, 0, xy);
    glTexCoordPointer(2, GL_FLOAT, 0, uv);
    glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
}

static void begin_textured(void) {
    glDisable(GL_LIGHTING);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_CULL_FACE);
    glDepthMask(GL_FALSE);
    glActiveTexture(GL_TEXTURE0);
    glClientActiveTexture(GL_TEXTURE0);
    glEnable(GL_TEXTURE_2D);
    glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_REPLACE);
    glEnableClientState(GL_VERTEX_ARRAY);
    glEnableClientState(GL_TEXTURE_COORD_ARRAY);
    glDisableClientState(GL_NORMAL_ARRAY);
    glDisableClientState(GL_COLOR_ARRAY);
    glEnable(GL_BLEND);
}

static void end_textured(void) {
    glDisableClientState(GL_VERTEX_ARRAY);
    glDisableClientState(GL_TEXTURE_COORD_ARRAY);
    glBindTexture(GL_TEXTURE_2D, 0);
    glDisable(GL_TEXTURE_2D);
    glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
    glDisable(GL_BLEND);
    glDepthMask(GL_TRUE);
    glEnable(GL_DEPTH_TEST);
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
}

/* Classify every slice and upload the ones that are not empty. */
static void upload_slices(dgi_fixed_sw *f, const dg_volume *vol, const dg_transfer_function *tf,
                          const dgi_shear_factor *fa, const classify_opts *co) {
    for (int s = 0; s < fa->n_k; ++s) {
        f->slice_used[s] = classify_slice(f, vol, tf, fa, s, co);
        if (!f->slice_used[s]) continue;
        glBindTexture(GL_TEXTURE_2D, f->slice_tex[s]);
        glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, f->tex_w, f->tex_h, GL_RGBA, GL_UNSIGNED_BYTE, f->rgba);
    }
    glBindTexture(GL_TEXTURE_2D, 0);
}

/* Composite the sheared slices front to back into the intermediate target
 * (the caller's framebuffer restored after). */
static dg_result composite_slices(dg_context *ctx, dgi_fixed_sw *f, const dgi_shear_factor *fa) {
    dgi_fb_state saved;
    dgi_fb_save(ctx, &saved);
    dg_result res = dg_render_target_bind(f->inter);
    if (res != DG_OK) return res;
    const int W = fa->width, H = fa->height;
    glViewport(0, 0, W, H);
    glClearColor(0, 0, 0, 0);
    glClear(GL_COLOR_BUFFER_BIT);
    begin_textured();
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    glOrthof(0.0f, (float)W, 0.0f, (float)H, -1.0f, 1.0f);
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
    glBlendFunc(GL_ONE_MINUS_DST_ALPHA, GL_ONE);
    if (fa->perspective) begin_rmap(f);
    const float us = (float)fa->n_i / (float)f->tex_w, vs = (float)fa->n_j / (float)f->tex_h;
    const float uv_slice[8] = {0, 0, us, 0, 0, vs, us, vs};
    for (int c = 0, s = fa->first_slice; c < fa->n_k; ++c, s += fa->slice_step) {
        if (!f->slice_used[s]) continue;
        double x0, dx, y0, dy;
        dgi_shear_slice(fa, s, &x0, &dx, &y0, &dy);
        /* the slice's box [-0.5, n - 0.5] (voxel index space) in pixels */
        float xa = (float)((-0.5 - x0) / dx + 0.5), xb = (float)((fa->n_i - 0.5 - x0) / dx + 0.5);
        float ya = (float)((-0.5 - y0) / dy + 0.5), yb = (float)((fa->n_j - 0.5 - y0) / dy + 0.5);
        const float xy[8] = {xa, ya, xb, ya, xa, yb, xb, yb};
        if (fa->perspective) {
            /* unit 1: the spacing ratio at the same intermediate pixels */
            float rw = (float)f->rmap_w, rh = (float)f->rmap_h;
            const float ruv[8] = {xa / rw, ya / rh, xb / rw, ya / rh, xa / rw, yb / rh, xb / rw, yb / rh};
            memcpy(f->ruv, ruv, sizeof ruv);
            glClientActiveTexture(GL_TEXTURE1);
            glTexCoordPointer(2, GL_FLOAT, 0, f->ruv);
            glClientActiveTexture(GL_TEXTURE0);
        }
        glBindTexture(GL_TEXTURE_2D, f->slice_tex[s]);
        draw_quad(xy, uv_slice);
    }
    if (fa->perspective) end_rmap();
    dgi_fb_restore(ctx, &saved);
    return DG_OK;
}

/* Warp: the intermediate quad through the 2D projective warp into the
 * caller's framebuffer; ends the textured state composite_slices began. */
static void warp_intermediate(dgi_fixed_sw *f, const dgi_shear_factor *fa) {
    const int W = fa->width, H = fa->height;
    const double *w = fa->warp;
    const float proj[16] = {(float)w[0], (float)w[1], 0.0f, (float)w[2], (float)w[3], (float)w[4], 0.0f, (float)w[5],
                            0.0f,        0.0f,        0.0f, 0.0f,        (float)w[6], (float)w[7], 0.0f, (float)w[8]};
    glMatrixMode(GL_PROJECTION);
    glLoadMatrixf(proj);
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
    glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    const float xy[8] = {0, 0, (float)W, 0, 0, (float)H, (float)W, (float)H};
    const float su = (float)W / (float)f->inter_w, sv = (float)H / (float)f->inter_h;
    const float uv[8] = {0, 0, su, 0, 0, sv, su, sv};
    glBindTexture(GL_TEXTURE_2D, dg_texture_gl_name(dg_render_target_texture(f->inter)));
    draw_quad(xy, uv);
    end_textured();
}

/* Self-shadowing on the CPU side: the transmittance to the light at every
 * voxel (the ray marcher's light march from the voxel's centre), which the
 * classification multiplies into the slices' colour: the fixed pipeline
 * then composites lit slices like any others. */
static dg_result light_volume(dgi_fixed_sw *f, const dg_volume *vol, const dg_transfer_function *tf,
                              const dgi_volume_frame *fr, const char *fn, classify_opts *co) {
    const dg_volume_draw_desc *d = &fr->draw;
    size_t count = (size_t)vol->n[0] * vol->n[1] * vol->n[2];
    if (count > f->light_cap) {
        float *t = dgi_malloc(dgi_mul_size(count, sizeof(float)));
        if (!t) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory for the light volume", fn);
        dgi_free(f->light_t);
        f->light_t = t;
        f->light_cap = count;
    }
    double to_light[3];
    dgi_light_to_voxel(vol, &fr->model, d->light_dir, to_light);
    dgi_light_transmittance_volume(vol, tf, to_light, d->light_steps, d->edge_fade, f->light_t);
    co->light_t = f->light_t;
    const float am[3] = {d->ambient.x, d->ambient.y, d->ambient.z}, lc[3] = {d->light_color.x, d->light_color.y, d->light_color.z};
    memcpy(co->ambient, am, sizeof am);
    memcpy(co->light_color, lc, sizeof lc);
    return DG_OK;
}

static dg_result fixed_draw(dg_volume_renderer *r, const dg_volume *vol, const dg_transfer_function *tf,
                            const dgi_volume_frame *fr) {
    static const char *fn = "dg_volume_renderer_draw";
    dg_context *ctx = r->ctx;
    dgi_fixed_sw *f = r->impl;
    f->valid = false;
    const size_t count = (size_t)vol->n[0] * vol->n[1] * vol->n[2];
    const bool emit = tf->has_emission && vol->temperature != NULL;
    if (!dgi_field_finite(vol->density, count))
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: the density field holds NaN or Inf", fn);
    if (emit && !dgi_field_finite(vol->temperature, count))
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: the temperature field holds NaN or Inf", fn);
    float scale = r->desc.shear_warp.intermediate_scale;
    if (scale == 0.0f) scale = 1.0f;
    if (!dgi_finite(scale) || scale < 0.25f || scale > 4.0f)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: intermediate_scale %g out of range [0.25,4]", fn, (double)scale);
    dgi_grad_light gl;
    dg_result lres = dgi_grad_light_resolve(&r->desc.shear_warp.light, &fr->model, vol, tf, fn, &gl);
    if (lres != DG_OK) return lres;
    dgi_shear_factor fa;
    int max_inter = ctx->caps.max_texture_size < 4096 ? ctx->caps.max_texture_size : 4096;
    dg_result res = dgi_shear_factor_compute(vol, &fr->voxel_to_clip, scale, max_inter, fn, &fa);
    if (res != DG_OK) return res;
    res = ensure_slices(ctx, f, fa.n_i, fa.n_j, fa.n_k, fn);
    if (res == DG_OK) res = ensure_intermediate(ctx, f, fa.width, fa.height, fn);
    if (res != DG_OK) return res;
    double step = fa.step_parallel;
    if (fa.perspective) {
        res = build_rmap(ctx, f, &fa, &step, fn);
        if (res != DG_OK) return res;
    }
    build_table(f, tf, step);
    classify_opts co = {emit, &gl, fr->draw.edge_fade, NULL, {0, 0, 0}, {0, 0, 0}};
    if (dg_vec3_length(fr->draw.light_dir) > 0.0f) {
        res = light_volume(f, vol, tf, fr, fn, &co);
        if (res != DG_OK) return res;
    }
    upload_slices(f, vol, tf, &fa, &co);
    res = composite_slices(ctx, f, &fa);
    if (res != DG_OK) return res;
    warp_intermediate(f, &fa);
    f->used_w = fa.width;
    f->used_h = fa.height;
    f->valid = true;
    return dgi_gl_check(ctx, fn);
}

static dg_result fixed_draw_intermediate(dg_volume_renderer *r, const float rect[4]) {
    static const char *fn = "dg_volume_renderer_draw_intermediate";
    dgi_fixed_sw *f = r->impl;
    if (!f->valid) return dgi_fail(DG_ERR_STATE, "%s: nothing drawn yet", fn);
    begin_textured();
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
    glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    const float xy[8] = {rect[0], rect[1], rect[2], rect[1], rect[0], rect[3], rect[2], rect[3]};
    const float su = (float)f->used_w / (float)f->inter_w, sv = (float)f->used_h / (float)f->inter_h;
    const float uv[8] = {0, 0, su, 0, 0, sv, su, sv};
    glBindTexture(GL_TEXTURE_2D, dg_texture_gl_name(dg_render_target_texture(f->inter)));
    draw_quad(xy, uv);
    end_textured();
    return dgi_gl_check(r->ctx, fn);
}

const dgi_volume_renderer_ops dgi_volume_renderer_fixed_ops = {
    DG_VOLUME_SHEAR_WARP_FIXED, false, true, false, true, sizeof(dgi_fixed_sw), NULL, fixed_destroy, fixed_draw, fixed_draw_intermediate};
