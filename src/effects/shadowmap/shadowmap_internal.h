/* Shadow map internals shared by the API (shadowmap.c) and the shader
 * backend's half (shadowmap_shader.c). Shadow maps need the shader backend
 * (dg_shadow_map_create refuses ES 1.1), so there is no shadowmap_fixed.c. */
#ifndef DMGL_SHADOWMAP_INTERNAL_H
#define DMGL_SHADOWMAP_INTERNAL_H

#include "shader/shader_backend.h"
#include "core/util.h"
#include "dmgl/effect_shadow.h"

struct dg_shadow_map {
    dg_context *ctx;
    int size, width; /* width 0: hard edges */
    dg_shadow_map_storage storage;
    float darkness, bias_scale;
    GLuint fbo, tex, depth_rb;
    bool rendered, perspective;
    dg_mat4 view, proj, tex_proj;
    float znear, zfar;
    float texel_const, texel_per_depth, texel_world;
};

/* Per context: the active shadow map and the depth programs. */
typedef struct sm_slot {
    dg_shadow_map *active;
    dgi_program depth[2]; /* depth texture, packed RGBA8 */
    bool ready[2];
} sm_slot;

/* The context's slot (made on first use; NULL when out of memory). */
sm_slot *dgi_shadow_map_slot(dg_context *ctx);
/* The shadow map dg_set_shadow_map made active, or NULL. */
dg_shadow_map *dgi_shadow_map_active(const dg_context *ctx);
/* The context's depth program for the storage (made on first use). */
dgi_program *dgi_shadow_map_depth_program(dg_context *ctx, bool packed);

#endif
