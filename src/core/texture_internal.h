/* Texture and render-target internals shared with the backends and effects. */
#ifndef DMGL_TEXTURE_INTERNAL_H
#define DMGL_TEXTURE_INTERNAL_H

#include "core/context_internal.h"
#include "dmgl/texture.h"

struct dg_texture {
    dg_context *ctx;
    GLuint name;
    GLenum target;        /* GL_TEXTURE_2D or GL_TEXTURE_CUBE_MAP */
    dg_texture_type type;
    dg_format format;
    int width, height;
    bool mipmaps;
    GLint internal_format;
    GLenum gl_format, gl_type;
    bool depth;           /* a render target's depth texture */
};

struct dg_render_target {
    dg_context *ctx;
    GLuint fbo;
    GLuint depth_rb, stencil_rb;
    dg_texture *color;     /* owned, NULL for cube targets */
    dg_texture *cube;      /* not owned */
    dg_texture *depth_tex; /* owned, with desc.depth_texture */
    int width, height;
    bool has_stencil;
    /* Multisampled (samples > 1, ES 3): fbo draws into these renderbuffers
     * and is resolved into resolve_fbo, which holds the colour texture. */
    int samples;
    GLuint msaa_color_rb, resolve_fbo;
};

/* GL upload formats of a dg_format on ctx (see texture.c). */
dg_result dgi_texture_gl_format(const dg_context *ctx, dg_format format, GLint *internal, GLenum *fmt, GLenum *type);
/* IEEE half from float (round to nearest even). */
uint16_t dgi_float_to_half(float f);
float dgi_half_to_float(uint16_t h);

#endif
