/* CPU rasteriser of a projected mesh into the fluid grid, following GL's
 * rules so that the CPU engine injects what the GPU engine draws: samples
 * at cell centres, top-left fill rule, depth (z/w) interpolated linearly in
 * screen space, the velocity varying interpolated perspective-correctly.
 * Triangles with a vertex at or behind the eye (w <= 0) in either frame are
 * skipped (GL would clip them at the near plane). */
#include "fluid/fluid2d_internal.h"

typedef struct rv {
    float x, y, z;   /* grid space, NDC depth        */
    float inv_w;     /* 1 / w of the current frame    */
    float vx, vy;    /* velocity, cells/s             */
} rv;

static bool project(const dg_mat4 *m, const float p[3], int w, int h, float out[4]) {
    dg_vec4 c = dg_mat4_mul_vec4(*m, dg_v4(p[0], p[1], p[2], 1.0f));
    if (!(c.w > 1e-6f)) return false;
    float iw = 1.0f / c.w;
    out[0] = (c.x * iw * 0.5f + 0.5f) * (float)w;
    out[1] = (c.y * iw * 0.5f + 0.5f) * (float)h;
    out[2] = c.z * iw;
    out[3] = iw;
    return true;
}

/* Edge function of (a -> b) at p: positive on the left of the edge. */
static inline float edge(float ax, float ay, float bx, float by, float px, float py) {
    return (bx - ax) * (py - ay) - (by - ay) * (px - ax);
}

/* Top-left rule for a counter-clockwise triangle (y up): an edge owns the
 * samples on it when it is a "left" edge (going down) or a "top" edge
 * (horizontal, going left). */
static inline bool owns_edge(float ax, float ay, float bx, float by) {
    return (by < ay) || (by == ay && bx < ax);
}

static void raster_triangle(int w, int h, rv a, rv b, rv c, float *depth, uint8_t *solid, float *vel) {
    float area = edge(a.x, a.y, b.x, b.y, c.x, c.y);
    if (!(area != 0.0f) || !dgi_finite(area)) return;
    if (area < 0.0f) { /* make it counter-clockwise */
        rv t = b;
        b = c;
        c = t;
        area = -area;
    }
    float minx = fminf(a.x, fminf(b.x, c.x)), maxx = fmaxf(a.x, fmaxf(b.x, c.x));
    float miny = fminf(a.y, fminf(b.y, c.y)), maxy = fmaxf(a.y, fmaxf(b.y, c.y));
    int i0 = (int)floorf(minx - 0.5f), i1 = (int)ceilf(maxx - 0.5f);
    int j0 = (int)floorf(miny - 0.5f), j1 = (int)ceilf(maxy - 0.5f);
    if (i0 < 0) i0 = 0;
    if (j0 < 0) j0 = 0;
    if (i1 > w - 1) i1 = w - 1;
    if (j1 > h - 1) j1 = h - 1;
    if (i0 > i1 || j0 > j1) return;
    bool own_bc = owns_edge(b.x, b.y, c.x, c.y), own_ca = owns_edge(c.x, c.y, a.x, a.y),
         own_ab = owns_edge(a.x, a.y, b.x, b.y);
    float inv_area = 1.0f / area;
    for (int j = j0; j <= j1; ++j) {
        float py = (float)j + 0.5f;
        for (int i = i0; i <= i1; ++i) {
            float px = (float)i + 0.5f;
            float e0 = edge(b.x, b.y, c.x, c.y, px, py); /* weight of a */
            float e1 = edge(c.x, c.y, a.x, a.y, px, py); /* weight of b */
            float e2 = edge(a.x, a.y, b.x, b.y, px, py); /* weight of c */
            if (e0 < 0.0f || e1 < 0.0f || e2 < 0.0f) continue;
            if ((e0 == 0.0f && !own_bc) || (e1 == 0.0f && !own_ca) || (e2 == 0.0f && !own_ab)) continue;
            float l0 = e0 * inv_area, l1 = e1 * inv_area, l2 = e2 * inv_area;
            float z = l0 * a.z + l1 * b.z + l2 * c.z;
            if (z < -1.0f || z > 1.0f) continue; /* outside the depth range: clipped */
            size_t k = (size_t)j * (size_t)w + (size_t)i;
            if (!(z < depth[k])) continue;
            float p0 = l0 * a.inv_w, p1 = l1 * b.inv_w, p2 = l2 * c.inv_w;
            float s = p0 + p1 + p2;
            if (!(s > 0.0f)) continue;
            float is = 1.0f / s;
            depth[k] = z;
            solid[k] = 1;
            vel[2 * k] = (p0 * a.vx + p1 * b.vx + p2 * c.vx) * is;
            vel[2 * k + 1] = (p0 * a.vy + p1 * b.vy + p2 * c.vy) * is;
        }
    }
}

dg_result dgi_f2_raster_mesh(int w, int h, const dg_mesh_data *mesh, const dg_mat4 *prev_mvp, const dg_mat4 *cur_mvp,
                             float dt, float *depth, uint8_t *solid, float *vel) {
    float inv_dt = 1.0f / dt;
    for (uint32_t t = 0; t + 2 < mesh->index_count; t += 3) {
        rv v[3];
        bool ok = true;
        for (int k = 0; k < 3 && ok; ++k) {
            const float *p = mesh->vertices[mesh->indices[t + (uint32_t)k]].position;
            float cur[4], prev[4];
            ok = project(cur_mvp, p, w, h, cur) && project(prev_mvp, p, w, h, prev);
            if (!ok) break;
            v[k].x = cur[0];
            v[k].y = cur[1];
            v[k].z = cur[2];
            v[k].inv_w = cur[3];
            v[k].vx = (cur[0] - prev[0]) * inv_dt;
            v[k].vy = (cur[1] - prev[1]) * inv_dt;
        }
        if (ok) raster_triangle(w, h, v[0], v[1], v[2], depth, solid, vel);
    }
    return DG_OK;
}
