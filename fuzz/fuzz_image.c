/* libFuzzer target: dg_image_load_memory on arbitrary bytes, with each
 * channel count. An accepted image has a sane size and every pixel is
 * readable (ASan sees a short buffer). */
#include "fuzz_common.h"

#include <string.h>

int LLVMFuzzerInitialize(int *argc, char ***argv) {
    (void)argc, (void)argv;
    fuzz_quiet_log(); /* refusals are expected: keep the log quiet */
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    static const int channels[] = {0, 4, 1, 3};
    /* the last byte picks the channel count for variety; all four would
     * decode the same bytes four times */
    int want = channels[size ? data[size - 1] & 3 : 0];
    dg_image img;
    dg_result r = dg_image_load_memory(data, size, want, &img);
    if (r != DG_OK) {
        FUZZ_CHECK(img.pixels == NULL && img.width == 0, "a refused image left pixels behind");
        FUZZ_CHECK(dg_last_error()[0] != '\0', "refused without a message");
        return 0;
    }
    FUZZ_CHECK(img.width > 0 && img.height > 0 && img.pixels, "DG_OK with a %dx%d image", img.width, img.height);
    FUZZ_CHECK(want == 0 ? (img.channels == 1 || img.channels == 3 || img.channels == 4) : img.channels == want,
               "asked for %d channels, got %d", want, img.channels);
    size_t n = (size_t)img.width * (size_t)img.height * (size_t)img.channels;
    unsigned sum = 0;
    for (size_t i = 0; i < n; ++i) sum += img.pixels[i];
    /* a copy exercises the rest of the image API on what was decoded */
    dg_image copy;
    FUZZ_CHECK(dg_image_copy(&img, &copy) == DG_OK, "copy: %s", dg_last_error());
    FUZZ_CHECK(memcmp(copy.pixels, img.pixels, n) == 0, "copy differs (sum %u)", sum);
    dg_image_free(&copy);
    dg_image_free(&img);
    return 0;
}
