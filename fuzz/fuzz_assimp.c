/* libFuzzer target: the assimp model path (model_assimp.c) on a file image
 * in memory. The importer follows from the bytes as it would from a file
 * name: "glTF" magic -> GLB, a JSON object -> glTF, anything else -> OBJ.
 * An accepted mesh is a valid, finite triangle list. */
#include "core/model_internal.h"
#include "fuzz_common.h"

#include <string.h>

/* FUZZ_ASSIMP_SKIP_OBJ=1: inputs that would go to assimp's OBJ importer
 * return at once. That importer zero-fills two 16 MiB buffers per file
 * whatever its size (assimp 5.2.5's IOStreamBuffer cache and its copy);
 * under ASan each is a fresh mapping, so an OBJ input costs 8-19 ms of
 * CPU (four fifths in the kernel's page faults) against 0.34 ms for glTF
 * or GLB. The long run covers glTF and GLB this way at full speed and OBJ
 * in a run of its own (docs/guide/fuzzing.md). */
static bool g_skip_obj;

int LLVMFuzzerInitialize(int *argc, char ***argv) {
    (void)argc, (void)argv;
    fuzz_quiet_log();
    const char *skip = getenv("FUZZ_ASSIMP_SKIP_OBJ");
    g_skip_obj = skip && skip[0] == '1';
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
    if (g_skip_obj && !strcmp(format_hint(data, size), "obj")) return 0;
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
