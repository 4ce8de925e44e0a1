/* GL call counting (DMGL_GL_COUNT): exact counts of known call sequences,
 * redundant state calls told from needed ones, calls through function
 * pointers counted, and bad arguments refused. The dg_draw counts are the
 * sequence each backend issues today through the state cache, listed per
 * call below; a change to the draw path changes them on purpose, and this
 * test says by how much. */
#include "core/gl_count.h"
#include "dgtest.h"

#include <stdlib.h>
#include <string.h>


/* The last frame's calls of one GL function (by name). */
static unsigned fn_calls(dg_context *ctx, const char *name, unsigned *redundant) {
    for (int i = 0; i < dgi_glc_function_count(); ++i)
        if (!strcmp(dgi_glc_function_name(i), name)) {
            uint32_t c = 0, r = 0;
            dgi_glc_last_frame_function(ctx, i, &c, &r, NULL);
            if (redundant) *redundant = r;
            return c;
        }
    if (redundant) *redundant = 0;
    return 0;
}

static dg_gl_stats frame_stats(dg_context *ctx) {
    dg_gl_stats s;
    memset(&s, 0, sizeof s);
    DGT_CHECK_OK(dg_context_gl_stats(ctx, &s));
    return s;
}

/* Print the sequence of one frame (DMGL_GL_TRACE=1): for updating the lists below. */
static void trace_on(void) {
    if (getenv("DMGL_GL_TRACE")) dgi_glc_trace(stderr);
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    dg_context *ctx = dgt_context(64, 64);
    if (!ctx) return dgt_end();
    dg_profile prof = dgt_profile();

    /* bad input */
    dg_gl_stats s;
    DGT_CHECK_ERR(dg_context_gl_stats(NULL, &s), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_context_gl_stats(ctx, NULL), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK(!strcmp(dg_gl_call_kind_name(DG_GL_CALL_UNIFORM), "uniform"));
    DGT_CHECK(!strcmp(dg_gl_call_kind_name((dg_gl_call_kind)99), "unknown"));

    /* nothing counted before counting starts */
    dg_context_finish_frame(ctx);
    s = frame_stats(ctx);
    DGT_CHECK(s.frames == 0 && s.calls == 0);
    DGT_CHECK(dg_gl_count_enable(true));
    dg_context_finish_frame(ctx); /* starts the count */
    s = frame_stats(ctx);
    DGT_CHECK_MSG(s.frames == 0 && s.calls == 0, "first frame end only starts the count: %d frames %d calls",
                  s.frames, s.calls);

    /* an empty frame is the glFinish of dg_context_finish_frame */
    dg_context_finish_frame(ctx);
    s = frame_stats(ctx);
    DGT_CHECK_MSG(s.frames == 1 && s.calls == 1 && s.by_kind[DG_GL_CALL_OTHER] == 1 && s.redundant == 0,
                  "empty frame: %d calls (expected 1: glFinish)", s.calls);

    /* dg_clear sets the clear colour, depth and stencil values and the
     * depth, colour and stencil masks, then glClear (draw), and where the
     * context has GL_EXT/KHR_robustness one glGetGraphicsResetStatus (query)
     * per clear. The state cache (core/gl_cache.h) sends only what changed:
     * after a first clear in black outside the counted frame (it also looks
     * the extension up, glGetString, once), the first counted clear sends
     * the new colour and glClear, the second, the same again, glClear only;
     * nothing reaches GL redundantly. */
    dg_clear(ctx, 0.0f, 0.0f, 0.0f, 1.0f);
    dg_context_finish_frame(ctx);
    dg_clear(ctx, 0.1f, 0.2f, 0.3f, 1.0f);
    dg_clear(ctx, 0.1f, 0.2f, 0.3f, 1.0f);
    dg_context_finish_frame(ctx);
    s = frame_stats(ctx);
    int resets = (int)(fn_calls(ctx, "glGetGraphicsResetStatusEXT", NULL) + fn_calls(ctx, "glGetGraphicsResetStatusKHR", NULL));
    printf("robustness reset checks per dg_clear: %d\n", resets / 2);
    DGT_CHECK_MSG(resets == 0 || resets == 2, "%d reset-status queries for two clears (0 or 2)", resets);
    DGT_CHECK_MSG(s.calls == 4 + resets, "two dg_clear + glFinish: %d calls (expected 4 + %d)", s.calls, resets);
    DGT_CHECK_MSG(s.by_kind[DG_GL_CALL_STATE] == 1 && s.by_kind[DG_GL_CALL_DRAW] == 2 &&
                      s.by_kind[DG_GL_CALL_QUERY] == resets,
                  "state %d draw %d query %d (1, 2, %d)", s.by_kind[DG_GL_CALL_STATE], s.by_kind[DG_GL_CALL_DRAW],
                  s.by_kind[DG_GL_CALL_QUERY], resets);
    unsigned red = 0;
    DGT_CHECK(fn_calls(ctx, "glClearColor", &red) == 1);
    DGT_CHECK_MSG(s.redundant == 0 && red == 0, "redundant %d (expected 0)", s.redundant);
    /* the same colour sends nothing, a different one its glClearColor */
    dg_clear(ctx, 0.1f, 0.2f, 0.3f, 1.0f);
    dg_clear(ctx, 0.9f, 0.2f, 0.3f, 1.0f);
    dg_context_finish_frame(ctx);
    s = frame_stats(ctx);
    fn_calls(ctx, "glClearColor", &red);
    DGT_CHECK_MSG(s.calls == 4 + resets && s.redundant == 0 && fn_calls(ctx, "glClearColor", NULL) == 1,
                  "clear, new colour: %d calls %d redundant (4 + %d, 0: only the colour changed once)", s.calls,
                  s.redundant, resets);

    /* one dg_draw of a quad (default material, no light, no effects) */
    dg_mesh_data quad;
    DGT_CHECK_OK(dg_mesh_data_plane(1.0f, 1, 1.0f, &quad));
    dg_mesh *mesh = NULL;
    DGT_CHECK_OK(dg_mesh_create(ctx, &quad, &mesh));
    dg_mesh_data_free(&quad);
    dg_set_camera_look_at(ctx, dg_v3(0, 3, 0.01f), dg_v3(0, 0, 0), dg_v3(0, 1, 0), 45, 1, 0.1f, 10);
    dg_draw_desc dd;
    memset(&dd, 0, sizeof dd);
    dd.mesh = mesh;
    DGT_CHECK_OK(dg_draw(ctx, &dd)); /* warm: programs built, first-use state set */
    dg_context_finish_frame(ctx);
    trace_on();
    DGT_CHECK_OK(dg_draw(ctx, &dd));
    dg_context_finish_frame(ctx);
    dgi_glc_trace(NULL);
    s = frame_stats(ctx);
    /* Expected per profile: the second draw's calls plus glFinish (r:
     * redundant, v: reverted, set back). The state cache sends nothing the
     * first draw set already, and the deferred state (program, enables,
     * attribute arrays, array and element buffers, depth mask, blend
     * function, client arrays) goes out only at a draw, so the restore
     * after the draw and the set before the next one cancel out. Before the
     * cache: 35 calls on ES 2/3 (18
     * redundant, 14 reverted), 49 on ES 1.1 (32, 12).
     * ES 2 / ES 3 (3 = 1 draw, 1 query, 1 other):
     *   glDrawElements, glGetError (the context's GL checks), glFinish.
     * ES 1.1 (14 = 8 state, 3 vertex, 1 draw, 1 query, 1 other):
     *   glEnableClientState (v, the texture-coordinate array, per client unit),
     *   glMatrixMode, glLoadMatrixf (r), glColor4f (r), glMatrixMode (v),
     *   glLoadMatrixf (r), glDisableClientState, glDrawElements,
     *   glDisableClientState (v), glMatrixMode, glLoadIdentity (r), glMatrixMode (v),
     *   glGetError, glFinish: 4 redundant (matrix loads, which the cache does
     *   not keep, and the colour, which it forgets at a draw with the colour
     *   array's state unknown), 4 reverted. */
    static const struct {
        int calls, state, vertex, uniform, draw, query, redundant, reverted;
    } k_draw[3] = {
        /* es1 */ {14, 8, 3, 0, 1, 1, 4, 4},
        /* es2 */ {3, 0, 0, 0, 1, 1, 0, 0},
        /* es3 */ {3, 0, 0, 0, 1, 1, 0, 0},
    };
    int pi = prof == DG_PROFILE_ES1 ? 0 : prof == DG_PROFILE_ES2 ? 1 : 2;
    printf("dg_draw frame on %s: %d calls: state %d vertex %d uniform %d draw %d query %d upload %d other %d; "
           "redundant %d, reverted %d\n",
           dgt_profile_name(), s.calls, s.by_kind[0], s.by_kind[1], s.by_kind[2], s.by_kind[3], s.by_kind[4],
           s.by_kind[5], s.by_kind[6], s.redundant, s.reverted);
    DGT_CHECK_MSG(s.calls == k_draw[pi].calls && s.by_kind[DG_GL_CALL_STATE] == k_draw[pi].state &&
                      s.by_kind[DG_GL_CALL_VERTEX] == k_draw[pi].vertex &&
                      s.by_kind[DG_GL_CALL_UNIFORM] == k_draw[pi].uniform &&
                      s.by_kind[DG_GL_CALL_DRAW] == k_draw[pi].draw && s.by_kind[DG_GL_CALL_QUERY] == k_draw[pi].query,
                  "dg_draw frame: %d calls, expected %d", s.calls, k_draw[pi].calls);
    DGT_CHECK_MSG(s.redundant == k_draw[pi].redundant && s.reverted == k_draw[pi].reverted,
                  "dg_draw frame: %d redundant, %d reverted, expected %d, %d", s.redundant, s.reverted,
                  k_draw[pi].redundant, k_draw[pi].reverted);
    DGT_CHECK(fn_calls(ctx, "glDrawElements", NULL) == 1);

    /* calls made through the framebuffer function pointers are counted:
     * binding a render target goes through ctx->fbo.bind_framebuffer */
    dg_render_target *rt = NULL;
    dg_render_target_desc rd;
    memset(&rd, 0, sizeof rd);
    rd.width = rd.height = 16;
    DGT_CHECK_OK(dg_render_target_create(ctx, &rd, &rt));
    dg_context_finish_frame(ctx);
    DGT_CHECK_OK(dg_render_target_bind(rt));
    DGT_CHECK_OK(dg_context_bind_default(ctx));
    dg_context_finish_frame(ctx);
    const char *bind_name = prof == DG_PROFILE_ES1 ? "glBindFramebufferOES" : "glBindFramebuffer";
    unsigned binds = fn_calls(ctx, bind_name, NULL);
    DGT_CHECK_MSG(binds >= 2, "%s counted %u times (>= 2: the target, then the default)", bind_name, binds);

    /* counting off: frames end without changing the figures */
    dg_gl_stats before = frame_stats(ctx);
    dg_gl_count_enable(false);
    dg_clear(ctx, 0, 0, 0, 1);
    dg_context_finish_frame(ctx);
    s = frame_stats(ctx);
    DGT_CHECK(s.calls == before.calls && s.frames == before.frames);

    dg_render_target_destroy(rt);
    dg_mesh_destroy(mesh);
    dg_context_destroy(ctx);
    return dgt_end();
}
