/* Suite "volume", solver half: simulation steps per second of the 3D fluid
 * solver per engine at 32^3, 64^3 and 128^3, for rising smoke (a source
 * splat every step, buoyancy, vorticity confinement, semi-Lagrangian
 * advection, 20 Jacobi sweeps warm-started):
 *   cpu  CPU engine on one thread (target: 32^3 at 500 steps/s or more) and
 *        on two threads;
 *   es2  GPU engine, half-float slice atlas (one draw per pass);
 *   es3  GPU engine, float 3D textures (one draw per layer and pass), and
 *        the float atlas for comparison.
 * Each GPU step ends with glFinish, so its time includes the GPU's work.
 * Also on the CPU engine at 32^3 and 64^3: MacCormack advection and
 * multigrid (2 V-cycles) variants, and the divergence a projection of a
 * random field reaches against its solve time, Jacobi against multigrid,
 * at 64^3. Plots: steps/s against grid size per engine, divergence against
 * solve time. Render-time detail: at 32^3 and 64^3, a frame (step, hand-over,
 * ray march into 256x256 on ES 3) with the 2x detail field against the
 * plain frame, CPU engine and GPU engine (es3 atlas), as a ratio of process
 * CPU time (llvmpipe's threads included), the two alternating. */
#include "bench.h"
#include "fluid/fluid3d_internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define SUITE "volume"
#define NSIZES 3
#define NENGINES 5

static const int k_sizes[NSIZES] = {32, 64, 128};

typedef struct engine_case {
    const char *label;       /* plot series */
    const char *variant;     /* case name suffix, "" for none */
    dg_profile profile;      /* DG_PROFILE_DEFAULT: CPU engine */
    int threads;
    dg_fluid3d_storage storage;
} engine_case;

static const engine_case k_engines[NENGINES] = {
    {"cpu, 1 thread", "", DG_PROFILE_DEFAULT, 1, DG_FLUID3D_STORAGE_AUTO},
    {"cpu, 2 threads", " threads=2", DG_PROFILE_DEFAULT, 2, DG_FLUID3D_STORAGE_AUTO},
    {"es2 gpu, half atlas", "", DG_PROFILE_ES2, 1, DG_FLUID3D_STORAGE_ATLAS},
    {"es3 gpu, 3D textures", "", DG_PROFILE_ES3, 1, DG_FLUID3D_STORAGE_TEXTURE_3D},
    {"es3 gpu, atlas", " atlas", DG_PROFILE_ES3, 1, DG_FLUID3D_STORAGE_ATLAS},
};

static dg_fluid3d_params smoke_params(void) {
    dg_fluid3d_params p;
    memset(&p, 0, sizeof p);
    p.buoyancy_temperature = 4.0f;
    p.buoyancy_density = 0.5f;
    p.vorticity = 2.0f;
    p.temperature_dissipation = 0.2f;
    p.open_faces = DG_FLUID3D_OPEN_POS_Y;
    return p;
}

static void source(dg_fluid3d *f, int n, int step) {
    dg_fluid3d_splat_desc s;
    memset(&s, 0, sizeof s);
    s.position = dg_v3(0.5f * (float)n + 0.1f * (float)n * sinf(0.3f * (float)step), 0.15f * (float)n, 0.5f * (float)n);
    s.radius = 0.08f * (float)n;
    s.velocity = dg_v3(0.0f, 0.5f * (float)n, 0.0f);
    s.density = 0.2f;
    s.temperature = 0.3f;
    dg_fluid3d_splat(f, &s);
}

/* Median seconds per step after warm-up; ctx (GPU engine) is finished after
 * each step. Fewer steps when one is slow, so the suite stays in minutes.
 * cpu_s (optional) receives the process CPU time per timed step: on a
 * shared machine it shows a one-thread CPU engine's cost without the time
 * spent waiting for the core. */
static double time_steps_cpu(dgb_bench *b, dg_fluid3d *f, dg_context *ctx, int n, int *draws, double *cpu_s) {
    int warm = dgb_warmup(b) < 2 ? dgb_warmup(b) : 2, frames = dgb_frames(b);
    double first = 0.0;
    int total = warm + frames;
    double *t = (double *)calloc((size_t)total, sizeof *t);
    if (!t) return -1.0;
    int timed = 0;
    clock_t c0 = 0;
    for (int s = 0; s < total; s++) {
        if (s == total - frames) c0 = clock();
        source(f, n, s);
        if (ctx) dg_context_finish_frame(ctx);
        double t0 = dg_time_seconds();
        if (dg_fluid3d_step(f, 1.0f / 30.0f) != DG_OK) {
            fprintf(stderr, "  fluid3d step failed: %s\n", dg_last_error());
            free(t);
            return -1.0;
        }
        if (ctx) dg_context_finish_frame(ctx);
        double dt = dg_time_seconds() - t0;
        if (s == 0) {
            first = dt;
            /* Budget: about two seconds of timed steps per case, at least 2. */
            int fit = (int)(2.0 / (first > 1e-6 ? first : 1e-6));
            if (fit < frames) frames = fit < 2 ? 2 : fit;
            if (first > 2.0) warm = 0;
            total = (warm > 1 ? warm : 1) + frames;
        }
        if (s >= total - frames) t[timed++] = dt;
    }
    if (cpu_s) *cpu_s = timed ? (double)(clock() - c0) / CLOCKS_PER_SEC / timed : 0.0;
    if (draws) {
        dg_fluid3d_stats st;
        dg_fluid3d_get_stats(f, &st);
        *draws = st.passes;
    }
    double med = dgb_median(t, timed);
    free(t);
    return med;
}

static dgb_bench *g_bench; /* for create() to set the rows' attributes */

static dg_fluid3d *create(dg_context *ctx, int n, const engine_case *e, const dg_fluid3d_params *p) {
    dg_fluid3d_desc d;
    memset(&d, 0, sizeof d);
    d.width = d.height = d.depth = n;
    d.engine = ctx ? DG_FLUID3D_ENGINE_GPU : DG_FLUID3D_ENGINE_CPU;
    d.storage = e->storage;
    d.threads = e->threads;
    d.params = *p;
    dg_fluid3d *f = NULL;
    if (dg_fluid3d_create(ctx, &d, &f) != DG_OK) {
        fprintf(stderr, "  fluid3d %d^3 %s unavailable: %s\n", n, e->label, dg_last_error());
        return NULL;
    }
    /* the rows that follow state what this simulation runs with */
    dg_fluid3d_info info;
    if (g_bench && dg_fluid3d_get_info(f, &info) == DG_OK) {
        char grid[24];
        snprintf(grid, sizeof grid, "%d^3", n);
        dgb_case_attrs(g_bench, info.threads, dg_fluid3d_storage_name(info.storage), grid);
    }
    return f;
}

static void steps_table(dgb_bench *b, double steps[NENGINES][NSIZES]) {
    dg_fluid3d_params smoke = smoke_params();
    for (int si = 0; si < NSIZES; si++) {
        int n = k_sizes[si];
        for (int ei = 0; ei < NENGINES; ei++) {
            const engine_case *e = &k_engines[ei];
            steps[ei][si] = 0.0;
            bool gpu = e->profile != DG_PROFILE_DEFAULT;
            /* llvmpipe needs ~10 s for one 128^3 GPU step: full runs only,
             * and the atlas comparison only at 32^3. */
            if (gpu && n == 128 && dgb_quick(b)) continue;
            if (ei == 4 && n != 32) continue;
            if (ei == 1 && n == 128 && dgb_quick(b)) continue;
            char family[96];
            snprintf(family, sizeof family, "fluid3d %d^3 iters=20 smoke%s", n, e->variant);
            if (!dgb_wants_family(b, family)) continue;
            dg_context *ctx = gpu ? dgb_context(b, e->profile) : NULL;
            if (gpu && !ctx) continue;
            dgb_progress(b, "volume solver %d^3 %s", n, e->label);
            dg_fluid3d *f = create(ctx, n, e, &smoke);
            if (!f) continue;
            int draws = 0;
            double cpu_t = 0.0;
            double t = time_steps_cpu(b, f, ctx, n, &draws, &cpu_t);
            dg_fluid3d_info info;
            dg_fluid3d_get_info(f, &info);
            dg_fluid3d_destroy(f);
            if (t <= 0.0) continue;
            char cname[96];
            snprintf(cname, sizeof cname, "fluid3d %d^3 iters=20 smoke%s", n, e->variant);
            const char *backend = gpu ? dg_profile_name(e->profile) : "cpu";
            steps[ei][si] = 1.0 / t;
            dgb_row(b, SUITE, cname, backend, "steps_per_s", 1.0 / t, "steps/s");
            dgb_row(b, SUITE, cname, backend, "step_time", 1e3 * t, "ms");
            if (gpu) {
                dgb_row(b, SUITE, cname, backend, "draws_per_step", draws, "draws");
                dgb_row(b, SUITE, cname, backend, "texture_memory", (double)info.texture_bytes / (1024.0 * 1024.0), "MiB");
                dgb_row(b, SUITE, cname, backend, "texture_memory_ratio",
                        (double)info.texture_bytes / (double)info.minimal_bytes, "x");
            }
            if (!gpu && e->threads == 1 && cpu_t > 0.0) {
                dgb_row(b, SUITE, cname, backend, "step_cpu_time", 1e3 * cpu_t, "ms");
                dgb_row(b, SUITE, cname, backend, "steps_per_cpu_s", 1.0 / cpu_t, "steps/s");
            }
            if (!gpu && e->threads == 1 && n == 32) dgb_row(b, SUITE, cname, backend, "target_steps_per_s", 500.0, "steps/s");
            if (ei == 3 && n == 32) { /* 3D textures: several layers per draw (MRT) against one */
                dgi_f3_gpu_layers_per_draw = 1;
                dg_fluid3d *one = create(ctx, n, e, &smoke);
                dgi_f3_gpu_layers_per_draw = 0;
                int draws1 = 0;
                double t1 = one ? time_steps_cpu(b, one, ctx, n, &draws1, NULL) : -1.0;
                dg_fluid3d_destroy(one);
                if (t1 > 0.0) {
                    snprintf(cname, sizeof cname, "fluid3d %d^3 iters=20 smoke, one layer per draw", n);
                    dgb_row(b, SUITE, cname, backend, "steps_per_s", 1.0 / t1, "steps/s");
                    dgb_row(b, SUITE, cname, backend, "draws_per_step", draws1, "draws");
                    dgb_row(b, SUITE, cname, backend, "layers_per_draw_speedup", t1 / t, "x");
                }
            }
        }
    }
}

/* CPU variants: the other advection and pressure solvers. */
static void variants(dgb_bench *b) {
    static const engine_case one = {"cpu", "", DG_PROFILE_DEFAULT, 1, DG_FLUID3D_STORAGE_AUTO};
    for (int si = 0; si < 2; si++) {
        int n = k_sizes[si];
        for (int v = 0; v < 3; v++) {
            dg_fluid3d_params p = smoke_params();
            const char *name = "maccormack";
            if (v == 0) p.advection = DG_FLUID3D_ADVECT_MACCORMACK;
            if (v == 1) {
                p.pressure = DG_FLUID3D_PRESSURE_MULTIGRID;
                name = "multigrid cycles=2";
            }
            if (v == 2) {
                p.vorticity = 0.0f;
                name = "no vorticity";
            }
            char family[96];
            snprintf(family, sizeof family, "fluid3d %d^3 smoke %s", n, name);
            if (!dgb_wants_family(b, family)) continue;
            dgb_progress(b, "volume solver %d^3 cpu %s", n, name);
            dg_fluid3d *f = create(NULL, n, &one, &p);
            if (!f) continue;
            double cpu_t = 0.0;
            double t = time_steps_cpu(b, f, NULL, n, NULL, &cpu_t);
            dg_fluid3d_destroy(f);
            if (t <= 0.0) continue;
            char cname[96];
            snprintf(cname, sizeof cname, "fluid3d %d^3 smoke %s%s", n, name, v == 1 ? "" : " iters=20");
            dgb_row(b, SUITE, cname, "cpu", "steps_per_s", 1.0 / t, "steps/s");
            dgb_row(b, SUITE, cname, "cpu", "step_time", 1e3 * t, "ms");
            if (cpu_t > 0.0) dgb_row(b, SUITE, cname, "cpu", "steps_per_cpu_s", 1.0 / cpu_t, "steps/s");
        }
    }
}

/* A random velocity field with energy at all scales, as face values. */
static float *random_faces(int n) {
    size_t cells = (size_t)n * n * n;
    float *v = (float *)malloc(3 * cells * sizeof(float));
    if (!v) return NULL;
    uint32_t s = 12345u;
    size_t e = 0;
    for (int z = 0; z < n; z++)
        for (int y = 0; y < n; y++)
            for (int x = 0; x < n; x++, e++) {
                float X = 6.2831853f * (x + 0.5f) / n, Y = 6.2831853f * (y + 0.5f) / n, Z = 6.2831853f * (z + 0.5f) / n;
                for (int c = 0; c < 3; c++) {
                    s = s * 1664525u + 1013904223u;
                    float r = (float)(s >> 8) / 16777216.0f - 0.5f;
                    float smooth = c == 0 ? sinf(Y) * cosf(Z) : (c == 1 ? sinf(Z) * cosf(X) : sinf(X) * cosf(Y));
                    v[3 * e + c] = smooth + 0.5f * sinf(2.0f * (c == 0 ? X : (c == 1 ? Y : Z))) + 0.5f * r;
                }
            }
    return v;
}

#define NJ 7
#define NM 5

/* Divergence reached per solve time at 64^3 (CPU engine, cold start). */
static void residual_per_ms(dgb_bench *b) {
    const int n = 64;
    size_t cells = (size_t)n * n * n;
    float *faces = random_faces(n);
    if (!faces) return;
    static const int jac[NJ] = {5, 10, 20, 40, 80, 160, 320};
    static const int mg[NM] = {1, 2, 3, 4, 6};
    double jx[NJ], jy[NJ], mx[NM], my[NM];
    int nj = 0, nm = 0;
    static const engine_case one = {"cpu", "", DG_PROFILE_DEFAULT, 1, DG_FLUID3D_STORAGE_AUTO};
    for (int solver = 0; solver < 2; solver++) {
        int count = solver ? NM : NJ;
        if (dgb_quick(b)) count = solver ? 3 : 4;
        for (int i = 0; i < count; i++) {
            dg_fluid3d_params p;
            memset(&p, 0, sizeof p);
            p.pressure = solver ? DG_FLUID3D_PRESSURE_MULTIGRID : DG_FLUID3D_PRESSURE_JACOBI;
            p.iterations = solver ? mg[i] : jac[i];
            p.cold_start = true;
            dgb_progress(b, "volume solver 64^3 projection %s %d", solver ? "multigrid" : "jacobi", p.iterations);
            dg_fluid3d *f = create(NULL, n, &one, &p);
            if (!f) continue;
            /* Best of three solves: the solve time without the other work of the step. */
            double best = 1e30;
            dg_fluid3d_divergence d = {0, 0};
            for (int rep = 0; rep < 3; rep++) {
                dg_fluid3d_write(f, DG_FLUID3D_VELOCITY_FACES, faces, 3 * cells);
                dg_fluid3d_step(f, 1e-6f);
                dg_fluid3d_stats st;
                dg_fluid3d_get_stats(f, &st);
                if (st.pressure_seconds < best) best = st.pressure_seconds;
                dg_fluid3d_measure_divergence(f, &d);
            }
            dg_fluid3d_destroy(f);
            char cname[96];
            snprintf(cname, sizeof cname, "fluid3d 64^3 projection %s %s=%d", solver ? "multigrid" : "jacobi",
                     solver ? "cycles" : "iters", p.iterations);
            dgb_row(b, SUITE, cname, "cpu", "divergence_rms", d.rms, "1/s");
            dgb_row(b, SUITE, cname, "cpu", "solve_time", 1e3 * best, "ms");
            if (solver) {
                mx[nm] = 1e3 * best;
                my[nm++] = d.rms;
            } else {
                jx[nj] = 1e3 * best;
                jy[nj++] = d.rms;
            }
        }
    }
    free(faces);
    dgb_series series[2] = {{"jacobi", jx, jy, nj}, {"multigrid (red-black Gauss-Seidel)", mx, my, nm}};
    char path[4096];
    snprintf(path, sizeof path, "%s/volume_solver_divergence.png", dgb_out_dir(b));
    dgb_plot_desc pd;
    memset(&pd, 0, sizeof pd);
    pd.title = "3D projection at 64^3, CPU: divergence left";
    pd.x_label = "solve time (ms, log)";
    pd.y_label = "rms divergence (1/s, log)";
    pd.log_x = pd.log_y = true;
    dgb_plot_png(path, &pd, series, 2);
}

/* ---- render-time detail ------------------------------------------------------ */

static double proc_seconds(void) {
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Process CPU seconds per frame: step, hand-over (the detail field at
 * factor when factor > 1) and a ray march of it. */
static double detail_frames(dg_context *ctx, dg_fluid3d *f, int n, int factor, dg_volume_renderer *r, dg_volume *vol,
                            const dg_transfer_function *tf, int frames, int *step) {
    const int m = factor > 1 ? factor * n : n;
    const size_t count = (size_t)m * m * m;
    dg_volume_view v;
    memset(&v, 0, sizeof v);
    v.model = dg_mat4_identity();
    v.view = dg_mat4_look_at(dg_v3(1.6f, 1.2f, 2.0f), dg_v3(0, 0, 0), dg_v3(0, 1, 0));
    v.projection = dg_mat4_ortho(-0.9f, 0.9f, -0.9f, 0.9f, 0.1f, 20.0f);
    dg_fluid3d_detail_desc dd;
    memset(&dd, 0, sizeof dd);
    dd.factor = factor;
    dg_context_bind_default(ctx);
    dg_context_finish_frame(ctx);
    double t0 = proc_seconds();
    for (int k = 0; k < frames; ++k, ++*step) {
        source(f, n, *step);
        dg_fluid3d_step(f, 1.0f / 30.0f);
        dd.phase = 0.05f * (float)*step;
        if (factor > 1)
            dg_fluid3d_read_detail(f, DG_FLUID3D_DENSITY, &dd, dg_volume_density(vol), count);
        else
            dg_fluid3d_read(f, DG_FLUID3D_DENSITY, dg_volume_density(vol), count);
        dg_volume_touch(vol);
        dg_clear(ctx, 0.1f, 0.1f, 0.12f, 1.0f);
        dg_volume_renderer_draw(r, vol, tf, &v, NULL);
        dg_context_finish_frame(ctx);
    }
    return (proc_seconds() - t0) / frames;
}

static void detail_cost(dgb_bench *b) {
    dg_context *ctx = dgb_context_sized(b, DG_PROFILE_ES3, 256, 256);
    if (!ctx) return;
    const bool quick = dgb_quick(b);
    for (int s = 0; s < 2; ++s) {
        const int n = k_sizes[s];
        for (int gpu = 0; gpu < 2; ++gpu) {
            const engine_case *e = gpu ? &k_engines[4] : &k_engines[0];
            char cname[96];
            snprintf(cname, sizeof cname, "fluid3d %d^3 detail x2%s", n, e->variant);
            if (!dgb_wants(b, cname)) continue;
            dgb_progress(b, "%s (%s)", cname, e->label);
            dg_fluid3d_params p = smoke_params();
            dg_fluid3d *f = create(gpu ? ctx : NULL, n, e, &p);
            if (!f) continue;
            dg_volume_desc vp = {n, n, n, {0, 0, 0}, false}, vf = {2 * n, 2 * n, 2 * n, {0, 0, 0}, false};
            dg_volume *plain = NULL, *fine = NULL;
            dg_transfer_function *tf = NULL;
            dg_volume_renderer *r = NULL;
            dg_transfer_function_desc td = dg_transfer_function_smoke(4.0f);
            if (dg_volume_create(&vp, &plain) == DG_OK && dg_volume_create(&vf, &fine) == DG_OK &&
                dg_transfer_function_create(&td, &tf) == DG_OK && dg_volume_renderer_create(ctx, NULL, &r) == DG_OK) {
                int step = 0;
                for (int k = 0; k < 20; ++k) source(f, n, step++), dg_fluid3d_step(f, 1.0f / 30.0f); /* a plume */
                detail_frames(ctx, f, n, 1, r, plain, tf, 1, &step); /* programs, uploads */
                detail_frames(ctx, f, n, 2, r, fine, tf, 1, &step);
                double tp = 1e30, td2 = 1e30;
                const int frames = quick ? 2 : (n <= 32 ? 6 : 3);
                for (int round = 0; round < (quick ? 1 : 3); ++round) {
                    double a = detail_frames(ctx, f, n, 1, r, plain, tf, frames, &step);
                    double c = detail_frames(ctx, f, n, 2, r, fine, tf, frames, &step);
                    tp = a < tp ? a : tp;
                    td2 = c < td2 ? c : td2;
                }
                dgb_row(b, SUITE, cname, gpu ? "es3" : "cpu", "frame_cpu_time", td2 * 1000.0, "ms");
                dgb_row(b, SUITE, cname, gpu ? "es3" : "cpu", "plain_frame_cpu_time", tp * 1000.0, "ms");
                dgb_row(b, SUITE, cname, gpu ? "es3" : "cpu", "vs_plain_frame", td2 / tp, "x");
            }
            dg_volume_renderer_destroy(r);
            dg_transfer_function_destroy(tf);
            dg_volume_destroy(plain);
            dg_volume_destroy(fine);
            dg_fluid3d_destroy(f);
        }
    }
}

void dgb_suite_volume_solver(dgb_bench *b) {
    g_bench = b;
    double steps[NENGINES][NSIZES];
    steps_table(b, steps);
    double xs[NENGINES][NSIZES], ys[NENGINES][NSIZES];
    dgb_series series[NENGINES];
    int ns = 0;
    for (int e = 0; e < NENGINES; e++) {
        int c = 0;
        for (int s = 0; s < NSIZES; s++)
            if (steps[e][s] > 0.0) {
                xs[e][c] = (double)k_sizes[s];
                ys[e][c++] = steps[e][s];
            }
        if (c > 1) {
            series[ns].label = k_engines[e].label;
            series[ns].x = xs[e];
            series[ns].y = ys[e];
            series[ns++].count = c;
        }
    }
    if (ns > 0) {
        char path[4096];
        snprintf(path, sizeof path, "%s/volume_solver_steps.png", dgb_out_dir(b));
        dgb_plot_desc pd;
        memset(&pd, 0, sizeof pd);
        pd.title = "3D smoke solver, 20 Jacobi sweeps: steps/s";
        pd.x_label = "grid side (cells, log)";
        pd.y_label = "steps/s (log)";
        pd.log_x = pd.log_y = true;
        dgb_plot_png(path, &pd, series, ns);
    }
    variants(b);
    if (dgb_wants_family(b, "fluid3d 64^3 projection")) residual_per_ms(b);
    if (dgb_wants_family(b, "fluid3d 32^3 detail") || dgb_wants_family(b, "fluid3d 64^3 detail")) detail_cost(b);
}
