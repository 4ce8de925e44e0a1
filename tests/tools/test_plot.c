/* The benchmark's plots: bars and lines land where their values put them.
 * A bar chart is drawn with known values on a log and on a linear axis,
 * read back, and each bar's colour and height are checked: the height
 * ratios must follow the values (log: the ratio of the logarithms above
 * the axis floor). */
#include "bench.h"
#include "dgtest.h"

#include <dmgl/dmgl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const unsigned char k_blue[3] = {31, 119, 180}, k_orange[3] = {255, 127, 14};

static bool is_rgb(const dg_image *im, int x, int y, const unsigned char c[3]) {
    const uint8_t *p = im->pixels + ((size_t)y * (size_t)im->width + (size_t)x) * 3;
    return p[0] == c[0] && p[1] == c[1] && p[2] == c[2];
}

/* Height in pixels of the run of colour c in column x, and its lowest row. */
static int bar_height(const dg_image *im, int x, const unsigned char c[3], int *bottom) {
    int n = 0;
    *bottom = -1;
    for (int y = 0; y < im->height; ++y)
        if (is_rgb(im, x, y, c)) {
            ++n;
            *bottom = y;
        }
    return n;
}

/* The bars' common bottom row: the lowest row holding colour c. */
static int lowest_row(const dg_image *im, const unsigned char c[3]) {
    for (int y = im->height - 1; y >= 0; --y)
        for (int x = 0; x < im->width; ++x)
            if (is_rgb(im, x, y, c)) return y;
    return -1;
}

/* Runs of colour c along row y, left to right: the centre of each bar (the
 * legend's swatches sit higher, away from the bars' bottom row). */
static int bar_centres(const dg_image *im, int y, const unsigned char c[3], int *out, int max) {
    int n = 0, run = -1;
    for (int x = 0; x <= im->width; ++x) {
        bool in = x < im->width && y >= 0 && is_rgb(im, x, y, c);
        if (in && run < 0) run = x;
        if (!in && run >= 0) {
            if (n < max) out[n] = (run + x - 1) / 2;
            ++n;
            run = -1;
        }
    }
    return n;
}

static void check_bars(const char *dir, bool log_y) {
    const double a[3] = {10, 100, 1000}, b[3] = {30, 300, 500};
    const char *labels[3] = {"first case", "second", "a rather long third case name"};
    dgb_series s[2] = {{"series a", NULL, a, 3}, {"series b", NULL, b, 3}};
    dgb_plot_desc d;
    memset(&d, 0, sizeof d);
    d.title = "bars";
    d.bars = true;
    d.log_y = log_y;
    d.bar_labels = labels;
    char path[1024];
    snprintf(path, sizeof path, "%s/bars_%s.png", dir, log_y ? "log" : "linear");
    DGT_CHECK_OK(dgb_plot_png(path, &d, s, 2));
    dg_image im;
    dg_result loaded = dg_image_load(path, 3, &im);
    DGT_CHECK_MSG(loaded == DG_OK, "%s: cannot read it back", path);
    if (loaded != DG_OK) return;
    int ca[4], cb[4];
    int base = lowest_row(&im, k_blue);
    int na = bar_centres(&im, base, k_blue, ca, 4), nb = bar_centres(&im, base, k_orange, cb, 4);
    DGT_CHECK_MSG(na == 3 && nb == 3, "%s: %d blue and %d orange bars (3 each expected)", path, na, nb);
    if (na == 3 && nb == 3) {
        int ha[3], hb[3], bottom[6];
        for (int i = 0; i < 3; ++i) {
            ha[i] = bar_height(&im, ca[i], k_blue, &bottom[i]);
            hb[i] = bar_height(&im, cb[i], k_orange, &bottom[3 + i]);
        }
        for (int i = 1; i < 6; ++i) DGT_CHECK_MSG(abs(bottom[i] - bottom[0]) <= 1, "bars share one baseline");
        /* heights against values: linear from 0; log from the decade below the smallest (10 -> 1) */
        const double floor_v = log_y ? 1.0 : 0.0;
        double unit = log_y ? ha[2] / (log10(a[2]) - log10(floor_v)) : ha[2] / a[2];
        for (int i = 0; i < 3; ++i) {
            double ea = log_y ? unit * (log10(a[i]) - log10(floor_v)) : unit * a[i];
            double eb = log_y ? unit * (log10(b[i]) - log10(floor_v)) : unit * b[i];
            DGT_CHECK_MSG(fabs(ha[i] - ea) <= 2 && fabs(hb[i] - eb) <= 2,
                          "%s bar %d: heights %d, %d px, expected %.1f, %.1f", path, i, ha[i], hb[i], ea, eb);
        }
        DGT_CHECK(ha[0] > 2); /* the smallest bar is visible */
    }
    dg_image_free(&im);
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    const char *dir = dgt_out_dir();
    check_bars(dir, true);
    check_bars(dir, false);
    /* bad input: nothing to draw, or no path */
    dgb_plot_desc d;
    memset(&d, 0, sizeof d);
    DGT_CHECK(dgb_plot_png(NULL, &d, NULL, 0) != DG_OK);
    return dgt_end();
}
