/* The GL state cache: what DMGL last set on its context, so that a setter
 * whose value is set already sends nothing and a query of that state is
 * answered without a glGet.
 *
 * core/gl.h sends every GL state setter, the uniform setters, the queries of
 * cached state and the deletes that change bindings to the functions below
 * (object-like macros, as the counting layer does), so every setter in DMGL
 * goes through the cache without naming it. The cache in use is the one of
 * the context DMGL last made current on this thread (dgi_ensure_current);
 * with none, calls go straight to GL.
 *
 * Every entry starts unknown: the first set after creation or
 * dg_context_reset_gl_state_cache is sent, and a query of an unknown entry
 * asks GL once. The rule for applications that call GL themselves (adopted
 * contexts, custom drawing between DMGL calls) is in dmgl/context.h: reset
 * the cache after touching GL state, before the next DMGL call.
 *
 * Texture parameters (the filters and wraps) are kept per texture name, a
 * framebuffer's GL_STENCIL_BITS per framebuffer name.
 *
 * Vertex-array state (the element buffer, attribute arrays) is the bound
 * vertex array object's: a VAO bind makes it unknown again. Uniforms are
 * kept per program and location, by value (up to 64 bytes a location:
 * larger arrays are sent every time); a program's values are forgotten when
 * it is linked or deleted. */
#ifndef DMGL_GL_CACHE_H
#define DMGL_GL_CACHE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#define DGI_GLC_UNITS 16      /* texture units cached (others go straight to GL) */
#define DGI_GLC_TARGETS 5     /* 2D, cube, 3D, 2D array, external */
#define DGI_GLC_ATTRIBS 16    /* vertex attributes cached */
#define DGI_GLC_CAPS 48       /* enable bits (gl_cache.c: cap_index) */
#define DGI_GLC_UNIT_CAPS 3   /* per-unit enables on ES 1.1: texture 2D, cube map, texgen */
#define DGI_GLC_CLIENT_CAPS 4 /* ES 1.1 vertex, normal, colour, point-size arrays */
#define DGI_GLC_TEXENV 24     /* ES 1.1 texture environment entries per unit */
#define DGI_GLC_LIGHTS 8
#define DGI_GLC_CLIENT_POINTERS (3 + DGI_GLC_UNITS) /* ES 1.1 vertex, normal, colour, texcoord per unit */
#define DGI_GLC_TEXPARAMS 128  /* textures whose parameters are cached (power of two) */
#define DGI_GLC_FBO_STENCIL 8  /* framebuffers whose stencil bits are cached */
#define DGI_GLC_UNKNOWN 0xFFFFFFFFu
enum {
    DGI_GLC_DIRTY_PROGRAM = 1u << 0,
    DGI_GLC_DIRTY_DEPTH_MASK = 1u << 1,
    DGI_GLC_DIRTY_BLEND_FUNC = 1u << 2,
    DGI_GLC_DIRTY_CLIENT_CAPS = 1u << 3,
    DGI_GLC_DIRTY_ARRAY_BUFFER = 1u << 4,
    DGI_GLC_DIRTY_ELEMENT_BUFFER = 1u << 5
};

typedef struct dgi_glcache_vec4 {
    bool known;
    float v[4];
} dgi_glcache_vec4;
typedef struct dgi_glcache_ints {
    bool known;
    int32_t v[4];
} dgi_glcache_ints;
typedef struct dgi_glcache_texenv {
    uint32_t target, pname; /* 0: free */
    float v[4];
} dgi_glcache_texenv;
typedef struct dgi_glcache_attrib {
    signed char enabled;   /* -1 unknown */
    bool pointer_known;
    uint32_t buffer, divisor; /* divisor DGI_GLC_UNKNOWN when unknown */
    int32_t size, type, normalized, stride;
    const void *pointer;
} dgi_glcache_attrib;
/* The filters and wraps DMGL set on (or read from) one texture name: bit k
 * of `known` for v[k], k = min filter, mag filter, wrap s, wrap t. */
typedef struct dgi_glcache_texparam {
    uint32_t name; /* 0: free slot */
    uint8_t known;
    int32_t v[4];
} dgi_glcache_texparam;
/* GL_STENCIL_BITS of one framebuffer name (DMGL attaches a framebuffer's
 * stencil once, when it makes it, so the answer holds until the name is
 * deleted or the cache reset). */
typedef struct dgi_glcache_fbo_stencil {
    bool known;
    uint32_t fbo;
    int32_t bits;
} dgi_glcache_fbo_stencil;
typedef struct dgi_glcache_uniform {
    uint32_t program; /* 0: free slot */
    int32_t location;
    uint32_t bytes;
    unsigned char value[64];
} dgi_glcache_uniform;

typedef struct dgi_gl_cache {
    /* Deferred state: `program`, `caps`, the attribute and client-array
     * enables, the depth mask and the blend function hold what DMGL asked
     * for, like the array and element buffer bindings; the *_sent fields what
 * GL has. A draw, clear or blit sends the
     * difference (dgi_gl_cache_flush), so a set-and-restore pair between
     * two draws sends nothing. */
    uint32_t program, program_sent;
    uint64_t dirty; /* DGI_GLC_DIRTY_* */
    uint64_t dirty_caps;
    uint32_t dirty_attribs;
    signed char caps_sent[DGI_GLC_CAPS];
    signed char client_caps_sent[DGI_GLC_CLIENT_CAPS];
    signed char attrib_enabled_sent[DGI_GLC_ATTRIBS];
    dgi_glcache_ints depth_mask_sent, blend_func_sent;
    uint32_t active_unit, client_unit, matrix_mode;
    uint32_t texture[DGI_GLC_UNITS][DGI_GLC_TARGETS];
    uint32_t array_buffer, element_buffer, vertex_array; /* the buffers deferred too */
    uint32_t array_buffer_sent, element_buffer_sent;
    uint32_t draw_fbo, read_fbo, renderbuffer;
    signed char caps[DGI_GLC_CAPS];
    signed char unit_caps[DGI_GLC_UNITS][DGI_GLC_UNIT_CAPS];
    signed char client_caps[DGI_GLC_CLIENT_CAPS];
    signed char texcoord_array[DGI_GLC_UNITS];
    dgi_glcache_ints viewport, scissor, blend_func, blend_eq, color_mask, depth_func, depth_mask, cull_face,
        front_face, stencil_func[2], stencil_op[2], stencil_mask[2], clear_stencil, pack_alignment,
        unpack_alignment, shade_model, alpha_func_mode;
    dgi_glcache_vec4 blend_color, clear_color, clear_depth, depth_range, polygon_offset, line_width, point_size,
        alpha_func_ref, color, normal, light_model_ambient, light_model_two_side;
    dgi_glcache_vec4 light[DGI_GLC_LIGHTS][8]; /* ambient, diffuse, specular, spot exponent and cutoff, 3 attenuations */
    dgi_glcache_vec4 material[5];              /* ambient, diffuse, specular, emission, shininess (both faces) */
    dgi_glcache_vec4 fog[5];                   /* mode, density, start, end, colour */
    dgi_glcache_texenv texenv[DGI_GLC_UNITS][DGI_GLC_TEXENV];
    dgi_glcache_attrib attrib[DGI_GLC_ATTRIBS];
    dgi_glcache_attrib client_pointer[DGI_GLC_CLIENT_POINTERS];
    /* texture parameters per texture name (open addressing on the name; a
     * deleted name keeps its slot with nothing known; a full table is
     * emptied), and stencil bits per framebuffer name (round robin) */
    dgi_glcache_texparam texparams[DGI_GLC_TEXPARAMS];
    dgi_glcache_fbo_stencil fbo_stencil[DGI_GLC_FBO_STENCIL];
    int fbo_stencil_next;
    /* uniforms: open addressing on (program, location), power-of-two size */
    dgi_glcache_uniform *uniforms;
    int uniform_cap, uniform_used;
    /* the feedback-loop check (core/gl_feedback.h), NULL when off; kept
     * through a reset like the uniform table */
    struct dgi_gl_feedback *feedback;
} dgi_gl_cache;

/* The cache the wrappers use on this thread (NULL: straight to GL). */
extern _Thread_local dgi_gl_cache *dgi_gl_cache_current;
/* Switches the cache off for the process (every call sent): the bench's
 * old/new comparison, DMGL_GL_CACHE=0 in the environment. */
extern bool dgi_gl_cache_off;

/* Make c the cache in use on this thread for the GL context `gl` (an
 * EGLContext or window). Two DMGL contexts may wrap one GL context (an
 * adopted one beside its owner): switching between their caches on the same
 * GL context resets the one taken up, since the other changed the state. */
void dgi_gl_cache_use(dgi_gl_cache *c, void *gl);
/* Every entry unknown (creation, dg_context_reset_gl_state_cache). */
void dgi_gl_cache_reset(dgi_gl_cache *c);
/* Frees the uniform table; the cache is unusable until reset. */
void dgi_gl_cache_release(dgi_gl_cache *c);
/* ES 1.1 framebuffer-object entry points, fetched with eglGetProcAddress:
 * the cache's versions call these (core/context.c sets them). */
extern void (*dgi_gl_cache_real_bind_framebuffer_oes)(unsigned, unsigned);
extern void (*dgi_gl_cache_real_bind_renderbuffer_oes)(unsigned, unsigned);
extern void (*dgi_gl_cache_real_delete_framebuffers_oes)(int, const unsigned *);
extern void (*dgi_gl_cache_real_delete_renderbuffers_oes)(int, const unsigned *);
void dgi_gl_cache_glBindFramebufferOES(unsigned target, unsigned fbo);
void dgi_gl_cache_glBindRenderbufferOES(unsigned target, unsigned rb);
void dgi_gl_cache_glDeleteFramebuffersOES(int n, const unsigned *fbos);
void dgi_gl_cache_glDeleteRenderbuffersOES(int n, const unsigned *rbs);

#endif
