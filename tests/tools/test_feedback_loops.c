/* No draw samples the texture it renders into: with DMGL_CHECK_FEEDBACK=1
 * (core/gl_feedback.h) every draw compares the draw framebuffer's attached
 * textures with the textures on the units of the program's active samplers,
 * which is what WebGL checks before it refuses a draw ("Feedback loop formed
 * between Framebuffer and active Texture"). Scenes: the web page's settings
 * check (fluid2d fire, multigrid, rgba16f, 32x32) and its default settings,
 * the showcase, the 3D fluids and volumes, and the effects that render into
 * targets (shadow map, dynamic cube map, projector, bump, billboards, fog).
 * Any loop found fails the test. */
#include "dgtest.h"
#include "scene.h"
#include "core/gl_feedback.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define W 96
#define H 64
#define FRAMES 4

static int g_logged;

static void on_log(dg_log_level level, const char *msg, void *user) {
    (void)user;
    if (level >= DG_LOG_WARN && strstr(msg, "feedback loop")) {
        ++g_logged;
        printf("  %s\n", msg);
    }
}

static void run(dg_context *ctx, const char *name, const dgs_controls *controls) {
    const dgs_scene *sc = dgs_find(name);
    DGT_CHECK_MSG(sc != NULL, "scene %s is registered", name);
    if (!sc || !(sc->profiles & dgs_profile_bit(dg_context_profile(ctx)))) return;
    unsigned long before = dgi_gl_feedback_reports();
    void *state = calloc(1, sc->state_size ? sc->state_size : 1);
    dgs_params p;
    memset(&p, 0, sizeof p);
    p.width = W;
    p.height = H;
    p.frame_count = FRAMES;
    p.dt = 1.0f / 15.0f;
    p.controls = controls;
    dg_result r = sc->init ? sc->init(ctx, state, &p) : DG_OK;
    DGT_CHECK_MSG(r == DG_OK, "%s init: %s", name, dg_last_error());
    for (int f = 0; f < FRAMES && r == DG_OK; ++f) {
        p.frame = f;
        p.time = (float)f * p.dt;
        dg_context_bind_default(ctx);
        r = sc->frame(ctx, state, &p);
        DGT_CHECK_MSG(r == DG_OK, "%s frame %d: %s", name, f, dg_last_error());
    }
    if (sc->destroy) sc->destroy(ctx, state);
    free(state);
    unsigned long loops = dgi_gl_feedback_reports() - before;
    char how[64] = "";
    if (controls)
        snprintf(how, sizeof how, "(%d, %s, %s)", controls->grid_size, controls->solver ? "multigrid" : "jacobi",
                 dg_fluid2d_storage_name((dg_fluid2d_storage)controls->storage));
    printf("%-24s %-28s: %lu draws with a feedback loop\n", name, how, loops);
    DGT_CHECK_MSG(loops == 0, "%s: %lu draws sample a texture of their own framebuffer", name, loops);
}

int main(int argc, char **argv) {
    setenv("DMGL_CHECK_FEEDBACK", "1", 1); /* before the context: it is read at creation */
    dgt_begin(argc, argv);
    dg_set_log_callback(on_log, NULL, DG_LOG_WARN);
    dgs_register_all();
    dg_context *ctx = dgt_context(W, H);
    if (!ctx) return dgt_end();
    /* the web page's settings check, then the other storages and solvers */
    static const dgs_controls fire[] = {
        {.grid_size = 32, .solver = 1, .storage = DG_FLUID2D_STORAGE_HALF, .generation = 1},
        {.grid_size = 32, .solver = 1, .storage = DG_FLUID2D_STORAGE_FLOAT32, .generation = 1},
        {.grid_size = 32, .solver = 0, .storage = DG_FLUID2D_STORAGE_HALF, .generation = 1},
        {.grid_size = 32, .solver = 0, .storage = DG_FLUID2D_STORAGE_FIXED8, .generation = 1}};
    for (size_t i = 0; i < sizeof fire / sizeof fire[0]; ++i) run(ctx, "fluid2d_fire", &fire[i]);
    static const char *const scenes[] = {
        "fluid2d_fire", "fluid2d_suzanne", "showcase", "fluid3d_smoke_gpu", "fluid3d_fire_obstacle",
        "volume_smoke3d_solver", "volume_fire_procedural", "shadow_map", "envmap_dynamic_cube",
        "projector_suzanne", "bump_wall", "billboards", "lit_suzanne"};
    for (size_t i = 0; i < sizeof scenes / sizeof scenes[0]; ++i) run(ctx, scenes[i], NULL);
    DGT_CHECK_MSG(g_logged == 0, "%d feedback loops logged", g_logged);
    dg_set_log_callback(NULL, NULL, DG_LOG_WARN);
    dg_context_destroy(ctx);
    return dgt_end();
}
