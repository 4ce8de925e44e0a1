/* The one GL state save/restore (gl_state.h). */
#include "core/gl_state.h"

static void set_enabled(GLenum cap, GLboolean on) {
    if (on) glEnable(cap);
    else glDisable(cap);
}

void dgi_gl_state_save(dgi_gl_state *s, unsigned what) {
    s->what = what;
    glGetIntegerv(GL_FRAMEBUFFER_BINDING, &s->fbo);
    glGetIntegerv(GL_VIEWPORT, s->viewport);
    s->program = 0;
    if (what & DGI_GL_STATE_PROGRAM) glGetIntegerv(GL_CURRENT_PROGRAM, &s->program);
    s->blend = glIsEnabled(GL_BLEND);
    s->depth = glIsEnabled(GL_DEPTH_TEST);
    s->cull = glIsEnabled(GL_CULL_FACE);
    s->scissor = glIsEnabled(GL_SCISSOR_TEST);
    s->stencil = (what & DGI_GL_STATE_STENCIL) ? glIsEnabled(GL_STENCIL_TEST) : GL_FALSE;
    glDisable(GL_BLEND);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_CULL_FACE);
    glDisable(GL_SCISSOR_TEST);
    if (what & DGI_GL_STATE_STENCIL) glDisable(GL_STENCIL_TEST);
}

void dgi_gl_state_restore(const dgi_gl_state *s) {
    glBindFramebuffer(GL_FRAMEBUFFER, (GLuint)s->fbo);
    glViewport(s->viewport[0], s->viewport[1], s->viewport[2], s->viewport[3]);
    if (s->what & DGI_GL_STATE_PROGRAM) glUseProgram((GLuint)s->program);
    set_enabled(GL_BLEND, s->blend);
    set_enabled(GL_DEPTH_TEST, s->depth);
    set_enabled(GL_CULL_FACE, s->cull);
    set_enabled(GL_SCISSOR_TEST, s->scissor);
    if (s->what & DGI_GL_STATE_STENCIL) set_enabled(GL_STENCIL_TEST, s->stencil);
}
