/* The dg_context structure and helpers every layer uses. Not installed. */
#ifndef DMGL_CONTEXT_INTERNAL_H
#define DMGL_CONTEXT_INTERNAL_H

#include "core/gl.h"
#include "core/gl_cache.h"
#include "core/internal.h"
#include "core/quirks.h"
#include "dmgl/context.h"
#include "dmgl/render.h"
#include "dmgl/effect_fog.h"

/* Framebuffer-object entry points: core on ES 2/3, OES extension on ES 1.1
 * (looked up through eglGetProcAddress), so core code calls one table. */
typedef struct dgi_fbo_api {
    void (*gen_framebuffers)(GLsizei, GLuint *);
    void (*delete_framebuffers)(GLsizei, const GLuint *);
    void (*bind_framebuffer)(GLenum, GLuint);
    void (*framebuffer_texture_2d)(GLenum, GLenum, GLenum, GLuint, GLint);
    void (*framebuffer_renderbuffer)(GLenum, GLenum, GLenum, GLuint);
    GLenum (*check_framebuffer_status)(GLenum);
    void (*gen_renderbuffers)(GLsizei, GLuint *);
    void (*delete_renderbuffers)(GLsizei, const GLuint *);
    void (*bind_renderbuffer)(GLenum, GLuint);
    void (*renderbuffer_storage)(GLenum, GLenum, GLsizei, GLsizei);
    void (*generate_mipmap)(GLenum);
} dgi_fbo_api;

/* Per-context state of the rendering API (camera, light, fog...). */
typedef struct dgi_render_state {
    dg_mat4 view, proj;
    dg_vec3 eye;          /* camera position in world space */
    dg_light light;
    bool light_set;
    dg_fog fog;
    bool fog_enabled;
} dgi_render_state;

struct dgi_shader_backend;
struct dgi_fixed_backend;

/* Per-context resources the effects share across their objects (programs,
 * small textures): made on first use, destroyed with the context (current,
 * before the backends). One id per kind of resource. */
typedef enum dgi_slot_id {
    DGI_SLOT_PLANAR_SHADOW, /* the flat shadow program           */
    DGI_SLOT_SKY,           /* background programs, cube and lat-long */
    DGI_SLOT_SHADOW_MAP,    /* the active shadow map, depth programs */
    DGI_SLOT_BUMP_FIXED,    /* ES 1.1 bump mapping: the light-vector scratch */
    DGI_SLOT_GL_COUNT,      /* GL call counts of the last frame (core/gl_count.c) */
    DGI_SLOT_VOLUME_SHADOW, /* the active volume shadow (volume/volume_shadow.c) */
    DGI_SLOT_COUNT
} dgi_slot_id;
typedef void (*dgi_slot_destroy)(struct dg_context *ctx, void *data);
typedef struct dgi_slot {
    void *data;
    dgi_slot_destroy destroy;
} dgi_slot;

struct dg_context {
    dg_profile profile;
    dg_backend backend;
    dg_caps caps;
    dg_platform platform;
    const char *platform_name;
    bool adopted;
    bool gl_checks;

    EGLDisplay display;
    EGLContext egl_context;
    EGLSurface surface;
    void *window; /* GLFWwindow */

    int width, height;
    /* Headless contexts draw into this FBO as their default framebuffer. */
    GLuint default_fbo, default_color_rb, default_depth_rb;
    /* Anti-aliasing: samples asked for (dg_context_desc.samples, 0 made 4);
     * a multisampled headless default framebuffer (ES 3) is resolved into
     * this single-sample one before it is read. */
    int samples_wanted;
    GLuint default_resolve_fbo, default_resolve_rb;
    /* Supersampled anti-aliasing (core/supersample.c), where the default
     * framebuffer cannot multisample: default_fbo is ss_factor times the
     * context's size in each dimension and is box-filtered into
     * default_resolve_fbo before it is read; ss holds their GL objects.
     * ss_factor is 1 (or 0) otherwise. */
    int ss_factor;
    struct dgi_supersample *ss;
    GLuint bound_fbo;
    /* The bound multisampled render target's resolve framebuffer and size
     * (0 when the bound target is single-sampled): blitted into when
     * another framebuffer is bound and before reads. */
    GLuint bound_resolve_fbo;
    int bound_resolve_size[2];
    int bound_format; /* dg_format of the bound target's colour (RGBA8 for the default) */
    int viewport[4];

    dgi_fbo_api fbo;
    double last_finish;

    dgi_render_state render;
    dgi_quirks quirks; /* driver workarounds, filled once at creation (core/quirks.h) */
    dgi_slot slots[DGI_SLOT_COUNT];
    struct dgi_shader_backend *shader;
    struct dgi_fixed_backend *fixed;
    /* Lifetimes (docs/guide/errors.md): the live objects made on the
     * context (dgi_context_attach), each holding a reference, plus one for
     * the application. dg_context_destroy releases the GL side, marks the
     * context gone and drops the application's reference; the struct goes
     * with the last object, so one destroyed after its context never reads
     * freed memory. */
    const void **objects;
    int object_count, object_cap;
    int refs;
    bool gone;
    /* The GL context went away behind DMGL (eglMakeCurrent failed, a robust
     * context reported a reset, GL_CONTEXT_LOST): every call but destroy
     * returns DG_ERR_CONTEXT_LOST and sends no GL. */
    bool lost;
    signed char robustness; /* reset status query: 0 not looked up, 1 there, -1 absent */
    /* How each object comes back after a loss (dgi_context_on_restore,
     * core/restore.c): entries are removed by dgi_context_detach. */
    struct dgi_restorable *restorables;
    int restorable_count, restorable_cap;
    /* What DMGL last set on this GL context (core/gl_cache.h). */
    dgi_gl_cache glc;
};

/* ---- Restore after a context loss (core/restore.c) ----
 * dg_context_restore calls every registered object's restore function
 * once per stage, in stage order:
 *   FORGET  nothing is current: drop the dead context's GL names (set them
 *           to 0; GL calls here reach no context) and GL-side caches;
 *   CORE    the new context is current: textures and meshes;
 *   TARGETS render targets (their colour textures are back);
 *   OBJECTS effects, fluids, volume renderers (what they own is back).
 * An object returns DG_OK for a stage it has nothing to do in. A result
 * other than DG_OK (raised through dgi_fail, naming the object) is
 * reported by dg_context_restore, which goes on with the others. */
typedef enum dgi_restore_stage {
    DGI_RESTORE_FORGET = 0,
    DGI_RESTORE_CORE,
    DGI_RESTORE_TARGETS,
    DGI_RESTORE_OBJECTS,
    DGI_RESTORE_STAGE_COUNT
} dgi_restore_stage;
typedef dg_result (*dgi_restore_fn)(void *object, dgi_restore_stage stage);
typedef struct dgi_restorable {
    const void *object;
    dgi_restore_fn restore;
} dgi_restorable;
/* Register how an attached object is restored (call after attaching it;
 * out of memory: logged, and restore reports the object as not restorable). */
void dgi_context_on_restore(dg_context *ctx, const void *object, dgi_restore_fn restore);
/* Remove object's entry (dgi_context_detach calls it). */
void dgi_context_forget_restore(dg_context *ctx, const void *object);
/* context.c's half of dg_context_restore: with nothing current, free the
 * context-wide GL caches (slots, backend programs) without sending GL;
 * then take (adopted: `app`, what was current when dg_context_restore was
 * called) or make (DMGL's own) a new GL context and set it up as at
 * creation (caps, default framebuffer), keeping the render state. DG_OK
 * when the new context is current and ready (ctx->lost cleared). */
typedef struct dgi_current_gl {
    EGLDisplay display;
    EGLContext context;
    EGLSurface surface;
} dgi_current_gl;
dg_result dgi_context_reconnect(dg_context *ctx, const dgi_current_gl *app);
/* Make nothing current on this thread (GL calls then do nothing). */
void dgi_release_current(void);

/* The context's resource `id`: `size` zeroed bytes made on the first call
 * (destroy runs on them when the context goes), NULL out of memory. */
void *dgi_context_slot(dg_context *ctx, dgi_slot_id id, size_t size, dgi_slot_destroy destroy);
/* A grow-only scratch buffer in slot id (a dgi_scratch), at least `bytes`
 * long, kept for the next draws; NULL out of memory. */
typedef struct dgi_scratch {
    void *data;
    size_t size;
} dgi_scratch;
void *dgi_context_scratch(dg_context *ctx, dgi_slot_id id, size_t bytes);
/* The resource if it was made, else NULL (makes nothing). */
static inline void *dgi_context_slot_peek(const dg_context *ctx, dgi_slot_id id) { return ctx->slots[id].data; }

/* Tests force a split size through this (0: the context's own choice). */
extern int dgi_draw_split_override;
/* Primitives per sub-draw for this context (ctx->quirks), 0 for one draw. */
int dgi_draw_split(const dg_context *ctx);
/* glDrawArrays / glDrawElements for GL_POINTS, GL_LINES or GL_TRIANGLES,
 * split into sub-draws of dgi_draw_split primitives with a glFlush between
 * (same pixels: the order of primitives is kept). Other modes draw whole. */
void dgi_draw_arrays(const dg_context *ctx, GLenum mode, GLint first, GLsizei count);
void dgi_draw_elements(const dg_context *ctx, GLenum mode, GLsizei count, GLenum type, size_t byte_offset);
/* Into how many parts a draw of `primitives` is split (1: not split). */
int dgi_draw_parts(const dg_context *ctx, long long primitives);
/* Items (instances, quads) per part when `items` of `primitives_per_item`
 * are drawn in equal parts; `items` when not split. */
int dgi_draw_part_items(const dg_context *ctx, int items, int primitives_per_item);
/* How many GL draws those make of `count` vertices or indices. */
int dgi_draw_calls(const dg_context *ctx, GLenum mode, GLsizei count);

/* Make ctx current if it is not (cheap: compares EGL's current context). */
void dgi_ensure_current(dg_context *ctx);
/* Report a pending GL error under `op` when checks are on; DG_OK otherwise. */
dg_result dgi_gl_check(dg_context *ctx, const char *op);
/* Drain the GL error flag and report the first error, checks on or not. */
dg_result dgi_gl_check_always(dg_context *ctx, const char *op);
/* Bind a framebuffer object and remember it (0 = the context's default). */
void dgi_bind_framebuffer(dg_context *ctx, GLuint fbo, int width, int height);
/* The bound framebuffer, its format and the viewport, to restore after
 * drawing offscreen (render targets, cube faces, shadow maps, volumes). */
typedef struct dgi_fb_state {
    GLuint fbo;
    int viewport[4];
    int format;
    GLuint resolve_fbo;
    int resolve_size[2];
} dgi_fb_state;
void dgi_fb_save(const dg_context *ctx, dgi_fb_state *s);
void dgi_fb_restore(dg_context *ctx, const dgi_fb_state *s);
/* Multisampled framebuffers (ES 3): blit the bound render target into its
 * resolve framebuffer now (no-op when it is single-sampled). */
void dgi_resolve_bound(dg_context *ctx);
/* Before reading the bound framebuffer: resolve it if it is multisampled
 * and bind the resolved one for reading; returns true when it did (the
 * caller then calls dgi_read_end to rebind the drawn framebuffer). */
bool dgi_read_begin(dg_context *ctx);
void dgi_read_end(dg_context *ctx);
/* Framebuffer pixels per pixel of the caller's in each dimension: the
 * supersampling factor while the supersampled default framebuffer is bound,
 * else 1. The GL viewport, ctx->viewport and the scissor are in framebuffer
 * pixels; rectangles the caller gives (read-back, fluid rectangles) and
 * pixel sizes are in the caller's and scaled by this. */
static inline int dgi_fb_scale(const dg_context *ctx) { return ctx->bound_fbo == 0 && ctx->ss_factor > 1 ? ctx->ss_factor : 1; }
/* Supersampling (core/supersample.c): the factor for `samples` on ctx (2
 * for 2..15, 4 for 16, less where the size would pass the renderbuffer
 * limit; 1: none fits), making and freeing the framebuffers, and the box
 * filter into default_resolve_fbo, left bound for reading. */
int dgi_supersample_factor(const dg_context *ctx, int samples);
dg_result dgi_supersample_create(dg_context *ctx, int factor);
void dgi_supersample_destroy(dg_context *ctx);
/* After a loss: drop the dead context's supersampling objects, no GL sent. */
void dgi_supersample_forget(dg_context *ctx);
void dgi_supersample_resolve(dg_context *ctx);
/* Tests set this to make ES 2+ headless contexts supersample instead of
 * multisampling, as a true ES 2.0 driver without glBlitFramebuffer would. */
extern bool dgi_antialias_force_supersample;
/* Is the extension in the context's extension string? */
bool dgi_has_extension(const char *extensions, const char *name);
static inline bool dgi_is_fixed(const dg_context *ctx) { return ctx->backend == DG_BACKEND_FIXED; }
static inline bool dgi_is_shader(const dg_context *ctx) { return ctx->backend == DG_BACKEND_SHADER; }
/* The ES 3 API may be used (driver is 3.x and the profile is not ES 2). */
static inline bool dgi_es3(const dg_context *ctx) { return ctx->caps.es3; }

/* Backends release their caches at context destruction. */
void dgi_shader_backend_destroy(dg_context *ctx);
void dgi_fixed_backend_destroy(dg_context *ctx);

/* Every object made on ctx is attached once created (or once allocated) and
 * detached by its destroy after its last GL call; detaching an object that
 * was never attached (a create that failed early) does nothing. The last
 * detach frees a gone context. */
void dgi_context_attach(dg_context *ctx, const void *object);
void dgi_context_detach(dg_context *ctx, const void *object);
/* Is object attached to ctx, i.e. made on it and not destroyed? Effects
 * check what they reference but do not own (a projector's slide) with it. */
bool dgi_context_has(const dg_context *ctx, const void *object);
/* The context was destroyed (objects made on it are detached: their calls
 * return DG_ERR_NO_CONTEXT, their destroy frees host memory only). */
static inline bool dgi_context_gone(const dg_context *ctx) { return ctx && ctx->gone; }
/* Makes ctx current and tells whether it is lost (detecting the loss). */
bool dgi_context_lost(const dg_context *ctx);
/* Record a loss found by `how` (logged once). */
void dgi_context_mark_lost(dg_context *ctx, const char *how);

#define DGI_CHECK_CTX(ctx, fn)                                                          \
    do {                                                                                \
        if (!(ctx)) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: context is NULL", fn); \
        if ((ctx)->gone)                                                                \
            return dgi_fail(DG_ERR_NO_CONTEXT, "%s: its context was destroyed", fn);    \
        if (dgi_context_lost(ctx))                                                      \
            return dgi_fail(DG_ERR_CONTEXT_LOST, "%s: the GL context was lost", fn); \
    } while (0)
/* For entry points that take an object: its context must still exist. */
#define DGI_CHECK_ALIVE(ctx, fn)                                                        \
    do {                                                                                \
        if ((ctx) && (ctx)->gone)                                                       \
            return dgi_fail(DG_ERR_NO_CONTEXT, "%s: its context was destroyed", fn);    \
        if ((ctx) && dgi_context_lost(ctx))                                             \
            return dgi_fail(DG_ERR_CONTEXT_LOST, "%s: the GL context was lost", fn); \
    } while (0)

#endif
