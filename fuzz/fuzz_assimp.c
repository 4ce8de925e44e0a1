/* libFuzzer target: the assimp model path (model_assimp.c) on a file image
 * in memory. The importer follows from the bytes as it would from a file
 * name: "glTF" magic -> GLB, a JSON object -> glTF, anything else -> OBJ.
 * An accepted mesh is a valid, finite triangle list. */
#include "core/model_internal.h"
#include "fuzz_common.h"

#include <string.h>

int LLVMFuzzerInitialize(int *argc, char ***argv) {
    (void)argc, (void)argv;
    fuzz_quiet_log();
    return 0;
}

static const char *format_hint(const uint8_t *data, size_t size) {
    if (size >= 4 && memcmp(data, "glTF", 4) == 0) return "glb";
    for (size_t i = 0; i < size; ++i) {
        if (data[i] == ' ' || data[i] == '\t' || data[i] == '\r' || data[i] == '\n') continue;
        return data[i] == '{' ? "gltf" : "obj";
    }
    return "obj";
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    if (size == 0) return 0;
    dg_model_load_desc desc = {.center_and_scale = (size & 1) != 0, .keep_normals = (size & 2) != 0};
    dg_mesh_data m;
    dg_result r = dgi_model_load_memory(data, size, format_hint(data, size), &desc, &m);
    if (r != DG_OK) {
        FUZZ_CHECK(m.vertices == NULL && m.indices == NULL, "a refused file left a mesh behind");
        return 0;
    }
    fuzz_check_mesh(&m, format_hint(data, size));
    dg_mesh_data_free(&m);
    return 0;
}
