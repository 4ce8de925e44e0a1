/* fluid3d GPU engine (placeholder until the shader engine lands). */
#include "fluid/fluid3d_internal.h"

dg_result dgi_fluid3d_gpu_check(dg_context *ctx, int nx, int ny, int nz, dg_fluid3d_storage *storage,
                                dg_fluid3d_format *format) {
    (void)ctx; (void)nx; (void)ny; (void)nz; (void)storage; (void)format;
    return dgi_fail(DG_ERR_UNSUPPORTED, "dg_fluid3d_create: the GPU engine is not available");
}

dg_result dgi_fluid3d_gpu_create(dg_fluid3d *f) {
    (void)f;
    return dgi_fail(DG_ERR_UNSUPPORTED, "dg_fluid3d_create: the GPU engine is not available");
}
