/* Suite "fluid2d": the Stable Fluids solver on both engines.
 *
 *  - The classic table: 64x64 with 20, 40, 60, 80 pressure iterations and
 *    32x32 vs 64x64 at 20: simulation steps per second and frames per
 *    second with rendering at 256x256, for the GPU engine (es3: RGBA32F,
 *    es2: RGBA16F) and the CPU engine (frames drawn on es1 through a
 *    texture, as the classic "without" column).
 *  - Grids 128..1024 at 20 and 40 iterations (steps per second), plotted.
 *  - Divergence reached against solve time, Jacobi and multigrid, per
 *    engine, plotted; and the ratio of the two at equal time.
 *  - The bare cost of one full-screen pass (a one-fetch copy between two
 *    targets of the solver's format and size) and of one plain C Jacobi
 *    sweep, in the same run: each engine's figure as a ratio to its limit.
 *  - Each kind of GPU pass alone (between two glFinish) against the bare
 *    pass timed the same way; the plain field layout against the banded
 *    one where the engine chose bands (fluid2d_gpu.c).
 *  - Texture memory of each simulation, and its ratio to the fields'
 *    minimal storage (8 values per cell at the storage's precision).
 *  - The light stages of the smoke view (shade, rays, bloom) as a ratio to
 *    the plain render of the same 128x128 state, per profile (CPU time).
 * Cases are named "fluid WxH iters=N"; GPU rows carry the profile, CPU
 * simulation rows "cpu". */
#include "bench.h"
#include "fluid_bench.h"

#include "core/texture_internal.h"
#include "fluid/fluid2d_gpu.h"
#include "fluid/fluid2d_internal.h"
#include "shader/shader_util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define SUITE "fluid2d"

/* ---- helpers ------------------------------------------------------------------ */

static void stir(dg_fluid2d *f, int step) { dgs_bench_stir(f, step); }

static dgb_bench *g_bench; /* for make() to set the rows' attributes */

static dg_fluid2d *make(dg_context *ctx, dg_fluid2d_engine engine, dg_fluid2d_storage storage, int n, int iters,
                        dg_fluid2d_pressure solver, int threads) {
    dg_fluid2d_desc d = dgs_bench_fluid_desc(n, iters, solver, engine, storage, threads);
    dg_fluid2d *f = NULL;
    if (dg_fluid2d_create(ctx, &d, &f) != DG_OK) {
        fprintf(stderr, "  fluid2d: %s\n", dg_last_error());
        return NULL;
    }
    /* the rows that follow state what this simulation runs with */
    dg_fluid2d_info info;
    if (g_bench && dg_fluid2d_get_info(f, &info) == DG_OK) {
        char grid[24];
        snprintf(grid, sizeof grid, "%dx%d", n, n);
        dgb_case_attrs(g_bench, info.threads, dg_fluid2d_storage_name(info.storage), grid);
    }
    return f;
}

static void sync(dg_context *ctx) {
    if (ctx) {
        dg_context_make_current(ctx);
        glFinish();
    }
}

/* Seconds per step over `steps` steps after warm-up, GPU-synchronised at
 * the ends. */
static double time_steps(dg_context *ctx, dg_fluid2d *f, int warm, int steps) {
    for (int s = 0; s < warm; ++s) {
        stir(f, s);
        dg_fluid2d_step(f, 1.0f / 60.0f);
    }
    sync(ctx);
    double t0 = dg_time_seconds();
    for (int s = 0; s < steps; ++s) {
        stir(f, warm + s);
        dg_fluid2d_step(f, 1.0f / 60.0f);
    }
    sync(ctx);
    return (dg_time_seconds() - t0) / steps;
}

static double minf_(double a, double b) { return a < 0 ? b : (b < a ? b : a); }

/* Median frame time of step + render into the context's 256x256 framebuffer. */
static double time_frames(dg_context *ctx, dg_fluid2d *f, int warm, int frames) {
    double *t = calloc((size_t)frames, sizeof *t);
    if (!t) return -1;
    for (int k = 0; k < warm + frames; ++k) {
        dg_context_bind_default(ctx);
        dg_context_finish_frame(ctx);
        stir(f, k);
        dg_fluid2d_step(f, 1.0f / 60.0f);
        dg_clear(ctx, 0.1f, 0.1f, 0.12f, 1.0f);
        dg_fluid2d_render(f, NULL);
        double dt = dg_context_finish_frame(ctx);
        if (k >= warm) t[k - warm] = dt;
    }
    double m = dgb_median(t, frames);
    free(t);
    return m;
}

/* The best of `rounds` median frame times (other load only adds time). */
static double best_frames(dg_context *ctx, dg_fluid2d *f, int warm, int frames, int rounds) {
    double best = -1;
    for (int round = 0; round < rounds; ++round) best = minf_(best, time_frames(ctx, f, round ? 2 : warm, frames));
    return best;
}

/* The bare full-screen pass: copy one texel between two w x h targets of
 * the GPU engine's storage format, ping-pong, `passes` times (each alone
 * between two glFinish when sync, as the engine's profiled passes). */
static double bare_pass_sync_ms(dg_context *ctx, int w, int h, bool f32, int passes, bool sync) {
    dg_context_make_current(ctx);
    GLint ifmt;
    GLenum fmt, type;
    if (dgi_texture_gl_format(ctx, f32 ? DG_FORMAT_RGBA32F : DG_FORMAT_RGBA16F, &ifmt, &fmt, &type) != DG_OK) return -1;
    GLuint tex[2], fbo[2];
    glGenTextures(2, tex);
    glGenFramebuffers(2, fbo);
    for (int k = 0; k < 2; ++k) {
        glBindTexture(GL_TEXTURE_2D, tex[k]);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        glTexImage2D(GL_TEXTURE_2D, 0, ifmt, w, h, 0, fmt, type, NULL);
        glBindFramebuffer(GL_FRAMEBUFFER, fbo[k]);
        glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, tex[k], 0);
    }
    static const char *vs = "attribute vec2 a_position;\nvoid main() { gl_Position = vec4(a_position, 0.0, 1.0); }\n";
    static const char *fs = "#ifdef GL_FRAGMENT_PRECISION_HIGH\nprecision highp sampler2D;\n#endif\n"
                            "uniform sampler2D u_t;\nuniform vec2 u_inv;\n"
                            "void main() { gl_FragColor = texture2D(u_t, gl_FragCoord.xy * u_inv) + 0.001; }\n";
    dgi_program p;
    double ms = -1;
    if (dgi_program_build(ctx, "bench bare pass", vs, fs, NULL, &p) == DG_OK) {
        static const float tri[6] = {-1, -1, 3, -1, -1, 3};
        GLuint vbo;
        glGenBuffers(1, &vbo);
        glBindBuffer(GL_ARRAY_BUFFER, vbo);
        glBufferData(GL_ARRAY_BUFFER, sizeof tri, tri, GL_STATIC_DRAW);
        glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 0, 0);
        glEnableVertexAttribArray(0);
        dgi_program_use(&p);
        glUniform1i(dgi_uniform(&p, "u_t"), 0);
        glUniform2f(dgi_uniform(&p, "u_inv"), 1.0f / (float)w, 1.0f / (float)h);
        glViewport(0, 0, w, h);
        glDisable(GL_BLEND);
        glDisable(GL_DEPTH_TEST);
        glActiveTexture(GL_TEXTURE0);
        for (int round = 0; round < 4; ++round) { /* best of rounds: other load only adds time */
            glFinish();
            double t0 = dg_time_seconds();
            for (int k = 0; k < passes; ++k) {
                glBindFramebuffer(GL_FRAMEBUFFER, fbo[k & 1]);
                glBindTexture(GL_TEXTURE_2D, tex[(k + 1) & 1]);
                glDrawArrays(GL_TRIANGLES, 0, 3);
                if (sync) glFinish();
            }
            glFinish();
            double t = (dg_time_seconds() - t0) * 1000.0 / passes;
            if (round == 0 || t < ms) ms = t;
        }
        glDisableVertexAttribArray(0);
        glBindBuffer(GL_ARRAY_BUFFER, 0);
        glDeleteBuffers(1, &vbo);
        dgi_program_destroy(&p);
    }
    glBindTexture(GL_TEXTURE_2D, 0);
    glDeleteFramebuffers(2, fbo);
    glDeleteTextures(2, tex);
    dg_context_bind_default(ctx);
    return ms;
}

static double bare_pass_wh_ms(dg_context *ctx, int w, int h, bool f32, int passes) {
    return bare_pass_sync_ms(ctx, w, h, f32, passes, false);
}
static double bare_pass_ms(dg_context *ctx, int n, bool f32, int passes) {
    return bare_pass_wh_ms(ctx, n, n, f32, passes);
}

/* The bands of a GPU simulation's field layout (fluid2d_gpu.c), from its path. */
static int bands_of(dg_fluid2d *f) {
    dg_fluid2d_info info;
    dg_fluid2d_get_info(f, &info);
    const char *p = strstr(info.path, " bands");
    if (!p) return 1;
    while (p > info.path && p[-1] >= '0' && p[-1] <= '9') --p;
    return atoi(p) > 0 ? atoi(p) : 1;
}

/* The plain C Jacobi sweep on an n x n grid, milliseconds per sweep. */
static double plain_sweep_ms(int n, int sweeps) {
    size_t np = (size_t)(n + 2) * (size_t)(n + 2);
    float *a = calloc(np, sizeof(float)), *b = calloc(np, sizeof(float)), *r = calloc(np, sizeof(float));
    double ms = -1;
    if (a && b && r) {
        for (size_t k = 0; k < np; ++k) r[k] = (float)(k % 7) - 3.0f;
        for (int round = 0; round < 5; ++round) {
            double t0 = dg_time_seconds();
            for (int s = 0; s < sweeps; ++s) dgi_f2_plain_sweep((s & 1) ? a : b, (s & 1) ? b : a, r, n, n);
            double t = (dg_time_seconds() - t0) * 1000.0 / sweeps;
            if (round == 0 || t < ms) ms = t;
        }
        volatile float sink = a[np / 2];
        (void)sink;
    }
    free(a);
    free(b);
    free(r);
    return ms;
}

static void case_name(char *buf, size_t n, int grid, int iters) {
    snprintf(buf, n, "fluid %dx%d iters=%d", grid, grid, iters);
}

/* ---- the classic table ------------------------------------------------------------ */

typedef struct classic_row {
    int grid, iters;
    double gpu3_sps, gpu3_fps, gpu2_sps, gpu2_fps, cpu_sps, cpu_fps;
} classic_row;

static void classic(dgb_bench *b, dg_context *es1, dg_context *es2, dg_context *es3) {
    const bool quick = dgb_quick(b);
    const int warm = quick ? 3 : dgb_warmup(b) + 5, frames = quick ? 10 : (dgb_frames(b) > 30 ? dgb_frames(b) : 30);
    const int cases[5][2] = {{64, 20}, {64, 40}, {64, 60}, {64, 80}, {32, 20}};
    classic_row rows[5];
    memset(rows, 0, sizeof rows);
    /* Limits measured in this run, between the engine's rounds. */
    double bare3 = -1, bare2 = -1, sweep = -1;
    double gpu_step[2][5];
    memset(gpu_step, 0, sizeof gpu_step);
    int gpu_passes[2][5];
    memset(gpu_passes, 0, sizeof gpu_passes);
    for (int c = 0; c < 5; ++c) {
        int n = cases[c][0], it = cases[c][1];
        char cname[64];
        case_name(cname, sizeof cname, n, it);
        classic_row *row = &rows[c];
        row->grid = n;
        row->iters = it;
        if (!dgb_wants(b, cname)) continue;
        dgb_progress(b, "fluid2d classic %s", cname);
        dg_context *gctx[2] = {es3, es2};
        for (int g = 0; g < 2; ++g) {
            if (!gctx[g]) continue;
            const char *be = g == 0 ? "es3" : "es2";
            dg_fluid2d *f = make(gctx[g], DG_FLUID2D_ENGINE_GPU,
                                 g == 0 ? DG_FLUID2D_STORAGE_FLOAT32 : DG_FLUID2D_STORAGE_HALF, n, it,
                                 DG_FLUID2D_PRESSURE_JACOBI, 1);
            if (!f) continue;
            /* best of rounds, each round preceded by the bare pass, so that
             * both figures see the same moment of the machine */
            double t = -1, bare_r = -1;
            for (int round = 0; round < (quick ? 2 : 4); ++round) {
                t = minf_(t, time_steps(gctx[g], f, round ? 0 : warm, frames));
                bare_r = minf_(bare_r, bare_pass_ms(gctx[g], 64, g == 0, quick ? 100 : 300));
            }
            if (g == 0) bare3 = minf_(bare3, bare_r);
            else bare2 = minf_(bare2, bare_r);
            double ft = best_frames(gctx[g], f, warm, frames, quick ? 2 : 3);
            dg_fluid2d_stats st;
            dg_fluid2d_get_stats(f, &st);
            gpu_step[g][c] = t;
            gpu_passes[g][c] = st.passes;
            double sps = 1.0 / t, fps = ft > 0 ? 1.0 / ft : 0;
            if (g == 0) {
                row->gpu3_sps = sps;
                row->gpu3_fps = fps;
            } else {
                row->gpu2_sps = sps;
                row->gpu2_fps = fps;
            }
            dgb_row(b, SUITE, cname, be, "steps_per_s", sps, "steps/s");
            dgb_row(b, SUITE, cname, be, "fps_render_256", fps, "frames/s");
            dgb_row(b, SUITE, cname, be, "passes_per_step", st.passes, "passes");
            dgb_row(b, SUITE, cname, be, "mean_pass_time", t * 1000.0 / st.passes, "ms");
            dg_fluid2d_destroy(f);
        }
        dg_fluid2d *f = make(NULL, DG_FLUID2D_ENGINE_CPU, DG_FLUID2D_STORAGE_AUTO, n, it, DG_FLUID2D_PRESSURE_JACOBI, 1);
        if (f) {
            double t = -1;
            for (int round = 0; round < 5; ++round) t = minf_(t, time_steps(NULL, f, round ? 0 : warm, quick ? 100 : 500));
            row->cpu_sps = 1.0 / t;
            dgb_row(b, SUITE, cname, "cpu", "steps_per_s", 1.0 / t, "steps/s");
            dg_fluid2d_destroy(f);
        }
        if (es1) {
            f = make(es1, DG_FLUID2D_ENGINE_CPU, DG_FLUID2D_STORAGE_AUTO, n, it, DG_FLUID2D_PRESSURE_JACOBI, 1);
            if (f) {
                double ft = best_frames(es1, f, warm, frames, quick ? 2 : 3);
                row->cpu_fps = ft > 0 ? 1.0 / ft : 0;
                dgb_row(b, SUITE, cname, "es1", "fps_render_256 (cpu engine)", row->cpu_fps, "frames/s");
                dg_fluid2d_destroy(f);
            }
        }
    }
    if (bare3 > 0) dgb_row(b, SUITE, "bare full-screen pass 64x64 rgba32f", "es3", "pass_time", bare3, "ms");
    if (bare2 > 0) dgb_row(b, SUITE, "bare full-screen pass 64x64 rgba16f", "es2", "pass_time", bare2, "ms");
    /* mean pass against the bare pass (the best bare figure of the run) */
    for (int c = 0; c < 5; ++c) {
        char cname[64];
        case_name(cname, sizeof cname, cases[c][0], cases[c][1]);
        for (int g = 0; g < 2; ++g) {
            double bare = g == 0 ? bare3 : bare2;
            if (gpu_step[g][c] <= 0 || bare <= 0 || cases[c][0] != 64) continue;
            dgb_row(b, SUITE, cname, g == 0 ? "es3" : "es2", "mean_pass_vs_bare",
                    gpu_step[g][c] * 1000.0 / gpu_passes[g][c] / bare, "x");
        }
    }
    /* --case: the 64x64 pass costs run only when one of their cases may pass */
    const bool passes = dgb_wants_family(b, "fluid 64x64") || dgb_wants_family(b, "bare full-screen pass") ||
                        dgb_wants_family(b, "plain C Jacobi sweep");
    /* Pass costs against the bare pass: 64x64 simulations with 2 and with
     * 202 Jacobi sweeps per step (1 and 101 passes of two fused sweeps),
     * rounds alternating with the bare pass, best of rounds: a Jacobi pass
     * is the difference / 100, the other passes (velocity, gradient,
     * scalars) share the rest of the 2-sweep step. Then the 20-sweep step
     * with one sweep per pass, and in the plain layout where the engine
     * chose bands, against the default, same rounds; and the bare pass in
     * the engine's layout. */
    for (int g = 0; g < 2; ++g) {
        dg_context *ctx = g == 0 ? es3 : es2;
        if (!ctx || !passes) continue;
        const char *be = g == 0 ? "es3" : "es2";
        dg_fluid2d_storage st = g == 0 ? DG_FLUID2D_STORAGE_FLOAT32 : DG_FLUID2D_STORAGE_HALF;
        dg_fluid2d *f2 = make(ctx, DG_FLUID2D_ENGINE_GPU, st, 64, 2, DG_FLUID2D_PRESSURE_JACOBI, 1);
        dg_fluid2d *f202 = make(ctx, DG_FLUID2D_ENGINE_GPU, st, 64, 202, DG_FLUID2D_PRESSURE_JACOBI, 1);
        dg_fluid2d *fused = make(ctx, DG_FLUID2D_ENGINE_GPU, st, 64, 20, DG_FLUID2D_PRESSURE_JACOBI, 1);
        dgi_f2_gpu_fused_sweeps = 1;
        dg_fluid2d *single = make(ctx, DG_FLUID2D_ENGINE_GPU, st, 64, 20, DG_FLUID2D_PRESSURE_JACOBI, 1);
        dgi_f2_gpu_fused_sweeps = DGI_F2_FUSED_SWEEPS;
        dgi_f2_gpu_bands = 1;
        dg_fluid2d *plain = make(ctx, DG_FLUID2D_ENGINE_GPU, st, 64, 20, DG_FLUID2D_PRESSURE_JACOBI, 1);
        dgi_f2_gpu_bands = 0;
        const int bands = fused ? bands_of(fused) : 1;
        if (f2 && f202 && fused && single && plain) {
            double t2 = -1, t202 = -1, bare = -1, tf = -1, ts = -1, tp = -1, bare_b = -1;
            for (int round = 0; round < (quick ? 3 : 6); ++round) {
                t2 = minf_(t2, time_steps(ctx, f2, round ? 0 : 5, quick ? 10 : 30));
                t202 = minf_(t202, time_steps(ctx, f202, round ? 0 : 2, quick ? 3 : 8));
                bare = minf_(bare, bare_pass_ms(ctx, 64, g == 0, quick ? 100 : 300));
                tf = minf_(tf, time_steps(ctx, fused, round ? 0 : 5, quick ? 10 : 30));
                ts = minf_(ts, time_steps(ctx, single, round ? 0 : 5, quick ? 10 : 30));
                if (bands > 1) {
                    tp = minf_(tp, time_steps(ctx, plain, round ? 0 : 5, quick ? 10 : 30));
                    bare_b = minf_(bare_b, bare_pass_wh_ms(ctx, 64 * bands, 64 / bands, g == 0, quick ? 100 : 300));
                }
            }
            dg_fluid2d_stats stats;
            dg_fluid2d_get_stats(f2, &stats);
            double jac = (t202 - t2) * 1000.0 / 100.0;
            double other = (t2 * 1000.0 - jac) / (stats.passes - 1);
            char cname[96];
            snprintf(cname, sizeof cname, "fluid 64x64 jacobi pass (%d sweeps)", DGI_F2_FUSED_SWEEPS);
            dgb_row(b, SUITE, cname, be, "pass_time", jac, "ms");
            dgb_row(b, SUITE, cname, be, "pass_vs_bare", jac / bare, "x");
            dgb_row(b, SUITE, cname, be, "sweep_vs_bare", jac / DGI_F2_FUSED_SWEEPS / bare, "x");
            dgb_row(b, SUITE, "fluid 64x64 velocity/gradient/scalar passes", be, "pass_time", other, "ms");
            dgb_row(b, SUITE, "fluid 64x64 velocity/gradient/scalar passes", be, "pass_vs_bare", other / bare, "x");
            dgb_row(b, SUITE, "fluid 64x64 iters=20, one sweep per pass", be, "steps_per_s", 1.0 / ts, "steps/s");
            dgb_row(b, SUITE, "fluid 64x64 iters=20, one sweep per pass", be, "fused_speedup", ts / tf, "x");
            if (bands > 1) {
                char bname[96];
                snprintf(bname, sizeof bname, "bare full-screen pass 64x64 in %d bands (%dx%d)", bands, 64 * bands,
                         64 / bands);
                dgb_row(b, SUITE, bname, be, "pass_time", bare_b, "ms");
                dgb_row(b, SUITE, cname, be, "pass_vs_bare_in_bands", jac / bare_b, "x");
                dgb_row(b, SUITE, "fluid 64x64 iters=20, plain layout", be, "steps_per_s", 1.0 / tp, "steps/s");
                dgb_row(b, SUITE, "fluid 64x64 iters=20, plain layout", be, "bands_speedup", tp / tf, "x");
            }
        }
        dg_fluid2d_destroy(f2);
        dg_fluid2d_destroy(f202);
        dg_fluid2d_destroy(fused);
        dg_fluid2d_destroy(single);
        dg_fluid2d_destroy(plain);
    }
    /* Each kind of pass alone: the 64x64 simulation with 20 sweeps, every
     * pass between two glFinish (dgi_f2_gpu_profile), against the bare pass
     * timed the same way, rounds alternating, best round per kind. */
    double pass_ms[2][DGI_F2_PROFILE_KINDS], pass_bare[2] = {-1, -1};
    const char *pass_name[DGI_F2_PROFILE_KINDS] = {0};
    for (int g = 0; g < 2; ++g)
        for (int k = 0; k < DGI_F2_PROFILE_KINDS; ++k) pass_ms[g][k] = -1;
    for (int g = 0; g < 2; ++g) {
        dg_context *ctx = g == 0 ? es3 : es2;
        if (!ctx || !passes) continue;
        const char *be = g == 0 ? "es3" : "es2";
        dg_fluid2d *f = make(ctx, DG_FLUID2D_ENGINE_GPU, g == 0 ? DG_FLUID2D_STORAGE_FLOAT32 : DG_FLUID2D_STORAGE_HALF,
                             64, 20, DG_FLUID2D_PRESSURE_JACOBI, 1);
        if (!f) continue;
        double best[DGI_F2_PROFILE_KINDS], bare = -1;
        const char *names[DGI_F2_PROFILE_KINDS] = {0};
        for (int k = 0; k < DGI_F2_PROFILE_KINDS; ++k) best[k] = -1;
        time_steps(ctx, f, 5, 5);
        for (int round = 0; round < (quick ? 3 : 6); ++round) {
            dgi_f2_gpu_pass_profile prof;
            memset(&prof, 0, sizeof prof);
            dgi_f2_gpu_profile = &prof;
            time_steps(ctx, f, 0, quick ? 5 : 15);
            dgi_f2_gpu_profile = NULL;
            for (int k = 0; k < DGI_F2_PROFILE_KINDS; ++k)
                if (prof.count[k]) {
                    best[k] = minf_(best[k], prof.ms[k] / prof.count[k]);
                    names[k] = prof.name[k];
                }
            bare = minf_(bare, bare_pass_sync_ms(ctx, 64, 64, g == 0, quick ? 100 : 300, true));
        }
        dgb_row(b, SUITE, "bare full-screen pass 64x64, each alone", be, "pass_time", bare, "ms");
        pass_bare[g] = bare;
        for (int k = 0; k < DGI_F2_PROFILE_KINDS; ++k) {
            if (best[k] <= 0 || !names[k]) continue;
            pass_ms[g][k] = best[k];
            pass_name[k] = names[k];
            char cname[96];
            snprintf(cname, sizeof cname, "fluid 64x64 iters=20 pass %s, alone", names[k]);
            dgb_row(b, SUITE, cname, be, "pass_time", best[k], "ms");
            dgb_row(b, SUITE, cname, be, "pass_vs_bare", best[k] / bare, "x");
        }
        dg_fluid2d_destroy(f);
    }
    {
        /* The engine's own sweep (walls as ghosts, pointer swap, thread
         * barrier) on a running 64x64 simulation, against the plain loop,
         * alternating, best of rounds. */
        dg_fluid2d *f = passes ? make(NULL, DG_FLUID2D_ENGINE_CPU, DG_FLUID2D_STORAGE_AUTO, 64, 20,
                                      DG_FLUID2D_PRESSURE_JACOBI, 1)
                               : NULL;
        if (f) {
            time_steps(NULL, f, 20, 1);
            const int n = quick ? 500 : 4000;
            double sw = -1;
            for (int round = 0; round < 7; ++round) {
                sw = minf_(sw, dgi_f2_cpu_sweep_seconds(f, n) * 1000.0 / n);
                sweep = minf_(sweep, plain_sweep_ms(64, n));
            }
            dgb_row(b, SUITE, "plain C Jacobi sweep 64x64", "cpu", "sweep_time", sweep * 1000.0, "us");
            dgb_row(b, SUITE, "fluid 64x64 jacobi sweep", "cpu", "sweep_time", sw * 1000.0, "us");
            dgb_row(b, SUITE, "fluid 64x64 jacobi sweep", "cpu", "speed_vs_plain_c", sweep / sw, "x");
            dg_fluid2d_destroy(f);
        }
    }
    printf("\n### fluid2d: the classic table (GPU engine on llvmpipe vs CPU engine, render 256x256)\n\n");
    printf("| grid | iterations | GPU es3 steps/s | GPU es3 fps | GPU es2 fps | CPU steps/s (1 core) | CPU engine fps (es1) |"
           " classic with/without DMGL fps |\n|---|---:|---:|---:|---:|---:|---:|---|\n");
    const char *classic_fps[5] = {"26 / 15", "18 / 11", "14 / 8", "11 / 6", ""};
    for (int c = 0; c < 5; ++c) {
        const classic_row *r = &rows[c];
        printf("| %dx%d | %d | %.0f | %.0f | %.0f | %.0f | %.0f | %s |\n", r->grid, r->grid, r->iters, r->gpu3_sps,
               r->gpu3_fps, r->gpu2_fps, r->cpu_sps, r->cpu_fps, classic_fps[c]);
    }
    if (pass_bare[0] > 0 || pass_bare[1] > 0) {
        printf("\n### fluid2d: GPU passes of a 64x64 step with 20 sweeps, each alone, against the bare pass\n\n");
        printf("| pass | es3 ms | es3 vs bare | es2 ms | es2 vs bare |\n|---|---:|---:|---:|---:|\n");
        printf("| bare (one fetch) | %.3f | 1.00x | %.3f | 1.00x |\n", pass_bare[0], pass_bare[1]);
        for (int k = 0; k < DGI_F2_PROFILE_KINDS; ++k) {
            if (!pass_name[k]) continue;
            static const struct {
                const char *kind, *what;
            } what[] = {{"VEL", "velocity, forces, vorticity, fuel"},
                        {"JACOBI", "pressure: two Jacobi sweeps"},
                        {"GRADIENT", "gradient subtraction"},
                        {"SCALARS", "dye, temperature, combustion"}};
            const char *label = pass_name[k];
            for (size_t w = 0; w < sizeof what / sizeof what[0]; ++w)
                if (!strcmp(what[w].kind, pass_name[k])) label = what[w].what;
            printf("| %s |", label);
            for (int g = 0; g < 2; ++g) {
                if (pass_ms[g][k] > 0 && pass_bare[g] > 0) printf(" %.3f | %.2fx |", pass_ms[g][k], pass_ms[g][k] / pass_bare[g]);
                else printf(" | |");
            }
            printf("\n");
        }
    }
}

/* ---- grid sizes ------------------------------------------------------------------ */

static void grids(dgb_bench *b, dg_context *es3) {
    const bool quick = dgb_quick(b);
    const int sizes[4] = {128, 256, 512, 1024};
    const int nsizes = quick ? 2 : 4;
    double xs[4], gpu[2][4], cpu[2][4];
    memset(gpu, 0, sizeof gpu);
    memset(cpu, 0, sizeof cpu);
    for (int s = 0; s < nsizes; ++s) {
        int n = sizes[s];
        xs[s] = n;
        for (int k = 0; k < 2; ++k) {
            int it = k == 0 ? 20 : 40;
            char cname[64];
            case_name(cname, sizeof cname, n, it);
            if (!dgb_wants(b, cname)) continue;
            dgb_progress(b, "fluid2d grid %s", cname);
            /* fewer steps on large grids: keep each case around a second */
            int steps = n >= 1024 ? 2 : n >= 512 ? 4 : quick ? 4 : 12;
            if (es3) {
                dg_fluid2d *f = make(es3, DG_FLUID2D_ENGINE_GPU, DG_FLUID2D_STORAGE_FLOAT32, n, it,
                                     DG_FLUID2D_PRESSURE_JACOBI, 1);
                if (f) {
                    double t = time_steps(es3, f, 1, steps);
                    gpu[k][s] = 1.0 / t;
                    dgb_row(b, SUITE, cname, "es3", "steps_per_s", 1.0 / t, "steps/s");
                    dg_fluid2d_destroy(f);
                }
            }
            dg_fluid2d *f = make(NULL, DG_FLUID2D_ENGINE_CPU, DG_FLUID2D_STORAGE_AUTO, n, it,
                                 DG_FLUID2D_PRESSURE_JACOBI, 0);
            if (f) {
                double t = time_steps(NULL, f, 1, steps * 2);
                cpu[k][s] = 1.0 / t;
                dg_fluid2d_info info;
                dg_fluid2d_get_info(f, &info);
                char metric[48];
                snprintf(metric, sizeof metric, "steps_per_s (%d thread%s)", info.threads, info.threads > 1 ? "s" : "");
                dgb_row(b, SUITE, cname, "cpu", metric, 1.0 / t, "steps/s");
                dg_fluid2d_destroy(f);
            }
        }
    }
    dgb_series series[4] = {{"GPU engine es3, 20 iterations", xs, gpu[0], nsizes},
                            {"GPU engine es3, 40 iterations", xs, gpu[1], nsizes},
                            {"CPU engine, 20 iterations", xs, cpu[0], nsizes},
                            {"CPU engine, 40 iterations", xs, cpu[1], nsizes}};
    dgb_plot_desc d;
    memset(&d, 0, sizeof d);
    d.title = "fluid2d: simulation steps per second against grid size";
    d.x_label = "grid side (cells, log)";
    d.y_label = "steps/s (log)";
    d.log_x = d.log_y = true;
    char path[4096];
    snprintf(path, sizeof path, "%s/fluid2d_steps_vs_grid.png", dgb_out_dir(b));
    if (dgb_plot_png(path, &d, series, 4) == DG_OK) dgb_progress(b, "wrote %s", path);
}

/* ---- divergence against time ------------------------------------------------------ */

/* A flow with divergence at all scales (sources, sinks, a shear layer). */
static void divergent(dg_fluid2d *f) {
    int w, h;
    dg_fluid2d_size(f, &w, &h);
    size_t n = (size_t)w * (size_t)h;
    float *v = calloc(2 * n, sizeof(float));
    if (!v) return;
    const float src[5][4] = {{0.3f, 0.3f, 0.12f, 1.0f}, {0.7f, 0.6f, 0.2f, -0.8f}, {0.45f, 0.75f, 0.06f, 0.6f},
                             {0.8f, 0.2f, 0.1f, 0.5f}, {0.2f, 0.8f, 0.15f, -0.7f}};
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i) {
            float x = (i + 0.5f) / (float)w, y = (j + 0.5f) / (float)h, vx = 0.3f * sinf(6.0f * y), vy = 0.0f;
            for (int s = 0; s < 5; ++s) {
                float dx = x - src[s][0], dy = y - src[s][1], g = expf(-(dx * dx + dy * dy) / (src[s][2] * src[s][2]));
                vx += src[s][3] * dx / src[s][2] * g;
                vy += src[s][3] * dy / src[s][2] * g;
            }
            v[2 * ((size_t)j * (size_t)w + (size_t)i)] = 0.1f * (float)w * vx;
            v[2 * ((size_t)j * (size_t)w + (size_t)i) + 1] = 0.1f * (float)w * vy;
        }
    dg_fluid2d_write(f, DG_FLUID2D_VELOCITY, v, 2 * n);
    free(v);
}

/* One projection of the divergent field: solve milliseconds (the step's
 * time minus a one-sweep step's) and the divergence left, relative. */
static void project(dg_context *ctx, dg_fluid2d *f, double base_ms, double *ms, double *rel, int reps) {
    double best = 1e30;
    float after = 0, before = 1;
    for (int rep = 0; rep < reps; ++rep) { /* best of reps */
        dg_fluid2d_clear(f);
        divergent(f);
        dg_fluid2d_divergence d0, d1;
        dg_fluid2d_measure_divergence(f, &d0);
        sync(ctx);
        double t0 = dg_time_seconds();
        dg_fluid2d_step(f, 1e-5f);
        sync(ctx);
        double t = (dg_time_seconds() - t0) * 1000.0;
        dg_fluid2d_measure_divergence(f, &d1);
        if (t < best) best = t;
        after = d1.rms;
        before = d0.rms;
    }
    *ms = best - base_ms > 1e-3 ? best - base_ms : 1e-3;
    *rel = before > 0 ? after / before : 0;
}

static void divergence_plot(dgb_bench *b, dg_context *es3) {
    const bool quick = dgb_quick(b);
    const int n = quick ? 128 : 256;
    const int jit[] = {5, 10, 20, 40, 80, 160, 320, 640};
    const int mgc[] = {1, 2, 3, 4, 6};
    const int nj = quick ? 5 : 8, nm = quick ? 3 : 5;
    double jx[2][8], jy[2][8], mx[2][5], my[2][5];
    int have[2] = {0, 0};
    for (int e = 0; e < 2; ++e) {
        dg_context *ctx = e == 0 ? es3 : NULL;
        if (e == 0 && !es3) continue;
        dg_fluid2d_engine engine = e == 0 ? DG_FLUID2D_ENGINE_GPU : DG_FLUID2D_ENGINE_CPU;
        const char *be = e == 0 ? "es3" : "cpu";
        dgb_progress(b, "fluid2d divergence vs time %dx%d %s", n, n, be);
        /* baseline: the rest of the step */
        dg_fluid2d *f = make(ctx, engine, DG_FLUID2D_STORAGE_FLOAT32, n, 1, DG_FLUID2D_PRESSURE_JACOBI, 1);
        if (!f) continue;
        double base_ms, rel;
        dg_fluid2d_params p;
        dg_fluid2d_get_params(f, &p);
        p.cold_start = true;
        p.buoyancy_temperature = 0;
        p.vorticity = 0;
        dg_fluid2d_set_params(f, &p);
        const int reps = e == 0 ? 3 : 12;
        project(ctx, f, 0.0, &base_ms, &rel, reps);
        for (int k = 0; k < nj; ++k) {
            p.pressure = DG_FLUID2D_PRESSURE_JACOBI;
            p.iterations = jit[k];
            dg_fluid2d_set_params(f, &p);
            project(ctx, f, base_ms, &jx[e][k], &jy[e][k], reps);
            char cname[96];
            snprintf(cname, sizeof cname, "divergence %dx%d jacobi iters=%d", n, n, jit[k]);
            dgb_row(b, SUITE, cname, be, "solve_time", jx[e][k], "ms");
            dgb_row(b, SUITE, cname, be, "divergence_left", jy[e][k], "rms ratio");
        }
        for (int k = 0; k < nm; ++k) {
            p.pressure = DG_FLUID2D_PRESSURE_MULTIGRID;
            p.iterations = mgc[k];
            dg_fluid2d_set_params(f, &p);
            project(ctx, f, base_ms, &mx[e][k], &my[e][k], reps);
            char cname[96];
            snprintf(cname, sizeof cname, "divergence %dx%d multigrid cycles=%d", n, n, mgc[k]);
            dgb_row(b, SUITE, cname, be, "solve_time", mx[e][k], "ms");
            dgb_row(b, SUITE, cname, be, "divergence_left", my[e][k], "rms ratio");
        }
        dg_fluid2d_destroy(f);
        have[e] = 1;
        /* Jacobi's divergence at the time multigrid takes for 1 and 2
         * cycles (log-log interpolation of its curve; beyond its last point
         * the last value, which only flatters Jacobi). */
        for (int c = 0; c < 2 && c < nm; ++c) {
            double t = mx[e][c], jd = jy[e][nj - 1];
            if (t <= jx[e][0]) jd = jy[e][0];
            for (int k = 0; k + 1 < nj; ++k)
                if (t >= jx[e][k] && t <= jx[e][k + 1]) {
                    double a = (log(t) - log(jx[e][k])) / (log(jx[e][k + 1]) - log(jx[e][k]));
                    jd = exp(log(jy[e][k]) + a * (log(jy[e][k + 1]) - log(jy[e][k])));
                }
            char cname[96];
            snprintf(cname, sizeof cname, "divergence %dx%d, equal time: multigrid %d cycle%s vs jacobi", n, n, mgc[c],
                     c ? "s" : "");
            dgb_row(b, SUITE, cname, be, "jacobi_over_multigrid", jd / my[e][c], "x lower");
        }
    }
    dgb_series series[4];
    int ns = 0;
    for (int e = 0; e < 2; ++e) {
        if (!have[e]) continue;
        series[ns++] = (dgb_series){e == 0 ? "Jacobi, GPU engine es3" : "Jacobi, CPU engine", jx[e], jy[e], nj};
        series[ns++] = (dgb_series){e == 0 ? "multigrid, GPU engine es3" : "multigrid, CPU engine", mx[e], my[e], nm};
    }
    char title[96], path[4096];
    snprintf(title, sizeof title, "fluid2d %dx%d: divergence left against solve time", n, n);
    dgb_plot_desc d;
    memset(&d, 0, sizeof d);
    d.title = title;
    d.x_label = "solve time (ms, log)";
    d.y_label = "divergence after / before (rms, log)";
    d.log_x = d.log_y = true;
    snprintf(path, sizeof path, "%s/fluid2d_divergence_vs_time.png", dgb_out_dir(b));
    if (ns && dgb_plot_png(path, &d, series, ns) == DG_OK) dgb_progress(b, "wrote %s", path);
}

/* ---- texture memory -------------------------------------------------------------- */

static void memory(dgb_bench *b, dg_context *es2, dg_context *es3) {
    struct {
        dg_context *ctx;
        dg_fluid2d_storage storage;
        const char *be;
    } sims[3] = {{es3, DG_FLUID2D_STORAGE_FLOAT32, "es3"},
                 {es2, DG_FLUID2D_STORAGE_HALF, "es2"},
                 {es2, DG_FLUID2D_STORAGE_FIXED8, "es2"}};
    for (int k = 0; k < 3; ++k) {
        if (!sims[k].ctx) continue;
        dg_fluid2d *f =
            make(sims[k].ctx, DG_FLUID2D_ENGINE_GPU, sims[k].storage, 64, 20, DG_FLUID2D_PRESSURE_JACOBI, 1);
        if (!f) continue;
        time_steps(sims[k].ctx, f, 0, 2);
        dg_fluid2d_info info;
        dg_fluid2d_get_info(f, &info);
        char cname[96];
        snprintf(cname, sizeof cname, "fluid 64x64 iters=20 %s", dg_fluid2d_storage_name(sims[k].storage));
        dgb_row(b, SUITE, cname, sims[k].be, "texture_bytes", (double)info.texture_bytes, "bytes");
        dgb_row(b, SUITE, cname, sims[k].be, "minimal_bytes", (double)info.minimal_bytes, "bytes");
        dgb_row(b, SUITE, cname, sims[k].be, "texture_vs_minimal", (double)info.texture_bytes / (double)info.minimal_bytes,
                "x");
        dg_fluid2d_destroy(f);
    }
    dg_fluid2d *f = make(NULL, DG_FLUID2D_ENGINE_CPU, DG_FLUID2D_STORAGE_AUTO, 64, 20, DG_FLUID2D_PRESSURE_JACOBI, 1);
    if (f) {
        dg_fluid2d_info info;
        dg_fluid2d_get_info(f, &info);
        dgb_row(b, SUITE, "fluid 64x64 iters=20", "cpu", "host_bytes", (double)info.host_bytes, "bytes");
        dgb_row(b, SUITE, "fluid 64x64 iters=20", "cpu", "host_vs_minimal", (double)info.host_bytes / (double)info.minimal_bytes,
                "x");
        dg_fluid2d_destroy(f);
    }
}

/* ---- the light stages of the smoke view ------------------------------------------ */

static double cpu_seconds(void) {
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* CPU seconds (the process's, llvmpipe's threads included) per render of
 * the same state into the 256x256 framebuffer, `renders` between two
 * glFinish. */
static double render_seconds(dg_context *ctx, dg_fluid2d *f, const dg_fluid2d_render_desc *d, int renders) {
    dg_context_bind_default(ctx);
    sync(ctx);
    double t0 = cpu_seconds();
    for (int k = 0; k < renders; ++k) {
        dg_clear(ctx, 0.1f, 0.1f, 0.12f, 1.0f);
        dg_fluid2d_render(f, d);
    }
    sync(ctx);
    return (cpu_seconds() - t0) / renders;
}

/* Each stage of dg_fluid2d_render's smoke view (shade, rays, bloom, all
 * three) against the plain smoke render of the same 128x128 state, per
 * profile: the stage and the plain render alternate in each round, the
 * best round of each counts. Rays and bloom need ES 2+. */
static void light_stages(dgb_bench *b, dg_context *es1, dg_context *es2, dg_context *es3) {
    const bool quick = dgb_quick(b);
    const struct {
        dg_context *ctx;
        const char *be;
        dg_fluid2d_engine engine;
        dg_fluid2d_storage storage;
    } sims[3] = {{es3, "es3", DG_FLUID2D_ENGINE_GPU, DG_FLUID2D_STORAGE_FLOAT32},
                 {es2, "es2", DG_FLUID2D_ENGINE_GPU, DG_FLUID2D_STORAGE_HALF},
                 {es1, "es1", DG_FLUID2D_ENGINE_CPU, DG_FLUID2D_STORAGE_AUTO}};
    static const char *const names[4] = {"shade", "rays", "bloom", "shade+rays+bloom"};
    for (int k = 0; k < 3; ++k) {
        if (!sims[k].ctx) continue;
        dgb_progress(b, "fluid2d light stages %s", sims[k].be);
        dg_fluid2d *f = make(sims[k].ctx, sims[k].engine, sims[k].storage, 128, 20, DG_FLUID2D_PRESSURE_JACOBI, 1);
        if (!f) continue;
        time_steps(sims[k].ctx, f, 0, 40); /* a plume to light */
        const bool fixed = dg_context_backend(sims[k].ctx) == DG_BACKEND_FIXED;
        dg_fluid2d_render_desc plain;
        memset(&plain, 0, sizeof plain);
        const int renders = quick ? 10 : 40;
        render_seconds(sims[k].ctx, f, &plain, 3); /* programs and targets made before timing */
        for (int st = 0; st < 4; ++st) {
            if (fixed && st > 0) continue;
            dg_fluid2d_render_desc d = plain;
            d.shade = st == 0 || st == 3;
            if (st == 1 || st == 3) d.rays = 0.5f;
            if (st == 2 || st == 3) d.bloom = 1.0f;
            char cname[96];
            snprintf(cname, sizeof cname, "fluid 128x128 render %s", names[st]);
            if (!dgb_wants(b, cname)) continue;
            render_seconds(sims[k].ctx, f, &d, 3);
            double tp = -1, ts = -1;
            for (int round = 0; round < (quick ? 2 : 5); ++round) {
                tp = minf_(tp, render_seconds(sims[k].ctx, f, &plain, renders));
                ts = minf_(ts, render_seconds(sims[k].ctx, f, &d, renders));
            }
            dgb_row(b, SUITE, cname, sims[k].be, "render_cpu_time", ts * 1000.0, "ms");
            dgb_row(b, SUITE, cname, sims[k].be, "vs_plain_render", ts / tp, "x");
        }
        dg_fluid2d_destroy(f);
    }
}

void dgb_suite_fluid2d(dgb_bench *b) {
    g_bench = b;
    dg_context *es1 = dgb_context(b, DG_PROFILE_ES1);
    dg_context *es2 = dgb_context(b, DG_PROFILE_ES2);
    dg_context *es3 = dgb_context(b, DG_PROFILE_ES3);
    /* --case: each part runs when a case of its families may pass */
    if (dgb_wants_family(b, "fluid ") || dgb_wants_family(b, "bare full-screen pass") ||
        dgb_wants_family(b, "plain C Jacobi sweep"))
        classic(b, es1, es2, es3);
    if (dgb_wants_family(b, "fluid ")) grids(b, es3);
    if (dgb_wants_family(b, "divergence ")) divergence_plot(b, es3);
    if (dgb_wants_family(b, "fluid 64x64 iters=20")) memory(b, es2, es3);
    if (dgb_wants_family(b, "fluid 128x128 render")) light_stages(b, es1, es2, es3);
    if (es3) dg_context_make_current(es3);
}
