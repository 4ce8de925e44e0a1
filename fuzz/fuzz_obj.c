/* libFuzzer target: DMGL's built-in OBJ reader (model_obj.c, the reader of
 * builds without assimp) on arbitrary text, plain and with the recentring
 * and axis options. An accepted mesh is a valid, finite triangle list. */
#include "core/model_internal.h"
#include "fuzz_common.h"

int LLVMFuzzerInitialize(int *argc, char ***argv) {
    (void)argc, (void)argv;
    fuzz_quiet_log();
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    const dg_model_load_desc descs[2] = {{0}, {.center_and_scale = true, .z_up = true}};
    for (int k = 0; k < 2; ++k) {
        dg_mesh_data m;
        dg_result r = dgi_obj_load_memory(data, size, &descs[k], &m);
        if (r != DG_OK) {
            FUZZ_CHECK(m.vertices == NULL && m.indices == NULL, "a refused file left a mesh behind");
            continue;
        }
        fuzz_check_mesh(&m, k ? "obj (centred, z-up)" : "obj");
        dg_mesh_data_free(&m);
    }
    return 0;
}
