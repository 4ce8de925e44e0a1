/* The CPU shear-warp as a dg_volume_renderer (DG_VOLUME_SHEAR_WARP_CPU):
 * rendered by dg_shear_warp_render_cpu into an image of the viewport's
 * size, uploaded as a texture and drawn as one quad, so it runs on any
 * backend. */
#include "volume/volume_gl_internal.h"

#include "core/texture_internal.h"
#include "core/util.h"

#include <string.h>

typedef struct cpu_renderer {
    dg_shear_warp *sw;
    dg_volume_image image;
    dg_texture *image_tex;
    bool image_float;      /* float texture; else 8 bits through image_bytes */
    uint8_t *image_bytes;
} cpu_renderer;

static dg_result cpu_create(dg_volume_renderer *r) {
    cpu_renderer *c = r->impl;
    return dg_shear_warp_create(&r->desc.shear_warp, &c->sw);
}

static void cpu_destroy(dg_volume_renderer *r) {
    cpu_renderer *c = r->impl;
    dg_shear_warp_destroy(c->sw);
    dg_texture_destroy(c->image_tex);
    dg_volume_image_free(&c->image);
    dgi_free(c->image_bytes);
}

/* The image and its texture at the viewport's size (remade when it changes). */
static dg_result ensure_image(dg_context *ctx, cpu_renderer *c, int w, int h, const char *fn) {
    if (c->image.width != w || c->image.height != h) {
        dg_volume_image_free(&c->image);
        dg_texture_destroy(c->image_tex);
        c->image_tex = NULL;
        dgi_free(c->image_bytes);
        c->image_bytes = NULL;
        dg_result res = dg_volume_image_alloc(w, h, &c->image);
        if (res != DG_OK) return res;
    }
    if (c->image_tex) return DG_OK;
    dg_texture_desc td;
    memset(&td, 0, sizeof td);
    td.width = w;
    td.height = h;
    td.wrap = DG_WRAP_CLAMP;
    td.filter = DG_FILTER_NEAREST;
    /* float opacity where the context has float textures */
    c->image_float = ctx->caps.float_texture;
    td.format = c->image_float ? DG_FORMAT_RGBA32F : DG_FORMAT_RGBA8;
    if (!c->image_float) {
        c->image_bytes = dgi_calloc((size_t)w * (size_t)h, 4);
        if (!c->image_bytes) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory", fn);
    }
    return dg_texture_create(ctx, &td, &c->image_tex);
}

static dg_result cpu_draw(dg_volume_renderer *r, const dg_volume *vol, const dg_transfer_function *tf,
                          const dgi_volume_frame *fr) {
    static const char *fn = "dg_volume_renderer_draw";
    dg_context *ctx = r->ctx;
    cpu_renderer *c = r->impl;
    const int w = fr->viewport[2], h = fr->viewport[3];
    dg_result res = ensure_image(ctx, c, w, h, fn);
    if (res != DG_OK) return res;
    dg_volume_view v = {fr->model, fr->view, fr->proj};
    res = dg_shear_warp_render_cpu(c->sw, vol, tf, &v, &c->image);
    if (res != DG_OK) return res;
    const void *data = c->image.rgba;
    if (!c->image_float) {
        size_t n = (size_t)w * (size_t)h * 4;
        for (size_t i = 0; i < n; ++i) c->image_bytes[i] = (uint8_t)(dgi_clamp01(c->image.rgba[i]) * 255.0f + 0.5f);
        data = c->image_bytes;
    }
    res = dg_texture_update(c->image_tex, 0, data);
    if (res != DG_OK) return res;
    static const float white[4] = {1, 1, 1, 1};
    return dg_draw_texture_rect(ctx, c->image_tex, -1, -1, 1, 1, white, DG_BLEND_PREMULTIPLIED);
}

const dgi_volume_renderer_ops dgi_volume_renderer_cpu_ops = {
    DG_VOLUME_SHEAR_WARP_CPU, false, false, false, false, sizeof(cpu_renderer), cpu_create, cpu_destroy, cpu_draw, NULL};
