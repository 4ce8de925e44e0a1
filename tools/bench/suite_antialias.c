/* Suite "antialias": what anti-aliasing the default framebuffer costs.
 * Gallery scenes at the gallery's size (480x360) on two contexts of one
 * profile, samples 1 and samples 4 (es1: supersampled; es2, es3:
 * multisampled; es2 again supersampled by force, as an ES 2.0 driver
 * without glBlitFramebuffer would), in alternating rounds of a few frames
 * so both see the same moments of a shared machine. Each frame ends with a
 * read-back of the whole frame (dg_read_pixels), which is where a
 * headless context resolves: a frame shown or saved pays it once. Metrics:
 * process CPU time per frame (llvmpipe's rasteriser threads included:
 * the work, whatever else loads the machine), the best round's median wall
 * time, and the samples-4 / samples-1 ratios of both. */
#include "bench.h"
#include "core/context_internal.h" /* dgi_antialias_force_supersample */
#include "scene.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define W 480
#define H 360

typedef struct aa_run {
    dg_context *ctx;
    void *state;
    dgs_params p;
    bool ok;
    double cpu, best_wall;
    double *t;
} aa_run;

static double cpu_seconds(void) {
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static bool run_init(dgb_bench *b, aa_run *r, const dgs_scene *s, dg_profile prof, int samples, bool force_ss,
                     int frames) {
    memset(r, 0, sizeof *r);
    dg_context_desc d;
    memset(&d, 0, sizeof d);
    d.profile = prof;
    d.width = W;
    d.height = H;
    d.samples = samples;
    dgi_antialias_force_supersample = force_ss;
    dg_result res = dg_context_create(&d, &r->ctx);
    dgi_antialias_force_supersample = false;
    if (res != DG_OK) return false;
    r->p.width = W;
    r->p.height = H;
    r->p.frame_count = frames;
    r->p.dt = 1.0f / 30;
    r->p.asset_dir = dgb_asset_dir(b);
    r->state = calloc(1, s->state_size ? s->state_size : 1);
    r->t = calloc((size_t)frames, sizeof *r->t);
    dg_context_bind_default(r->ctx);
    r->ok = r->state && r->t && s->init(r->ctx, r->state, &r->p) == DG_OK;
    if (!r->ok) fprintf(stderr, "  %s failed: %s\n", s->name, dg_last_error());
    return r->ok;
}

/* n frames with a read-back each; adds their CPU time; their median wall time. */
static double run_frames(aa_run *r, const dgs_scene *s, int n) {
    double c0 = cpu_seconds();
    dg_context_make_current(r->ctx);
    dg_context_finish_frame(r->ctx);
    for (int k = 0; r->ok && k < n; ++k) {
        r->p.time = (float)r->p.frame * r->p.dt;
        dg_context_bind_default(r->ctx);
        dg_image img;
        r->ok = s->frame(r->ctx, r->state, &r->p) == DG_OK && dg_read_pixels(r->ctx, 0, 0, W, H, &img) == DG_OK;
        if (r->ok) dg_image_free(&img);
        r->t[k] = dg_context_finish_frame(r->ctx);
        r->p.frame++;
    }
    r->cpu += cpu_seconds() - c0;
    return r->ok ? dgb_median(r->t, n) : -1.0;
}

static void run_destroy(aa_run *r, const dgs_scene *s) {
    if (r->ctx && r->state && s->destroy) s->destroy(r->ctx, r->state);
    free(r->state);
    free(r->t);
    dg_context_destroy(r->ctx);
}

static void add_rows(dgb_bench *b, const char *scene, const char *backend, const char *how, const aa_run *off,
                     const aa_run *on, int frames) {
    char name[128];
    snprintf(name, sizeof name, "%s %s", scene, how);
    double cpu_off = off->cpu / frames, cpu_on = on->cpu / frames;
    dgb_row(b, "antialias", name, backend, "cpu_ms_samples1", 1e3 * cpu_off, "ms");
    dgb_row(b, "antialias", name, backend, "cpu_ms_samples4", 1e3 * cpu_on, "ms");
    dgb_row(b, "antialias", name, backend, "cpu_ratio", cpu_on / cpu_off, "x");
    dgb_row(b, "antialias", name, backend, "wall_ms_samples1", 1e3 * off->best_wall, "ms");
    dgb_row(b, "antialias", name, backend, "wall_ms_samples4", 1e3 * on->best_wall, "ms");
    dgb_row(b, "antialias", name, backend, "wall_ratio", on->best_wall / off->best_wall, "x");
    printf("| %s | %s | %s | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f |\n", scene, backend, how, 1e3 * cpu_off,
           1e3 * cpu_on, cpu_on / cpu_off, 1e3 * off->best_wall, 1e3 * on->best_wall, on->best_wall / off->best_wall);
}

void dgb_suite_antialias(dgb_bench *b) {
    static const char *const scenes[] = {"lit_suzanne", "shadow_planar_box", "envmap_dynamic_cube", "showcase"};
    const int per = 4, rounds = dgb_quick(b) ? 1 : 5, frames = per * rounds;
    char grid[24];
    snprintf(grid, sizeof grid, "%dx%d", W, H);
    dgb_case_attrs(b, 1, "rgba8", grid);
    printf("\n## Anti-aliasing cost (%s, %dx%d, frames with a read-back, %d rounds of %d)\n\n", dgb_cpu_name(), W, H,
           rounds, per);
    printf("| scene | profile | samples 4 by | CPU ms, 1 | CPU ms, 4 | CPU ratio | wall ms, 1 | wall ms, 4 | wall ratio |\n"
           "|---|---|---|---:|---:|---:|---:|---:|---:|\n");
    for (size_t i = 0; i < sizeof scenes / sizeof scenes[0]; ++i) {
        const dgs_scene *s = dgs_find(scenes[i]);
        if (!s || !dgb_wants(b, s->name)) continue;
        for (int p = 0; p < 4; ++p) {
            dg_profile prof = p == 3 ? DG_PROFILE_ES2 : (dg_profile)(DG_PROFILE_ES1 + p);
            bool force_ss = p == 3;
            if (!dgb_wants_profile(b, prof) || !(s->profiles & dgs_profile_bit(prof))) continue;
            dgb_progress(b, "antialias %s %s%s", s->name, dg_profile_name(prof), force_ss ? " (supersampled)" : "");
            aa_run off, on;
            memset(&off, 0, sizeof off);
            memset(&on, 0, sizeof on);
            bool ok = run_init(b, &off, s, prof, 1, false, frames + per) &&
                      run_init(b, &on, s, prof, 4, force_ss, frames + per);
            if (ok) {
                run_frames(&off, s, per); /* warm-up, not counted */
                run_frames(&on, s, per);
                off.cpu = on.cpu = 0;
                off.best_wall = on.best_wall = -1;
                for (int r = 0; r < rounds; ++r) {
                    double x = run_frames(&off, s, per), y = run_frames(&on, s, per);
                    if (x > 0 && (off.best_wall < 0 || x < off.best_wall)) off.best_wall = x;
                    if (y > 0 && (on.best_wall < 0 || y < on.best_wall)) on.best_wall = y;
                }
                const dg_caps *c = dg_context_caps(on.ctx);
                const char *how = c->antialias == DG_ANTIALIAS_SUPERSAMPLE   ? "supersampled"
                                  : c->antialias == DG_ANTIALIAS_MULTISAMPLE ? "multisampled"
                                                                             : "none";
                if (off.ok && on.ok) add_rows(b, s->name, dg_profile_name(prof), how, &off, &on, frames);
            }
            run_destroy(&on, s);
            run_destroy(&off, s);
        }
    }
}
