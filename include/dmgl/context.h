/* DMGL contexts, capabilities and backend choice.
 *
 * A dg_context wraps one OpenGL ES context (created by DMGL through EGL or
 * GLFW, or adopted from the application) together with what it can do
 * (dg_caps) and the backend DMGL drives it with:
 *   - DG_BACKEND_FIXED:  OpenGL ES 1.1 fixed-function pipeline
 *   - DG_BACKEND_SHADER: OpenGL ES 2.0+ programmable pipeline, using ES 3.x
 *                        features only where the context has them.
 * The backend follows from the context; the caller's code is the same.
 */
#ifndef DMGL_CONTEXT_H
#define DMGL_CONTEXT_H

#include "dmgl/core.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct dg_context dg_context;

/** Which OpenGL ES version to ask for (or to restrict an adopted context to). */
typedef enum dg_profile {
    DG_PROFILE_DEFAULT = 0, /**< best available: ES 3.x, then 2.0, then 1.1   */
    DG_PROFILE_ES1,         /**< ES 1.1, fixed-function backend                */
    DG_PROFILE_ES2,         /**< ES 2.0 profile: every ES 3 feature refused,   */
                            /**< even on a 3.x driver                          */
    DG_PROFILE_ES3          /**< ES 3.0 or later                               */
} dg_profile;

typedef enum dg_backend {
    DG_BACKEND_NONE = 0,
    DG_BACKEND_FIXED,
    DG_BACKEND_SHADER
} dg_backend;

/** How DMGL obtains the context. */
typedef enum dg_platform {
    DG_PLATFORM_AUTO = 0,      /**< headless: surfaceless, then EGL device, then pbuffer */
    DG_PLATFORM_SURFACELESS,   /**< EGL_MESA_platform_surfaceless                        */
    DG_PLATFORM_DEVICE,        /**< EGL_EXT_platform_device (headless NVIDIA)            */
    DG_PLATFORM_PBUFFER,       /**< pbuffer on the default EGL display                   */
    DG_PLATFORM_WINDOW         /**< a GLFW window (needs DMGL built with GLFW)           */
} dg_platform;

typedef struct dg_context_desc {
    dg_profile profile;   /**< default: DG_PROFILE_DEFAULT                          */
    dg_platform platform; /**< default: DG_PLATFORM_AUTO (headless)                 */
    int width, height;    /**< default framebuffer / window size, default 256x256   */
    const char *title;    /**< window title (DG_PLATFORM_WINDOW), default "DMGL"    */
    bool visible;         /**< show the window (DG_PLATFORM_WINDOW)                 */
    bool debug_gl;        /**< check glGetError after each operation (always in Debug builds) */
    /** Anti-aliasing samples per pixel of the default framebuffer: 0 = the
     *  default, 4 where the context can; 1 = off; 2..16 (clamped to what the
     *  driver offers; dg_caps.samples and dg_caps.antialias say what was
     *  granted and how, and the log says it at creation). Headless ES 3
     *  contexts, and the ES 2.0 profile on a 3.x driver, draw into
     *  multisampled renderbuffers resolved by a blit when read
     *  (dg_read_pixels, dg_save_framebuffer_png); windows get a multisampled
     *  window config; headless ES 1.1 a multisampled pbuffer config where
     *  one really anti-aliases (checked at creation: Mesa's surfaceless
     *  pbuffers do not). Where none of these can be had (headless ES 1.1 on
     *  Mesa, an ES 2.0 driver without glBlitFramebuffer) the default
     *  framebuffer is supersampled: drawn at k times the size in each
     *  dimension, k = 2 for 2..15 samples (4 granted) and 4 for 16, and
     *  box-filtered to the real size when read. That is invisible to DMGL's
     *  API (sizes, viewports, read-back and effects are in the context's
     *  pixels); GL calls of the application's own on the default
     *  framebuffer see the k-times larger framebuffer. */
    int samples;
} dg_context_desc;

/** How the default framebuffer is anti-aliased (dg_caps.antialias). */
typedef enum dg_antialias {
    DG_ANTIALIAS_NONE = 0,     /**< not anti-aliased (samples 1, or none offered) */
    DG_ANTIALIAS_MULTISAMPLE,  /**< multisampled: renderbuffers resolved by a blit, or a multisampled config */
    DG_ANTIALIAS_SUPERSAMPLE   /**< drawn at k x k the size (samples = k*k) and box-filtered when read */
} dg_antialias;

/** What the context can do. Filled once at creation; ES 2.0 profile
 *  contexts report every ES 3 feature as absent. */
typedef struct dg_caps {
    int gl_major, gl_minor;          /**< ES version actually used (profile-capped) */
    int driver_major, driver_minor;  /**< ES version the driver reports             */
    char version[128];
    char renderer[128];
    char vendor[128];
    bool es3;                        /**< ES 3.0 features usable                   */
    bool es31, es32;
    bool npot;                       /**< full NPOT (mipmaps, repeat)              */
    bool cube_map;                   /**< cube map textures                         */
    bool cube_map_texgen;            /**< ES 1.1 OES_texture_cube_map reflection texgen */
    bool texture_combine;            /**< ES 1.1 GL_COMBINE texture env (core 1.1)  */
    bool texture_dot3;               /**< DOT3_RGB combine                          */
    bool fbo;                        /**< framebuffer objects                        */
    bool fbo_depth24;                /**< GL_DEPTH_COMPONENT24 renderbuffer          */
    bool fbo_packed_depth_stencil;   /**< GL_DEPTH24_STENCIL8                        */
    bool fbo_separate_depth_stencil; /**< depth24 + stencil8 renderbuffers together  */
    bool depth_texture;
    bool float_texture;              /**< RGBA32F sampling                           */
    bool half_float_texture;         /**< RGBA16F sampling                           */
    bool float_linear;               /**< linear filtering of 32F textures           */
    bool half_float_linear;          /**< linear filtering of 16F textures           */
    bool float_render;               /**< RGBA32F colour attachment                  */
    bool half_float_render;          /**< RGBA16F colour attachment                  */
    bool texture_3d;                 /**< 3D textures                                */
    bool instancing;                 /**< instanced draws                            */
    bool vertex_array_object;
    bool uint_index;                 /**< 32-bit indices                             */
    bool highp_fragment;             /**< highp float in fragment shaders            */
    bool multiple_render_targets;
    bool standard_derivatives;       /**< dFdx/dFdy/fwidth in fragment shaders      */
    int max_texture_size;
    int max_cube_map_size;
    int max_3d_texture_size;
    int max_texture_units;           /**< fixed: texture units; shader: fragment image units */
    int max_renderbuffer_size;
    int stencil_bits;                /**< of the default framebuffer                 */
    int depth_bits;
    int samples;                     /**< samples per pixel of the default framebuffer (1: no AA) */
    int max_samples;                 /**< most samples a render target may have (1: none)   */
    dg_antialias antialias;          /**< how the default framebuffer gets its samples      */
    bool software_rasterizer;        /**< the renderer rasterises on the CPU (Mesa
                                          llvmpipe or softpipe, SwiftShader)         */
} dg_caps;

/** Create a context as desc says (desc may be NULL for the defaults). */
DG_API dg_result dg_context_create(const dg_context_desc *desc, dg_context **out);
/** Adopt the application's current OpenGL ES context (Android, iOS, SDL, a
 *  browser). profile may cap it (DG_PROFILE_ES2 on a 3.x context). DMGL never
 *  destroys or unbinds an adopted context. */
DG_API dg_result dg_context_create_from_current(dg_profile profile, dg_context **out);
/** Destroy everything the context owns. NULL is ignored. */
DG_API void dg_context_destroy(dg_context *ctx);
/** Make the context current on this thread. */
DG_API dg_result dg_context_make_current(dg_context *ctx);
/** GL state cache. DMGL remembers the GL state it sets on its context
 *  (bindings, enables, blend/depth/stencil state, viewport, uniforms, the
 *  ES 1.1 fixed-function state) and sends only what changes, so it assumes
 *  that nobody else changes that state between its calls. An application
 *  that calls GL itself on a DMGL context (an adopted one, or its own
 *  drawing between DMGL calls) calls this after its own GL calls and before
 *  the next DMGL call: everything is then taken as unknown, the next setters
 *  are sent and the few queries DMGL needs ask GL once. Switching contexts
 *  with dg_context_make_current needs no reset (the state is per context).
 *  DMGL also sends some state only when a draw needs it (program, enables,
 *  vertex arrays and buffers, depth mask, blend function), so between DMGL
 *  calls GL holds what DMGL's last draw used, not necessarily its defaults;
 *  the reset sends what is pending first. Two DMGL contexts on one GL
 *  context (an adopted one beside its owner) reset each other's cache by
 *  themselves. NULL or a destroyed context is ignored. */
DG_API void dg_context_reset_gl_state_cache(dg_context *ctx);

/** Context loss and restore (docs/guide/errors.md, "Context loss").
 *  Tell DMGL its GL context is gone, when the platform says so before DMGL
 *  can see it (the browser's webglcontextlost, Android's onPause taking the
 *  EGL context): from then on calls return DG_ERR_CONTEXT_LOST and send no
 *  GL until dg_context_restore. NULL or a lost context is ignored. */
DG_API void dg_context_notify_lost(dg_context *ctx);
/** Is the context lost? Checks now (makes it current), so a loss DMGL has
 *  not met yet is found here. False for NULL. */
DG_API bool dg_context_is_lost(const dg_context *ctx);
/** After DG_ERR_CONTEXT_LOST: give the context a GL context again and
 *  recreate every GPU object made on it, in place (the application's
 *  pointers stay valid), from what DMGL keeps on the CPU. An adopted
 *  context (dg_context_create_from_current) takes the GL context current
 *  on this thread, which the application made (same ES version and
 *  profile); a context DMGL made gets a new one of the same kind (headless
 *  only: a window context returns DG_ERR_UNSUPPORTED). Meshes, textures
 *  made from pixels or images (unless made with no_restore_copy),
 *  programs, effect objects and volume renderers come back as they were;
 *  render targets and textures drawn into come back cleared; GPU fluid
 *  fields come back from their last dg_fluid2d_snapshot /
 *  dg_fluid3d_snapshot, or zero without one. Returns DG_OK when the
 *  context was not lost (nothing to do). When objects could not be brought
 *  back whole (a no_restore_copy texture, cleared to zero), the context is
 *  still restored and usable, and the call returns DG_ERR_STATE naming the
 *  first such object. Other errors (no GL context current, a different ES
 *  version) leave it lost; call again once that is put right. */
DG_API dg_result dg_context_restore(dg_context *ctx);

DG_API const dg_caps *dg_context_caps(const dg_context *ctx);
DG_API dg_backend dg_context_backend(const dg_context *ctx);
DG_API dg_profile dg_context_profile(const dg_context *ctx);
/** "es1", "es2" or "es3". */
DG_API const char *dg_profile_name(dg_profile profile);
/** Parse "es1", "es2", "es3" (or "default"); false if unknown. */
DG_API bool dg_profile_parse(const char *name, dg_profile *out);
DG_API const char *dg_backend_name(dg_backend backend);
/** Which EGL platform served the context ("surfaceless", "device", "pbuffer", "window", "adopted"). */
DG_API const char *dg_context_platform_name(const dg_context *ctx);
/** Size of the default framebuffer. */
DG_API void dg_context_size(const dg_context *ctx, int *width, int *height);

/** The viewport of the bound framebuffer (x, y, width, height) in the
 *  caller's pixels: for the default framebuffer the context's, even when it
 *  is supersampled (dg_context_desc.samples), as dg_read_pixels takes them. */
DG_API void dg_context_viewport(const dg_context *ctx, int viewport[4]);
/** Bind the default framebuffer (or window) and set its viewport. */
DG_API dg_result dg_context_bind_default(dg_context *ctx);
/** Present the window's back buffer (no-op headless). */
DG_API dg_result dg_context_swap(dg_context *ctx);
/** True when a window context was asked to close. */
DG_API bool dg_context_should_close(const dg_context *ctx);
/** Native window (GLFWwindow *) of a window context, NULL otherwise. */
DG_API void *dg_context_native_window(const dg_context *ctx);

/** Wait for the GPU (glFinish) and return the seconds since the last call
 *  (or since creation), so frame times include the GPU's work. */
DG_API double dg_context_finish_frame(dg_context *ctx);
/** Monotonic time in seconds. */
DG_API double dg_time_seconds(void);

/** GL calls by kind. */
typedef enum dg_gl_call_kind {
    DG_GL_CALL_STATE,   /**< binds, enables, blend/depth/stencil, viewport, programs, fixed-function state */
    DG_GL_CALL_VERTEX,  /**< vertex attribute and client array set-up, vertex arrays */
    DG_GL_CALL_UNIFORM, /**< glUniform* */
    DG_GL_CALL_DRAW,    /**< glDraw*, glClear, glBlitFramebuffer */
    DG_GL_CALL_QUERY,   /**< glGet*, glGetError, glIs*, framebuffer status, glReadPixels */
    DG_GL_CALL_UPLOAD,  /**< texture and buffer data, mipmap generation */
    DG_GL_CALL_OTHER,   /**< object creation and deletion, shaders, flush/finish */
    DG_GL_CALL_KIND_COUNT
} dg_gl_call_kind;
/** GL calls DMGL made in a context's last finished frame: between the last
 *  two dg_context_finish_frame calls, including the first one's glFinish.
 *  Redundant calls set state that was already set (or a uniform at location
 *  -1): what a state cache would save. */
typedef struct dg_gl_stats {
    int frames; /**< frames counted so far (0: none finished since counting began) */
    int calls;
    int by_kind[DG_GL_CALL_KIND_COUNT];
    int redundant;
    int redundant_by_kind[DG_GL_CALL_KIND_COUNT];
    /** State set back to its value before the last change (a set-and-restore
     *  pair: a state cache that stops restoring saves these too). */
    int reverted;
    int reverted_by_kind[DG_GL_CALL_KIND_COUNT];
} dg_gl_stats;
/** Switch GL call counting on or off for the process (off by default; a
 *  build without DMGL_GL_COUNT returns false and counts nothing). Counts are
 *  kept per thread, so contexts used in turn on one thread each get theirs
 *  as long as each frame ends with dg_context_finish_frame on its context. */
DG_API bool dg_gl_count_enable(bool on);
/** The last finished frame's GL calls (all zero before one). DG_ERR_UNSUPPORTED
 *  when DMGL was built without DMGL_GL_COUNT. */
DG_API dg_result dg_context_gl_stats(const dg_context *ctx, dg_gl_stats *out);
/** "state", "vertex", "uniform", "draw", "query", "upload", "other". */
DG_API const char *dg_gl_call_kind_name(dg_gl_call_kind kind);

/** Clear colour, depth and stencil of whatever framebuffer is bound. */
DG_API void dg_clear(dg_context *ctx, float r, float g, float b, float a);

/** Check the GL error flag and report it under operation's name. */
DG_API dg_result dg_context_check_gl(dg_context *ctx, const char *operation);

#ifdef __cplusplus
}
#endif
#endif
