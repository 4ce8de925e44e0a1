/* DMGL on the web: the gallery scenes in a WebGL canvas. WebGL 1 runs the
 * ES 2.0 path, WebGL 2 the ES 3 path; WebGL has no fixed-function pipeline,
 * so the shader backend always serves. The page adopts the WebGL context
 * that Emscripten creates (dg_context_create_from_current), as an app on
 * Android or iOS would adopt its own. ?test=1 runs every scene and reports
 * pixel checks into the page for the headless browser test (?test=layout:
 * the showcase's pixels and the page layout only, for several window sizes).
 * The page opens on a menu of the scenes, the showcase first; input comes
 * through pointer events (mouse, pen and touch alike) from shell.html. */
#include "scene.h"

#include <emscripten.h>
#include <emscripten/html5.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

EM_JS(int, dgw_query_int, (const char *key, int fallback), {
    var v = new URLSearchParams(window.location.search).get(UTF8ToString(key));
    return v === null ? fallback : parseInt(v, 10);
});
EM_JS(void, dgw_set_text, (const char *id, const char *text), {
    var e = document.getElementById(UTF8ToString(id));
    if (e) e.textContent = UTF8ToString(text);
});
EM_JS(void, dgw_set_title, (const char *text), { document.title = UTF8ToString(text); });
/* One button of the scene menu: opens the scene. */
EM_JS(void, dgw_add_scene_card, (const char *name, const char *title, const char *group), {
    var menu = document.getElementById('menu');
    if (!menu) return;
    var b = document.createElement('button');
    b.type = 'button';
    var n = UTF8ToString(name), t = UTF8ToString(title);
    var head = document.createElement('b');
    head.textContent = n;
    var sub = document.createElement('small');
    sub.textContent = UTF8ToString(group) + ': ' + t;
    b.appendChild(head);
    b.appendChild(sub);
    b.onclick = function() {
        showMenu(false);
        document.getElementById('title').textContent = t;
        Module.ccall('dgw_select_scene', null, ['string'], [n]);
    };
    menu.appendChild(b);
});
EM_JS(void, dgw_show_menu, (int on), { showMenu(on != 0); });
/* A link to the page on the other WebGL version. */
EM_JS(void, dgw_add_backend_switch, (int other), {
    var p = document.getElementById('backend');
    if (!p) return;
    var a = document.createElement('a');
    a.href = '?webgl=' + other;
    a.textContent = 'Switch to WebGL ' + other;
    p.appendChild(a);
});
EM_JS(void, dgw_canvas_size, (int *w, int *h), {
    var s = canvasSize();
    HEAP32[w >> 2] = s[0];
    HEAP32[h >> 2] = s[1];
});
/* The layout report (shell.html's layoutReport) into buf. */
EM_JS(void, dgw_layout_report, (char *buf, int size), { stringToUTF8(layoutReport(), buf, size); });

typedef struct app {
    dg_context *ctx;
    int webgl;
    int width, height;
    const dgs_scene *scene;
    void *state;
    bool scene_ok;
    dgs_params params;
    dgs_controls controls;
    bool push_mode;          /* pointer drags push smoke instead of orbiting */
    bool pointer_down;
    double px, py;           /* last pointer position in pixels */
    double last_time, frame_ms;
} app;

static app g;

static void stop_scene(void) {
    if (g.scene && g.scene_ok && g.scene->destroy) g.scene->destroy(g.ctx, g.state);
    free(g.state);
    g.state = NULL;
    g.scene_ok = false;
}

static bool start_scene(const dgs_scene *s) {
    stop_scene();
    g.scene = s;
    g.state = calloc(1, s->state_size ? s->state_size : 1);
    g.params.frame = 0;
    g.params.time = 0;
    dg_context_bind_default(g.ctx);
    g.scene_ok = s->init ? s->init(g.ctx, g.state, &g.params) == DG_OK : true;
    if (!g.scene_ok) {
        char msg[512];
        snprintf(msg, sizeof msg, "%s: %s", s->name, dg_last_error());
        dgw_set_text("status", msg);
        if (s->destroy) s->destroy(g.ctx, g.state);
    }
    return g.scene_ok;
}

EMSCRIPTEN_KEEPALIVE void dgw_select_scene(const char *name) {
    const dgs_scene *s = dgs_find(name);
    if (s) start_scene(s);
}
EMSCRIPTEN_KEEPALIVE void dgw_set_push_mode(int on) { g.push_mode = on != 0; }
EMSCRIPTEN_KEEPALIVE void dgw_set_fire(int on) { g.controls.add_fire = on != 0; }

static void pointer(double x, double y, bool down, bool moved, bool push) {
    double dx = x - g.px, dy = y - g.py;
    g.px = x;
    g.py = y;
    g.controls.pointer_x = (float)(x / g.width);
    g.controls.pointer_y = 1.0f - (float)(y / g.height);
    g.controls.pointer_down = down && push;
    if (moved && down) {
        if (push) {
            g.controls.pointer_dx += (float)(dx / g.width);
            g.controls.pointer_dy += (float)(-dy / g.height);
        } else {
            g.controls.yaw += (float)dx * 0.01f;
            g.controls.pitch += (float)dy * 0.01f;
        }
    }
    g.pointer_down = down;
}

/* From shell.html's pointer events, in drawing-buffer pixels: phase 1 down,
 * 2 move, 0 up (or a second pointer: the pinch takes over); push: the right
 * button, else the page's push mode. */
EMSCRIPTEN_KEEPALIVE void dgw_pointer(int phase, double x, double y, int push) {
    if (phase == 0) {
        g.pointer_down = false;
        g.controls.pointer_down = false;
        return;
    }
    if (phase == 1) {
        g.px = x;
        g.py = y;
    }
    pointer(x, y, true, phase == 2, push || g.push_mode);
}

/* Pinch or wheel: the orbit distance times factor (< 1 closer). */
EMSCRIPTEN_KEEPALIVE void dgw_zoom(double factor) {
    if (!(factor > 0.01 && factor < 100)) return;
    float z = g.controls.zoom > 0 ? g.controls.zoom : 1;
    z *= (float)factor;
    g.controls.zoom = z < 0.05f ? 0.05f : z > 20.0f ? 20.0f : z;
}

static void frame(void) {
    dg_context_bind_default(g.ctx);
    if (g.scene_ok) {
        if (g.scene->frame(g.ctx, g.state, &g.params) != DG_OK) {
            g.scene_ok = false;
            char msg[512];
            snprintf(msg, sizeof msg, "%s: %s", g.scene->name, dg_last_error());
            dgw_set_text("status", msg);
        }
    } else if (g.scene) {
        dg_clear(g.ctx, 0.3f, 0.05f, 0.05f, 1);
    }
    double now = emscripten_get_now();
    if (g.last_time > 0) g.frame_ms = 0.9 * g.frame_ms + 0.1 * (now - g.last_time);
    g.last_time = now;
    g.controls.pointer_dx = g.controls.pointer_dy = 0;
    g.params.frame++;
    g.params.time += g.params.dt;
    if (g.params.frame % 15 == 0 && g.scene) {
        char msg[256];
        snprintf(msg, sizeof msg, "%s on WebGL %d (%s): %.1f ms/frame", g.scene->name, g.webgl,
                 dg_profile_name(dg_context_profile(g.ctx)), g.frame_ms);
        dgw_set_text("fps", msg);
    }
}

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

/* The scene named showcase (else the first showcase*): the page's first entry. */
static const dgs_scene *showcase_scene(void) {
    const dgs_scene *exact = dgs_find("showcase");
    if (exact && (exact->profiles & dgs_profile_bit(dg_context_profile(g.ctx)))) return exact;
    for (int i = 0; i < dgs_count(); ++i)
        if (!strncmp(dgs_get(i)->name, "showcase", 8) && (dgs_get(i)->profiles & dgs_profile_bit(dg_context_profile(g.ctx))))
            return dgs_get(i);
    return NULL;
}

/* The showcase after 20 frames: not blank (under 3/4 of the frame keeps the
 * exact colour of its top-left pixel, as the clear colour would where
 * nothing is drawn, and it shows at least 32 colours of 4 bits a channel), lit (mean
 * luminance 25..230 of 255) and lit everywhere that matters (at least 7 of
 * the 3x3 regions average 15/255 or more, and the centre region shows
 * detail: its luminance varies by a standard deviation of 8/255 or more). */
static int check_showcase(char *report, size_t size, size_t *n, int *failures) {
    const dgs_scene *s = showcase_scene();
    if (!s) {
        *n += (size_t)snprintf(report + *n, size - *n, "FAIL showcase: no scene named showcase*\n");
        ++*failures;
        return 0;
    }
    bool ok = start_scene(s);
    for (int f = 0; f < 20 && ok; ++f) {
        dg_context_bind_default(g.ctx);
        ok = s->frame(g.ctx, g.state, &g.params) == DG_OK;
        g.params.frame++;
        g.params.time += 1.0f / 30.0f;
    }
    dg_image img;
    memset(&img, 0, sizeof img);
    dg_context_bind_default(g.ctx);
    if (ok) ok = dg_read_pixels(g.ctx, 0, 0, g.width, g.height, &img) == DG_OK;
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
    stop_scene();
    return not_blank + lit + regions;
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
static void run_layout_tests(void) {
    char report[4096];
    size_t n = 0;
    int failures = 0, passed = 0;
    dgw_show_menu(0);
    n += (size_t)snprintf(report + n, sizeof report - n, "WebGL %d, canvas %dx%d\n", g.webgl, g.width, g.height);
    passed += check_showcase(report, sizeof report, &n, &failures);
    passed += check_layout(report, sizeof report, &n, &failures);
    n += (size_t)snprintf(report + n, sizeof report - n, "webgl%d: %d passed, %d failed\n", g.webgl, passed, failures);
    dgw_set_text("result", report);
    dgw_set_title(failures == 0 && passed > 0 ? "DMGL TESTS PASS" : "DMGL TESTS FAIL");
}

static void run_tests(void) {
    char report[16384];
    size_t n = 0;
    int failures = 0, passed = 0;
    dgw_show_menu(0); /* the canvas on the page: the touches below land on it */
    const dg_caps *caps = dg_context_caps(g.ctx);
    n += (size_t)snprintf(report + n, sizeof report - n, "WebGL %d: %s / %s / profile %s\n", g.webgl, caps->version,
                          caps->renderer, dg_profile_name(dg_context_profile(g.ctx)));
    for (int i = 0; i < dgs_count() && n < sizeof report - 512; ++i) {
        const dgs_scene *s = dgs_get(i);
        unsigned bit = dgs_profile_bit(dg_context_profile(g.ctx));
        if (!(s->profiles & bit)) continue;
        bool ok = start_scene(s);
        for (int f = 0; f < 3 && ok; ++f) {
            dg_context_bind_default(g.ctx);
            ok = s->frame(g.ctx, g.state, &g.params) == DG_OK;
            g.params.frame++;
            g.params.time += g.params.dt;
        }
        const char *err = ok ? "" : dg_last_error();
        /* the frame must show something: not one flat colour */
        if (ok) {
            dg_context_bind_default(g.ctx);
            dg_image img;
            if (dg_read_pixels(g.ctx, 0, 0, g.width, g.height, &img) == DG_OK) {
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
                    n += (size_t)snprintf(report + n, sizeof report - n, "lit_suzanne pixels: background %d,%d,%d %s; centre %d,%d,%d %s\n",
                                          bg[0], bg[1], bg[2], bg_ok ? "ok" : "WRONG", c[0], c[1], c[2], lit_ok ? "ok" : "WRONG");
                    if (!bg_ok || !lit_ok) {
                        ok = false;
                        err = "wrong pixels";
                    }
                }
                dg_image_free(&img);
            }
        }
        n += (size_t)snprintf(report + n, sizeof report - n, "%s %s%s%s\n", ok ? "PASS" : "FAIL", s->name, ok ? "" : ": ", err);
        if (ok) passed++;
        else failures++;
        stop_scene();
    }
    /* touch input: a one-finger drag orbits (yaw grows by 60 px * 0.01),
     * a two-finger spread zooms in (zoom factor = old / new distance) */
    g.controls.yaw = 0;
    g.controls.zoom = 0;
    dgw_synthesize_touches();
    bool orbit_ok = fabsf(g.controls.yaw - 0.6f) < 0.05f;
    bool pinch_ok = g.controls.zoom > 0.0f && fabsf(g.controls.zoom - 40.0f / 120.0f) < 0.05f;
    n += (size_t)snprintf(report + n, sizeof report - n, "%s touch orbit (yaw %.3f, expected 0.600)\n%s touch pinch (zoom %.3f, expected 0.333)\n",
                          orbit_ok ? "PASS" : "FAIL", g.controls.yaw, pinch_ok ? "PASS" : "FAIL", g.controls.zoom);
    passed += orbit_ok + pinch_ok;
    failures += !orbit_ok + !pinch_ok;
    n += (size_t)snprintf(report + n, sizeof report - n, "webgl%d: %d passed, %d failed\n", g.webgl, passed, failures);
    dgw_set_text("result", report);
    dgw_set_title(failures == 0 && passed > 0 ? "DMGL TESTS PASS" : "DMGL TESTS FAIL");
}

int main(void) {
    g.webgl = dgw_query_int("webgl", 2) == 1 ? 1 : 2;
    int test = dgw_query_int("test", 0);
    dgw_canvas_size(&g.width, &g.height); /* the page's width, in device pixels */
    if (test == 1) { /* every scene: at the size the test always used (SwiftShader's time) */
        g.width = 640;
        g.height = 480;
    }
    emscripten_set_canvas_element_size("#canvas", g.width, g.height);
    EmscriptenWebGLContextAttributes attr;
    emscripten_webgl_init_context_attributes(&attr);
    attr.majorVersion = g.webgl;
    attr.minorVersion = 0;
    attr.depth = EM_TRUE;
    attr.stencil = EM_TRUE;
    attr.antialias = EM_FALSE;
    attr.preserveDrawingBuffer = EM_TRUE;
    EMSCRIPTEN_WEBGL_CONTEXT_HANDLE gl = emscripten_webgl_create_context("#canvas", &attr);
    if (gl <= 0) {
        dgw_set_text("status", "this browser has no WebGL context of that version");
        dgw_set_title("DMGL TESTS FAIL");
        return 1;
    }
    emscripten_webgl_make_context_current(gl);
    if (dg_context_create_from_current(g.webgl == 2 ? DG_PROFILE_ES3 : DG_PROFILE_ES2, &g.ctx) != DG_OK) {
        dgw_set_text("status", dg_last_error());
        dgw_set_title("DMGL TESTS FAIL");
        return 1;
    }
    g.params.width = g.width;
    g.params.height = g.height;
    g.params.dt = 1.0f / 60.0f;
    g.params.frame_count = 1 << 30;
    g.params.controls = &g.controls;
    dgs_register_all();
    {
        char text[256];
        snprintf(text, sizeof text, "%s: DMGL's OpenGL ES %s path (shader backend; WebGL has no fixed function). ",
                 g.webgl == 2 ? "WebGL 2" : "WebGL 1", g.webgl == 2 ? "3" : "2.0");
        dgw_set_text("backend", text);
        dgw_add_backend_switch(g.webgl == 2 ? 1 : 2);
    }
    if (test == 2) {
        run_layout_tests();
        return 0;
    }
    if (test) {
        run_tests();
        return 0;
    }
    /* the menu: the showcase first, then every scene this profile runs */
    const dgs_scene *first = showcase_scene();
    if (first) dgw_add_scene_card(first->name, first->title ? first->title : first->name, first->group ? first->group : "");
    for (int i = 0; i < dgs_count(); ++i) {
        const dgs_scene *s = dgs_get(i);
        if (s != first && (s->profiles & dgs_profile_bit(dg_context_profile(g.ctx))))
            dgw_add_scene_card(s->name, s->title ? s->title : s->name, s->group ? s->group : "");
    }
    dgw_show_menu(1);
    emscripten_set_main_loop(frame, 0, 0);
    return 0;
}
