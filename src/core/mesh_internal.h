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

/* Its dg_context_restore function (core/restore.c). */
dg_result dgi_mesh_restore(void *mesh, dgi_restore_stage stage);
/* Make the buffers of m from m->data on m->ctx, current (create, restore). */
dg_result dgi_mesh_build_gl(dg_mesh *m);

#define DGI_VERTEX_STRIDE ((GLsizei)sizeof(dg_vertex))
#define DGI_OFFSET_POSITION ((const void *)offsetof(dg_vertex, position))
#define DGI_OFFSET_NORMAL ((const void *)offsetof(dg_vertex, normal))
#define DGI_OFFSET_UV ((const void *)offsetof(dg_vertex, uv))
#define DGI_OFFSET_TANGENT ((const void *)offsetof(dg_vertex, tangent))

#endif
