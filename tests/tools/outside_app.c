/* A program built outside the DMGL tree against the installed package. */
#include <dmgl/dmgl.h>
#include <stdio.h>
#include <string.h>

int main(void) {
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
