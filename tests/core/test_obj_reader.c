/* DMGL's own OBJ reader (the one builds without assimp use, e.g. the web
 * build), compiled into this test whatever the build: Suzanne's triangle
 * count and bounds, a small file with quads, negative indices and missing
 * normals, corrupt files refused with a line number, and the same numbers
 * under a decimal-comma locale (sscanf follows LC_NUMERIC; the reader
 * parses in the C locale). test_obj_reader.sh makes the de_DE locale. */
#include "dgtest.h"

#include <locale.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

static void bounds(const dg_mesh_data *m, float lo[3], float hi[3]) {
    for (int k = 0; k < 3; ++k) lo[k] = 1e30f, hi[k] = -1e30f;
    for (uint32_t i = 0; i < m->vertex_count; ++i)
        for (int k = 0; k < 3; ++k) {
            lo[k] = fminf(lo[k], m->vertices[i].position[k]);
            hi[k] = fmaxf(hi[k], m->vertices[i].position[k]);
        }
}

/* The bounds of the file's "v" lines (read in the C locale, before any
 * locale change). */
static float g_file_lo[3], g_file_hi[3];
static bool file_bounds(const char *path) {
    FILE *f = fopen(path, "r");
    if (!f) return false;
    char line[512];
    int n = 0;
    for (int k = 0; k < 3; ++k) g_file_lo[k] = 1e30f, g_file_hi[k] = -1e30f;
    while (fgets(line, sizeof line, f)) {
        float x[3];
        if (line[0] != 'v' || line[1] != ' ' || sscanf(line + 2, "%f %f %f", &x[0], &x[1], &x[2]) != 3) continue;
        for (int k = 0; k < 3; ++k) g_file_lo[k] = fminf(g_file_lo[k], x[k]), g_file_hi[k] = fmaxf(g_file_hi[k], x[k]);
        ++n;
    }
    fclose(f);
    return n > 0;
}

/* Everything checked under the current locale. */
static void check_all(const char *label, dg_mesh_data *suzanne_out) {
    dg_mesh_data m;
    const char *suz = dgt_asset_path("models/suzanne.obj");
    dg_result r = dg_model_load(suz, NULL, &m);
    DGT_CHECK_MSG(r == DG_OK, "%s: Suzanne: %s", label, dg_last_error());
    if (r == DG_OK) {
        DGT_CHECK_MSG(m.index_count == 3 * 3872, "%s: %u indices (3 x 3872 triangles expected)", label, m.index_count);
        float lo[3], hi[3];
        bounds(&m, lo, hi);
        /* against the file's own "v" lines, read here in the C locale */
        for (int k = 0; k < 3; ++k)
            DGT_CHECK_MSG(lo[k] == g_file_lo[k] && hi[k] == g_file_hi[k], "%s: axis %d spans %g..%g, the file %g..%g", label,
                          k, lo[k], hi[k], g_file_lo[k], g_file_hi[k]);
        *suzanne_out = m;
    }
    /* a unit quad, faces by negative indices, texture coordinates, no normals */
    const char *quad = dgt_write_text_file("quad.obj", "# a quad\nv 0.0 0.0 0.0\nv 1.5 0.0 0.0\nv 1.5 2.25 0.0\nv 0.0 2.25 0.0\n"
                                              "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf -4/-4 -3/-3 -2/-2 -1/-1\n");
    DGT_CHECK(quad != NULL);
    if (quad && dg_model_load(quad, NULL, &m) == DG_OK) {
        DGT_CHECK_MSG(m.index_count == 6, "%s: the quad fans into %u indices (6 expected)", label, m.index_count);
        float lo[3], hi[3];
        bounds(&m, lo, hi);
        DGT_CHECK_MSG(hi[0] == 1.5f && hi[1] == 2.25f && lo[0] == 0.0f, "%s: quad bounds %.3f %.3f", label, hi[0], hi[1]);
        dg_mesh_data_free(&m);
    } else {
        DGT_CHECK_MSG(0, "%s: quad: %s", label, dg_last_error());
    }
    /* corrupt: a face index out of range, a vertex without numbers */
    const char *bad = dgt_write_text_file("bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
    DGT_CHECK_ERR(dg_model_load(bad, NULL, &m), DG_ERR_FORMAT);
    DGT_CHECK(strstr(dg_last_error(), "line 4") != NULL);
    bad = dgt_write_text_file("bad2.obj", "v 0 zero 0\n");
    DGT_CHECK_ERR(dg_model_load(bad, NULL, &m), DG_ERR_FORMAT);
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    dg_mesh_data c_suz, de_suz;
    memset(&c_suz, 0, sizeof c_suz);
    memset(&de_suz, 0, sizeof de_suz);
    DGT_CHECK(file_bounds(dgt_asset_path("models/suzanne.obj")));
    check_all("C locale", &c_suz);
    const char *loc = setlocale(LC_ALL, "de_DE.UTF-8");
    DGT_CHECK_MSG(loc != NULL, "the de_DE.UTF-8 locale is missing (test_obj_reader.sh builds it with localedef; "
                               "scripts/deps.sh installs the locales package)");
    if (loc) {
        char probe[16];
        snprintf(probe, sizeof probe, "%.1f", 0.5);
        DGT_CHECK_MSG(!strcmp(probe, "0,5"), "de_DE prints 0.5 as %s", probe);
        check_all("de_DE locale", &de_suz);
        DGT_CHECK(c_suz.vertex_count == de_suz.vertex_count &&
                  (c_suz.vertex_count == 0 ||
                   !memcmp(c_suz.vertices, de_suz.vertices, sizeof *c_suz.vertices * c_suz.vertex_count)));
        setlocale(LC_ALL, "C");
    }
    dg_mesh_data_free(&c_suz);
    dg_mesh_data_free(&de_suz);
    return dgt_end();
}
