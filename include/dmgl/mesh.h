/* DMGL meshes: CPU-side mesh data (procedural shapes, loaded models) and
 * GPU meshes made from it.
 */
#ifndef DMGL_MESH_H
#define DMGL_MESH_H

#include "dmgl/context.h"
#include "dmgl/math.h"

#ifdef __cplusplus
extern "C" {
#endif

/** One vertex: position, normal, texture coordinate, tangent (xyz) with the
 *  bitangent sign in w (bitangent = w * cross(normal, tangent)). */
typedef struct dg_vertex {
    float position[3];
    float normal[3];
    float uv[2];
    float tangent[4];
} dg_vertex;

/** Indexed triangle list in host memory. Owned by whoever created it;
 *  free with dg_mesh_data_free. */
typedef struct dg_mesh_data {
    dg_vertex *vertices;
    uint32_t vertex_count;
    uint32_t *indices;
    uint32_t index_count; /**< a multiple of 3 */
} dg_mesh_data;

DG_API void dg_mesh_data_free(dg_mesh_data *data);

/** Largest |coordinate| of a position and largest size of a procedural
 *  shape: squared lengths stay finite in float. dg_mesh_create refuses a
 *  vertex with a NaN or infinite value or a position beyond it, and the
 *  dg_mesh_data_* shapes a size beyond it (DG_ERR_INVALID_ARGUMENT). */
#define DG_MESH_MAX_COORD 1e18f

/** Square in the XZ plane centred on the origin, normal +Y, uv 0..repeat.
 *  segments >= 1 subdivisions per side (per-vertex effects need them). */
DG_API dg_result dg_mesh_data_plane(float size, int segments, float uv_repeat, dg_mesh_data *out);
/** Axis-aligned cube of edge `size` centred on the origin, flat faces. */
DG_API dg_result dg_mesh_data_cube(float size, dg_mesh_data *out);
/** UV sphere; slices >= 3 around Y, stacks >= 2 from pole to pole. */
DG_API dg_result dg_mesh_data_sphere(float radius, int slices, int stacks, dg_mesh_data *out);
/** Torus around Y with ring radius major and tube radius minor. */
DG_API dg_result dg_mesh_data_torus(float major, float minor, int rings, int sides, dg_mesh_data *out);
/** Upright cylinder along Y with caps. */
DG_API dg_result dg_mesh_data_cylinder(float radius, float height, int slices, dg_mesh_data *out);
/** Recompute tangents from positions, normals and uvs (Lengyel's method). */
DG_API dg_result dg_mesh_data_compute_tangents(dg_mesh_data *data);
/** Recompute smooth vertex normals from the triangles. */
DG_API dg_result dg_mesh_data_compute_normals(dg_mesh_data *data);
/** Axis-aligned bounds of the positions. */
DG_API dg_result dg_mesh_data_bounds(const dg_mesh_data *data, dg_vec3 *min, dg_vec3 *max);
/** Deep copy. */
DG_API dg_result dg_mesh_data_copy(const dg_mesh_data *src, dg_mesh_data *out);
/** Apply a transform to positions (normals and tangents by its normal matrix). */
DG_API dg_result dg_mesh_data_transform(dg_mesh_data *data, dg_mat4 m);
/** Generate spherical-projection uvs (for models that have none). */
DG_API dg_result dg_mesh_data_spherical_uvs(dg_mesh_data *data);

/** GPU mesh (vertex + index buffers). Keeps a host copy of its data. */
typedef struct dg_mesh dg_mesh;

DG_API dg_result dg_mesh_create(dg_context *ctx, const dg_mesh_data *data, dg_mesh **out);
DG_API void dg_mesh_destroy(dg_mesh *mesh);
/** The host copy the mesh was made from. */
DG_API const dg_mesh_data *dg_mesh_get_data(const dg_mesh *mesh);

#ifdef __cplusplus
}
#endif
#endif
