/* The showcase scene renders on this profile with no GL error, and each of
 * its parts is visibly there: the same frame rendered with the part turned
 * off (dgs_params.arg "no_<part>") differs, and mostly where the part is
 * (dgs_showcase_region: its world bounds through the frame's camera). The
 * shadow map is ES 2+; on ES 1.1 turning it off must change nothing. */
#include "dgtest.h"
#include "showcase.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define W 320
#define H 180
#define FRAMES 8  /* enough for the fire to rise at dt 1/15 */
#define DIFF 10   /* a pixel changed: some channel by more than 10/255 */
#define SLACK 8   /* pixels added round each region */

static dg_image render(dg_context *ctx, const dgs_scene *sc, const char *arg) {
    dg_image img;
    memset(&img, 0, sizeof img);
    void *state = calloc(1, sc->state_size);
    dgs_params p;
    memset(&p, 0, sizeof p);
    p.width = W;
    p.height = H;
    p.frame_count = FRAMES;
    p.dt = 1.0f / 15.0f;
    p.arg = arg;
    dg_result r = sc->init(ctx, state, &p);
    DGT_CHECK_MSG(r == DG_OK, "init (%s): %s", arg ? arg : "all on", dg_last_error());
    for (int f = 0; f < FRAMES && r == DG_OK; ++f) {
        p.frame = f;
        p.time = (float)f * p.dt;
        dg_context_bind_default(ctx);
        r = sc->frame(ctx, state, &p);
        DGT_CHECK_MSG(r == DG_OK, "frame %d (%s): %s", f, arg ? arg : "all on", dg_last_error());
    }
    DGT_CHECK_OK(dg_context_check_gl(ctx, arg ? arg : "showcase"));
    if (r == DG_OK) img = dgt_read(ctx);
    sc->destroy(ctx, state);
    free(state);
    return img;
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    dgs_register_all();
    const dgs_scene *sc = dgs_find("showcase");
    DGT_CHECK(sc != NULL);
    dg_context *ctx = dgt_context(W, H);
    if (!sc || !ctx) return dgt_end();
    bool es1 = dg_context_profile(ctx) == DG_PROFILE_ES1;
    DGT_CHECK(dgs_get(0) == sc); /* the first scene of the gallery, the viewer and the web page */

    dg_image full = render(ctx, sc, NULL);
    dgt_save(&full, "showcase");
    for (int i = 0; i < DGS_SHOWCASE_PART_COUNT && full.pixels; ++i) {
        const char *part = dgs_showcase_parts[i];
        char arg[48];
        snprintf(arg, sizeof arg, "no_%s", part);
        dg_image off = render(ctx, sc, arg);
        if (!off.pixels) continue;
        dgs_params p = {.width = W, .height = H, .time = (float)(FRAMES - 1) / 15.0f};
        int rect[4];
        DGT_CHECK(dgs_showcase_region(part, &p, rect));
        long changed = 0, inside = 0;
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) {
                const uint8_t *a = dg_image_at(&full, x, y), *b = dg_image_at(&off, x, y);
                int d = 0;
                for (int k = 0; k < 3; ++k) d = abs(a[k] - b[k]) > d ? abs(a[k] - b[k]) : d;
                if (d <= DIFF) continue;
                ++changed;
                if (x >= rect[0] - SLACK && x < rect[2] + SLACK && y >= rect[1] - SLACK && y < rect[3] + SLACK) ++inside;
            }
        double frac = (double)changed / (W * H), in = changed ? (double)inside / (double)changed : 0;
        printf("%s %-10s: %5.2f%% of the frame changes, %5.1f%% of it inside %d,%d-%d,%d\n", dgt_profile_name() ? dgt_profile_name() : "es3",
               part, 100 * frac, 100 * in, rect[0], rect[1], rect[2], rect[3]);
        char name[64];
        snprintf(name, sizeof name, "showcase_%s", arg);
        dgt_save(&off, name);
        if (es1 && !strcmp(part, "shadow_map")) {
            DGT_CHECK_MSG(changed == 0, "ES 1.1 has no shadow map, yet %ld pixels change", changed);
        } else if (!strcmp(part, "fog")) {
            DGT_CHECK_MSG(frac > 0.3, "fog changes only %.1f%% of the frame", 100 * frac);
        } else {
            /* at least 0.1% of the frame, 60% of it where the part is */
            DGT_CHECK_MSG(frac >= 0.001, "%s: only %ld pixels change", part, changed);
            DGT_CHECK_MSG(in >= 0.6, "%s: %.0f%% of the change is outside its region", part, 100 * in);
        }
        dg_image_free(&off);
    }
    dg_image_free(&full);
    dg_context_destroy(ctx);
    return dgt_end();
}
