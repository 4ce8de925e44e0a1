/* Driver of test_glsl_validate: builds the lit shader in every variant the
 * library can build, on the profile given (--profile es2|es3), so that
 * DMGL_SHADER_DUMP collects their sources. Each feature in each of its
 * variants alone (textured and lit), and all features together with their
 * variants and the base texture / lighting flags cycled: every piece in
 * every variant is compiled, and every piece next to every other. The other
 * programs are built by the gallery scenes the test script renders. */
#include "dgtest.h"

#include "shader/shader_backend.h"

static int built;

/* flags: bit 0 base texture, bit 1 lit (key bits 8 and 9). */
static void build(dg_context *ctx, uint64_t key, int flags) {
    uint64_t k = key | ((flags & 1) ? 1ull << 8 : 0) | ((flags & 2) ? 1ull << 9 : 0);
    dgi_program p;
    dg_result r = dgi_lit_program_build(ctx, k, &p);
    DGT_CHECK_MSG(r == DG_OK, "lit program %llx builds: %s", (unsigned long long)k, dg_last_error());
    if (r == DG_OK) dgi_program_destroy(&p);
    built++;
}

static uint64_t feature_key(int i, unsigned variant) { return (1ull << i) | ((uint64_t)variant << (16 + 6 * i)); }

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    dg_context *ctx = dgt_context(16, 16);
    if (!ctx) return dgt_end();
    if (dg_context_backend(ctx) != DG_BACKEND_SHADER) {
        dg_context_destroy(ctx);
        return dgt_end(); /* ES 1.1 has no programs */
    }
    for (int flags = 0; flags < 4; ++flags) build(ctx, 0, flags);
    unsigned most = 4;
    for (int i = 0; i < dgi_shader_feature_count; ++i) {
        unsigned n = dgi_shader_features[i]->variant_count ? dgi_shader_features[i]->variant_count : 1;
        if (n > most) most = n;
        for (unsigned v = 0; v < n; ++v) build(ctx, feature_key(i, v), 3);
    }
    for (unsigned k = 0; k < most; ++k) {
        uint64_t key = 0;
        for (int i = 0; i < dgi_shader_feature_count; ++i) {
            unsigned n = dgi_shader_features[i]->variant_count ? dgi_shader_features[i]->variant_count : 1;
            key |= feature_key(i, k % n);
        }
        build(ctx, key, (int)(k % 4));
    }
    printf("built %d lit programs\n", built);
    dg_context_destroy(ctx);
    return dgt_end();
}
