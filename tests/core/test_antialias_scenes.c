/* Anti-aliasing leaves every effect's picture as it is away from edges:
 * gallery scenes that exercise the effects (stencil shadows, shadow maps,
 * render targets bound and unbound for a dynamic cube map, the projector,
 * bump mapping, billboards, fluid passes, a smoke volume) rendered with
 * samples 1 and with samples 4: supersampled on es1, supersampled by force
 * on es2 (as an ES 2.0 driver without a blit would), multisampled on es3.
 *
 * "Away from edges": pixels whose 3x3 neighbourhood in the samples-1 image
 * is flat (every neighbour within FLAT of the centre in every channel). A
 * straight edge crossing a pixel separates two of the nine pixel centres
 * around it, so no edge pixel is flat, and there anti-aliasing only
 * averages samples of a smooth surface. There the two images must agree
 * within INTERIOR_MAX per channel with a mean difference under
 * INTERIOR_MEAN, over at least MIN_FLAT of the image (so the check
 * cannot pass by finding nothing flat). A pass that lost track of the
 * supersampled framebuffer's size (a viewport, scissor or rectangle in the
 * wrong pixels) draws in the wrong place and fails by far. Edge pixels must
 * differ somewhere, or the anti-aliased context did not anti-alias. Last,
 * billboards sized in pixels keep their size in the caller's pixels. */
#include "dgtest.h"
#include "core/context_internal.h" /* dgi_antialias_force_supersample */
#include "scene.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define W 160
#define H 120
#define FLAT 3            /* of 255: neighbours this close count as flat */
#define INTERIOR_MAX 24   /* of 255: measured 18 at one multisampled shadow-map pixel (es3), at most 9 elsewhere */
#define INTERIOR_MEAN 1.0 /* of 255                                      */
#define MIN_FLAT 0.20     /* of the image's pixels (measured 25% to 94%) */

static const struct {
    const char *name;
    bool edges; /* has hard edges for anti-aliasing to change (a smoke volume has none) */
} k_scenes[] = {{"shadow_planar_floor", true}, {"shadow_map", true},      {"envmap_dynamic_cube", true},
                {"projector_room", true},      {"bump_wall", true},       {"billboards", true},
                {"fluid2d_suzanne", true},     {"volume_smoke_rotating", false}};

/* Render scene s (one frame, as the gallery's stills) on a new context with `samples`. */
static dg_image render(const dgs_scene *s, int samples) {
    dg_image img;
    memset(&img, 0, sizeof img);
    dg_context *ctx = dgt_context_samples(W, H, samples);
    if (!ctx) return img;
    dgs_params p;
    memset(&p, 0, sizeof p);
    p.width = W;
    p.height = H;
    p.frame_count = 1;
    p.dt = 1.0f / 30;
    void *state = calloc(1, s->state_size ? s->state_size : 1);
    dg_context_bind_default(ctx);
    DGT_CHECK_OK(s->init(ctx, state, &p));
    dg_context_bind_default(ctx);
    DGT_CHECK_OK(s->frame(ctx, state, &p));
    dg_context_bind_default(ctx);
    img = dgt_read(ctx);
    if (s->destroy) s->destroy(ctx, state);
    free(state);
    DGT_CHECK_OK(dg_context_check_gl(ctx, s->name));
    dg_context_destroy(ctx);
    return img;
}

static int channel(const dg_image *img, int x, int y, int k) { return dg_image_at(img, x, y)[k]; }

static bool flat(const dg_image *img, int x, int y) {
    for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
            for (int k = 0; k < 3; ++k)
                if (abs(channel(img, x + dx, y + dy, k) - channel(img, x, y, k)) > FLAT) return false;
    return true;
}

static void compare(const char *scene, bool edges, const char *how, const dg_image *off, const dg_image *aa) {
    DGT_CHECK(off->width == W && off->height == H && aa->width == W && aa->height == H);
    if (!off->pixels || !aa->pixels || off->width != W || aa->width != W) return;
    int nflat = 0, worst = 0, edge_diff = 0;
    double sum = 0;
    for (int y = 1; y < H - 1; ++y)
        for (int x = 1; x < W - 1; ++x) {
            int d = 0;
            for (int k = 0; k < 3; ++k) {
                int e = abs(channel(off, x, y, k) - channel(aa, x, y, k));
                if (e > d) d = e;
            }
            if (!flat(off, x, y)) {
                if (d > 16) ++edge_diff;
                continue;
            }
            ++nflat;
            sum += d;
            if (d > worst) worst = d;
        }
    double mean = nflat ? sum / nflat : 0;
    printf("%s %s %s: %d flat pixels (%.0f%%), |samples 4 - samples 1| max %d mean %.3f; %d edge pixels differ by > 16\n",
           dgt_profile_name() ? dgt_profile_name() : "es3", scene, how, nflat, 100.0 * nflat / (W * H), worst, mean,
           edge_diff);
    DGT_CHECK_MSG(nflat >= MIN_FLAT * W * H, "%s: only %d flat pixels", scene, nflat);
    DGT_CHECK_MSG(worst <= INTERIOR_MAX, "%s %s: a flat pixel differs by %d > %d", scene, how, worst, INTERIOR_MAX);
    DGT_CHECK_MSG(mean <= INTERIOR_MEAN, "%s %s: flat pixels differ by %.3f on average > %.1f", scene, how, mean,
                  INTERIOR_MEAN);
    if (edges) DGT_CHECK_MSG(edge_diff > 0, "%s %s: no edge pixel changed: not anti-aliased", scene, how);
}

/* Billboards sized in pixels are the caller's pixels: a 20 x 12 px white
 * rectangle (world position at the centre of the view, black background)
 * covers 240 pixels' worth of white with anti-aliasing or without. */
static void check_pixel_billboard(int samples) { /* measured 240.00 and 240.12 supersampled */
    dg_context *ctx = dgt_context_samples(W, H, samples);
    if (!ctx) return;
    DGT_CHECK_OK(dg_set_camera_look_at(ctx, dg_v3(0, 0, 5), dg_v3(0, 0, 0), dg_v3(0, 1, 0), 50, (float)W / H, 0.1f, 50));
    dg_billboard_batch_desc bd;
    memset(&bd, 0, sizeof bd);
    bd.style.size_in_pixels = true;
    bd.capacity = 1;
    dg_billboard_batch *b = NULL;
    DGT_CHECK_OK(dg_billboard_batch_create(ctx, &bd, &b));
    dg_vec3 pos = dg_v3(0.1f, 0.05f, 0);
    dg_billboard_data d;
    memset(&d, 0, sizeof d);
    d.positions = &pos;
    d.size = (dg_vec2){20, 12};
    DGT_CHECK_OK(dg_billboard_batch_set(b, 1, &d));
    dg_clear(ctx, 0, 0, 0, 1);
    DGT_CHECK_OK(dg_billboard_batch_draw(b, NULL));
    dg_image img = dgt_read(ctx);
    double white = 0;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) white += dg_image_at(&img, x, y)[0] / 255.0;
    printf("%s pixel billboard, samples %d (%s): %.2f pixels of white, 240 expected\n",
           dgt_profile_name() ? dgt_profile_name() : "es3", samples,
           dg_context_caps(ctx)->antialias == DG_ANTIALIAS_SUPERSAMPLE ? "supersampled" : "not supersampled", white);
    /* Multisampled point sprites (es2, es3) are not what this checks: on
     * llvmpipe they cover 234.02 pixels' worth, with or without this
     * change; supersampled batches draw quads. */
    if (dg_context_caps(ctx)->antialias != DG_ANTIALIAS_MULTISAMPLE)
        DGT_CHECK_MSG(fabs(white - 240.0) < 1.0, "a 20 x 12 px billboard covers %.2f pixels", white);
    dg_image_free(&img);
    dg_billboard_batch_destroy(b);
    dg_context_destroy(ctx);
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    dgs_register_all();
    dg_profile profile = dgt_profile();
    for (size_t i = 0; i < sizeof k_scenes / sizeof k_scenes[0]; ++i) {
        const dgs_scene *s = dgs_find(k_scenes[i].name);
        DGT_CHECK_MSG(s != NULL, "scene %s not registered", k_scenes[i].name);
        bool edges = k_scenes[i].edges;
        if (!s || !(s->profiles & dgs_profile_bit(profile))) continue;
        /* es2: the supersampled path only (es3 runs the same multisampling) */
        dgi_antialias_force_supersample = profile == DG_PROFILE_ES2;
        dg_image off = render(s, 1);
        dg_image aa = render(s, 4);
        dgi_antialias_force_supersample = false;
        compare(s->name, edges, profile == DG_PROFILE_ES3 ? "multisampled" : "supersampled", &off, &aa);
        dg_image_free(&aa);
        dg_image_free(&off);
    }
    check_pixel_billboard(1);
    check_pixel_billboard(4);
    dgi_antialias_force_supersample = true;
    check_pixel_billboard(4);
    dgi_antialias_force_supersample = false;
    return dgt_end();
}
