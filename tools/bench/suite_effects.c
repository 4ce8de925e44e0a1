/* Suite "effects": every bench scene of group "effects" on every profile at
 * 320x240 and 1280x720: fps, frame time, and the ratio of its frame time to
 * the plain lit version of the same scene (the scene run with
 * DGS_ARG_BASELINE: same geometry and lighting, effect off) on the same
 * backend and size, measured in alternating rounds of a few frames (best
 * round's median each). Scenes without a baseline are compared with the
 * plain lit Suzanne ("lit_suzanne"). */
#include "bench.h"
#include "core/gl_count.h"
#include "scene.h"

#include <stdio.h>
#include <string.h>

#define MAX_CASES 64

/* One line of the GL calls table: the counts by kind, then by function the
 * redundant (state already set) + reverted (set back) calls out of all its
 * calls, most first. */
static void gl_table_line(FILE *f, const dgb_bench *b, const char *scene, const char *profile, const dg_gl_stats *s) {
    fprintf(f, "| %s | %s | %d |", scene, profile, s->calls);
    for (int k = 0; k < DG_GL_CALL_KIND_COUNT; ++k) fprintf(f, " %d |", s->by_kind[k]);
    fprintf(f, " %d | %d |", s->redundant, s->reverted);
    int nf = dgi_glc_function_count(), shown = 0;
    bool used[1024] = {false};
    while (shown < 6) {
        int best = -1;
        uint32_t best_r = 0, calls = 0, r = 0, v = 0;
        for (int i = 0; i < nf && i < 1024; ++i)
            if (!used[i] && dgb_last_gl_function(b, i, &calls, &r, &v) && r + v > best_r) best = i, best_r = r + v;
        if (best < 0) break;
        used[best] = true;
        dgb_last_gl_function(b, best, &calls, &r, &v);
        fprintf(f, "%s %s %u+%u/%u", shown ? "," : "", dgi_glc_function_name(best), r, v, calls);
        shown++;
    }
    /* the queries (glGet*, glGetError...): each a round trip where the GL is remote (a browser, a GPU process) */
    fprintf(f, " |");
    shown = 0;
    for (int i = 0; i < nf; ++i) {
        uint32_t calls = 0;
        if (dgi_glc_function_kind(i) == DG_GL_CALL_QUERY && dgb_last_gl_function(b, i, &calls, NULL, NULL) && calls)
            fprintf(f, "%s %s %u", shown++ ? "," : "", dgi_glc_function_name(i), calls);
    }
    fprintf(f, " |\n");
}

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
        bool effects = s->group && (!strcmp(s->group, "effects") || !strcmp(s->name, "showcase")); /* all six at once */
        if (s->bench && effects && (exact ? s == exact : dgb_wants(b, s->name)))
            cases[n++] = s;
    }
    /* the GL calls table is printed for the first size run (counts do not depend on it) */
    static char table[MAX_CASES * 3][1024];
    int table_lines = 0, table_size = -1;
    for (int si = 0; si < 2; ++si) {
        int w = sizes[si][0], h = sizes[si][1];
        if (!dgb_wants_size(b, w, h)) continue;
        if (table_size < 0) table_size = si;
        char grid[24];
        snprintf(grid, sizeof grid, "%dx%d", w, h);
        dgb_case_attrs(b, 1, "rgba8", grid); /* the default framebuffer */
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
                dg_gl_stats gl;
                if (dgb_last_gl_stats(b, &gl)) {
                    dgb_gl_rows(b, "effects", cname, dg_profile_name(prof), &gl);
                    if (si == table_size && table_lines < MAX_CASES * 3) {
                        /* printed after the suite's progress, before its rows */
                        FILE *mem = fmemopen(table[table_lines], sizeof table[0] - 1, "w");
                        if (mem) {
                            gl_table_line(mem, b, s->name, dg_profile_name(prof), &gl);
                            fclose(mem);
                            table_lines++;
                        }
                    }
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
    if (table_lines > 0) {
        printf("\n### GL calls per frame (%dx%d; redundant: state already set, or a uniform at location -1;"
               " reverted: state set back to its value before the last change)\n\n"
               "| scene | profile | calls | state | vertex | uniform | draw | query | upload | other | redundant |"
               " reverted | redundant+reverted/calls by function | queries |\n"
               "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---|\n",
               sizes[table_size][0], sizes[table_size][1]);
        for (int i = 0; i < table_lines; ++i) fputs(table[i], stdout);
    }
}
