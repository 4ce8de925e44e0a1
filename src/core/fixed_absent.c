/* A build without the ES 1.1 backend (the web, DMGL_WITH_FIXED off): the
 * context's teardown calls the fixed backend's destroy beside the shader
 * backend's; with no fixed backend there is nothing to free. */
#include "core/context_internal.h"

#if !defined(DMGL_HAVE_FIXED)
void dgi_fixed_backend_destroy(dg_context *ctx) { (void)ctx; }
#endif
