/* DMGL on the web: the gallery scenes in a WebGL canvas. WebGL 1 runs the
 * ES 2.0 path, WebGL 2 the ES 3 path; WebGL has no fixed-function pipeline,
 * so the shader backend always serves. The page adopts the WebGL context
 * that Emscripten creates (dg_context_create_from_current), as an app on
 * Android or iOS would adopt its own. ?test=1 runs every scene and reports
 * pixel checks into the page for the headless browser test. */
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
EM_JS(void, dgw_add_scene_option, (const char *name, const char *title, int selected), {
    var sel = document.getElementById('scene');
    if (!sel) return;
    var o = document.createElement('option');
    o.value = UTF8ToString(name);
    o.textContent = UTF8ToString(title);
    o.selected = selected != 0;
    sel.appendChild(o);
});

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
    double pinch;            /* last two-finger distance */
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

static void pointer(double x, double y, bool down, bool moved) {
    double dx = x - g.px, dy = y - g.py;
    g.px = x;
    g.py = y;
    g.controls.pointer_x = (float)(x / g.width);
    g.controls.pointer_y = 1.0f - (float)(y / g.height);
    g.controls.pointer_down = down && g.push_mode;
    if (moved && down) {
        if (g.push_mode) {
            g.controls.pointer_dx += (float)(dx / g.width);
            g.controls.pointer_dy += (float)(-dy / g.height);
        } else {
            g.controls.yaw += (float)dx * 0.01f;
            g.controls.pitch += (float)dy * 0.01f;
        }
    }
    g.pointer_down = down;
}

static EM_BOOL on_mouse(int type, const EmscriptenMouseEvent *e, void *u) {
    (void)u;
    bool down = type == EMSCRIPTEN_EVENT_MOUSEDOWN ? true : type == EMSCRIPTEN_EVENT_MOUSEUP ? false : g.pointer_down;
    pointer(e->targetX, e->targetY, down, type == EMSCRIPTEN_EVENT_MOUSEMOVE);
    return EM_TRUE;
}

static EM_BOOL on_wheel(int type, const EmscriptenWheelEvent *e, void *u) {
    (void)type;
    (void)u;
    float z = g.controls.zoom > 0 ? g.controls.zoom : 1;
    g.controls.zoom = z * (float)pow(1.001, e->deltaY);
    return EM_TRUE;
}

/* Touch: one finger orbits (or pushes smoke in push mode), two fingers pinch-zoom. */
static EM_BOOL on_touch(int type, const EmscriptenTouchEvent *e, void *u) {
    (void)u;
    if (e->numTouches >= 2) {
        double dx = e->touches[0].targetX - e->touches[1].targetX, dy = e->touches[0].targetY - e->touches[1].targetY;
        double d = sqrt(dx * dx + dy * dy);
        if (type == EMSCRIPTEN_EVENT_TOUCHMOVE && g.pinch > 0 && d > 0) {
            float z = g.controls.zoom > 0 ? g.controls.zoom : 1;
            g.controls.zoom = z * (float)(g.pinch / d);
        }
        g.pinch = d;
        return EM_TRUE;
    }
    g.pinch = 0;
    if (e->numTouches < 1) return EM_TRUE;
    bool down = type != EMSCRIPTEN_EVENT_TOUCHEND && type != EMSCRIPTEN_EVENT_TOUCHCANCEL;
    if (type == EMSCRIPTEN_EVENT_TOUCHSTART) {
        g.px = e->touches[0].targetX;
        g.py = e->touches[0].targetY;
    }
    pointer(e->touches[0].targetX, e->touches[0].targetY, down, type == EMSCRIPTEN_EVENT_TOUCHMOVE);
    return EM_TRUE;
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
    } else {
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

/* Synthetic touches on the canvas, dispatched through the browser's own
 * event path: one finger drags 60 px right, then two fingers pinch apart. */
EM_JS(void, dgw_synthesize_touches, (void), {
    var c = document.getElementById('canvas');
    var r = c.getBoundingClientRect();
    function touch(id, x, y) {
        return new Touch({identifier: id, target: c, clientX: r.left + x, clientY: r.top + y, pageX: r.left + x, pageY: r.top + y});
    }
    function fire(type, list) {
        c.dispatchEvent(new TouchEvent(type, {touches: list, targetTouches: list, changedTouches: list, bubbles: true, cancelable: true}));
    }
    fire('touchstart', [touch(1, 200, 200)]);
    fire('touchmove', [touch(1, 230, 200)]);
    fire('touchmove', [touch(1, 260, 200)]);
    fire('touchend', [touch(1, 260, 200)]);
    fire('touchstart', [touch(1, 300, 240), touch(2, 340, 240)]);
    fire('touchmove', [touch(1, 280, 240), touch(2, 360, 240)]);
    fire('touchmove', [touch(1, 260, 240), touch(2, 380, 240)]);
    fire('touchend', []);
});

static void install_input(void) {
    emscripten_set_mousedown_callback("#canvas", NULL, EM_TRUE, on_mouse);
    emscripten_set_mouseup_callback(EMSCRIPTEN_EVENT_TARGET_WINDOW, NULL, EM_TRUE, on_mouse);
    emscripten_set_mousemove_callback("#canvas", NULL, EM_TRUE, on_mouse);
    emscripten_set_wheel_callback("#canvas", NULL, EM_TRUE, on_wheel);
    emscripten_set_touchstart_callback("#canvas", NULL, EM_TRUE, on_touch);
    emscripten_set_touchmove_callback("#canvas", NULL, EM_TRUE, on_touch);
    emscripten_set_touchend_callback("#canvas", NULL, EM_TRUE, on_touch);
    emscripten_set_touchcancel_callback("#canvas", NULL, EM_TRUE, on_touch);
}

/* ---- test mode: every scene renders; the lit scene's pixels are right ---- */

static void run_tests(void) {
    char report[16384];
    size_t n = 0;
    int failures = 0, passed = 0;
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
    g.width = 640;
    g.height = 480;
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
    install_input();
    if (dgw_query_int("test", 0)) {
        run_tests();
        return 0;
    }
    const char *want = "lit_suzanne";
    for (int i = 0; i < dgs_count(); ++i) {
        const dgs_scene *s = dgs_get(i);
        if (s->profiles & dgs_profile_bit(dg_context_profile(g.ctx)))
            dgw_add_scene_option(s->name, s->title ? s->title : s->name, !strcmp(s->name, want));
    }
    start_scene(dgs_find(want));
    emscripten_set_main_loop(frame, 0, 0);
    return 0;
}
