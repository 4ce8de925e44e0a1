/* A program built outside the DMGL tree against the installed package. */
#define _XOPEN_SOURCE 700 /* realpath */
#include <dmgl/dmgl.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* With an install prefix as argument: the installed library finds the
 * installed assets (share/dmgl beside it), not the source tree's. */
static int assets_installed(const char *prefix) {
    char want[PATH_MAX], got[PATH_MAX], expected[PATH_MAX + 16], model[PATH_MAX];
    snprintf(expected, sizeof expected, "%s/share/dmgl", prefix);
    if (!realpath(expected, want) || !realpath(dg_asset_dir(), got) || strcmp(want, got)) {
        fprintf(stderr, "assets: dg_asset_dir() is %s, expected %s\n", dg_asset_dir(), expected);
        return 0;
    }
    if (dg_asset_path("models/suzanne.obj", model, sizeof model) != DG_OK) {
        fprintf(stderr, "assets: %s\n", dg_last_error());
        return 0;
    }
    return 1;
}

int main(int argc, char **argv) {
    if (argc > 1 && !assets_installed(argv[1])) return 1;
    dg_context *ctx = NULL;
    dg_context_desc cd;
    memset(&cd, 0, sizeof cd);
    cd.width = cd.height = 16;
    if (dg_context_create(&cd, &ctx) != DG_OK) {
        fprintf(stderr, "%s\n", dg_last_error());
        return 1;
    }
    dg_clear(ctx, 0.0f, 1.0f, 0.0f, 1.0f);
    dg_image img;
    int ok = dg_read_pixels(ctx, 0, 0, 16, 16, &img) == DG_OK && img.pixels[1] == 255 && img.pixels[0] == 0;
    dg_image_free(&img);
    printf("dmgl %s on %s: %s\n", dg_version(), dg_context_caps(ctx)->renderer, ok ? "ok" : "wrong pixels");
    dg_context_destroy(ctx);
    return ok ? 0 : 1;
}
