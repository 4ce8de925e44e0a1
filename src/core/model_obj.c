/* Without assimp (e.g. the web build) DMGL still reads Wavefront OBJ files:
 * positions, normals, texture coordinates and polygon faces (fanned into
 * triangles). Other formats need DMGL built with assimp. */
#include "core/internal.h"
#include "core/model_internal.h"
#include "dmgl/model.h"

#if !defined(DMGL_HAVE_MODELS)
#include <locale.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

bool dg_model_loading_available(void) { return false; }

typedef struct fvec {
    float *v;
    size_t n, cap; /* in floats */
} fvec;

static bool fpush(fvec *a, const float *x, int k) {
    if (a->n + (size_t)k > a->cap) {
        size_t cap = a->cap ? a->cap * 2 : 1024;
        float *p = dgi_realloc(a->v, a->cap * sizeof *p, cap * sizeof *p);
        if (!p) return false;
        a->v = p;
        a->cap = cap;
    }
    memcpy(a->v + a->n, x, sizeof *x * (size_t)k);
    a->n += (size_t)k;
    return true;
}

/* OBJ index (1-based, negative = from the end) -> 0-based or -1 */
static long obj_index(long i, size_t count) {
    if (i > 0 && (size_t)i <= count) return i - 1;
    /* magnitude in unsigned arithmetic: -i overflows for the most negative
     * long, which strtol returns for any huge negative index */
    if (i < 0 && 0ul - (unsigned long)i <= count) return (long)count + i;
    return -1;
}

/* Reads f (and closes it); path names it in messages. ~85 lines: one loop
 * over the file's lines whose v / vn / vt / f cases share the four arrays
 * and the line number for messages. */
static dg_result load_obj(FILE *f, const char *path, const dg_model_load_desc *d, dg_mesh_data *out) {
    fvec pos = {0}, nrm = {0}, uv = {0}, verts = {0}; /* verts: 8 floats per triangle corner */
    char line[4096];
    dg_result r = DG_OK;
    bool has_uv = false, has_n = false;
    long lineno = 0;
    while (r == DG_OK && fgets(line, sizeof line, f)) {
        ++lineno;
        float x[3] = {0, 0, 0};
        if (!strncmp(line, "v ", 2)) {
            if (sscanf(line + 2, "%f %f %f", &x[0], &x[1], &x[2]) != 3 || !isfinite(x[0]) || !isfinite(x[1]) || !isfinite(x[2]))
                r = dgi_fail(DG_ERR_FORMAT, "dg_model_load: \"%s\" line %ld: bad vertex", path, lineno);
            else if (!fpush(&pos, x, 3)) r = dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_model_load: out of memory");
        } else if (!strncmp(line, "vn ", 3)) {
            if (sscanf(line + 3, "%f %f %f", &x[0], &x[1], &x[2]) != 3 || !isfinite(x[0]) || !isfinite(x[1]) || !isfinite(x[2]))
                r = dgi_fail(DG_ERR_FORMAT, "dg_model_load: \"%s\" line %ld: bad normal", path, lineno);
            else if (!fpush(&nrm, x, 3)) r = dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_model_load: out of memory");
        } else if (!strncmp(line, "vt ", 3)) {
            if (sscanf(line + 3, "%f %f", &x[0], &x[1]) < 1 || !isfinite(x[0]) || !isfinite(x[1]))
                r = dgi_fail(DG_ERR_FORMAT, "dg_model_load: \"%s\" line %ld: bad texture coordinate", path, lineno);
            else if (!fpush(&uv, x, 2)) r = dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_model_load: out of memory");
        } else if (!strncmp(line, "f ", 2)) {
            float corner[64][8];
            int nc = 0;
            char *save = NULL;
            for (char *tok = strtok_r(line + 2, " \t\r\n", &save); tok && nc < 64; tok = strtok_r(NULL, " \t\r\n", &save)) {
                long vi = 0, ti = 0, ni = 0;
                char *s = tok, *end;
                vi = strtol(s, &end, 10);
                if (end == s) break;
                if (*end == '/') {
                    s = end + 1;
                    ti = strtol(s, &end, 10);
                    if (*end == '/') ni = strtol(end + 1, &end, 10);
                }
                long pv = obj_index(vi, pos.n / 3);
                if (pv < 0) {
                    r = dgi_fail(DG_ERR_FORMAT, "dg_model_load: \"%s\" line %ld: vertex index %ld out of range", path, lineno, vi);
                    break;
                }
                float *c = corner[nc++];
                memcpy(c, pos.v + pv * 3, sizeof(float) * 3);
                long pn = ni ? obj_index(ni, nrm.n / 3) : -1, pt = ti ? obj_index(ti, uv.n / 2) : -1;
                if (pn >= 0) memcpy(c + 3, nrm.v + pn * 3, sizeof(float) * 3), has_n = true;
                else c[3] = c[4] = c[5] = 0;
                if (pt >= 0) memcpy(c + 6, uv.v + pt * 2, sizeof(float) * 2), has_uv = true;
                else c[6] = c[7] = 0;
            }
            if (r == DG_OK && nc < 3) r = dgi_fail(DG_ERR_FORMAT, "dg_model_load: \"%s\" line %ld: face with %d corners", path, lineno, nc);
            for (int k = 1; r == DG_OK && k + 1 < nc; ++k)
                if (!fpush(&verts, corner[0], 8) || !fpush(&verts, corner[k], 8) || !fpush(&verts, corner[k + 1], 8))
                    r = dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_model_load: out of memory");
        }
    }
    fclose(f);
    size_t nv = verts.n / 8;
    if (r == DG_OK && (nv == 0 || nv > 0xFFFFFFF0u)) r = dgi_fail(DG_ERR_FORMAT, "dg_model_load: \"%s\" has no triangles", path);
    if (r == DG_OK) {
        out->vertices = dgi_calloc(nv, sizeof *out->vertices);
        out->indices = dgi_calloc(nv, sizeof *out->indices);
        if (!out->vertices || !out->indices) r = dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_model_load: out of memory");
    }
    if (r == DG_OK) {
        out->vertex_count = out->index_count = (uint32_t)nv;
        for (size_t i = 0; i < nv; ++i) {
            memcpy(out->vertices[i].position, verts.v + i * 8, sizeof(float) * 3);
            memcpy(out->vertices[i].normal, verts.v + i * 8 + 3, sizeof(float) * 3);
            memcpy(out->vertices[i].uv, verts.v + i * 8 + 6, sizeof(float) * 2);
            out->indices[i] = (uint32_t)i;
        }
        if (d->z_up) r = dg_mesh_data_transform(out, dg_mat4_rotate(dg_v3(1, 0, 0), -DG_PI / 2));
        if (r == DG_OK && d->center_and_scale) dgi_mesh_data_center_and_scale(out);
        /* unwelded corners: smooth normals need a shared-vertex mesh, so keep
         * the file's normals (or flat ones) */
        if (r == DG_OK && !has_n) r = dg_mesh_data_compute_normals(out);
        if (r == DG_OK && !has_uv) r = dg_mesh_data_spherical_uvs(out);
        if (r == DG_OK) r = dg_mesh_data_compute_tangents(out);
    }
    dgi_free(pos.v);
    dgi_free(nrm.v);
    dgi_free(uv.v);
    dgi_free(verts.v);
    if (r != DG_OK) dg_mesh_data_free(out);
    return r;
}

/* OBJ numbers use a decimal point whatever the application's locale
 * (sscanf follows LC_NUMERIC): parse f (closed here) in the C locale, on
 * this thread. */
static dg_result load_obj_c_locale(FILE *f, const char *path, const dg_model_load_desc *d, dg_mesh_data *out) {
    locale_t c_locale = newlocale(LC_NUMERIC_MASK, "C", (locale_t)0);
    locale_t previous = c_locale ? uselocale(c_locale) : (locale_t)0;
    dg_result r = load_obj(f, path, d, out);
    if (c_locale) {
        uselocale(previous);
        freelocale(c_locale);
    }
    return r;
}

dg_result dg_model_load(const char *path, const dg_model_load_desc *desc, dg_mesh_data *out) {
    DGI_CHECK_ARG(out, "dg_model_load", "out is NULL");
    memset(out, 0, sizeof *out);
    DGI_CHECK_ARG(path, "dg_model_load", "path is NULL");
    dg_model_load_desc d;
    memset(&d, 0, sizeof d);
    if (desc) d = *desc;
    size_t n = strlen(path);
    if (n < 4 || strcmp(path + n - 4, ".obj"))
        return dgi_fail(DG_ERR_UNSUPPORTED, "dg_model_load: \"%s\": this build reads only OBJ (glTF and others need assimp)", path);
    FILE *f = fopen(path, "r");
    if (!f) return dgi_fail(DG_ERR_IO, "dg_model_load: cannot open \"%s\"", path);
    return load_obj_c_locale(f, path, &d, out);
}

dg_result dgi_obj_load_memory(const void *text, size_t size, const dg_model_load_desc *desc, dg_mesh_data *out) {
    DGI_CHECK_ARG(out, "dg_model_load", "out is NULL");
    memset(out, 0, sizeof *out);
    DGI_CHECK_ARG(text && size > 0, "dg_model_load", "OBJ text is NULL or empty");
    dg_model_load_desc d;
    memset(&d, 0, sizeof d);
    if (desc) d = *desc;
    FILE *f = fmemopen((void *)text, size, "r"); /* read only: the text is not written */
    if (!f) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_model_load: cannot read %zu bytes of OBJ text", size);
    return load_obj_c_locale(f, "memory", &d, out);
}
#else
typedef int dgi_model_obj_unused;
#endif
