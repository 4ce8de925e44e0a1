/* Bump mapping, the API (contract in include/dmgl/effect_bump.h); the two
 * backends' halves are bump_shader.c and bump_fixed.c:
 *  - shader: the lit shader's normal is replaced per pixel by the normal
 *    map's normal taken through the interpolated TBN frame (fs_normal hook);
 *  - ES 1.1: the tangent-space light vector is computed per vertex on the
 *    CPU, sent as the primary colour, and a chain of texture combiner
 *    stages computes DOT3(normal map, colour) and the rest of the diffuse
 *    lighting (classic dgCombineImage). */
#include "effects/bump/bump_internal.h"

static dg_result fixed_gl(dg_bumpmap *b);
static dg_result bump_restore(void *object, dgi_restore_stage stage);

dg_result dg_bumpmap_create(dg_context *ctx, const dg_bumpmap_desc *desc, dg_bumpmap **out) {
    static const char *fn = "dg_bumpmap_create";
    DGI_CHECK_ARG(out, fn, "out is NULL");
    *out = NULL;
    DGI_CHECK_CTX(ctx, fn);
    DGI_CHECK_ARG(desc, fn, "desc is NULL");
    DGI_CHECK_ARG(desc->normal_map || desc->height_map, fn, "desc needs a normal_map or a height_map");
    DGI_CHECK_ARG(!(desc->normal_map && desc->height_map), fn, "desc has both a normal_map and a height_map: give one");
    const dg_texture *nm = desc->normal_map;
    if (nm) {
        DGI_CHECK_ARG(nm->ctx == ctx, fn, "the normal map belongs to another context");
        DGI_CHECK_ARG(nm->type == DG_TEXTURE_2D, fn, "the normal map must be a 2D texture");
        DGI_CHECK_ARG(nm->format == DG_FORMAT_RGB8 || nm->format == DG_FORMAT_RGBA8, fn,
                      "the normal map must be RGB8 or RGBA8 (encoded normals)");
    }
    dgi_ensure_current(ctx);
    dg_bumpmap *b = dgi_calloc(1, sizeof *b);
    if (!b) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory", fn);
    b->ctx = ctx;
    b->no_base_texture = desc->no_base_texture;
    if (!nm) {
        dg_result r = dg_bump_normal_texture(ctx, desc->height_map, &desc->gen, &b->owned);
        if (r != DG_OK) {
            dgi_free(b);
            return r;
        }
        nm = b->owned;
    }
    b->normal_map = nm;
    if (dgi_is_fixed(ctx)) {
        dg_result r = fixed_gl(b);
        if (r != DG_OK || !b->color_vbo || !b->unit_tex) {
            dg_bumpmap_destroy(b);
            return r != DG_OK ? r : dgi_fail(DG_ERR_GL, "%s: no buffer object", fn);
        }
    }
    dgi_context_attach(ctx, b); /* detached by its destroy (lifetimes: context_internal.h) */
    dgi_context_on_restore(ctx, b, bump_restore);
    *out = b;
    return DG_OK;
}

/* ES 1.1: the light-vector buffer and the 1x1 texture (create, restore). */
static dg_result fixed_gl(dg_bumpmap *b) {
    glGenBuffers(1, &b->color_vbo);
    /* A stage runs only with a complete texture bound. Constant-only
     * stages bind this 1x1 nearest-filtered one, which their combiner
     * never reads (and which costs little where a driver samples it
     * anyway, unlike a trilinear fetch of the normal map). */
    static const uint8_t white[4] = {255, 255, 255, 255};
    glGenTextures(1, &b->unit_tex);
    glBindTexture(GL_TEXTURE_2D, b->unit_tex);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, 1, 1, 0, GL_RGBA, GL_UNSIGNED_BYTE, white);
    glBindTexture(GL_TEXTURE_2D, 0);
    return dgi_gl_check_always(b->ctx, "dg_bumpmap_create");
}

/* dg_context_restore: a generated normal map is a texture of its own (it
 * comes back from its kept pixels); the ES 1.1 names are made again, the
 * MAD lookup textures on their next use. */
static dg_result bump_restore(void *object, dgi_restore_stage stage) {
    dg_bumpmap *b = object;
    if (stage == DGI_RESTORE_FORGET) {
        b->color_vbo = b->unit_tex = 0;
        for (int i = 0; i < 4; ++i) b->mad_tex[i] = 0;
        return DG_OK;
    }
    if (stage != DGI_RESTORE_OBJECTS || !dgi_is_fixed(b->ctx)) return DG_OK;
    return fixed_gl(b);
}

void dg_bumpmap_destroy(dg_bumpmap *b) {
    if (!b) return;
    dgi_ensure_current(b->ctx);
    if (b->color_vbo) glDeleteBuffers(1, &b->color_vbo);
    if (b->unit_tex) glDeleteTextures(1, &b->unit_tex);
    for (int i = 0; i < 4; ++i)
        if (b->mad_tex[i]) glDeleteTextures(1, &b->mad_tex[i]);
    dg_texture_destroy(b->owned);
    dgi_context_detach(b->ctx, b);
    dgi_free(b);
}

const dg_texture *dg_bumpmap_normal_map(const dg_bumpmap *b) { return b ? b->normal_map : NULL; }

bool dgi_bump_enabled(dg_context *ctx, const dgi_draw_state *st) {
    (void)ctx;
    return st->desc->bump != NULL;
}

dg_result dgi_bump_check(dg_context *ctx, const dgi_draw_state *st) {
    const dg_bumpmap *b = st->desc->bump;
    if (b->ctx != ctx) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_draw: the bump map belongs to another context");
    if (!dgi_context_has(ctx, b->normal_map)) /* not owned unless generated */
        return dgi_fail(DG_ERR_STATE, "dg_draw: the bump map's normal map texture was destroyed");
    return DG_OK;
}

float dgi_bump_handedness(const dg_mat4 *m) { return dg_mat4_determinant(*m) < 0.0f ? -1.0f : 1.0f; }

/* Test hook: pretend the context has at most this many texture units (0: off). */
int dgi_bump_unit_limit;
void dgi_bump_set_unit_limit(int units);
void dgi_bump_set_unit_limit(int units) { dgi_bump_unit_limit = units < 0 ? 0 : units; }
