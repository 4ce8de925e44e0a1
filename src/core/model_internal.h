/* Model readers from memory (the fuzz targets and their regression test
 * feed them). Not installed. */
#ifndef DMGL_MODEL_INTERNAL_H
#define DMGL_MODEL_INTERNAL_H

#include "dmgl/model.h"

#include <stddef.h>

/* The built-in OBJ reader (model_obj.c, in builds without assimp and
 * compiled into the tests and fuzz targets that use it) on OBJ text. */
dg_result dgi_obj_load_memory(const void *text, size_t size, const dg_model_load_desc *desc, dg_mesh_data *out);

/* The assimp path (model_assimp.c) on a file image in memory; hint is the
 * format's extension ("obj", "gltf", "glb"), which assimp uses to pick its
 * importer. */
dg_result dgi_model_load_memory(const void *data, size_t size, const char *hint, const dg_model_load_desc *desc,
                                dg_mesh_data *out);

/* center_and_scale of dg_model_load_desc: the bounds' centre to the
 * origin and the farthest vertex to distance 1, in double, so that any
 * finite positions stay finite (mesh.c). */
void dgi_mesh_data_center_and_scale(dg_mesh_data *data);

#endif
