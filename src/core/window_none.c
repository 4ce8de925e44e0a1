/* Without GLFW there are no window contexts. */
#include "core/window.h"

#if !defined(DMGL_HAVE_GLFW)
dg_result dgi_window_create(dg_context *ctx, const dg_context_desc *desc, int es_major) {
    (void)ctx; (void)desc; (void)es_major;
    return dgi_fail(DG_ERR_UNSUPPORTED, "window contexts need DMGL built with GLFW");
}
void dgi_window_destroy(dg_context *ctx) { (void)ctx; }
dg_result dgi_window_make_current(dg_context *ctx) { (void)ctx; return DG_ERR_UNSUPPORTED; }
dg_result dgi_window_swap(dg_context *ctx) { (void)ctx; return DG_ERR_UNSUPPORTED; }
bool dgi_window_should_close(const dg_context *ctx) { (void)ctx; return true; }
void dgi_window_update_size(dg_context *ctx) { (void)ctx; }
#else
typedef int dgi_window_none_unused;
#endif
