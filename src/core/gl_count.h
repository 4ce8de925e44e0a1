/* GL call counting (build option DMGL_GL_COUNT, switched on at run time with
 * dg_gl_count_enable): every GL function the library calls is remapped by
 * core/gl.h to a wrapper (core/gl_count_gen.c, generated) that counts the
 * call by kind and, for state setters, whether it set what was set already
 * (a per-thread shadow of the state DMGL sets). Counts are per thread;
 * dg_context_finish_frame turns them into the context's last-frame figures. */
#ifndef DMGL_GL_COUNT_H
#define DMGL_GL_COUNT_H

#include "core/gl.h"
#include "dmgl/context.h"

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

struct dg_context;

typedef struct dgi_glc_info {
    const char *name;
    dg_gl_call_kind kind;
} dgi_glc_info;
typedef void (*dgi_glc_proc)(void);

/* Per-function figures of the context's last finished frame (internal: the
 * bench and the tests print and check them). calls/redundant may be NULL. */
int dgi_glc_function_count(void);
const char *dgi_glc_function_name(int fn);
dg_gl_call_kind dgi_glc_function_kind(int fn);
bool dgi_glc_last_frame_function(const struct dg_context *ctx, int fn, uint32_t *calls, uint32_t *redundant,
                                 uint32_t *reverted);
/* Print every counted call's name to f (NULL stops): for listing a sequence. */
void dgi_glc_trace(void *file);
/* Called by dg_context_finish_frame after its glFinish. */
void dgi_glc_frame_end(struct dg_context *ctx);

#if defined(DMGL_GL_COUNT)
extern int dgi_glc_on;
extern const dgi_glc_info dgi_glc_functions[];

/* How a call relates to the state it sets: needed, redundant (already set),
 * or reverted (back to the value before the last change: a set-and-restore
 * pair, which a state cache that stops restoring also saves). */
enum { DGI_GLC_NEEDED = 0, DGI_GLC_REDUNDANT = 1, DGI_GLC_REVERTED = 2 };
void dgi_glc_tick(int fn, int how);
/* Shadow state: stores value under key and says how it relates. */
int dgi_glc_set(uint64_t key, uint64_t value);
int dgi_glc_uniform(GLint location, uint64_t value_hash);
void dgi_glc_invalidate(void);
dgi_glc_proc dgi_glc_ext_wrapper(const char *name, dgi_glc_proc real);

#define DGI_GLC_H0 0xcbf29ce484222325ull
static inline uint64_t dgi_glc_mix(uint64_t h, const void *data, size_t n) {
    const unsigned char *p = (const unsigned char *)data;
    if (!p) return h ^ 0x9e3779b97f4a7c15ull;
    for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 0x100000001b3ull;
    return h;
}
static inline uint64_t dgi_glc_key(uint32_t family, uint32_t sub) { return (uint64_t)family << 48 | sub; }

/* Hand-written trackers (core/gl_count.c) for calls whose state depends on
 * other state (texture unit, bound program, vertex array, matrix mode). */
int dgi_glc_track_glUseProgram(GLuint program);
int dgi_glc_track_glActiveTexture(GLenum texture);
int dgi_glc_track_glClientActiveTexture(GLenum texture);
int dgi_glc_track_glBindTexture(GLenum target, GLuint texture);
int dgi_glc_track_glBindBuffer(GLenum target, GLuint buffer);
int dgi_glc_track_glBindFramebuffer(GLenum target, GLuint framebuffer);
int dgi_glc_track_glBindFramebufferOES(GLenum target, GLuint framebuffer);
int dgi_glc_track_glBindRenderbuffer(GLenum target, GLuint renderbuffer);
int dgi_glc_track_glBindRenderbufferOES(GLenum target, GLuint renderbuffer);
int dgi_glc_track_glBindVertexArray(GLuint array);
int dgi_glc_track_glEnable(GLenum cap);
int dgi_glc_track_glDisable(GLenum cap);
int dgi_glc_track_glEnableClientState(GLenum array);
int dgi_glc_track_glDisableClientState(GLenum array);
int dgi_glc_track_glEnableVertexAttribArray(GLuint index);
int dgi_glc_track_glDisableVertexAttribArray(GLuint index);
int dgi_glc_track_glVertexAttribPointer(GLuint index, GLint size, GLenum type, GLboolean normalized, GLsizei stride,
                                         const void *pointer);
int dgi_glc_track_glVertexAttribDivisor(GLuint index, GLuint divisor);
int dgi_glc_track_glVertexPointer(GLint size, GLenum type, GLsizei stride, const void *pointer);
int dgi_glc_track_glNormalPointer(GLenum type, GLsizei stride, const void *pointer);
int dgi_glc_track_glColorPointer(GLint size, GLenum type, GLsizei stride, const void *pointer);
int dgi_glc_track_glTexCoordPointer(GLint size, GLenum type, GLsizei stride, const void *pointer);
int dgi_glc_track_glTexEnvi(GLenum target, GLenum pname, GLint param);
int dgi_glc_track_glTexEnvf(GLenum target, GLenum pname, GLfloat param);
int dgi_glc_track_glTexEnvfv(GLenum target, GLenum pname, const GLfloat *params);
int dgi_glc_track_glTexParameteri(GLenum target, GLenum pname, GLint param);
int dgi_glc_track_glTexParameterf(GLenum target, GLenum pname, GLfloat param);
int dgi_glc_track_glLightfv(GLenum light, GLenum pname, const GLfloat *params);
int dgi_glc_track_glLightf(GLenum light, GLenum pname, GLfloat param);
int dgi_glc_track_glMaterialfv(GLenum face, GLenum pname, const GLfloat *params);
int dgi_glc_track_glMaterialf(GLenum face, GLenum pname, GLfloat param);
int dgi_glc_track_glFogfv(GLenum pname, const GLfloat *params);
int dgi_glc_track_glLightModelfv(GLenum pname, const GLfloat *params);
int dgi_glc_track_glLoadMatrixf(const GLfloat *m);
int dgi_glc_track_glLoadIdentity(void);
int dgi_glc_track_glMultMatrixf(const GLfloat *m);
int dgi_glc_track_glTranslatef(GLfloat x, GLfloat y, GLfloat z);
int dgi_glc_track_glRotatef(GLfloat angle, GLfloat x, GLfloat y, GLfloat z);
int dgi_glc_track_glScalef(GLfloat x, GLfloat y, GLfloat z);
int dgi_glc_track_glOrthof(GLfloat l, GLfloat r, GLfloat b, GLfloat t, GLfloat n, GLfloat f);
int dgi_glc_track_glFrustumf(GLfloat l, GLfloat r, GLfloat b, GLfloat t, GLfloat n, GLfloat f);
int dgi_glc_track_glPopMatrix(void);
#endif

#endif
