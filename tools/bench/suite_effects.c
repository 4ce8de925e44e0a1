/* Suite "effects": every bench scene of group "effects" on every profile at
 * 320x240 and 1280x720: fps, frame time, and the ratio of its frame time to
 * the plain lit version of the same scene (the scene run with
 * DGS_ARG_BASELINE: same geometry and lighting, effect off) on the same
 * backend and size, measured in alternating rounds of a few frames (best
 * round's median each). Scenes without a baseline are compared with the
 * plain lit Suzanne ("lit_suzanne"). */
#include "bench.h"
#include "scene.h"

#include <stdio.h>
#include <string.h>

#define MAX_CASES 64

void dgb_suite_effects(dgb_bench *b) {
    static const int sizes[2][2] = {{320, 240}, {1280, 720}};
    const dgs_scene *base = dgs_find("lit_suzanne");
    const dgs_scene *cases[MAX_CASES];
    int n = 0;
    /* --case: the scenes whose name contains the text, or only the one it names exactly */
    const char *only = dgb_case_filter(b);
    const dgs_scene *exact = only ? dgs_find(only) : NULL;
    for (int i = 0; i < dgs_count() && n < MAX_CASES; ++i) {
        const dgs_scene *s = dgs_get(i);
        if (s->bench && s->group && !strcmp(s->group, "effects") && (exact ? s == exact : dgb_wants(b, s->name)))
            cases[n++] = s;
    }
    for (int si = 0; si < 2; ++si) {
        int w = sizes[si][0], h = sizes[si][1];
        if (!dgb_wants_size(b, w, h)) continue;
        double fps[3][MAX_CASES];
        const char *labels[MAX_CASES];
        for (int c = 0; c < n; ++c) labels[c] = cases[c]->name;
        for (int p = 0; p < 3; ++p) {
            dg_profile prof = (dg_profile)(DG_PROFILE_ES1 + p);
            for (int c = 0; c < n; ++c) fps[p][c] = 0;
            if (!dgb_wants_profile(b, prof)) continue;
            dg_context *ctx = dgb_context_sized(b, prof, w, h);
            if (!ctx) continue;
            for (int c = 0; c < n; ++c) {
                const dgs_scene *s = cases[c];
                if (!(s->profiles & dgs_profile_bit(prof))) continue;
                dgb_progress(b, "effects %s %dx%d %s", s->name, w, h, dg_profile_name(prof));
                /* the effect and its reference, in alternating rounds */
                double t = -1, ref_t = -1;
                if (s == base) t = ref_t = dgb_time_scene(b, ctx, s, w, h, NULL);
                else if (s->has_baseline) dgb_time_scene_pair(b, ctx, s, NULL, s, DGS_ARG_BASELINE, w, h, &t, &ref_t);
                else if (base) dgb_time_scene_pair(b, ctx, s, NULL, base, NULL, w, h, &t, &ref_t);
                else t = dgb_time_scene(b, ctx, s, w, h, NULL);
                if (t <= 0) continue;
                char cname[96];
                snprintf(cname, sizeof cname, "%s %dx%d", s->name, w, h);
                fps[p][c] = 1.0 / t;
                dgb_row(b, "effects", cname, dg_profile_name(prof), "fps", 1.0 / t, "frames/s");
                dgb_row(b, "effects", cname, dg_profile_name(prof), "frame_time", t * 1000.0, "ms");
                if (ref_t > 0) {
                    dgb_row(b, "effects", cname, dg_profile_name(prof), "ratio_to_lit", t / ref_t, "x");
                    dgb_row(b, "effects", cname, dg_profile_name(prof), "lit_fps", 1.0 / ref_t, "frames/s");
                }
            }
        }
        if (n > 0) {
            dgb_series series[3] = {{"es1 (fixed)", NULL, fps[0], n}, {"es2 (shader)", NULL, fps[1], n},
                                    {"es3 (shader)", NULL, fps[2], n}};
            char title[96], path[4096];
            snprintf(title, sizeof title, "Effects, frames per second at %dx%d", w, h);
            snprintf(path, sizeof path, "%s/effects_fps_%dx%d.png", dgb_out_dir(b), w, h);
            dgb_plot_desc d;
            memset(&d, 0, sizeof d);
            d.title = title;
            d.y_label = "frames/s (log)";
            d.bars = true;
            d.log_y = true;
            d.bar_labels = labels;
            d.width = 1000;
            d.height = 560;
            dgb_plot_png(path, &d, series, 3);
        }
    }
}
