/* Anti-aliasing (dg_context_desc.samples, dg_render_target_desc.samples):
 * a rotated square and a thin triangle, white on black, unlit, drawn in
 * pixel coordinates. Each pixel's resolved value is compared with the exact
 * area of the pixel square inside the polygons (the square clipped by each
 * edge's half-plane, then the shoelace formula). With anti-aliasing edge
 * pixels carry partial coverage close to that area; pixels fully inside are
 * exactly 255 and pixels fully outside exactly 0. Without it every pixel is
 * 0 or 255. Each way of anti-aliasing is checked where the profile has it:
 * multisampled renderbuffers (es2, es3), supersampling (es1 by default; es2
 * and es3 forced, standing in for an ES 2.0 driver without a blit), 4 and
 * 16 samples. */
#include "dgtest.h"
#include "core/context_internal.h" /* dgi_antialias_force_supersample */

#include <math.h>
#include <stdio.h>
#include <string.h>

#define W 64
#define H 64

typedef struct poly {
    int n;
    float x[4], y[4]; /* counter-clockwise, window pixels (y up) */
} poly;

static poly g_polys[2];

static void make_polys(void) {
    /* square of half-size 17 turned by 0.35 rad about (33.3, 35.1) */
    poly *s = &g_polys[0];
    s->n = 4;
    for (int i = 0; i < 4; ++i) {
        float a = 0.35f + (float)i * DG_PI / 2;
        s->x[i] = 33.3f + 17.0f * sqrtf(2.0f) * cosf(a + DG_PI / 4);
        s->y[i] = 35.1f + 17.0f * sqrtf(2.0f) * sinf(a + DG_PI / 4);
    }
    /* a thin sliver along the bottom: 1 to 4 pixels tall */
    poly *t = &g_polys[1];
    t->n = 3;
    t->x[0] = 3.2f, t->y[0] = 2.3f;
    t->x[1] = 61.1f, t->y[1] = 4.9f;
    t->x[2] = 4.1f, t->y[2] = 6.6f;
}

/* Area of the pixel square [px,px+1]x[py,py+1] inside convex polygon p. */
static double clipped_area(const poly *p, int px, int py) {
    double vx[16] = {px, px + 1, px + 1, px}, vy[16] = {py, py, py + 1, py + 1};
    int n = 4;
    for (int e = 0; e < p->n && n > 0; ++e) {
        double ax = p->x[e], ay = p->y[e], bx = p->x[(e + 1) % p->n], by = p->y[(e + 1) % p->n];
        double ox[16], oy[16];
        int m = 0;
        for (int i = 0; i < n; ++i) {
            int j = (i + 1) % n;
            /* inside: left of the edge a->b (counter-clockwise polygon) */
            double si = (bx - ax) * (vy[i] - ay) - (by - ay) * (vx[i] - ax);
            double sj = (bx - ax) * (vy[j] - ay) - (by - ay) * (vx[j] - ax);
            if (si >= 0) ox[m] = vx[i], oy[m] = vy[i], ++m;
            if ((si >= 0) != (sj >= 0)) {
                double t = si / (si - sj);
                ox[m] = vx[i] + t * (vx[j] - vx[i]);
                oy[m] = vy[i] + t * (vy[j] - vy[i]);
                ++m;
            }
        }
        n = m;
        memcpy(vx, ox, sizeof(double) * (size_t)m);
        memcpy(vy, oy, sizeof(double) * (size_t)m);
    }
    double a = 0;
    for (int i = 0; i < n; ++i) a += vx[i] * vy[(i + 1) % n] - vx[(i + 1) % n] * vy[i];
    return fabs(a) * 0.5;
}

static double coverage(int px, int py) { return clipped_area(&g_polys[0], px, py) + clipped_area(&g_polys[1], px, py); }

static dg_mesh *make_mesh(dg_context *ctx) {
    dg_vertex v[7];
    uint32_t idx[9] = {0, 1, 2, 0, 2, 3, 4, 5, 6};
    memset(v, 0, sizeof v);
    int k = 0;
    for (int p = 0; p < 2; ++p)
        for (int i = 0; i < g_polys[p].n; ++i, ++k) {
            v[k].position[0] = g_polys[p].x[i];
            v[k].position[1] = g_polys[p].y[i];
            v[k].normal[2] = 1;
        }
    dg_mesh_data md = {.vertices = v, .vertex_count = 7, .indices = idx, .index_count = 9};
    dg_mesh *mesh = NULL;
    DGT_CHECK_OK(dg_mesh_create(ctx, &md, &mesh));
    return mesh;
}

/* White (emission only) polygons on black into the bound framebuffer. */
static void draw(dg_context *ctx, const dg_mesh *mesh) {
    dg_clear(ctx, 0, 0, 0, 1);
    DGT_CHECK_OK(dg_set_camera(ctx, dg_mat4_identity(), dg_mat4_ortho(0, W, 0, H, -1, 1)));
    dg_light light;
    memset(&light, 0, sizeof light);
    light.direction = dg_v3(0, 0, -1);
    DGT_CHECK_OK(dg_set_light(ctx, &light)); /* colour and ambient zero: emission alone */
    dg_material m = dg_material_default();
    m.diffuse = dg_v4(0, 0, 0, 1);
    m.emission = dg_v3(1, 1, 1);
    DGT_CHECK_OK(dg_draw(ctx, &(dg_draw_desc){.mesh = mesh, .material = &m}));
}

typedef struct stats {
    int edge, partial;      /* pixels with 0 < area < 1; of those, read neither 0 nor 255 */
    double max_err, mean_err; /* |read - area| over edge pixels */
    int inside_bad, outside_bad, binary_bad;
} stats;

static stats measure(const dg_image *img) {
    stats s;
    memset(&s, 0, sizeof s);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            float px[4];
            dgt_pixel(img, x, H - 1 - y, px); /* image rows run top to bottom */
            double a = coverage(x, y), v = px[0];
            uint8_t raw = (uint8_t)lrintf(px[0] * 255.0f);
            if (raw != 0 && raw != 255) ++s.binary_bad;
            if (a >= 1.0 - 1e-9) {
                if (raw != 255) ++s.inside_bad;
            } else if (a <= 1e-9) {
                if (raw != 0) ++s.outside_bad;
            } else {
                ++s.edge;
                if (raw != 0 && raw != 255) ++s.partial;
                double e = fabs(v - a);
                s.mean_err += e;
                if (e > s.max_err) s.max_err = e;
            }
        }
    if (s.edge) s.mean_err /= s.edge;
    return s;
}

static void report(const char *what, const stats *s) {
    printf("%s %s: %d edge pixels, %d partial, |coverage - exact area| max %.3f mean %.3f; inside wrong %d, outside wrong %d\n",
           dgt_profile_name() ? dgt_profile_name() : "es3", what, s->edge, s->partial, s->max_err, s->mean_err,
           s->inside_bad, s->outside_bad);
}

/* Tolerances, for 4 samples: a pixel's coverage is quantised to quarters
 * and its samples sit at fixed points, so one pixel may be off by a quarter
 * or a little more where an edge passes between samples (measured max
 * 0.251 on llvmpipe, es2 and es3); the mean over the edge pixels is what
 * anti-aliasing buys (measured 0.074, against 0.218 without AA, whose max
 * is 0.506). */
#define AA_MAX_ERR 0.30
#define AA_MEAN_ERR 0.10
#define OFF_MEAN_ERR_MIN 0.15
/* Supersampling: 2x2 samples on a regular grid, so coverage is in quarters
 * as well (measured max 0.243, mean 0.077: within the bounds above); at 4x4
 * in sixteenths (measured max 0.131, mean 0.031). The same on es1, es2 and
 * es3 (llvmpipe). */
#define SS16_MAX_ERR 0.15
#define SS16_MEAN_ERR 0.04

static void check_aa_within(const stats *s, double max_err, double mean_err) {
    DGT_CHECK(s->edge > 100);
    DGT_CHECK_MSG(s->inside_bad == 0, "%d fully covered pixels are not 255", s->inside_bad);
    DGT_CHECK_MSG(s->outside_bad == 0, "%d uncovered pixels are not 0", s->outside_bad);
    DGT_CHECK_MSG(s->partial * 2 > s->edge, "only %d of %d edge pixels have partial coverage", s->partial, s->edge);
    DGT_CHECK_MSG(s->max_err <= max_err, "max coverage error %.3f > %.2f", s->max_err, max_err);
    DGT_CHECK_MSG(s->mean_err <= mean_err, "mean coverage error %.3f > %.2f", s->mean_err, mean_err);
}

static void check_aa(const stats *s) { check_aa_within(s, AA_MAX_ERR, AA_MEAN_ERR); }

/* A supersampled default framebuffer of `samples` (4 or 16): the caller
 * sees the real size everywhere (size, viewport-bound read-back, saved PNG)
 * and the resolved pixels carry the exact coverage. */
static void check_supersampled(int samples) {
    dg_context *ctx = dgt_context_samples(W, H, samples);
    if (!ctx) return;
    const dg_caps *c = dg_context_caps(ctx);
    DGT_CHECK_MSG(c->antialias == DG_ANTIALIAS_SUPERSAMPLE && c->samples == samples,
                  "supersampling asked for %d samples, got method %d with %d", samples, (int)c->antialias, c->samples);
    int w = 0, h = 0;
    dg_context_size(ctx, &w, &h);
    DGT_CHECK(w == W && h == H);
    dg_mesh *mesh = make_mesh(ctx);
    draw(ctx, mesh);
    dg_image img = dgt_read(ctx);
    stats s = measure(&img);
    char what[64];
    snprintf(what, sizeof what, "supersampled, samples %d", samples);
    report(what, &s);
    if (samples == 16) check_aa_within(&s, SS16_MAX_ERR, SS16_MEAN_ERR);
    else check_aa(&s);
    /* a sub-rectangle reads the same resolved pixels; past the real size is refused */
    dg_image part;
    DGT_CHECK_OK(dg_read_pixels(ctx, 10, 20, 30, 9, &part));
    bool same = part.width == 30 && part.height == 9;
    for (int y = 0; same && y < 9; ++y)
        same = !memcmp(part.pixels + (size_t)y * 30 * 4, img.pixels + ((size_t)(H - 20 - 9 + y) * W + 10) * 4, 30 * 4);
    DGT_CHECK_MSG(same, "a sub-rectangle read differs from the whole read");
    dg_image_free(&part);
    DGT_CHECK_ERR(dg_read_pixels(ctx, 0, 0, W + 1, H, &part), DG_ERR_INVALID_ARGUMENT);
    float px[4] = {0};
    DGT_CHECK_OK(dg_read_pixels_float(ctx, 33, 35, 1, 1, px)); /* the square's centre */
    DGT_CHECK(px[0] == 1.0f && px[3] == 1.0f);
    dg_image_free(&img);
    /* after a context loss the restored context supersamples again */
    dg_context_notify_lost(ctx);
    DGT_CHECK_OK(dg_context_restore(ctx));
    c = dg_context_caps(ctx);
    DGT_CHECK(c->antialias == DG_ANTIALIAS_SUPERSAMPLE && c->samples == samples);
    dg_context_bind_default(ctx);
    draw(ctx, mesh);
    img = dgt_read(ctx);
    stats again = measure(&img);
    DGT_CHECK_MSG(again.edge == s.edge && fabs(again.mean_err - s.mean_err) < 1e-9,
                  "restored: mean coverage error %.3f, before the loss %.3f", again.mean_err, s.mean_err);
    dg_image_free(&img);
    dg_mesh_destroy(mesh);
    DGT_CHECK_OK(dg_context_check_gl(ctx, "supersampled"));
    dg_context_destroy(ctx);
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    make_polys();

    /* anti-aliasing off: every pixel is 0 or 1, and the mean error is large */
    dg_context *off = dgt_context_samples(W, H, 1);
    if (!off) return dgt_end();
    DGT_CHECK(dg_context_caps(off)->samples == 1);
    dg_mesh *mesh = make_mesh(off);
    draw(off, mesh);
    dg_image img = dgt_read(off);
    stats s = measure(&img);
    report("samples 1", &s);
    DGT_CHECK_MSG(s.binary_bad == 0, "%d pixels neither 0 nor 255 without anti-aliasing", s.binary_bad);
    DGT_CHECK(s.mean_err >= OFF_MEAN_ERR_MIN);
    dg_image_free(&img);
    dg_mesh_destroy(mesh);

    /* bad sample counts are refused and the context stays usable */
    dg_context_desc bad = {.profile = dgt_profile(), .width = 8, .height = 8, .samples = -1};
    dg_context *none = NULL;
    DGT_CHECK_ERR(dg_context_create(&bad, &none), DG_ERR_INVALID_ARGUMENT);
    bad.samples = 17;
    DGT_CHECK_ERR(dg_context_create(&bad, &none), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK(none == NULL);
    dg_render_target *rt = NULL;
    DGT_CHECK_ERR(dg_render_target_create(off, &(dg_render_target_desc){.width = 8, .height = 8, .samples = -2}, &rt),
                  DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK(rt == NULL);
    dg_clear(off, 0, 0, 0, 1);
    DGT_CHECK_OK(dg_context_check_gl(off, "after refused samples"));
    dg_context_destroy(off);

    /* the default framebuffer with 4 samples (the library's default, samples 0) */
    dg_context *ctx = dgt_context_samples(W, H, 0);
    if (!ctx) return dgt_end();
    const dg_caps *c = dg_context_caps(ctx);
    printf("%s: default framebuffer samples %d (via %s), render-target max samples %d\n",
           dg_profile_name(dg_context_profile(ctx)), c->samples, dg_context_platform_name(ctx), c->max_samples);
    /* ES 2/3 multisample their default FBO; headless ES 1.1 through a
     * pbuffer config that works, which this Mesa lacks: it supersamples */
    bool es1 = dg_context_profile(ctx) == DG_PROFILE_ES1;
    DGT_CHECK_MSG(c->samples == 4, "default samples %d, expected 4", c->samples);
    DGT_CHECK(c->antialias == (es1 ? DG_ANTIALIAS_SUPERSAMPLE : DG_ANTIALIAS_MULTISAMPLE));
    mesh = make_mesh(ctx);
    draw(ctx, mesh);
    img = dgt_read(ctx);
    s = measure(&img);
    report(es1 ? "default framebuffer, samples 4 (supersampled)" : "default framebuffer, samples 4", &s);
    dgt_save(&img, "antialias");
    check_aa(&s);
    dg_image_free(&img);
    /* dg_save_framebuffer_png reads the same resolved image */
    char path[4096];
    snprintf(path, sizeof path, "%s/antialias_saved.%s.png", dgt_out_dir(), dg_profile_name(dg_context_profile(ctx)));
    DGT_CHECK_OK(dg_save_framebuffer_png(ctx, path));
    dg_image saved;
    DGT_CHECK_OK(dg_image_load(path, 4, &saved));
    img = dgt_read(ctx);
    DGT_CHECK(saved.width == W && saved.height == H &&
              !memcmp(saved.pixels, img.pixels, (size_t)W * H * 4));
    dg_image_free(&saved);
    dg_image_free(&img);

    /* a multisampled render target: ES 3 only; elsewhere it is made single-sampled */
    /* Supersampled, the texture drawn over the default framebuffer below is
     * magnified 2x in its own pixels: linear filtering would blur it (1/8,
     * 3/4, 1/8 across each texel edge), nearest keeps every texel whole. */
    dg_filter filter = c->antialias == DG_ANTIALIAS_SUPERSAMPLE ? DG_FILTER_NEAREST : DG_FILTER_LINEAR;
    DGT_CHECK_OK(dg_render_target_create(
        ctx, &(dg_render_target_desc){.width = W, .height = H, .samples = 4, .filter = filter}, &rt));
    if (rt) {
        DGT_CHECK(dg_render_target_samples(rt) == (c->es3 ? 4 : 1));
        DGT_CHECK_OK(dg_render_target_bind(rt));
        draw(ctx, mesh);
        img = dgt_read(ctx); /* resolved read of the bound target */
        s = measure(&img);
        report("render target", &s);
        if (c->es3) check_aa(&s);
        else DGT_CHECK(s.binary_bad == 0);
        dg_image_free(&img);
        /* unbinding resolves into the texture: draw it over the default framebuffer and compare */
        DGT_CHECK_OK(dg_context_bind_default(ctx));
        dg_clear(ctx, 0, 0, 0, 1);
        const float white[4] = {1, 1, 1, 1};
        DGT_CHECK_OK(dg_draw_texture_rect(ctx, dg_render_target_texture(rt), -1, -1, 1, 1, white, DG_BLEND_NONE));
        dg_image tex_img = dgt_read(ctx);
        stats st = measure(&tex_img);
        report("render target texture", &st);
        DGT_CHECK_MSG(st.inside_bad == 0 && st.outside_bad == 0 && fabs(st.mean_err - s.mean_err) < 0.02,
                      "texture of the target differs from its read-back (mean err %.3f vs %.3f)", st.mean_err, s.mean_err);
        dg_image_free(&tex_img);
        dg_render_target_destroy(rt);
    }
    DGT_CHECK_OK(dg_context_check_gl(ctx, "end"));
    dg_mesh_destroy(mesh);
    dg_context_destroy(ctx);

    /* supersampling: ES 1.1's own way (4 samples above), forced on ES 2/3 */
    if (!es1) dgi_antialias_force_supersample = true;
    if (!es1) check_supersampled(4);
    check_supersampled(16);
    dgi_antialias_force_supersample = false;
    return dgt_end();
}
