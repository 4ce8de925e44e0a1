/* GLFW window contexts (src/window/window_glfw.c); stubs when built without GLFW. */
#ifndef DMGL_WINDOW_H
#define DMGL_WINDOW_H

#include "core/context_internal.h"

dg_result dgi_window_create(dg_context *ctx, const dg_context_desc *desc, int es_major);
void dgi_window_destroy(dg_context *ctx);
dg_result dgi_window_make_current(dg_context *ctx);
dg_result dgi_window_swap(dg_context *ctx);
bool dgi_window_should_close(const dg_context *ctx);
void dgi_window_update_size(dg_context *ctx);

#endif
