/* The web page's state and the helpers its parts share: web_main.c (the
 * page: menu, input, the frame loop, context creation), web_tests.c (the
 * ?test modes the browser test runs), web_settings.c (URL parameters and the
 * control panel), web_bench.c (?bench=SECONDS). */
#ifndef DMGL_WEB_APP_H
#define DMGL_WEB_APP_H

#include "scene.h"

#include <emscripten/html5.h>
#include <stddef.h>

typedef struct dgw_app {
    dg_context *ctx;
    EMSCRIPTEN_WEBGL_CONTEXT_HANDLE gl; /* the canvas's WebGL context DMGL adopted */
    dg_context_desc desc;    /* what the page asked for (?samples=) */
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
    bool paused;             /* the panel's pause: frames keep the last image */
    bool loop_running;       /* emscripten_set_main_loop runs frame() */
    bool lost;               /* webglcontextlost came, webglcontextrestored not yet */
    dg_result restore_result; /* of the last dg_context_restore */
    /* test hooks (web_tests.c): called after the page handled each event */
    void (*on_lost)(void);
    void (*on_restored)(dg_result result);
} dgw_app;

extern dgw_app dgw;

/* A WebGL context of the page's version on the canvas named by selector
 * (a CSS selector), made as desc says (samples 1: antialias off; 0 or more:
 * on, the browser picks the count), made current and adopted by DMGL. */
dg_result dgw_create_context(const char *selector, const dg_context_desc *desc, EMSCRIPTEN_WEBGL_CONTEXT_HANDLE *gl,
                             dg_context **out);

/* After webglcontextrestored, where dg_context_restore failed: the scene's
 * objects and the DMGL context destroyed and made again on a new context
 * of the canvas. */
dg_result dgw_recreate_context(void);

bool dgw_start_scene(const dgs_scene *s);
void dgw_stop_scene(void);
/* The scene named showcase (else the first showcase*): the menu's first entry. */
const dgs_scene *dgw_showcase_scene(void);

/* The page's DOM: an element's text, the document's title, the menu shown or not. */
void dgw_text(const char *id, const char *text);
void dgw_title(const char *text);
void dgw_menu(bool on);

/* Settings (web_settings.c): one name=value, from the URL or the panel;
 * false (and a message on the page) when refused, nothing changed. */
bool dgw_apply_setting(const char *name, const char *value);
void dgw_settings_from_url(void);
/* ?size=WxH: the drawing buffer's size; false when absent or refused. */
bool dgw_size_from_url(int *width, int *height);
bool dgw_storage_available(dg_fluid2d_storage storage);
dg_fluid2d_storage dgw_default_storage(void);

/* ?bench=SECONDS (web_bench.c): the cases, each timed for SECONDS. */
typedef struct dgw_bench_cases {
    int count;
    int grid[8], iterations[8];
    dg_fluid2d_pressure solver;
    int storage_count;
    dg_fluid2d_storage storage[3];
} dgw_bench_cases;
bool dgw_bench_from_url(double *seconds, dgw_bench_cases *cases, bool *post);
void dgw_run_bench(double seconds, const dgw_bench_cases *cases, bool post);
/* The cases timed (each kind of round at most max_rounds times), their
 * CSV (header and rows) kept for dgw_bench_csv; returns how many cases ran. */
int dgw_bench_run_cases(double seconds, int max_rounds, const dgw_bench_cases *cases);
const char *dgw_bench_csv(void);

/* ?test=1 (every scene, anti-aliasing, touch input) and ?test=2 (the
 * showcase and the layout at this window size), web_tests.c. */
void dgw_run_tests(void);
void dgw_run_layout_tests(void);

#endif
