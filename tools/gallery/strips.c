/* Comparison strips of the gallery, like the figures of the classic
 * papers: the same smoke at several settings side by side, each panel
 * labelled with its settings and its median CPU time per frame (simulation
 * step and render, to glFinish). Written as strip_*.png and strips.html
 * next to index.html. Frame counts are small so that the strips add
 * seconds, not minutes, to a gallery run. */
#include "strips.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wconversion"
#endif
#include <stb_easy_font.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

#define PANEL 240     /* pixels per panel side              */
#define LABEL_H 34    /* label rows under each panel        */
#define MAX_PANELS 6
#define STEPS2D 72    /* 2.4 s of smoke at 30 steps a second */
#define STEPS3D 20    /* 0.8 s at 24 steps a second          */

/* Steps per panel: the defaults, or at most the gallery's --frames. */
static int g_steps2d = STEPS2D, g_steps3d = STEPS3D;

typedef struct panel {
    dg_image img;     /* PANEL x PANEL RGBA, rows top to bottom */
    char settings[96];
    double ms;        /* median per frame, -1 when it failed    */
} panel;

/* Text by stb_easy_font, scaled by 2, into an RGBA image. */
static void draw_text(dg_image *img, int x, int y, const char *s, const uint8_t rgb[3]) {
    static char vb[40000];
    int quads = stb_easy_font_print(0, 0, (char *)s, NULL, vb, sizeof vb);
    for (int q = 0; q < quads; ++q) {
        const float *v = (const float *)(vb + q * 64);
        int x0 = x + (int)(v[0] * 2), y0 = y + (int)(v[1] * 2), x1 = x + (int)(v[8] * 2), y1 = y + (int)(v[9] * 2);
        for (int py = y0; py < y1; ++py)
            for (int px = x0; px < x1; ++px)
                if (px >= 0 && py >= 0 && px < img->width && py < img->height) memcpy(dg_image_at(img, px, py), rgb, 3);
    }
}

/* The panels side by side, the label under each. */
static bool write_strip(const char *path, panel *p, int n) {
    dg_image strip;
    if (dg_image_alloc(n * PANEL, PANEL + LABEL_H, 4, &strip) != DG_OK) return false;
    memset(strip.pixels, 24, (size_t)strip.width * strip.height * 4);
    static const uint8_t white[3] = {230, 230, 230}, grey[3] = {160, 170, 190};
    for (int k = 0; k < n; ++k) {
        if (p[k].img.pixels)
            for (int y = 0; y < PANEL; ++y)
                memcpy(dg_image_at(&strip, k * PANEL, y), dg_image_at(&p[k].img, 0, y), (size_t)PANEL * 4);
        char t[64];
        if (p[k].ms >= 0.0) snprintf(t, sizeof t, "%.1f ms CPU/frame", p[k].ms);
        else snprintf(t, sizeof t, "failed");
        draw_text(&strip, k * PANEL + 6, PANEL + 2, p[k].settings, white);
        draw_text(&strip, k * PANEL + 6, PANEL + 18, t, grey);
    }
    for (size_t i = 3; i < (size_t)strip.width * strip.height * 4; i += 4) strip.pixels[i] = 255;
    bool ok = dg_image_save_png(&strip, path) == DG_OK;
    dg_image_free(&strip);
    return ok;
}

/* CPU time of the process in ms: on llvmpipe the GL work runs in this
 * process's threads too, and on a shared machine the wall time mostly
 * measures the neighbours. */
static double cpu_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static double median(double *t, int n) {
    qsort(t, (size_t)n, sizeof *t, cmp_double);
    return n ? t[n / 2] : -1.0;
}

/* ---- 2D: a hot plume from a wandering source, open top and sides --------- */

typedef struct smoke2d {
    int n;
    dg_fluid2d_engine engine;
    dg_fluid2d_storage storage;
    dg_fluid2d_pressure pressure;
    int iterations;
    bool fire;        /* a burner of fuel instead of smoke           */
} smoke2d;

static dg_fluid2d_render_desc smoke_look(bool fire) {
    dg_fluid2d_render_desc rd;
    memset(&rd, 0, sizeof rd);
    rd.width = rd.height = PANEL;
    rd.density_scale = fire ? 3.0f : 2.5f;
    rd.shade = !fire;
    rd.fire_temperature = 1.6f;
    rd.fire_intensity = 1.1f;
    return rd;
}

/* Everything in grid units scales with n, so every size shows the same
 * plume (64 cells is the classic grid). */
static panel run_smoke2d(dg_context *ctx, const smoke2d *c, const char *settings, dg_fluid2d **keep) {
    panel out;
    memset(&out, 0, sizeof out);
    out.ms = -1.0;
    snprintf(out.settings, sizeof out.settings, "%s", settings);
    const float n = (float)c->n, k = n / 64.0f;
    dg_fluid2d_desc d = dg_fluid2d_desc_default();
    d.width = d.height = c->n;
    d.engine = c->engine;
    d.storage = c->storage;
    d.params.pressure = c->pressure;
    d.params.iterations = c->iterations;
    d.params.buoyancy_temperature = 30.0f * k;
    d.params.vorticity = 0.25f * k; /* epsilon is in cells */
    d.params.temperature_dissipation = 0.4f;
    d.params.open_edges = DG_FLUID2D_OPEN_TOP | DG_FLUID2D_OPEN_LEFT | DG_FLUID2D_OPEN_RIGHT;
    if (c->fire) { /* the gallery's fluid2d_fire settings */
        d.params.temperature_dissipation = 3.0f;
        d.params.dye_dissipation = 0.25f;
        d.params.burn_rate = 2.5f;
        d.params.ignition_temperature = 0.25f;
        d.params.burn_smoke = 0.6f;
        d.params.smoke_color = dg_v3(0.32f, 0.3f, 0.28f);
    }
    dg_fluid2d *f = NULL;
    if (dg_fluid2d_create(ctx, &d, &f) != DG_OK) {
        fprintf(stderr, "          strip panel %s: %s\n", settings, dg_last_error());
        return out;
    }
    double times[STEPS2D];
    dg_result r = DG_OK;
    dg_fluid2d_render_desc rd = smoke_look(c->fire);
    for (int s = 0; s < g_steps2d && r == DG_OK; ++s) {
        float t = (float)s / 30.0f;
        dg_fluid2d_splat_desc sp;
        memset(&sp, 0, sizeof sp);
        sp.position = (dg_vec2){0.5f * n + 0.08f * n * sinf(3.1f * t), 0.1f * n};
        sp.radius = 0.045f * n;
        sp.velocity = (dg_vec2){12.0f * k * cosf(2.3f * t), 20.0f * k};
        if (c->fire) {
            sp.velocity = (dg_vec2){0.0f, 0.15f * n};
            sp.fuel = 0.3f;
            sp.temperature = 0.3f;
        } else {
            sp.dye = dg_v3(0.5f, 0.47f, 0.44f);
            sp.temperature = 1.0f;
        }
        dg_context_bind_default(ctx);
        dg_context_finish_frame(ctx);
        double t0 = cpu_ms();
        r = dg_fluid2d_splat(f, &sp);
        if (r == DG_OK) r = dg_fluid2d_step(f, 1.0f / 30.0f);
        dg_clear(ctx, 0.08f, 0.09f, 0.12f, 1.0f);
        if (r == DG_OK) r = dg_fluid2d_render(f, &rd);
        dg_context_finish_frame(ctx);
        times[s] = cpu_ms() - t0;
    }
    if (r == DG_OK) r = dg_read_pixels(ctx, 0, 0, PANEL, PANEL, &out.img);
    if (r == DG_OK) out.ms = median(times, g_steps2d);
    else fprintf(stderr, "          strip panel %s: %s\n", settings, dg_last_error());
    if (keep && r == DG_OK) *keep = f;
    else dg_fluid2d_destroy(f);
    return out;
}

/* One state drawn with a render desc: the picture and the render's median
 * CPU time over 9 renders. */
static panel render_panel(dg_context *ctx, dg_fluid2d *f, const dg_fluid2d_render_desc *rd, const char *settings) {
    panel out;
    memset(&out, 0, sizeof out);
    out.ms = -1.0;
    snprintf(out.settings, sizeof out.settings, "%s", settings);
    double times[9];
    dg_result r = DG_OK;
    for (int k = 0; k < 9 && r == DG_OK; ++k) {
        dg_context_bind_default(ctx);
        dg_context_finish_frame(ctx);
        double t0 = cpu_ms();
        dg_clear(ctx, 0.08f, 0.09f, 0.12f, 1.0f);
        r = dg_fluid2d_render(f, rd);
        dg_context_finish_frame(ctx);
        times[k] = cpu_ms() - t0;
    }
    if (r == DG_OK) r = dg_read_pixels(ctx, 0, 0, PANEL, PANEL, &out.img);
    if (r == DG_OK) out.ms = median(times + 1, 8); /* the first makes the programs */
    else fprintf(stderr, "          strip panel %s: %s\n", settings, dg_last_error());
    return out;
}

/* ---- 3D: the same rising smoke at three grid sizes ------------------------ */

static panel run_smoke3d(dg_context *ctx, int n, const char *settings) {
    panel out;
    memset(&out, 0, sizeof out);
    out.ms = -1.0;
    snprintf(out.settings, sizeof out.settings, "%s", settings);
    const float k = (float)n / 32.0f;
    dg_fluid3d_desc fd = dg_fluid3d_desc_default();
    fd.width = fd.height = fd.depth = n;
    fd.engine = DG_FLUID3D_ENGINE_CPU; /* on llvmpipe the faster engine */
    fd.params.buoyancy_temperature = 9.0f * k;
    fd.params.vorticity = 3.0f * k;
    fd.params.temperature_dissipation = 0.3f;
    fd.params.open_faces = DG_FLUID3D_OPEN_ALL & ~DG_FLUID3D_OPEN_NEG_Y;
    dg_fluid3d *f = NULL;
    dg_volume *vol = NULL;
    dg_transfer_function *tf = NULL;
    dg_volume_renderer *vr = NULL;
    dg_result r = dg_fluid3d_create(NULL, &fd, &f);
    dg_volume_desc vd = {n, n, n, {0, 0, 0}, false};
    if (r == DG_OK) r = dg_volume_create(&vd, &vol);
    dg_transfer_function_desc td = dg_transfer_function_smoke(6.0f);
    if (r == DG_OK) r = dg_transfer_function_create(&td, &tf);
    if (r == DG_OK) r = dg_volume_renderer_create(ctx, NULL, &vr);
    double times[STEPS3D];
    dgs_params p;
    memset(&p, 0, sizeof p);
    p.width = p.height = PANEL;
    for (int s = 0; s < g_steps3d && r == DG_OK; ++s) {
        float t = (float)s / 24.0f, c = 0.5f * (float)n;
        dg_fluid3d_splat_desc sp;
        memset(&sp, 0, sizeof sp);
        sp.position = dg_v3(c + 0.1f * n * sinf(2.1f * t), 0.125f * n, c + 0.1f * n * cosf(1.7f * t));
        sp.radius = 0.09f * n;
        sp.velocity = dg_v3(8.0f * k * cosf(3.3f * t), 14.0f * k, 8.0f * k * sinf(2.9f * t));
        sp.density = 0.6f;
        sp.temperature = 0.9f;
        dg_context_bind_default(ctx);
        dg_context_finish_frame(ctx);
        double t0 = cpu_ms();
        r = dg_fluid3d_splat(f, &sp);
        if (r == DG_OK) r = dg_fluid3d_step(f, 1.0f / 24.0f);
        size_t cells = (size_t)n * n * n;
        if (r == DG_OK) r = dg_fluid3d_read(f, DG_FLUID3D_DENSITY, dg_volume_density(vol), cells);
        if (r == DG_OK) r = dg_volume_touch(vol);
        if (r != DG_OK) break;
        dg_clear(ctx, 0.09f, 0.10f, 0.13f, 1.0f);
        dgs_orbit_camera(ctx, &p, 0.5f, 0.15f, 2.2f);
        dg_volume_view v;
        memset(&v, 0, sizeof v);
        v.model = dg_mat4_scale(dg_v3(1.5f, 1.5f, 1.5f));
        dg_volume_draw_desc dd;
        memset(&dd, 0, sizeof dd);
        if (dg_context_backend(ctx) == DG_BACKEND_SHADER) {
            dd.light_dir = dg_v3(-0.5f, -1.0f, -0.35f);
            dd.ambient = dg_v3(0.3f, 0.32f, 0.38f);
            dd.light_steps = 6;
        }
        r = dg_volume_renderer_draw(vr, vol, tf, &v, &dd);
        dg_context_finish_frame(ctx);
        times[s] = cpu_ms() - t0;
    }
    if (r == DG_OK) r = dg_read_pixels(ctx, 0, 0, PANEL, PANEL, &out.img);
    if (r == DG_OK) out.ms = median(times, g_steps3d);
    else fprintf(stderr, "          strip panel %s: %s\n", settings, dg_last_error());
    dg_context_bind_default(ctx);
    dg_volume_renderer_destroy(vr);
    dg_transfer_function_destroy(tf);
    dg_volume_destroy(vol);
    dg_fluid3d_destroy(f);
    return out;
}

/* ---- the strips ------------------------------------------------------------ */

typedef struct strip_def {
    const char *file, *title, *note; /* note: %d is the steps per panel */
} strip_def;

static void finish_strip(FILE *html, const char *out, const strip_def *sd, panel *p, int n) {
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", out, sd->file);
    bool ok = write_strip(path, p, n);
    fprintf(html, "<h2>%s</h2>\n<p>", sd->title);
    fprintf(html, sd->note, strstr(sd->file, "3d") ? g_steps3d : g_steps2d);
    fprintf(html, "</p>\n");
    if (ok) fprintf(html, "<p><img src=\"%s\" alt=\"%s\"></p>\n", sd->file, sd->title);
    else fprintf(html, "<p>could not write %s</p>\n", sd->file);
    for (int k = 0; k < n; ++k) {
        printf("| %s | %s | %.2f |\n", sd->file, p[k].settings, p[k].ms);
        dg_image_free(&p[k].img);
    }
}

int dgg_write_strips(const char *out, int frames_override) {
    if (frames_override > 0) {
        g_steps2d = frames_override < STEPS2D ? frames_override : STEPS2D;
        g_steps3d = frames_override < STEPS3D ? frames_override : STEPS3D;
    }
    dg_context_desc cd;
    memset(&cd, 0, sizeof cd);
    cd.profile = DG_PROFILE_ES3;
    cd.width = PANEL;
    cd.height = PANEL;
    dg_context *ctx = NULL;
    if (dg_context_create(&cd, &ctx) != DG_OK) {
        fprintf(stderr, "dmgl-gallery: no comparison strips, they need es3: %s\n", dg_last_error());
        return -1;
    }
    char path[4096];
    snprintf(path, sizeof path, "%s/strips.html", out);
    FILE *html = fopen(path, "w");
    if (!html) {
        dg_context_destroy(ctx);
        return 1;
    }
    const dg_caps *caps = dg_context_caps(ctx);
    fprintf(html, "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>DMGL comparison strips</title>\n"
                  "<style>body{font-family:sans-serif;background:#222;color:#ddd;margin:1em}a{color:#9cf}"
                  "img{max-width:100%%;border:1px solid #444}</style></head><body>\n"
                  "<h1>Comparison strips</h1>\n<p><a href=\"index.html\">gallery</a> &middot; ES 3 context: %s | %s"
                  " &middot; times are the median CPU time of the process per frame (step and render, to glFinish; "
                  "llvmpipe renders in the process's threads), steadier than wall time on a shared machine</p>\n",
            caps->version, caps->renderer);
    printf("| strip | panel | CPU ms/frame |\n|---|---|---:|\n");
    fprintf(stderr, "          strips: 2D grid sizes, solvers, engines, light; 3D grid sizes\n");
    panel p[MAX_PANELS];
    char label[96];
    /* 1. grid size */
    const int sizes[4] = {32, 64, 128, 256};
    for (int k = 0; k < 4; ++k) {
        smoke2d c = {sizes[k], DG_FLUID2D_ENGINE_GPU, DG_FLUID2D_STORAGE_AUTO, DG_FLUID2D_PRESSURE_JACOBI, 20, false};
        snprintf(label, sizeof label, "%d^2, Jacobi 20", sizes[k]);
        p[k] = run_smoke2d(ctx, &c, label, NULL);
    }
    const strip_def grid = {"strip_fluid2d_grid.png", "2D grid size",
                            "The same plume (source, forces and speeds scaled with the grid) at 32&sup2;, 64&sup2;, "
                            "128&sup2; and 256&sup2; cells, GPU engine, 20 Jacobi sweeps, %d steps of 1/30 s."};
    finish_strip(html, out, &grid, p, 4);
    /* 2. pressure solve */
    for (int k = 0; k < 5; ++k) {
        smoke2d c = {128, DG_FLUID2D_ENGINE_GPU, DG_FLUID2D_STORAGE_AUTO,
                     k < 4 ? DG_FLUID2D_PRESSURE_JACOBI : DG_FLUID2D_PRESSURE_MULTIGRID, k < 4 ? 20 * (k + 1) : 2, false};
        if (k < 4) snprintf(label, sizeof label, "Jacobi %d", 20 * (k + 1));
        else snprintf(label, sizeof label, "multigrid, 2 V");
        p[k] = run_smoke2d(ctx, &c, label, NULL);
    }
    const strip_def solve = {"strip_fluid2d_solver.png", "2D pressure solve",
                             "128&sup2; cells, GPU engine: 20, 40, 60 and 80 Jacobi sweeps (warm-started) and 2 "
                             "multigrid V-cycles per step (%d steps); fewer sweeps leave divergence that damps the swirls."};
    finish_strip(html, out, &solve, p, 5);
    /* 3. engines and storage */
    const struct {
        dg_fluid2d_engine e;
        dg_fluid2d_storage s;
        const char *name;
    } eng[4] = {{DG_FLUID2D_ENGINE_CPU, DG_FLUID2D_STORAGE_AUTO, "cpu engine"},
                {DG_FLUID2D_ENGINE_GPU, DG_FLUID2D_STORAGE_FLOAT32, "gpu rgba32f"},
                {DG_FLUID2D_ENGINE_GPU, DG_FLUID2D_STORAGE_HALF, "gpu rgba16f"},
                {DG_FLUID2D_ENGINE_GPU, DG_FLUID2D_STORAGE_FIXED8, "gpu fixed8"}};
    for (int k = 0; k < 4; ++k) {
        smoke2d c = {128, eng[k].e, eng[k].s, DG_FLUID2D_PRESSURE_JACOBI, 20, false};
        snprintf(label, sizeof label, "%s", eng[k].name);
        p[k] = run_smoke2d(ctx, &c, label, NULL);
    }
    const strip_def engines = {"strip_fluid2d_engines.png", "2D engines",
                               "128&sup2; cells, 20 Jacobi sweeps: the CPU engine (the reference) and the GPU engine "
                               "with float, half-float and 16-bit fixed-point storage; the plume is chaotic, so "
                               "rounding differences grow into different swirls over %d steps."};
    finish_strip(html, out, &engines, p, 4);
    /* 4. light stages: one smoke state and one fire state, each drawn plain and lit */
    dg_fluid2d *sf = NULL, *ff = NULL;
    smoke2d cs = {128, DG_FLUID2D_ENGINE_GPU, DG_FLUID2D_STORAGE_AUTO, DG_FLUID2D_PRESSURE_JACOBI, 20, false};
    smoke2d cf = cs;
    cf.fire = true;
    panel tmp = run_smoke2d(ctx, &cs, "", &sf);
    dg_image_free(&tmp.img);
    tmp = run_smoke2d(ctx, &cf, "", &ff);
    dg_image_free(&tmp.img);
    int np = 0;
    if (sf) {
        dg_fluid2d_render_desc rd = smoke_look(false);
        rd.shade = false;
        p[np++] = render_panel(ctx, sf, &rd, "smoke, plain");
        rd.shade = true;
        rd.light_direction = (dg_vec2){-0.45f, 1.0f};
        p[np++] = render_panel(ctx, sf, &rd, "shade, light up-left");
        rd.rays = 0.55f;
        p[np++] = render_panel(ctx, sf, &rd, "shade + rays 0.55");
    }
    if (ff) {
        dg_fluid2d_render_desc rd = smoke_look(true);
        p[np++] = render_panel(ctx, ff, &rd, "fire, plain");
        rd.bloom = 1.2f;
        rd.bloom_threshold = 0.55f;
        rd.bloom_radius = 3.0f;
        p[np++] = render_panel(ctx, ff, &rd, "bloom 1.2, sigma 3");
    }
    dg_fluid2d_destroy(sf);
    dg_fluid2d_destroy(ff);
    const strip_def light = {"strip_fluid2d_light.png", "2D light",
                             "One 128&sup2; smoke state and one fire state (GPU engine), each drawn plain and with "
                             "the light stages of dg_fluid2d_render after %d steps; the times are the render's alone."};
    finish_strip(html, out, &light, p, np);
    /* 5. 3D grid size */
    const int sizes3[3] = {32, 64, 128};
    for (int k = 0; k < 3; ++k) {
        snprintf(label, sizeof label, "%d^3, Jacobi 20", sizes3[k]);
        p[k] = run_smoke3d(ctx, sizes3[k], label);
    }
    const strip_def grid3 = {"strip_fluid3d_grid.png", "3D grid size",
                             "Rising smoke (forces and speeds scaled with the grid) at 32&sup3;, 64&sup3; and "
                             "128&sup3; cells, CPU engine (on llvmpipe the faster one), ray-marched on ES 3, %d steps of 1/24 s."};
    finish_strip(html, out, &grid3, p, 3);
    fprintf(html, "</body></html>\n");
    fclose(html);
    dg_context_destroy(ctx);
    return 0;
}
