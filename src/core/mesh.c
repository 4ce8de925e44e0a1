/* Procedural meshes, tangent generation and GPU meshes. */
#include "core/mesh_internal.h"
#include "core/model_internal.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

#define DGI_MAX_SEGMENTS 4096

void dg_mesh_data_free(dg_mesh_data *d) {
    if (!d) return;
    dgi_free(d->vertices);
    dgi_free(d->indices);
    memset(d, 0, sizeof *d);
}

static dg_result mesh_alloc(dg_mesh_data *d, size_t nv, size_t ni, const char *fn) {
    memset(d, 0, sizeof *d);
    if (nv == 0 || ni == 0 || nv > 0xFFFFFFFFu || ni > 0xFFFFFFFFu)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: mesh too large", fn);
    d->vertices = dgi_calloc(nv, sizeof *d->vertices);
    d->indices = dgi_calloc(ni, sizeof *d->indices);
    if (!d->vertices || !d->indices) {
        dg_mesh_data_free(d);
        return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory", fn);
    }
    d->vertex_count = (uint32_t)nv;
    d->index_count = (uint32_t)ni;
    return DG_OK;
}

static void set_vertex(dg_vertex *v, float px, float py, float pz, float nx, float ny, float nz, float u, float t) {
    v->position[0] = px; v->position[1] = py; v->position[2] = pz;
    v->normal[0] = nx; v->normal[1] = ny; v->normal[2] = nz;
    v->uv[0] = u; v->uv[1] = t;
}


dg_result dg_mesh_data_plane(float size, int segments, float uv_repeat, dg_mesh_data *out) {
    DGI_CHECK_ARG(out, "dg_mesh_data_plane", "out is NULL");
    memset(out, 0, sizeof *out);
    DGI_CHECK_ARG(dgi_finite(size) && size > 0 && size <= DG_MESH_MAX_COORD, "dg_mesh_data_plane", "size must be in (0, 1e18]");
    DGI_CHECK_ARG(segments >= 1 && segments <= DGI_MAX_SEGMENTS, "dg_mesh_data_plane", "segments must be 1..4096");
    DGI_CHECK_ARG(dgi_finite(uv_repeat), "dg_mesh_data_plane", "uv_repeat must be finite");
    if (uv_repeat == 0) uv_repeat = 1;
    int n = segments;
    dg_result r = mesh_alloc(out, (size_t)(n + 1) * (n + 1), (size_t)n * n * 6, "dg_mesh_data_plane");
    if (r != DG_OK) return r;
    /* rows run from +z (far, j=0) to... keep CCW seen from +Y: x right, z toward viewer */
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
            float u = (float)i / n, v = (float)j / n;
            dg_vertex *vx = &out->vertices[j * (n + 1) + i];
            set_vertex(vx, (u - 0.5f) * size, 0, (0.5f - v) * size, 0, 1, 0, u * uv_repeat, v * uv_repeat);
        }
    /* with z decreasing along j, the grid winding must be flipped to face +Y */
    uint32_t *idx = out->indices;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            uint32_t a = (uint32_t)(j * (n + 1) + i), b = a + 1, c = a + (uint32_t)(n + 1), d = c + 1;
            *idx++ = a; *idx++ = b; *idx++ = c;
            *idx++ = b; *idx++ = d; *idx++ = c;
        }
    return dg_mesh_data_compute_tangents(out);
}

dg_result dg_mesh_data_cube(float size, dg_mesh_data *out) {
    DGI_CHECK_ARG(out, "dg_mesh_data_cube", "out is NULL");
    memset(out, 0, sizeof *out);
    DGI_CHECK_ARG(dgi_finite(size) && size > 0 && size <= DG_MESH_MAX_COORD, "dg_mesh_data_cube", "size must be in (0, 1e18]");
    dg_result r = mesh_alloc(out, 24, 36, "dg_mesh_data_cube");
    if (r != DG_OK) return r;
    /* Each face: normal n, in-face axes u (right) and v (up) with u x v = n. */
    static const float faces[6][3][3] = {
        {{1, 0, 0}, {0, 0, -1}, {0, 1, 0}},  {{-1, 0, 0}, {0, 0, 1}, {0, 1, 0}},
        {{0, 1, 0}, {1, 0, 0}, {0, 0, -1}},  {{0, -1, 0}, {1, 0, 0}, {0, 0, 1}},
        {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}},   {{0, 0, -1}, {-1, 0, 0}, {0, 1, 0}},
    };
    float h = size * 0.5f;
    for (int f = 0; f < 6; ++f) {
        const float *n = faces[f][0], *u = faces[f][1], *v = faces[f][2];
        for (int k = 0; k < 4; ++k) {
            float su = (k == 1 || k == 2) ? 1.0f : -1.0f, sv = (k >= 2) ? 1.0f : -1.0f;
            dg_vertex *vx = &out->vertices[f * 4 + k];
            set_vertex(vx, h * (n[0] + su * u[0] + sv * v[0]), h * (n[1] + su * u[1] + sv * v[1]),
                       h * (n[2] + su * u[2] + sv * v[2]), n[0], n[1], n[2], su * 0.5f + 0.5f, sv * 0.5f + 0.5f);
        }
        uint32_t b = (uint32_t)f * 4, *idx = out->indices + f * 6;
        idx[0] = b; idx[1] = b + 1; idx[2] = b + 2;
        idx[3] = b; idx[4] = b + 2; idx[5] = b + 3;
    }
    return dg_mesh_data_compute_tangents(out);
}

dg_result dg_mesh_data_sphere(float radius, int slices, int stacks, dg_mesh_data *out) {
    DGI_CHECK_ARG(out, "dg_mesh_data_sphere", "out is NULL");
    memset(out, 0, sizeof *out);
    DGI_CHECK_ARG(dgi_finite(radius) && radius > 0 && radius <= DG_MESH_MAX_COORD, "dg_mesh_data_sphere",
                  "radius must be in (0, 1e18]");
    DGI_CHECK_ARG(slices >= 3 && slices <= DGI_MAX_SEGMENTS && stacks >= 2 && stacks <= DGI_MAX_SEGMENTS,
                  "dg_mesh_data_sphere", "slices must be 3..4096 and stacks 2..4096");
    /* The pole rows have one triangle per cell, not two (no degenerate ones). */
    dg_result r = mesh_alloc(out, (size_t)(slices + 1) * (stacks + 1), (size_t)slices * (stacks - 1) * 6, "dg_mesh_data_sphere");
    if (r != DG_OK) return r;
    for (int j = 0; j <= stacks; ++j) {
        float v = (float)j / stacks, theta = v * DG_PI; /* from the north pole */
        float st = (j == 0 || j == stacks) ? 0.0f : sinf(theta), ct = j == 0 ? 1.0f : j == stacks ? -1.0f : cosf(theta);
        for (int i = 0; i <= slices; ++i) {
            float u = (float)i / slices, phi = u * 2.0f * DG_PI;
            float x = st * sinf(phi), y = ct, z = st * cosf(phi);
            set_vertex(&out->vertices[j * (slices + 1) + i], radius * x, radius * y, radius * z, x, y, z, u, 1.0f - v);
        }
    }
    uint32_t *idx = out->indices;
    for (int j = 0; j < stacks; ++j)
        for (int i = 0; i < slices; ++i) {
            uint32_t a = (uint32_t)(j * (slices + 1) + i), b = a + 1;
            uint32_t c = a + (uint32_t)(slices + 1), d = c + 1;
            if (j != 0) { *idx++ = a; *idx++ = c; *idx++ = b; }
            if (j != stacks - 1) { *idx++ = b; *idx++ = c; *idx++ = d; }
        }
    return dg_mesh_data_compute_tangents(out);
}

dg_result dg_mesh_data_torus(float major, float minor, int rings, int sides, dg_mesh_data *out) {
    DGI_CHECK_ARG(out, "dg_mesh_data_torus", "out is NULL");
    memset(out, 0, sizeof *out);
    DGI_CHECK_ARG(dgi_finite(major) && dgi_finite(minor) && major > 0 && minor > 0 && major + minor <= DG_MESH_MAX_COORD,
                  "dg_mesh_data_torus", "radii must be > 0 and major + minor <= 1e18");
    DGI_CHECK_ARG(rings >= 3 && sides >= 3 && rings <= DGI_MAX_SEGMENTS && sides <= DGI_MAX_SEGMENTS, "dg_mesh_data_torus",
                  "rings and sides must be 3..4096");
    dg_result r = mesh_alloc(out, (size_t)(rings + 1) * (sides + 1), (size_t)rings * sides * 6, "dg_mesh_data_torus");
    if (r != DG_OK) return r;
    for (int j = 0; j <= sides; ++j) {
        float v = (float)j / sides, b = v * 2.0f * DG_PI;
        for (int i = 0; i <= rings; ++i) {
            float u = (float)i / rings, a = u * 2.0f * DG_PI;
            float nx = cosf(b) * sinf(a), ny = sinf(b), nz = cosf(b) * cosf(a);
            float cx = major * sinf(a), cz = major * cosf(a);
            set_vertex(&out->vertices[j * (rings + 1) + i], cx + minor * nx, minor * ny, cz + minor * nz, nx, ny, nz, u, v);
        }
    }
    /* j grows with the tube angle upward on the outside: flip to stay CCW outward */
    uint32_t *idx = out->indices;
    for (int j = 0; j < sides; ++j)
        for (int i = 0; i < rings; ++i) {
            uint32_t a = (uint32_t)(j * (rings + 1) + i), b = a + 1, c = a + (uint32_t)(rings + 1), d = c + 1;
            *idx++ = a; *idx++ = b; *idx++ = c;
            *idx++ = b; *idx++ = d; *idx++ = c;
        }
    return dg_mesh_data_compute_tangents(out);
}

dg_result dg_mesh_data_cylinder(float radius, float height, int slices, dg_mesh_data *out) {
    DGI_CHECK_ARG(out, "dg_mesh_data_cylinder", "out is NULL");
    memset(out, 0, sizeof *out);
    DGI_CHECK_ARG(dgi_finite(radius) && dgi_finite(height) && radius > 0 && height > 0 && radius <= DG_MESH_MAX_COORD &&
                      height <= DG_MESH_MAX_COORD,
                  "dg_mesh_data_cylinder", "radius and height must be in (0, 1e18]");
    DGI_CHECK_ARG(slices >= 3 && slices <= DGI_MAX_SEGMENTS, "dg_mesh_data_cylinder", "slices must be 3..4096");
    size_t side_v = (size_t)(slices + 1) * 2, cap_v = (size_t)(slices + 2);
    dg_result r = mesh_alloc(out, side_v + 2 * cap_v, (size_t)slices * 12, "dg_mesh_data_cylinder");
    if (r != DG_OK) return r;
    float h = height * 0.5f;
    for (int j = 0; j < 2; ++j)
        for (int i = 0; i <= slices; ++i) {
            float u = (float)i / slices, a = u * 2.0f * DG_PI;
            float x = sinf(a), z = cosf(a);
            set_vertex(&out->vertices[j * (slices + 1) + i], radius * x, j ? h : -h, radius * z, x, 0, z, u, (float)j);
        }
    uint32_t *idx = out->indices;
    for (int i = 0; i < slices; ++i) { /* bottom row 0, top row 1: CCW seen from outside */
        uint32_t a = (uint32_t)i, b = a + 1, c = a + (uint32_t)(slices + 1), d = c + 1;
        *idx++ = a; *idx++ = b; *idx++ = c;
        *idx++ = b; *idx++ = d; *idx++ = c;
    }
    for (int cap = 0; cap < 2; ++cap) {
        uint32_t base = (uint32_t)(side_v + cap * cap_v);
        float y = cap ? h : -h, ny = cap ? 1.0f : -1.0f;
        set_vertex(&out->vertices[base], 0, y, 0, 0, ny, 0, 0.5f, 0.5f);
        for (int i = 0; i <= slices; ++i) {
            float a = (float)i / slices * 2.0f * DG_PI;
            set_vertex(&out->vertices[base + 1 + i], radius * sinf(a), y, radius * cosf(a), 0, ny, 0,
                       0.5f + 0.5f * sinf(a), 0.5f + 0.5f * cosf(a));
        }
        for (int i = 0; i < slices; ++i) {
            *idx++ = base;
            *idx++ = cap ? base + 1 + (uint32_t)i : base + 2 + (uint32_t)i;
            *idx++ = cap ? base + 2 + (uint32_t)i : base + 1 + (uint32_t)i;
        }
    }
    return dg_mesh_data_compute_tangents(out);
}

static bool mesh_valid(const dg_mesh_data *d) {
    if (!d || !d->vertices || !d->indices || d->vertex_count == 0 || d->index_count == 0 || d->index_count % 3)
        return false;
    for (uint32_t i = 0; i < d->index_count; ++i)
        if (d->indices[i] >= d->vertex_count) return false;
    return true;
}

/* v as a unit vector (zero stays zero), whatever its magnitude in double. */
static dg_vec3 unit_dir(const double v[3]) {
    double m = fmax(fabs(v[0]), fmax(fabs(v[1]), fabs(v[2])));
    if (!(m > 0.0) || !isfinite(m)) return dg_v3(0, 0, 0);
    double x = v[0] / m, y = v[1] / m, z = v[2] / m, l = sqrt(x * x + y * y + z * z);
    return dg_v3((float)(x / l), (float)(y / l), (float)(z / l));
}

dg_result dg_mesh_data_compute_tangents(dg_mesh_data *d) {
    DGI_CHECK_ARG(mesh_valid(d), "dg_mesh_data_compute_tangents", "mesh data is NULL, empty or has bad indices");
    size_t n = d->vertex_count;
    /* in double: the products of any two finite float differences are
     * finite there, so huge (or tiny) positions and uvs give tangents */
    double *tan = dgi_calloc(n * 6, sizeof *tan); /* tangent xyz, bitangent xyz */
    if (!tan) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_mesh_data_compute_tangents: out of memory");
    for (uint32_t t = 0; t < d->index_count; t += 3) {
        uint32_t i0 = d->indices[t], i1 = d->indices[t + 1], i2 = d->indices[t + 2];
        const dg_vertex *a = &d->vertices[i0], *b = &d->vertices[i1], *c = &d->vertices[i2];
        double e1[3], e2[3];
        for (int k = 0; k < 3; ++k) {
            e1[k] = (double)b->position[k] - a->position[k];
            e2[k] = (double)c->position[k] - a->position[k];
        }
        double du1 = (double)b->uv[0] - a->uv[0], dv1 = (double)b->uv[1] - a->uv[1];
        double du2 = (double)c->uv[0] - a->uv[0], dv2 = (double)c->uv[1] - a->uv[1];
        double det = du1 * dv2 - du2 * dv1;
        if (fabs(det) < 1e-12) continue;
        double inv = 1.0 / det;
        double tv[3], bv[3];
        for (int k = 0; k < 3; ++k) {
            tv[k] = (e1[k] * dv2 - e2[k] * dv1) * inv;
            bv[k] = (e2[k] * du1 - e1[k] * du2) * inv;
        }
        uint32_t ids[3] = {i0, i1, i2};
        for (int v = 0; v < 3; ++v)
            for (int k = 0; k < 3; ++k) {
                tan[ids[v] * 6 + k] += tv[k];
                tan[ids[v] * 6 + 3 + k] += bv[k];
            }
    }
    for (size_t i = 0; i < n; ++i) {
        dg_vertex *v = &d->vertices[i];
        /* directions only: brought to unit scale before they meet floats
         * (a file's normal of 1e30 made Gram-Schmidt inf - inf = NaN) */
        double nd[3] = {v->normal[0], v->normal[1], v->normal[2]};
        dg_vec3 nn = unit_dir(nd);
        dg_vec3 t = unit_dir(tan + i * 6), b = unit_dir(tan + i * 6 + 3);
        /* Gram-Schmidt against the normal */
        t = dg_vec3_sub(t, dg_vec3_scale(nn, dg_vec3_dot(nn, t)));
        if (dg_vec3_length(t) < 1e-8f) {
            /* no uv gradient: any vector perpendicular to n */
            dg_vec3 axis = fabsf(nn.x) < 0.9f ? dg_v3(1, 0, 0) : dg_v3(0, 1, 0);
            t = dg_vec3_cross(axis, nn);
        }
        t = dg_vec3_normalize(t);
        float w = dg_vec3_dot(dg_vec3_cross(nn, t), b) < 0.0f ? -1.0f : 1.0f;
        v->tangent[0] = t.x; v->tangent[1] = t.y; v->tangent[2] = t.z; v->tangent[3] = w;
    }
    dgi_free(tan);
    return DG_OK;
}

dg_result dg_mesh_data_compute_normals(dg_mesh_data *d) {
    DGI_CHECK_ARG(mesh_valid(d), "dg_mesh_data_compute_normals", "mesh data is NULL, empty or has bad indices");
    /* sums in double, as for the tangents: cross products of huge or tiny
     * float edges neither overflow to NaN nor vanish */
    double *sum = dgi_calloc((size_t)d->vertex_count * 3, sizeof *sum);
    if (!sum) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_mesh_data_compute_normals: out of memory");
    for (uint32_t t = 0; t < d->index_count; t += 3) {
        const float *pa = d->vertices[d->indices[t]].position, *pb = d->vertices[d->indices[t + 1]].position,
                    *pc = d->vertices[d->indices[t + 2]].position;
        double e1[3], e2[3];
        for (int k = 0; k < 3; ++k) e1[k] = (double)pb[k] - pa[k], e2[k] = (double)pc[k] - pa[k];
        double fn[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                        e1[0] * e2[1] - e1[1] * e2[0]}; /* area weighted */
        for (int v = 0; v < 3; ++v)
            for (int k = 0; k < 3; ++k) sum[(size_t)d->indices[t + v] * 3 + k] += fn[k];
    }
    for (uint32_t i = 0; i < d->vertex_count; ++i) {
        float *nn = d->vertices[i].normal;
        dg_vec3 v = unit_dir(sum + (size_t)i * 3);
        if (dg_vec3_length(v) == 0.0f) v = dg_v3(0, 1, 0);
        nn[0] = v.x; nn[1] = v.y; nn[2] = v.z;
    }
    dgi_free(sum);
    return DG_OK;
}

void dgi_mesh_data_center_and_scale(dg_mesh_data *d) {
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY}, c[3], radius = 0;
    for (uint32_t i = 0; i < d->vertex_count; ++i)
        for (int k = 0; k < 3; ++k) lo[k] = fmin(lo[k], d->vertices[i].position[k]), hi[k] = fmax(hi[k], d->vertices[i].position[k]);
    for (int k = 0; k < 3; ++k) c[k] = 0.5 * lo[k] + 0.5 * hi[k];
    for (uint32_t i = 0; i < d->vertex_count; ++i) {
        const float *p = d->vertices[i].position;
        double x = p[0] - c[0], y = p[1] - c[1], z = p[2] - c[2];
        radius = fmax(radius, sqrt(x * x + y * y + z * z));
    }
    double s = radius > 0 ? 1.0 / radius : 1.0;
    /* a uniform scale and a translation: normals and tangents stay */
    for (uint32_t i = 0; i < d->vertex_count; ++i)
        for (int k = 0; k < 3; ++k) d->vertices[i].position[k] = (float)((d->vertices[i].position[k] - c[k]) * s);
}

dg_result dg_mesh_data_bounds(const dg_mesh_data *d, dg_vec3 *mn, dg_vec3 *mx) {
    DGI_CHECK_ARG(d && d->vertices && d->vertex_count, "dg_mesh_data_bounds", "mesh data is NULL or empty");
    DGI_CHECK_ARG(mn && mx, "dg_mesh_data_bounds", "min or max is NULL");
    float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (uint32_t i = 0; i < d->vertex_count; ++i)
        for (int k = 0; k < 3; ++k) {
            float p = d->vertices[i].position[k];
            if (p < lo[k]) lo[k] = p;
            if (p > hi[k]) hi[k] = p;
        }
    *mn = dg_v3(lo[0], lo[1], lo[2]);
    *mx = dg_v3(hi[0], hi[1], hi[2]);
    return DG_OK;
}

dg_result dg_mesh_data_copy(const dg_mesh_data *src, dg_mesh_data *out) {
    DGI_CHECK_ARG(out, "dg_mesh_data_copy", "out is NULL");
    memset(out, 0, sizeof *out);
    DGI_CHECK_ARG(mesh_valid(src), "dg_mesh_data_copy", "source mesh is NULL, empty or has bad indices");
    dg_result r = mesh_alloc(out, src->vertex_count, src->index_count, "dg_mesh_data_copy");
    if (r != DG_OK) return r;
    memcpy(out->vertices, src->vertices, sizeof *src->vertices * src->vertex_count);
    memcpy(out->indices, src->indices, sizeof *src->indices * src->index_count);
    return DG_OK;
}

dg_result dg_mesh_data_transform(dg_mesh_data *d, dg_mat4 m) {
    DGI_CHECK_ARG(d && d->vertices && d->vertex_count, "dg_mesh_data_transform", "mesh data is NULL or empty");
    DGI_CHECK_ARG(dg_mat4_is_finite(&m), "dg_mesh_data_transform", "matrix has NaN or Inf");
    dg_mat3 nm = dg_mat3_normal_matrix(m);
    for (uint32_t i = 0; i < d->vertex_count; ++i) {
        dg_vertex *v = &d->vertices[i];
        dg_vec3 p = dg_mat4_transform_point(m, dg_v3(v->position[0], v->position[1], v->position[2]));
        dg_vec3 n = dg_vec3_normalize(dg_mat3_mul_vec3(nm, dg_v3(v->normal[0], v->normal[1], v->normal[2])));
        dg_vec3 t = dg_vec3_normalize(dg_mat4_transform_dir(m, dg_v3(v->tangent[0], v->tangent[1], v->tangent[2])));
        v->position[0] = p.x; v->position[1] = p.y; v->position[2] = p.z;
        v->normal[0] = n.x; v->normal[1] = n.y; v->normal[2] = n.z;
        v->tangent[0] = t.x; v->tangent[1] = t.y; v->tangent[2] = t.z;
    }
    return DG_OK;
}

dg_result dg_mesh_data_spherical_uvs(dg_mesh_data *d) {
    DGI_CHECK_ARG(d && d->vertices && d->vertex_count, "dg_mesh_data_spherical_uvs", "mesh data is NULL or empty");
    dg_vec3 mn, mx;
    dg_mesh_data_bounds(d, &mn, &mx);
    dg_vec3 c = dg_vec3_scale(dg_vec3_add(mn, mx), 0.5f);
    for (uint32_t i = 0; i < d->vertex_count; ++i) {
        dg_vertex *v = &d->vertices[i];
        dg_vec3 p = dg_vec3_normalize(dg_vec3_sub(dg_v3(v->position[0], v->position[1], v->position[2]), c));
        v->uv[0] = 0.5f + atan2f(p.x, p.z) / (2.0f * DG_PI);
        v->uv[1] = 0.5f + asinf(p.y < -1 ? -1 : p.y > 1 ? 1 : p.y) / DG_PI;
    }
    return DG_OK;
}

/* ---- GPU meshes --------------------------------------------------------- */

dg_result dgi_mesh_build_gl(dg_mesh *m) {
    dg_result r = DG_OK;
    while (glGetError() != GL_NO_ERROR) {
    }
    glGenBuffers(1, &m->vbo);
    glBindBuffer(GL_ARRAY_BUFFER, m->vbo);
    glBufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(sizeof(dg_vertex) * m->data.vertex_count), m->data.vertices, GL_STATIC_DRAW);
    glGenBuffers(1, &m->ibo);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, m->ibo);
    m->index_count = (GLsizei)m->data.index_count;
    if (m->data.vertex_count <= 65536) {
        uint16_t *s = dgi_malloc(sizeof *s * m->data.index_count);
        if (!s) r = dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_mesh_create: out of memory");
        else {
            for (uint32_t i = 0; i < m->data.index_count; ++i) s[i] = (uint16_t)m->data.indices[i];
            glBufferData(GL_ELEMENT_ARRAY_BUFFER, (GLsizeiptr)(sizeof *s * m->data.index_count), s, GL_STATIC_DRAW);
            dgi_free(s);
        }
        m->index_type = GL_UNSIGNED_SHORT;
    } else {
        glBufferData(GL_ELEMENT_ARRAY_BUFFER, (GLsizeiptr)(sizeof(uint32_t) * m->data.index_count), m->data.indices, GL_STATIC_DRAW);
        m->index_type = GL_UNSIGNED_INT;
    }
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);
    if (r == DG_OK) r = dgi_gl_check_always(m->ctx, "dg_mesh_create");
    return r;
}

dg_result dg_mesh_create(dg_context *ctx, const dg_mesh_data *data, dg_mesh **out) {
    DGI_CHECK_ARG(out, "dg_mesh_create", "out is NULL");
    *out = NULL;
    DGI_CHECK_CTX(ctx, "dg_mesh_create");
    DGI_CHECK_ARG(mesh_valid(data), "dg_mesh_create", "mesh data is NULL, empty, not triangles or has out-of-range indices");
    /* NaN or huge vertices were drawn (and rasterised differently per GPU) */
    for (uint32_t i = 0; i < data->vertex_count; ++i) {
        const dg_vertex *v = &data->vertices[i];
        bool ok = true;
        for (int k = 0; k < 3; ++k) ok = ok && dgi_finite(v->position[k]) && fabsf(v->position[k]) <= DG_MESH_MAX_COORD;
        for (int k = 0; k < 3; ++k) ok = ok && dgi_finite(v->normal[k]);
        for (int k = 0; k < 4; ++k) ok = ok && dgi_finite(v->tangent[k]);
        ok = ok && dgi_finite(v->uv[0]) && dgi_finite(v->uv[1]);
        if (!ok)
            return dgi_fail(DG_ERR_INVALID_ARGUMENT,
                            "dg_mesh_create: vertex %u has a NaN or infinite value or a position beyond 1e18", i);
    }
    dgi_ensure_current(ctx);
    if (data->vertex_count > 65536 && !ctx->caps.uint_index)
        return dgi_fail(DG_ERR_UNSUPPORTED, "dg_mesh_create: %u vertices need 32-bit indices (GL_OES_element_index_uint)",
                        data->vertex_count);
    dg_mesh *m = dgi_calloc(1, sizeof *m);
    if (!m) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_mesh_create: out of memory");
    m->ctx = ctx;
    dgi_context_attach(ctx, m);
    dgi_context_on_restore(ctx, m, dgi_mesh_restore);
    dg_result r = dg_mesh_data_copy(data, &m->data);
    if (r != DG_OK) {
        dgi_context_detach(ctx, m);
        dgi_free(m);
        return r;
    }
    dg_mesh_data_bounds(&m->data, &m->bounds_min, &m->bounds_max);
    r = dgi_mesh_build_gl(m);
    if (r != DG_OK) {
        dg_mesh_destroy(m);
        return r;
    }
    *out = m;
    return DG_OK;
}

void dg_mesh_destroy(dg_mesh *m) {
    if (!m) return;
    dgi_ensure_current(m->ctx);
    if (m->vbo) glDeleteBuffers(1, &m->vbo);
    if (m->ibo) glDeleteBuffers(1, &m->ibo);
    dg_mesh_data_free(&m->data);
    dgi_context_detach(m->ctx, m);
    dgi_free(m);
}

const dg_mesh_data *dg_mesh_get_data(const dg_mesh *m) { return m ? &m->data : NULL; }
