/* placeholder while the GPU engine is written */
#include "fluid/fluid2d_internal.h"
#include "core/context_internal.h"
dg_result dgi_fluid2d_gpu_check(dg_context *ctx, dg_fluid2d_storage storage, dg_fluid2d_storage *resolved, const char *fn) {
    (void)ctx; (void)storage; (void)resolved;
    return dgi_fail(DG_ERR_UNSUPPORTED, "%s: GPU engine not built", fn);
}
dg_result dgi_fluid2d_gpu_init(dg_fluid2d *f) { (void)f; return dgi_fail(DG_ERR_UNSUPPORTED, "GPU engine not built"); }
