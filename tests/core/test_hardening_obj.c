/* DMGL's own OBJ reader (compiled into this test whatever the build, like
 * test_obj_reader) against hostile face indices: the most negative 64-bit
 * index (negating it overflowed: UBSan aborts the sanitizer build), indices
 * past either end, and non-finite normals; each refused with the line
 * number, and a good file still loads afterwards. */
#include "dgtest.h"

#include <stdio.h>
#include <string.h>

static void refused(const char *name, const char *text, const char *needle) {
    const char *path = dgt_write_text_file(name, text);
    DGT_CHECK(path != NULL);
    if (!path) return;
    dg_mesh_data m;
    dg_result r = dg_model_load(path, NULL, &m);
    DGT_CHECK_MSG(r == DG_ERR_FORMAT, "%s: %s (%s)", name, dg_result_string(r), dg_last_error());
    DGT_CHECK_MSG(strstr(dg_last_error(), needle) != NULL, "%s: \"%s\" names \"%s\"", name, dg_last_error(), needle);
    DGT_CHECK(m.vertices == NULL && m.vertex_count == 0);
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    const char *tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    char text[512];
    snprintf(text, sizeof text, "%sf -9223372036854775808 1 2\n", tri);
    refused("min_index.obj", text, "line 4");
    snprintf(text, sizeof text, "%sf 1 2 -99999999999999999999999\n", tri); /* strtol saturates to LONG_MIN */
    refused("huge_negative.obj", text, "line 4");
    snprintf(text, sizeof text, "%sf 1 2 9223372036854775807\n", tri);
    refused("max_index.obj", text, "line 4");
    snprintf(text, sizeof text, "%sf 1 2 -4\n", tri);
    refused("before_start.obj", text, "line 4");
    snprintf(text, sizeof text, "%svn nan 0 1\nf 1//1 2//1 3//1\n", tri);
    refused("nan_normal.obj", text, "line 4");

    snprintf(text, sizeof text, "%sf -3 -2 -1\n", tri);
    const char *path = dgt_write_text_file("good.obj", text);
    dg_mesh_data m;
    DGT_CHECK_OK(dg_model_load(path, NULL, &m));
    DGT_CHECK(m.vertex_count == 3 && m.index_count == 3);
    if (m.vertex_count == 3) DGT_CHECK(m.vertices[1].position[0] == 1.0f && m.vertices[2].position[1] == 1.0f);
    dg_mesh_data_free(&m);
    return dgt_end();
}
