/* dmgl-soak: every fluid engine, storage format and profile for many steps
 * with splats and a moving obstacle, checking what a long-running
 * application needs (docs/guide/fuzzing.md, "Soak"):
 *   - every field finite, read back at ten points of the run;
 *   - resident memory (VmRSS) flat: at most SOAK_RSS_SLACK_KB above what
 *     it was after the first tenth (warm-up: shader compiles, llvmpipe's
 *     JIT, first allocations), sampled at each tenth;
 *   - no more open file descriptors at the end than after the first tenth;
 *   - no GL error (glGetError through dg_context_check_gl) at each point;
 *   - no drift in time per step: the median of the last tenth's steps at
 *     most SOAK_DRIFT x the first tenth's (its first SOAK_WARMUP steps left
 *     out: they compile shaders), plus SOAK_DRIFT_FLOOR_MS for timer noise
 *     (--short: SOAK_DRIFT_SHORT).
 * GPU steps are timed to completion (glFinish), so queued work cannot
 * hide in the next step.
 *
 *   dmgl-soak [--short] [--case TEXT] [--csv FILE]
 *
 * --short: 400 steps in 2D (32x32) and 60 in 3D (12^3), for CI; the full
 * run takes 10,000 steps in 2D (64x64) and 1,000 in 3D (16^3). Exit status
 * 1 when a check fails, 0 otherwise; cases a context cannot run (e.g.
 * float32 render targets on the ES 2.0 profile) are listed as skipped. */
#include "dmgl/dmgl.h"

#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define SOAK_RSS_SLACK_KB 4096   /* 4 MiB */
#define SOAK_DRIFT 1.5           /* full run                                  */
#define SOAK_DRIFT_SHORT 2.0     /* --short: a tenth is few steps, medians noisier */
#define SOAK_DRIFT_FLOOR_MS 0.05
#define SOAK_WARMUP 20

static long rss_kb(void) {
    FILE *f = fopen("/proc/self/status", "r");
    if (!f) return -1;
    char line[256];
    long kb = -1;
    while (fgets(line, sizeof line, f))
        if (!strncmp(line, "VmRSS:", 6)) kb = strtol(line + 6, NULL, 10);
    fclose(f);
    return kb;
}

static int fd_count(void) {
    DIR *d = opendir("/proc/self/fd");
    if (!d) return -1;
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)))
        if (e->d_name[0] != '.') ++n;
    closedir(d);
    return n - 1; /* the one opendir holds */
}

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static double median(double *v, int n) {
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    return n ? v[n / 2] : 0.0;
}

/* One simulation behind a small interface, so 2D and 3D soak alike. */
typedef struct sim {
    bool is3d;
    dg_fluid2d *f2;
    dg_fluid3d *f3;
    int w, h, d;
} sim;

static size_t sim_cells(const sim *s) { return (size_t)s->w * s->h * (s->is3d ? s->d : 1); }

static const int k_f2_fields[] = {DG_FLUID2D_VELOCITY_FACES, DG_FLUID2D_PRESSURE, DG_FLUID2D_DYE,
                                  DG_FLUID2D_TEMPERATURE, DG_FLUID2D_FUEL};
static const int k_f3_fields[] = {DG_FLUID3D_VELOCITY_FACES, DG_FLUID3D_PRESSURE, DG_FLUID3D_DENSITY,
                                  DG_FLUID3D_TEMPERATURE, DG_FLUID3D_FUEL};

/* Every field finite; *peak gets the largest magnitude. */
static bool sim_finite(const sim *s, float *buf, char *what, size_t what_size, float *peak) {
    for (int k = 0; k < 5; ++k) {
        int comps = s->is3d ? dg_fluid3d_field_components(k_f3_fields[k]) : dg_fluid2d_field_components(k_f2_fields[k]);
        size_t n = sim_cells(s) * (size_t)comps;
        dg_result r = s->is3d ? dg_fluid3d_read(s->f3, k_f3_fields[k], buf, n) : dg_fluid2d_read(s->f2, k_f2_fields[k], buf, n);
        if (r != DG_OK) {
            snprintf(what, what_size, "read field %d: %s", k, dg_last_error());
            return false;
        }
        for (size_t i = 0; i < n; ++i) {
            if (!isfinite(buf[i])) {
                snprintf(what, what_size, "field %d value %zu is %g", k, i, (double)buf[i]);
                return false;
            }
            if (fabsf(buf[i]) > *peak) *peak = fabsf(buf[i]);
        }
    }
    return true;
}

/* Splats that wander over the grid and a sphere circling through it. */
static dg_result sim_step(sim *s, dg_context *ctx, const dg_mesh_data *ball, long step, float dt) {
    float t = (float)step * dt, a = 0.7f * t, pa = 0.7f * (t - dt);
    dg_result r = DG_OK;
    if (step % 5 == 0) {
        float x = 0.5f + 0.3f * sinf(1.3f * t), z = 0.5f + 0.3f * cosf(0.9f * t);
        if (s->is3d) {
            dg_fluid3d_splat_desc sp = {.position = dg_v3(x * s->w, 0.2f * s->h, z * s->d), .radius = 0.1f * s->w,
                                        .velocity = dg_v3(3 * sinf(t), 20, 3 * cosf(t)), .density = 1, .temperature = 2,
                                        .fuel = 0.5f};
            r = dg_fluid3d_splat(s->f3, &sp);
        } else {
            dg_fluid2d_splat_desc sp = {.position = {x * s->w, 0.2f * s->h}, .radius = 0.06f * s->w,
                                        .velocity = {10 * sinf(t), 30}, .dye = dg_v3(1, 0.6f, 0.3f), .temperature = 2,
                                        .fuel = 0.5f};
            r = dg_fluid2d_splat(s->f2, &sp);
        }
        if (r != DG_OK) return r;
    }
    if (s->is3d) {
        float rad = 0.12f * s->w;
        dg_mat4 prev = dg_mat4_mul(dg_mat4_translate(dg_v3(s->w * (0.5f + 0.25f * cosf(pa)), 0.6f * s->h,
                                                           s->d * (0.5f + 0.25f * sinf(pa)))),
                                   dg_mat4_scale(dg_v3(rad, rad, rad)));
        dg_mat4 cur = dg_mat4_mul(dg_mat4_translate(dg_v3(s->w * (0.5f + 0.25f * cosf(a)), 0.6f * s->h,
                                                          s->d * (0.5f + 0.25f * sinf(a)))),
                                  dg_mat4_scale(dg_v3(rad, rad, rad)));
        r = dg_fluid3d_inject_mesh(s->f3, ball, prev, cur, dt);
        if (r == DG_OK) r = dg_fluid3d_step(s->f3, dt);
    } else {
        dg_mat4 prev = dg_mat4_mul(dg_mat4_translate(dg_v3(0.5f * cosf(pa), 0.2f + 0.3f * sinf(pa), 0)),
                                   dg_mat4_scale(dg_v3(0.12f, 0.12f, 0.12f)));
        dg_mat4 cur = dg_mat4_mul(dg_mat4_translate(dg_v3(0.5f * cosf(a), 0.2f + 0.3f * sinf(a), 0)),
                                  dg_mat4_scale(dg_v3(0.12f, 0.12f, 0.12f)));
        r = dg_fluid2d_inject_mesh(s->f2, ball, prev, cur, dt);
        if (r == DG_OK) r = dg_fluid2d_step(s->f2, dt);
        /* a context shows the smoke now and then, as an application would
         * (the CPU engine uploads its fields: the ES 1.1 path) */
        if (r == DG_OK && ctx && step % 50 == 0) {
            r = dg_context_bind_default(ctx);
            if (r == DG_OK) r = dg_fluid2d_render(s->f2, NULL);
        }
    }
    if (r == DG_OK && ctx) dg_context_finish_frame(ctx); /* time the GPU's work with the step */
    return r;
}

typedef struct soak_case {
    char name[96];
    dg_profile profile; /* DG_PROFILE_DEFAULT: no context (CPU engine alone) */
    bool is3d;
    int engine;  /* dg_fluid2d_engine or dg_fluid3d_engine */
    int storage; /* fluid2d storage or fluid3d storage */
    int format;  /* fluid3d format */
} soak_case;

static int g_failures, g_skipped, g_passed;

/* Errors are the cases' own (reported in their line); warnings print. */
static void warnings_only(dg_log_level level, const char *message, void *user) {
    (void)user;
    if (level == DG_LOG_WARN) fprintf(stderr, "dmgl warning: %s\n", message);
}
static FILE *g_csv;

static void run_case(const soak_case *c, bool short_run, const dg_mesh_data *ball) {
    dg_context *ctx = NULL;
    if (c->profile != DG_PROFILE_DEFAULT) {
        dg_context_desc cd = {.profile = c->profile, .width = 64, .height = 64};
        if (dg_context_create(&cd, &ctx) != DG_OK) {
            printf("%-40s skipped: %s\n", c->name, dg_last_error());
            ++g_skipped;
            return;
        }
    }
    sim s = {.is3d = c->is3d};
    dg_result r;
    if (c->is3d) {
        int n = short_run ? 12 : 16;
        dg_fluid3d_desc d = {.width = n, .height = n, .depth = n, .engine = (dg_fluid3d_engine)c->engine,
                             .storage = (dg_fluid3d_storage)c->storage, .format = (dg_fluid3d_format)c->format};
        d.params.burn_rate = 1, d.params.buoyancy_temperature = 1, d.params.vorticity = 0.3f;
        d.params.density_dissipation = 0.2f, d.params.temperature_dissipation = 0.5f;
        d.params.open_faces = DG_FLUID3D_OPEN_POS_Y;
        r = dg_fluid3d_create(ctx, &d, &s.f3);
        s.w = s.h = s.d = n;
    } else {
        int n = short_run ? 32 : 64;
        dg_fluid2d_desc d = {.width = n, .height = n, .engine = (dg_fluid2d_engine)c->engine,
                             .storage = (dg_fluid2d_storage)c->storage};
        d.params.burn_rate = 1, d.params.buoyancy_temperature = 1, d.params.vorticity = 0.3f;
        d.params.dye_dissipation = 0.2f, d.params.temperature_dissipation = 0.5f;
        d.params.open_edges = DG_FLUID2D_OPEN_TOP;
        r = dg_fluid2d_create(ctx, &d, &s.f2);
        s.w = s.h = n, s.d = 1;
    }
    if (r != DG_OK) {
        printf("%-40s skipped: %s\n", c->name, dg_last_error());
        ++g_skipped;
        dg_context_destroy(ctx);
        return;
    }
    char path[96] = "";
    if (c->is3d) {
        dg_fluid3d_info info;
        dg_fluid3d_get_info(s.f3, &info);
        snprintf(path, sizeof path, "%s", info.path);
    } else {
        dg_fluid2d_info info;
        dg_fluid2d_get_info(s.f2, &info);
        snprintf(path, sizeof path, "%s", info.path);
    }
    const long steps = c->is3d ? (short_run ? 60 : 1000) : (short_run ? 400 : 10000);
    const long tenth = steps / 10;
    const float dt = 1.0f / 60.0f;
    double *ms = malloc(sizeof(double) * (size_t)steps);
    float *buf = malloc(sizeof(float) * 3 * sim_cells(&s));
    long rss_base = 0, rss_max = 0;
    int fd_base = 0, fd_end = 0;
    float peak = 0;
    char fail[256] = "";
    for (long i = 0; i < steps && !fail[0]; ++i) {
        double t0 = dg_time_seconds();
        r = sim_step(&s, ctx, ball, i, dt);
        ms[i] = 1e3 * (dg_time_seconds() - t0);
        if (r != DG_OK) {
            snprintf(fail, sizeof fail, "step %ld: %s", i, dg_last_error());
            break;
        }
        if ((i + 1) % tenth == 0) {
            char what[160];
            if (!sim_finite(&s, buf, what, sizeof what, &peak)) snprintf(fail, sizeof fail, "step %ld: %s", i, what);
            else if (ctx && dg_context_check_gl(ctx, "soak") != DG_OK)
                snprintf(fail, sizeof fail, "step %ld: %s", i, dg_last_error());
            long rss = rss_kb();
            if ((i + 1) / tenth == 1) rss_base = rss, fd_base = fd_count();
            if (rss > rss_max) rss_max = rss;
            fd_end = fd_count();
        }
    }
    double first = 0, last = 0, drift = short_run ? SOAK_DRIFT_SHORT : SOAK_DRIFT;
    if (!fail[0]) {
        long from = SOAK_WARMUP < tenth / 2 ? SOAK_WARMUP : tenth / 2;
        double *tmp = malloc(sizeof(double) * (size_t)tenth);
        memcpy(tmp, ms + from, sizeof(double) * (size_t)(tenth - from));
        first = median(tmp, (int)(tenth - from));
        memcpy(tmp, ms + steps - tenth, sizeof(double) * (size_t)tenth);
        last = median(tmp, (int)tenth);
        free(tmp);
        if (rss_max - rss_base > SOAK_RSS_SLACK_KB)
            snprintf(fail, sizeof fail, "RSS grew by %ld KiB after warm-up (allowed %d)", rss_max - rss_base,
                     SOAK_RSS_SLACK_KB);
        else if (fd_end > fd_base)
            snprintf(fail, sizeof fail, "open file descriptors %d after warm-up, %d at the end", fd_base, fd_end);
        else if (last > drift * first + SOAK_DRIFT_FLOOR_MS)
            snprintf(fail, sizeof fail, "ms per step drifted: %.3f (first tenth) -> %.3f (last tenth), allowed x%.1f",
                     first, last, drift);
    }
    printf("%-40s %-34s %6ld steps  ms/step %.3f -> %.3f  RSS %+ld KiB  fds %d -> %d  peak %.3g  %s%s\n", c->name, path,
           steps, first, last, rss_max - rss_base, fd_base, fd_end, (double)peak, fail[0] ? "FAILED: " : "ok", fail);
    fflush(stdout);
    if (g_csv)
        fprintf(g_csv, "%s,%s,%ld,%.4f,%.4f,%ld,%d,%d,%g,%s\n", c->name, path, steps, first, last, rss_max - rss_base,
                fd_base, fd_end, (double)peak, fail[0] ? "failed" : "ok");
    if (fail[0]) ++g_failures;
    else ++g_passed;
    free(ms);
    free(buf);
    dg_fluid2d_destroy(s.f2);
    dg_fluid3d_destroy(s.f3);
    dg_context_destroy(ctx);
}

int main(int argc, char **argv) {
    bool short_run = false;
    const char *filter = NULL, *csv = NULL;
    for (int i = 1; i < argc; ++i) {
        if (!strcmp(argv[i], "--short")) short_run = true;
        else if (!strcmp(argv[i], "--case") && i + 1 < argc) filter = argv[++i];
        else if (!strcmp(argv[i], "--csv") && i + 1 < argc) csv = argv[++i];
        else {
            fprintf(stderr, "usage: %s [--short] [--case TEXT] [--csv FILE]\n", argv[0]);
            return 2;
        }
    }
    soak_case cases[40];
    int n = 0;
#define ADD(prof, three, eng, stor, fmt, ...)                                                                          \
    do {                                                                                                               \
        cases[n] = (soak_case){.profile = prof, .is3d = three, .engine = eng, .storage = stor, .format = fmt};         \
        snprintf(cases[n].name, sizeof cases[n].name, __VA_ARGS__);                                                    \
        ++n;                                                                                                           \
    } while (0)
    static const dg_profile profiles[] = {DG_PROFILE_ES1, DG_PROFILE_ES2, DG_PROFILE_ES3};
    static const char *pnames[] = {"es1", "es2", "es3"};
    ADD(DG_PROFILE_DEFAULT, false, DG_FLUID2D_ENGINE_CPU, 0, 0, "fluid2d cpu (no context)");
    ADD(DG_PROFILE_DEFAULT, true, DG_FLUID3D_ENGINE_CPU, 0, 0, "fluid3d cpu (no context)");
    for (int p = 0; p < 3; ++p) {
        ADD(profiles[p], false, DG_FLUID2D_ENGINE_CPU, 0, 0, "fluid2d cpu %s", pnames[p]);
        if (p == 0) continue; /* ES 1.1 runs the CPU engines only */
        ADD(profiles[p], false, DG_FLUID2D_ENGINE_GPU, DG_FLUID2D_STORAGE_FLOAT32, 0, "fluid2d gpu %s float32", pnames[p]);
        ADD(profiles[p], false, DG_FLUID2D_ENGINE_GPU, DG_FLUID2D_STORAGE_HALF, 0, "fluid2d gpu %s half", pnames[p]);
        ADD(profiles[p], false, DG_FLUID2D_ENGINE_GPU, DG_FLUID2D_STORAGE_FIXED8, 0, "fluid2d gpu %s fixed8", pnames[p]);
    }
    for (int p = 0; p < 3; ++p) {
        ADD(profiles[p], true, DG_FLUID3D_ENGINE_CPU, 0, 0, "fluid3d cpu %s", pnames[p]);
        if (p == 0) continue;
        ADD(profiles[p], true, DG_FLUID3D_ENGINE_GPU, DG_FLUID3D_STORAGE_ATLAS, DG_FLUID3D_FORMAT_FLOAT32,
            "fluid3d gpu %s atlas float32", pnames[p]);
        ADD(profiles[p], true, DG_FLUID3D_ENGINE_GPU, DG_FLUID3D_STORAGE_ATLAS, DG_FLUID3D_FORMAT_HALF,
            "fluid3d gpu %s atlas half", pnames[p]);
        if (p == 1) continue; /* 3D textures: ES 3 */
        ADD(profiles[p], true, DG_FLUID3D_ENGINE_GPU, DG_FLUID3D_STORAGE_TEXTURE_3D, DG_FLUID3D_FORMAT_FLOAT32,
            "fluid3d gpu %s texture3d float32", pnames[p]);
        ADD(profiles[p], true, DG_FLUID3D_ENGINE_GPU, DG_FLUID3D_STORAGE_TEXTURE_3D, DG_FLUID3D_FORMAT_HALF,
            "fluid3d gpu %s texture3d half", pnames[p]);
    }
    dg_mesh_data ball;
    if (dg_mesh_data_sphere(1.0f, 16, 8, &ball) != DG_OK) {
        fprintf(stderr, "sphere: %s\n", dg_last_error());
        return 1;
    }
    if (csv) {
        g_csv = fopen(csv, "w");
        if (g_csv) fprintf(g_csv, "case,path,steps,ms_first,ms_last,rss_growth_kib,fds_after_warmup,fds_end,peak,result\n");
    }
    printf("dmgl-soak %s: RSS growth allowed %d KiB; ms/step last tenth <= %.1f x first tenth + %.2f ms (medians)\n",
           short_run ? "--short" : "(full)", SOAK_RSS_SLACK_KB, short_run ? SOAK_DRIFT_SHORT : SOAK_DRIFT,
           SOAK_DRIFT_FLOOR_MS);
    dg_set_log_callback(warnings_only, NULL, DG_LOG_WARN);
    double t0 = dg_time_seconds();
    for (int i = 0; i < n; ++i)
        if (!filter || strstr(cases[i].name, filter)) run_case(&cases[i], short_run, &ball);
    dg_mesh_data_free(&ball);
    if (g_csv) fclose(g_csv);
    printf("%d passed, %d failed, %d skipped in %.1f s\n", g_passed, g_failures, g_skipped, dg_time_seconds() - t0);
    return g_failures ? 1 : 0;
}
