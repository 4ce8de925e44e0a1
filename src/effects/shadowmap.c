/* shadow mapping: placeholder feature (never enabled) until the effect lands. */
#include "shader/shader_backend.h"

const dgi_shader_feature dgi_shader_feature_shadowmap = {.name = "shadowmap"};
