/* dmgl-bench: times scenes and solvers, prints markdown tables, writes
 * long-format CSV (suite,case,backend,metric,value,unit) and plot PNGs. */
#include "bench.h"
#include "core/gl_count.h"
#include "scene.h"

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

void dgb_suite_effects(dgb_bench *b);
void dgb_suite_fluid2d(dgb_bench *b);
void dgb_suite_volume_render(dgb_bench *b);
void dgb_suite_volume_solver(dgb_bench *b);
void dgb_suite_antialias(dgb_bench *b);

static const struct {
    const char *name;
    dgb_suite_fn fn;
} k_suites[] = {
    {"effects", dgb_suite_effects},
    {"fluid2d", dgb_suite_fluid2d},
    {"volume", dgb_suite_volume_render},
    {"volume", dgb_suite_volume_solver},
    {"antialias", dgb_suite_antialias},
};
#define NSUITES ((int)(sizeof k_suites / sizeof k_suites[0]))

typedef struct row {
    char suite[32], case_name[96], backend[8], metric[48], unit[24];
    double value;
    int threads;
    char storage[24], grid[24];
} row;

typedef struct ctx_entry {
    dg_profile profile;
    int w, h;
    dg_context *ctx;
    bool failed;
} ctx_entry;

struct dgb_bench {
    bool quick;
    int frames, warmup;
    const char *assets, *out, *only; /* assets: NULL = dg_asset_dir() */
    int profile_mask; /* --profile: 1 << (profile - DG_PROFILE_ES1); 0 = all */
    int only_w, only_h; /* --size; 0 = the suite's sizes */
    dg_platform platform; /* --platform; DG_PLATFORM_AUTO by default */
    int samples; /* --samples: anti-aliasing of every context (0: the library's default, 4) */
    row *rows;
    int nrows, cap;
    ctx_entry ctxs[24];
    int nctx;
    /* GL calls of the last scene timed (dgb_last_gl_stats) */
    bool gl_ok;
    dg_gl_stats gl;
    uint32_t *gl_fn_calls, *gl_fn_redundant, *gl_fn_reverted;
    /* dgb_case_attrs */
    int threads;
    char storage[24], grid[24];
};

bool dgb_quick(const dgb_bench *b) { return b->quick; }
int dgb_frames(const dgb_bench *b) { return b->frames; }
bool dgb_wants(const dgb_bench *b, const char *name) { return !b->only || (name && strstr(name, b->only)); }
bool dgb_wants_family(const dgb_bench *b, const char *prefix) {
    return !b->only || strstr(prefix, b->only) || !strncmp(b->only, prefix, strlen(prefix));
}
void dgb_case_attrs(dgb_bench *b, int threads, const char *storage, const char *grid) {
    b->threads = threads;
    snprintf(b->storage, sizeof b->storage, "%s", storage ? storage : "");
    snprintf(b->grid, sizeof b->grid, "%s", grid ? grid : "");
}
const char *dgb_case_filter(const dgb_bench *b) { return b->only; }
bool dgb_wants_profile(const dgb_bench *b, dg_profile p) {
    return !b->profile_mask || (b->profile_mask & (1 << (p - DG_PROFILE_ES1)));
}
bool dgb_wants_size(const dgb_bench *b, int w, int h) { return !b->only_w || (b->only_w == w && b->only_h == h); }
int dgb_warmup(const dgb_bench *b) { return b->warmup; }
const char *dgb_asset_dir(const dgb_bench *b) { return b->assets; }
const char *dgb_out_dir(const dgb_bench *b) { return b->out; }

void dgb_row(dgb_bench *b, const char *suite, const char *case_name, const char *backend, const char *metric,
             double value, const char *unit) {
    if (!dgb_wants(b, case_name)) return; /* --case filters every suite's rows */
    if (b->nrows == b->cap) {
        int cap = b->cap ? b->cap * 2 : 256;
        row *r = realloc(b->rows, sizeof *r * (size_t)cap);
        if (!r) return;
        b->rows = r;
        b->cap = cap;
    }
    row *r = &b->rows[b->nrows++];
    snprintf(r->suite, sizeof r->suite, "%s", suite);
    snprintf(r->case_name, sizeof r->case_name, "%s", case_name);
    snprintf(r->backend, sizeof r->backend, "%s", backend);
    snprintf(r->metric, sizeof r->metric, "%s", metric);
    snprintf(r->unit, sizeof r->unit, "%s", unit);
    r->value = value;
    r->threads = b->threads;
    snprintf(r->storage, sizeof r->storage, "%s", b->storage);
    snprintf(r->grid, sizeof r->grid, "%s", b->grid);
}

/* ---- --compare OLD.csv: the ratio of each metric to an earlier run ---- */

typedef struct old_row {
    char key[640];
    double value;
} old_row;

/* One CSV field (quoted or not) into out; returns the rest after the comma, or NULL at the end. */
static const char *csv_field(const char *s, char *out, size_t cap) {
    size_t n = 0;
    if (*s == '"') {
        for (++s; *s && !(*s == '"' && s[1] != '"'); ++s) {
            if (*s == '"') ++s; /* "" inside quotes */
            if (n + 1 < cap) out[n++] = *s;
        }
        if (*s == '"') ++s;
    } else
        for (; *s && *s != ',' && *s != '\n' && *s != '\r'; ++s)
            if (n + 1 < cap) out[n++] = *s;
    out[n] = '\0';
    return *s == ',' ? s + 1 : NULL;
}

static void row_key(char *key, size_t cap, const char *suite, const char *c, const char *backend, const char *metric) {
    snprintf(key, cap, "%s|%s|%s|%s", suite, c, backend, metric);
}

/* Prints the ratio table; false when OLD cannot be read. */
static bool compare_with(const dgb_bench *b, const char *path, const char *out_csv) {
    FILE *f = fopen(path, "r");
    if (!f) {
        fprintf(stderr, "dmgl-bench: cannot read %s\n", path);
        return false;
    }
    old_row *old = NULL;
    int nold = 0, cap = 0;
    char line[1024];
    bool header = true;
    while (fgets(line, sizeof line, f)) {
        if (header) { /* suite,case,backend,metric,value,unit[,threads,storage,grid] */
            header = false;
            if (!strncmp(line, "suite,", 6)) continue;
        }
        char fld[5][128];
        const char *s = line;
        int k = 0;
        for (; k < 5 && s; ++k) s = csv_field(s, fld[k], sizeof fld[k]);
        if (k < 5) continue;
        if (nold == cap) {
            cap = cap ? cap * 2 : 512;
            old_row *o = realloc(old, sizeof *o * (size_t)cap);
            if (!o) break;
            old = o;
        }
        row_key(old[nold].key, sizeof old[nold].key, fld[0], fld[1], fld[2], fld[3]);
        old[nold++].value = strtod(fld[4], NULL);
    }
    fclose(f);
    FILE *oc = out_csv ? fopen(out_csv, "w") : NULL;
    if (oc) fprintf(oc, "suite,case,backend,metric,old,new,ratio\n");
    printf("\n## compared with %s (new / old; for times lower is better, for rates higher)\n\n"
           "| suite | case | backend | metric | old | new | new/old |\n|---|---|---|---|---:|---:|---:|\n", path);
    int matched = 0;
    for (int r = 0; r < b->nrows; ++r) {
        const row *x = &b->rows[r];
        char key[640];
        row_key(key, sizeof key, x->suite, x->case_name, x->backend, x->metric);
        for (int i = 0; i < nold; ++i)
            if (!strcmp(old[i].key, key)) {
                double ratio = old[i].value != 0 ? x->value / old[i].value : 0;
                printf("| %s | %s | %s | %s | %.4g | %.4g | %.3f |\n", x->suite, x->case_name, x->backend, x->metric,
                       old[i].value, x->value, ratio);
                if (oc)
                    fprintf(oc, "%s,\"%s\",%s,%s,%.6g,%.6g,%.6g\n", x->suite, x->case_name, x->backend, x->metric,
                            old[i].value, x->value, ratio);
                matched++;
                break;
            }
    }
    printf("\n%d of %d rows matched a row of %s\n", matched, b->nrows, path);
    if (oc) fclose(oc);
    free(old);
    return true;
}

void dgb_progress(dgb_bench *b, const char *fmt, ...) {
    (void)b;
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "  ");
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
}

dg_context *dgb_context_sized(dgb_bench *b, dg_profile profile, int w, int h) {
    for (int i = 0; i < b->nctx; ++i)
        if (b->ctxs[i].profile == profile && b->ctxs[i].w == w && b->ctxs[i].h == h) {
            if (b->ctxs[i].ctx) dg_context_make_current(b->ctxs[i].ctx);
            return b->ctxs[i].ctx;
        }
    if (b->nctx == 24) { /* drop the oldest */
        dg_context_destroy(b->ctxs[0].ctx);
        memmove(&b->ctxs[0], &b->ctxs[1], sizeof b->ctxs[0] * 23);
        b->nctx--;
    }
    ctx_entry *e = &b->ctxs[b->nctx++];
    memset(e, 0, sizeof *e);
    e->profile = profile;
    e->w = w;
    e->h = h;
    dg_context_desc d;
    memset(&d, 0, sizeof d);
    d.profile = profile;
    d.width = w;
    d.height = h;
    d.samples = b->samples;
    d.platform = b->platform;
    if (dg_context_create(&d, &e->ctx) != DG_OK) {
        e->failed = true;
        fprintf(stderr, "  %s unavailable: %s\n", dg_profile_name(profile), dg_last_error());
    }
    return e->ctx;
}

dg_context *dgb_context(dgb_bench *b, dg_profile profile) { return dgb_context_sized(b, profile, 256, 256); }

double dgb_median(double *s, int n) { return dgs_median(s, n); }

const char *dgb_cpu_name(void) {
    static char name[160];
    if (name[0]) return name;
    snprintf(name, sizeof name, "unknown CPU");
    FILE *f = fopen("/proc/cpuinfo", "r");
    if (!f) return name;
    char line[512];
    while (fgets(line, sizeof line, f))
        if (!strncmp(line, "model name", 10)) {
            char *c = strchr(line, ':');
            if (c) {
                c += 2;
                c[strcspn(c, "\n")] = '\0';
                snprintf(name, sizeof name, "%s", c);
            }
            break;
        }
    fclose(f);
    return name;
}

/* A scene being timed: its state and animation clock. */
typedef struct timed_scene {
    const dgs_scene *s;
    dgs_params p;
    void *state;
    bool ok;
    double *t; /* frame times of the current round */
} timed_scene;

static bool timed_init(dgb_bench *b, dg_context *ctx, timed_scene *ts, const dgs_scene *s, int w, int h,
                       const char *arg, int frame_count) {
    memset(ts, 0, sizeof *ts);
    ts->s = s;
    ts->p.width = w;
    ts->p.height = h;
    ts->p.dt = 1.0f / 30.0f;
    ts->p.asset_dir = b->assets;
    ts->p.arg = arg;
    ts->p.frame_count = frame_count;
    ts->state = s->state_size ? calloc(1, s->state_size) : NULL;
    ts->t = calloc((size_t)(b->frames + b->warmup), sizeof *ts->t);
    dg_context_bind_default(ctx);
    ts->ok = ts->t && (!s->state_size || ts->state) && (!s->init || s->init(ctx, ts->state, &ts->p) == DG_OK);
    if (!ts->ok) fprintf(stderr, "  %s failed: %s\n", s->name, dg_last_error());
    return ts->ok;
}

/* Run n frames; their median, or -1. */
static double timed_frames(dg_context *ctx, timed_scene *ts, int n) {
    for (int k = 0; ts->ok && k < n; ++k) {
        ts->p.time = (float)ts->p.frame * ts->p.dt;
        dg_context_bind_default(ctx);
        dg_context_finish_frame(ctx);
        if (ts->s->frame(ctx, ts->state, &ts->p) != DG_OK) {
            fprintf(stderr, "  %s failed: %s\n", ts->s->name, dg_last_error());
            ts->ok = false;
        }
        ts->t[k] = dg_context_finish_frame(ctx);
        ts->p.frame++;
    }
    return ts->ok ? dgb_median(ts->t, n) : -1.0;
}

/* Two more frames with GL call counting on: the first starts the count, the
 * second is the one kept (a steady frame, like the timed ones). */
static void count_gl(dgb_bench *b, dg_context *ctx, timed_scene *ts) {
    b->gl_ok = false;
    if (!ts->ok || !dg_gl_count_enable(true)) {
        dg_gl_count_enable(false);
        return;
    }
    timed_frames(ctx, ts, 2);
    dg_gl_count_enable(false);
    if (!ts->ok || dg_context_gl_stats(ctx, &b->gl) != DG_OK || b->gl.frames < 1) return;
    int nf = dgi_glc_function_count();
    if (!b->gl_fn_calls) b->gl_fn_calls = calloc((size_t)nf, sizeof *b->gl_fn_calls);
    if (!b->gl_fn_redundant) b->gl_fn_redundant = calloc((size_t)nf, sizeof *b->gl_fn_redundant);
    if (!b->gl_fn_reverted) b->gl_fn_reverted = calloc((size_t)nf, sizeof *b->gl_fn_reverted);
    if (!b->gl_fn_calls || !b->gl_fn_redundant || !b->gl_fn_reverted) return;
    for (int i = 0; i < nf; ++i)
        dgi_glc_last_frame_function(ctx, i, &b->gl_fn_calls[i], &b->gl_fn_redundant[i], &b->gl_fn_reverted[i]);
    b->gl_ok = true;
}

bool dgb_last_gl_stats(const dgb_bench *b, dg_gl_stats *out) {
    if (b->gl_ok) *out = b->gl;
    return b->gl_ok;
}

bool dgb_last_gl_function(const dgb_bench *b, int fn, uint32_t *calls, uint32_t *redundant, uint32_t *reverted) {
    if (!b->gl_ok || fn < 0 || fn >= dgi_glc_function_count()) return false;
    if (calls) *calls = b->gl_fn_calls[fn];
    if (redundant) *redundant = b->gl_fn_redundant[fn];
    if (reverted) *reverted = b->gl_fn_reverted[fn];
    return true;
}

void dgb_gl_rows(dgb_bench *b, const char *suite, const char *case_name, const char *backend, const dg_gl_stats *s) {
    char metric[48];
    dgb_row(b, suite, case_name, backend, "gl_calls", s->calls, "calls/frame");
    for (int k = 0; k < DG_GL_CALL_KIND_COUNT; ++k) {
        snprintf(metric, sizeof metric, "gl_calls_%s", dg_gl_call_kind_name((dg_gl_call_kind)k));
        dgb_row(b, suite, case_name, backend, metric, s->by_kind[k], "calls/frame");
    }
    dgb_row(b, suite, case_name, backend, "gl_redundant", s->redundant, "calls/frame");
    for (int k = 0; k < DG_GL_CALL_KIND_COUNT; ++k) {
        snprintf(metric, sizeof metric, "gl_redundant_%s", dg_gl_call_kind_name((dg_gl_call_kind)k));
        dgb_row(b, suite, case_name, backend, metric, s->redundant_by_kind[k], "calls/frame");
    }
    dgb_row(b, suite, case_name, backend, "gl_reverted", s->reverted, "calls/frame");
}

static void timed_destroy(dg_context *ctx, timed_scene *ts) {
    if (ts->s && ts->s->destroy && ts->s->init) ts->s->destroy(ctx, ts->state);
    free(ts->state);
    free(ts->t);
}

double dgb_time_scene(dgb_bench *b, dg_context *ctx, const dgs_scene *s, int w, int h, const char *arg) {
    timed_scene ts;
    double med = -1.0;
    if (timed_init(b, ctx, &ts, s, w, h, arg, b->warmup + b->frames)) {
        timed_frames(ctx, &ts, b->warmup);
        med = timed_frames(ctx, &ts, b->frames);
        count_gl(b, ctx, &ts);
    } else b->gl_ok = false;
    timed_destroy(ctx, &ts);
    return med;
}

void dgb_time_scene_pair(dgb_bench *b, dg_context *ctx, const dgs_scene *a, const char *arg_a, const dgs_scene *c,
                         const char *arg_c, int w, int h, double *ta, double *tc) {
    /* rounds of a few frames each, alternating: both scenes see the same
     * moments of a shared machine, and a round disturbed by other load
     * only loses against the best round */
    const int per = b->frames < 6 ? b->frames : 6, rounds = b->frames / per;
    timed_scene A, C;
    *ta = *tc = -1.0;
    bool oka = timed_init(b, ctx, &A, a, w, h, arg_a, b->warmup + rounds * per);
    bool okc = timed_init(b, ctx, &C, c, w, h, arg_c, b->warmup + rounds * per);
    if (oka && okc) {
        timed_frames(ctx, &A, b->warmup);
        timed_frames(ctx, &C, b->warmup);
        for (int r = 0; r < rounds; ++r) {
            double x = timed_frames(ctx, &A, per), y = timed_frames(ctx, &C, per);
            if (x > 0 && (*ta < 0 || x < *ta)) *ta = x;
            if (y > 0 && (*tc < 0 || y < *tc)) *tc = y;
        }
        if (!A.ok) *ta = -1.0;
        if (!C.ok) *tc = -1.0;
        count_gl(b, ctx, &A);
    } else b->gl_ok = false;
    timed_destroy(ctx, &A);
    timed_destroy(ctx, &C);
}

static void usage(FILE *f) {
    fprintf(f, "usage: dmgl-bench [--suite NAME]... [--case TEXT] [--profile P]... [--size WxH] [--csv FILE]\n"
               "                  [--out DIR] [--quick] [--frames N] [--compare OLD.csv] [--platform P]\n"
               "Suites: effects, fluid2d, volume, antialias (default: all). Prints markdown tables, writes\n"
               "CSV rows suite,case,backend,metric,value,unit,threads,storage,grid (default\n"
               "out/bench/results.csv)\n"
               "and plot PNGs into DIR (default out/bench). Frame times are medians of N frames\n"
               "after warm-up, each synchronised with glFinish.\n"
               "  --quick     few frames and sizes (a smoke run)\n"
               "  --frames N  timed frames per case (default 30, quick 5)\n"
               "  --case TEXT only the cases whose name contains TEXT, in every suite (effects:\n"
               "              or the one scene named TEXT exactly)\n"
               "  --compare OLD.csv  print each metric's ratio to OLD's row of the same\n"
               "              suite, case, backend and metric (and write DIR/compare.csv)\n"
               "  --profile P effects suite: only profile P (es1, es2, es3; may repeat)\n"
               "  --size WxH  effects suite: only that frame size (320x240 or 1280x720)\n"
               "  --samples N anti-aliasing samples of every context (1 off; default 0: the library's 4)\n"
               "  --assets D  folder with models/ (default: DMGL's own, dg_asset_dir())\n"
               "  --platform P  EGL platform: auto (default), surfaceless, device (headless\n"
               "              NVIDIA and other GPUs without a display) or pbuffer\n");
}

int main(int argc, char **argv) {
    dgb_bench b;
    memset(&b, 0, sizeof b);
    b.out = "out/bench";
    b.assets = NULL;
    const char *csv = NULL, *compare = NULL, *suites[16];
    int nsuites = 0, frames = 0;
    for (int i = 1; i < argc; ++i) {
        const char *a = argv[i];
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            usage(stdout);
            return 0;
        } else if (!strcmp(a, "--suite") && i + 1 < argc && nsuites < 16) suites[nsuites++] = argv[++i];
        else if (!strcmp(a, "--csv") && i + 1 < argc) csv = argv[++i];
        else if (!strcmp(a, "--out") && i + 1 < argc) b.out = argv[++i];
        else if (!strcmp(a, "--assets") && i + 1 < argc) b.assets = argv[++i];
        else if (!strcmp(a, "--quick")) b.quick = true;
        else if (!strcmp(a, "--samples") && i + 1 < argc) b.samples = atoi(argv[++i]); /* 0..16: dg_context_create checks */
        else if (!strcmp(a, "--case") && i + 1 < argc) b.only = argv[++i];
        else if (!strcmp(a, "--compare") && i + 1 < argc) compare = argv[++i];
        else if (!strcmp(a, "--frames") && i + 1 < argc) frames = atoi(argv[++i]);
        else if (!strcmp(a, "--profile") && i + 1 < argc) {
            const char *name = argv[++i];
            int bit = !strcmp(name, "es1") ? 1 : !strcmp(name, "es2") ? 2 : !strcmp(name, "es3") ? 4 : 0;
            if (!bit) {
                fprintf(stderr, "dmgl-bench: unknown profile %s (es1, es2 or es3)\n", name);
                return 2;
            }
            b.profile_mask |= bit;
        } else if (!strcmp(a, "--platform") && i + 1 < argc) {
            const char *name = argv[++i];
            if (!strcmp(name, "auto")) b.platform = DG_PLATFORM_AUTO;
            else if (!strcmp(name, "surfaceless")) b.platform = DG_PLATFORM_SURFACELESS;
            else if (!strcmp(name, "device")) b.platform = DG_PLATFORM_DEVICE;
            else if (!strcmp(name, "pbuffer")) b.platform = DG_PLATFORM_PBUFFER;
            else {
                fprintf(stderr, "dmgl-bench: unknown platform %s (auto, surfaceless, device, pbuffer)\n", name);
                return 2;
            }
        } else if (!strcmp(a, "--size") && i + 1 < argc) {
            const char *size = argv[++i];
            if (sscanf(size, "%dx%d", &b.only_w, &b.only_h) != 2 || b.only_w <= 0 || b.only_h <= 0) {
                fprintf(stderr, "dmgl-bench: bad size %s (WxH)\n", size);
                return 2;
            }
        }
        else {
            fprintf(stderr, "dmgl-bench: unknown argument %s\n", a);
            usage(stderr);
            return 2;
        }
    }
    for (int i = 0; i < nsuites; ++i) {
        bool known = false;
        for (int k = 0; k < NSUITES; ++k) known |= !strcmp(suites[i], k_suites[k].name);
        if (!known) {
            fprintf(stderr, "dmgl-bench: unknown suite %s\n", suites[i]);
            return 2;
        }
    }
    b.frames = frames > 0 ? frames : b.quick ? 5 : 30;
    b.warmup = b.quick ? 2 : 5;
    if (dgs_mkdirs(b.out) != 0) {
        fprintf(stderr, "dmgl-bench: cannot create %s\n", b.out);
        return 1;
    }
    dgs_register_all();
    printf("# DMGL bench\n\nCPU: %s\n", dgb_cpu_name());
    for (int p = DG_PROFILE_ES1; p <= DG_PROFILE_ES3; ++p) {
        dg_context *ctx = dgb_context(&b, (dg_profile)p);
        if (ctx)
            printf("%s: %s (%s), EGL platform %s\n", dg_profile_name((dg_profile)p), dg_context_caps(ctx)->renderer,
                   dg_context_caps(ctx)->version, dg_context_platform_name(ctx));
    }
    for (int k = 0; k < NSUITES; ++k) {
        bool run = nsuites == 0;
        for (int i = 0; i < nsuites; ++i) run |= !strcmp(suites[i], k_suites[k].name);
        if (!run) continue;
        fprintf(stderr, "suite %s\n", k_suites[k].name);
        dgb_case_attrs(&b, 1, NULL, NULL);
        int first = b.nrows;
        k_suites[k].fn(&b);
        if (b.nrows > first) {
            printf("\n## %s\n\n| case | backend | threads | storage | grid | metric | value | unit |\n"
                   "|---|---|---:|---|---|---|---:|---|\n",
                   k_suites[k].name);
            for (int r = first; r < b.nrows; ++r)
                printf("| %s | %s | %d | %s | %s | %s | %.4g | %s |\n", b.rows[r].case_name, b.rows[r].backend,
                       b.rows[r].threads, b.rows[r].storage, b.rows[r].grid, b.rows[r].metric, b.rows[r].value,
                       b.rows[r].unit);
        }
    }
    char path[4096];
    if (!csv) {
        snprintf(path, sizeof path, "%s/results.csv", b.out);
        csv = path;
    }
    FILE *f = fopen(csv, "w");
    if (!f) {
        fprintf(stderr, "dmgl-bench: cannot write %s\n", csv);
        return 1;
    }
    fprintf(f, "suite,case,backend,metric,value,unit,threads,storage,grid\n");
    for (int r = 0; r < b.nrows; ++r)
        fprintf(f, "%s,\"%s\",%s,%s,%.6g,%s,%d,%s,%s\n", b.rows[r].suite, b.rows[r].case_name, b.rows[r].backend,
                b.rows[r].metric, b.rows[r].value, b.rows[r].unit, b.rows[r].threads, b.rows[r].storage,
                b.rows[r].grid);
    fclose(f);
    printf("\nwrote %s (%d rows)\n", csv, b.nrows);
    int status = 0;
    if (compare) {
        char cpath[4096];
        snprintf(cpath, sizeof cpath, "%s/compare.csv", b.out);
        if (!compare_with(&b, compare, cpath)) status = 1;
    }
    for (int i = 0; i < b.nctx; ++i) dg_context_destroy(b.ctxs[i].ctx);
    free(b.rows);
    free(b.gl_fn_calls);
    free(b.gl_fn_redundant);
    free(b.gl_fn_reverted);
    return status;
}
