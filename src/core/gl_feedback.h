/* Feedback-loop check (debug, off by default; DMGL_CHECK_FEEDBACK=1 in the
 * environment switches it on for the shader backend's contexts): before
 * every draw the state cache sends, the textures attached to the bound draw
 * framebuffer (colour attachments and depth) are compared with the textures
 * bound on the units of every active sampler of the current program. A
 * match is a feedback loop: undefined behaviour in GL ES (Mesa renders
 * something), a refused draw in WebGL, which checks every active sampler
 * whether the shader reads it on that path or not. Each distinct loop
 * (program, sampler, framebuffer) is logged once as a warning naming the
 * program (its dgi_program_build name); every one is counted. */
#ifndef DMGL_GL_FEEDBACK_H
#define DMGL_GL_FEEDBACK_H

#include <stdbool.h>

struct dgi_gl_cache;
struct dgi_gl_feedback;

/* Reads DMGL_CHECK_FEEDBACK; with it set, gives c a check (and forgets the
 * programs it knew: a new GL context). es3: colour attachments 1-3 too. */
void dgi_gl_feedback_setup(struct dgi_gl_cache *c, bool es3);
void dgi_gl_feedback_release(struct dgi_gl_cache *c);
/* The program's name in reports (copied); a relink or delete forgets it. */
void dgi_gl_feedback_name(struct dgi_gl_cache *c, unsigned program, const char *name);
void dgi_gl_feedback_forget(struct dgi_gl_cache *c, unsigned program);
/* Called by the cache after its flush, before a draw reaches GL. */
void dgi_gl_feedback_check(struct dgi_gl_cache *c);
/* Loops found since the process started (every draw counted). */
unsigned long dgi_gl_feedback_reports(void);

#endif
