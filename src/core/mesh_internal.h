#ifndef DMGL_MESH_INTERNAL_H
#define DMGL_MESH_INTERNAL_H

#include "core/context_internal.h"
#include "dmgl/mesh.h"

struct dg_mesh {
    dg_context *ctx;
    GLuint vbo, ibo;
    GLenum index_type;      /* GL_UNSIGNED_INT or GL_UNSIGNED_SHORT */
    GLsizei index_count;
    dg_mesh_data data;      /* host copy */
    dg_vec3 bounds_min, bounds_max;
};

#define DGI_VERTEX_STRIDE ((GLsizei)sizeof(dg_vertex))
#define DGI_OFFSET_POSITION ((const void *)offsetof(dg_vertex, position))
#define DGI_OFFSET_NORMAL ((const void *)offsetof(dg_vertex, normal))
#define DGI_OFFSET_UV ((const void *)offsetof(dg_vertex, uv))
#define DGI_OFFSET_TANGENT ((const void *)offsetof(dg_vertex, tangent))

#endif
