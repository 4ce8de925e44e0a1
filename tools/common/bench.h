/* dmgl-bench framework: suites add rows (suite,case,backend,metric,value,unit). */
#ifndef DMGL_TOOLS_BENCH_H
#define DMGL_TOOLS_BENCH_H

#include "dmgl/dmgl.h"

struct dgs_scene;

typedef struct dgb_bench dgb_bench;

/* Options of this run. */
bool dgb_quick(const dgb_bench *b);        /* --quick: fewer frames/sizes */
bool dgb_wants(const dgb_bench *b, const char *name); /* --case filter (true without one) */
/* True when a case of the family named by prefix (e.g. "smoke 64^3 256x256")
 * may pass the --case filter: the prefix contains the text or the text
 * starts with the prefix. Suites skip the work of families it excludes; rows
 * of cases it excludes are dropped whatever the suite does. */
bool dgb_wants_family(const dgb_bench *b, const char *prefix);
const char *dgb_case_filter(const dgb_bench *b);      /* the --case text, or NULL */
bool dgb_wants_profile(const dgb_bench *b, dg_profile p); /* --profile filter */
bool dgb_wants_size(const dgb_bench *b, int w, int h);    /* --size filter */
int dgb_frames(const dgb_bench *b);         /* timed frames per case (after warm-up) */
int dgb_warmup(const dgb_bench *b);
const char *dgb_asset_dir(const dgb_bench *b);
const char *dgb_out_dir(const dgb_bench *b);   /* where plots go (default out/bench) */

/* What the rows added from now on ran with (CSV columns threads, storage,
 * grid): CPU threads (1 for a GL case: the driver's own threads are not
 * ours), the storage format of the fields or frame ("rgba16f", "float32",
 * "rgba8"...), the grid or frame size ("64x64", "64^3", "320x240"). Each
 * suite starts with threads 1 and the others empty. */
void dgb_case_attrs(dgb_bench *b, int threads, const char *storage, const char *grid);

/* Add one result row. backend: "es1", "es2", "es3" or "cpu". */
void dgb_row(dgb_bench *b, const char *suite, const char *case_name, const char *backend,
             const char *metric, double value, const char *unit);
/* Progress line on stderr. */
void dgb_progress(dgb_bench *b, const char *fmt, ...);

/* Context for a profile (256x256 default framebuffer), created once per run
 * and reused (NULL if the profile is unavailable here; the reason is logged). */
dg_context *dgb_context(dgb_bench *b, dg_profile profile);
/* The same with a default framebuffer of width x height. */
dg_context *dgb_context_sized(dgb_bench *b, dg_profile profile, int width, int height);
/* "AMD EPYC ..." from /proc/cpuinfo, or "unknown CPU". */
const char *dgb_cpu_name(void);
/* Time one scene: warm-up, then dgb_frames() frames, each GPU-synchronised
 * (glFinish); returns the median frame time in seconds, or a negative value
 * when the scene failed (the error is logged). */
double dgb_time_scene(dgb_bench *b, dg_context *ctx, const struct dgs_scene *scene, int width, int height, const char *arg);
/* Two scenes (e.g. an effect and its baseline) timed in alternating rounds
 * of a few frames; each result is the best round's median frame time in
 * seconds, -1 on failure. */
void dgb_time_scene_pair(dgb_bench *b, dg_context *ctx, const struct dgs_scene *a, const char *arg_a,
                         const struct dgs_scene *c, const char *arg_c, int width, int height, double *ta, double *tc);

/* GL calls per frame of the scene timed last by dgb_time_scene (or of the
 * first scene of dgb_time_scene_pair), counted over extra frames after the
 * timed ones so that counting never slows a timed frame. False when DMGL
 * was built without DMGL_GL_COUNT or the scene failed. */
bool dgb_last_gl_stats(const dgb_bench *b, dg_gl_stats *out);
/* The same per GL function: calls, redundant and reverted calls of the
 * counted frame (fn from 0 to dgi_glc_function_count() - 1, core/gl_count.h). */
bool dgb_last_gl_function(const dgb_bench *b, int fn, uint32_t *calls, uint32_t *redundant, uint32_t *reverted);
/* Rows gl_calls, gl_calls_<kind>, gl_redundant, gl_redundant_<kind>,
 * gl_reverted (calls/frame). */
void dgb_gl_rows(dgb_bench *b, const char *suite, const char *case_name, const char *backend, const dg_gl_stats *s);

/* Median of n samples (sorts in place). */
double dgb_median(double *samples, int n);

/* A simple PNG plot: lines (x,y) per series, log axes optional, or bars. */
typedef struct dgb_series {
    const char *label;
    const double *x, *y;
    int count;
} dgb_series;
typedef struct dgb_plot_desc {
    const char *title, *x_label, *y_label;
    bool log_x, log_y;
    bool bars;               /* bar chart: x ignored, one bar group per index, labels below */
    const char *const *bar_labels;
    int width, height;       /* default 800x500 */
} dgb_plot_desc;
dg_result dgb_plot_png(const char *path, const dgb_plot_desc *desc, const dgb_series *series, int series_count);

/* Suites: each file tools/bench/suite_<name>.c defines one function listed in
 * tools/bench/suites.c. */
typedef void (*dgb_suite_fn)(dgb_bench *b);

#endif
