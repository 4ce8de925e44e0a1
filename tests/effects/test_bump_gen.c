/* Normal-map generation (dgGenBump) on the CPU: every texel against an
 * independent finite-difference evaluation of the height map, edge modes,
 * sign conventions, the float and image entry points, and bad input. */
#include "dgtest.h"

#include "dmgl/effect_bump.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* The documented encoding: c = round(128 + 127 n). */
static int enc(double v) {
    double c = floor(128.0 + 127.0 * v + 0.5);
    return c < 0 ? 0 : c > 255 ? 255 : (int)c;
}

/* Height at (x, y) with the edge rule applied by the reader: wrap indexes
 * modulo the size, clamp is handled by the caller's difference choice. */
static double hat(const float *h, int w, int ht, int x, int y) {
    x = ((x % w) + w) % w;
    y = ((y % ht) + ht) % ht;
    return h[(size_t)y * (size_t)w + (size_t)x];
}

/* d/dx (axis 0) or d/dy (axis 1) in texel units, as effect_bump.h defines. */
static double deriv(const float *h, int w, int ht, int x, int y, int axis, bool clamp) {
    int n = axis == 0 ? w : ht, i = axis == 0 ? x : y;
    int dx = axis == 0, dy = axis == 1;
    if (n == 1) return 0;
    if (clamp && i == 0) return hat(h, w, ht, x + dx, y + dy) - hat(h, w, ht, x, y);
    if (clamp && i == n - 1) return hat(h, w, ht, x, y) - hat(h, w, ht, x - dx, y - dy);
    return 0.5 * (hat(h, w, ht, x + dx, y + dy) - hat(h, w, ht, x - dx, y - dy));
}

static void expected_normal(const float *h, int w, int ht, int x, int y, double s, bool clamp, double n[3]) {
    double gx = -s * deriv(h, w, ht, x, y, 0, clamp), gy = s * deriv(h, w, ht, x, y, 1, clamp);
    double l = sqrt(gx * gx + gy * gy + 1.0);
    n[0] = gx / l;
    n[1] = gy / l;
    n[2] = 1.0 / l;
}

/* Largest byte difference between the map and the finite-difference
 * expectation over all texels. */
static int max_error(const dg_image *img, const float *h, int w, int ht, double s, bool clamp) {
    int worst = 0;
    for (int y = 0; y < ht; ++y)
        for (int x = 0; x < w; ++x) {
            double n[3];
            expected_normal(h, w, ht, x, y, s, clamp, n);
            const uint8_t *p = dg_image_at(img, x, y);
            for (int k = 0; k < 3; ++k) {
                int e = abs((int)p[k] - enc(n[k]));
                if (e > worst) worst = e;
            }
        }
    return worst;
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);

    /* 1. A noise height map (non-square), both edge modes, several strengths:
     * every texel within 1 of the expected byte (float rounding at .5). */
    dg_image noise;
    DGT_CHECK_OK(dg_image_noise(48, 40, 3, 1234u, &noise));
    float *h = calloc((size_t)48 * 40, sizeof *h);
    for (int i = 0; i < 48 * 40; ++i) h[i] = noise.pixels[i] / 255.0f;
    const float strengths[] = {1.0f, 3.5f, -2.0f, 20.0f};
    for (int e = 0; e < 2; ++e)
        for (int si = 0; si < 4; ++si) {
            dg_bump_gen_desc gd;
            memset(&gd, 0, sizeof gd);
            gd.strength = strengths[si];
            gd.edge = e ? DG_BUMP_EDGE_CLAMP : DG_BUMP_EDGE_WRAP;
            dg_image nm;
            DGT_CHECK_OK(dg_bump_normal_map(&noise, &gd, &nm));
            DGT_CHECK(nm.width == 48 && nm.height == 40 && nm.channels == 3);
            int err = max_error(&nm, h, 48, 40, strengths[si], e == 1);
            DGT_CHECK_MSG(err <= 1, "noise, edge %d, strength %g: max byte error %d (tol 1)", e, strengths[si], err);
            /* The float entry point with h = grey/255 gives the same bytes. */
            dg_image nf;
            DGT_CHECK_OK(dg_bump_normal_map_from_heights(h, 48, 40, &gd, &nf));
            dg_image_diff df;
            DGT_CHECK_OK(dg_image_compare(&nm, &nf, 0, &df, NULL));
            DGT_CHECK_MSG(df.max_abs == 0, "image vs float entry point differ by %d", df.max_abs);
            dg_image_free(&nf);
            dg_image_free(&nm);
        }
    /* Default strength (0) is 1. */
    {
        dg_image a, b;
        dg_bump_gen_desc one = {1.0f, DG_BUMP_EDGE_WRAP};
        DGT_CHECK_OK(dg_bump_normal_map(&noise, NULL, &a));
        DGT_CHECK_OK(dg_bump_normal_map(&noise, &one, &b));
        dg_image_diff df;
        DGT_CHECK_OK(dg_image_compare(&a, &b, 0, &df, NULL));
        DGT_CHECK(df.max_abs == 0);
        dg_image_free(&a);
        dg_image_free(&b);
    }
    free(h);
    dg_image_free(&noise);

    /* 2. Constant heights: every texel is the flat normal (128, 128, 255). */
    {
        dg_image flat;
        DGT_CHECK_OK(dg_image_alloc(16, 8, 1, &flat));
        memset(flat.pixels, 77, 16 * 8);
        dg_bump_gen_desc gd = {50.0f, DG_BUMP_EDGE_CLAMP};
        dg_image nm;
        DGT_CHECK_OK(dg_bump_normal_map(&flat, &gd, &nm));
        int bad = 0;
        for (int i = 0; i < 16 * 8; ++i)
            bad += nm.pixels[3 * i] != 128 || nm.pixels[3 * i + 1] != 128 || nm.pixels[3 * i + 2] != 255;
        DGT_CHECK_MSG(bad == 0, "%d texels of a constant map are not (128,128,255)", bad);
        float n[3];
        dg_bump_decode(nm.pixels, n);
        DGT_CHECK(n[0] == 0.0f && n[1] == 0.0f && n[2] == 1.0f);
        dg_image_free(&nm);
        dg_image_free(&flat);
    }

    /* 3. Sign conventions and slope: h = 0.1 x (rising to the right) and
     * h = 0.1 * (rows - 1 - y) (rising towards the top of the image, +v).
     * A surface rising along +u tilts its normal to -u; rising along +v,
     * to -v: n = normalize(-0.1 s, 0, 1) and normalize(0, -0.1 s, 1). */
    {
        enum { W = 8, HT = 6 };
        float rx[W * HT], ry[W * HT];
        for (int y = 0; y < HT; ++y)
            for (int x = 0; x < W; ++x) {
                rx[y * W + x] = 0.1f * x;
                ry[y * W + x] = 0.1f * (HT - 1 - y);
            }
        dg_bump_gen_desc gd = {2.0f, DG_BUMP_EDGE_CLAMP};
        dg_image a, b;
        DGT_CHECK_OK(dg_bump_normal_map_from_heights(rx, W, HT, &gd, &a));
        DGT_CHECK_OK(dg_bump_normal_map_from_heights(ry, W, HT, &gd, &b));
        double l = sqrt(0.2 * 0.2 + 1.0);
        /* clamp edges: one-sided differences keep the ramp's slope on the
         * border texels too, so every texel is the same */
        int bad = 0;
        for (int y = 0; y < HT; ++y)
            for (int x = 0; x < W; ++x) {
                const uint8_t *pa = dg_image_at(&a, x, y), *pb = dg_image_at(&b, x, y);
                bad += abs(pa[0] - enc(-0.2 / l)) > 0 || pa[1] != 128 || abs(pa[2] - enc(1 / l)) > 0;
                bad += pb[0] != 128 || abs(pb[1] - enc(-0.2 / l)) > 0 || abs(pb[2] - enc(1 / l)) > 0;
            }
        DGT_CHECK_MSG(bad == 0, "%d ramp texels off the analytic normal (clamp edges)", bad);
        DGT_CHECK(dg_image_at(&a, 3, 2)[0] < 128); /* tilted to -u */
        DGT_CHECK(dg_image_at(&b, 3, 2)[1] < 128); /* tilted to -v */
        dg_image_free(&a);
        dg_image_free(&b);

        /* 4. Wrap vs clamp on the x ramp: interior texels agree; at x = 0
         * wrap sees the far border as the left neighbour: dh/dx =
         * (h(1) - h(W-1)) / 2 = 0.1 (1 - 7) / 2 = -0.3 (a cliff), and at
         * x = W-1, (h(0) - h(W-2)) / 2 = -0.3 as well. */
        gd.edge = DG_BUMP_EDGE_WRAP;
        DGT_CHECK_OK(dg_bump_normal_map_from_heights(rx, W, HT, &gd, &a));
        double lw = sqrt(0.6 * 0.6 + 1.0);
        for (int y = 0; y < HT; ++y) {
            DGT_CHECK(abs(dg_image_at(&a, 0, y)[0] - enc(0.6 / lw)) == 0);
            DGT_CHECK(abs(dg_image_at(&a, W - 1, y)[0] - enc(0.6 / lw)) == 0);
            DGT_CHECK(abs(dg_image_at(&a, 3, y)[0] - enc(-0.2 / l)) == 0);
        }
        dg_image_free(&a);
    }

    /* A periodic height map, h = 0.5 + 0.5 cos(2 pi x / W): at x = 0 (a
     * crest) wrap sees both neighbours of the crest and gives the true slope
     * 0, the flat normal; clamp takes the forward difference
     * h(1) - h(0) = 0.5 (cos(2 pi / W) - 1) there. Interior texels agree. */
    {
        enum { W = 32 };
        float hs[W * 2];
        for (int y = 0; y < 2; ++y)
            for (int x = 0; x < W; ++x) hs[y * W + x] = 0.5f + 0.5f * cosf(2.0f * DG_PI * x / W);
        const double s = 8.0;
        dg_bump_gen_desc gd = {(float)s, DG_BUMP_EDGE_WRAP};
        dg_image a, c;
        DGT_CHECK_OK(dg_bump_normal_map_from_heights(hs, W, 2, &gd, &a));
        gd.edge = DG_BUMP_EDGE_CLAMP;
        DGT_CHECK_OK(dg_bump_normal_map_from_heights(hs, W, 2, &gd, &c));
        DGT_CHECK(dg_image_at(&a, 0, 0)[0] == 128 && dg_image_at(&a, 0, 0)[2] == 255);
        double gc = s * 0.5 * (cos(2.0 * DG_PI / W) - 1.0);
        int want = enc(-gc / sqrt(gc * gc + 1));
        DGT_CHECK_MSG(abs(dg_image_at(&c, 0, 0)[0] - want) <= 1 && want >= 133, "clamp crest: %d, expected %d",
                      dg_image_at(&c, 0, 0)[0], want);
        /* a quarter period in, both modes use the central difference, which
         * matches the analytic slope -0.5 sin(pi / 2) 2 pi / W within 0.7% */
        double g = s * -0.5 * 2.0 * DG_PI / W;
        DGT_CHECK(abs(dg_image_at(&a, W / 4, 0)[0] - enc(-g / sqrt(g * g + 1))) <= 1);
        DGT_CHECK(dg_image_at(&a, W / 4, 1)[0] == dg_image_at(&c, W / 4, 1)[0]);
        dg_image_free(&a);
        dg_image_free(&c);
    }

    /* 5. RGB height maps use Rec. 709 luma: a pure green ramp equals a grey
     * ramp of 0.7152 times the values. */
    {
        dg_image rgb, grey;
        DGT_CHECK_OK(dg_image_alloc(8, 4, 3, &rgb));
        float lum[32];
        for (int i = 0; i < 32; ++i) {
            rgb.pixels[3 * i] = 0;
            rgb.pixels[3 * i + 1] = (uint8_t)(20 * (i % 8));
            rgb.pixels[3 * i + 2] = 0;
            lum[i] = 0.7152f * 20.0f * (i % 8) / 255.0f;
        }
        dg_bump_gen_desc gd = {10.0f, DG_BUMP_EDGE_CLAMP};
        DGT_CHECK_OK(dg_bump_normal_map(&rgb, &gd, &grey));
        dg_image f;
        DGT_CHECK_OK(dg_bump_normal_map_from_heights(lum, 8, 4, &gd, &f));
        dg_image_diff df;
        DGT_CHECK_OK(dg_image_compare(&grey, &f, 1, &df, NULL));
        DGT_CHECK_MSG(df.max_abs <= 1, "RGB height map vs its luma: %d", df.max_abs);
        dg_image_free(&f);
        dg_image_free(&grey);
        dg_image_free(&rgb);
    }

    /* 6. Bad input: errors, nothing allocated, out cleared. */
    {
        dg_image img, out;
        DGT_CHECK_OK(dg_image_alloc(4, 4, 1, &img));
        float hv[16] = {0};
        dg_bump_gen_desc nan_s = {NAN, DG_BUMP_EDGE_WRAP}, inf_s = {INFINITY, DG_BUMP_EDGE_WRAP};
        dg_bump_gen_desc bad_edge = {1.0f, (dg_bump_edge)7};
        DGT_CHECK_ERR(dg_bump_normal_map(NULL, NULL, &out), DG_ERR_INVALID_ARGUMENT);
        DGT_CHECK(out.pixels == NULL);
        DGT_CHECK_ERR(dg_bump_normal_map(&img, NULL, NULL), DG_ERR_INVALID_ARGUMENT);
        DGT_CHECK_ERR(dg_bump_normal_map(&img, &nan_s, &out), DG_ERR_INVALID_ARGUMENT);
        DGT_CHECK_ERR(dg_bump_normal_map(&img, &inf_s, &out), DG_ERR_INVALID_ARGUMENT);
        DGT_CHECK_ERR(dg_bump_normal_map(&img, &bad_edge, &out), DG_ERR_INVALID_ARGUMENT);
        dg_image zero = img;
        zero.width = 0;
        DGT_CHECK_ERR(dg_bump_normal_map(&zero, NULL, &out), DG_ERR_INVALID_ARGUMENT);
        zero = img;
        zero.pixels = NULL;
        DGT_CHECK_ERR(dg_bump_normal_map(&zero, NULL, &out), DG_ERR_INVALID_ARGUMENT);
        zero = img;
        zero.channels = 2;
        DGT_CHECK_ERR(dg_bump_normal_map(&zero, NULL, &out), DG_ERR_INVALID_ARGUMENT);
        DGT_CHECK_ERR(dg_bump_normal_map_from_heights(NULL, 4, 4, NULL, &out), DG_ERR_INVALID_ARGUMENT);
        DGT_CHECK_ERR(dg_bump_normal_map_from_heights(hv, 0, 4, NULL, &out), DG_ERR_INVALID_ARGUMENT);
        DGT_CHECK_ERR(dg_bump_normal_map_from_heights(hv, 4, -1, NULL, &out), DG_ERR_INVALID_ARGUMENT);
        DGT_CHECK_ERR(dg_bump_normal_map_from_heights(hv, 1 << 20, 1 << 20, NULL, &out), DG_ERR_INVALID_ARGUMENT);
        DGT_CHECK_ERR(dg_bump_normal_map_from_heights(hv, 4, 4, &nan_s, &out), DG_ERR_INVALID_ARGUMENT);
        hv[5] = NAN;
        DGT_CHECK_ERR(dg_bump_normal_map_from_heights(hv, 4, 4, NULL, &out), DG_ERR_INVALID_ARGUMENT);
        hv[5] = INFINITY;
        DGT_CHECK_ERR(dg_bump_normal_map_from_heights(hv, 4, 4, NULL, &out), DG_ERR_INVALID_ARGUMENT);
        DGT_CHECK(out.pixels == NULL);
        DGT_CHECK_ERR(dg_bump_normal_texture(NULL, &img, NULL, NULL), DG_ERR_INVALID_ARGUMENT);
        dg_texture *t = (dg_texture *)&img; /* must be cleared on failure */
        DGT_CHECK_ERR(dg_bump_normal_texture(NULL, &img, NULL, &t), DG_ERR_INVALID_ARGUMENT);
        DGT_CHECK(t == NULL);
        /* 1x1 maps are flat, not an error */
        DGT_CHECK_OK(dg_bump_normal_map_from_heights(hv, 1, 1, NULL, &out));
        DGT_CHECK(out.pixels && out.pixels[0] == 128 && out.pixels[1] == 128 && out.pixels[2] == 255);
        dg_image_free(&out);
        /* still usable after the errors */
        hv[5] = 0;
        DGT_CHECK_OK(dg_bump_normal_map_from_heights(hv, 4, 4, NULL, &out));
        dg_image_free(&out);
        dg_image_free(&img);
        dg_bump_decode(NULL, NULL); /* NULL-safe */
    }
    return dgt_end();
}
