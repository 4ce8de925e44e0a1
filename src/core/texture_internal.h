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
    /* What dg_context_restore needs to make it again (core/restore.c). */
    dg_filter filter;
    dg_wrap wrap;
    bool render_target;   /* drawn into: comes back cleared, nothing kept */
    bool keep_copy;       /* pixels kept in `kept` (not no_restore_copy) */
    void *kept[6];        /* per face, as given to create/update; NULL: no pixels given */
    dg_render_target_desc depth_of; /* depth textures: the target's desc */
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
    dg_render_target_desc desc; /* resolved, for dg_context_restore */
    int samples_asked;
};

/* Make the GL texture of t (name, parameters, level 0 of each face from
 * data[face] or empty, mipmaps) on t->ctx, current. Used by create and
 * restore. */
dg_result dgi_texture_build_gl(dg_texture *t, const void *const data[6]);
/* Bytes of one face's pixels as create and update take them. */
size_t dgi_texture_face_bytes(const dg_texture *t);
/* Make the framebuffer of rt (its colour texture made already) from
 * rt->desc on rt->ctx, current. Used by create and restore. */
dg_result dgi_render_target_build_gl(dg_render_target *rt);
/* The depth texture of a render target (make_depth_texture's GL part). */
dg_result dgi_depth_texture_build_gl(dg_texture *t);

/* Their dg_context_restore functions (core/restore.c). */
dg_result dgi_texture_restore(void *texture, dgi_restore_stage stage);
dg_result dgi_render_target_restore(void *target, dgi_restore_stage stage);

/* GL upload formats of a dg_format on ctx (see texture.c). */
dg_result dgi_texture_gl_format(const dg_context *ctx, dg_format format, GLint *internal, GLenum *fmt, GLenum *type);
/* IEEE half from float (round to nearest even). */
uint16_t dgi_float_to_half(float f);
float dgi_half_to_float(uint16_t h);

#endif
