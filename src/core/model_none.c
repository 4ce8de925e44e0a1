/* Without assimp there is no model loading. */
#include "core/internal.h"
#include "dmgl/model.h"

#include <string.h>

#if !defined(DMGL_HAVE_MODELS)
bool dg_model_loading_available(void) { return false; }
dg_result dg_model_load(const char *path, const dg_model_load_desc *desc, dg_mesh_data *out) {
    (void)path;
    (void)desc;
    if (out) memset(out, 0, sizeof *out);
    return dgi_fail(DG_ERR_UNSUPPORTED, "dg_model_load: DMGL was built without model loading (assimp)");
}
#else
typedef int dgi_model_none_unused;
#endif
