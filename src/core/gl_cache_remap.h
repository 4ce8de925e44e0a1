/* The GL names core/gl.h sends through the state cache (core/gl_cache.h;
 * one function each in core/gl_cache.c). Included by core/gl.h after the
 * counting layer's names, so a call the cache sends is still counted. */
#ifndef DMGL_GL_CACHE_REMAP_H
#define DMGL_GL_CACHE_REMAP_H

void dgi_cache_glUseProgram(GLuint program);
#undef glUseProgram
#define glUseProgram dgi_cache_glUseProgram
void dgi_cache_glActiveTexture(GLenum texture);
#undef glActiveTexture
#define glActiveTexture dgi_cache_glActiveTexture
void dgi_cache_glBindTexture(GLenum target, GLuint texture);
#undef glBindTexture
#define glBindTexture dgi_cache_glBindTexture
void dgi_cache_glBindBuffer(GLenum target, GLuint buffer);
#undef glBindBuffer
#define glBindBuffer dgi_cache_glBindBuffer
void dgi_cache_glBindFramebuffer(GLenum target, GLuint framebuffer);
#undef glBindFramebuffer
#define glBindFramebuffer dgi_cache_glBindFramebuffer
void dgi_cache_glBindRenderbuffer(GLenum target, GLuint renderbuffer);
#undef glBindRenderbuffer
#define glBindRenderbuffer dgi_cache_glBindRenderbuffer
void dgi_cache_glBindVertexArray(GLuint array);
#undef glBindVertexArray
#define glBindVertexArray dgi_cache_glBindVertexArray
void dgi_cache_glEnable(GLenum cap);
#undef glEnable
#define glEnable dgi_cache_glEnable
void dgi_cache_glDisable(GLenum cap);
#undef glDisable
#define glDisable dgi_cache_glDisable
GLboolean dgi_cache_glIsEnabled(GLenum cap);
#undef glIsEnabled
#define glIsEnabled dgi_cache_glIsEnabled
void dgi_cache_glEnableVertexAttribArray(GLuint index);
#undef glEnableVertexAttribArray
#define glEnableVertexAttribArray dgi_cache_glEnableVertexAttribArray
void dgi_cache_glDisableVertexAttribArray(GLuint index);
#undef glDisableVertexAttribArray
#define glDisableVertexAttribArray dgi_cache_glDisableVertexAttribArray
void dgi_cache_glVertexAttribPointer(GLuint index, GLint size, GLenum type, GLboolean normalized, GLsizei stride, const void *pointer);
#undef glVertexAttribPointer
#define glVertexAttribPointer dgi_cache_glVertexAttribPointer
void dgi_cache_glVertexAttribDivisor(GLuint index, GLuint divisor);
#undef glVertexAttribDivisor
#define glVertexAttribDivisor dgi_cache_glVertexAttribDivisor
void dgi_cache_glViewport(GLint x, GLint y, GLsizei width, GLsizei height);
#undef glViewport
#define glViewport dgi_cache_glViewport
void dgi_cache_glScissor(GLint x, GLint y, GLsizei width, GLsizei height);
#undef glScissor
#define glScissor dgi_cache_glScissor
void dgi_cache_glBlendFunc(GLenum sfactor, GLenum dfactor);
#undef glBlendFunc
#define glBlendFunc dgi_cache_glBlendFunc
void dgi_cache_glBlendFuncSeparate(GLenum sfactorRGB, GLenum dfactorRGB, GLenum sfactorAlpha, GLenum dfactorAlpha);
#undef glBlendFuncSeparate
#define glBlendFuncSeparate dgi_cache_glBlendFuncSeparate
void dgi_cache_glBlendEquation(GLenum mode);
#undef glBlendEquation
#define glBlendEquation dgi_cache_glBlendEquation
void dgi_cache_glBlendEquationSeparate(GLenum modeRGB, GLenum modeAlpha);
#undef glBlendEquationSeparate
#define glBlendEquationSeparate dgi_cache_glBlendEquationSeparate
void dgi_cache_glBlendColor(GLfloat red, GLfloat green, GLfloat blue, GLfloat alpha);
#undef glBlendColor
#define glBlendColor dgi_cache_glBlendColor
void dgi_cache_glDepthFunc(GLenum func);
#undef glDepthFunc
#define glDepthFunc dgi_cache_glDepthFunc
void dgi_cache_glDepthMask(GLboolean flag);
#undef glDepthMask
#define glDepthMask dgi_cache_glDepthMask
void dgi_cache_glDepthRangef(GLfloat n, GLfloat f);
#undef glDepthRangef
#define glDepthRangef dgi_cache_glDepthRangef
void dgi_cache_glColorMask(GLboolean red, GLboolean green, GLboolean blue, GLboolean alpha);
#undef glColorMask
#define glColorMask dgi_cache_glColorMask
void dgi_cache_glStencilFunc(GLenum func, GLint ref, GLuint mask);
#undef glStencilFunc
#define glStencilFunc dgi_cache_glStencilFunc
void dgi_cache_glStencilFuncSeparate(GLenum face, GLenum func, GLint ref, GLuint mask);
#undef glStencilFuncSeparate
#define glStencilFuncSeparate dgi_cache_glStencilFuncSeparate
void dgi_cache_glStencilOp(GLenum fail, GLenum zfail, GLenum zpass);
#undef glStencilOp
#define glStencilOp dgi_cache_glStencilOp
void dgi_cache_glStencilOpSeparate(GLenum face, GLenum sfail, GLenum dpfail, GLenum dppass);
#undef glStencilOpSeparate
#define glStencilOpSeparate dgi_cache_glStencilOpSeparate
void dgi_cache_glStencilMask(GLuint mask);
#undef glStencilMask
#define glStencilMask dgi_cache_glStencilMask
void dgi_cache_glStencilMaskSeparate(GLenum face, GLuint mask);
#undef glStencilMaskSeparate
#define glStencilMaskSeparate dgi_cache_glStencilMaskSeparate
void dgi_cache_glCullFace(GLenum mode);
#undef glCullFace
#define glCullFace dgi_cache_glCullFace
void dgi_cache_glFrontFace(GLenum mode);
#undef glFrontFace
#define glFrontFace dgi_cache_glFrontFace
void dgi_cache_glClearColor(GLfloat red, GLfloat green, GLfloat blue, GLfloat alpha);
#undef glClearColor
#define glClearColor dgi_cache_glClearColor
void dgi_cache_glClearDepthf(GLfloat d);
#undef glClearDepthf
#define glClearDepthf dgi_cache_glClearDepthf
void dgi_cache_glClearStencil(GLint s);
#undef glClearStencil
#define glClearStencil dgi_cache_glClearStencil
void dgi_cache_glPolygonOffset(GLfloat factor, GLfloat units);
#undef glPolygonOffset
#define glPolygonOffset dgi_cache_glPolygonOffset
void dgi_cache_glLineWidth(GLfloat width);
#undef glLineWidth
#define glLineWidth dgi_cache_glLineWidth
void dgi_cache_glPixelStorei(GLenum pname, GLint param);
#undef glPixelStorei
#define glPixelStorei dgi_cache_glPixelStorei
void dgi_cache_glTexParameteri(GLenum target, GLenum pname, GLint param);
#undef glTexParameteri
#define glTexParameteri dgi_cache_glTexParameteri
void dgi_cache_glTexParameterf(GLenum target, GLenum pname, GLfloat param);
#undef glTexParameterf
#define glTexParameterf dgi_cache_glTexParameterf
void dgi_cache_glGetTexParameteriv(GLenum target, GLenum pname, GLint *params);
#undef glGetTexParameteriv
#define glGetTexParameteriv dgi_cache_glGetTexParameteriv
void dgi_cache_glGetIntegerv(GLenum pname, GLint *data);
#undef glGetIntegerv
#define glGetIntegerv dgi_cache_glGetIntegerv
void dgi_cache_glGetFloatv(GLenum pname, GLfloat *data);
#undef glGetFloatv
#define glGetFloatv dgi_cache_glGetFloatv
void dgi_cache_glGetBooleanv(GLenum pname, GLboolean *data);
#undef glGetBooleanv
#define glGetBooleanv dgi_cache_glGetBooleanv
void dgi_cache_glDeleteTextures(GLsizei n, const GLuint *textures);
#undef glDeleteTextures
#define glDeleteTextures dgi_cache_glDeleteTextures
void dgi_cache_glDeleteBuffers(GLsizei n, const GLuint *buffers);
#undef glDeleteBuffers
#define glDeleteBuffers dgi_cache_glDeleteBuffers
void dgi_cache_glDeleteFramebuffers(GLsizei n, const GLuint *framebuffers);
#undef glDeleteFramebuffers
#define glDeleteFramebuffers dgi_cache_glDeleteFramebuffers
void dgi_cache_glDeleteRenderbuffers(GLsizei n, const GLuint *renderbuffers);
#undef glDeleteRenderbuffers
#define glDeleteRenderbuffers dgi_cache_glDeleteRenderbuffers
void dgi_cache_glDeleteVertexArrays(GLsizei n, const GLuint *arrays);
#undef glDeleteVertexArrays
#define glDeleteVertexArrays dgi_cache_glDeleteVertexArrays
void dgi_cache_glDeleteProgram(GLuint program);
#undef glDeleteProgram
#define glDeleteProgram dgi_cache_glDeleteProgram
void dgi_cache_glLinkProgram(GLuint program);
#undef glLinkProgram
#define glLinkProgram dgi_cache_glLinkProgram
void dgi_cache_glUniform1f(GLint location, GLfloat v0);
#undef glUniform1f
#define glUniform1f dgi_cache_glUniform1f
void dgi_cache_glUniform2f(GLint location, GLfloat v0, GLfloat v1);
#undef glUniform2f
#define glUniform2f dgi_cache_glUniform2f
void dgi_cache_glUniform3f(GLint location, GLfloat v0, GLfloat v1, GLfloat v2);
#undef glUniform3f
#define glUniform3f dgi_cache_glUniform3f
void dgi_cache_glUniform4f(GLint location, GLfloat v0, GLfloat v1, GLfloat v2, GLfloat v3);
#undef glUniform4f
#define glUniform4f dgi_cache_glUniform4f
void dgi_cache_glUniform1i(GLint location, GLint v0);
#undef glUniform1i
#define glUniform1i dgi_cache_glUniform1i
void dgi_cache_glUniform2i(GLint location, GLint v0, GLint v1);
#undef glUniform2i
#define glUniform2i dgi_cache_glUniform2i
void dgi_cache_glUniform3i(GLint location, GLint v0, GLint v1, GLint v2);
#undef glUniform3i
#define glUniform3i dgi_cache_glUniform3i
void dgi_cache_glUniform4i(GLint location, GLint v0, GLint v1, GLint v2, GLint v3);
#undef glUniform4i
#define glUniform4i dgi_cache_glUniform4i
void dgi_cache_glUniform1fv(GLint location, GLsizei count, const GLfloat *value);
#undef glUniform1fv
#define glUniform1fv dgi_cache_glUniform1fv
void dgi_cache_glUniform2fv(GLint location, GLsizei count, const GLfloat *value);
#undef glUniform2fv
#define glUniform2fv dgi_cache_glUniform2fv
void dgi_cache_glUniform3fv(GLint location, GLsizei count, const GLfloat *value);
#undef glUniform3fv
#define glUniform3fv dgi_cache_glUniform3fv
void dgi_cache_glUniform4fv(GLint location, GLsizei count, const GLfloat *value);
#undef glUniform4fv
#define glUniform4fv dgi_cache_glUniform4fv
void dgi_cache_glUniform1iv(GLint location, GLsizei count, const GLint *value);
#undef glUniform1iv
#define glUniform1iv dgi_cache_glUniform1iv
void dgi_cache_glUniform2iv(GLint location, GLsizei count, const GLint *value);
#undef glUniform2iv
#define glUniform2iv dgi_cache_glUniform2iv
void dgi_cache_glUniform3iv(GLint location, GLsizei count, const GLint *value);
#undef glUniform3iv
#define glUniform3iv dgi_cache_glUniform3iv
void dgi_cache_glUniform4iv(GLint location, GLsizei count, const GLint *value);
#undef glUniform4iv
#define glUniform4iv dgi_cache_glUniform4iv
void dgi_cache_glUniformMatrix2fv(GLint location, GLsizei count, GLboolean transpose, const GLfloat *value);
#undef glUniformMatrix2fv
#define glUniformMatrix2fv dgi_cache_glUniformMatrix2fv
void dgi_cache_glUniformMatrix3fv(GLint location, GLsizei count, GLboolean transpose, const GLfloat *value);
#undef glUniformMatrix3fv
#define glUniformMatrix3fv dgi_cache_glUniformMatrix3fv
void dgi_cache_glUniformMatrix4fv(GLint location, GLsizei count, GLboolean transpose, const GLfloat *value);
#undef glUniformMatrix4fv
#define glUniformMatrix4fv dgi_cache_glUniformMatrix4fv
/* buffer uploads, maps and queries send the deferred buffer bindings first */
void dgi_cache_glBufferData(GLenum target, GLsizeiptr size, const void *data, GLenum usage);
#undef glBufferData
#define glBufferData dgi_cache_glBufferData
void dgi_cache_glBufferSubData(GLenum target, GLintptr offset, GLsizeiptr size, const void *data);
#undef glBufferSubData
#define glBufferSubData dgi_cache_glBufferSubData
void *dgi_cache_glMapBufferRange(GLenum target, GLintptr offset, GLsizeiptr length, GLbitfield access);
#undef glMapBufferRange
#define glMapBufferRange dgi_cache_glMapBufferRange
GLboolean dgi_cache_glUnmapBuffer(GLenum target);
#undef glUnmapBuffer
#define glUnmapBuffer dgi_cache_glUnmapBuffer
void dgi_cache_glFlushMappedBufferRange(GLenum target, GLintptr offset, GLsizeiptr length);
#undef glFlushMappedBufferRange
#define glFlushMappedBufferRange dgi_cache_glFlushMappedBufferRange
void dgi_cache_glGetBufferParameteriv(GLenum target, GLenum pname, GLint *params);
#undef glGetBufferParameteriv
#define glGetBufferParameteriv dgi_cache_glGetBufferParameteriv
void dgi_cache_glGetBufferPointerv(GLenum target, GLenum pname, void **params);
#undef glGetBufferPointerv
#define glGetBufferPointerv dgi_cache_glGetBufferPointerv
void dgi_cache_glCopyBufferSubData(GLenum readTarget, GLenum writeTarget, GLintptr readOffset, GLintptr writeOffset, GLsizeiptr size);
#undef glCopyBufferSubData
#define glCopyBufferSubData dgi_cache_glCopyBufferSubData
/* draws, clears and blits send the deferred state first */
void dgi_cache_glDrawArrays(GLenum mode, GLint first, GLsizei count);
#undef glDrawArrays
#define glDrawArrays dgi_cache_glDrawArrays
void dgi_cache_glDrawElements(GLenum mode, GLsizei count, GLenum type, const void *indices);
#undef glDrawElements
#define glDrawElements dgi_cache_glDrawElements
void dgi_cache_glDrawArraysInstanced(GLenum mode, GLint first, GLsizei count, GLsizei instancecount);
#undef glDrawArraysInstanced
#define glDrawArraysInstanced dgi_cache_glDrawArraysInstanced
void dgi_cache_glDrawElementsInstanced(GLenum mode, GLsizei count, GLenum type, const void *indices, GLsizei instancecount);
#undef glDrawElementsInstanced
#define glDrawElementsInstanced dgi_cache_glDrawElementsInstanced
void dgi_cache_glDrawRangeElements(GLenum mode, GLuint start, GLuint end, GLsizei count, GLenum type, const void *indices);
#undef glDrawRangeElements
#define glDrawRangeElements dgi_cache_glDrawRangeElements
void dgi_cache_glClear(GLbitfield mask);
#undef glClear
#define glClear dgi_cache_glClear
void dgi_cache_glClearBufferfv(GLenum buffer, GLint drawbuffer, const GLfloat *value);
#undef glClearBufferfv
#define glClearBufferfv dgi_cache_glClearBufferfv
void dgi_cache_glClearBufferiv(GLenum buffer, GLint drawbuffer, const GLint *value);
#undef glClearBufferiv
#define glClearBufferiv dgi_cache_glClearBufferiv
void dgi_cache_glClearBufferuiv(GLenum buffer, GLint drawbuffer, const GLuint *value);
#undef glClearBufferuiv
#define glClearBufferuiv dgi_cache_glClearBufferuiv
void dgi_cache_glClearBufferfi(GLenum buffer, GLint drawbuffer, GLfloat depth, GLint stencil);
#undef glClearBufferfi
#define glClearBufferfi dgi_cache_glClearBufferfi
void dgi_cache_glBlitFramebuffer(GLint sx0, GLint sy0, GLint sx1, GLint sy1, GLint dx0, GLint dy0, GLint dx1, GLint dy1, GLbitfield mask, GLenum filter);
#undef glBlitFramebuffer
#define glBlitFramebuffer dgi_cache_glBlitFramebuffer
#if defined(DMGL_HAVE_FIXED)
void dgi_cache_glMatrixMode(GLenum mode);
#undef glMatrixMode
#define glMatrixMode dgi_cache_glMatrixMode
void dgi_cache_glClientActiveTexture(GLenum texture);
#undef glClientActiveTexture
#define glClientActiveTexture dgi_cache_glClientActiveTexture
void dgi_cache_glEnableClientState(GLenum array);
#undef glEnableClientState
#define glEnableClientState dgi_cache_glEnableClientState
void dgi_cache_glDisableClientState(GLenum array);
#undef glDisableClientState
#define glDisableClientState dgi_cache_glDisableClientState
void dgi_cache_glVertexPointer(GLint size, GLenum type, GLsizei stride, const void *pointer);
#undef glVertexPointer
#define glVertexPointer dgi_cache_glVertexPointer
void dgi_cache_glNormalPointer(GLenum type, GLsizei stride, const void *pointer);
#undef glNormalPointer
#define glNormalPointer dgi_cache_glNormalPointer
void dgi_cache_glColorPointer(GLint size, GLenum type, GLsizei stride, const void *pointer);
#undef glColorPointer
#define glColorPointer dgi_cache_glColorPointer
void dgi_cache_glTexCoordPointer(GLint size, GLenum type, GLsizei stride, const void *pointer);
#undef glTexCoordPointer
#define glTexCoordPointer dgi_cache_glTexCoordPointer
void dgi_cache_glTexEnvi(GLenum target, GLenum pname, GLint param);
#undef glTexEnvi
#define glTexEnvi dgi_cache_glTexEnvi
void dgi_cache_glTexEnvf(GLenum target, GLenum pname, GLfloat param);
#undef glTexEnvf
#define glTexEnvf dgi_cache_glTexEnvf
void dgi_cache_glTexEnvfv(GLenum target, GLenum pname, const GLfloat *params);
#undef glTexEnvfv
#define glTexEnvfv dgi_cache_glTexEnvfv
void dgi_cache_glColor4f(GLfloat red, GLfloat green, GLfloat blue, GLfloat alpha);
#undef glColor4f
#define glColor4f dgi_cache_glColor4f
void dgi_cache_glNormal3f(GLfloat nx, GLfloat ny, GLfloat nz);
#undef glNormal3f
#define glNormal3f dgi_cache_glNormal3f
void dgi_cache_glShadeModel(GLenum mode);
#undef glShadeModel
#define glShadeModel dgi_cache_glShadeModel
void dgi_cache_glAlphaFunc(GLenum func, GLfloat ref);
#undef glAlphaFunc
#define glAlphaFunc dgi_cache_glAlphaFunc
void dgi_cache_glPointSize(GLfloat size);
#undef glPointSize
#define glPointSize dgi_cache_glPointSize
void dgi_cache_glLightfv(GLenum light, GLenum pname, const GLfloat *params);
#undef glLightfv
#define glLightfv dgi_cache_glLightfv
void dgi_cache_glLightf(GLenum light, GLenum pname, GLfloat param);
#undef glLightf
#define glLightf dgi_cache_glLightf
void dgi_cache_glMaterialfv(GLenum face, GLenum pname, const GLfloat *params);
#undef glMaterialfv
#define glMaterialfv dgi_cache_glMaterialfv
void dgi_cache_glMaterialf(GLenum face, GLenum pname, GLfloat param);
#undef glMaterialf
#define glMaterialf dgi_cache_glMaterialf
void dgi_cache_glLightModelfv(GLenum pname, const GLfloat *params);
#undef glLightModelfv
#define glLightModelfv dgi_cache_glLightModelfv
void dgi_cache_glLightModelf(GLenum pname, GLfloat param);
#undef glLightModelf
#define glLightModelf dgi_cache_glLightModelf
void dgi_cache_glFogf(GLenum pname, GLfloat param);
#undef glFogf
#define glFogf dgi_cache_glFogf
void dgi_cache_glFogfv(GLenum pname, const GLfloat *params);
#undef glFogfv
#define glFogfv dgi_cache_glFogfv
#endif
/* A context switch leaves no cache in use until DMGL names the context. */
EGLBoolean dgi_cache_eglMakeCurrent(EGLDisplay dpy, EGLSurface draw, EGLSurface read, EGLContext ctx);
#undef eglMakeCurrent
#define eglMakeCurrent dgi_cache_eglMakeCurrent

#endif
