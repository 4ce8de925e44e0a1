/* envmap effect: placeholder features (never enabled) until the effect lands. */
#include "shader/shader_backend.h"
#if defined(DMGL_HAVE_FIXED)
#include "fixed/fixed_backend.h"
#endif

const dgi_shader_feature dgi_shader_feature_envmap = {.name = "envmap"};
#if defined(DMGL_HAVE_FIXED)
const dgi_fixed_feature dgi_fixed_feature_envmap = {.name = "envmap"};
#endif
