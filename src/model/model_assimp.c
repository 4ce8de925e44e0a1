/* Model loading through assimp (optional module). */
#include "core/internal.h"
#include "core/model_internal.h"
#include "dmgl/model.h"

#include <assimp/cimport.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

bool dg_model_loading_available(void) { return true; }

/* Merge every mesh under node (with its accumulated transform). */
static void count_node(const struct aiScene *s, const struct aiNode *node, size_t *nv, size_t *ni) {
    for (unsigned i = 0; i < node->mNumMeshes; ++i) {
        const struct aiMesh *m = s->mMeshes[node->mMeshes[i]];
        if (!(m->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
        *nv += m->mNumVertices;
        for (unsigned f = 0; f < m->mNumFaces; ++f)
            if (m->mFaces[f].mNumIndices == 3) *ni += 3;
    }
    for (unsigned c = 0; c < node->mNumChildren; ++c) count_node(s, node->mChildren[c], nv, ni);
}

static dg_mat4 ai_to_mat4(const struct aiMatrix4x4 *a) {
    dg_mat4 m; /* assimp is row-major */
    m.m[0] = a->a1; m.m[4] = a->a2; m.m[8] = a->a3; m.m[12] = a->a4;
    m.m[1] = a->b1; m.m[5] = a->b2; m.m[9] = a->b3; m.m[13] = a->b4;
    m.m[2] = a->c1; m.m[6] = a->c2; m.m[10] = a->c3; m.m[14] = a->c4;
    m.m[3] = a->d1; m.m[7] = a->d2; m.m[11] = a->d3; m.m[15] = a->d4;
    return m;
}

static void fill_node(const struct aiScene *s, const struct aiNode *node, dg_mat4 parent, dg_mesh_data *out,
                      size_t *vbase, size_t *ibase, bool *has_uv) {
    dg_mat4 xf = dg_mat4_mul(parent, ai_to_mat4(&node->mTransformation));
    dg_mat3 nm = dg_mat3_normal_matrix(xf);
    for (unsigned i = 0; i < node->mNumMeshes; ++i) {
        const struct aiMesh *m = s->mMeshes[node->mMeshes[i]];
        if (!(m->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
        if (m->mTextureCoords[0]) *has_uv = true;
        for (unsigned v = 0; v < m->mNumVertices; ++v) {
            dg_vertex *dv = &out->vertices[*vbase + v];
            dg_vec3 p = dg_mat4_transform_point(xf, dg_v3(m->mVertices[v].x, m->mVertices[v].y, m->mVertices[v].z));
            dv->position[0] = p.x; dv->position[1] = p.y; dv->position[2] = p.z;
            if (m->mNormals) {
                dg_vec3 n = dg_vec3_normalize(dg_mat3_mul_vec3(nm, dg_v3(m->mNormals[v].x, m->mNormals[v].y, m->mNormals[v].z)));
                dv->normal[0] = n.x; dv->normal[1] = n.y; dv->normal[2] = n.z;
            }
            if (m->mTextureCoords[0]) {
                dv->uv[0] = m->mTextureCoords[0][v].x;
                dv->uv[1] = m->mTextureCoords[0][v].y;
            }
        }
        for (unsigned f = 0; f < m->mNumFaces; ++f) {
            const struct aiFace *face = &m->mFaces[f];
            if (face->mNumIndices != 3) continue;
            for (int k = 0; k < 3; ++k) out->indices[(*ibase)++] = (uint32_t)(*vbase + face->mIndices[k]);
        }
        *vbase += m->mNumVertices;
    }
    for (unsigned c = 0; c < node->mNumChildren; ++c) fill_node(s, node->mChildren[c], xf, out, vbase, ibase, has_uv);
}

static const unsigned k_import_flags = aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                                       aiProcess_SortByPType | aiProcess_ValidateDataStructure |
                                       aiProcess_FindInvalidData;

/* The imported scene (released here) as one mesh; path names it in messages.
 * The scene is assimp's memory and goes back through aiReleaseImport; what
 * is copied out of it is DMGL's (dgi_calloc). */
static dg_result from_scene(const struct aiScene *scene, const char *path, dg_model_load_desc d, dg_mesh_data *out) {
    if (!scene || !scene->mRootNode || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE)) {
        dg_result r = dgi_fail(DG_ERR_FORMAT, "dg_model_load: \"%s\": %s", path, aiGetErrorString());
        if (scene) aiReleaseImport(scene);
        return r;
    }
    size_t nv = 0, ni = 0;
    count_node(scene, scene->mRootNode, &nv, &ni);
    if (nv == 0 || ni == 0 || nv > 0xFFFFFFF0u || ni > 0xFFFFFFF0u) {
        aiReleaseImport(scene);
        return dgi_fail(DG_ERR_FORMAT, "dg_model_load: \"%s\" has no triangles", path);
    }
    out->vertices = dgi_calloc(nv, sizeof *out->vertices);
    out->indices = dgi_calloc(ni, sizeof *out->indices);
    if (!out->vertices || !out->indices) {
        aiReleaseImport(scene);
        dg_mesh_data_free(out);
        return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_model_load: out of memory");
    }
    out->vertex_count = (uint32_t)nv;
    out->index_count = (uint32_t)ni;
    size_t vb = 0, ib = 0;
    bool has_uv = false;
    fill_node(scene, scene->mRootNode, dg_mat4_identity(), out, &vb, &ib, &has_uv);
    aiReleaseImport(scene);
    out->index_count = (uint32_t)ib;

    dg_result r = DG_OK;
    for (uint32_t i = 0; i < out->vertex_count; ++i)
        for (int k = 0; k < 3; ++k)
            if (!isfinite(out->vertices[i].position[k])) r = dgi_fail(DG_ERR_FORMAT, "dg_model_load: \"%s\" has NaN positions", path);
    if (r == DG_OK && d.z_up) r = dg_mesh_data_transform(out, dg_mat4_rotate(dg_v3(1, 0, 0), -DG_PI / 2));
    if (r == DG_OK && d.center_and_scale) dgi_mesh_data_center_and_scale(out);
    if (r == DG_OK && !d.keep_normals) r = dg_mesh_data_compute_normals(out);
    if (r == DG_OK && !has_uv) r = dg_mesh_data_spherical_uvs(out);
    if (r == DG_OK) r = dg_mesh_data_compute_tangents(out);
    if (r != DG_OK) dg_mesh_data_free(out);
    return r;
}

/* A binary glTF's header and chunks must fit in its bytes. assimp 5.2.5
 * allocates a chunk's declared length before comparing it with the file:
 * a 2 KB GLB whose JSON chunk claimed 2.4 GB made it allocate 2.4 GB
 * (fuzz_assimp; fuzz/regressions/assimp/glb_json_chunk_2g4). `head` holds
 * the file's first bytes (20: header and JSON chunk header), `bin` the 8
 * bytes after the JSON chunk (the BIN chunk's header) or NULL where the
 * file ends there; `size` is the file's length. DG_OK for what is not GLB. */
static uint32_t le32(const uint8_t *p) { return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24; }
static dg_result check_glb(const uint8_t *head, size_t head_len, const uint8_t *bin, size_t size, const char *path) {
    if (head_len < 4 || memcmp(head, "glTF", 4) != 0) return DG_OK;
    if (head_len < 20) return dgi_fail(DG_ERR_FORMAT, "dg_model_load: \"%s\": GLB of %zu bytes, shorter than its header", path, size);
    uint64_t total = le32(head + 8), json = le32(head + 12), bin_len = bin ? le32(bin) : 0;
    if (total > size || 20 + json > size || (bin && 28 + json + bin_len > size))
        return dgi_fail(DG_ERR_FORMAT,
                        "dg_model_load: \"%s\": GLB header claims %llu bytes, a %llu-byte JSON chunk and a %llu-byte "
                        "BIN chunk; the file has %zu",
                        path, (unsigned long long)total, (unsigned long long)json, (unsigned long long)bin_len, size);
    return DG_OK;
}

dg_result dg_model_load(const char *path, const dg_model_load_desc *desc, dg_mesh_data *out) {
    DGI_CHECK_ARG(out, "dg_model_load", "out is NULL");
    memset(out, 0, sizeof *out);
    DGI_CHECK_ARG(path, "dg_model_load", "path is NULL");
    dg_model_load_desc d;
    memset(&d, 0, sizeof d);
    if (desc) d = *desc;
    FILE *f = fopen(path, "rb");
    if (!f) return dgi_fail(DG_ERR_IO, "dg_model_load: cannot open \"%s\"", path);
    uint8_t head[20], bin[8];
    size_t head_len = fread(head, 1, sizeof head, f);
    long size = fseek(f, 0, SEEK_END) == 0 ? ftell(f) : -1;
    bool has_bin = head_len == sizeof head && size >= 28 && (uint64_t)le32(head + 12) + 28 <= (uint64_t)size &&
                   fseek(f, 20 + (long)le32(head + 12), SEEK_SET) == 0 && fread(bin, 1, sizeof bin, f) == sizeof bin;
    fclose(f);
    if (size < 0) return dgi_fail(DG_ERR_IO, "dg_model_load: cannot read \"%s\"", path);
    dg_result r = check_glb(head, head_len, has_bin ? bin : NULL, (size_t)size, path);
    if (r != DG_OK) return r;
    return from_scene(aiImportFile(path, k_import_flags), path, d, out);
}

dg_result dgi_model_load_memory(const void *data, size_t size, const char *hint, const dg_model_load_desc *desc,
                                dg_mesh_data *out) {
    DGI_CHECK_ARG(out, "dg_model_load", "out is NULL");
    memset(out, 0, sizeof *out);
    DGI_CHECK_ARG(data && size > 0 && size <= 0x7fffffffu, "dg_model_load", "data is NULL or its size out of range");
    dg_model_load_desc d;
    memset(&d, 0, sizeof d);
    if (desc) d = *desc;
    const uint8_t *bytes = data;
    uint64_t json = size >= 20 ? le32(bytes + 12) : 0;
    const uint8_t *bin = size >= 28 && json + 28 <= size ? bytes + 20 + json : NULL;
    dg_result r = check_glb(bytes, size < 20 ? size : 20, bin, size, "memory");
    if (r != DG_OK) return r;
    return from_scene(aiImportFileFromMemory(data, (unsigned)size, k_import_flags, hint ? hint : ""), "memory", d, out);
}
