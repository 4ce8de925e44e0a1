/* DMGL model loading (OBJ, glTF 2.0 and everything assimp reads).
 * Optional: present when DMGL is built with assimp; otherwise the call
 * returns DG_ERR_UNSUPPORTED.
 */
#ifndef DMGL_MODEL_H
#define DMGL_MODEL_H

#include "dmgl/mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct dg_model_load_desc {
    bool keep_normals;     /**< use the file's normals (default: recompute smooth) */
    bool center_and_scale; /**< move to the origin and scale to a unit-radius ball  */
    bool z_up;             /**< the file is Z-up with its front at -Y (Blender's
                                convention): rotate to DMGL's Y-up, front at +Z     */
} dg_model_load_desc;

/** Load every mesh of the file, merged into one triangle list, with normals,
 *  uvs (spherical when the file has none) and tangents. desc may be NULL. */
DG_API dg_result dg_model_load(const char *path, const dg_model_load_desc *desc, dg_mesh_data *out);
/** True when DMGL was built with assimp (every format). Without it,
 *  dg_model_load still reads Wavefront OBJ with its own small reader. */
DG_API bool dg_model_loading_available(void);

#ifdef __cplusplus
}
#endif
#endif
