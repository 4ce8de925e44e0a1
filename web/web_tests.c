/* The web page's test modes, for the headless browser test (test_web):
 * ?test=1 runs every scene (each must draw something; the lit scene's
 * pixels are checked), checks anti-aliasing against an analytic edge, the
 * settings (URL and panel), the bench mode's rows and touch input, then
 * loses the context (WEBGL_lose_context) while the showcase runs and
 * checks it after the restore; ?test=2 checks the showcase's pixels and
 * the page layout at the window's size. Each reports PASS/FAIL lines into
 * the page's #result and sets the title to DMGL TESTS PASS or FAIL. */
#include "web_app.h"

#include <emscripten.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The layout report (shell.html's layoutReport) into buf. */
EM_JS(void, dgw_layout_report, (char *buf, int size), { stringToUTF8(layoutReport(), buf, size); });

/* Synthetic touch pointers on the canvas, dispatched through the browser's
 * own event path to shell.html's handlers: one finger drags 60 buffer
 * pixels right, then two fingers spread from 40 to 120 pixels apart. */
EM_JS(void, dgw_synthesize_touches, (void), {
    var c = document.getElementById('canvas');
    var r = c.getBoundingClientRect(), sx = r.width / c.width, sy = r.height / c.height;
    function fire(type, id, x, y) {
        c.dispatchEvent(new PointerEvent(type, {pointerId: id, pointerType: 'touch', isPrimary: id == 1, button: 0,
                                                buttons: type == 'pointerup' ? 0 : 1, clientX: r.left + x * sx,
                                                clientY: r.top + y * sy, bubbles: true, cancelable: true}));
    }
    fire('pointerdown', 1, 200, 200);
    fire('pointermove', 1, 230, 200);
    fire('pointermove', 1, 260, 200);
    fire('pointerup', 1, 260, 200);
    fire('pointerdown', 1, 300, 240);
    fire('pointerdown', 2, 340, 240);
    fire('pointermove', 1, 280, 240);
    fire('pointermove', 2, 360, 240);
    fire('pointermove', 1, 260, 240);
    fire('pointermove', 2, 380, 240);
    fire('pointerup', 1, 260, 240);
    fire('pointerup', 2, 380, 240);
});

/* ---- test mode: every scene renders; the lit scene's pixels are right ---- */

/* The showcase after 20 frames: not blank (under 3/4 of the frame keeps the
 * exact colour of its top-left pixel, as the clear colour would where
 * nothing is drawn, and it shows at least 32 colours of 4 bits a channel), lit (mean
 * luminance 25..230 of 255) and lit everywhere that matters (at least 7 of
 * the 3x3 regions average 15/255 or more, and the centre region shows
 * detail: its luminance varies by a standard deviation of 8/255 or more). */
static int check_showcase_frames(bool ok, char *report, size_t size, size_t *n, int *failures);

static int check_showcase(char *report, size_t size, size_t *n, int *failures) {
    const dgs_scene *s = dgw_showcase_scene();
    if (!s) {
        *n += (size_t)snprintf(report + *n, size - *n, "FAIL showcase: no scene named showcase*\n");
        ++*failures;
        return 0;
    }
    return check_showcase_frames(dgw_start_scene(s), report, size, n, failures);
}

/* The running scene (the showcase) for 20 more frames, then its pixels. */
static int check_showcase_frames(bool ok, char *report, size_t size, size_t *n, int *failures) {
    const dgs_scene *s = dgw.scene;
    ok = ok && s;
    for (int f = 0; f < 20 && ok; ++f) {
        dg_context_bind_default(dgw.ctx);
        ok = s->frame(dgw.ctx, dgw.state, &dgw.params) == DG_OK;
        dgw.params.frame++;
        dgw.params.time += 1.0f / 30.0f;
    }
    dg_image img;
    memset(&img, 0, sizeof img);
    dg_context_bind_default(dgw.ctx);
    if (ok) ok = dg_read_pixels(dgw.ctx, 0, 0, dgw.width, dgw.height, &img) == DG_OK;
    double mean = 0, cell[9] = {0}, centre_sq = 0;
    long cells[9] = {0};
    double top_share = 1;
    int colours = 0;
    if (ok) {
        static int hist[4096];
        memset(hist, 0, sizeof hist);
        int w = img.width, h = img.height, same = 0;
        const uint8_t *corner = dg_image_at(&img, 0, 0);
        uint8_t c0[3] = {corner[0], corner[1], corner[2]};
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const uint8_t *px = dg_image_at(&img, x, y);
                double l = 0.299 * px[0] + 0.587 * px[1] + 0.114 * px[2];
                int k = (y * 3 / h) * 3 + x * 3 / w;
                mean += l;
                cell[k] += l;
                cells[k]++;
                if (k == 4) centre_sq += l * l;
                int b = (px[0] >> 4) << 8 | (px[1] >> 4) << 4 | (px[2] >> 4);
                colours += hist[b]++ == 0;
                same += px[0] == c0[0] && px[1] == c0[1] && px[2] == c0[2];
            }
        mean /= (double)w * h;
        top_share = (double)same / ((double)w * h);
    }
    int lit_cells = 0;
    for (int k = 0; k < 9; ++k) {
        cell[k] /= cells[k] > 0 ? (double)cells[k] : 1.0;
        lit_cells += cell[k] >= 15.0;
    }
    double centre_sd = cells[4] > 0 ? sqrt(fmax(centre_sq / cells[4] - cell[4] * cell[4], 0)) : 0;
    bool not_blank = ok && top_share < 0.75 && colours >= 32, lit = ok && mean >= 25 && mean <= 230,
         regions = ok && lit_cells >= 7 && centre_sd >= 8;
    *n += (size_t)snprintf(report + *n, size - *n,
                           "%s showcase %s not blank (the corner's colour on %.1f%% of the frame, < 75%%; %d colours, >= 32)\n"
                           "%s showcase lit (mean luminance %.1f, 25..230)\n"
                           "%s showcase regions lit (%d of 9 regions >= 15, centre sd %.1f >= 8)\n",
                           not_blank ? "PASS" : "FAIL", s->name, 100 * top_share, colours, lit ? "PASS" : "FAIL", mean,
                           regions ? "PASS" : "FAIL", lit_cells, centre_sd);
    *failures += !not_blank + !lit + !regions;
    dg_image_free(&img);
    dgw_stop_scene();
    return not_blank + lit + regions;
}

/* ---- anti-aliasing: an analytic edge's coverage (issue 17) ---------------------- */

/* A square of half-size 17 turned by 0.35 rad and a thin sliver (1 to 4
 * pixels tall), white on black in the bottom-left 64x64 pixels, as
 * tests/core/test_antialias.c draws them natively. */
#define AA_N 64
typedef struct aa_poly {
    int n;
    float x[4], y[4]; /* counter-clockwise, window pixels (y up) */
} aa_poly;

static void aa_polys(aa_poly p[2]) {
    p[0].n = 4;
    for (int i = 0; i < 4; ++i) {
        float a = 0.35f + (float)i * DG_PI / 2;
        p[0].x[i] = 33.3f + 17.0f * sqrtf(2.0f) * cosf(a + DG_PI / 4);
        p[0].y[i] = 35.1f + 17.0f * sqrtf(2.0f) * sinf(a + DG_PI / 4);
    }
    p[1].n = 3;
    p[1].x[0] = 3.2f, p[1].y[0] = 2.3f;
    p[1].x[1] = 61.1f, p[1].y[1] = 4.9f;
    p[1].x[2] = 4.1f, p[1].y[2] = 6.6f;
}

/* Area of the pixel square [px,px+1]x[py,py+1] inside convex polygon p:
 * the square clipped by each edge's half-plane, then the shoelace formula. */
static double aa_area(const aa_poly *p, int px, int py) {
    double vx[16] = {px, px + 1, px + 1, px}, vy[16] = {py, py, py + 1, py + 1};
    int n = 4;
    for (int e = 0; e < p->n && n > 0; ++e) {
        double ax = p->x[e], ay = p->y[e], bx = p->x[(e + 1) % p->n], by = p->y[(e + 1) % p->n];
        double ox[16], oy[16];
        int m = 0;
        for (int i = 0; i < n; ++i) {
            int j = (i + 1) % n;
            double si = (bx - ax) * (vy[i] - ay) - (by - ay) * (vx[i] - ax);
            double sj = (bx - ax) * (vy[j] - ay) - (by - ay) * (vx[j] - ax);
            if (si >= 0) ox[m] = vx[i], oy[m] = vy[i], ++m;
            if ((si >= 0) != (sj >= 0)) {
                double k = si / (si - sj);
                ox[m] = vx[i] + k * (vx[j] - vx[i]);
                oy[m] = vy[i] + k * (vy[j] - vy[i]);
                ++m;
            }
        }
        n = m;
        memcpy(vx, ox, sizeof(double) * (size_t)m);
        memcpy(vy, oy, sizeof(double) * (size_t)m);
    }
    double a = 0;
    for (int i = 0; i < n; ++i) a += vx[i] * vy[(i + 1) % n] - vx[(i + 1) % n] * vy[i];
    return fabs(a) * 0.5;
}

typedef struct aa_stats {
    int edge, partial;         /* pixels with 0 < area < 1; of those, read neither 0 nor 255 */
    double max_err, mean_err;  /* |read / 255 - area| over the edge pixels */
    int inside_bad, outside_bad, not_binary;
    bool ok;                   /* drawn and read */
} aa_stats;

/* Draws the polygons (emission only) into ctx's default framebuffer and
 * compares each pixel of the bottom-left 64x64 with its exact area. */
static aa_stats aa_measure(dg_context *ctx, int width, int height) {
    aa_stats s;
    memset(&s, 0, sizeof s);
    aa_poly p[2];
    aa_polys(p);
    dg_vertex v[7];
    uint32_t idx[9] = {0, 1, 2, 0, 2, 3, 4, 5, 6};
    memset(v, 0, sizeof v);
    for (int k = 0, q = 0; q < 2; ++q)
        for (int i = 0; i < p[q].n; ++i, ++k) {
            v[k].position[0] = p[q].x[i];
            v[k].position[1] = p[q].y[i];
            v[k].normal[2] = 1;
        }
    dg_mesh_data md = {.vertices = v, .vertex_count = 7, .indices = idx, .index_count = 9};
    dg_mesh *mesh = NULL;
    dg_light light;
    memset(&light, 0, sizeof light);
    light.direction = dg_v3(0, 0, -1); /* colour and ambient zero: emission alone */
    dg_material m = dg_material_default();
    m.diffuse = dg_v4(0, 0, 0, 1);
    m.emission = dg_v3(1, 1, 1);
    dg_image img;
    memset(&img, 0, sizeof img);
    s.ok = dg_context_bind_default(ctx) == DG_OK && dg_mesh_create(ctx, &md, &mesh) == DG_OK;
    if (s.ok) {
        dg_clear(ctx, 0, 0, 0, 1);
        s.ok = dg_set_camera(ctx, dg_mat4_identity(), dg_mat4_ortho(0, (float)width, 0, (float)height, -1, 1)) == DG_OK &&
               dg_set_light(ctx, &light) == DG_OK && dg_draw(ctx, &(dg_draw_desc){.mesh = mesh, .material = &m}) == DG_OK &&
               dg_read_pixels(ctx, 0, 0, AA_N, AA_N, &img) == DG_OK;
    }
    for (int y = 0; s.ok && y < AA_N; ++y)
        for (int x = 0; x < AA_N; ++x) {
            int raw = dg_image_at(&img, x, AA_N - 1 - y)[0]; /* image rows run top to bottom */
            double a = aa_area(&p[0], x, y) + aa_area(&p[1], x, y), e = fabs(raw / 255.0 - a);
            s.not_binary += raw != 0 && raw != 255;
            if (a >= 1.0 - 1e-9) s.inside_bad += raw != 255;
            else if (a <= 1e-9) s.outside_bad += raw != 0;
            else {
                ++s.edge;
                s.partial += raw != 0 && raw != 255;
                s.mean_err += e;
                if (e > s.max_err) s.max_err = e;
            }
        }
    if (s.edge) s.mean_err /= s.edge;
    dg_image_free(&img);
    dg_mesh_destroy(mesh);
    return s;
}

/* A hidden 64x64 canvas for a second WebGL context (antialias off). */
EM_JS(void, dgw_add_canvas, (const char *id, int w, int h), {
    var c = document.createElement('canvas');
    c.id = UTF8ToString(id);
    c.width = w;
    c.height = h;
    c.style.display = 'none';
    document.body.appendChild(c);
});
EM_JS(void, dgw_remove_canvas, (const char *id), {
    var c = document.getElementById(UTF8ToString(id));
    if (c) c.remove();
});

/* Tolerances, as native (test_antialias): with 4 samples a pixel's
 * coverage is quantised to quarters at fixed sample points, so one pixel
 * may be off by a quarter or a little more where an edge passes between
 * samples; the mean over the edge pixels is what anti-aliasing buys.
 * Without it every pixel is 0 or 255 and the mean error is large. */
#define AA_MAX_ERR 0.30
#define AA_MEAN_ERR 0.10
#define OFF_MEAN_ERR_MIN 0.15

/* The page's own framebuffer (antialias on: the default, samples 0) and a
 * second context made with samples 1 on a hidden canvas (hard edges). */
static int check_antialias(char *report, size_t size, size_t *n, int *failures) {
    int samples = dg_context_caps(dgw.ctx)->samples;
    aa_stats on = aa_measure(dgw.ctx, dgw.width, dgw.height);
    bool on_ok = on.ok && samples > 1 && on.edge > 100 && on.inside_bad == 0 && on.outside_bad == 0 &&
                 on.partial * 2 > on.edge && on.max_err <= AA_MAX_ERR && on.mean_err <= AA_MEAN_ERR;
    *n += (size_t)snprintf(report + *n, size - *n,
                           "%s antialias on (%d samples): %d edge pixels, %d partial (> half), |coverage - exact area| "
                           "max %.3f (<= %.2f) mean %.3f (<= %.2f); inside wrong %d, outside wrong %d\n",
                           on_ok ? "PASS" : "FAIL", samples, on.edge, on.partial, on.max_err, AA_MAX_ERR, on.mean_err,
                           AA_MEAN_ERR, on.inside_bad, on.outside_bad);
    dg_context_desc off_desc = dgw.desc;
    off_desc.samples = 1;
    EMSCRIPTEN_WEBGL_CONTEXT_HANDLE off_gl = 0;
    dg_context *off = NULL;
    dgw_add_canvas("aa_off", AA_N, AA_N);
    aa_stats hard;
    memset(&hard, 0, sizeof hard);
    int off_samples = 0;
    if (dgw_create_context("#aa_off", &off_desc, &off_gl, &off) == DG_OK) {
        off_samples = dg_context_caps(off)->samples;
        hard = aa_measure(off, AA_N, AA_N);
        dg_context_destroy(off);
        emscripten_webgl_destroy_context(off_gl);
    }
    dgw_remove_canvas("aa_off");
    emscripten_webgl_make_context_current(dgw.gl);
    bool off_ok = hard.ok && off_samples == 1 && hard.not_binary == 0 && hard.edge > 100 && hard.mean_err >= OFF_MEAN_ERR_MIN;
    *n += (size_t)snprintf(report + *n, size - *n,
                           "%s antialias off (samples 1, granted %d): %d pixels neither 0 nor 255 (0); %d edge pixels, "
                           "|coverage - exact area| mean %.3f (>= %.2f)\n",
                           off_ok ? "PASS" : "FAIL", off_samples, hard.not_binary, hard.edge, hard.mean_err, OFF_MEAN_ERR_MIN);
    *failures += !on_ok + !off_ok;
    return on_ok + off_ok;
}

/* The page fits the window: the report of shell.html's layoutReport(). */
static int check_layout(char *report, size_t size, size_t *n, int *failures) {
    char buf[512];
    dgw_layout_report(buf, sizeof buf);
    *n += (size_t)snprintf(report + *n, size - *n, "%s", buf);
    int passed = 0;
    for (const char *p = buf; (p = strstr(p, "PASS")) != NULL; p += 4) passed++;
    for (const char *p = buf; (p = strstr(p, "FAIL")) != NULL; p += 4) ++*failures;
    return passed;
}

/* ?test=2: the showcase's pixels and the layout at this window size. */
void dgw_run_layout_tests(void) {
    char report[4096];
    size_t n = 0;
    int failures = 0, passed = 0;
    dgw_menu(0);
    n += (size_t)snprintf(report + n, sizeof report - n, "WebGL %d, canvas %dx%d\n", dgw.webgl, dgw.width, dgw.height);
    passed += check_showcase(report, sizeof report, &n, &failures);
    passed += check_layout(report, sizeof report, &n, &failures);
    n += (size_t)snprintf(report + n, sizeof report - n, "webgl%d: %d passed, %d failed\n", dgw.webgl, passed, failures);
    dgw_text("result", report);
    dgw_title(failures == 0 && passed > 0 ? "DMGL TESTS PASS" : "DMGL TESTS FAIL");
}

EM_JS(void, dgw_get_text, (const char *id, char *buf, int size), {
    var e = document.getElementById(UTF8ToString(id));
    stringToUTF8(e ? e.textContent : "", buf, size);
});

/* ---- settings and the bench mode (issue 16) -------------------------------------- */

/* shell.html's setting(): what a panel change does (URL, page, panel). */
EM_JS(void, dgw_js_setting, (const char *name, const char *value), { setting(UTF8ToString(name), UTF8ToString(value)); });
EM_JS(void, dgw_panel_value, (const char *name, char *buf, int size), {
    var e = document.getElementById('p-' + UTF8ToString(name));
    stringToUTF8(e ? String(e.value) : "", buf, size);
});
EM_JS(void, dgw_url_query, (char *buf, int size), { stringToUTF8(location.search, buf, size); });

/* A fluid scene through the panel's path: each setting reaches the
 * controls, the panel and the URL, the scene still renders with them; bad
 * values are refused with a message and change nothing. */
static int check_settings(char *report, size_t size, size_t *n, int *failures) {
    const dgs_scene *s = dgs_find("fluid2d_fire");
    bool ok = s && dgw_start_scene(s);
    static const char *const set[][2] = {{"grid", "32"}, {"iters", "7"}, {"solver", "multigrid"}, {"vorticity", "0"},
                                         {"storage", "rgba16f"}, {"effects", "0"}};
    for (size_t k = 0; k < sizeof set / sizeof set[0]; ++k) dgw_js_setting(set[k][0], set[k][1]);
    const dgs_controls *c = &dgw.controls;
    bool half = dgw_storage_available(DG_FLUID2D_STORAGE_HALF);
    bool controls_ok = c->grid_size == 32 && c->pressure_iterations == 7 && c->solver == 1 && c->vorticity < 0 &&
                       (!half || c->storage == DG_FLUID2D_STORAGE_HALF) && DGS_IS_BASELINE(&dgw.params);
    char grid[16], url[512];
    dgw_panel_value("grid", grid, sizeof grid);
    dgw_url_query(url, sizeof url);
    bool shown = !strcmp(grid, "32") && strstr(url, "grid=32") && strstr(url, "solver=multigrid") && strstr(url, "iters=7");
    for (int f = 0; f < 3 && ok; ++f) ok = dg_context_bind_default(dgw.ctx) == DG_OK && s->frame(dgw.ctx, dgw.state, &dgw.params) == DG_OK;
    /* refused: out of range, unknown; the controls keep their values */
    bool refused = !dgw_apply_setting("grid", "5") && !dgw_apply_setting("iters", "-3") &&
                   !dgw_apply_setting("storage", "rgba64") && !dgw_apply_setting("colour", "red") && c->grid_size == 32 &&
                   c->pressure_iterations == 7;
    char status[256];
    dgw_get_text("status", status, sizeof status);
    refused = refused && strstr(status, "refused") != NULL;
    for (int f = 0; f < 2 && ok; ++f) ok = dg_context_bind_default(dgw.ctx) == DG_OK && s->frame(dgw.ctx, dgw.state, &dgw.params) == DG_OK;
    *n += (size_t)snprintf(report + *n, size - *n,
                           "%s settings: grid 32, iters 7, multigrid, vorticity off, rgba16f, effects off reach the "
                           "controls (%s), the panel and URL (%s \"%.80s\"), fluid2d_fire renders with them (%s)\n"
                           "%s settings refused with a message (\"%.50s...\"), nothing changed\n",
                           controls_ok && shown && ok ? "PASS" : "FAIL", controls_ok ? "yes" : "no", shown ? "yes" : "no",
                           url, ok ? "yes" : dg_last_error(), refused ? "PASS" : "FAIL", status);
    *failures += !(controls_ok && shown && ok) + !refused;
    dgw_stop_scene();
    dgw_text("status", "");
    memset(&dgw.controls, 0, sizeof dgw.controls);
    dgw.controls.storage = (int)dgw_default_storage();
    dgw.params.arg = NULL;
    return (controls_ok && shown && ok) + refused;
}

/* ?bench's loop on one small case, one round of each kind: the rows in
 * dmgl-bench's CSV format (its header; case, backend, storage and grid
 * columns; the four metrics with their units). The test runs under
 * headless Chromium's virtual time, whose clock stands still while the
 * page computes, so the times are not checked here: scripts/bench-web.sh
 * measures them. */
static int check_bench(char *report, size_t size, size_t *n, int *failures) {
    dgw_bench_cases cases;
    memset(&cases, 0, sizeof cases);
    cases.count = 1;
    cases.grid[0] = 16;
    cases.iterations[0] = 5;
    cases.storage_count = 1;
    cases.storage[0] = dgw_default_storage();
    int done = dgw_bench_run_cases(0.2, 1, &cases);
    const char *csv = dgw_bench_csv();
    bool header = !strncmp(csv, "suite,case,backend,metric,value,unit,threads,storage,grid\n", 58);
    char prefix[96], tail[64];
    snprintf(prefix, sizeof prefix, "fluid2d,\"fluid 16x16 iters=5\",webgl%d,", dgw.webgl);
    snprintf(tail, sizeof tail, ",1,%s,16x16\n", dg_fluid2d_storage_name(cases.storage[0]));
    static const char *const metrics[4][2] = {
        {"steps_per_s", "steps/s"}, {"ms_per_step", "ms"}, {"fps_render", "frames/s"}, {"passes_per_step", "passes"}};
    int good = 0;
    double passes = 0;
    for (int k = 0; k < 4; ++k) {
        char want[160];
        snprintf(want, sizeof want, "%s%s,", prefix, metrics[k][0]);
        const char *row = strstr(csv, want), *end = row ? strchr(row, '\n') : NULL;
        if (!row || !end) continue;
        char *after;
        double v = strtod(row + strlen(want), &after);
        char unit[80];
        snprintf(unit, sizeof unit, ",%s%s", metrics[k][1], tail);
        good += after && !strncmp(after, unit, strlen(unit)) && v >= 0;
        if (k == 3) passes = v;
    }
    bool ok = done == 1 && header && good == 4 && passes >= 5; /* at least one pass per Jacobi sweep */
    *n += (size_t)snprintf(report + *n, size - *n,
                           "%s bench mode: %d case, CSV header %s, %d of 4 rows as dmgl-bench's (%.0f passes per step)\n",
                           ok ? "PASS" : "FAIL", done, header ? "as dmgl-bench's" : "WRONG", good, passes);
    *failures += !ok;
    return ok;
}

/* ---- context loss (issue 13): WEBGL_lose_context, then the restore --------------- */

/* What ?test=1 found so far; the loss test, which waits for the browser's
 * events, adds its lines and ends the report. */
static char g_report[16384];
static size_t g_n;
static int g_passed, g_failures;

static void finish_report(void) {
    g_n += (size_t)snprintf(g_report + g_n, sizeof g_report - g_n, "webgl%d: %d passed, %d failed\n", dgw.webgl, g_passed,
                            g_failures);
    dgw_text("result", g_report);
    dgw_title(g_failures == 0 && g_passed > 0 ? "DMGL TESTS PASS" : "DMGL TESTS FAIL");
}

static void result_line(bool ok, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    g_n += (size_t)snprintf(g_report + g_n, sizeof g_report - g_n, "%s ", ok ? "PASS" : "FAIL");
    g_n += (size_t)vsnprintf(g_report + g_n, sizeof g_report - g_n, fmt, ap);
    va_end(ap);
    g_n += (size_t)snprintf(g_report + g_n, sizeof g_report - g_n, "\n");
    g_passed += ok;
    g_failures += !ok;
}

/* The extension loses the canvas's context as a GPU reset would; the
 * browser then sends webglcontextlost (to shell.html's handler). */
EM_JS(int, dgw_lose_context, (void), {
    var ext = GLctx ? GLctx.getExtension('WEBGL_lose_context') : null;
    if (!ext) return 0;
    window.dgwLoseContext = ext;
    ext.loseContext();
    return 1;
});
/* restoreContext() after the lost event's handler has returned (the
 * browser restores only a context whose loss was preventDefault()ed). */
EM_JS(void, dgw_restore_context_soon, (void), { setTimeout(function() { window.dgwLoseContext.restoreContext(); }, 0); });

static void on_restored(dg_result r);

/* After the page's webglcontextlost handler: the page says so, DMGL calls
 * on the context and on the showcase's objects return DG_ERR_CONTEXT_LOST. */
static void on_lost(void) {
    char status[256];
    dgw_get_text("status", status, sizeof status);
    result_line(strstr(status, "context lost") != NULL, "context lost: the page says \"%.60s...\"", status);
    dg_result bind = dg_context_bind_default(dgw.ctx);
    dg_result frame = dgw.scene && dgw.scene_ok ? dgw.scene->frame(dgw.ctx, dgw.state, &dgw.params) : DG_OK;
    char frame_error[160];
    snprintf(frame_error, sizeof frame_error, "%s", frame != DG_OK ? dg_last_error() : "");
    dg_image img;
    memset(&img, 0xff, sizeof img); /* the call must clear it */
    dg_result read = dg_read_pixels(dgw.ctx, 0, 0, 8, 8, &img);
    result_line(bind == DG_ERR_CONTEXT_LOST && frame == DG_ERR_CONTEXT_LOST && read == DG_ERR_CONTEXT_LOST && !img.pixels,
                "context lost: dg_context_bind_default %s, the showcase's frame %s (%s), dg_read_pixels %s (no image: %s)",
                dg_result_string(bind), dg_result_string(frame), frame_error, dg_result_string(read),
                img.pixels ? "no" : "yes");
    if (read == DG_OK) dg_image_free(&img);
    dgw.on_lost = NULL;
    dgw.on_restored = on_restored;
    dgw_restore_context_soon();
}

/* After webglcontextrestored: dg_context_restore brought every object back
 * in place (nothing lost: DG_OK, not DG_ERR_STATE, and not the page's
 * fallback of making everything again), the same showcase goes on and its
 * pixels pass the checks they passed before the loss. */
static void on_restored(dg_result r) {
    dgw.on_restored = NULL;
    char status[256];
    dgw_get_text("status", status, sizeof status);
    bool in_place = dgw.restore_result == DG_OK && r == DG_OK && !dg_context_is_lost(dgw.ctx);
    result_line(in_place, "context restored in place by dg_context_restore (%s%s%.120s)", dg_result_string(dgw.restore_result),
                *status ? ": " : "", status);
    if (r == DG_OK) {
        int failures = 0;
        g_passed += check_showcase_frames(true, g_report, sizeof g_report, &g_n, &failures);
        g_failures += failures;
    }
    finish_report();
}

/* The showcase running (its objects on the context), then the loss. */
static void start_loss_test(void) {
    const dgs_scene *s = dgw_showcase_scene();
    bool ok = s && dgw_start_scene(s);
    for (int f = 0; f < 2 && ok; ++f) ok = dg_context_bind_default(dgw.ctx) == DG_OK && s->frame(dgw.ctx, dgw.state, &dgw.params) == DG_OK;
    dgw.on_lost = on_lost;
    if (!ok || !dgw_lose_context()) {
        dgw.on_lost = NULL;
        result_line(false, "context loss: %s", ok ? "no WEBGL_lose_context extension" : dg_last_error());
        finish_report();
    }
}

/* &skipscenes=1: the checks after the scene loop only (a quicker run). */
EM_JS(int, query_skip_scenes, (void), { return new URLSearchParams(location.search).has('skipscenes'); });
void dgw_run_tests(void) {
    char *report = g_report;
    size_t n = 0;
    int failures = 0, passed = 0;
    dgw_menu(0); /* the canvas on the page: the touches below land on it */
    const dg_caps *caps = dg_context_caps(dgw.ctx);
    n += (size_t)snprintf(report + n, sizeof g_report - n, "WebGL %d: %s / %s / profile %s\n", dgw.webgl, caps->version,
                          caps->renderer, dg_profile_name(dg_context_profile(dgw.ctx)));
    bool skip_scenes = query_skip_scenes();
    for (int i = 0; !skip_scenes && i < dgs_count() && n < sizeof g_report - 512; ++i) {
        const dgs_scene *s = dgs_get(i);
        unsigned bit = dgs_profile_bit(dg_context_profile(dgw.ctx));
        if (!(s->profiles & bit)) continue;
        bool ok = dgw_start_scene(s);
        for (int f = 0; f < 3 && ok; ++f) {
            dg_context_bind_default(dgw.ctx);
            ok = s->frame(dgw.ctx, dgw.state, &dgw.params) == DG_OK;
            dgw.params.frame++;
            dgw.params.time += dgw.params.dt;
        }
        const char *err = ok ? "" : dg_last_error();
        /* the frame must show something: not one flat colour */
        if (ok) {
            dg_context_bind_default(dgw.ctx);
            dg_image img;
            if (dg_read_pixels(dgw.ctx, 0, 0, dgw.width, dgw.height, &img) == DG_OK) {
                size_t differ = 0, total = (size_t)img.width * img.height;
                for (size_t k = 0; k < total; ++k) differ += memcmp(img.pixels + k * 4, img.pixels, 3) != 0;
                if (differ < total / 200) {
                    ok = false;
                    err = "the frame is a single flat colour";
                }
                if (!strcmp(s->name, "lit_suzanne")) {
                    /* the background is the scene's clear colour (0.12, 0.13, 0.16) */
                    const uint8_t *bg = dg_image_at(&img, 2, 2);
                    bool bg_ok = abs(bg[0] - 31) <= 1 && abs(bg[1] - 33) <= 1 && abs(bg[2] - 41) <= 1;
                    const uint8_t *c = dg_image_at(&img, img.width / 2, img.height / 2);
                    bool lit_ok = c[0] > c[2] + 30 && c[0] > 80; /* warm-coloured, lit model in the centre */
                    n += (size_t)snprintf(report + n, sizeof g_report - n, "lit_suzanne pixels: background %d,%d,%d %s; centre %d,%d,%d %s\n",
                                          bg[0], bg[1], bg[2], bg_ok ? "ok" : "WRONG", c[0], c[1], c[2], lit_ok ? "ok" : "WRONG");
                    if (!bg_ok || !lit_ok) {
                        ok = false;
                        err = "wrong pixels";
                    }
                }
                dg_image_free(&img);
            }
        }
        n += (size_t)snprintf(report + n, sizeof g_report - n, "%s %s%s%s\n", ok ? "PASS" : "FAIL", s->name, ok ? "" : ": ", err);
        if (ok) passed++;
        else failures++;
        dgw_stop_scene();
    }
    passed += check_antialias(report, sizeof g_report, &n, &failures);
    passed += check_settings(report, sizeof g_report, &n, &failures);
    passed += check_bench(report, sizeof g_report, &n, &failures);
    /* touch input: a one-finger drag orbits (yaw grows by 60 px * 0.01),
     * a two-finger spread zooms in (zoom factor = old / new distance) */
    dgw.controls.yaw = 0;
    dgw.controls.zoom = 0;
    dgw_synthesize_touches();
    bool orbit_ok = fabsf(dgw.controls.yaw - 0.6f) < 0.05f;
    bool pinch_ok = dgw.controls.zoom > 0.0f && fabsf(dgw.controls.zoom - 40.0f / 120.0f) < 0.05f;
    n += (size_t)snprintf(report + n, sizeof g_report - n, "%s touch orbit (yaw %.3f, expected 0.600)\n%s touch pinch (zoom %.3f, expected 0.333)\n",
                          orbit_ok ? "PASS" : "FAIL", dgw.controls.yaw, pinch_ok ? "PASS" : "FAIL", dgw.controls.zoom);
    passed += orbit_ok + pinch_ok;
    failures += !orbit_ok + !pinch_ok;
    g_n = n;
    g_passed = passed;
    g_failures = failures;
    start_loss_test(); /* finishes the report once the context is back */
}

