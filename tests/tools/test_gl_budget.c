/* GL calls per frame of every effects bench scene against its budget in
 * tests/tools/gl_call_budgets.txt ("scene profile calls" lines): a scene
 * that makes more calls than its budget plus the margin fails, a scene
 * without a budget fails (add its line), and one well under its budget is
 * reported so the budget can come down with the gain. The budgets are the
 * counts of the backends today on llvmpipe; docs/guide/performance.md puts
 * them beside three.js's counts for the same scenes.
 *
 * A scene's count is the largest of three steady frames (frames 3 to 5) at
 * 320x240, including the glFinish of dg_context_finish_frame, as dmgl-bench
 * counts them. DMGL_GL_BUDGET_WRITE=FILE appends the measured lines to FILE.
 *
 * No scene's steady frame may query GL (issue #16: no glGet* on a per-frame
 * path): every glGet* and glIs* call in frames 3 to 5 fails the test, but
 * for the exceptions in query_allowed. */
#include "core/gl_count.h"
#include "dgtest.h"
#include "scene.h"

#include <stdlib.h>
#include <string.h>

/* Counts follow the code, not timing, so the margin only absorbs a driver's
 * quirk adding a call here and there: 2 %, at least 1 call. */
static int margin_of(int budget) {
    int m = (budget * 2 + 99) / 100;
    return m < 1 ? 1 : m;
}

/* The queries a steady frame may make, each with its reason. */
static bool query_allowed(const char *name) {
    /* the test's contexts check GL errors after DMGL's calls (dgtest.h), and
     * DMGL drains the error flag around calls that may fail */
    if (!strcmp(name, "glGetError")) return true;
    /* dg_clear's context-loss check, once per clear where the context has
     * GL_EXT/KHR_robustness: a loss can only be seen by asking */
    if (!strncmp(name, "glGetGraphicsResetStatus", 24)) return true;
    return false;
}

/* Fails for every query of the last counted frame that query_allowed does not
 * list. */
static void check_queries(dg_context *ctx, const char *scene, const char *profile, int frame) {
    for (int i = 0; i < dgi_glc_function_count(); ++i) {
        const char *name = dgi_glc_function_name(i);
        if (strncmp(name, "glGet", 5) && strncmp(name, "glIs", 4)) continue;
        uint32_t c = 0, r = 0;
        dgi_glc_last_frame_function(ctx, i, &c, &r, NULL);
        if (c == 0 || query_allowed(name)) continue;
        DGT_CHECK_MSG(c == 0, "%s %s frame %d: %u %s per frame (no glGet*/glIs* on a per-frame path)", scene,
                      profile, frame, c, name);
    }
}

static int find_budget(const char *path, const char *scene, const char *profile) {
    FILE *f = fopen(path, "r");
    if (!f) return -1;
    char line[256], s[128], p[16];
    int calls, found = -1;
    while (fgets(line, sizeof line, f))
        if (line[0] != '#' && sscanf(line, "%127s %15s %d", s, p, &calls) == 3 && !strcmp(s, scene) &&
            !strcmp(p, profile))
            found = calls;
    fclose(f);
    return found;
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    const char *budgets = getenv("DMGL_GL_BUDGETS");
    const char *write = getenv("DMGL_GL_BUDGET_WRITE");
    DGT_CHECK_MSG(budgets != NULL, "DMGL_GL_BUDGETS names the budget file");
    if (!budgets) return dgt_end();
    const int w = 320, h = 240;
    dg_context *ctx = dgt_context(w, h);
    if (!ctx) return dgt_end();
    dg_profile prof = dgt_profile();
    const char *pname = dg_profile_name(prof);
    DGT_CHECK(dg_gl_count_enable(false));
    dgs_register_all();
    int scenes = 0;
    for (int i = 0; i < dgs_count(); ++i) {
        const dgs_scene *s = dgs_get(i);
        /* the effects bench's scenes: group "effects" and the showcase (all six at once) */
        bool effects = s->group && (!strcmp(s->group, "effects") || !strcmp(s->name, "showcase"));
        if (!s->bench || !effects || !(s->profiles & dgs_profile_bit(prof))) continue;
        dgs_params p;
        memset(&p, 0, sizeof p);
        p.width = w;
        p.height = h;
        p.dt = 1.0f / 30.0f;
        p.frame_count = 6;
        void *state = s->state_size ? calloc(1, s->state_size) : NULL;
        dg_context_bind_default(ctx);
        dg_result r = s->init ? s->init(ctx, state, &p) : DG_OK;
        DGT_CHECK_MSG(r == DG_OK, "%s init: %s", s->name, dg_last_error());
        int most = 0;
        for (int frame = 0; r == DG_OK && frame < 6; ++frame) {
            if (frame == 2) dg_gl_count_enable(true);
            p.frame = frame;
            p.time = (float)frame * p.dt;
            dg_context_bind_default(ctx);
            dg_context_finish_frame(ctx);
            r = s->frame(ctx, state, &p);
            dg_context_finish_frame(ctx);
            dg_gl_stats st;
            if (frame >= 3 && dg_context_gl_stats(ctx, &st) == DG_OK && st.calls > most) most = st.calls;
            if (frame >= 3) check_queries(ctx, s->name, pname, frame);
        }
        dg_gl_count_enable(false);
        DGT_CHECK_MSG(r == DG_OK, "%s frame: %s", s->name, dg_last_error());
        if (s->destroy && s->init) s->destroy(ctx, state);
        free(state);
        if (r != DG_OK) continue;
        scenes++;
        int budget = find_budget(budgets, s->name, pname);
        printf("%s %s %d calls/frame (budget %d)\n", s->name, pname, most, budget);
        if (write) {
            FILE *f = fopen(write, "a");
            if (f) fprintf(f, "%s %s %d\n", s->name, pname, most), fclose(f);
        }
        DGT_CHECK_MSG(budget >= 0, "%s %s: no budget in %s (measured %d: add \"%s %s %d\")", s->name, pname, budgets,
                      most, s->name, pname, most);
        if (budget < 0) continue;
        DGT_CHECK_MSG(most <= budget + margin_of(budget), "%s %s: %d GL calls per frame, budget %d + margin %d",
                      s->name, pname, most, budget, margin_of(budget));
        if (most < budget - margin_of(budget))
            printf("  %s %s is %d calls under its budget: lower it to %d\n", s->name, pname, budget - most, most);
    }
    DGT_CHECK_MSG(scenes >= 10, "%d effects scenes counted (expected the bench's ten or more)", scenes);
    dg_context_destroy(ctx);
    return dgt_end();
}
