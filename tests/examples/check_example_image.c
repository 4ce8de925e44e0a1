/* An example's output exists and shows something: not one flat colour. */
#include "dmgl/image.h"

#include <stdio.h>
#include <string.h>

int main(int argc, char **argv) {
    dg_image img;
    if (argc < 2 || dg_image_load(argv[1], 4, &img) != DG_OK) {
        fprintf(stderr, "FAIL: cannot load %s\n", argc > 1 ? argv[1] : "(none)");
        return 1;
    }
    size_t n = (size_t)img.width * img.height, differ = 0;
    for (size_t i = 0; i < n; ++i)
        if (memcmp(img.pixels + i * 4, img.pixels, 3)) differ++;
    dg_image_free(&img);
    printf("%s: %.1f%% of pixels differ from the first: %s\n", argv[1], 100.0 * differ / n, differ > n / 100 ? "ok" : "FAIL");
    return differ > n / 100 ? 0 : 1;
}
