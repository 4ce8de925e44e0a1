/* Context creation (EGL surfaceless / device / pbuffer, GLFW window, or
 * adoption of the application's context), capabilities and backend choice. */
#include "core/context_internal.h"
#include "core/gl_count.h"
#include "core/gl_feedback.h"
#include "core/window.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <string.h>
#include <stdlib.h>
#include <time.h>
#include <unistd.h>

/* ---- EGL displays are process-wide: eglGetPlatformDisplay returns the
 * same handle to every caller, and eglTerminate would tear down every other
 * context on it (the application's included). DMGL therefore initialises a
 * display once and never terminates it; the counts only track our use. ---- */

#define DGI_MAX_DISPLAYS 8
static EGLDisplay g_displays[DGI_MAX_DISPLAYS];
static int g_display_count;
static pthread_mutex_t g_display_lock = PTHREAD_MUTEX_INITIALIZER;

static bool display_acquire(EGLDisplay dpy) {
    pthread_mutex_lock(&g_display_lock);
    for (int i = 0; i < g_display_count; ++i)
        if (g_displays[i] == dpy) {
            pthread_mutex_unlock(&g_display_lock);
            return true;
        }
    EGLint major = 0, minor = 0;
    bool ok = g_display_count < DGI_MAX_DISPLAYS && eglInitialize(dpy, &major, &minor);
    if (ok) g_displays[g_display_count++] = dpy;
    pthread_mutex_unlock(&g_display_lock);
    return ok;
}

bool dgi_has_extension(const char *exts, const char *name) {
    if (!exts || !name) return false;
    size_t n = strlen(name);
    for (const char *p = exts; (p = strstr(p, name)) != NULL; p += n) {
        bool start_ok = p == exts || p[-1] == ' ';
        bool end_ok = p[n] == ' ' || p[n] == '\0';
        if (start_ok && end_ok) return true;
    }
    return false;
}

double dg_time_seconds(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

const char *dg_profile_name(dg_profile p) {
    switch (p) {
    case DG_PROFILE_ES1: return "es1";
    case DG_PROFILE_ES2: return "es2";
    case DG_PROFILE_ES3: return "es3";
    default: return "default";
    }
}

bool dg_profile_parse(const char *name, dg_profile *out) {
    if (!name || !out) return false;
    if (!strcmp(name, "es1")) *out = DG_PROFILE_ES1;
    else if (!strcmp(name, "es2")) *out = DG_PROFILE_ES2;
    else if (!strcmp(name, "es3")) *out = DG_PROFILE_ES3;
    else if (!strcmp(name, "default")) *out = DG_PROFILE_DEFAULT;
    else return false;
    return true;
}

const char *dg_backend_name(dg_backend b) {
    switch (b) {
    case DG_BACKEND_FIXED: return "fixed";
    case DG_BACKEND_SHADER: return "shader";
    default: return "none";
    }
}

/* ---- EGL helpers ------------------------------------------------------ */

static const char *egl_error_name(EGLint e) {
    switch (e) {
    case EGL_SUCCESS: return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED: return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS: return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC: return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE: return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG: return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT: return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY: return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH: return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER: return "EGL_BAD_PARAMETER";
    case EGL_BAD_SURFACE: return "EGL_BAD_SURFACE";
    default: return "EGL error";
    }
}

static EGLDisplay platform_display(EGLenum platform, void *native) {
    PFNEGLGETPLATFORMDISPLAYEXTPROC get =
        (PFNEGLGETPLATFORMDISPLAYEXTPROC)eglGetProcAddress("eglGetPlatformDisplayEXT");
    if (!get) return EGL_NO_DISPLAY;
    return get(platform, native, NULL);
}

static EGLDisplay device_display(void) {
    PFNEGLQUERYDEVICESEXTPROC query = (PFNEGLQUERYDEVICESEXTPROC)eglGetProcAddress("eglQueryDevicesEXT");
    if (!query) return EGL_NO_DISPLAY;
    EGLDeviceEXT devices[8];
    EGLint count = 0;
    if (!query(8, devices, &count) || count <= 0) return EGL_NO_DISPLAY;
    /* Prefer a hardware device: Mesa lists its software device too. */
    PFNEGLQUERYDEVICESTRINGEXTPROC qstr =
        (PFNEGLQUERYDEVICESTRINGEXTPROC)eglGetProcAddress("eglQueryDeviceStringEXT");
    int pick = 0;
    for (int i = 0; i < count && qstr; ++i) {
        const char *ext = qstr(devices[i], EGL_EXTENSIONS);
        if (!dgi_has_extension(ext, "EGL_MESA_device_software")) {
            pick = i;
            break;
        }
    }
    return platform_display(EGL_PLATFORM_DEVICE_EXT, devices[pick]);
}

/* Create an EGL context of the requested ES major version on dpy. */
static dg_result egl_create(dg_context *ctx, EGLDisplay dpy, bool pbuffer, int es_major, int samples) {
    if (!display_acquire(dpy))
        return dgi_fail(DG_ERR_NO_CONTEXT, "eglInitialize failed (%s)", egl_error_name(eglGetError()));
    ctx->display = dpy;
    EGLint renderable = es_major == 1 ? EGL_OPENGL_ES_BIT : es_major == 2 ? EGL_OPENGL_ES2_BIT : 0x40 /* ES3 */;
    EGLint attribs[] = {EGL_RENDERABLE_TYPE, renderable,
                        EGL_SURFACE_TYPE, pbuffer ? EGL_PBUFFER_BIT : EGL_DONT_CARE,
                        EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8, EGL_BLUE_SIZE, 8, EGL_ALPHA_SIZE, 8,
                        EGL_DEPTH_SIZE, pbuffer ? 24 : 0, EGL_STENCIL_SIZE, pbuffer ? 8 : 0,
                        EGL_SAMPLE_BUFFERS, samples > 1 ? 1 : 0, EGL_SAMPLES, samples > 1 ? samples : 0,
                        EGL_NONE};
    EGLConfig config;
    EGLint n = 0;
    if (!eglChooseConfig(dpy, attribs, &config, 1, &n) || n < 1)
        return dgi_fail(DG_ERR_NO_CONTEXT, "no EGL config for OpenGL ES %d%s", es_major,
                        samples > 1 ? " with multisampling" : "");
    if (!eglBindAPI(EGL_OPENGL_ES_API)) return dgi_fail(DG_ERR_NO_CONTEXT, "eglBindAPI(EGL_OPENGL_ES_API) failed");
    EGLint cattribs[] = {EGL_CONTEXT_CLIENT_VERSION, es_major, EGL_NONE};
    ctx->egl_context = eglCreateContext(dpy, config, EGL_NO_CONTEXT, cattribs);
    if (ctx->egl_context == EGL_NO_CONTEXT)
        return dgi_fail(DG_ERR_NO_CONTEXT, "eglCreateContext(ES %d) failed (%s)", es_major,
                        egl_error_name(eglGetError()));
    ctx->surface = EGL_NO_SURFACE;
    if (pbuffer) {
#if defined(__EMSCRIPTEN__) /* its EGL has no pbuffers; the web adopts the page's WebGL context */
        return dgi_fail(DG_ERR_UNSUPPORTED, "no EGL pbuffers on the web: adopt the page's WebGL context");
#else
        EGLint sattribs[] = {EGL_WIDTH, ctx->width, EGL_HEIGHT, ctx->height, EGL_NONE};
        ctx->surface = eglCreatePbufferSurface(dpy, config, sattribs);
        if (ctx->surface == EGL_NO_SURFACE)
            return dgi_fail(DG_ERR_NO_CONTEXT, "eglCreatePbufferSurface failed (%s)", egl_error_name(eglGetError()));
#endif
    }
    if (!eglMakeCurrent(dpy, ctx->surface, ctx->surface, ctx->egl_context))
        return dgi_fail(DG_ERR_NO_CONTEXT, "eglMakeCurrent failed (%s)", egl_error_name(eglGetError()));
    return DG_OK;
}

static void egl_destroy(dg_context *ctx) {
    if (ctx->display == EGL_NO_DISPLAY || ctx->display == NULL) return;
    eglMakeCurrent(ctx->display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (ctx->surface != EGL_NO_SURFACE) eglDestroySurface(ctx->display, ctx->surface);
    if (ctx->egl_context != EGL_NO_CONTEXT) eglDestroyContext(ctx->display, ctx->egl_context);
    ctx->surface = EGL_NO_SURFACE;
    ctx->egl_context = EGL_NO_CONTEXT;
    ctx->display = EGL_NO_DISPLAY;
}

/* ctx's GL state cache is the one in use on this thread (core/gl_cache.h). */
static void use_gl_cache(dg_context *ctx) {
    dgi_gl_cache_use(&ctx->glc, ctx->window ? ctx->window : (void *)ctx->egl_context);
}

/* ---- FBO entry points: core on ES 2/3, OES on ES 1.1 ------------------ */

static void load_fbo_api(dg_context *ctx) {
    dgi_fbo_api *f = &ctx->fbo;
    if (ctx->backend == DG_BACKEND_SHADER) {
        f->gen_framebuffers = glGenFramebuffers;
        f->delete_framebuffers = glDeleteFramebuffers;
        f->bind_framebuffer = glBindFramebuffer;
        f->framebuffer_texture_2d = glFramebufferTexture2D;
        f->framebuffer_renderbuffer = glFramebufferRenderbuffer;
        f->check_framebuffer_status = glCheckFramebufferStatus;
        f->gen_renderbuffers = glGenRenderbuffers;
        f->delete_renderbuffers = glDeleteRenderbuffers;
        f->bind_renderbuffer = glBindRenderbuffer;
        f->renderbuffer_storage = glRenderbufferStorage;
        f->generate_mipmap = glGenerateMipmap;
        return;
    }
    f->gen_framebuffers = (void (*)(GLsizei, GLuint *))eglGetProcAddress("glGenFramebuffersOES");
    f->delete_framebuffers = (void (*)(GLsizei, const GLuint *))eglGetProcAddress("glDeleteFramebuffersOES");
    f->bind_framebuffer = (void (*)(GLenum, GLuint))eglGetProcAddress("glBindFramebufferOES");
    f->framebuffer_texture_2d =
        (void (*)(GLenum, GLenum, GLenum, GLuint, GLint))eglGetProcAddress("glFramebufferTexture2DOES");
    f->framebuffer_renderbuffer =
        (void (*)(GLenum, GLenum, GLenum, GLuint))eglGetProcAddress("glFramebufferRenderbufferOES");
    f->check_framebuffer_status = (GLenum(*)(GLenum))eglGetProcAddress("glCheckFramebufferStatusOES");
    f->gen_renderbuffers = (void (*)(GLsizei, GLuint *))eglGetProcAddress("glGenRenderbuffersOES");
    f->delete_renderbuffers = (void (*)(GLsizei, const GLuint *))eglGetProcAddress("glDeleteRenderbuffersOES");
    f->bind_renderbuffer = (void (*)(GLenum, GLuint))eglGetProcAddress("glBindRenderbufferOES");
    f->renderbuffer_storage = (void (*)(GLenum, GLenum, GLsizei, GLsizei))eglGetProcAddress("glRenderbufferStorageOES");
    f->generate_mipmap = (void (*)(GLenum))eglGetProcAddress("glGenerateMipmapOES");
    /* the binds and deletes go through the state cache (core/gl_cache.h) */
    if (f->bind_framebuffer) {
        dgi_gl_cache_real_bind_framebuffer_oes = (void (*)(unsigned, unsigned))f->bind_framebuffer;
        f->bind_framebuffer = dgi_gl_cache_glBindFramebufferOES;
    }
    if (f->bind_renderbuffer) {
        dgi_gl_cache_real_bind_renderbuffer_oes = (void (*)(unsigned, unsigned))f->bind_renderbuffer;
        f->bind_renderbuffer = dgi_gl_cache_glBindRenderbufferOES;
    }
    if (f->delete_framebuffers) {
        dgi_gl_cache_real_delete_framebuffers_oes = (void (*)(int, const unsigned *))f->delete_framebuffers;
        f->delete_framebuffers = dgi_gl_cache_glDeleteFramebuffersOES;
    }
    if (f->delete_renderbuffers) {
        dgi_gl_cache_real_delete_renderbuffers_oes = (void (*)(int, const unsigned *))f->delete_renderbuffers;
        f->delete_renderbuffers = dgi_gl_cache_glDeleteRenderbuffersOES;
    }
}

/* Try a framebuffer with separate depth24 and stencil8 renderbuffers: some
 * drivers (this Mesa on ES 1.1) report the combination incomplete. */
static bool probe_separate_depth_stencil(dg_context *ctx) {
    dgi_fbo_api *f = &ctx->fbo;
    if (!f->gen_framebuffers || !f->gen_renderbuffers) return false;
    GLuint fb = 0, rb[3] = {0, 0, 0};
    f->gen_framebuffers(1, &fb);
    f->gen_renderbuffers(3, rb);
    f->bind_framebuffer(GL_FRAMEBUFFER, fb);
    f->bind_renderbuffer(GL_RENDERBUFFER, rb[0]);
    f->renderbuffer_storage(GL_RENDERBUFFER, GL_RGBA4, 4, 4);
    f->framebuffer_renderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb[0]);
    f->bind_renderbuffer(GL_RENDERBUFFER, rb[1]);
    f->renderbuffer_storage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24_OES, 4, 4);
    f->framebuffer_renderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, rb[1]);
    f->bind_renderbuffer(GL_RENDERBUFFER, rb[2]);
    f->renderbuffer_storage(GL_RENDERBUFFER, GL_STENCIL_INDEX8_OES, 4, 4);
    f->framebuffer_renderbuffer(GL_FRAMEBUFFER, GL_STENCIL_ATTACHMENT, GL_RENDERBUFFER, rb[2]);
    bool ok = f->check_framebuffer_status(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
    f->bind_framebuffer(GL_FRAMEBUFFER, 0);
    f->delete_renderbuffers(3, rb);
    f->delete_framebuffers(1, &fb);
    while (glGetError() != GL_NO_ERROR) {
    }
    return ok;
}

/* Can a texture of this format be a complete colour attachment? */
static bool probe_color_renderable(dg_context *ctx, GLint internal, GLenum format, GLenum type) {
    dgi_fbo_api *f = &ctx->fbo;
    while (glGetError() != GL_NO_ERROR) {
    }
    GLuint tex = 0, fb = 0;
    glGenTextures(1, &tex);
    glBindTexture(GL_TEXTURE_2D, tex);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexImage2D(GL_TEXTURE_2D, 0, internal, 4, 4, 0, format, type, NULL);
    bool ok = glGetError() == GL_NO_ERROR;
    if (ok) {
        f->gen_framebuffers(1, &fb);
        f->bind_framebuffer(GL_FRAMEBUFFER, fb);
        f->framebuffer_texture_2d(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, tex, 0);
        ok = f->check_framebuffer_status(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
        f->bind_framebuffer(GL_FRAMEBUFFER, 0);
        f->delete_framebuffers(1, &fb);
    }
    glBindTexture(GL_TEXTURE_2D, 0);
    glDeleteTextures(1, &tex);
    while (glGetError() != GL_NO_ERROR) {
    }
    return ok;
}

static void copy_gl_string(char *dst, size_t n, GLenum name) {
    const char *s = (const char *)glGetString(name);
    snprintf(dst, n, "%s", s ? s : "");
}

/* Fill ctx->caps from the current GL context, capped by the profile.
 * ~110 lines: one pass down the caps record in its declared order (profile,
 * backend, features, limits, render-format probes); the later steps read the
 * earlier ones' results, so each part stays beside the field it fills. */

static dg_result read_caps(dg_context *ctx) {
    dg_caps *c = &ctx->caps;
    memset(c, 0, sizeof *c);
    copy_gl_string(c->version, sizeof c->version, GL_VERSION);
    copy_gl_string(c->renderer, sizeof c->renderer, GL_RENDERER);
    copy_gl_string(c->vendor, sizeof c->vendor, GL_VENDOR);
    const char *exts = (const char *)glGetString(GL_EXTENSIONS);
    if (!exts) exts = "";

    const char *v = c->version;
    const char *num = strpbrk(v, "0123456789");
    int maj = 0, min = 0;
    if (!num || sscanf(num, "%d.%d", &maj, &min) != 2)
        return dgi_fail(DG_ERR_NO_CONTEXT, "unrecognised GL_VERSION \"%s\"", v);
    bool is_cm = strstr(v, "ES-CM") != NULL || strstr(v, "ES-CL") != NULL || maj == 1;
    c->driver_major = maj;
    c->driver_minor = min;

    if (ctx->profile == DG_PROFILE_ES1 && !is_cm)
        return dgi_fail(DG_ERR_UNSUPPORTED, "asked for OpenGL ES 1.1 but the context is \"%s\"", v);
    if (ctx->profile != DG_PROFILE_ES1 && is_cm) {
        if (ctx->profile == DG_PROFILE_DEFAULT) ctx->profile = DG_PROFILE_ES1;
        else return dgi_fail(DG_ERR_UNSUPPORTED, "asked for %s but the context is \"%s\"",
                             dg_profile_name(ctx->profile), v);
    }
    if (ctx->profile == DG_PROFILE_ES3 && maj < 3)
        return dgi_fail(DG_ERR_UNSUPPORTED, "asked for OpenGL ES 3 but the context is \"%s\"", v);
    if (ctx->profile == DG_PROFILE_DEFAULT) ctx->profile = maj >= 3 ? DG_PROFILE_ES3 : DG_PROFILE_ES2;

    ctx->backend = ctx->profile == DG_PROFILE_ES1 ? DG_BACKEND_FIXED : DG_BACKEND_SHADER;
#if !defined(DMGL_HAVE_FIXED)
    if (ctx->backend == DG_BACKEND_FIXED)
        return dgi_fail(DG_ERR_UNSUPPORTED, "DMGL was built without the fixed-function (ES 1.1) backend");
#endif
    bool es3 = ctx->profile == DG_PROFILE_ES3;
    bool es2 = ctx->profile == DG_PROFILE_ES2;
    bool es1 = ctx->profile == DG_PROFILE_ES1;
    c->gl_major = es1 ? 1 : es2 ? 2 : maj;
    c->gl_minor = es1 ? 1 : es2 ? 0 : min;
    c->es3 = es3;
    c->es31 = es3 && (maj > 3 || min >= 1);
    c->es32 = es3 && (maj > 3 || min >= 2);

    load_fbo_api(ctx);
    if (!ctx->fbo.gen_framebuffers && !es1) return dgi_fail(DG_ERR_NO_CONTEXT, "no framebuffer entry points");

    c->npot = es3 || dgi_has_extension(exts, "GL_OES_texture_npot") || dgi_has_extension(exts, "GL_ARB_texture_non_power_of_two");
    c->cube_map = !es1 || dgi_has_extension(exts, "GL_OES_texture_cube_map");
    c->cube_map_texgen = es1 && dgi_has_extension(exts, "GL_OES_texture_cube_map");
    c->texture_combine = es1;
    c->texture_dot3 = es1;
    c->fbo = !es1 || (dgi_has_extension(exts, "GL_OES_framebuffer_object") && ctx->fbo.gen_framebuffers);
    c->fbo_depth24 = es3 || dgi_has_extension(exts, "GL_OES_depth24");
    c->fbo_packed_depth_stencil = es3 || dgi_has_extension(exts, "GL_OES_packed_depth_stencil");
    c->depth_texture = es3 || dgi_has_extension(exts, "GL_OES_depth_texture");
    if (es1) c->depth_texture = false; /* the fixed pipeline cannot compare depth */
    c->float_texture = es3 || dgi_has_extension(exts, "GL_OES_texture_float");
    c->half_float_texture = es3 || dgi_has_extension(exts, "GL_OES_texture_half_float");
    if (es1) c->float_texture = c->half_float_texture = false;
    c->float_linear = c->float_texture && dgi_has_extension(exts, "GL_OES_texture_float_linear");
    c->half_float_linear = c->half_float_texture && (es3 || dgi_has_extension(exts, "GL_OES_texture_half_float_linear"));
    c->texture_3d = es3;
    c->instancing = es3;
    c->vertex_array_object = es3;
    c->multiple_render_targets = es3;
    c->standard_derivatives = es3 || (es2 && dgi_has_extension(exts, "GL_OES_standard_derivatives"));
    c->uint_index = es3 || dgi_has_extension(exts, "GL_OES_element_index_uint");
    c->software_rasterizer = strstr(c->renderer, "llvmpipe") || strstr(c->renderer, "softpipe") || strstr(c->renderer, "SwiftShader");
    dgi_quirks_init(&ctx->quirks, c->renderer);

    glGetIntegerv(GL_MAX_TEXTURE_SIZE, &c->max_texture_size);
    if (c->cube_map) glGetIntegerv(GL_MAX_CUBE_MAP_TEXTURE_SIZE, &c->max_cube_map_size);
    if (es3) glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &c->max_3d_texture_size);
#if defined(DMGL_HAVE_FIXED)
    if (es1) glGetIntegerv(GL_MAX_TEXTURE_UNITS, &c->max_texture_units);
    else
#endif
        glGetIntegerv(GL_MAX_TEXTURE_IMAGE_UNITS, &c->max_texture_units);
    if (c->fbo) glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &c->max_renderbuffer_size);
    c->max_samples = 1;
    if (es3) glGetIntegerv(GL_MAX_SAMPLES, &c->max_samples);
    if (c->max_samples < 1) c->max_samples = 1;
    if (!es1) {
        GLint range[2] = {0, 0}, precision = 0;
        glGetShaderPrecisionFormat(GL_FRAGMENT_SHADER, GL_HIGH_FLOAT, range, &precision);
        c->highp_fragment = precision > 0;
    }
    while (glGetError() != GL_NO_ERROR) {
    }

    if (c->fbo) {
        c->fbo_separate_depth_stencil =
            c->fbo_depth24 && (es3 || dgi_has_extension(exts, "GL_OES_stencil8")) && probe_separate_depth_stencil(ctx);
        /* Probe float render targets by completeness: the extension strings
         * of a capped ES 2 profile cannot be trusted to mean ES 2 behaviour. */
        if (es3) {
            c->float_render = dgi_has_extension(exts, "GL_EXT_color_buffer_float") &&
                              probe_color_renderable(ctx, GL_RGBA32F, GL_RGBA, GL_FLOAT);
            c->half_float_render = (dgi_has_extension(exts, "GL_EXT_color_buffer_float") ||
                                    dgi_has_extension(exts, "GL_EXT_color_buffer_half_float")) &&
                                   probe_color_renderable(ctx, GL_RGBA16F, GL_RGBA, GL_HALF_FLOAT);
        } else if (es2) {
            /* ES 2: only the ES 2 extensions count (EXT_color_buffer_float is ES 3). */
            c->half_float_render = c->half_float_texture &&
                                   dgi_has_extension(exts, "GL_EXT_color_buffer_half_float") &&
                                   probe_color_renderable(ctx, GL_RGBA, GL_RGBA, GL_HALF_FLOAT_OES);
            c->float_render = false;
        }
    }
    return DG_OK;
}

/* ---- the headless default framebuffer --------------------------------- */

/* ES 3: the default FBO (bound, its renderbuffers named) gets multisampled
 * colour and depth-stencil; reads resolve it into a single-sample FBO. */
static dg_result create_default_fbo_multisampled(dg_context *ctx) {
    GLint max_samples = 1;
    glGetIntegerv(GL_MAX_SAMPLES, &max_samples); /* the driver's, also under the ES 2.0 profile */
    int samples = ctx->samples_wanted < max_samples ? ctx->samples_wanted : max_samples;
    glBindRenderbuffer(GL_RENDERBUFFER, ctx->default_color_rb);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA8, ctx->width, ctx->height);
    GLint granted = 0;
    glGetRenderbufferParameteriv(GL_RENDERBUFFER, GL_RENDERBUFFER_SAMPLES, &granted);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, ctx->default_color_rb);
    glBindRenderbuffer(GL_RENDERBUFFER, ctx->default_depth_rb);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH24_STENCIL8, ctx->width, ctx->height);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER, ctx->default_depth_rb);
    GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE)
        return dgi_fail(DG_ERR_UNSUPPORTED, "multisampled default framebuffer incomplete (status 0x%04x)", status);
    glGenFramebuffers(1, &ctx->default_resolve_fbo);
    glGenRenderbuffers(1, &ctx->default_resolve_rb);
    glBindFramebuffer(GL_FRAMEBUFFER, ctx->default_resolve_fbo);
    glBindRenderbuffer(GL_RENDERBUFFER, ctx->default_resolve_rb);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, ctx->width, ctx->height);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, ctx->default_resolve_rb);
    status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    glBindFramebuffer(GL_FRAMEBUFFER, ctx->default_fbo);
    if (status != GL_FRAMEBUFFER_COMPLETE)
        return dgi_fail(DG_ERR_UNSUPPORTED, "resolve framebuffer incomplete (status 0x%04x)", status);
    ctx->caps.samples = granted > 1 ? granted : samples;
    ctx->caps.antialias = ctx->caps.samples > 1 ? DG_ANTIALIAS_MULTISAMPLE : DG_ANTIALIAS_NONE;
    ctx->caps.stencil_bits = 8;
    ctx->caps.depth_bits = 24;
    return dgi_gl_check_always(ctx, "create multisampled default framebuffer");
}

/* How a headless default framebuffer is anti-aliased: decided here only.
 * ES 2+ on a 3.x driver multisamples renderbuffers resolved by
 * glBlitFramebuffer; so does the ES 2.0 profile, whose default FBO stands
 * in for the multisampled window or pbuffer an ES 2 device would have,
 * while nothing of ES 3 is offered to its draws. ES 1.1 (whose multisampled
 * pbuffer, where one really anti-aliases, never comes here) and a true ES
 * 2.0 driver supersample (core/supersample.c). EXT_multisampled_render_to_
 * texture would suit such an ES 2 driver better, but llvmpipe does not
 * offer it, so there is no path for it that could be tested.
 * dgi_antialias_force_supersample makes ES 2+ supersample (tests). */
static dg_antialias pick_antialias(const dg_context *ctx) {
    if (ctx->samples_wanted <= 1) return DG_ANTIALIAS_NONE;
    bool blit = ctx->backend == DG_BACKEND_SHADER && ctx->caps.driver_major >= 3;
    if (blit && !dgi_antialias_force_supersample) return DG_ANTIALIAS_MULTISAMPLE;
    return DG_ANTIALIAS_SUPERSAMPLE;
}

static dg_result create_default_fbo(dg_context *ctx) {
    dgi_fbo_api *f = &ctx->fbo;
    if (!ctx->caps.fbo)
        return dgi_fail(DG_ERR_UNSUPPORTED, "headless context without framebuffer objects (GL_OES_framebuffer_object missing)");
    ctx->caps.samples = 1;
    ctx->caps.antialias = DG_ANTIALIAS_NONE;
    dg_antialias method = pick_antialias(ctx);
    if (method == DG_ANTIALIAS_SUPERSAMPLE) {
        int factor = dgi_supersample_factor(ctx, ctx->samples_wanted);
        if (factor > 1) return dgi_supersample_create(ctx, factor);
        dgi_log(DG_LOG_INFO, "headless %s context: %dx%d is too large to supersample; no anti-aliasing",
                dg_profile_name(ctx->profile), ctx->width, ctx->height);
    }
    GLuint rb[2];
    f->gen_framebuffers(1, &ctx->default_fbo);
    f->gen_renderbuffers(2, rb);
    ctx->default_color_rb = rb[0];
    ctx->default_depth_rb = rb[1];
    f->bind_framebuffer(GL_FRAMEBUFFER, ctx->default_fbo);
    if (method == DG_ANTIALIAS_MULTISAMPLE) return create_default_fbo_multisampled(ctx);
    f->bind_renderbuffer(GL_RENDERBUFFER, rb[0]);
    f->renderbuffer_storage(GL_RENDERBUFFER, ctx->backend == DG_BACKEND_FIXED ? GL_RGBA8_OES : GL_RGBA8, ctx->width, ctx->height);
    f->framebuffer_renderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb[0]);
    f->bind_renderbuffer(GL_RENDERBUFFER, rb[1]);
    if (ctx->caps.fbo_packed_depth_stencil) {
        f->renderbuffer_storage(GL_RENDERBUFFER, GL_DEPTH24_STENCIL8_OES, ctx->width, ctx->height);
        f->framebuffer_renderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, rb[1]);
        f->framebuffer_renderbuffer(GL_FRAMEBUFFER, GL_STENCIL_ATTACHMENT, GL_RENDERBUFFER, rb[1]);
        ctx->caps.stencil_bits = 8;
        ctx->caps.depth_bits = 24;
    } else {
        f->renderbuffer_storage(GL_RENDERBUFFER, ctx->caps.fbo_depth24 ? GL_DEPTH_COMPONENT24_OES : GL_DEPTH_COMPONENT16,
                                ctx->width, ctx->height);
        f->framebuffer_renderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, rb[1]);
        ctx->caps.stencil_bits = 0;
        ctx->caps.depth_bits = ctx->caps.fbo_depth24 ? 24 : 16;
        dgi_log(DG_LOG_WARN, "no packed depth-stencil: the default framebuffer has no stencil (planar shadows unavailable)");
    }
    GLenum status = f->check_framebuffer_status(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE)
        return dgi_fail(DG_ERR_UNSUPPORTED, "default framebuffer incomplete (status 0x%04x)", status);
    return dgi_gl_check_always(ctx, "create default framebuffer");
}

/* Once at creation: how the default framebuffer is anti-aliased. */
static void log_antialias(const dg_context *ctx) {
    const dg_caps *c = &ctx->caps;
    if (c->antialias == DG_ANTIALIAS_SUPERSAMPLE)
        dgi_log(DG_LOG_INFO, "anti-aliasing: supersampled, %d samples (drawn at %dx%d, box-filtered to %dx%d when read)",
                c->samples, ctx->width * ctx->ss_factor, ctx->height * ctx->ss_factor, ctx->width, ctx->height);
    else if (c->antialias == DG_ANTIALIAS_MULTISAMPLE)
        dgi_log(DG_LOG_INFO, "anti-aliasing: multisampled, %d samples", c->samples);
    else if (ctx->samples_wanted > 1)
        dgi_log(DG_LOG_INFO, "anti-aliasing: none (%d samples asked for, none offered here)", ctx->samples_wanted);
}

static dg_result finish_setup(dg_context *ctx) {
    /* a new GL context: nothing it holds is known yet */
    dgi_gl_cache_reset(&ctx->glc);
    use_gl_cache(ctx);
    const char *cache_env = getenv("DMGL_GL_CACHE"); /* "0": send every call (comparisons) */
    if (cache_env && strcmp(cache_env, "0") == 0) dgi_gl_cache_off = true;
    dg_result r = read_caps(ctx);
    if (r != DG_OK) return r;
    if (dgi_is_shader(ctx)) dgi_gl_feedback_setup(&ctx->glc, dgi_es3(ctx)); /* DMGL_CHECK_FEEDBACK */
    if (ctx->surface == EGL_NO_SURFACE && !ctx->window && !ctx->adopted) {
        r = create_default_fbo(ctx);
        if (r != DG_OK) return r;
    } else {
        GLint bits = 0;
        glGetIntegerv(GL_STENCIL_BITS, &bits);
        ctx->caps.stencil_bits = bits;
        glGetIntegerv(GL_DEPTH_BITS, &bits);
        ctx->caps.depth_bits = bits;
        bits = 0;
        glGetIntegerv(GL_SAMPLES, &bits);
        ctx->caps.samples = bits > 1 ? bits : 1;
        ctx->caps.antialias = bits > 1 ? DG_ANTIALIAS_MULTISAMPLE : DG_ANTIALIAS_NONE;
        while (glGetError() != GL_NO_ERROR) {
        }
    }
    dgi_bind_framebuffer(ctx, 0, ctx->width, ctx->height);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LEQUAL);
    ctx->render.view = dg_mat4_identity();
    ctx->render.proj = dg_mat4_identity();
    ctx->last_finish = dg_time_seconds();
    dgi_log(DG_LOG_INFO, "context: %s on %s via %s (%s backend)", ctx->caps.version, ctx->caps.renderer,
            ctx->platform_name, dg_backend_name(ctx->backend));
    log_antialias(ctx);
    return DG_OK;
}

/* Does the current ES 1.1 context's multisampled surface anti-alias? Mesa
 * 22's surfaceless pbuffers grant a 4-sample config (GL_SAMPLES 4) whose
 * pixels read back with no partial coverage: draw a triangle over an 8x8
 * corner and look for partially covered pixels. */
static bool fixed_multisample_works(void) {
#if defined(DMGL_HAVE_FIXED)
    static const GLfloat tri[] = {-1, -1, 1, -0.8f, -1, 1};
    GLubyte px[8 * 8 * 4];
    glViewport(0, 0, 8, 8);
    glClearColor(0, 0, 0, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    glEnableClientState(GL_VERTEX_ARRAY);
    glVertexPointer(2, GL_FLOAT, 0, tri);
    glColor4f(1, 1, 1, 1);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glDisableClientState(GL_VERTEX_ARRAY);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, 8, 8, GL_RGBA, GL_UNSIGNED_BYTE, px);
    glClear(GL_COLOR_BUFFER_BIT);
    while (glGetError() != GL_NO_ERROR) {
    }
    for (int i = 0; i < 8 * 8; ++i)
        if (px[4 * i] != 0 && px[4 * i] != 255) return true;
#endif
    return false;
}

static dg_result try_platform(dg_context *ctx, dg_platform platform, int es_major) {
    EGLDisplay dpy = EGL_NO_DISPLAY;
    const char *client_exts = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    bool pbuffer = false;
    switch (platform) {
    case DG_PLATFORM_SURFACELESS:
        if (!dgi_has_extension(client_exts, "EGL_MESA_platform_surfaceless"))
            return dgi_fail(DG_ERR_NO_CONTEXT, "EGL_MESA_platform_surfaceless not available");
        dpy = platform_display(EGL_PLATFORM_SURFACELESS_MESA, NULL);
        ctx->platform_name = "surfaceless";
        break;
    case DG_PLATFORM_DEVICE:
        if (!dgi_has_extension(client_exts, "EGL_EXT_platform_device"))
            return dgi_fail(DG_ERR_NO_CONTEXT, "EGL_EXT_platform_device not available");
        dpy = device_display();
        ctx->platform_name = "device";
        break;
    default:
        dpy = eglGetDisplay(EGL_DEFAULT_DISPLAY);
        pbuffer = true;
        ctx->platform_name = "pbuffer";
        break;
    }
    if (dpy == EGL_NO_DISPLAY) return dgi_fail(DG_ERR_NO_CONTEXT, "no EGL display for platform %s", ctx->platform_name);
    ctx->platform = platform;
    dg_result r = DG_ERR_NO_CONTEXT;
    /* ES 1.1 cannot multisample an FBO: it anti-aliases through a
     * multisampled pbuffer config where one really multisamples. (ES 2+
     * headless contexts multisample their default FBO, create_default_fbo.) */
    if (ctx->samples_wanted > 1 && es_major == 1) {
        r = egl_create(ctx, dpy, true, es_major, ctx->samples_wanted);
        if (r == DG_OK && !fixed_multisample_works()) {
            r = DG_ERR_UNSUPPORTED;
            dgi_log(DG_LOG_INFO, "OpenGL ES 1.1 on %s: the multisampled pbuffer does not anti-alias; no anti-aliasing",
                    ctx->platform_name);
        }
        if (r != DG_OK) egl_destroy(ctx);
    }
    if (r != DG_OK) r = egl_create(ctx, dpy, pbuffer, es_major, 1);
    if (r != DG_OK) egl_destroy(ctx);
    return r;
}

static void context_release(dg_context *ctx);

static void context_free(dg_context *ctx) {
    if (!ctx) return;
    if (ctx->display != EGL_NO_DISPLAY && ctx->display != NULL && ctx->egl_context != EGL_NO_CONTEXT)
        eglMakeCurrent(ctx->display, ctx->surface, ctx->surface, ctx->egl_context);
    if (ctx->adopted || ctx->egl_context != EGL_NO_CONTEXT || ctx->window) {
        for (int i = 0; i < DGI_SLOT_COUNT; ++i)
            if (ctx->slots[i].data && ctx->slots[i].destroy) ctx->slots[i].destroy(ctx, ctx->slots[i].data);
        dgi_shader_backend_destroy(ctx);
        dgi_supersample_destroy(ctx); /* the supersampled default framebuffer, if any */
        dgi_fixed_backend_destroy(ctx);
        if (ctx->default_fbo && ctx->fbo.delete_framebuffers) {
            GLuint rb[2] = {ctx->default_color_rb, ctx->default_depth_rb};
            ctx->fbo.delete_framebuffers(1, &ctx->default_fbo);
            ctx->fbo.delete_renderbuffers(2, rb);
        }
        if (ctx->default_resolve_fbo) {
            glDeleteFramebuffers(1, &ctx->default_resolve_fbo);
            glDeleteRenderbuffers(1, &ctx->default_resolve_rb);
        }
    }
    for (int i = 0; i < DGI_SLOT_COUNT; ++i) {
        dgi_free(ctx->slots[i].data);
        ctx->slots[i].data = NULL;
    }
    if (ctx->window) dgi_window_destroy(ctx);
    else if (!ctx->adopted) egl_destroy(ctx);
    dgi_gl_cache_release(&ctx->glc);
    /* Objects still alive keep the struct (gone) until they are destroyed. */
    ctx->gone = true;
    context_release(ctx);
}

static void context_release(dg_context *ctx) {
    if (--ctx->refs > 0) return;
    dgi_free(ctx->objects);
    dgi_free(ctx);
}

void dgi_context_attach(dg_context *ctx, const void *object) {
    if (!ctx || !object) return;
    if (ctx->object_count == ctx->object_cap) {
        int cap = ctx->object_cap ? 2 * ctx->object_cap : 16;
        const void **p = dgi_realloc(ctx->objects, (size_t)ctx->object_cap * sizeof *p, (size_t)cap * sizeof *p);
        if (!p) return; /* untracked: its context then outlives it (never the reverse) */
        ctx->objects = p;
        ctx->object_cap = cap;
    }
    ctx->objects[ctx->object_count++] = object;
    ctx->refs++;
}

bool dgi_context_has(const dg_context *ctx, const void *object) {
    if (!ctx || !object) return false;
    for (int i = ctx->object_count - 1; i >= 0; --i)
        if (ctx->objects[i] == object) return true;
    return false;
}

void dgi_context_detach(dg_context *ctx, const void *object) {
    if (!ctx || !object) return;
    for (int i = ctx->object_count - 1; i >= 0; --i) /* the newest go first, usually */
        if (ctx->objects[i] == object) {
            dgi_context_forget_restore(ctx, object);
            ctx->objects[i] = ctx->objects[--ctx->object_count];
            context_release(ctx);
            return;
        }
}

/* ~80 lines: the desc checks, then one EGL or window path per kind of
 * context, each falling back to the next with the reason logged; one error
 * path (context_free) frees whatever was made. */
dg_result dg_context_create(const dg_context_desc *desc_in, dg_context **out) {
    DGI_CHECK_ARG(out, "dg_context_create", "out is NULL");
    *out = NULL;
    dg_context_desc desc;
    memset(&desc, 0, sizeof desc);
    if (desc_in) desc = *desc_in;
    if (desc.width == 0) desc.width = 256;
    if (desc.height == 0) desc.height = 256;
    if (desc.width < 0 || desc.height < 0 || desc.width > 16384 || desc.height > 16384)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_context_create: size %dx%d out of range 1..16384",
                        desc.width, desc.height);
    if ((unsigned)desc.profile > DG_PROFILE_ES3 || (unsigned)desc.platform > DG_PLATFORM_WINDOW)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_context_create: unknown profile or platform");
    if (desc.samples < 0 || desc.samples > 16)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_context_create: samples %d out of range 0..16 (0 = default 4, 1 = off)",
                        desc.samples);
    if (desc.samples == 0) desc.samples = 4;

    dg_context *ctx = dgi_calloc(1, sizeof *ctx);
    if (ctx) ctx->refs = 1; /* the application's */
    if (!ctx) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_context_create: out of memory");
    ctx->profile = desc.profile;
    ctx->width = desc.width;
    ctx->height = desc.height;
    ctx->samples_wanted = desc.samples;
    ctx->display = EGL_NO_DISPLAY;
    ctx->egl_context = EGL_NO_CONTEXT;
    ctx->surface = EGL_NO_SURFACE;
#if defined(DMGL_GL_CHECKS)
    ctx->gl_checks = true;
#else
    ctx->gl_checks = desc.debug_gl;
#endif

    /* ES versions to try in order. */
    int versions[3], nversions = 0;
    switch (desc.profile) {
    case DG_PROFILE_ES1: versions[nversions++] = 1; break;
    case DG_PROFILE_ES2: versions[nversions++] = 2; break;
    case DG_PROFILE_ES3: versions[nversions++] = 3; break;
    default: versions[0] = 3; versions[1] = 2; versions[2] = 1; nversions = 3; break;
    }

    dg_result r = DG_ERR_NO_CONTEXT;
    if (desc.platform == DG_PLATFORM_WINDOW) {
        ctx->platform = DG_PLATFORM_WINDOW;
        ctx->platform_name = "window";
        for (int v = 0; v < nversions && r != DG_OK; ++v)
            r = dgi_window_create(ctx, &desc, versions[v]);
    } else {
        dg_platform order[3];
        int n = 0;
        if (desc.platform == DG_PLATFORM_AUTO) {
            order[n++] = DG_PLATFORM_SURFACELESS;
            order[n++] = DG_PLATFORM_DEVICE;
            order[n++] = DG_PLATFORM_PBUFFER;
        } else {
            order[n++] = desc.platform;
        }
        char first_error[256] = "";
        for (int v = 0; v < nversions && r != DG_OK; ++v)
            for (int i = 0; i < n && r != DG_OK; ++i) {
                r = try_platform(ctx, order[i], versions[v]);
                if (r != DG_OK && !first_error[0]) snprintf(first_error, sizeof first_error, "%s", dg_last_error());
            }
        if (r != DG_OK) {
            context_free(ctx);
            return dgi_fail(DG_ERR_NO_CONTEXT, "dg_context_create: no OpenGL ES %s context could be created (%s)",
                            dg_profile_name(desc.profile), first_error);
        }
    }
    if (r == DG_OK) r = finish_setup(ctx);
    if (r != DG_OK) {
        char msg[1024];
        snprintf(msg, sizeof msg, "%s", dg_last_error());
        dg_result code = r;
        context_free(ctx);
        return dgi_fail(code, "dg_context_create: %s", msg);
    }
    *out = ctx;
    return DG_OK;
}

dg_result dg_context_create_from_current(dg_profile profile, dg_context **out) {
    DGI_CHECK_ARG(out, "dg_context_create_from_current", "out is NULL");
    *out = NULL;
    if ((unsigned)profile > DG_PROFILE_ES3)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_context_create_from_current: unknown profile");
    /* the application may have switched contexts: no cache speaks for this one yet */
    dgi_gl_cache_current = NULL;
    if (!glGetString(GL_VERSION))
        return dgi_fail(DG_ERR_NO_CONTEXT, "dg_context_create_from_current: no OpenGL ES context is current");
    dg_context *ctx = dgi_calloc(1, sizeof *ctx);
    if (ctx) ctx->refs = 1; /* the application's */
    if (!ctx) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_context_create_from_current: out of memory");
    ctx->adopted = true;
    ctx->profile = profile;
    ctx->platform_name = "adopted";
    ctx->display = eglGetCurrentDisplay();
    ctx->egl_context = eglGetCurrentContext();
    ctx->surface = eglGetCurrentSurface(EGL_DRAW);
    GLint vp[4] = {0, 0, 0, 0};
    glGetIntegerv(GL_VIEWPORT, vp);
    ctx->width = vp[2] > 0 ? vp[2] : 1;
    ctx->height = vp[3] > 0 ? vp[3] : 1;
#if defined(DMGL_GL_CHECKS)
    ctx->gl_checks = true;
#endif
    dg_result r = finish_setup(ctx);
    if (r != DG_OK) {
        ctx->display = EGL_NO_DISPLAY;
        dgi_free(ctx);
        return r;
    }
    *out = ctx;
    return DG_OK;
}

void dg_context_destroy(dg_context *ctx) {
    if (ctx && ctx->gone) return; /* destroyed already; objects keep the struct */
    context_free(ctx);
}

/* Make none current on this thread: GL calls then do nothing. */
static void release_current(void) {
    EGLDisplay dpy = eglGetCurrentDisplay();
    if (dpy != EGL_NO_DISPLAY) eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
}

void dgi_context_mark_lost(dg_context *ctx, const char *how) {
    if (!ctx || ctx->lost) return;
    ctx->lost = true;
    dgi_log(DG_LOG_WARN, "context lost (%s): calls return DG_ERR_CONTEXT_LOST; destroy its objects and the context", how);
}

bool dgi_context_lost(const dg_context *ctx) {
    /* const for the const-taking entry points: only the current-context
     * bookkeeping (and the loss flag) changes */
    if (!ctx->lost) dgi_ensure_current((dg_context *)ctx);
    return ctx->lost;
}

/* eglMakeCurrent failed with e: the context, its surface or its display is
 * gone (lost: Android pause, an adopted context destroyed, a reset), or it
 * is only busy on another thread (EGL_BAD_ACCESS, not a loss). */
static void note_make_current_failure(dg_context *ctx, EGLint e) {
    if (e == EGL_BAD_ACCESS) return;
    char how[96];
    snprintf(how, sizeof how, "eglMakeCurrent failed: %s", egl_error_name(e));
    dgi_context_mark_lost(ctx, how);
    release_current();
}

void dgi_ensure_current(dg_context *ctx) {
    if (ctx && ctx->lost) { /* its EGL context is dead: what is current belongs to someone else */
        if (!(ctx->adopted && eglGetCurrentContext() == ctx->egl_context)) release_current();
        return;
    }
    if (ctx && ctx->gone) {
        /* An object outlived its context: its GL names are dead (or, for an
         * adopted context, belong to that context only). Unless that adopted
         * context is current, make none current on this thread so the
         * names reach no other context: GL calls then do nothing. */
        if (ctx->adopted && eglGetCurrentContext() == ctx->egl_context) return;
        release_current();
        return;
    }
    if (!ctx || ctx->window) {
        if (ctx && ctx->window && dgi_window_make_current(ctx) == DG_OK) use_gl_cache(ctx);
        return;
    }
    if (ctx->egl_context != EGL_NO_CONTEXT && eglGetCurrentContext() != ctx->egl_context &&
        !eglMakeCurrent(ctx->display, ctx->surface, ctx->surface, ctx->egl_context)) {
        note_make_current_failure(ctx, eglGetError());
        return;
    }
    use_gl_cache(ctx); /* GL calls from here on are ctx's */
}

dg_result dg_context_make_current(dg_context *ctx) {
    DGI_CHECK_CTX(ctx, "dg_context_make_current");
    if (ctx->window) {
        dg_result r = dgi_window_make_current(ctx);
        if (r == DG_OK) use_gl_cache(ctx);
        return r;
    }
    if (ctx->egl_context == EGL_NO_CONTEXT) return DG_OK;
    if (!eglMakeCurrent(ctx->display, ctx->surface, ctx->surface, ctx->egl_context)) {
        EGLint e = eglGetError();
        note_make_current_failure(ctx, e);
        return dgi_fail(ctx->lost ? DG_ERR_CONTEXT_LOST : DG_ERR_NO_CONTEXT, "dg_context_make_current: eglMakeCurrent failed (%s)",
                        egl_error_name(e));
    }
    use_gl_cache(ctx);
    return DG_OK;
}

void dg_context_reset_gl_state_cache(dg_context *ctx) {
    if (!ctx || ctx->gone) return;
    if (!ctx->lost) dgi_ensure_current(ctx); /* the pending state goes to ctx's GL context */
    dgi_gl_cache_reset(&ctx->glc);
}

const dg_caps *dg_context_caps(const dg_context *ctx) { return ctx ? &ctx->caps : NULL; }
dg_backend dg_context_backend(const dg_context *ctx) { return ctx ? ctx->backend : DG_BACKEND_NONE; }
dg_profile dg_context_profile(const dg_context *ctx) { return ctx ? ctx->profile : DG_PROFILE_DEFAULT; }
const char *dg_context_platform_name(const dg_context *ctx) { return ctx ? ctx->platform_name : ""; }

void dg_context_viewport(const dg_context *ctx, int viewport[4]) {
    if (!viewport) return;
    int scale = ctx ? dgi_fb_scale(ctx) : 1;
    for (int i = 0; i < 4; ++i) viewport[i] = ctx ? ctx->viewport[i] / scale : 0;
}

void dg_context_size(const dg_context *ctx, int *w, int *h) {
    if (w) *w = ctx ? ctx->width : 0;
    if (h) *h = ctx ? ctx->height : 0;
}

void dgi_resolve_bound(dg_context *ctx) {
    if (!ctx->bound_fbo || !ctx->bound_resolve_fbo) return;
    bool scissor = glIsEnabled(GL_SCISSOR_TEST); /* blits are scissored */
    if (scissor) glDisable(GL_SCISSOR_TEST);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, ctx->bound_fbo);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, ctx->bound_resolve_fbo);
    int w = ctx->bound_resolve_size[0], h = ctx->bound_resolve_size[1];
    glBlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_FRAMEBUFFER, ctx->bound_fbo);
    if (scissor) glEnable(GL_SCISSOR_TEST);
}

bool dgi_read_begin(dg_context *ctx) {
    if (!ctx->bound_fbo && ctx->ss_factor > 1) { /* supersampled: box-filtered by drawing (no blit) */
        dgi_supersample_resolve(ctx);
        return true;
    }
    GLuint src = ctx->bound_fbo ? ctx->bound_fbo : ctx->default_fbo;
    GLuint dst = ctx->bound_fbo ? ctx->bound_resolve_fbo : ctx->default_resolve_fbo;
    if (!src || !dst) return false;
    int w = ctx->bound_fbo ? ctx->bound_resolve_size[0] : ctx->width;
    int h = ctx->bound_fbo ? ctx->bound_resolve_size[1] : ctx->height;
    bool scissor = glIsEnabled(GL_SCISSOR_TEST);
    if (scissor) glDisable(GL_SCISSOR_TEST);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, src);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, dst);
    glBlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, dst);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, src);
    if (scissor) glEnable(GL_SCISSOR_TEST);
    return true;
}

void dgi_read_end(dg_context *ctx) {
    ctx->fbo.bind_framebuffer(GL_FRAMEBUFFER, ctx->bound_fbo ? ctx->bound_fbo : ctx->default_fbo);
}

void dgi_bind_framebuffer(dg_context *ctx, GLuint fbo, int width, int height) {
    if (fbo != ctx->bound_fbo) dgi_resolve_bound(ctx);
    ctx->bound_resolve_fbo = 0;
    GLuint target = fbo ? fbo : ctx->default_fbo;
    if (ctx->fbo.bind_framebuffer) ctx->fbo.bind_framebuffer(GL_FRAMEBUFFER, target);
    ctx->bound_fbo = fbo;
    if (!fbo) ctx->bound_format = DG_FORMAT_RGBA8;
    width *= dgi_fb_scale(ctx); /* the default framebuffer's size in its own pixels */
    height *= dgi_fb_scale(ctx);
    ctx->viewport[0] = 0;
    ctx->viewport[1] = 0;
    ctx->viewport[2] = width;
    ctx->viewport[3] = height;
    glViewport(0, 0, width, height);
}

void *dgi_context_slot(dg_context *ctx, dgi_slot_id id, size_t size, dgi_slot_destroy destroy) {
    dgi_slot *s = &ctx->slots[id];
    if (!s->data) {
        s->data = dgi_calloc(1, size);
        if (!s->data) return NULL;
        s->destroy = destroy;
    }
    return s->data;
}

static void scratch_destroy(dg_context *ctx, void *data) {
    (void)ctx;
    dgi_free(((dgi_scratch *)data)->data);
}

void *dgi_context_scratch(dg_context *ctx, dgi_slot_id id, size_t bytes) {
    dgi_scratch *s = dgi_context_slot(ctx, id, sizeof *s, scratch_destroy);
    if (!s) return NULL;
    if (s->size < bytes) {
        size_t size = s->size ? s->size : 4096;
        while (size < bytes) size *= 2;
        void *p = dgi_realloc(s->data, s->size, size);
        if (!p) return NULL;
        s->data = p;
        s->size = size;
    }
    return s->data;
}

void dgi_fb_save(const dg_context *ctx, dgi_fb_state *s) {
    s->fbo = ctx->bound_fbo;
    memcpy(s->viewport, ctx->viewport, sizeof s->viewport);
    s->format = ctx->bound_format;
    s->resolve_fbo = ctx->bound_resolve_fbo;
    memcpy(s->resolve_size, ctx->bound_resolve_size, sizeof s->resolve_size);
}

void dgi_fb_restore(dg_context *ctx, const dgi_fb_state *s) {
    if (ctx->bound_fbo != s->fbo) dgi_resolve_bound(ctx);
    ctx->bound_resolve_fbo = s->resolve_fbo;
    memcpy(ctx->bound_resolve_size, s->resolve_size, sizeof s->resolve_size);
    GLuint target = s->fbo ? s->fbo : ctx->default_fbo;
    if (ctx->fbo.bind_framebuffer) ctx->fbo.bind_framebuffer(GL_FRAMEBUFFER, target);
    ctx->bound_fbo = s->fbo;
    ctx->bound_format = s->format;
    memcpy(ctx->viewport, s->viewport, sizeof s->viewport);
    glViewport(s->viewport[0], s->viewport[1], s->viewport[2], s->viewport[3]);
}

dg_result dg_context_bind_default(dg_context *ctx) {
    DGI_CHECK_CTX(ctx, "dg_context_bind_default");
    dgi_ensure_current(ctx);
    if (ctx->window) dgi_window_update_size(ctx);
    dgi_bind_framebuffer(ctx, 0, ctx->width, ctx->height);
    return dgi_gl_check(ctx, "dg_context_bind_default");
}

dg_result dg_context_swap(dg_context *ctx) {
    DGI_CHECK_CTX(ctx, "dg_context_swap");
    if (ctx->window) return dgi_window_swap(ctx);
    return DG_OK;
}

bool dg_context_should_close(const dg_context *ctx) { return ctx && ctx->window && dgi_window_should_close(ctx); }
void *dg_context_native_window(const dg_context *ctx) { return ctx ? ctx->window : NULL; }

double dg_context_finish_frame(dg_context *ctx) {
    if (!ctx) return 0.0;
    dgi_ensure_current(ctx);
    glFinish();
    dgi_glc_frame_end(ctx);
    double now = dg_time_seconds();
    double dt = now - ctx->last_finish;
    ctx->last_finish = now;
    return dt;
}

/* GL_EXT_robustness / GL_KHR_robustness: a context created with reset
 * notification reports a GPU reset here. Asked once per dg_clear (a frame),
 * not per draw: the query may cost a driver round trip. */
typedef GLenum (*dgi_reset_status_fn)(void);
static void check_reset(dg_context *ctx) {
    static dgi_reset_status_fn query;
    if (ctx->robustness == 0) {
        const char *ext = (const char *)glGetString(GL_EXTENSIONS);
        bool has = ext && (dgi_has_extension(ext, "GL_EXT_robustness") || dgi_has_extension(ext, "GL_KHR_robustness"));
        if (has && !query) query = (dgi_reset_status_fn)eglGetProcAddress("glGetGraphicsResetStatusEXT");
        if (has && !query) query = (dgi_reset_status_fn)eglGetProcAddress("glGetGraphicsResetStatusKHR");
        ctx->robustness = has && query ? 1 : -1;
    }
    if (ctx->robustness > 0 && query() != GL_NO_ERROR) {
        dgi_context_mark_lost(ctx, "the GL reported a graphics reset");
        release_current();
    }
}

void dg_clear(dg_context *ctx, float r, float g, float b, float a) {
    if (!ctx || ctx->gone || dgi_context_lost(ctx)) return;
    check_reset(ctx);
    if (ctx->lost) return;
    dgi_ensure_current(ctx);
    glClearColor(r, g, b, a);
    glClearDepthf(1.0f);
    glClearStencil(0);
    glDepthMask(GL_TRUE);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glStencilMask(0xFF);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT);
}

static const char *gl_error_name(GLenum e) {
    switch (e) {
    case GL_INVALID_ENUM: return "GL_INVALID_ENUM";
    case GL_INVALID_VALUE: return "GL_INVALID_VALUE";
    case GL_INVALID_OPERATION: return "GL_INVALID_OPERATION";
    case GL_OUT_OF_MEMORY: return "GL_OUT_OF_MEMORY";
    case GL_INVALID_FRAMEBUFFER_OPERATION: return "GL_INVALID_FRAMEBUFFER_OPERATION";
    default: return "GL error";
    }
}

dg_result dgi_gl_check_always(dg_context *ctx, const char *op) {
    GLenum first = glGetError();
    if (first == GL_NO_ERROR) {
        if (ctx && ctx->lost) return dgi_fail(DG_ERR_CONTEXT_LOST, "%s: the GL context was lost", op);
        return DG_OK;
    }
    for (int k = 0; k < 64 && glGetError() != GL_NO_ERROR; ++k) { /* a lost context may repeat its error */
    }
    if (first == 0x0507 /* GL_CONTEXT_LOST (KHR_robustness) */) {
        dgi_context_mark_lost(ctx, "GL_CONTEXT_LOST");
        return dgi_fail(DG_ERR_CONTEXT_LOST, "%s: the GL context was lost", op);
    }
    return dgi_fail(first == GL_OUT_OF_MEMORY ? DG_ERR_OUT_OF_MEMORY : DG_ERR_GL, "%s: %s (0x%04x)", op,
                    gl_error_name(first), first);
}

dg_result dgi_gl_check(dg_context *ctx, const char *op) {
    if (!ctx || !ctx->gl_checks) return DG_OK;
    return dgi_gl_check_always(ctx, op);
}

dg_result dg_context_check_gl(dg_context *ctx, const char *operation) {
    DGI_CHECK_CTX(ctx, "dg_context_check_gl");
    dgi_ensure_current(ctx);
    return dgi_gl_check_always(ctx, operation ? operation : "GL");
}

/* ---- restore after a loss (the object half is core/restore.c) ---------- */

void dgi_release_current(void) { release_current(); }

/* Free the context-wide GL caches with nothing current: the slots' and
 * backends' destroy functions send deletes that reach no context. */
static void drop_context_gl(dg_context *ctx) {
    release_current();
    for (int i = 0; i < DGI_SLOT_COUNT; ++i) {
        if (ctx->slots[i].data && ctx->slots[i].destroy) ctx->slots[i].destroy(ctx, ctx->slots[i].data);
        dgi_free(ctx->slots[i].data);
        ctx->slots[i].data = NULL;
        ctx->slots[i].destroy = NULL;
    }
    dgi_shader_backend_destroy(ctx);
    dgi_fixed_backend_destroy(ctx);
    dgi_supersample_forget(ctx);
    ctx->default_fbo = ctx->default_color_rb = ctx->default_depth_rb = 0;
    ctx->default_resolve_fbo = ctx->default_resolve_rb = 0;
    ctx->bound_fbo = ctx->bound_resolve_fbo = 0;
    ctx->robustness = 0;
}

static int profile_es_major(dg_profile p) { return p == DG_PROFILE_ES1 ? 1 : p == DG_PROFILE_ES2 ? 2 : 3; }

dg_result dgi_context_reconnect(dg_context *ctx, const dgi_current_gl *app) {
    static const char *fn = "dg_context_restore";
    if (ctx->window)
        return dgi_fail(DG_ERR_UNSUPPORTED, "%s: window contexts cannot be restored; destroy and create it again", fn);
    EGLDisplay dpy = app->display;
    EGLContext egl = app->context;
    EGLSurface surface = app->surface;
    dg_backend backend = ctx->backend;
    dgi_render_state render = ctx->render;
    drop_context_gl(ctx);
    dg_result r;
    if (ctx->adopted) {
        ctx->display = dpy;
        ctx->egl_context = egl;
        ctx->surface = surface;
        if (egl != EGL_NO_CONTEXT && !eglMakeCurrent(dpy, surface, surface, egl)) /* none: not EGL's, still current */
            return dgi_fail(DG_ERR_NO_CONTEXT, "%s: eglMakeCurrent of the new context failed (%s)", fn,
                            egl_error_name(eglGetError()));
        GLint vp[4] = {0, 0, 0, 0};
        glGetIntegerv(GL_VIEWPORT, vp);
        ctx->width = vp[2] > 0 ? vp[2] : ctx->width;
        ctx->height = vp[3] > 0 ? vp[3] : ctx->height;
    } else {
        egl_destroy(ctx); /* what is left of the dead one (may fail: it is gone) */
        while (eglGetError() != EGL_SUCCESS) {
        }
        r = try_platform(ctx, ctx->platform, profile_es_major(ctx->profile));
        if (r != DG_OK) return r;
    }
    ctx->lost = false; /* for the checks of the set-up; lost again if it fails */
    r = finish_setup(ctx); /* caps for ctx->profile (resolved at creation), default framebuffer */
    ctx->render = render;  /* the camera, light and fog the application set */
    if (r == DG_OK && ctx->backend != backend)
        r = dgi_fail(DG_ERR_UNSUPPORTED, "%s: the new context runs the %s backend, the lost one the %s backend", fn,
                     dg_backend_name(ctx->backend), dg_backend_name(backend));
    if (r != DG_OK) { /* still lost: its objects' calls send no GL */
        ctx->backend = backend;
        ctx->lost = true;
    }
    return r;
}
