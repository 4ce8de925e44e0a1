/* Reviewed reference images of gallery scenes, per profile. Regenerate with
 *   DMGL_UPDATE_REFERENCES=1 ctest --test-dir build -R test_reference
 * and review the PNGs in tests/reference/ before committing them.
 * Tolerance: at most 0.5% of pixels off by more than 8/255 (rasteriser and
 * driver differences at edges), so any change of shading shows. */
#include "dgtest.h"
#include "scene.h"

#include <stdlib.h>
#include <string.h>

static const char *const k_scenes[] = {"lit_suzanne", "fog_linear_scene", "fog_exp_scene", "fog_exp2_scene"};

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    dg_context *ctx = dgt_context(160, 120);
    if (!ctx) return dgt_end();
    dgs_register_all();
    for (size_t i = 0; i < sizeof k_scenes / sizeof k_scenes[0]; ++i) {
        const dgs_scene *s = dgs_find(k_scenes[i]);
        DGT_CHECK_MSG(s != NULL, "scene %s not registered", k_scenes[i]);
        if (!s) continue;
        dgs_params p;
        memset(&p, 0, sizeof p);
        p.width = 160;
        p.height = 120;
        p.frame_count = 1;
        p.dt = 1.0f / 30;
        void *state = calloc(1, s->state_size ? s->state_size : 1);
        dg_context_bind_default(ctx);
        DGT_CHECK_OK(s->init(ctx, state, &p));
        dg_context_bind_default(ctx);
        DGT_CHECK_OK(s->frame(ctx, state, &p));
        dg_context_bind_default(ctx);
        dg_image img = dgt_read(ctx);
        dgt_check_reference(&img, s->name, 8, 0.005);
        dg_image_free(&img);
        if (s->destroy) s->destroy(ctx, state);
        free(state);
    }
    dg_context_destroy(ctx);
    return dgt_end();
}
