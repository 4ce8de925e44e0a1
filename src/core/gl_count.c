/* GL call counting: per-thread counters, the shadow state that tells a
 * redundant state call from a needed one, and the per-frame figures (see
 * core/gl_count.h). Without DMGL_GL_COUNT only the public entry points
 * remain, reporting that counting is not built in. */
#define DGI_GLC_NO_REMAP 1
#include "core/gl_count.h"
#include "core/context_internal.h"
#include "core/internal.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const k_kind_names[DG_GL_CALL_KIND_COUNT] = {"state",  "vertex", "uniform", "draw",
                                                                 "query", "upload", "other"};

const char *dg_gl_call_kind_name(dg_gl_call_kind kind) {
    return (unsigned)kind < DG_GL_CALL_KIND_COUNT ? k_kind_names[kind] : "unknown";
}

#if defined(DMGL_GL_COUNT)

int dgi_glc_on;

/* Shadow table: open addressing, cleared when it fills (forgetting state
 * only makes later calls count as needed, never as redundant). */
#define SHADOW_SIZE 4096
#define UNKNOWN_VALUE 0x5bd1e9955bd1e995ull
typedef struct shadow_entry {
    uint64_t key, value, previous; /* previous: the value before the last change */
} shadow_entry;

typedef struct thread_counts {
    uint64_t calls[DGI_GLC_F_COUNT], redundant[DGI_GLC_F_COUNT], reverted[DGI_GLC_F_COUNT];
    shadow_entry shadow[SHADOW_SIZE];
    int shadow_used;
    GLuint program, vao;
    uint32_t unit, client_unit, matrix_mode;
    void *egl_context;
    FILE *trace;
} thread_counts;

static _Thread_local thread_counts *t_counts;

static thread_counts *counts(void) {
    /* One per GL thread, kept until the process exits: plain calloc, since it
     * is never freed and must not come from an allocator the application may
     * change or remove (test_alloc_calls allows it). */
    if (!t_counts) t_counts = calloc(1, sizeof *t_counts);
    return t_counts;
}

/* Families of shadow keys beyond the function ids (which key the simple setters). */
enum {
    FAM_PROGRAM = DGI_GLC_F_COUNT + 1, FAM_ACTIVE_TEXTURE, FAM_CLIENT_ACTIVE, FAM_TEXTURE, FAM_BUFFER,
    FAM_FRAMEBUFFER, FAM_RENDERBUFFER, FAM_VAO, FAM_CAP, FAM_CLIENT_CAP, FAM_ATTRIB_ENABLE, FAM_ATTRIB_POINTER,
    FAM_DIVISOR, FAM_CLIENT_POINTER, FAM_TEXENV, FAM_TEXPARAM, FAM_LIGHT, FAM_MATERIAL, FAM_FOG, FAM_LIGHT_MODEL,
    FAM_MATRIX, FAM_UNIFORM
};

static uint64_t key3(uint32_t family, uint32_t a, uint32_t b) {
    return (uint64_t)family << 48 | (uint64_t)(a & 0xFFFFu) << 32 | b;
}

static shadow_entry *find(thread_counts *t, uint64_t key) {
    uint64_t h = key * 0x9e3779b97f4a7c15ull;
    for (uint32_t i = (uint32_t)(h >> 52) & (SHADOW_SIZE - 1);; i = (i + 1) & (SHADOW_SIZE - 1))
        if (t->shadow[i].key == key || t->shadow[i].key == 0) return &t->shadow[i];
}

static int shadow_set(thread_counts *t, uint64_t key, uint64_t value) {
    if (!t) return DGI_GLC_NEEDED;
    shadow_entry *e = find(t, key);
    if (e->key == key) {
        if (e->value == value && value != UNKNOWN_VALUE) return DGI_GLC_REDUNDANT;
        int reverted = e->previous == value && value != UNKNOWN_VALUE;
        e->previous = e->value;
        e->value = value;
        return reverted ? DGI_GLC_REVERTED : DGI_GLC_NEEDED;
    }
    if (t->shadow_used >= SHADOW_SIZE * 3 / 4) {
        memset(t->shadow, 0, sizeof t->shadow);
        t->shadow_used = 0;
        e = find(t, key);
    }
    e->key = key;
    e->value = value;
    e->previous = UNKNOWN_VALUE;
    t->shadow_used++;
    return DGI_GLC_NEEDED;
}

static uint64_t shadow_get(thread_counts *t, uint64_t key) {
    shadow_entry *e = find(t, key);
    return e->key == key ? e->value : UNKNOWN_VALUE;
}

int dgi_glc_set(uint64_t key, uint64_t value) { return shadow_set(counts(), key, value); }

void dgi_glc_invalidate(void) {
    thread_counts *t = counts();
    if (!t) return;
    memset(t->shadow, 0, sizeof t->shadow);
    t->shadow_used = 0;
}

void dgi_glc_tick(int fn, int how) {
    thread_counts *t = counts();
    if (!t) return;
    t->calls[fn]++;
    if (how == DGI_GLC_REDUNDANT) t->redundant[fn]++;
    if (how == DGI_GLC_REVERTED) t->reverted[fn]++;
    if (t->trace)
        fprintf(t->trace, "%s%s\n", dgi_glc_functions[fn].name,
                how == DGI_GLC_REDUNDANT ? " (redundant)" : how == DGI_GLC_REVERTED ? " (reverted)" : "");
}

/* A uniform at location -1 is ignored by GL: always a wasted call. */
int dgi_glc_uniform(GLint location, uint64_t value_hash) {
    thread_counts *t = counts();
    if (!t) return DGI_GLC_NEEDED;
    if (location < 0) return DGI_GLC_REDUNDANT;
    return shadow_set(t, key3(FAM_UNIFORM, t->program, (uint32_t)location), value_hash);
}

static uint64_t hash_of(const void *p, size_t n) { return dgi_glc_mix(DGI_GLC_H0, p, n); }

int dgi_glc_track_glUseProgram(GLuint program) {
    thread_counts *t = counts();
    if (!t) return DGI_GLC_NEEDED;
    t->program = program;
    return shadow_set(t, key3(FAM_PROGRAM, 0, 0), program);
}
int dgi_glc_track_glActiveTexture(GLenum texture) {
    thread_counts *t = counts();
    if (!t) return DGI_GLC_NEEDED;
    t->unit = texture - GL_TEXTURE0;
    return shadow_set(t, key3(FAM_ACTIVE_TEXTURE, 0, 0), texture);
}
int dgi_glc_track_glClientActiveTexture(GLenum texture) {
    thread_counts *t = counts();
    if (!t) return DGI_GLC_NEEDED;
    t->client_unit = texture - GL_TEXTURE0;
    return shadow_set(t, key3(FAM_CLIENT_ACTIVE, 0, 0), texture);
}
int dgi_glc_track_glBindTexture(GLenum target, GLuint texture) {
    thread_counts *t = counts();
    return t ? shadow_set(t, key3(FAM_TEXTURE, t->unit, target), texture) : 0;
}
int dgi_glc_track_glBindBuffer(GLenum target, GLuint buffer) {
    thread_counts *t = counts(); /* the element array binding belongs to the vertex array */
    return t ? shadow_set(t, key3(FAM_BUFFER, target == GL_ELEMENT_ARRAY_BUFFER ? t->vao : 0, target), buffer) : 0;
}
int dgi_glc_track_glBindFramebuffer(GLenum target, GLuint framebuffer) {
    thread_counts *t = counts();
    if (!t) return DGI_GLC_NEEDED;
    if (target != GL_FRAMEBUFFER) return shadow_set(t, key3(FAM_FRAMEBUFFER, 0, target), framebuffer);
    int draw = shadow_set(t, key3(FAM_FRAMEBUFFER, 0, GL_DRAW_FRAMEBUFFER), framebuffer);
    int read = shadow_set(t, key3(FAM_FRAMEBUFFER, 0, GL_READ_FRAMEBUFFER), framebuffer);
    return draw == read ? draw : DGI_GLC_NEEDED;
}
int dgi_glc_track_glBindFramebufferOES(GLenum target, GLuint framebuffer) {
    return dgi_glc_track_glBindFramebuffer(target, framebuffer);
}
int dgi_glc_track_glBindRenderbuffer(GLenum target, GLuint renderbuffer) {
    return shadow_set(counts(), key3(FAM_RENDERBUFFER, 0, target), renderbuffer);
}
int dgi_glc_track_glBindRenderbufferOES(GLenum target, GLuint renderbuffer) {
    return dgi_glc_track_glBindRenderbuffer(target, renderbuffer);
}
int dgi_glc_track_glBindVertexArray(GLuint array) {
    thread_counts *t = counts();
    if (!t) return DGI_GLC_NEEDED;
    t->vao = array;
    return shadow_set(t, key3(FAM_VAO, 0, 0), array);
}
int dgi_glc_track_glEnable(GLenum cap) { return shadow_set(counts(), key3(FAM_CAP, 0, cap), 1); }
int dgi_glc_track_glDisable(GLenum cap) { return shadow_set(counts(), key3(FAM_CAP, 0, cap), 0); }
/* ES 1.1's client-array names (GLES/gl.h), for a build without the fixed
 * backend, where only the ES 2/3 headers are included. */
#ifndef GL_VERTEX_ARRAY
#define GL_VERTEX_ARRAY 0x8074
#define GL_NORMAL_ARRAY 0x8075
#define GL_COLOR_ARRAY 0x8076
#define GL_TEXTURE_COORD_ARRAY 0x8078
#endif
static int client_cap(GLenum array, uint64_t on) {
    thread_counts *t = counts();
    return t ? shadow_set(t, key3(FAM_CLIENT_CAP, array == GL_TEXTURE_COORD_ARRAY ? t->client_unit : 0, array), on) : 0;
}
int dgi_glc_track_glEnableClientState(GLenum array) { return client_cap(array, 1); }
int dgi_glc_track_glDisableClientState(GLenum array) { return client_cap(array, 0); }
int dgi_glc_track_glEnableVertexAttribArray(GLuint index) {
    thread_counts *t = counts();
    return t ? shadow_set(t, key3(FAM_ATTRIB_ENABLE, t->vao, index), 1) : 0;
}
int dgi_glc_track_glDisableVertexAttribArray(GLuint index) {
    thread_counts *t = counts();
    return t ? shadow_set(t, key3(FAM_ATTRIB_ENABLE, t->vao, index), 0) : 0;
}
/* A pointer call's state includes the array buffer bound when it is made. */
static int pointer_state(uint32_t family, uint32_t a, uint32_t b, const void *args, size_t n) {
    thread_counts *t = counts();
    if (!t) return DGI_GLC_NEEDED;
    uint64_t buffer = shadow_get(t, key3(FAM_BUFFER, 0, GL_ARRAY_BUFFER));
    if (buffer == UNKNOWN_VALUE) return shadow_set(t, key3(family, a, b), UNKNOWN_VALUE);
    return shadow_set(t, key3(family, a, b), dgi_glc_mix(hash_of(args, n), &buffer, sizeof buffer));
}
int dgi_glc_track_glVertexAttribPointer(GLuint index, GLint size, GLenum type, GLboolean normalized, GLsizei stride,
                                         const void *pointer) {
    uint64_t args[5] = {(uint64_t)size, type, normalized, (uint64_t)stride, (uint64_t)(uintptr_t)pointer};
    thread_counts *t = counts();
    return t ? pointer_state(FAM_ATTRIB_POINTER, t->vao, index, args, sizeof args) : 0;
}
int dgi_glc_track_glVertexAttribDivisor(GLuint index, GLuint divisor) {
    thread_counts *t = counts();
    return t ? shadow_set(t, key3(FAM_DIVISOR, t->vao, index), divisor) : 0;
}
static int client_pointer(GLenum array, uint32_t unit, GLint size, GLenum type, GLsizei stride, const void *p) {
    uint64_t args[4] = {(uint64_t)size, type, (uint64_t)stride, (uint64_t)(uintptr_t)p};
    return pointer_state(FAM_CLIENT_POINTER, unit, array, args, sizeof args);
}
int dgi_glc_track_glVertexPointer(GLint size, GLenum type, GLsizei stride, const void *pointer) {
    return client_pointer(GL_VERTEX_ARRAY, 0, size, type, stride, pointer);
}
int dgi_glc_track_glNormalPointer(GLenum type, GLsizei stride, const void *pointer) {
    return client_pointer(GL_NORMAL_ARRAY, 0, 3, type, stride, pointer);
}
int dgi_glc_track_glColorPointer(GLint size, GLenum type, GLsizei stride, const void *pointer) {
    return client_pointer(GL_COLOR_ARRAY, 0, size, type, stride, pointer);
}
int dgi_glc_track_glTexCoordPointer(GLint size, GLenum type, GLsizei stride, const void *pointer) {
    thread_counts *t = counts();
    return t ? client_pointer(GL_TEXTURE_COORD_ARRAY, t->client_unit, size, type, stride, pointer) : 0;
}
static int texenv(GLenum target, GLenum pname, uint64_t value) {
    thread_counts *t = counts();
    return t ? shadow_set(t, key3(FAM_TEXENV, t->unit, (target & 0xFFFFu) << 16 | (pname & 0xFFFFu)), value) : 0;
}
int dgi_glc_track_glTexEnvi(GLenum target, GLenum pname, GLint param) {
    float f = (float)param; /* glTexEnvi and glTexEnvf set the same state */
    return texenv(target, pname, hash_of(&f, sizeof f));
}
int dgi_glc_track_glTexEnvf(GLenum target, GLenum pname, GLfloat param) {
    return texenv(target, pname, hash_of(&param, sizeof param));
}
int dgi_glc_track_glTexEnvfv(GLenum target, GLenum pname, const GLfloat *params) {
    return texenv(target, pname, hash_of(params, (pname == 0x2201 /* GL_TEXTURE_ENV_COLOR */ ? 4 : 1) * sizeof(float)));
}
/* Texture parameters belong to the texture bound on the active unit. */
static int texparam(GLenum target, GLenum pname, float value) {
    thread_counts *t = counts();
    if (!t) return DGI_GLC_NEEDED;
    uint64_t tex = shadow_get(t, key3(FAM_TEXTURE, t->unit, target));
    if (tex == UNKNOWN_VALUE) return DGI_GLC_NEEDED;
    return shadow_set(t, key3(FAM_TEXPARAM, (uint32_t)tex, (target & 0xFFFFu) << 16 | (pname & 0xFFFFu)),
                      hash_of(&value, sizeof value));
}
int dgi_glc_track_glTexParameteri(GLenum target, GLenum pname, GLint param) {
    return texparam(target, pname, (float)param);
}
int dgi_glc_track_glTexParameterf(GLenum target, GLenum pname, GLfloat param) { return texparam(target, pname, param); }

/* ES 1.1 light and material vectors: 4 floats, 3 for the spot direction,
 * 1 for the scalars. A light's position and direction are transformed by
 * the modelview matrix when set, so they are never taken as redundant. */
static size_t light_floats(GLenum pname) {
    switch (pname) {
    case 0x1204: /* GL_SPOT_DIRECTION */ return 3;
    case 0x1205: case 0x1206: case 0x1207: case 0x1208: case 0x1209: case 0x1601: /* spot, attenuation, shininess */
        return 1;
    default: return 4;
    }
}
int dgi_glc_track_glLightfv(GLenum light, GLenum pname, const GLfloat *params) {
    if (pname == 0x1203 /* GL_POSITION */ || pname == 0x1204) {
        shadow_set(counts(), key3(FAM_LIGHT, light, pname), UNKNOWN_VALUE);
        return DGI_GLC_NEEDED;
    }
    return shadow_set(counts(), key3(FAM_LIGHT, light, pname), hash_of(params, light_floats(pname) * sizeof(float)));
}
int dgi_glc_track_glLightf(GLenum light, GLenum pname, GLfloat param) {
    return shadow_set(counts(), key3(FAM_LIGHT, light, pname), hash_of(&param, sizeof param));
}
int dgi_glc_track_glMaterialfv(GLenum face, GLenum pname, const GLfloat *params) {
    return shadow_set(counts(), key3(FAM_MATERIAL, face, pname), hash_of(params, light_floats(pname) * sizeof(float)));
}
int dgi_glc_track_glMaterialf(GLenum face, GLenum pname, GLfloat param) {
    return shadow_set(counts(), key3(FAM_MATERIAL, face, pname), hash_of(&param, sizeof param));
}
int dgi_glc_track_glFogfv(GLenum pname, const GLfloat *params) {
    size_t n = pname == 0x0B66 /* GL_FOG_COLOR */ ? 4 : 1;
    return shadow_set(counts(), key3(FAM_FOG, 0, pname), hash_of(params, n * sizeof(float)));
}
int dgi_glc_track_glLightModelfv(GLenum pname, const GLfloat *params) {
    size_t n = pname == 0x0B53 /* GL_LIGHT_MODEL_AMBIENT */ ? 4 : 1;
    return shadow_set(counts(), key3(FAM_LIGHT_MODEL, 0, pname), hash_of(params, n * sizeof(float)));
}

/* ES 1.1 matrices: the current matrix of the current mode (the texture
 * matrix per unit) is known after glLoadMatrixf / glLoadIdentity and
 * unknown after anything that multiplies or pops it. */
static uint64_t matrix_key(thread_counts *t) {
    uint64_t mode = shadow_get(t, dgi_glc_key(DGI_GLC_F_glMatrixMode, 0));
    return key3(FAM_MATRIX, (uint32_t)mode == 0x1702 /* GL_TEXTURE */ ? t->unit : 0, (uint32_t)(mode & 0xFFFFFFFFu));
}
int dgi_glc_track_glLoadMatrixf(const GLfloat *m) {
    thread_counts *t = counts();
    return t ? shadow_set(t, matrix_key(t), hash_of(m, 16 * sizeof(float))) : 0;
}
int dgi_glc_track_glLoadIdentity(void) {
    static const float identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    return dgi_glc_track_glLoadMatrixf(identity);
}
static int matrix_changed(void) {
    thread_counts *t = counts();
    if (t) shadow_set(t, matrix_key(t), UNKNOWN_VALUE);
    return DGI_GLC_NEEDED;
}
int dgi_glc_track_glMultMatrixf(const GLfloat *m) { return (void)m, matrix_changed(); }
int dgi_glc_track_glTranslatef(GLfloat x, GLfloat y, GLfloat z) { return (void)x, (void)y, (void)z, matrix_changed(); }
int dgi_glc_track_glRotatef(GLfloat a, GLfloat x, GLfloat y, GLfloat z) {
    return (void)a, (void)x, (void)y, (void)z, matrix_changed();
}
int dgi_glc_track_glScalef(GLfloat x, GLfloat y, GLfloat z) { return (void)x, (void)y, (void)z, matrix_changed(); }
int dgi_glc_track_glOrthof(GLfloat l, GLfloat r, GLfloat b, GLfloat t, GLfloat n, GLfloat f) {
    return (void)l, (void)r, (void)b, (void)t, (void)n, (void)f, matrix_changed();
}
int dgi_glc_track_glFrustumf(GLfloat l, GLfloat r, GLfloat b, GLfloat t, GLfloat n, GLfloat f) {
    return (void)l, (void)r, (void)b, (void)t, (void)n, (void)f, matrix_changed();
}
int dgi_glc_track_glPopMatrix(void) { return matrix_changed(); }

/* EGL: a different context has different state; extension functions come
 * back wrapped so that calls through the pointers are counted too. */
EGLBoolean dgi_glc_eglMakeCurrent(EGLDisplay dpy, EGLSurface draw, EGLSurface read, EGLContext ctx) {
    EGLBoolean ok = eglMakeCurrent(dpy, draw, read, ctx);
    thread_counts *t = counts();
    if (ok && t && t->egl_context != (void *)ctx) {
        dgi_glc_invalidate();
        t->egl_context = (void *)ctx;
        t->program = t->vao = 0;
        t->unit = t->client_unit = 0;
    }
    return ok;
}

__eglMustCastToProperFunctionPointerType dgi_glc_eglGetProcAddress(const char *name) {
    __eglMustCastToProperFunctionPointerType real = eglGetProcAddress(name);
    if (!name || strncmp(name, "gl", 2) != 0) return real;
    dgi_glc_proc wrapped = dgi_glc_ext_wrapper(name, (dgi_glc_proc)real);
    if (wrapped) return (__eglMustCastToProperFunctionPointerType)wrapped;
    /* a GL function the generator has no wrapper for: calls through it would
     * go uncounted (tools/bench/gen_gl_count.py lists the extensions) */
    if (real) dgi_log(DG_LOG_WARN, "GL call counting: %s is not counted (add it to gen_gl_count.py)", name);
    return real;
}

/* Per-context figures: the thread's running totals at the last frame end and
 * the difference over the frame before. */
typedef struct frame_counts {
    uint64_t base_calls[DGI_GLC_F_COUNT], base_redundant[DGI_GLC_F_COUNT], base_reverted[DGI_GLC_F_COUNT];
    uint32_t calls[DGI_GLC_F_COUNT], redundant[DGI_GLC_F_COUNT], reverted[DGI_GLC_F_COUNT];
    bool have_base;
    int frames;
} frame_counts;

static void frame_counts_destroy(dg_context *ctx, void *data) { (void)ctx, (void)data; }

void dgi_glc_frame_end(dg_context *ctx) {
    thread_counts *t = counts();
    if (!dgi_glc_on || !t) return;
    frame_counts *f = dgi_context_slot(ctx, DGI_SLOT_GL_COUNT, sizeof *f, frame_counts_destroy);
    if (!f) return;
    for (int i = 0; i < DGI_GLC_F_COUNT; ++i) {
        f->calls[i] = (uint32_t)(t->calls[i] - f->base_calls[i]);
        f->redundant[i] = (uint32_t)(t->redundant[i] - f->base_redundant[i]);
        f->reverted[i] = (uint32_t)(t->reverted[i] - f->base_reverted[i]);
    }
    memcpy(f->base_reverted, t->reverted, sizeof f->base_reverted);
    memcpy(f->base_calls, t->calls, sizeof f->base_calls);
    memcpy(f->base_redundant, t->redundant, sizeof f->base_redundant);
    if (f->have_base) f->frames++;
    else {
        memset(f->calls, 0, sizeof f->calls);
        memset(f->redundant, 0, sizeof f->redundant);
        memset(f->reverted, 0, sizeof f->reverted);
    }
    f->have_base = true;
}

bool dg_gl_count_enable(bool on) {
    dgi_glc_on = on;
    return true;
}

dg_result dg_context_gl_stats(const dg_context *ctx, dg_gl_stats *out) {
    DGI_CHECK_ARG(out, "dg_context_gl_stats", "out is NULL");
    memset(out, 0, sizeof *out);
    DGI_CHECK_ARG(ctx, "dg_context_gl_stats", "ctx is NULL");
    const frame_counts *f = dgi_context_slot_peek(ctx, DGI_SLOT_GL_COUNT);
    if (!f) return DG_OK;
    out->frames = f->frames;
    for (int i = 0; i < DGI_GLC_F_COUNT; ++i) {
        dg_gl_call_kind k = dgi_glc_functions[i].kind;
        out->by_kind[k] += (int)f->calls[i];
        out->redundant_by_kind[k] += (int)f->redundant[i];
        out->reverted_by_kind[k] += (int)f->reverted[i];
        out->reverted += (int)f->reverted[i];
        out->calls += (int)f->calls[i];
        out->redundant += (int)f->redundant[i];
    }
    return DG_OK;
}

int dgi_glc_function_count(void) { return DGI_GLC_F_COUNT; }
const char *dgi_glc_function_name(int fn) { return fn >= 0 && fn < DGI_GLC_F_COUNT ? dgi_glc_functions[fn].name : ""; }
dg_gl_call_kind dgi_glc_function_kind(int fn) {
    return fn >= 0 && fn < DGI_GLC_F_COUNT ? dgi_glc_functions[fn].kind : DG_GL_CALL_OTHER;
}
bool dgi_glc_last_frame_function(const dg_context *ctx, int fn, uint32_t *calls, uint32_t *redundant,
                                 uint32_t *reverted) {
    const frame_counts *f = ctx ? dgi_context_slot_peek(ctx, DGI_SLOT_GL_COUNT) : NULL;
    if (!f || fn < 0 || fn >= DGI_GLC_F_COUNT) return false;
    if (calls) *calls = f->calls[fn];
    if (redundant) *redundant = f->redundant[fn];
    if (reverted) *reverted = f->reverted[fn];
    return true;
}
void dgi_glc_trace(void *file) {
    thread_counts *t = counts();
    if (t) t->trace = file;
}

#else /* counting not built in */

bool dg_gl_count_enable(bool on) {
    (void)on;
    return false;
}
dg_result dg_context_gl_stats(const dg_context *ctx, dg_gl_stats *out) {
    DGI_CHECK_ARG(out, "dg_context_gl_stats", "out is NULL");
    memset(out, 0, sizeof *out);
    DGI_CHECK_ARG(ctx, "dg_context_gl_stats", "ctx is NULL");
    return dgi_fail(DG_ERR_UNSUPPORTED, "dg_context_gl_stats: DMGL was built without DMGL_GL_COUNT");
}
void dgi_glc_frame_end(dg_context *ctx) { (void)ctx; }
int dgi_glc_function_count(void) { return 0; }
const char *dgi_glc_function_name(int fn) { return (void)fn, ""; }
dg_gl_call_kind dgi_glc_function_kind(int fn) { return (void)fn, DG_GL_CALL_OTHER; }
bool dgi_glc_last_frame_function(const dg_context *ctx, int fn, uint32_t *calls, uint32_t *redundant,
                                 uint32_t *reverted) {
    (void)ctx, (void)fn, (void)calls, (void)redundant, (void)reverted;
    return false;
}
void dgi_glc_trace(void *file) { (void)file; }

#endif
