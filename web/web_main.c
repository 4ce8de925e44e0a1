/* DMGL on the web: the gallery scenes in a WebGL canvas. WebGL 1 runs the
 * ES 2.0 path, WebGL 2 the ES 3 path; WebGL has no fixed-function pipeline,
 * so the shader backend always serves. The page adopts the WebGL context
 * that Emscripten creates (dg_context_create_from_current), as an app on
 * Android or iOS would adopt its own, with anti-aliasing unless ?samples=1
 * (dg_context_desc.samples). ?test=1 and ?test=2 are the browser test's
 * modes (web_tests.c). The page opens on a menu of the scenes, the showcase first; input comes
 * through pointer events (mouse, pen and touch alike) from shell.html. */
#include "web_app.h"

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
EM_JS(int, dgw_query_has, (const char *key), { return new URLSearchParams(window.location.search).has(UTF8ToString(key)); });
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
    b.onclick = function() { setting('scene', n); };
    menu.appendChild(b);
    var o = document.createElement('option');
    o.value = n;
    o.textContent = n;
    document.getElementById('p-scene').appendChild(o);
    sceneTitles[n] = t;
});
EM_JS(void, dgw_show_menu, (int on), { showMenu(on != 0); });
/* A link to the page on the other WebGL version. */
EM_JS(void, dgw_add_backend_switch, (int other), {
    var p = document.getElementById('backend');
    if (!p) return;
    var a = document.createElement('a');
    var q = new URLSearchParams(location.search);
    q.set('webgl', other);
    a.href = '?' + q.toString(); /* the other settings kept */
    a.textContent = 'Switch to WebGL ' + other;
    p.appendChild(a);
});
EM_JS(void, dgw_canvas_size, (int *w, int *h), {
    var s = canvasSize();
    HEAP32[w >> 2] = s[0];
    HEAP32[h >> 2] = s[1];
});

dgw_app dgw;

void dgw_text(const char *id, const char *text) { dgw_set_text(id, text); }
void dgw_title(const char *text) { dgw_set_title(text); }
void dgw_menu(bool on) { dgw_show_menu(on ? 1 : 0); }

void dgw_stop_scene(void) {
    if (dgw.scene && dgw.scene_ok && dgw.scene->destroy) dgw.scene->destroy(dgw.ctx, dgw.state);
    free(dgw.state);
    dgw.state = NULL;
    dgw.scene_ok = false;
}

bool dgw_start_scene(const dgs_scene *s) {
    dgw_stop_scene();
    dgw.scene = s;
    dgw.state = calloc(1, s->state_size ? s->state_size : 1);
    dgw.params.frame = 0;
    dgw.params.time = 0;
    dg_context_bind_default(dgw.ctx);
    dgw.scene_ok = s->init ? s->init(dgw.ctx, dgw.state, &dgw.params) == DG_OK : true;
    if (!dgw.scene_ok) {
        char msg[512];
        snprintf(msg, sizeof msg, "%s: %s", s->name, dg_last_error());
        dgw_set_text("status", msg);
        if (s->destroy) s->destroy(dgw.ctx, dgw.state);
    }
    return dgw.scene_ok;
}

EMSCRIPTEN_KEEPALIVE void dgw_select_scene(const char *name) {
    const dgs_scene *s = dgs_find(name);
    if (s) dgw_start_scene(s);
}
EMSCRIPTEN_KEEPALIVE void dgw_set_push_mode(int on) { dgw.push_mode = on != 0; }
EMSCRIPTEN_KEEPALIVE void dgw_set_fire(int on) { dgw.controls.add_fire = on != 0; }

static void pointer(double x, double y, bool down, bool moved, bool push) {
    double dx = x - dgw.px, dy = y - dgw.py;
    dgw.px = x;
    dgw.py = y;
    dgw.controls.pointer_x = (float)(x / dgw.width);
    dgw.controls.pointer_y = 1.0f - (float)(y / dgw.height);
    dgw.controls.pointer_down = down && push;
    if (moved && down) {
        if (push) {
            dgw.controls.pointer_dx += (float)(dx / dgw.width);
            dgw.controls.pointer_dy += (float)(-dy / dgw.height);
        } else {
            dgw.controls.yaw += (float)dx * 0.01f;
            dgw.controls.pitch += (float)dy * 0.01f;
        }
    }
    dgw.pointer_down = down;
}

/* From shell.html's pointer events, in drawing-buffer pixels: phase 1 down,
 * 2 move, 0 up (or a second pointer: the pinch takes over); push: the right
 * button, else the page's push mode. */
EMSCRIPTEN_KEEPALIVE void dgw_pointer(int phase, double x, double y, int push) {
    if (phase == 0) {
        dgw.pointer_down = false;
        dgw.controls.pointer_down = false;
        return;
    }
    if (phase == 1) {
        dgw.px = x;
        dgw.py = y;
    }
    pointer(x, y, true, phase == 2, push || dgw.push_mode);
}

/* Pinch or wheel: the orbit distance times factor (< 1 closer). */
EMSCRIPTEN_KEEPALIVE void dgw_zoom(double factor) {
    if (!(factor > 0.01 && factor < 100)) return;
    float z = dgw.controls.zoom > 0 ? dgw.controls.zoom : 1;
    z *= (float)factor;
    dgw.controls.zoom = z < 0.05f ? 0.05f : z > 20.0f ? 20.0f : z;
}

static void frame(void) {
    if (dgw.lost || dgw.paused) return; /* lost: until webglcontextrestored */
    dg_context_bind_default(dgw.ctx);
    if (dgw.scene_ok) {
        if (dgw.scene->frame(dgw.ctx, dgw.state, &dgw.params) != DG_OK) {
            dgw.scene_ok = false;
            char msg[512];
            snprintf(msg, sizeof msg, "%s: %s", dgw.scene->name, dg_last_error());
            dgw_set_text("status", msg);
        }
    } else if (dgw.scene) {
        dg_clear(dgw.ctx, 0.3f, 0.05f, 0.05f, 1);
    }
    double now = emscripten_get_now();
    if (dgw.last_time > 0) dgw.frame_ms = 0.9 * dgw.frame_ms + 0.1 * (now - dgw.last_time);
    dgw.last_time = now;
    dgw.controls.pointer_dx = dgw.controls.pointer_dy = 0;
    dgw.params.frame++;
    dgw.params.time += dgw.params.dt;
    if (dgw.params.frame % 15 == 0 && dgw.scene) {
        char msg[256];
        snprintf(msg, sizeof msg, "%s on WebGL %d (%s): %.1f ms/frame", dgw.scene->name, dgw.webgl,
                 dg_profile_name(dg_context_profile(dgw.ctx)), dgw.frame_ms);
        dgw_set_text("fps", msg);
    }
}

/* ---- context loss: shell.html's webglcontextlost / webglcontextrestored ---- */

/* The page's handler preventDefault()s the event (else the browser never
 * restores the context) and calls this: DMGL is told (its calls return
 * DG_ERR_CONTEXT_LOST from here on and send no GL), drawing stops, the
 * page says why. */
EMSCRIPTEN_KEEPALIVE void dgw_context_lost(void) {
    if (dgw.lost) return;
    dgw.lost = true;
    dg_context_notify_lost(dgw.ctx);
    if (dgw.loop_running) emscripten_pause_main_loop();
    dgw_set_text("status", "WebGL context lost (the browser took the GPU back): the scene is paused until the browser "
                           "restores the context.");
    if (dgw.on_lost) dgw.on_lost();
}

/* The restored context starts empty, its old extension objects dead:
 * Emscripten enables the extensions again (float render targets, and on
 * WebGL 1 instancing and vertex arrays, which its GL layer calls through). */
EM_JS(void, dgw_enable_extensions_again, (void), {
    var c = GL.currentContext;
    if (!c) return;
    c.initExtensionsDone = false;
    GL.initExtensions(c);
});

/* When dg_context_restore cannot bring the context back: the scene's
 * objects and the DMGL context are destroyed (they send no GL once lost)
 * and made again on a fresh Emscripten context of the same canvas. */
dg_result dgw_recreate_context(void) {
    const dgs_scene *scene = dgw.scene;
    dgw_stop_scene();
    dgw.scene = NULL;
    dg_context_destroy(dgw.ctx);
    dgw.ctx = NULL;
    emscripten_webgl_destroy_context(dgw.gl);
    dgw.gl = 0;
    dg_result r = dgw_create_context("#canvas", &dgw.desc, &dgw.gl, &dgw.ctx);
    if (r != DG_OK) return r;
    if (scene) dgw_start_scene(scene); /* the scene it showed, from its start */
    return DG_OK;
}

/* dg_context_restore remakes every DMGL object in place on the restored
 * context, so the scene goes on with its own pointers (its simulation's
 * fields from their last snapshot, here zero). DG_ERR_STATE means restored
 * with some object's contents lost: the scene goes on. */
EMSCRIPTEN_KEEPALIVE void dgw_context_restored(void) {
    emscripten_webgl_make_context_current(dgw.gl);
    dgw_enable_extensions_again();
    dg_result r = dg_context_restore(dgw.ctx);
    dgw.restore_result = r;
    char msg[320] = "";
    if (r != DG_OK && r != DG_ERR_STATE) {
        snprintf(msg, sizeof msg, "the WebGL context came back but dg_context_restore failed (%s); the scene starts again",
                 dg_last_error());
        r = dgw_recreate_context();
        if (r != DG_OK) snprintf(msg, sizeof msg, "the WebGL context came back but DMGL could not start on it: %s", dg_last_error());
    }
    dgw.lost = r != DG_OK && r != DG_ERR_STATE;
    dgw_set_text("status", msg);
    if (!dgw.lost && dgw.loop_running) emscripten_resume_main_loop();
    if (dgw.on_restored) dgw.on_restored(r);
}

/* The scene named showcase (else the first showcase*): the page's first entry. */
const dgs_scene *dgw_showcase_scene(void) {
    unsigned bit = dgs_profile_bit(dg_context_profile(dgw.ctx));
    const dgs_scene *exact = dgs_find("showcase");
    if (exact && (exact->profiles & bit)) return exact;
    for (int i = 0; i < dgs_count(); ++i)
        if (!strncmp(dgs_get(i)->name, "showcase", 8) && (dgs_get(i)->profiles & bit)) return dgs_get(i);
    return NULL;
}

dg_result dgw_create_context(const char *selector, const dg_context_desc *desc, EMSCRIPTEN_WEBGL_CONTEXT_HANDLE *gl,
                             dg_context **out) {
    *out = NULL;
    *gl = 0;
    if (desc->samples < 0 || desc->samples > 16) return DG_ERR_INVALID_ARGUMENT; /* main() says why */
    EmscriptenWebGLContextAttributes attr;
    emscripten_webgl_init_context_attributes(&attr);
    attr.majorVersion = dgw.webgl;
    attr.minorVersion = 0;
    attr.depth = EM_TRUE;
    attr.stencil = EM_TRUE;
    /* WebGL has one switch: the browser picks the sample count (4 in
     * Chromium); samples 1 turns it off, as dg_context_desc.samples does */
    attr.antialias = desc->samples == 1 ? EM_FALSE : EM_TRUE;
    attr.preserveDrawingBuffer = EM_TRUE;
    EMSCRIPTEN_WEBGL_CONTEXT_HANDLE h = emscripten_webgl_create_context(selector, &attr);
    if (h <= 0) return DG_ERR_UNSUPPORTED;
    emscripten_webgl_make_context_current(h);
    dg_result r = dg_context_create_from_current(dgw.webgl == 2 ? DG_PROFILE_ES3 : DG_PROFILE_ES2, out);
    if (r != DG_OK) {
        emscripten_webgl_destroy_context(h);
        return r;
    }
    *gl = h;
    return DG_OK;
}

int main(void) {
    dgw.webgl = dgw_query_int("webgl", 2) == 1 ? 1 : 2;
    int test = dgw_query_int("test", 0);
    dgw_canvas_size(&dgw.width, &dgw.height); /* the page's width, in device pixels */
    double bench_seconds = 0;
    bool bench = dgw_query_has("bench");
    if (bench) dgw.width = dgw.height = 256; /* the bench renders at 256x256, as dmgl-bench */
    else if (!test) dgw_size_from_url(&dgw.width, &dgw.height);
    if (test == 1) { /* every scene: at the size the test always used (SwiftShader's time) */
        dgw.width = 640;
        dgw.height = 480;
    }
    emscripten_set_canvas_element_size("#canvas", dgw.width, dgw.height);
    memset(&dgw.desc, 0, sizeof dgw.desc);
    dgw.desc.samples = dgw_query_int("samples", 0); /* 0: anti-aliasing on, the library's default */
    if (dgw.desc.samples < 0 || dgw.desc.samples > 16) {
        char msg[160];
        snprintf(msg, sizeof msg, "?samples=%d: anti-aliasing samples are 0 (default) or 1 (off) to 16; using the default",
                 dgw.desc.samples);
        dgw_set_text("status", msg);
        dgw.desc.samples = 0;
    }
    dg_result r = dgw_create_context("#canvas", &dgw.desc, &dgw.gl, &dgw.ctx);
    if (r != DG_OK) {
        dgw_set_text("status", r == DG_ERR_UNSUPPORTED ? "this browser has no WebGL context of that version" : dg_last_error());
        dgw_set_title("DMGL TESTS FAIL");
        return 1;
    }
    dgw.params.width = dgw.width;
    dgw.params.height = dgw.height;
    dgw.params.dt = 1.0f / 60.0f;
    dgw.params.frame_count = 1 << 30;
    dgw.params.controls = &dgw.controls;
    dgs_register_all();
    {
        char text[256];
        int samples = dg_context_caps(dgw.ctx)->samples;
        char aa[48];
        if (samples > 1) snprintf(aa, sizeof aa, "%d-sample anti-aliasing", samples);
        else snprintf(aa, sizeof aa, "no anti-aliasing");
        snprintf(text, sizeof text, "%s: DMGL's OpenGL ES %s path (shader backend; WebGL has no fixed function), %s. ",
                 dgw.webgl == 2 ? "WebGL 2" : "WebGL 1", dgw.webgl == 2 ? "3" : "2.0", aa);
        dgw_set_text("backend", text);
        dgw_add_backend_switch(dgw.webgl == 2 ? 1 : 2);
    }
    dgw_settings_from_url();
    dgw_bench_cases cases;
    bool post = false;
    if (bench && dgw_bench_from_url(&bench_seconds, &cases, &post)) {
        dgw_show_menu(0);
        dgw_run_bench(bench_seconds, &cases, post);
        return 0;
    }
    if (test == 2) {
        dgw_run_layout_tests();
        return 0;
    }
    if (test) {
        dgw_run_tests();
        return 0;
    }
    /* the menu: the showcase first, then every scene this profile runs */
    const dgs_scene *first = dgw_showcase_scene();
    if (first) dgw_add_scene_card(first->name, first->title ? first->title : first->name, first->group ? first->group : "");
    for (int i = 0; i < dgs_count(); ++i) {
        const dgs_scene *s = dgs_get(i);
        if (s != first && (s->profiles & dgs_profile_bit(dg_context_profile(dgw.ctx))))
            dgw_add_scene_card(s->name, s->title ? s->title : s->name, s->group ? s->group : "");
    }
    dgw_show_menu(dgw.scene == NULL); /* ?scene= opened one already */
    dgw.loop_running = true;
    emscripten_set_main_loop(frame, 0, 0);
    return 0;
}

