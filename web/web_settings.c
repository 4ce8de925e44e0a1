/* The page's settings: URL parameters and the on-page panel (shell.html's
 * #panel) set the same things through one function, dgw_apply_setting, so
 * a URL reproduces what the panel shows (the panel writes its changes back
 * into the URL). Names and values:
 *   scene=NAME             the scene to open (else the menu)
 *   grid=N                 fluid cells along a side, 16..1024 (scene default: empty)
 *   iters=N                pressure iterations (Jacobi sweeps or V-cycles), 1..1000
 *   solver=jacobi|multigrid
 *   vorticity=X            confinement strength in cells, 0 (off)..100 (scene default: empty)
 *   storage=auto|rgba32f|rgba16f|fixed8   the 2D GPU engine's fields
 *   effects=1|0            0: the scene without its effect (the bench's baseline)
 *   pause=1|0
 *   size=WxH               the drawing buffer (the page reloads; default: the page's width)
 *   webgl=1|2, samples=N   read at start only (a new context)
 * There is no separate dye resolution: the engine keeps dye on the
 * simulation grid, so grid sets both. */
#include "web_app.h"

#include <emscripten.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The panel's field for name shows value (shell.html's panelSet). */
EM_JS(void, dgw_panel_set, (const char *name, const char *value), { panelSet(UTF8ToString(name), UTF8ToString(value)); });
/* The URL's parameter, into buf; false when absent. */
EM_JS(int, dgw_query_string, (const char *key, char *buf, int size), {
    var v = new URLSearchParams(window.location.search).get(UTF8ToString(key));
    if (v === null) return 0;
    stringToUTF8(v, buf, size);
    return 1;
});

static const char *const k_storage_names[] = {"auto", "rgba32f", "rgba16f", "fixed8"};

bool dgw_storage_available(dg_fluid2d_storage s) {
    const dg_caps *c = dg_context_caps(dgw.ctx);
    switch (s) {
    case DG_FLUID2D_STORAGE_AUTO: return true;
    case DG_FLUID2D_STORAGE_FLOAT32: return c->float_render && c->float_texture;
    case DG_FLUID2D_STORAGE_HALF: return c->half_float_render && c->half_float_texture;
    case DG_FLUID2D_STORAGE_FIXED8: return c->highp_fragment;
    }
    return false;
}

/* The cheapest fields that pass the engine's accuracy tests: RGBA16F where
 * half floats render and filter (test_fluid2d_gpu and test_fluid2d_oracle
 * hold half storage to its bounds on es2 and es3), else the engine's own
 * choice. Half the memory traffic of RGBA32F per pass. */
dg_fluid2d_storage dgw_default_storage(void) {
    const dg_caps *c = dg_context_caps(dgw.ctx);
    return c->half_float_render && c->half_float_texture && c->half_float_linear ? DG_FLUID2D_STORAGE_HALF
                                                                                : DG_FLUID2D_STORAGE_AUTO;
}

static bool parse_int(const char *v, int lo, int hi, int *out) {
    char *end;
    long x = strtol(v, &end, 10);
    if (end == v || *end || x < lo || x > hi) return false;
    *out = (int)x;
    return true;
}

static void refused(const char *name, const char *value, const char *why) {
    char msg[256];
    snprintf(msg, sizeof msg, "setting %s=%s refused: %s", name, value, why);
    dgw_text("status", msg);
}

/* Restarts the scene when a setting needs a new one (effects, scene). */
static void restart_scene(void) {
    if (dgw.scene) dgw_start_scene(dgw.scene);
}

bool dgw_apply_setting(const char *name, const char *value) {
    dgs_controls *c = &dgw.controls;
    char shown[32] = "";
    if (!strcmp(name, "grid")) {
        int n = 0;
        if (*value && !parse_int(value, 16, 1024, &n)) return refused(name, value, "cells along a side, 16 to 1024"), false;
        c->grid_size = n;
        if (n) snprintf(shown, sizeof shown, "%d", n);
    } else if (!strcmp(name, "iters")) {
        int n = 0;
        if (*value && !parse_int(value, 1, 1000, &n)) return refused(name, value, "iterations, 1 to 1000"), false;
        c->pressure_iterations = n;
        if (n) snprintf(shown, sizeof shown, "%d", n);
    } else if (!strcmp(name, "solver")) {
        if (strcmp(value, "jacobi") && strcmp(value, "multigrid")) return refused(name, value, "jacobi or multigrid"), false;
        c->solver = !strcmp(value, "multigrid");
        snprintf(shown, sizeof shown, "%s", value);
    } else if (!strcmp(name, "vorticity")) {
        char *end;
        double v = strtod(value, &end);
        if (*value && (end == value || *end || !(v >= 0 && v <= 100)))
            return refused(name, value, "confinement strength in cells, 0 (off) to 100"), false;
        c->vorticity = !*value ? 0.0f : v > 0 ? (float)v : -1.0f; /* controls: 0 the scene's, < 0 off */
        if (*value) snprintf(shown, sizeof shown, "%g", v);
    } else if (!strcmp(name, "storage")) {
        int s = -1;
        for (int k = 0; k < 4; ++k)
            if (!strcmp(value, k_storage_names[k])) s = k;
        if (s < 0) return refused(name, value, "auto, rgba32f, rgba16f or fixed8"), false;
        if (!dgw_storage_available((dg_fluid2d_storage)s))
            return refused(name, value, "this WebGL context cannot render to that format"), false;
        c->storage = s;
        snprintf(shown, sizeof shown, "%s", value);
    } else if (!strcmp(name, "effects")) {
        if (strcmp(value, "0") && strcmp(value, "1")) return refused(name, value, "1 (on) or 0 (off)"), false;
        dgw.params.arg = !strcmp(value, "0") ? DGS_ARG_BASELINE : NULL;
        snprintf(shown, sizeof shown, "%s", value);
        restart_scene();
    } else if (!strcmp(name, "pause")) {
        if (strcmp(value, "0") && strcmp(value, "1")) return refused(name, value, "1 or 0"), false;
        dgw.paused = !strcmp(value, "1");
        snprintf(shown, sizeof shown, "%s", value);
    } else if (!strcmp(name, "scene")) {
        const dgs_scene *s = dgs_find(value);
        if (!s || !(s->profiles & dgs_profile_bit(dg_context_profile(dgw.ctx))))
            return refused(name, value, "no such scene on this WebGL version"), false;
        snprintf(shown, sizeof shown, "%.31s", value);
        dgw_menu(false);
        dgw_start_scene(s);
    } else {
        return refused(name, value, "unknown setting"), false;
    }
    c->generation++; /* fluid scenes make their simulation again */
    dgw_panel_set(name, shown);
    return true;
}

EMSCRIPTEN_KEEPALIVE int dgw_setting(const char *name, const char *value) { return dgw_apply_setting(name, value); }

void dgw_settings_from_url(void) {
    /* what the panel shows before any parameter */
    dgw.controls.storage = (int)dgw_default_storage();
    dgw_panel_set("storage", k_storage_names[dgw.controls.storage]);
    dgw_panel_set("solver", "jacobi");
    dgw_panel_set("effects", "1");
    dgw_panel_set("pause", "0");
    for (int k = 1; k < 4; ++k)
        if (!dgw_storage_available((dg_fluid2d_storage)k)) dgw_panel_set("storage-disable", k_storage_names[k]);
    static const char *const names[] = {"grid", "iters", "solver", "vorticity", "storage", "effects", "pause", "scene"};
    char v[128];
    for (size_t k = 0; k < sizeof names / sizeof names[0]; ++k)
        if (dgw_query_string(names[k], v, sizeof v) && !(k == 4 && !strcmp(v, "all"))) /* storage=all: ?bench's */
            dgw_apply_setting(names[k], v);
}

bool dgw_size_from_url(int *w, int *h) {
    char v[32];
    if (!dgw_query_string("size", v, sizeof v)) return false;
    int x, y;
    char tail;
    if (sscanf(v, "%dx%d%c", &x, &y, &tail) != 2 || x < 16 || y < 16 || x > 4096 || y > 4096) {
        refused("size", v, "WxH, each 16 to 4096; using the page's width");
        return false;
    }
    *w = x;
    *h = y;
    return true;
}

bool dgw_bench_from_url(double *seconds, dgw_bench_cases *cases, bool *post) {
    char v[64];
    if (!dgw_query_string("bench", v, sizeof v)) return false;
    char *end;
    *seconds = strtod(v, &end);
    if (end == v || *end || !(*seconds >= 0.2 && *seconds <= 600)) {
        refused("bench", v, "seconds per case, 0.2 to 600; using 4");
        *seconds = 4;
    }
    memset(cases, 0, sizeof *cases);
    cases->solver = dgw.controls.solver ? DG_FLUID2D_PRESSURE_MULTIGRID : DG_FLUID2D_PRESSURE_JACOBI;
    if (dgw.controls.grid_size || dgw.controls.pressure_iterations) { /* one case */
        cases->grid[0] = dgw.controls.grid_size ? dgw.controls.grid_size : 64;
        cases->iterations[0] = dgw.controls.pressure_iterations ? dgw.controls.pressure_iterations : 20;
        cases->count = 1;
    } else { /* dmgl-bench's classic table */
        static const int classic[5][2] = {{64, 20}, {64, 40}, {64, 60}, {64, 80}, {32, 20}};
        for (int k = 0; k < 5; ++k) {
            cases->grid[k] = classic[k][0];
            cases->iterations[k] = classic[k][1];
        }
        cases->count = 5;
    }
    /* storage=all: every float format this context renders, else the one set */
    if (dgw_query_string("storage", v, sizeof v) && !strcmp(v, "all")) {
        if (dgw_storage_available(DG_FLUID2D_STORAGE_FLOAT32)) cases->storage[cases->storage_count++] = DG_FLUID2D_STORAGE_FLOAT32;
        if (dgw_storage_available(DG_FLUID2D_STORAGE_HALF)) cases->storage[cases->storage_count++] = DG_FLUID2D_STORAGE_HALF;
    } else {
        dg_fluid2d_storage s = (dg_fluid2d_storage)dgw.controls.storage;
        if (s == DG_FLUID2D_STORAGE_AUTO) /* the engine's pick, named in the rows */
            s = dgw_storage_available(DG_FLUID2D_STORAGE_FLOAT32) ? DG_FLUID2D_STORAGE_FLOAT32
                : dgw_storage_available(DG_FLUID2D_STORAGE_HALF) ? DG_FLUID2D_STORAGE_HALF
                                                                 : DG_FLUID2D_STORAGE_FIXED8;
        cases->storage[cases->storage_count++] = s;
    }
    char p[8];
    *post = dgw_query_string("post", p, sizeof p) && !strcmp(p, "1");
    return true;
}
