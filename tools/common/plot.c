/* Small software plotter for the bench: line plots (linear or log axes)
 * and grouped bar charts, text by stb_easy_font, PNG by stb_image_write. */
#include "bench.h"

#include <float.h>
#include <math.h>
#include <stb_image_write.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wconversion"
#endif
#include <stb_easy_font.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

typedef struct canvas {
    int w, h;
    unsigned char *px;
} canvas;

static const unsigned char k_palette[8][3] = {{31, 119, 180}, {255, 127, 14}, {44, 160, 44},  {214, 39, 40},
                                              {148, 103, 189}, {140, 86, 75}, {227, 119, 194}, {127, 127, 127}};

static void put(canvas *c, int x, int y, const unsigned char rgb[3]) {
    if (x < 0 || y < 0 || x >= c->w || y >= c->h) return;
    memcpy(c->px + ((size_t)y * c->w + x) * 3, rgb, 3);
}

static void rect(canvas *c, int x0, int y0, int x1, int y1, const unsigned char rgb[3]) {
    if (x0 > x1) { int t = x0; x0 = x1; x1 = t; }
    if (y0 > y1) { int t = y0; y0 = y1; y1 = t; }
    for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) put(c, x, y, rgb);
}

static void line(canvas *c, double x0, double y0, double x1, double y1, const unsigned char rgb[3], int thick) {
    double dx = x1 - x0, dy = y1 - y0;
    int steps = (int)(fmax(fabs(dx), fabs(dy)) * 2) + 1;
    for (int i = 0; i <= steps; ++i) {
        double t = (double)i / steps;
        int x = (int)lround(x0 + dx * t), y = (int)lround(y0 + dy * t);
        rect(c, x - thick / 2, y - thick / 2, x + (thick - 1) / 2, y + (thick - 1) / 2, rgb);
    }
}

/* Text with its top-left at (x, y), scaled. */
static void text(canvas *c, int x, int y, const char *s, int scale, const unsigned char rgb[3]) {
    static char vb[60000];
    int quads = stb_easy_font_print(0, 0, (char *)s, NULL, vb, sizeof vb);
    for (int q = 0; q < quads; ++q) {
        const float *v = (const float *)(vb + q * 64);
        float qx0 = v[0], qy0 = v[1], qx1 = v[8], qy1 = v[9];
        rect(c, x + (int)(qx0 * scale), y + (int)(qy0 * scale), x + (int)(qx1 * scale) - 1, y + (int)(qy1 * scale) - 1, rgb);
    }
}
static int text_width(const char *s, int scale) { return stb_easy_font_width((char *)s) * scale; }

static void text_vertical(canvas *c, int x, int y, const char *s, int scale, const unsigned char rgb[3]) {
    /* draw rotated 90 degrees counter-clockwise, centred on y */
    int w = text_width(s, scale), h = 10 * scale;
    canvas tmp = {w + 2, h, calloc((size_t)(w + 2) * h * 3, 1)};
    if (!tmp.px) return;
    memset(tmp.px, 255, (size_t)(w + 2) * h * 3);
    text(&tmp, 0, 0, s, scale, rgb);
    for (int ty = 0; ty < h; ++ty)
        for (int tx = 0; tx < tmp.w; ++tx) {
            const unsigned char *p = tmp.px + ((size_t)ty * tmp.w + tx) * 3;
            if (p[0] != 255 || p[1] != 255 || p[2] != 255) put(c, x + ty, y + w / 2 - tx, p);
        }
    free(tmp.px);
}

static void nice_label(char *buf, size_t n, double v) {
    double a = fabs(v);
    if (a == 0) snprintf(buf, n, "0");
    else if (a >= 1e5 || a < 1e-3) snprintf(buf, n, "%.0e", v);
    else if (a >= 100) snprintf(buf, n, "%.0f", v);
    else if (a >= 1) snprintf(buf, n, "%.3g", v);
    else snprintf(buf, n, "%.2g", v);
}

dg_result dgb_plot_png(const char *path, const dgb_plot_desc *d, const dgb_series *series, int nseries) {
    if (!path || !d || !series || nseries <= 0) return DG_ERR_INVALID_ARGUMENT;
    canvas c = {d->width > 0 ? d->width : 800, d->height > 0 ? d->height : 500, NULL};
    c.px = malloc((size_t)c.w * c.h * 3);
    if (!c.px) return DG_ERR_OUT_OF_MEMORY;
    memset(c.px, 255, (size_t)c.w * c.h * 3);
    const unsigned char black[3] = {0, 0, 0}, grid[3] = {225, 225, 225}, grey[3] = {90, 90, 90};
    int left = 80, right = 20 + 0, top = 40, bottom = 70;
    int legend_w = 0;
    for (int s = 0; s < nseries; ++s) {
        int w = text_width(series[s].label ? series[s].label : "", 1) + 30;
        if (w > legend_w) legend_w = w;
    }
    right += legend_w;
    if (d->bars && d->bar_labels) /* room for labels turned upright */
        for (int s = 0; s < nseries; ++s)
            for (int i = 0; i < series[s].count; ++i)
                if (d->bar_labels[i] && text_width(d->bar_labels[i], 1) + 16 > bottom)
                    bottom = text_width(d->bar_labels[i], 1) + 16;
    int pw = c.w - left - right, ph = c.h - top - bottom;
    if (d->title) text(&c, left + (pw - text_width(d->title, 2)) / 2, 10, d->title, 2, black);

    double xmin = DBL_MAX, xmax = -DBL_MAX, ymin = DBL_MAX, ymax = -DBL_MAX;
    int maxcount = 0;
    for (int s = 0; s < nseries; ++s) {
        if (series[s].count > maxcount) maxcount = series[s].count;
        for (int i = 0; i < series[s].count; ++i) {
            double x = d->bars ? i : series[s].x[i], y = series[s].y[i];
            if (!isfinite(y) || (d->log_y && y <= 0) || (!d->bars && d->log_x && x <= 0)) continue;
            xmin = fmin(xmin, x); xmax = fmax(xmax, x);
            ymin = fmin(ymin, y); ymax = fmax(ymax, y);
        }
    }
    if (ymin > ymax) { ymin = 0; ymax = 1; xmin = 0; xmax = 1; }
    if (!d->log_y) ymin = fmin(ymin, 0.0); /* linear bars start at 0, log ones at the decade below */
    /* log bars start at the decade below the smallest value, so that a value on a decade still shows */
    if (d->log_y) { ymin = d->bars ? ceil(log10(ymin)) - 1.0 : floor(log10(ymin)); ymax = ceil(log10(ymax)); if (ymax <= ymin) ymax = ymin + 1; }
    else { ymax = ymax + (ymax - ymin) * 0.08; if (ymax <= ymin) ymax = ymin + 1; }
    if (!d->bars && d->log_x) { xmin = log10(xmin); xmax = log10(xmax); }
    if (xmax <= xmin) xmax = xmin + 1;

#define DGB_PX(x) (left + (int)lround(((x) - xmin) / (xmax - xmin) * pw))
#define DGB_PY(y) (top + ph - (int)lround(((y) - ymin) / (ymax - ymin) * ph))
    /* y grid and labels */
    int yticks = d->log_y ? (int)(ymax - ymin) : 5;
    for (int t = 0; t <= yticks; ++t) {
        double yv = ymin + (ymax - ymin) * t / yticks;
        int py = DGB_PY(yv);
        line(&c, left, py, left + pw, py, grid, 1);
        char lab[32];
        nice_label(lab, sizeof lab, d->log_y ? pow(10, yv) : yv);
        text(&c, left - 8 - text_width(lab, 1), py - 4, lab, 1, grey);
    }
    if (d->bars) {
        double slot = (double)pw / (maxcount > 0 ? maxcount : 1);
        double bw = slot * 0.8 / nseries;
        for (int i = 0; i < maxcount; ++i) {
            for (int s = 0; s < nseries; ++s) {
                if (i >= series[s].count || !isfinite(series[s].y[i])) continue;
                double yv = d->log_y ? log10(fmax(series[s].y[i], pow(10, ymin))) : series[s].y[i];
                int x0 = left + (int)(slot * i + slot * 0.1 + bw * s), x1 = x0 + (int)bw - 1;
                rect(&c, x0, DGB_PY(yv), x1, DGB_PY(d->log_y ? ymin : 0.0), k_palette[s % 8]);
            }
            if (d->bar_labels && d->bar_labels[i]) {
                const char *lab = d->bar_labels[i];
                int cx = left + (int)(slot * (i + 0.5));
                if (text_width(lab, 1) > slot) text_vertical(&c, cx - 5, top + ph + 6 + text_width(lab, 1) / 2, lab, 1, black);
                else text(&c, cx - text_width(lab, 1) / 2, top + ph + 6, lab, 1, black);
            }
        }
    } else {
        int xticks = d->log_x ? (int)ceil(xmax - xmin) : 5;
        if (xticks < 1) xticks = 1;
        for (int t = 0; t <= xticks; ++t) {
            double xv = xmin + (xmax - xmin) * t / xticks;
            int px = DGB_PX(xv);
            line(&c, px, top, px, top + ph, grid, 1);
            char lab[32];
            nice_label(lab, sizeof lab, d->log_x ? pow(10, xv) : xv);
            text(&c, px - text_width(lab, 1) / 2, top + ph + 6, lab, 1, grey);
        }
        for (int s = 0; s < nseries; ++s) {
            int have = 0;
            double lx = 0, ly = 0;
            for (int i = 0; i < series[s].count; ++i) {
                double x = series[s].x[i], y = series[s].y[i];
                if (!isfinite(y) || (d->log_y && y <= 0) || (d->log_x && x <= 0)) continue;
                if (d->log_x) x = log10(x);
                if (d->log_y) y = log10(y);
                double px = DGB_PX(x), py = DGB_PY(y);
                if (have) line(&c, lx, ly, px, py, k_palette[s % 8], 2);
                rect(&c, (int)px - 2, (int)py - 2, (int)px + 2, (int)py + 2, k_palette[s % 8]);
                lx = px; ly = py; have = 1;
            }
        }
    }
    line(&c, left, top, left, top + ph, black, 1);
    line(&c, left, top + ph, left + pw, top + ph, black, 1);
    if (d->x_label) text(&c, left + (pw - text_width(d->x_label, 1)) / 2, c.h - 18, d->x_label, 1, black);
    if (d->y_label) text_vertical(&c, 8, top + ph / 2, d->y_label, 1, black);
    for (int s = 0; s < nseries; ++s) {
        int ly = top + 10 + s * 16, lx = left + pw + 12;
        rect(&c, lx, ly, lx + 14, ly + 8, k_palette[s % 8]);
        text(&c, lx + 20, ly, series[s].label ? series[s].label : "", 1, black);
    }
#undef DGB_PX
#undef DGB_PY
    int ok = stbi_write_png(path, c.w, c.h, 3, c.px, c.w * 3);
    free(c.px);
    return ok ? DG_OK : DG_ERR_IO;
}
