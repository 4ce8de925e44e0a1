/* The GL state cache (core/gl_cache.h): one function per cached GL name,
 * which compares with what the context's cache holds, sends the call only
 * when it changes something, and records the new value.
 * Over the ~700-line guideline (about 1,600 lines): it is one short wrapper
 * for each of the 113 GL names core/gl_cache_remap.h lists, and the
 * deferred state, its flush and the wrappers that flush share static
 * helpers that splitting would have to export. */
#define DGI_GL_CACHE_NO_REMAP 1
#include "core/gl_cache.h"
#include "core/gl.h"
#include "core/gl_feedback.h"
#include "core/internal.h"

#include <string.h>

_Thread_local dgi_gl_cache *dgi_gl_cache_current;
bool dgi_gl_cache_off;

void (*dgi_gl_cache_real_bind_framebuffer_oes)(unsigned, unsigned);
void (*dgi_gl_cache_real_bind_renderbuffer_oes)(unsigned, unsigned);
void (*dgi_gl_cache_real_delete_framebuffers_oes)(int, const unsigned *);
void (*dgi_gl_cache_real_delete_renderbuffers_oes)(int, const unsigned *);

/* ES 1.1 names the ES 2/3 headers lack (the cache is built the same either way). */
#define GLC_LIGHTING 0x0B50
#define GLC_LIGHT0 0x4000
#define GLC_FOG 0x0B60
#define GLC_ALPHA_TEST 0x0BC0
#define GLC_COLOR_MATERIAL 0x0B57
#define GLC_NORMALIZE 0x0BA1
#define GLC_RESCALE_NORMAL 0x803A
#define GLC_POINT_SPRITE 0x8861
#define GLC_CLIP_PLANE0 0x3000
#define GLC_POINT_SMOOTH 0x0B10
#define GLC_LINE_SMOOTH 0x0B20
#define GLC_MULTISAMPLE 0x809D
#define GLC_COLOR_LOGIC_OP 0x0BF2
#define GLC_SAMPLE_ALPHA_TO_ONE 0x809F
#define GLC_TEXTURE_GEN_STR 0x8D60
#define GLC_TEXTURE_EXTERNAL 0x8D65
#define GLC_VERTEX_ARRAY 0x8074
#define GLC_NORMAL_ARRAY 0x8075
#define GLC_COLOR_ARRAY 0x8076
#define GLC_TEXTURE_COORD_ARRAY 0x8078
#define GLC_POINT_SIZE_ARRAY 0x8B9C
#define GLC_MATRIX_MODE 0x0BA0
#define GLC_CLIENT_ACTIVE_TEXTURE 0x84E1
#define GLC_BLEND_SRC 0x0BE1
#define GLC_BLEND_DST 0x0BE0
#define GLC_SHADE_MODEL 0x0B54
#define GLC_CURRENT_COLOR 0x0B00
#define GLC_TEXTURE_BINDING_EXTERNAL 0x8D67

/* With no cache on this thread (or the cache off) every call is sent. */
static dgi_gl_cache *cur(void) { return dgi_gl_cache_off ? NULL : dgi_gl_cache_current; }

static void flush(dgi_gl_cache *c);

void dgi_gl_cache_reset(dgi_gl_cache *c) {
    /* what DMGL asked for and has not sent yet goes out first, as it would
     * have without the deferral (only to the GL context the cache is for) */
    if (c == dgi_gl_cache_current && !dgi_gl_cache_off) flush(c);
    dgi_glcache_uniform *uniforms = c->uniforms;
    int cap = c->uniform_cap;
    struct dgi_gl_feedback *feedback = c->feedback;
    memset(c, 0, sizeof *c);
    c->feedback = feedback;
    c->uniforms = uniforms;
    c->uniform_cap = cap;
    if (uniforms) memset(uniforms, 0, (size_t)cap * sizeof *uniforms);
    c->program = c->program_sent = c->active_unit = c->client_unit = c->matrix_mode = DGI_GLC_UNKNOWN;
    memset(c->caps_sent, -1, sizeof c->caps_sent);
    memset(c->client_caps_sent, -1, sizeof c->client_caps_sent);
    memset(c->attrib_enabled_sent, -1, sizeof c->attrib_enabled_sent);
    c->array_buffer = c->element_buffer = c->vertex_array = DGI_GLC_UNKNOWN;
    c->array_buffer_sent = c->element_buffer_sent = DGI_GLC_UNKNOWN;
    c->draw_fbo = c->read_fbo = c->renderbuffer = DGI_GLC_UNKNOWN;
    for (int u = 0; u < DGI_GLC_UNITS; ++u)
        for (int t = 0; t < DGI_GLC_TARGETS; ++t) c->texture[u][t] = DGI_GLC_UNKNOWN;
    memset(c->caps, -1, sizeof c->caps);
    memset(c->unit_caps, -1, sizeof c->unit_caps);
    memset(c->client_caps, -1, sizeof c->client_caps);
    memset(c->texcoord_array, -1, sizeof c->texcoord_array);
    for (int i = 0; i < DGI_GLC_ATTRIBS; ++i) {
        c->attrib[i].enabled = -1;
        c->attrib[i].divisor = DGI_GLC_UNKNOWN;
    }
}

void dgi_gl_cache_release(dgi_gl_cache *c) {
    if (dgi_gl_cache_current == c) dgi_gl_cache_current = NULL;
    dgi_free(c->uniforms);
    c->uniforms = NULL;
    c->uniform_cap = c->uniform_used = 0;
    dgi_gl_feedback_release(c);
}

/* The cache last in use and its GL context, kept through context switches
 * (only compared, never read through). */
static _Thread_local const dgi_gl_cache *t_last_cache;
static _Thread_local void *t_last_gl;

void dgi_gl_cache_use(dgi_gl_cache *c, void *gl) {
    if (t_last_cache != c && t_last_gl == gl && gl) dgi_gl_cache_reset(c);
    t_last_cache = c;
    t_last_gl = gl;
    dgi_gl_cache_current = c;
}

EGLBoolean dgi_cache_eglMakeCurrent(EGLDisplay dpy, EGLSurface draw, EGLSurface read, EGLContext ctx) {
    dgi_gl_cache_current = NULL;
    return eglMakeCurrent(dpy, draw, read, ctx);
}

/* ---- indices ---------------------------------------------------------- */

static int cap_index(GLenum cap) {
    switch (cap) {
    case GL_BLEND: return 0;
    case GL_DEPTH_TEST: return 1;
    case GL_CULL_FACE: return 2;
    case GL_STENCIL_TEST: return 3;
    case GL_SCISSOR_TEST: return 4;
    case GL_POLYGON_OFFSET_FILL: return 5;
    case GL_DITHER: return 6;
    case GL_SAMPLE_ALPHA_TO_COVERAGE: return 7;
    case GL_SAMPLE_COVERAGE: return 8;
    case GL_RASTERIZER_DISCARD: return 9;
    case GL_PRIMITIVE_RESTART_FIXED_INDEX: return 10;
    case GLC_LIGHTING: return 11;
    case GLC_FOG: return 12;
    case GLC_ALPHA_TEST: return 13;
    case GLC_COLOR_MATERIAL: return 14;
    case GLC_NORMALIZE: return 15;
    case GLC_RESCALE_NORMAL: return 16;
    case GLC_POINT_SPRITE: return 17;
    case GLC_POINT_SMOOTH: return 18;
    case GLC_LINE_SMOOTH: return 19;
    case GLC_MULTISAMPLE: return 20;
    case GLC_COLOR_LOGIC_OP: return 21;
    case GLC_SAMPLE_ALPHA_TO_ONE: return 22;
    default: break;
    }
    if (cap >= GLC_LIGHT0 && cap < GLC_LIGHT0 + 8) return 23 + (int)(cap - GLC_LIGHT0);
    if (cap >= GLC_CLIP_PLANE0 && cap < GLC_CLIP_PLANE0 + 6) return 31 + (int)(cap - GLC_CLIP_PLANE0);
    return -1;
}

/* cap_index's inverse, for the flush. */
static const GLenum k_caps[DGI_GLC_CAPS] = {
    GL_BLEND, GL_DEPTH_TEST, GL_CULL_FACE, GL_STENCIL_TEST, GL_SCISSOR_TEST, GL_POLYGON_OFFSET_FILL, GL_DITHER,
    GL_SAMPLE_ALPHA_TO_COVERAGE, GL_SAMPLE_COVERAGE, GL_RASTERIZER_DISCARD, GL_PRIMITIVE_RESTART_FIXED_INDEX,
    GLC_LIGHTING, GLC_FOG, GLC_ALPHA_TEST, GLC_COLOR_MATERIAL, GLC_NORMALIZE, GLC_RESCALE_NORMAL, GLC_POINT_SPRITE,
    GLC_POINT_SMOOTH, GLC_LINE_SMOOTH, GLC_MULTISAMPLE, GLC_COLOR_LOGIC_OP, GLC_SAMPLE_ALPHA_TO_ONE,
    GLC_LIGHT0, GLC_LIGHT0 + 1, GLC_LIGHT0 + 2, GLC_LIGHT0 + 3, GLC_LIGHT0 + 4, GLC_LIGHT0 + 5, GLC_LIGHT0 + 6,
    GLC_LIGHT0 + 7, GLC_CLIP_PLANE0, GLC_CLIP_PLANE0 + 1, GLC_CLIP_PLANE0 + 2, GLC_CLIP_PLANE0 + 3,
    GLC_CLIP_PLANE0 + 4, GLC_CLIP_PLANE0 + 5};

/* Enables that belong to the active texture unit (ES 1.1). */
static int unit_cap_index(GLenum cap) {
    switch (cap) {
    case GL_TEXTURE_2D: return 0;
    case GL_TEXTURE_CUBE_MAP: return 1;
    case GLC_TEXTURE_GEN_STR: return 2;
    default: return -1;
    }
}

static int client_cap_index(GLenum array) {
    switch (array) {
    case GLC_VERTEX_ARRAY: return 0;
    case GLC_NORMAL_ARRAY: return 1;
    case GLC_COLOR_ARRAY: return 2;
    case GLC_POINT_SIZE_ARRAY: return 3;
    default: return -1;
    }
}

static int target_index(GLenum target) {
    switch (target) {
    case GL_TEXTURE_2D: return 0;
    case GL_TEXTURE_CUBE_MAP: return 1;
    case GL_TEXTURE_3D: return 2;
    case GL_TEXTURE_2D_ARRAY: return 3;
    case GLC_TEXTURE_EXTERNAL: return 4;
    default: return -1;
    }
}

static int unit_of(const dgi_gl_cache *c) {
    if (c->active_unit == DGI_GLC_UNKNOWN) return -1;
    unsigned u = c->active_unit - GL_TEXTURE0;
    return u < DGI_GLC_UNITS ? (int)u : -1;
}

static int client_unit_of(const dgi_gl_cache *c) {
    if (c->client_unit == DGI_GLC_UNKNOWN) return -1;
    unsigned u = c->client_unit - GL_TEXTURE0;
    return u < DGI_GLC_UNITS ? (int)u : -1;
}

/* Small fixed-size state: sends when unknown or different, then records. */
static bool ints_same(dgi_glcache_ints *e, int n, const int32_t *v) {
    if (e->known && memcmp(e->v, v, (size_t)n * sizeof *v) == 0) return true;
    e->known = true;
    memcpy(e->v, v, (size_t)n * sizeof *v);
    return false;
}
static bool floats_same(dgi_glcache_vec4 *e, int n, const float *v) {
    if (e->known && memcmp(e->v, v, (size_t)n * sizeof *v) == 0) return true;
    e->known = true;
    memcpy(e->v, v, (size_t)n * sizeof *v);
    return false;
}
#define INTS_SAME(field, ...)                                                                 \
    (c && ints_same(&c->field, (int)(sizeof((int32_t[]){__VA_ARGS__}) / sizeof(int32_t)),    \
                    (int32_t[]){__VA_ARGS__}))
#define FLOATS_SAME(field, ...)                                                               \
    (c && floats_same(&c->field, (int)(sizeof((float[]){__VA_ARGS__}) / sizeof(float)),     \
                      (float[]){__VA_ARGS__}))

/* ---- bindings ---------------------------------------------------------- */

void dgi_cache_glUseProgram(GLuint program) {
    dgi_gl_cache *c = cur();
    if (!c) {
        glUseProgram(program);
        return;
    }
    c->program = program;
    if (program == c->program_sent) c->dirty &= ~(uint64_t)DGI_GLC_DIRTY_PROGRAM;
    else c->dirty |= DGI_GLC_DIRTY_PROGRAM;
}

/* Uniform uploads go to the program DMGL asked for. */
static void flush_program(dgi_gl_cache *c) {
    if (!c || !(c->dirty & DGI_GLC_DIRTY_PROGRAM)) return;
    c->dirty &= ~(uint64_t)DGI_GLC_DIRTY_PROGRAM;
    if (c->program == DGI_GLC_UNKNOWN) return;
    glUseProgram(c->program);
    c->program_sent = c->program;
}

void dgi_cache_glActiveTexture(GLenum texture) {
    dgi_gl_cache *c = cur();
    if (c && c->active_unit == texture) return;
    if (c) c->active_unit = texture;
    glActiveTexture(texture);
}

void dgi_cache_glBindTexture(GLenum target, GLuint texture) {
    dgi_gl_cache *c = cur();
    int u = c ? unit_of(c) : -1, t = target_index(target);
    if (u >= 0 && t >= 0) {
        if (c->texture[u][t] == texture) return;
        c->texture[u][t] = texture;
    }
    glBindTexture(target, texture);
}

static void vertex_array_state_unknown(dgi_gl_cache *c) {
    c->element_buffer = c->element_buffer_sent = DGI_GLC_UNKNOWN;
    c->dirty &= ~(uint64_t)DGI_GLC_DIRTY_ELEMENT_BUFFER;
    c->dirty_attribs = 0;
    for (int i = 0; i < DGI_GLC_ATTRIBS; ++i) {
        c->attrib[i].enabled = -1;
        c->attrib_enabled_sent[i] = -1;
        c->attrib[i].pointer_known = false;
        c->attrib[i].divisor = DGI_GLC_UNKNOWN;
    }
}

/* The array and element buffer bindings wait for what uses them: a draw,
 * a pointer, a buffer upload or map, a vertex-array switch. */
void dgi_cache_glBindBuffer(GLenum target, GLuint buffer) {
    dgi_gl_cache *c = cur();
    if (c && target == GL_ARRAY_BUFFER) {
        c->array_buffer = buffer;
        if (buffer == c->array_buffer_sent) c->dirty &= ~(uint64_t)DGI_GLC_DIRTY_ARRAY_BUFFER;
        else c->dirty |= DGI_GLC_DIRTY_ARRAY_BUFFER;
        return;
    }
    if (c && target == GL_ELEMENT_ARRAY_BUFFER) {
        c->element_buffer = buffer;
        if (buffer == c->element_buffer_sent) c->dirty &= ~(uint64_t)DGI_GLC_DIRTY_ELEMENT_BUFFER;
        else c->dirty |= DGI_GLC_DIRTY_ELEMENT_BUFFER;
        return;
    }
    glBindBuffer(target, buffer);
}

static void flush_buffers(dgi_gl_cache *c) {
    if (!c) return;
    if ((c->dirty & DGI_GLC_DIRTY_ARRAY_BUFFER) && c->array_buffer != DGI_GLC_UNKNOWN) {
        glBindBuffer(GL_ARRAY_BUFFER, c->array_buffer);
        c->array_buffer_sent = c->array_buffer;
    }
    if ((c->dirty & DGI_GLC_DIRTY_ELEMENT_BUFFER) && c->element_buffer != DGI_GLC_UNKNOWN) {
        glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, c->element_buffer);
        c->element_buffer_sent = c->element_buffer;
    }
    c->dirty &= ~(uint64_t)(DGI_GLC_DIRTY_ARRAY_BUFFER | DGI_GLC_DIRTY_ELEMENT_BUFFER);
}

/* Buffer uploads, maps and queries act on the bound buffers. */
static void before_buffer_use(void) { flush_buffers(cur()); }

void dgi_cache_glBufferData(GLenum target, GLsizeiptr size, const void *data, GLenum usage) {
    before_buffer_use();
    glBufferData(target, size, data, usage);
}
void dgi_cache_glBufferSubData(GLenum target, GLintptr offset, GLsizeiptr size, const void *data) {
    before_buffer_use();
    glBufferSubData(target, offset, size, data);
}
void *dgi_cache_glMapBufferRange(GLenum target, GLintptr offset, GLsizeiptr length, GLbitfield access) {
    before_buffer_use();
    return glMapBufferRange(target, offset, length, access);
}
GLboolean dgi_cache_glUnmapBuffer(GLenum target) {
    before_buffer_use();
    return glUnmapBuffer(target);
}
void dgi_cache_glFlushMappedBufferRange(GLenum target, GLintptr offset, GLsizeiptr length) {
    before_buffer_use();
    glFlushMappedBufferRange(target, offset, length);
}
void dgi_cache_glGetBufferParameteriv(GLenum target, GLenum pname, GLint *params) {
    before_buffer_use();
    glGetBufferParameteriv(target, pname, params);
}
void dgi_cache_glGetBufferPointerv(GLenum target, GLenum pname, void **params) {
    before_buffer_use();
    glGetBufferPointerv(target, pname, params);
}
void dgi_cache_glCopyBufferSubData(GLenum readTarget, GLenum writeTarget, GLintptr readOffset, GLintptr writeOffset,
                                   GLsizeiptr size) {
    before_buffer_use();
    glCopyBufferSubData(readTarget, writeTarget, readOffset, writeOffset, size);
}

/* On ES 1.1 the OES entry point, else the core one (both counted). */
static void bind_framebuffer(GLenum target, GLuint fbo, bool oes) {
    if (oes) dgi_gl_cache_real_bind_framebuffer_oes(target, fbo);
    else glBindFramebuffer(target, fbo);
}

static void cache_bind_framebuffer(GLenum target, GLuint fbo, bool oes) {
    dgi_gl_cache *c = cur();
    if (c) {
        bool draw = target == GL_FRAMEBUFFER || target == GL_DRAW_FRAMEBUFFER;
        bool read = target == GL_FRAMEBUFFER || target == GL_READ_FRAMEBUFFER;
        if ((!draw || c->draw_fbo == fbo) && (!read || c->read_fbo == fbo) && (draw || read)) return;
        if (draw) c->draw_fbo = fbo;
        if (read) c->read_fbo = fbo;
    }
    bind_framebuffer(target, fbo, oes);
}

void dgi_cache_glBindFramebuffer(GLenum target, GLuint framebuffer) { cache_bind_framebuffer(target, framebuffer, false); }
void dgi_gl_cache_glBindFramebufferOES(unsigned target, unsigned fbo) { cache_bind_framebuffer(target, fbo, true); }

static void cache_bind_renderbuffer(GLenum target, GLuint rb, bool oes) {
    dgi_gl_cache *c = cur();
    if (c && target == GL_RENDERBUFFER) {
        if (c->renderbuffer == rb) return;
        c->renderbuffer = rb;
    }
    if (oes) dgi_gl_cache_real_bind_renderbuffer_oes(target, rb);
    else glBindRenderbuffer(target, rb);
}

void dgi_cache_glBindRenderbuffer(GLenum target, GLuint renderbuffer) { cache_bind_renderbuffer(target, renderbuffer, false); }
void dgi_gl_cache_glBindRenderbufferOES(unsigned target, unsigned rb) { cache_bind_renderbuffer(target, rb, true); }

static void flush_attribs(dgi_gl_cache *c);
static void flush_buffers(dgi_gl_cache *c);

static void cache_bind_vertex_array(GLuint array) {
    dgi_gl_cache *c = cur();
    if (c) {
        if (c->vertex_array == array) return;
        flush_buffers(c); /* the pending element buffer and enables belong to the array bound now */
        flush_attribs(c);
        c->vertex_array = array;
        vertex_array_state_unknown(c);
    }
    glBindVertexArray(array);
}

void dgi_cache_glBindVertexArray(GLuint array) { cache_bind_vertex_array(array); }

/* ---- enables ----------------------------------------------------------- */

#define CAP_COLOR_MATERIAL 14

/* True when nothing is to be sent now: the cap is deferred (or set already). */
static bool enable_same(dgi_gl_cache *c, GLenum cap, signed char on) {
    if (!c) return false;
    int i = cap_index(cap);
    if (i == CAP_COLOR_MATERIAL) { /* sent at once: it changes what glMaterial and glColor do */
        if (c->caps[i] == on) return true;
        c->caps[i] = c->caps_sent[i] = on;
        c->dirty_caps &= ~(1ull << i);
        return false;
    }
    if (i >= 0) {
        c->caps[i] = on;
        if (c->caps_sent[i] == on) c->dirty_caps &= ~(1ull << i);
        else c->dirty_caps |= 1ull << i;
        return true;
    }
    i = unit_cap_index(cap);
    int u = unit_of(c);
    if (i >= 0 && u >= 0) {
        if (c->unit_caps[u][i] == on) return true;
        c->unit_caps[u][i] = on;
    }
    return false;
}

static void material_follows_colour(dgi_gl_cache *c);

void dgi_cache_glEnable(GLenum cap) {
    dgi_gl_cache *c = cur();
    if (enable_same(c, cap, 1)) return;
    glEnable(cap);
    if (c && cap == GLC_COLOR_MATERIAL) material_follows_colour(c);
}

void dgi_cache_glDisable(GLenum cap) {
    if (enable_same(cur(), cap, 0)) return;
    glDisable(cap);
}

static signed char *enable_entry(dgi_gl_cache *c, GLenum cap) {
    int i = cap_index(cap);
    if (i >= 0) return &c->caps[i];
    int u = unit_of(c);
    i = unit_cap_index(cap);
    if (i >= 0 && u >= 0) return &c->unit_caps[u][i];
    i = client_cap_index(cap);
    if (i >= 0) return &c->client_caps[i];
    u = client_unit_of(c);
    if (cap == GLC_TEXTURE_COORD_ARRAY && u >= 0) return &c->texcoord_array[u];
    return NULL;
}

GLboolean dgi_cache_glIsEnabled(GLenum cap) {
    dgi_gl_cache *c = cur();
    signed char *e = c ? enable_entry(c, cap) : NULL;
    if (e && *e >= 0) return (GLboolean)*e;
    GLboolean on = glIsEnabled(cap);
    if (e) *e = on ? 1 : 0;
    int i = cap_index(cap);
    if (c && i >= 0) c->caps_sent[i] = on ? 1 : 0;
    i = client_cap_index(cap);
    if (c && i >= 0) c->client_caps_sent[i] = on ? 1 : 0;
    return on;
}

/* ---- vertex attributes ------------------------------------------------- */

/* Attribute-array enables wait for the draw (or a vertex-array switch). */
static bool attrib_deferred(dgi_gl_cache *c, GLuint index, signed char on) {
    if (!c || index >= DGI_GLC_ATTRIBS) return false;
    c->attrib[index].enabled = on;
    if (c->attrib_enabled_sent[index] == on) c->dirty_attribs &= ~(1u << index);
    else c->dirty_attribs |= 1u << index;
    return true;
}

void dgi_cache_glEnableVertexAttribArray(GLuint index) {
    if (attrib_deferred(cur(), index, 1)) return;
    glEnableVertexAttribArray(index);
}

void dgi_cache_glDisableVertexAttribArray(GLuint index) {
    if (attrib_deferred(cur(), index, 0)) return;
    glDisableVertexAttribArray(index);
}

/* A pointer's state includes the array buffer bound when it is set. */
static bool pointer_same(dgi_gl_cache *c, dgi_glcache_attrib *a, GLint size, GLenum type, GLboolean normalized,
                         GLsizei stride, const void *pointer) {
    if (c->array_buffer == DGI_GLC_UNKNOWN) {
        a->pointer_known = false;
        return false;
    }
    if (a->pointer_known && a->buffer == c->array_buffer && a->size == size && a->type == (int32_t)type &&
        a->normalized == normalized && a->stride == stride && a->pointer == pointer)
        return true;
    a->pointer_known = true;
    a->buffer = c->array_buffer;
    a->size = size;
    a->type = (int32_t)type;
    a->normalized = normalized;
    a->stride = stride;
    a->pointer = pointer;
    return false;
}

void dgi_cache_glVertexAttribPointer(GLuint index, GLint size, GLenum type, GLboolean normalized, GLsizei stride,
                                     const void *pointer) {
    dgi_gl_cache *c = cur();
    if (c && index < DGI_GLC_ATTRIBS &&
        pointer_same(c, &c->attrib[index], size, type, normalized, stride, pointer))
        return;
    flush_buffers(c);
    glVertexAttribPointer(index, size, type, normalized, stride, pointer);
}

void dgi_cache_glVertexAttribDivisor(GLuint index, GLuint divisor) {
    dgi_gl_cache *c = cur();
    if (c && index < DGI_GLC_ATTRIBS) {
        if (c->attrib[index].divisor == divisor) return;
        c->attrib[index].divisor = divisor;
    }
    glVertexAttribDivisor(index, divisor);
}

/* ---- fixed-size state -------------------------------------------------- */

void dgi_cache_glViewport(GLint x, GLint y, GLsizei width, GLsizei height) {
    dgi_gl_cache *c = cur();
    if (INTS_SAME(viewport, x, y, width, height)) return;
    glViewport(x, y, width, height);
}

void dgi_cache_glScissor(GLint x, GLint y, GLsizei width, GLsizei height) {
    dgi_gl_cache *c = cur();
    if (INTS_SAME(scissor, x, y, width, height)) return;
    glScissor(x, y, width, height);
}

/* Deferred small state: records what is asked for and marks it dirty when
 * it differs from what was sent. */
static void defer_ints(dgi_gl_cache *c, dgi_glcache_ints *want, const dgi_glcache_ints *sent, uint64_t bit,
                       int n, const int32_t *v) {
    want->known = true;
    memcpy(want->v, v, (size_t)n * sizeof *v);
    if (sent->known && memcmp(sent->v, v, (size_t)n * sizeof *v) == 0) c->dirty &= ~bit;
    else c->dirty |= bit;
}

void dgi_cache_glBlendFunc(GLenum sfactor, GLenum dfactor) {
    dgi_gl_cache *c = cur();
    int32_t v[4] = {(int32_t)sfactor, (int32_t)dfactor, (int32_t)sfactor, (int32_t)dfactor};
    if (c) defer_ints(c, &c->blend_func, &c->blend_func_sent, DGI_GLC_DIRTY_BLEND_FUNC, 4, v);
    else glBlendFunc(sfactor, dfactor);
}

void dgi_cache_glBlendFuncSeparate(GLenum srgb, GLenum drgb, GLenum salpha, GLenum dalpha) {
    dgi_gl_cache *c = cur();
    int32_t v[4] = {(int32_t)srgb, (int32_t)drgb, (int32_t)salpha, (int32_t)dalpha};
    if (c) defer_ints(c, &c->blend_func, &c->blend_func_sent, DGI_GLC_DIRTY_BLEND_FUNC, 4, v);
    else glBlendFuncSeparate(srgb, drgb, salpha, dalpha);
}

void dgi_cache_glBlendEquation(GLenum mode) {
    dgi_gl_cache *c = cur();
    if (INTS_SAME(blend_eq, (int32_t)mode, (int32_t)mode)) return;
    glBlendEquation(mode);
}

void dgi_cache_glBlendEquationSeparate(GLenum rgb, GLenum alpha) {
    dgi_gl_cache *c = cur();
    if (INTS_SAME(blend_eq, (int32_t)rgb, (int32_t)alpha)) return;
    glBlendEquationSeparate(rgb, alpha);
}

void dgi_cache_glBlendColor(GLfloat r, GLfloat g, GLfloat b, GLfloat a) {
    dgi_gl_cache *c = cur();
    if (FLOATS_SAME(blend_color, r, g, b, a)) return;
    glBlendColor(r, g, b, a);
}

void dgi_cache_glDepthFunc(GLenum func) {
    dgi_gl_cache *c = cur();
    if (INTS_SAME(depth_func, (int32_t)func)) return;
    glDepthFunc(func);
}

void dgi_cache_glDepthMask(GLboolean flag) {
    dgi_gl_cache *c = cur();
    int32_t v[1] = {flag ? 1 : 0};
    if (c) defer_ints(c, &c->depth_mask, &c->depth_mask_sent, DGI_GLC_DIRTY_DEPTH_MASK, 1, v);
    else glDepthMask(flag);
}

/* ---- the flush: what the next draw, clear or blit needs ---------------- */

static void flush_attribs(dgi_gl_cache *c) {
    for (uint32_t m = c->dirty_attribs; m; m &= m - 1) {
        int i = __builtin_ctz(m);
        signed char on = c->attrib[i].enabled;
        if (on < 0) continue;
        if (on) glEnableVertexAttribArray((GLuint)i);
        else glDisableVertexAttribArray((GLuint)i);
        c->attrib_enabled_sent[i] = on;
    }
    c->dirty_attribs = 0;
}

static void flush_client_caps(dgi_gl_cache *c);

static void flush_caps(dgi_gl_cache *c, uint64_t which) {
    for (uint64_t m = c->dirty_caps & which; m; m &= m - 1) {
        int i = __builtin_ctzll(m);
        signed char on = c->caps[i];
        if (on < 0 || !k_caps[i]) continue;
        if (on) glEnable(k_caps[i]);
        else glDisable(k_caps[i]);
        c->caps_sent[i] = on;
    }
    c->dirty_caps &= ~which;
}

static void flush(dgi_gl_cache *c) {
    flush_program(c);
    flush_buffers(c);
    flush_caps(c, ~0ull);
    flush_attribs(c);
    if (c->dirty & DGI_GLC_DIRTY_DEPTH_MASK) {
        glDepthMask(c->depth_mask.v[0] ? GL_TRUE : GL_FALSE);
        c->depth_mask_sent = c->depth_mask;
    }
    if (c->dirty & DGI_GLC_DIRTY_BLEND_FUNC) {
        const int32_t *v = c->blend_func.v;
        if (v[0] == v[2] && v[1] == v[3]) glBlendFunc((GLenum)v[0], (GLenum)v[1]);
        else glBlendFuncSeparate((GLenum)v[0], (GLenum)v[1], (GLenum)v[2], (GLenum)v[3]);
        c->blend_func_sent = c->blend_func;
    }
    if (c->dirty & DGI_GLC_DIRTY_CLIENT_CAPS) flush_client_caps(c);
    c->dirty = 0;
}

static void before_draw(void) {
    dgi_gl_cache *c = cur();
    if (!c) return;
    flush(c);
    if (c->feedback) dgi_gl_feedback_check(c);
}

/* A clear needs the scissor test, rasteriser discard, dithering and the
 * depth mask (the colour and stencil masks are sent at once); a blit the
 * scissor test. The rest stays pending for the next draw. */
#define CAPS_FOR_CLEAR ((1ull << 4) | (1ull << 6) | (1ull << 9))
static void before_clear(void) {
    dgi_gl_cache *c = cur();
    if (!c) return;
    flush_caps(c, CAPS_FOR_CLEAR);
    if (c->dirty & DGI_GLC_DIRTY_DEPTH_MASK) {
        glDepthMask(c->depth_mask.v[0] ? GL_TRUE : GL_FALSE);
        c->depth_mask_sent = c->depth_mask;
        c->dirty &= ~(uint64_t)DGI_GLC_DIRTY_DEPTH_MASK;
    }
}
static void before_blit(void) {
    dgi_gl_cache *c = cur();
    if (c) flush_caps(c, 1ull << 4);
}

static void after_array_draw(void);

void dgi_cache_glDrawArrays(GLenum mode, GLint first, GLsizei count) {
    before_draw();
    glDrawArrays(mode, first, count);
    after_array_draw();
}
void dgi_cache_glDrawElements(GLenum mode, GLsizei count, GLenum type, const void *indices) {
    before_draw();
    glDrawElements(mode, count, type, indices);
    after_array_draw();
}
void dgi_cache_glDrawArraysInstanced(GLenum mode, GLint first, GLsizei count, GLsizei instancecount) {
    before_draw();
    glDrawArraysInstanced(mode, first, count, instancecount);
}
void dgi_cache_glDrawElementsInstanced(GLenum mode, GLsizei count, GLenum type, const void *indices,
                                       GLsizei instancecount) {
    before_draw();
    glDrawElementsInstanced(mode, count, type, indices, instancecount);
}
void dgi_cache_glDrawRangeElements(GLenum mode, GLuint start, GLuint end, GLsizei count, GLenum type,
                                   const void *indices) {
    before_draw();
    glDrawRangeElements(mode, start, end, count, type, indices);
}
void dgi_cache_glClear(GLbitfield mask) {
    before_clear();
    glClear(mask);
}
void dgi_cache_glClearBufferfv(GLenum buffer, GLint drawbuffer, const GLfloat *value) {
    before_clear();
    glClearBufferfv(buffer, drawbuffer, value);
}
void dgi_cache_glClearBufferiv(GLenum buffer, GLint drawbuffer, const GLint *value) {
    before_clear();
    glClearBufferiv(buffer, drawbuffer, value);
}
void dgi_cache_glClearBufferuiv(GLenum buffer, GLint drawbuffer, const GLuint *value) {
    before_clear();
    glClearBufferuiv(buffer, drawbuffer, value);
}
void dgi_cache_glClearBufferfi(GLenum buffer, GLint drawbuffer, GLfloat depth, GLint stencil) {
    before_clear();
    glClearBufferfi(buffer, drawbuffer, depth, stencil);
}
void dgi_cache_glBlitFramebuffer(GLint sx0, GLint sy0, GLint sx1, GLint sy1, GLint dx0, GLint dy0, GLint dx1,
                                 GLint dy1, GLbitfield mask, GLenum filter) {
    before_blit();
    glBlitFramebuffer(sx0, sy0, sx1, sy1, dx0, dy0, dx1, dy1, mask, filter);
}

void dgi_cache_glDepthRangef(GLfloat n, GLfloat f) {
    dgi_gl_cache *c = cur();
    if (FLOATS_SAME(depth_range, n, f)) return;
    glDepthRangef(n, f);
}

void dgi_cache_glColorMask(GLboolean r, GLboolean g, GLboolean b, GLboolean a) {
    dgi_gl_cache *c = cur();
    if (INTS_SAME(color_mask, r ? 1 : 0, g ? 1 : 0, b ? 1 : 0, a ? 1 : 0)) return;
    glColorMask(r, g, b, a);
}

/* Stencil state is kept per face (0 front, 1 back). */
static bool stencil_same(dgi_gl_cache *c, dgi_glcache_ints *faces, GLenum face, int n, const int32_t *v) {
    if (!c) return false;
    bool front = face == GL_FRONT || face == GL_FRONT_AND_BACK, back = face == GL_BACK || face == GL_FRONT_AND_BACK;
    if (!front && !back) return false;
    bool same = (!front || (faces[0].known && memcmp(faces[0].v, v, (size_t)n * 4) == 0)) &&
                (!back || (faces[1].known && memcmp(faces[1].v, v, (size_t)n * 4) == 0));
    for (int f = 0; f < 2; ++f)
        if (f == 0 ? front : back) {
            faces[f].known = true;
            memcpy(faces[f].v, v, (size_t)n * 4);
        }
    return same;
}

void dgi_cache_glStencilFunc(GLenum func, GLint ref, GLuint mask) {
    dgi_gl_cache *c = cur();
    int32_t v[3] = {(int32_t)func, ref, (int32_t)mask};
    if (c && stencil_same(c, c->stencil_func, GL_FRONT_AND_BACK, 3, v)) return;
    glStencilFunc(func, ref, mask);
}

void dgi_cache_glStencilFuncSeparate(GLenum face, GLenum func, GLint ref, GLuint mask) {
    dgi_gl_cache *c = cur();
    int32_t v[3] = {(int32_t)func, ref, (int32_t)mask};
    if (c && stencil_same(c, c->stencil_func, face, 3, v)) return;
    glStencilFuncSeparate(face, func, ref, mask);
}

void dgi_cache_glStencilOp(GLenum fail, GLenum zfail, GLenum zpass) {
    dgi_gl_cache *c = cur();
    int32_t v[3] = {(int32_t)fail, (int32_t)zfail, (int32_t)zpass};
    if (c && stencil_same(c, c->stencil_op, GL_FRONT_AND_BACK, 3, v)) return;
    glStencilOp(fail, zfail, zpass);
}

void dgi_cache_glStencilOpSeparate(GLenum face, GLenum sfail, GLenum dpfail, GLenum dppass) {
    dgi_gl_cache *c = cur();
    int32_t v[3] = {(int32_t)sfail, (int32_t)dpfail, (int32_t)dppass};
    if (c && stencil_same(c, c->stencil_op, face, 3, v)) return;
    glStencilOpSeparate(face, sfail, dpfail, dppass);
}

void dgi_cache_glStencilMask(GLuint mask) {
    dgi_gl_cache *c = cur();
    int32_t v[1] = {(int32_t)mask};
    if (c && stencil_same(c, c->stencil_mask, GL_FRONT_AND_BACK, 1, v)) return;
    glStencilMask(mask);
}

void dgi_cache_glStencilMaskSeparate(GLenum face, GLuint mask) {
    dgi_gl_cache *c = cur();
    int32_t v[1] = {(int32_t)mask};
    if (c && stencil_same(c, c->stencil_mask, face, 1, v)) return;
    glStencilMaskSeparate(face, mask);
}

void dgi_cache_glCullFace(GLenum mode) {
    dgi_gl_cache *c = cur();
    if (INTS_SAME(cull_face, (int32_t)mode)) return;
    glCullFace(mode);
}

void dgi_cache_glFrontFace(GLenum mode) {
    dgi_gl_cache *c = cur();
    if (INTS_SAME(front_face, (int32_t)mode)) return;
    glFrontFace(mode);
}

void dgi_cache_glClearColor(GLfloat r, GLfloat g, GLfloat b, GLfloat a) {
    dgi_gl_cache *c = cur();
    if (FLOATS_SAME(clear_color, r, g, b, a)) return;
    glClearColor(r, g, b, a);
}

void dgi_cache_glClearDepthf(GLfloat d) {
    dgi_gl_cache *c = cur();
    if (FLOATS_SAME(clear_depth, d)) return;
    glClearDepthf(d);
}

void dgi_cache_glClearStencil(GLint s) {
    dgi_gl_cache *c = cur();
    if (INTS_SAME(clear_stencil, s)) return;
    glClearStencil(s);
}

void dgi_cache_glPolygonOffset(GLfloat factor, GLfloat units) {
    dgi_gl_cache *c = cur();
    if (FLOATS_SAME(polygon_offset, factor, units)) return;
    glPolygonOffset(factor, units);
}

void dgi_cache_glLineWidth(GLfloat width) {
    dgi_gl_cache *c = cur();
    if (FLOATS_SAME(line_width, width)) return;
    glLineWidth(width);
}

void dgi_cache_glPixelStorei(GLenum pname, GLint param) {
    dgi_gl_cache *c = cur();
    if (c && pname == GL_PACK_ALIGNMENT && INTS_SAME(pack_alignment, param)) return;
    if (c && pname == GL_UNPACK_ALIGNMENT && INTS_SAME(unpack_alignment, param)) return;
    glPixelStorei(pname, param);
}

/* ---- queries ----------------------------------------------------------- */

static bool copy_ints(const dgi_glcache_ints *e, int n, GLint *out) {
    if (!e->known) return false;
    for (int i = 0; i < n; ++i) out[i] = e->v[i];
    return true;
}

static bool copy_name(uint32_t v, GLint *out) {
    if (v == DGI_GLC_UNKNOWN) return false;
    *out = (GLint)v;
    return true;
}

/* The cached answer to glGetIntegerv(pname), false when not cached. */
static bool cached_integer(dgi_gl_cache *c, GLenum pname, GLint *out) {
    int u = unit_of(c);
    switch (pname) {
    case GL_CURRENT_PROGRAM: return copy_name(c->program, out);
    case GL_ACTIVE_TEXTURE: return copy_name(c->active_unit, out);
    case GLC_CLIENT_ACTIVE_TEXTURE: return copy_name(c->client_unit, out);
    case GLC_MATRIX_MODE: return copy_name(c->matrix_mode, out);
    case GL_TEXTURE_BINDING_2D: return u >= 0 && copy_name(c->texture[u][0], out);
    case GL_TEXTURE_BINDING_CUBE_MAP: return u >= 0 && copy_name(c->texture[u][1], out);
    case GL_TEXTURE_BINDING_3D: return u >= 0 && copy_name(c->texture[u][2], out);
    case GL_TEXTURE_BINDING_2D_ARRAY: return u >= 0 && copy_name(c->texture[u][3], out);
    case GLC_TEXTURE_BINDING_EXTERNAL: return u >= 0 && copy_name(c->texture[u][4], out);
    case GL_ARRAY_BUFFER_BINDING: return copy_name(c->array_buffer, out);
    case GL_ELEMENT_ARRAY_BUFFER_BINDING: return copy_name(c->element_buffer, out);
    case GL_VERTEX_ARRAY_BINDING: return copy_name(c->vertex_array, out);
    case GL_FRAMEBUFFER_BINDING: return copy_name(c->draw_fbo, out);
    case GL_READ_FRAMEBUFFER_BINDING: return copy_name(c->read_fbo, out);
    case GL_RENDERBUFFER_BINDING: return copy_name(c->renderbuffer, out);
    case GL_VIEWPORT: return copy_ints(&c->viewport, 4, out);
    case GL_SCISSOR_BOX: return copy_ints(&c->scissor, 4, out);
    case GL_DEPTH_FUNC: return copy_ints(&c->depth_func, 1, out);
    case GL_CULL_FACE_MODE: return copy_ints(&c->cull_face, 1, out);
    case GL_FRONT_FACE: return copy_ints(&c->front_face, 1, out);
    case GL_BLEND_SRC_RGB:
    case GLC_BLEND_SRC: return c->blend_func.known && (*out = c->blend_func.v[0], true);
    case GL_BLEND_DST_RGB:
    case GLC_BLEND_DST: return c->blend_func.known && (*out = c->blend_func.v[1], true);
    case GL_BLEND_SRC_ALPHA: return c->blend_func.known && (*out = c->blend_func.v[2], true);
    case GL_BLEND_DST_ALPHA: return c->blend_func.known && (*out = c->blend_func.v[3], true);
    case GL_BLEND_EQUATION_RGB: return c->blend_eq.known && (*out = c->blend_eq.v[0], true);
    case GL_BLEND_EQUATION_ALPHA: return c->blend_eq.known && (*out = c->blend_eq.v[1], true);
    case GL_STENCIL_FUNC: return c->stencil_func[0].known && (*out = c->stencil_func[0].v[0], true);
    case GL_STENCIL_REF: return c->stencil_func[0].known && (*out = c->stencil_func[0].v[1], true);
    case GL_STENCIL_VALUE_MASK: return c->stencil_func[0].known && (*out = c->stencil_func[0].v[2], true);
    case GL_STENCIL_FAIL: return c->stencil_op[0].known && (*out = c->stencil_op[0].v[0], true);
    case GL_STENCIL_PASS_DEPTH_FAIL: return c->stencil_op[0].known && (*out = c->stencil_op[0].v[1], true);
    case GL_STENCIL_PASS_DEPTH_PASS: return c->stencil_op[0].known && (*out = c->stencil_op[0].v[2], true);
    case GL_STENCIL_WRITEMASK: return c->stencil_mask[0].known && (*out = c->stencil_mask[0].v[0], true);
    case GL_PACK_ALIGNMENT: return copy_ints(&c->pack_alignment, 1, out);
    case GL_UNPACK_ALIGNMENT: return copy_ints(&c->unpack_alignment, 1, out);
    case GLC_SHADE_MODEL: return copy_ints(&c->shade_model, 1, out);
    default: return false;
    }
}

/* An unknown entry the query just read from GL is kept. */
static void learn_integer(dgi_gl_cache *c, GLenum pname, const GLint *v) {
    switch (pname) {
    case GL_CURRENT_PROGRAM: c->program = (uint32_t)v[0]; break;
    case GL_ACTIVE_TEXTURE: c->active_unit = (uint32_t)v[0]; break;
    case GL_ARRAY_BUFFER_BINDING: c->array_buffer = c->array_buffer_sent = (uint32_t)v[0]; break;
    case GL_FRAMEBUFFER_BINDING: c->draw_fbo = (uint32_t)v[0]; break;
    case GL_READ_FRAMEBUFFER_BINDING: c->read_fbo = (uint32_t)v[0]; break;
    case GL_VIEWPORT: ints_same(&c->viewport, 4, v); break;
    case GL_SCISSOR_BOX: ints_same(&c->scissor, 4, v); break;
    case GL_DEPTH_FUNC: ints_same(&c->depth_func, 1, v); break;
    default: break;
    }
}

/* ---- stencil bits per framebuffer name ---------------------------------- */

static dgi_glcache_fbo_stencil *fbo_stencil_of(dgi_gl_cache *c, uint32_t fbo) {
    for (int i = 0; i < DGI_GLC_FBO_STENCIL; ++i)
        if (c->fbo_stencil[i].known && c->fbo_stencil[i].fbo == fbo) return &c->fbo_stencil[i];
    return NULL;
}

void dgi_cache_glGetIntegerv(GLenum pname, GLint *data) {
    dgi_gl_cache *c = cur();
    if (c && pname == GL_STENCIL_BITS && c->draw_fbo != DGI_GLC_UNKNOWN) {
        const dgi_glcache_fbo_stencil *e = fbo_stencil_of(c, c->draw_fbo);
        if (e) {
            *data = e->bits;
            return;
        }
        glGetIntegerv(pname, data);
        dgi_glcache_fbo_stencil *n = &c->fbo_stencil[c->fbo_stencil_next];
        c->fbo_stencil_next = (c->fbo_stencil_next + 1) % DGI_GLC_FBO_STENCIL;
        n->known = true;
        n->fbo = c->draw_fbo;
        n->bits = *data;
        return;
    }
    if (c && cached_integer(c, pname, data)) return;
    glGetIntegerv(pname, data);
    if (c) learn_integer(c, pname, data);
}

/* ---- texture parameters per texture name -------------------------------- */

static int texparam_index(GLenum pname) {
    switch (pname) {
    case GL_TEXTURE_MIN_FILTER: return 0;
    case GL_TEXTURE_MAG_FILTER: return 1;
    case GL_TEXTURE_WRAP_S: return 2;
    case GL_TEXTURE_WRAP_T: return 3;
    default: return -1;
    }
}

/* The name bound to target on the active unit, DGI_GLC_UNKNOWN when the
 * cache does not know it. */
static uint32_t bound_texture(const dgi_gl_cache *c, GLenum target) {
    int u = unit_of(c), t = target_index(target);
    return u < 0 || t < 0 ? DGI_GLC_UNKNOWN : c->texture[u][t];
}

/* The slot of texture `name` (not 0), added when `add`; NULL when absent. */
static dgi_glcache_texparam *texparam_slot(dgi_gl_cache *c, uint32_t name, bool add) {
    unsigned h = (name * 2654435761u) & (DGI_GLC_TEXPARAMS - 1);
    for (unsigned i = 0; i < DGI_GLC_TEXPARAMS; ++i) {
        dgi_glcache_texparam *e = &c->texparams[(h + i) & (DGI_GLC_TEXPARAMS - 1)];
        if (e->name == name) return e;
        if (e->name == 0) {
            if (!add) return NULL;
            e->name = name;
            e->known = 0;
            return e;
        }
    }
    if (!add) return NULL;
    memset(c->texparams, 0, sizeof c->texparams); /* full: start again */
    c->texparams[h].name = name;
    return &c->texparams[h];
}

static void record_texparam(GLenum target, GLenum pname, GLint value) {
    dgi_gl_cache *c = cur();
    int k = texparam_index(pname);
    if (!c || k < 0) return;
    uint32_t name = bound_texture(c, target);
    if (name == DGI_GLC_UNKNOWN) {
        memset(c->texparams, 0, sizeof c->texparams); /* some texture changed: none known */
        return;
    }
    if (name == 0) return;
    dgi_glcache_texparam *e = texparam_slot(c, name, true);
    e->v[k] = value;
    e->known |= (uint8_t)(1u << k);
}

void dgi_cache_glTexParameteri(GLenum target, GLenum pname, GLint param) {
    record_texparam(target, pname, param);
    glTexParameteri(target, pname, param);
}

void dgi_cache_glTexParameterf(GLenum target, GLenum pname, GLfloat param) {
    record_texparam(target, pname, (GLint)param); /* the cached parameters are enums */
    glTexParameterf(target, pname, param);
}

void dgi_cache_glGetTexParameteriv(GLenum target, GLenum pname, GLint *params) {
    dgi_gl_cache *c = cur();
    int k = texparam_index(pname);
    uint32_t name = c && k >= 0 ? bound_texture(c, target) : DGI_GLC_UNKNOWN;
    bool cacheable = name != DGI_GLC_UNKNOWN && name != 0;
    if (cacheable) {
        const dgi_glcache_texparam *e = texparam_slot(c, name, false);
        if (e && (e->known & (1u << k))) {
            *params = e->v[k];
            return;
        }
    }
    glGetTexParameteriv(target, pname, params);
    if (cacheable) {
        dgi_glcache_texparam *e = texparam_slot(c, name, true);
        e->v[k] = *params;
        e->known |= (uint8_t)(1u << k);
    }
}

static bool copy_floats(const dgi_glcache_vec4 *e, int n, GLfloat *out) {
    if (!e->known) return false;
    memcpy(out, e->v, (size_t)n * sizeof *out);
    return true;
}

void dgi_cache_glGetFloatv(GLenum pname, GLfloat *data) {
    dgi_gl_cache *c = cur();
    if (c) {
        bool hit = false;
        switch (pname) {
        case GL_COLOR_CLEAR_VALUE: hit = copy_floats(&c->clear_color, 4, data); break;
        case GL_DEPTH_CLEAR_VALUE: hit = copy_floats(&c->clear_depth, 1, data); break;
        case GL_BLEND_COLOR: hit = copy_floats(&c->blend_color, 4, data); break;
        case GL_DEPTH_RANGE: hit = copy_floats(&c->depth_range, 2, data); break;
        case GL_POLYGON_OFFSET_FACTOR: hit = c->polygon_offset.known && (data[0] = c->polygon_offset.v[0], true); break;
        case GL_POLYGON_OFFSET_UNITS: hit = c->polygon_offset.known && (data[0] = c->polygon_offset.v[1], true); break;
        case GL_LINE_WIDTH: hit = copy_floats(&c->line_width, 1, data); break;
        case GLC_CURRENT_COLOR: hit = copy_floats(&c->color, 4, data); break;
        default: break;
        }
        if (hit) return;
    }
    glGetFloatv(pname, data);
    if (c && pname == GL_COLOR_CLEAR_VALUE) floats_same(&c->clear_color, 4, data);
}

void dgi_cache_glGetBooleanv(GLenum pname, GLboolean *data) {
    dgi_gl_cache *c = cur();
    if (c && pname == GL_DEPTH_WRITEMASK && c->depth_mask.known) {
        data[0] = (GLboolean)c->depth_mask.v[0];
        return;
    }
    if (c && pname == GL_COLOR_WRITEMASK && c->color_mask.known) {
        for (int i = 0; i < 4; ++i) data[i] = (GLboolean)c->color_mask.v[i];
        return;
    }
    glGetBooleanv(pname, data);
}

/* ---- deletes: GL unbinds a deleted object from the current context ----- */

void dgi_cache_glDeleteTextures(GLsizei n, const GLuint *textures) {
    dgi_gl_cache *c = cur();
    for (GLsizei i = 0; c && i < n; ++i) {
        if (!textures[i]) continue;
        for (int u = 0; u < DGI_GLC_UNITS; ++u)
            for (int t = 0; t < DGI_GLC_TARGETS; ++t)
                if (c->texture[u][t] == textures[i]) c->texture[u][t] = 0;
        dgi_glcache_texparam *e = texparam_slot(c, textures[i], false);
        if (e) e->known = 0; /* a new texture of that name starts at GL's defaults */
    }
    glDeleteTextures(n, textures);
}

static void forget_buffer(dgi_gl_cache *c, GLuint b) {
    if (c->array_buffer == b) c->array_buffer = 0;
    if (c->array_buffer_sent == b) c->array_buffer_sent = 0;
    if (c->element_buffer == b) c->element_buffer = 0;
    if (c->element_buffer_sent == b) c->element_buffer_sent = 0;
    if (c->array_buffer != c->array_buffer_sent) c->dirty |= DGI_GLC_DIRTY_ARRAY_BUFFER;
    else c->dirty &= ~(uint64_t)DGI_GLC_DIRTY_ARRAY_BUFFER;
    if (c->element_buffer != c->element_buffer_sent) c->dirty |= DGI_GLC_DIRTY_ELEMENT_BUFFER;
    else c->dirty &= ~(uint64_t)DGI_GLC_DIRTY_ELEMENT_BUFFER;
    for (int i = 0; i < DGI_GLC_ATTRIBS; ++i)
        if (c->attrib[i].buffer == b) c->attrib[i].pointer_known = false;
    for (int i = 0; i < DGI_GLC_CLIENT_POINTERS; ++i)
        if (c->client_pointer[i].buffer == b) c->client_pointer[i].pointer_known = false;
}

void dgi_cache_glDeleteBuffers(GLsizei n, const GLuint *buffers) {
    dgi_gl_cache *c = cur();
    for (GLsizei i = 0; c && i < n; ++i)
        if (buffers[i]) forget_buffer(c, buffers[i]);
    glDeleteBuffers(n, buffers);
}

static void forget_framebuffers(GLsizei n, const GLuint *fbos) {
    dgi_gl_cache *c = cur();
    for (GLsizei i = 0; c && i < n; ++i) {
        if (!fbos[i]) continue;
        if (c->draw_fbo == fbos[i]) c->draw_fbo = 0;
        if (c->read_fbo == fbos[i]) c->read_fbo = 0;
        for (int k = 0; k < DGI_GLC_FBO_STENCIL; ++k)
            if (c->fbo_stencil[k].fbo == fbos[i]) c->fbo_stencil[k].known = false;
    }
}

void dgi_cache_glDeleteFramebuffers(GLsizei n, const GLuint *framebuffers) {
    forget_framebuffers(n, framebuffers);
    glDeleteFramebuffers(n, framebuffers);
}

void dgi_gl_cache_glDeleteFramebuffersOES(int n, const unsigned *fbos) {
    forget_framebuffers(n, fbos);
    dgi_gl_cache_real_delete_framebuffers_oes(n, fbos);
}

static void forget_renderbuffers(GLsizei n, const GLuint *rbs) {
    dgi_gl_cache *c = cur();
    for (GLsizei i = 0; c && i < n; ++i)
        if (rbs[i] && c->renderbuffer == rbs[i]) c->renderbuffer = 0;
}

void dgi_cache_glDeleteRenderbuffers(GLsizei n, const GLuint *renderbuffers) {
    forget_renderbuffers(n, renderbuffers);
    glDeleteRenderbuffers(n, renderbuffers);
}

void dgi_gl_cache_glDeleteRenderbuffersOES(int n, const unsigned *rbs) {
    forget_renderbuffers(n, rbs);
    dgi_gl_cache_real_delete_renderbuffers_oes(n, rbs);
}

static void forget_vertex_arrays(GLsizei n, const GLuint *arrays) {
    dgi_gl_cache *c = cur();
    for (GLsizei i = 0; c && i < n; ++i)
        if (arrays[i] && c->vertex_array == arrays[i]) {
            c->vertex_array = 0;
            vertex_array_state_unknown(c);
        }
}

void dgi_cache_glDeleteVertexArrays(GLsizei n, const GLuint *arrays) {
    forget_vertex_arrays(n, arrays);
    glDeleteVertexArrays(n, arrays);
}

/* ---- uniforms ---------------------------------------------------------- */

static uint32_t uniform_hash(uint32_t program, int32_t location) {
    uint32_t h = program * 0x9e3779b1u ^ (uint32_t)location * 0x85ebca6bu;
    return h ^ (h >> 15);
}

static dgi_glcache_uniform *uniform_find(dgi_gl_cache *c, uint32_t program, int32_t location) {
    uint32_t mask = (uint32_t)c->uniform_cap - 1;
    for (uint32_t i = uniform_hash(program, location) & mask;; i = (i + 1) & mask) {
        dgi_glcache_uniform *e = &c->uniforms[i];
        if (e->program == 0 || (e->program == program && e->location == location)) return e;
    }
}

/* Grows the table to twice its size (or its first 256 slots); false out of memory. */
static bool uniform_grow(dgi_gl_cache *c) {
    int cap = c->uniform_cap ? 2 * c->uniform_cap : 256;
    dgi_glcache_uniform *old = c->uniforms, *fresh = dgi_calloc((size_t)cap, sizeof *fresh);
    if (!fresh) return false;
    int old_cap = c->uniform_cap;
    c->uniforms = fresh;
    c->uniform_cap = cap;
    for (int i = 0; i < old_cap; ++i)
        if (old[i].program) *uniform_find(c, old[i].program, old[i].location) = old[i];
    dgi_free(old);
    return true;
}

/* True when the current program's uniform at location holds these bytes
 * already; otherwise records them (when they fit) and returns false. */
static bool uniform_same(dgi_gl_cache *c, GLint location, const void *value, size_t bytes) {
    if (!c || c->program == DGI_GLC_UNKNOWN || c->program == 0) return false;
    if (bytes > sizeof c->uniforms[0].value) return false;
    if (c->uniform_used * 2 >= c->uniform_cap && !uniform_grow(c)) return false;
    dgi_glcache_uniform *e = uniform_find(c, c->program, location);
    if (e->program && e->bytes == bytes && memcmp(e->value, value, bytes) == 0) return true;
    if (!e->program) c->uniform_used++;
    e->program = c->program;
    e->location = location;
    e->bytes = (uint32_t)bytes;
    memcpy(e->value, value, bytes);
    return false;
}

/* Link and delete drop the program's values (rebuilding the table). */
static void forget_program_uniforms(GLuint program) {
    dgi_gl_cache *c = cur();
    if (!c || !c->uniform_used) return;
    int cap = c->uniform_cap, kept = 0;
    dgi_glcache_uniform *all = c->uniforms, *fresh = dgi_calloc((size_t)cap, sizeof *fresh);
    if (!fresh) { /* out of memory: forget every program's values */
        memset(all, 0, (size_t)cap * sizeof *all);
        c->uniform_used = 0;
        return;
    }
    c->uniforms = fresh;
    for (int i = 0; i < cap; ++i)
        if (all[i].program && all[i].program != program) {
            *uniform_find(c, all[i].program, all[i].location) = all[i];
            kept++;
        }
    c->uniform_used = kept;
    dgi_free(all);
}

void dgi_cache_glDeleteProgram(GLuint program) {
    if (program) forget_program_uniforms(program);
    dgi_gl_feedback_forget(cur(), program);
    glDeleteProgram(program);
}

void dgi_cache_glLinkProgram(GLuint program) {
    forget_program_uniforms(program);
    dgi_gl_feedback_forget(cur(), program);
    glLinkProgram(program);
}

/* Location -1 sets nothing; otherwise the value is compared by bytes. */
#define UNIFORM_SCALARS(type, call, ...)                                                \
    do {                                                                                      \
        if (location == -1) return;                                                           \
        type v_[] = {__VA_ARGS__};                                                            \
        if (uniform_same(cur(), location, v_, sizeof v_)) return;                             \
        flush_program(cur());                                                                 \
        call;                                                                                 \
    } while (0)

void dgi_cache_glUniform1f(GLint location, GLfloat v0) {
    UNIFORM_SCALARS(GLfloat, glUniform1f(location, v0), v0);
}
void dgi_cache_glUniform2f(GLint location, GLfloat v0, GLfloat v1) {
    UNIFORM_SCALARS(GLfloat, glUniform2f(location, v0, v1), v0, v1);
}
void dgi_cache_glUniform3f(GLint location, GLfloat v0, GLfloat v1, GLfloat v2) {
    UNIFORM_SCALARS(GLfloat, glUniform3f(location, v0, v1, v2), v0, v1, v2);
}
void dgi_cache_glUniform4f(GLint location, GLfloat v0, GLfloat v1, GLfloat v2, GLfloat v3) {
    UNIFORM_SCALARS(GLfloat, glUniform4f(location, v0, v1, v2, v3), v0, v1, v2, v3);
}
void dgi_cache_glUniform1i(GLint location, GLint v0) {
    UNIFORM_SCALARS(GLint, glUniform1i(location, v0), v0);
}
void dgi_cache_glUniform2i(GLint location, GLint v0, GLint v1) {
    UNIFORM_SCALARS(GLint, glUniform2i(location, v0, v1), v0, v1);
}
void dgi_cache_glUniform3i(GLint location, GLint v0, GLint v1, GLint v2) {
    UNIFORM_SCALARS(GLint, glUniform3i(location, v0, v1, v2), v0, v1, v2);
}
void dgi_cache_glUniform4i(GLint location, GLint v0, GLint v1, GLint v2, GLint v3) {
    UNIFORM_SCALARS(GLint, glUniform4i(location, v0, v1, v2, v3), v0, v1, v2, v3);
}

#define UNIFORM_VECTOR(components, call)                                                       \
    do {                                                                                      \
        if (location == -1) return;                                                           \
        if (count > 0 && value &&                                                             \
            uniform_same(cur(), location, value, (size_t)count * (components) * 4))           \
            return;                                                                           \
        flush_program(cur());                                                                 \
        call;                                                                                 \
    } while (0)

void dgi_cache_glUniform1fv(GLint location, GLsizei count, const GLfloat *value) {
    UNIFORM_VECTOR(1, glUniform1fv(location, count, value));
}
void dgi_cache_glUniform2fv(GLint location, GLsizei count, const GLfloat *value) {
    UNIFORM_VECTOR(2, glUniform2fv(location, count, value));
}
void dgi_cache_glUniform3fv(GLint location, GLsizei count, const GLfloat *value) {
    UNIFORM_VECTOR(3, glUniform3fv(location, count, value));
}
void dgi_cache_glUniform4fv(GLint location, GLsizei count, const GLfloat *value) {
    UNIFORM_VECTOR(4, glUniform4fv(location, count, value));
}
void dgi_cache_glUniform1iv(GLint location, GLsizei count, const GLint *value) {
    UNIFORM_VECTOR(1, glUniform1iv(location, count, value));
}
void dgi_cache_glUniform2iv(GLint location, GLsizei count, const GLint *value) {
    UNIFORM_VECTOR(2, glUniform2iv(location, count, value));
}
void dgi_cache_glUniform3iv(GLint location, GLsizei count, const GLint *value) {
    UNIFORM_VECTOR(3, glUniform3iv(location, count, value));
}
void dgi_cache_glUniform4iv(GLint location, GLsizei count, const GLint *value) {
    UNIFORM_VECTOR(4, glUniform4iv(location, count, value));
}
/* A transposed upload (ES 3 only) is sent every time, uncached. */
void dgi_cache_glUniformMatrix2fv(GLint location, GLsizei count, GLboolean transpose, const GLfloat *value) {
    if (transpose) {
        flush_program(cur());
        glUniformMatrix2fv(location, count, transpose, value);
        return;
    }
    UNIFORM_VECTOR(4, glUniformMatrix2fv(location, count, transpose, value));
}
void dgi_cache_glUniformMatrix3fv(GLint location, GLsizei count, GLboolean transpose, const GLfloat *value) {
    if (transpose) {
        flush_program(cur());
        glUniformMatrix3fv(location, count, transpose, value);
        return;
    }
    UNIFORM_VECTOR(9, glUniformMatrix3fv(location, count, transpose, value));
}
void dgi_cache_glUniformMatrix4fv(GLint location, GLsizei count, GLboolean transpose, const GLfloat *value) {
    if (transpose) {
        flush_program(cur());
        glUniformMatrix4fv(location, count, transpose, value);
        return;
    }
    UNIFORM_VECTOR(16, glUniformMatrix4fv(location, count, transpose, value));
}

/* ---- ES 1.1 fixed-function state -------------------------------------- */
#if defined(DMGL_HAVE_FIXED)

void dgi_cache_glMatrixMode(GLenum mode) {
    dgi_gl_cache *c = cur();
    if (c && c->matrix_mode == mode) return;
    if (c) c->matrix_mode = mode;
    glMatrixMode(mode);
}

void dgi_cache_glClientActiveTexture(GLenum texture) {
    dgi_gl_cache *c = cur();
    if (c && c->client_unit == texture) return;
    if (c) c->client_unit = texture;
    glClientActiveTexture(texture);
}

static bool client_state_same(dgi_gl_cache *c, GLenum array, signed char on) {
    if (!c) return false;
    signed char *e = NULL;
    int i = client_cap_index(array), u = client_unit_of(c);
    if (i >= 0) { /* the vertex, normal, colour and point-size arrays wait for the draw */
        c->client_caps[i] = on;
        c->dirty |= DGI_GLC_DIRTY_CLIENT_CAPS;
        return true;
    }
    else if (array == GL_TEXTURE_COORD_ARRAY && u >= 0) e = &c->texcoord_array[u];
    if (!e) return false;
    if (*e == on) return true;
    *e = on;
    return false;
}

void dgi_cache_glEnableClientState(GLenum array) {
    if (client_state_same(cur(), array, 1)) return;
    glEnableClientState(array);
}

void dgi_cache_glDisableClientState(GLenum array) {
    if (client_state_same(cur(), array, 0)) return;
    glDisableClientState(array);
}

static const GLenum k_client_caps[DGI_GLC_CLIENT_CAPS] = {GLC_VERTEX_ARRAY, GLC_NORMAL_ARRAY, GLC_COLOR_ARRAY,
                                                           GLC_POINT_SIZE_ARRAY};

static void flush_client_caps(dgi_gl_cache *c) {
    for (int i = 0; i < DGI_GLC_CLIENT_CAPS; ++i) {
        signed char on = c->client_caps[i];
        if (on < 0 || on == c->client_caps_sent[i]) continue;
        if (on) glEnableClientState(k_client_caps[i]);
        else glDisableClientState(k_client_caps[i]);
        c->client_caps_sent[i] = on;
    }
}

/* Client pointers: 0 vertex, 1 normal, 2 colour, 3 + unit texture coordinates. */
static dgi_glcache_attrib *client_pointer(dgi_gl_cache *c, int which) {
    if (!c) return NULL;
    if (which < 3) return &c->client_pointer[which];
    int u = client_unit_of(c);
    return u >= 0 ? &c->client_pointer[3 + u] : NULL;
}

/* True when the pointer is set already; otherwise the array buffer goes out for it. */
static bool client_pointer_same(int which, GLint size, GLenum type, GLsizei stride, const void *pointer) {
    dgi_gl_cache *c = cur();
    dgi_glcache_attrib *a = client_pointer(c, which);
    if (a && pointer_same(c, a, size, type, GL_FALSE, stride, pointer)) return true;
    flush_buffers(c);
    return false;
}

void dgi_cache_glVertexPointer(GLint size, GLenum type, GLsizei stride, const void *pointer) {
    if (client_pointer_same(0, size, type, stride, pointer)) return;
    glVertexPointer(size, type, stride, pointer);
}
void dgi_cache_glNormalPointer(GLenum type, GLsizei stride, const void *pointer) {
    if (client_pointer_same(1, 3, type, stride, pointer)) return;
    glNormalPointer(type, stride, pointer);
}
void dgi_cache_glColorPointer(GLint size, GLenum type, GLsizei stride, const void *pointer) {
    if (client_pointer_same(2, size, type, stride, pointer)) return;
    glColorPointer(size, type, stride, pointer);
}
void dgi_cache_glTexCoordPointer(GLint size, GLenum type, GLsizei stride, const void *pointer) {
    if (client_pointer_same(3, size, type, stride, pointer)) return;
    glTexCoordPointer(size, type, stride, pointer);
}

/* Texture environment of the active unit, by (target, pname). */
static bool texenv_same(GLenum target, GLenum pname, const float *v, int n) {
    dgi_gl_cache *c = cur();
    int u = c ? unit_of(c) : -1;
    if (u < 0) return false;
    dgi_glcache_texenv *slots = c->texenv[u], *e = NULL;
    for (int i = 0; i < DGI_GLC_TEXENV && !e; ++i)
        if (slots[i].pname == 0 || (slots[i].target == target && slots[i].pname == pname)) e = &slots[i];
    if (!e) return false;
    float w[4] = {0};
    memcpy(w, v, (size_t)n * sizeof *v);
    if (e->pname == pname && memcmp(e->v, w, sizeof w) == 0) return true;
    e->target = target;
    e->pname = pname;
    memcpy(e->v, w, sizeof w);
    return false;
}

void dgi_cache_glTexEnvi(GLenum target, GLenum pname, GLint param) {
    float v = (float)param;
    if (texenv_same(target, pname, &v, 1)) return;
    glTexEnvi(target, pname, param);
}
void dgi_cache_glTexEnvf(GLenum target, GLenum pname, GLfloat param) {
    if (texenv_same(target, pname, &param, 1)) return;
    glTexEnvf(target, pname, param);
}
void dgi_cache_glTexEnvfv(GLenum target, GLenum pname, const GLfloat *params) {
    int n = pname == GL_TEXTURE_ENV_COLOR ? 4 : 1;
    if (texenv_same(target, pname, params, n)) return;
    glTexEnvfv(target, pname, params);
}

/* With colour material on (or not known off) the material's ambient and
 * diffuse follow the current colour: never taken as known. */
static void material_follows_colour(dgi_gl_cache *c) {
    c->material[0].known = c->material[1].known = false; /* ambient, diffuse */
}

void dgi_cache_glColor4f(GLfloat r, GLfloat g, GLfloat b, GLfloat a) {
    dgi_gl_cache *c = cur();
    if (FLOATS_SAME(color, r, g, b, a)) return;
    glColor4f(r, g, b, a);
    if (c && c->caps[14] != 0) material_follows_colour(c);
}
void dgi_cache_glNormal3f(GLfloat x, GLfloat y, GLfloat z) {
    dgi_gl_cache *c = cur();
    if (FLOATS_SAME(normal, x, y, z)) return;
    glNormal3f(x, y, z);
}
void dgi_cache_glShadeModel(GLenum mode) {
    dgi_gl_cache *c = cur();
    if (INTS_SAME(shade_model, (int32_t)mode)) return;
    glShadeModel(mode);
}
void dgi_cache_glAlphaFunc(GLenum func, GLfloat ref) {
    dgi_gl_cache *c = cur();
    bool same_func = INTS_SAME(alpha_func_mode, (int32_t)func);
    bool same_ref = FLOATS_SAME(alpha_func_ref, ref);
    if (same_func && same_ref) return;
    glAlphaFunc(func, ref);
}
void dgi_cache_glPointSize(GLfloat size) {
    dgi_gl_cache *c = cur();
    if (FLOATS_SAME(point_size, size)) return;
    glPointSize(size);
}

/* Light parameters but the position and spot direction (transformed by the
 * modelview matrix at the call, so the same values may mean a new state). */
static dgi_glcache_vec4 *light_entry(dgi_gl_cache *c, GLenum light, GLenum pname, int *n) {
    unsigned l = light - GL_LIGHT0;
    if (!c || l >= DGI_GLC_LIGHTS) return NULL;
    *n = 1;
    switch (pname) {
    case GL_AMBIENT: *n = 4; return &c->light[l][0];
    case GL_DIFFUSE: *n = 4; return &c->light[l][1];
    case GL_SPECULAR: *n = 4; return &c->light[l][2];
    case GL_SPOT_EXPONENT: return &c->light[l][3];
    case GL_SPOT_CUTOFF: return &c->light[l][4];
    case GL_CONSTANT_ATTENUATION: return &c->light[l][5];
    case GL_LINEAR_ATTENUATION: return &c->light[l][6];
    case GL_QUADRATIC_ATTENUATION: return &c->light[l][7];
    default: return NULL;
    }
}

void dgi_cache_glLightfv(GLenum light, GLenum pname, const GLfloat *params) {
    int n = 0;
    dgi_glcache_vec4 *e = light_entry(cur(), light, pname, &n);
    if (e && floats_same(e, n, params)) return;
    glLightfv(light, pname, params);
}
void dgi_cache_glLightf(GLenum light, GLenum pname, GLfloat param) {
    int n = 0;
    dgi_glcache_vec4 *e = light_entry(cur(), light, pname, &n);
    if (e && n == 1 && floats_same(e, 1, &param)) return;
    glLightf(light, pname, param);
}

static bool material_same(GLenum face, GLenum pname, const GLfloat *params) {
    dgi_gl_cache *c = cur();
    if (!c || face != GL_FRONT_AND_BACK) return false;
    int i = -1, n = 4;
    switch (pname) {
    case GL_AMBIENT: i = 0; break;
    case GL_DIFFUSE: i = 1; break;
    case GL_SPECULAR: i = 2; break;
    case GL_EMISSION: i = 3; break;
    case GL_SHININESS: i = 4; n = 1; break;
    case GL_AMBIENT_AND_DIFFUSE: {
        bool a = floats_same(&c->material[0], 4, params), d = floats_same(&c->material[1], 4, params);
        if (c->caps[14] != 0) material_follows_colour(c);
        return a && d && c->caps[14] == 0;
    }
    default: return false;
    }
    bool same = floats_same(&c->material[i], n, params);
    if (i <= 1 && c->caps[14] != 0) { /* colour material decides these */
        material_follows_colour(c);
        return false;
    }
    return same;
}

void dgi_cache_glMaterialfv(GLenum face, GLenum pname, const GLfloat *params) {
    if (material_same(face, pname, params)) return;
    glMaterialfv(face, pname, params);
}
void dgi_cache_glMaterialf(GLenum face, GLenum pname, GLfloat param) {
    if (pname == GL_SHININESS && material_same(face, pname, &param)) return;
    glMaterialf(face, pname, param);
}

void dgi_cache_glLightModelfv(GLenum pname, const GLfloat *params) {
    dgi_gl_cache *c = cur();
    dgi_glcache_vec4 *e = !c ? NULL : pname == GL_LIGHT_MODEL_AMBIENT ? &c->light_model_ambient
                              : pname == GL_LIGHT_MODEL_TWO_SIDE ? &c->light_model_two_side
                                                                 : NULL;
    if (e && floats_same(e, pname == GL_LIGHT_MODEL_AMBIENT ? 4 : 1, params)) return;
    glLightModelfv(pname, params);
}
void dgi_cache_glLightModelf(GLenum pname, GLfloat param) {
    dgi_gl_cache *c = cur();
    if (c && pname == GL_LIGHT_MODEL_TWO_SIDE && floats_same(&c->light_model_two_side, 1, &param)) return;
    glLightModelf(pname, param);
}

static dgi_glcache_vec4 *fog_entry(dgi_gl_cache *c, GLenum pname, int *n) {
    if (!c) return NULL;
    *n = 1;
    switch (pname) {
    case GL_FOG_MODE: return &c->fog[0];
    case GL_FOG_DENSITY: return &c->fog[1];
    case GL_FOG_START: return &c->fog[2];
    case GL_FOG_END: return &c->fog[3];
    case GL_FOG_COLOR: *n = 4; return &c->fog[4];
    default: return NULL;
    }
}

void dgi_cache_glFogf(GLenum pname, GLfloat param) {
    int n = 0;
    dgi_glcache_vec4 *e = fog_entry(cur(), pname, &n);
    if (e && n == 1 && floats_same(e, 1, &param)) return;
    glFogf(pname, param);
}
void dgi_cache_glFogfv(GLenum pname, const GLfloat *params) {
    int n = 0;
    dgi_glcache_vec4 *e = fog_entry(cur(), pname, &n);
    if (e && floats_same(e, n, params)) return;
    glFogfv(pname, params);
}

/* A draw with the colour (or normal) array on leaves the current colour
 * (normal) undefined in ES 1.1, and colour material follows it. */
static void after_array_draw(void) {
    dgi_gl_cache *c = cur();
    if (!c) return;
    if (c->client_caps[2] != 0) {
        c->color.known = false;
        if (c->caps[14] != 0) material_follows_colour(c);
    }
    if (c->client_caps[1] != 0) c->normal.known = false;
}

#else
static void material_follows_colour(dgi_gl_cache *c) { (void)c; }
static void flush_client_caps(dgi_gl_cache *c) { (void)c; }
static void after_array_draw(void) {}
#endif
