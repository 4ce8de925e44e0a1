/* The one place DMGL includes OpenGL ES and EGL headers. Both the ES 1.1 and
 * the ES 2/3 headers are visible: the fixed backend uses the former, the
 * shader backend the latter, core code only what both share. */
#ifndef DMGL_GL_H
#define DMGL_GL_H

#include <GLES3/gl3.h>
#include <GLES2/gl2ext.h>
#if defined(DMGL_HAVE_FIXED)
#include <GLES/gl.h>
#include <GLES/glext.h>
#endif
#include <EGL/egl.h>
#include <EGL/eglext.h>

#ifndef GL_HALF_FLOAT_OES
#define GL_HALF_FLOAT_OES 0x8D61
#endif
#ifndef GL_DEPTH24_STENCIL8_OES
#define GL_DEPTH24_STENCIL8_OES 0x88F0
#endif
#ifndef GL_DEPTH_COMPONENT24_OES
#define GL_DEPTH_COMPONENT24_OES 0x81A6
#endif
#ifndef GL_STENCIL_INDEX8_OES
#define GL_STENCIL_INDEX8_OES 0x8D48
#endif

/* With DMGL_GL_COUNT every GL name below this line is a counting wrapper
 * (core/gl_count.h): every GL call the library makes is counted. */
#include "core/gl_count_gen.h"

/* Every GL state setter, uniform setter, query of cached state and delete
 * that changes a binding goes through the context's state cache
 * (core/gl_cache.h) before it reaches the counting layer and GL. */
#if !defined(DGI_GL_CACHE_NO_REMAP) && !defined(DGI_GLC_NO_REMAP)
#include "core/gl_cache_remap.h"
#endif

#endif
