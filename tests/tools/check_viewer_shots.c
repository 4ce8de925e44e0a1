/* Checks the viewer's screenshots: each shows the model (pixels unlike the
 * background in the centre), the drag changed the view, zooming out made
 * the model smaller, and the es1 shot shows the same scene. */
#include "dmgl/image.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

static int failed;
#define CHECK(c, ...) do { if (!(c)) { fprintf(stderr, "FAIL: " __VA_ARGS__); fputc('\n', stderr); failed++; } } while (0)

static double coverage(const dg_image *img) {
    /* fraction of pixels unlike the background (the corner pixel) */
    const uint8_t *bg = dg_image_at(img, 0, 0);
    size_t n = 0;
    for (int y = 0; y < img->height; ++y)
        for (int x = 0; x < img->width; ++x) {
            const uint8_t *p = dg_image_at(img, x, y);
            if (abs(p[0] - bg[0]) > 12 || abs(p[1] - bg[1]) > 12 || abs(p[2] - bg[2]) > 12) n++;
        }
    return (double)n / ((double)img->width * img->height);
}

int main(int argc, char **argv) {
    if (argc < 2) return 2;
    dg_image shot[4];
    for (int i = 0; i < 4; ++i) {
        char path[4096];
        snprintf(path, sizeof path, "%s/viewer-%03d.png", argv[1], i);
        if (dg_image_load(path, 4, &shot[i]) != DG_OK) {
            fprintf(stderr, "FAIL: cannot load %s\n", path);
            return 1;
        }
        CHECK(shot[i].width == 640 && shot[i].height == 480, "shot %d is %dx%d", i, shot[i].width, shot[i].height);
    }
    double c0 = coverage(&shot[0]), c2 = coverage(&shot[2]), c3 = coverage(&shot[3]);
    CHECK(c0 > 0.03, "the model is not visible (coverage %.4f)", c0);
    dg_image_diff d;
    dg_image_compare(&shot[0], &shot[1], 8, &d, NULL);
    CHECK(d.fraction_over > 0.01, "dragging did not change the view (%.4f)", d.fraction_over);
    CHECK(c2 < c0 * 0.95, "zooming out did not shrink the model (%.4f -> %.4f)", c0, c2);
    /* animation is paused, so es1 shows the same pose and view as shot 002:
     * the silhouettes agree up to rasterisation (stated: 3% of the area) */
    CHECK(fabs(c3 - c2) < 0.03 * c2, "es1 shows something else (coverage %.4f vs %.4f)", c3, c2);
    for (int i = 0; i < 4; ++i) dg_image_free(&shot[i]);
    printf("viewer shots: %d failed\n", failed);
    return failed ? 1 : 0;
}
