/* Window contexts through GLFW (an ES context created by GLFW over EGL). */
#include "core/window.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

static int g_glfw_users;

dg_result dgi_window_create(dg_context *ctx, const dg_context_desc *desc, int es_major) {
    if (g_glfw_users == 0 && !glfwInit())
        return dgi_fail(DG_ERR_NO_CONTEXT, "glfwInit failed (no display? set DISPLAY or use a headless platform)");
    g_glfw_users++;
    glfwDefaultWindowHints();
    glfwWindowHint(GLFW_CLIENT_API, GLFW_OPENGL_ES_API);
    glfwWindowHint(GLFW_CONTEXT_CREATION_API, GLFW_EGL_CONTEXT_API);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, es_major);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, es_major == 1 ? 1 : 0);
    glfwWindowHint(GLFW_DEPTH_BITS, 24);
    glfwWindowHint(GLFW_STENCIL_BITS, 8);
    glfwWindowHint(GLFW_SAMPLES, ctx->samples_wanted > 1 ? ctx->samples_wanted : 0); /* multisampled window config */
    glfwWindowHint(GLFW_VISIBLE, desc->visible ? GLFW_TRUE : GLFW_FALSE);
    GLFWwindow *w = glfwCreateWindow(desc->width, desc->height, desc->title ? desc->title : "DMGL", NULL, NULL);
    if (!w && ctx->samples_wanted > 1) { /* no multisampled config: without anti-aliasing */
        glfwWindowHint(GLFW_SAMPLES, 0);
        w = glfwCreateWindow(desc->width, desc->height, desc->title ? desc->title : "DMGL", NULL, NULL);
    }
    if (!w) {
        if (--g_glfw_users == 0) glfwTerminate();
        return dgi_fail(DG_ERR_NO_CONTEXT, "glfwCreateWindow failed for OpenGL ES %d", es_major);
    }
    glfwMakeContextCurrent(w);
    glfwSwapInterval(0);
    ctx->window = w;
    ctx->display = EGL_NO_DISPLAY;
    ctx->egl_context = EGL_NO_CONTEXT;
    dgi_window_update_size(ctx);
    return DG_OK;
}

void dgi_window_destroy(dg_context *ctx) {
    if (!ctx->window) return;
    glfwDestroyWindow((GLFWwindow *)ctx->window);
    ctx->window = NULL;
    if (--g_glfw_users == 0) glfwTerminate();
}

dg_result dgi_window_make_current(dg_context *ctx) {
    if (glfwGetCurrentContext() != (GLFWwindow *)ctx->window) glfwMakeContextCurrent((GLFWwindow *)ctx->window);
    return DG_OK;
}

dg_result dgi_window_swap(dg_context *ctx) {
    glfwSwapBuffers((GLFWwindow *)ctx->window);
    glfwPollEvents();
    return DG_OK;
}

bool dgi_window_should_close(const dg_context *ctx) { return glfwWindowShouldClose((GLFWwindow *)ctx->window); }

void dgi_window_update_size(dg_context *ctx) {
    int w = 0, h = 0;
    glfwGetFramebufferSize((GLFWwindow *)ctx->window, &w, &h);
    if (w > 0 && h > 0) {
        ctx->width = w;
        ctx->height = h;
    }
}
