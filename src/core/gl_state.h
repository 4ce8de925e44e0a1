/* Save and restore the GL state a pass of full-screen draws changes (GPU
 * fluid steps, volume passes), so that the application's state survives:
 * the bound framebuffer, the viewport, optionally the program, and the
 * enables of blending, depth test, culling, scissor (and optionally stencil),
 * which the save turns off. Works on ES 2 and 3. The save's queries are
 * answered by the context's state cache (core/gl_cache.h): once the state is
 * known no glGet reaches GL, and save and cache agree by construction. */
#ifndef DMGL_GL_STATE_H
#define DMGL_GL_STATE_H

#include "core/gl.h"

enum {
    DGI_GL_STATE_PROGRAM = 1u << 0, /* also the current program */
    DGI_GL_STATE_STENCIL = 1u << 1  /* also the stencil test enable */
};

typedef struct dgi_gl_state {
    unsigned what; /* DGI_GL_STATE_* given to the save */
    GLint fbo, viewport[4], program;
    GLboolean blend, depth, cull, scissor, stencil;
} dgi_gl_state;

/* Record the state and disable blend, depth, cull, scissor (and stencil). */
void dgi_gl_state_save(dgi_gl_state *s, unsigned what);
/* Put back what the save recorded (the framebuffer by glBindFramebuffer:
 * callers that drew offscreen never changed ctx->bound_fbo). */
void dgi_gl_state_restore(const dgi_gl_state *s);

#endif
