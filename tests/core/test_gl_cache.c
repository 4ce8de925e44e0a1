/* The GL state cache (core/gl_cache.h, dg_context_reset_gl_state_cache):
 * the application changes GL state behind DMGL's back between frames. Left
 * alone, DMGL trusts its cache and the frame comes out wrong (the cache is
 * in use: state it set is not sent again); after the reset the frame is
 * pixel for pixel the first one again. The state changed is what a frame
 * sets: the clear colour, the viewport, blending, the bound texture and (on
 * ES 2/3) the program. */
#define DGI_GL_CACHE_NO_REMAP 1 /* this file's GL calls go around the cache, as an application's do */
#include "core/gl.h"
#include "dgtest.h"

#include <string.h>

/* DMGL's own calls of these names go through the cache (core/gl_cache_remap.h) */
void dgi_cache_glBindTexture(GLenum target, GLuint texture);
void dgi_cache_glTexParameteri(GLenum target, GLenum pname, GLint param);
void dgi_cache_glGetTexParameteriv(GLenum target, GLenum pname, GLint *params);
void dgi_cache_glGetIntegerv(GLenum pname, GLint *data);
void dgi_cache_glDeleteTextures(GLsizei n, const GLuint *textures);

#define W 32
#define H 32

typedef struct scene {
    dg_mesh *quad;
    dg_texture *tex;
    dg_material mat;
} scene;

static void draw_frame(dg_context *ctx, const scene *s) {
    DGT_CHECK_OK(dg_context_bind_default(ctx));
    dg_clear(ctx, 0.0f, 0.0f, 0.25f, 1.0f);
    dg_draw_desc d;
    memset(&d, 0, sizeof d);
    d.mesh = s->quad;
    d.material = &s->mat;
    d.unlit = true;
    DGT_CHECK_OK(dg_draw(ctx, &d));
}

/* What an application's own drawing may leave behind. */
static void change_state_behind_dmgl(bool shader) {
    glClearColor(1.0f, 0.0f, 1.0f, 1.0f);
    glViewport(0, 0, 1, 1);
    glEnable(GL_BLEND);
    glBlendFunc(GL_ZERO, GL_ZERO);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, 0);
    if (shader) glUseProgram(0);
}

static int differing_pixels(const dg_image *a, const dg_image *b) {
    int n = 0;
    for (int i = 0; i < a->width * a->height; ++i)
        if (memcmp(a->pixels + 4 * i, b->pixels + 4 * i, 4) != 0) n++;
    return n;
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    dg_context *ctx = dgt_context(W, H);
    if (!ctx) return dgt_end();
    bool shader = dg_context_backend(ctx) == DG_BACKEND_SHADER;

    /* a quad over the whole view, textured with a 2x2 checker, unlit */
    scene s;
    memset(&s, 0, sizeof s);
    dg_mesh_data md;
    DGT_CHECK_OK(dg_mesh_data_plane(2.0f, 1, 1.0f, &md)); /* XZ plane, seen from above */
    DGT_CHECK_OK(dg_mesh_create(ctx, &md, &s.quad));
    dg_mesh_data_free(&md);
    const unsigned char texels[16] = {255, 0, 0, 255, 0, 255, 0, 255, 0, 255, 0, 255, 255, 0, 0, 255};
    dg_texture_desc td;
    memset(&td, 0, sizeof td);
    td.width = td.height = 2;
    td.filter = DG_FILTER_NEAREST;
    td.data[0] = texels;
    DGT_CHECK_OK(dg_texture_create(ctx, &td, &s.tex));
    s.mat = dg_material_default();
    s.mat.texture = s.tex;
    s.mat.diffuse = dg_v4(1, 1, 1, 1);
    DGT_CHECK_OK(dg_set_camera(ctx, dg_mat4_look_at(dg_v3(0, 2, 0), dg_v3(0, 0, 0), dg_v3(0, 0, -1)),
                               dg_mat4_ortho(-1, 1, -1, 1, 0.5f, 4.0f)));
    if (!s.quad || !s.tex) {
        dg_context_destroy(ctx);
        return dgt_end();
    }

    /* two frames: the second is the first (nothing changes a frame's pixels) */
    draw_frame(ctx, &s);
    dg_image first = dgt_read(ctx);
    draw_frame(ctx, &s);
    dg_image again = dgt_read(ctx);
    DGT_CHECK_MSG(differing_pixels(&first, &again) == 0, "a repeated frame differs in %d pixels",
                  differing_pixels(&first, &again));
    /* the frame has the checker's red and green, no clear colour */
    float px[4];
    dgt_pixel(&first, W / 4, H / 4, px);
    float red = px[0], green = px[1];
    dgt_pixel(&first, 3 * W / 4, H / 4, px);
    DGT_CHECK_MSG((red > 0.9f && green < 0.1f && px[1] > 0.9f) || (green > 0.9f && red < 0.1f && px[0] > 0.9f),
                  "checker not drawn: (%.2f %.2f) then (%.2f %.2f)", red, green, px[0], px[1]);

    /* behind DMGL's back, no reset: the cache holds what DMGL set, so the
     * frame is wrong (what this shows is that the cache skips those calls) */
    change_state_behind_dmgl(shader);
    draw_frame(ctx, &s);
    dg_image stale = dgt_read(ctx);
    int wrong = differing_pixels(&first, &stale);
    DGT_CHECK_MSG(wrong > W * H / 2, "state changed behind DMGL without a reset: only %d of %d pixels differ",
                  wrong, W * H);

    /* behind DMGL's back, then the reset: the frame is right again */
    change_state_behind_dmgl(shader);
    dg_context_reset_gl_state_cache(ctx);
    draw_frame(ctx, &s);
    dg_image fixed_up = dgt_read(ctx);
    DGT_CHECK_MSG(differing_pixels(&first, &fixed_up) == 0, "after the reset %d pixels differ",
                  differing_pixels(&first, &fixed_up));
    DGT_CHECK_OK(dg_context_check_gl(ctx, "after the reset"));

    /* texture parameters are answered from the cache, per texture name: a
     * filter changed behind DMGL's back is not seen until the reset, and a
     * deleted name starts again at GL's defaults */
    GLuint tname = dg_texture_gl_name(s.tex);
    GLint got = 0, wrap_made = 0;
    dgi_cache_glBindTexture(GL_TEXTURE_2D, tname);
    glGetTexParameteriv(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, &wrap_made);
    dgi_cache_glGetTexParameteriv(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, &got);
    DGT_CHECK_MSG(got == GL_NEAREST, "min filter %#x (dg_texture_create set GL_NEAREST)", (unsigned)got);
    dgi_cache_glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_MIRRORED_REPEAT);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT); /* behind DMGL's back */
    dgi_cache_glGetTexParameteriv(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, &got);
    DGT_CHECK_MSG(got == GL_MIRRORED_REPEAT, "wrap s %#x: not the value DMGL set (no cache?)", (unsigned)got);
    dg_context_reset_gl_state_cache(ctx);
    dgi_cache_glBindTexture(GL_TEXTURE_2D, tname);
    dgi_cache_glGetTexParameteriv(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, &got);
    DGT_CHECK_MSG(got == GL_REPEAT, "wrap s %#x after the reset (GL has GL_REPEAT)", (unsigned)got);
    dgi_cache_glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, wrap_made); /* as dg_texture_create made it */
    GLuint scratch = 0;
    glGenTextures(1, &scratch);
    dgi_cache_glBindTexture(GL_TEXTURE_2D, scratch);
    dgi_cache_glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    dgi_cache_glDeleteTextures(1, &scratch);
    GLuint again_name = 0;
    glGenTextures(1, &again_name);
    dgi_cache_glBindTexture(GL_TEXTURE_2D, again_name);
    dgi_cache_glGetTexParameteriv(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, &got);
    DGT_CHECK_MSG(got == GL_LINEAR, "a new texture's mag filter %#x (GL's default is GL_LINEAR)", (unsigned)got);
    dgi_cache_glDeleteTextures(1, &again_name);
    dgi_cache_glBindTexture(GL_TEXTURE_2D, 0);
    /* the stencil bits of the bound framebuffer: asked once, then kept */
    GLint bits_gl = -1, bits = -2;
    glGetIntegerv(GL_STENCIL_BITS, &bits_gl);
    dgi_cache_glGetIntegerv(GL_STENCIL_BITS, &bits);
    dgi_cache_glGetIntegerv(GL_STENCIL_BITS, &bits);
    DGT_CHECK_MSG(bits == bits_gl, "stencil bits %d from the cache, %d from GL", bits, bits_gl);
    DGT_CHECK_OK(dg_context_check_gl(ctx, "texture parameters"));

    /* NULL is ignored */
    dg_context_reset_gl_state_cache(NULL);

    dg_image_free(&first);
    dg_image_free(&again);
    dg_image_free(&stale);
    dg_image_free(&fixed_up);
    dg_texture_destroy(s.tex);
    dg_mesh_destroy(s.quad);
    dg_context_destroy(ctx);
    return dgt_end();
}
