/* ?bench=SECONDS: dmgl-bench's fluid2d loop in the browser. Each case is
 * the bench's "fluid NxN iters=K" simulation (tools/common/fluid_bench.h),
 * timed for SECONDS: half of it stepping (rounds of 20 steps, the best
 * round's time per step), half stepping and rendering into the 256x256
 * canvas (rounds of 30 frames, the best round's median frame). The rows go
 * to the page (#result) and the console in dmgl-bench's CSV format
 * (suite,case,backend,metric,value,unit,threads,storage,grid; backend
 * webgl1 or webgl2), and to the server with &post=1 (scripts/bench-web.sh).
 *
 * WebGL's finish() is only a flush in Chromium, so glFinish cannot end a
 * timed stretch as it does natively: a read-back does (one pixel of the
 * canvas, or the dye field after steps alone), since the browser
 * answers it only once the GPU has done all the work before it. */
#include "web_app.h"
#include "fluid_bench.h"

#include <GLES2/gl2.h>
#include <emscripten.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct bench_case {
    int grid, iterations;
    dg_fluid2d_pressure solver;
    dg_fluid2d_storage storage;
} bench_case;

static char g_csv[16384];
static size_t g_len;

static void row(const bench_case *c, const char *metric, double value, const char *unit) {
    char name[64];
    snprintf(name, sizeof name, "fluid %dx%d iters=%d%s", c->grid, c->grid, c->iterations,
             c->solver == DG_FLUID2D_PRESSURE_MULTIGRID ? " multigrid" : "");
    char line[256];
    snprintf(line, sizeof line, "fluid2d,\"%s\",webgl%d,%s,%.6g,%s,1,%s,%dx%d\n", name, dgw.webgl, metric, value, unit,
             dg_fluid2d_storage_name(c->storage), c->grid, c->grid);
    printf("%s", line); /* the console */
    g_len += (size_t)snprintf(g_csv + g_len, sizeof g_csv - g_len, "%s", line);
}

/* Waits for the GPU: a read the browser answers after all earlier work.
 * One raw glReadPixels: dg_read_pixels would add a glGetError, a second
 * round trip to the GPU process that native frames do not pay. */
static void sync_pixels(void) {
    unsigned char px[4];
    glReadPixels(0, 0, 1, 1, GL_RGBA, GL_UNSIGNED_BYTE, px);
}
/* the dye, advected last in a step by the velocity every earlier pass made */
static void sync_field(dg_fluid2d *f, float *scratch, size_t count) { dg_fluid2d_read(f, DG_FLUID2D_DYE, scratch, count); }

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* One case for `seconds` (at most max_rounds rounds of each kind: under
 * headless Chromium's virtual time the clock stands still while the page
 * computes); false when the simulation cannot be made here. */
static bool run_case(const bench_case *c, double seconds, int max_rounds) {
    dg_fluid2d_desc d = dgs_bench_fluid_desc(c->grid, c->iterations, c->solver, DG_FLUID2D_ENGINE_GPU, c->storage, 1);
    dg_fluid2d *f = NULL;
    if (dg_fluid2d_create(dgw.ctx, &d, &f) != DG_OK) {
        char msg[320];
        snprintf(msg, sizeof msg, "bench: fluid %dx%d %s: %s\n", c->grid, c->grid, dg_fluid2d_storage_name(c->storage),
                 dg_last_error());
        printf("%s", msg);
        return false;
    }
    size_t cells = (size_t)c->grid * (size_t)c->grid;
    float *scratch = malloc(3 * cells * sizeof(float));
    int step = 0;
    for (; step < 10; ++step) { /* warm-up: programs linked, textures made */
        dgs_bench_stir(f, step);
        dg_fluid2d_step(f, 1.0f / 60.0f);
    }
    sync_field(f, scratch, 3 * cells);
    /* stepping alone: the best round of 20 steps */
    double best_step = -1, end = emscripten_get_now() + 500.0 * seconds;
    int rounds = 0;
    do {
        double t0 = emscripten_get_now();
        for (int k = 0; k < 20; ++k, ++step) {
            dgs_bench_stir(f, step);
            dg_fluid2d_step(f, 1.0f / 60.0f);
        }
        sync_field(f, scratch, 3 * cells);
        double t = (emscripten_get_now() - t0) / 20.0;
        if (best_step < 0 || t < best_step) best_step = t;
    } while (++rounds < max_rounds && emscripten_get_now() < end);
    /* step and render: the best round's median of 30 frames */
    double best_frame = -1, ft[30];
    end = emscripten_get_now() + 500.0 * seconds;
    rounds = 0;
    sync_pixels();
    do {
        for (int k = 0; k < 30; ++k, ++step) {
            double t0 = emscripten_get_now();
            dg_context_bind_default(dgw.ctx);
            dgs_bench_stir(f, step);
            dg_fluid2d_step(f, 1.0f / 60.0f);
            dg_clear(dgw.ctx, 0.1f, 0.1f, 0.12f, 1.0f);
            dg_fluid2d_render(f, NULL);
            sync_pixels();
            ft[k] = emscripten_get_now() - t0;
        }
        qsort(ft, 30, sizeof ft[0], cmp_double);
        double med = 0.5 * (ft[14] + ft[15]);
        if (best_frame < 0 || med < best_frame) best_frame = med;
    } while (++rounds < max_rounds && emscripten_get_now() < end);
    dg_fluid2d_stats st;
    memset(&st, 0, sizeof st);
    dg_fluid2d_get_stats(f, &st);
    /* a clock that stood still (virtual time) gives 0, not infinity */
    row(c, "steps_per_s", best_step > 0 ? 1000.0 / best_step : 0, "steps/s");
    row(c, "ms_per_step", best_step, "ms");
    row(c, dgw.width == 256 && dgw.height == 256 ? "fps_render_256" : "fps_render", best_frame > 0 ? 1000.0 / best_frame : 0,
        "frames/s");
    row(c, "passes_per_step", st.passes, "passes");
    free(scratch);
    dg_fluid2d_destroy(f);
    return true;
}

/* The rows to the server that serves the page (scripts/bench-web.sh). */
EM_JS(void, dgw_post_csv, (const char *csv), {
    var x = new XMLHttpRequest();
    x.open('POST', 'bench-result', false);
    x.send(UTF8ToString(csv));
});

int dgw_bench_run_cases(double seconds, int max_rounds, const dgw_bench_cases *cases) {
    g_len = 0;
    const dg_caps *caps = dg_context_caps(dgw.ctx);
    printf("# DMGL web bench: WebGL %d, %s, canvas %dx%d, %d samples\n", dgw.webgl, caps->renderer, dgw.width,
           dgw.height, caps->samples);
    g_len += (size_t)snprintf(g_csv, sizeof g_csv, "suite,case,backend,metric,value,unit,threads,storage,grid\n");
    printf("%s", g_csv);
    int done = 0;
    for (int s = 0; s < cases->storage_count; ++s)
        for (int k = 0; k < cases->count; ++k) {
            bench_case c = {cases->grid[k], cases->iterations[k], cases->solver, cases->storage[s]};
            char msg[128];
            snprintf(msg, sizeof msg, "bench: fluid %dx%d iters=%d %s...", c.grid, c.grid, c.iterations,
                     dg_fluid2d_storage_name(c.storage));
            dgw_text("fps", msg);
            done += run_case(&c, seconds, max_rounds);
        }
    dgw_text("fps", "");
    return done;
}

const char *dgw_bench_csv(void) { return g_csv; }

void dgw_run_bench(double seconds, const dgw_bench_cases *cases, bool post) {
    int done = dgw_bench_run_cases(seconds, 1 << 30, cases);
    dgw_text("result", g_csv);
    if (post) dgw_post_csv(g_csv);
    dgw_title(done > 0 ? "DMGL BENCH DONE" : "DMGL BENCH FAILED");
}
