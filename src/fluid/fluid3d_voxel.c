/* Voxelisation of a moving mesh into fluid3d obstacle cells.
 *
 * Inside test: along each axis, rays through the cell centres collect their
 * crossings with the triangles (a 2D point-in-triangle test in the plane
 * across the ray, with the top-left rule so a ray through a shared edge or
 * vertex is counted once); a cell is inside on that axis when an odd number
 * of crossings lies before its centre. A cell is solid when at least two of
 * the three axes agree, so a small hole or a stray triangle flips one vote
 * at most. Cells a triangle passes through are solid as well (a thin shell
 * of samples no more than half a cell apart, each marking the cell it lies
 * strictly inside), so thin or open meshes still block the flow; this
 * conservative shell makes a closed mesh up to one cell thicker than its
 * cell-centre volume. Every solid cell moves with the velocity of the point
 * at its centre.
 */
#include "fluid/fluid3d_internal.h"

#include <math.h>
#include <string.h>

typedef struct hit {
    long ray;
    float a;
} hit;

typedef struct hit_list {
    hit *items;
    size_t count, cap;
} hit_list;

static bool push_hit(hit_list *l, long ray, double a) {
    if (l->count == l->cap) {
        size_t cap = l->cap ? l->cap * 2 : 4096;
        hit *n = (hit *)dgi_realloc(l->items, l->cap * sizeof *n, cap * sizeof *n);
        if (!n) return false;
        l->items = n;
        l->cap = cap;
    }
    l->items[l->count].ray = ray;
    l->items[l->count].a = (float)a;
    l->count++;
    return true;
}

static int cmp_hit(const void *pa, const void *pb) {
    const hit *a = (const hit *)pa, *b = (const hit *)pb;
    if (a->ray != b->ray) return a->ray < b->ray ? -1 : 1;
    return a->a < b->a ? -1 : (a->a > b->a ? 1 : 0);
}

static double orient(const double *a, const double *b, const double *c) {
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

/* Counter-clockwise edge a->b: top (horizontal, going left) or left (going down). */
static bool top_left(const double *a, const double *b) {
    return (a[1] == b[1] && b[0] < a[0]) || b[1] < a[1];
}

static bool inside_edge(double w, const double *a, const double *b) { return w > 0.0 || (w == 0.0 && top_left(a, b)); }

static double clamp_to_grid(double v, int size) { return fmin(fmax(v, -1.0), (double)size + 1.0); }

/* Collect the crossings of rays along axis `ax` with every triangle. */
static bool collect_axis(const double *pos, const dg_mesh_data *mesh, int ax, const int n[3], hit_list *hits) {
    int bx = (ax + 1) % 3, cx = (ax + 2) % 3;
    for (uint32_t t = 0; t + 2 < mesh->index_count; t += 3) {
        const double *P[3] = {pos + 3 * mesh->indices[t], pos + 3 * mesh->indices[t + 1], pos + 3 * mesh->indices[t + 2]};
        double q[3][2];
        for (int v = 0; v < 3; v++) {
            q[v][0] = P[v][bx];
            q[v][1] = P[v][cx];
        }
        double area = orient(q[0], q[1], q[2]);
        if (area == 0.0) continue; /* edge-on: the neighbours account for the crossing */
        int o[3] = {0, 1, 2};
        if (area < 0.0) {
            o[1] = 2;
            o[2] = 1;
            area = -area;
        }
        const double *a = q[o[0]], *b = q[o[1]], *c = q[o[2]];
        /* the bounds kept within a cell of the grid before they become
         * ints: a mesh far outside (5e19 cells) overflowed the conversion */
        double lo0 = clamp_to_grid(fmin(a[0], fmin(b[0], c[0])), n[bx]), hi0 = clamp_to_grid(fmax(a[0], fmax(b[0], c[0])), n[bx]);
        double lo1 = clamp_to_grid(fmin(a[1], fmin(b[1], c[1])), n[cx]), hi1 = clamp_to_grid(fmax(a[1], fmax(b[1], c[1])), n[cx]);
        int j0 = (int)ceil(lo0 - 0.5), j1 = (int)floor(hi0 - 0.5);
        int k0 = (int)ceil(lo1 - 0.5), k1 = (int)floor(hi1 - 0.5);
        if (j0 < 0) j0 = 0;
        if (k0 < 0) k0 = 0;
        if (j1 > n[bx] - 1) j1 = n[bx] - 1;
        if (k1 > n[cx] - 1) k1 = n[cx] - 1;
        for (int k = k0; k <= k1; k++)
            for (int j = j0; j <= j1; j++) {
                double p[2] = {j + 0.5, k + 0.5};
                double w0 = orient(b, c, p), w1 = orient(c, a, p), w2 = orient(a, b, p);
                if (!inside_edge(w0, b, c) || !inside_edge(w1, c, a) || !inside_edge(w2, a, b)) continue;
                double av = (w0 * P[o[0]][ax] + w1 * P[o[1]][ax] + w2 * P[o[2]][ax]) / area;
                if (!push_hit(hits, (long)j + (long)n[bx] * k, av)) return false;
            }
    }
    return true;
}

/* Velocity of the point at a cell's centre: where it is now minus where the
 * motion had it dt ago. Both transforms are affine, so the vertices'
 * velocities (model * v - prev * v) / dt span exactly this field and the
 * cell takes what their barycentric blend would give at its centre. */
static void cell_velocity(const dg_mat4 *back, double idt, int x, int y, int z, float *out) {
    double c[3] = {x + 0.5, y + 0.5, z + 0.5};
    const float *m = back->m;
    for (int r = 0; r < 3; r++) {
        double before = m[r] * c[0] + m[4 + r] * c[1] + m[8 + r] * c[2] + m[12 + r];
        out[r] = (float)((c[r] - before) * idt);
    }
}

static size_t cell_index(const int n[3], int x, int y, int z) {
    return (size_t)x + (size_t)n[0] * ((size_t)y + (size_t)n[1] * (size_t)z);
}

/* Parity votes along axis ax: between each pair of crossings of a grid
 * ray with the surface, every cell centre gets a vote (hits sorted here). */
static void vote_axis(hit_list *hits, int ax, const int n[3], uint8_t *votes) {
    qsort(hits->items, hits->count, sizeof(hit), cmp_hit);
    int bx = (ax + 1) % 3, cx = (ax + 2) % 3;
    size_t h = 0;
    while (h < hits->count) {
        size_t e = h;
        while (e < hits->count && hits->items[e].ray == hits->items[h].ray) e++;
        long ray = hits->items[h].ray;
        int jb = (int)(ray % n[bx]), jc = (int)(ray / n[bx]);
        /* Pairs of crossings bound the inside; an unpaired last one (open mesh) is dropped. */
        for (size_t q = h; q + 1 < e; q += 2) {
            float a0 = (float)clamp_to_grid(hits->items[q].a, n[ax]), a1 = (float)clamp_to_grid(hits->items[q + 1].a, n[ax]);
            int i0 = (int)ceil(a0 - 0.5f), i1 = (int)ceil(a1 - 0.5f) - 1; /* centres in [a0, a1) */
            if (i0 < 0) i0 = 0;
            if (i1 > n[ax] - 1) i1 = n[ax] - 1;
            for (int i = i0; i <= i1; i++) {
                int c3[3];
                c3[ax] = i;
                c3[bx] = jb;
                c3[cx] = jc;
                votes[cell_index(n, c3[0], c3[1], c3[2])]++;
            }
        }
        h = e;
    }
}

/* The shell: cells hit by samples over triangle (A, B, C) at most half a
 * cell apart become solid (if not already); returns how many. */
static long mark_shell(const double *A, const double *B, const double *C, const int n[3], const dg_mat4 *back,
                       double idt, uint8_t *solid, float *velocity) {
    double lmax = 0.0;
    for (int r = 0; r < 3; r++) {
        lmax = fmax(lmax, fabs(A[r] - B[r]));
        lmax = fmax(lmax, fabs(B[r] - C[r]));
        lmax = fmax(lmax, fabs(C[r] - A[r]));
    }
    /* Skip triangles entirely outside the grid. */
    for (int r = 0; r < 3; r++)
        if (fmax(A[r], fmax(B[r], C[r])) < 0.0 || fmin(A[r], fmin(B[r], C[r])) > (double)n[r]) return 0;
    double steps = ceil(lmax * 2.0); /* clamp in double: (int) of a huge value is undefined */
    int s = !(steps >= 1.0) ? 1 : steps > 4096.0 ? 4096 : (int)steps;
    long marked = 0;
    for (int a = 0; a <= s; a++)
        for (int b = 0; a + b <= s; b++) {
            double la = (double)a / s, lb = (double)b / s, lc = 1.0 - la - lb;
            int c3[3];
            bool in = true;
            for (int r = 0; r < 3; r++) {
                double p = la * A[r] + lb * B[r] + lc * C[r];
                double fl = floor(p);
                /* A sample exactly on a cell boundary belongs to neither
                 * side: faces lying on grid planes add no layer. The range
                 * is checked before the conversion (a far vertex puts p
                 * beyond int). */
                if (!(fl >= 0.0 && fl < (double)n[r]) || p == fl) {
                    in = false;
                    break;
                }
                c3[r] = (int)fl;
            }
            if (!in) continue;
            size_t e = cell_index(n, c3[0], c3[1], c3[2]);
            if (solid[e]) continue;
            marked++;
            solid[e] = 1;
            cell_velocity(back, idt, c3[0], c3[1], c3[2], velocity + 3 * e);
        }
    return marked;
}

long dgi_fluid3d_voxelize(const dg_mesh_data *mesh, dg_mat4 prev_model, dg_mat4 model, float dt, int nx, int ny, int nz,
                          uint8_t *solid, float *velocity) {
    static const char *fn = "dg_fluid3d_inject_mesh";
    dg_mat4 inv;
    if (!dg_mat4_inverse(model, &inv)) {
        dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: model matrix is singular", fn);
        return -1;
    }
    dg_mat4 back = dg_mat4_mul(prev_model, inv); /* grid now -> grid one step ago */
    const int n[3] = {nx, ny, nz};
    size_t cells = (size_t)nx * (size_t)ny * (size_t)nz;
    double *pos = (double *)dgi_malloc(sizeof(double) * 3 * mesh->vertex_count);
    uint8_t *votes = (uint8_t *)dgi_calloc(cells, 1);
    hit_list hits = {0};
    long marked = -1;
    if (!pos || !votes) {
        dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory", fn);
        goto done;
    }
    const double idt = 1.0 / (double)dt;
    for (uint32_t i = 0; i < mesh->vertex_count; i++) {
        const float *v = mesh->vertices[i].position;
        for (int r = 0; r < 3; r++)
            pos[3 * i + r] = model.m[r] * v[0] + model.m[4 + r] * v[1] + model.m[8 + r] * v[2] + model.m[12 + r];
    }
    for (int ax = 0; ax < 3; ax++) {
        hits.count = 0;
        if (!collect_axis(pos, mesh, ax, n, &hits)) {
            dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory", fn);
            goto done;
        }
        if (hits.count > 0) vote_axis(&hits, ax, n, votes);
    }
    /* The inside: cells with votes along at least two axes. */
    marked = 0;
    for (int z = 0; z < nz; z++)
        for (int y = 0; y < ny; y++)
            for (int x = 0; x < nx; x++) {
                size_t e = cell_index(n, x, y, z);
                if (votes[e] < 2) continue;
                solid[e] = 1;
                cell_velocity(&back, idt, x, y, z, velocity + 3 * e);
                marked++;
            }
    for (uint32_t t = 0; t + 2 < mesh->index_count; t += 3) {
        const uint32_t *id = mesh->indices + t;
        marked += mark_shell(pos + 3 * id[0], pos + 3 * id[1], pos + 3 * id[2], n, &back, idt, solid, velocity);
    }
done:
    dgi_free(pos);
    dgi_free(votes);
    dgi_free(hits.items);
    return marked;
}

/* ---- Obstacles on the multigrid levels (host side, both engines) ---- */

void dgi_f3_coarse_flags(const float *fine, long fsx, long fsxy, const int fine_n[3], float *coarse, long csx, long csxy,
                         const int coarse_n[3]) {
    for (int K = 1; K <= coarse_n[2]; K++)
        for (int J = 1; J <= coarse_n[1]; J++)
            for (int I = 1; I <= coarse_n[0]; I++) {
                float any = 0.0f;
                for (int a = 0; a < 8; a++) {
                    int i = 2 * I - 1 + (a & 1), j = 2 * J - 1 + ((a >> 1) & 1), k = 2 * K - 1 + ((a >> 2) & 1);
                    if (i > fine_n[0] || j > fine_n[1] || k > fine_n[2]) continue;
                    if (fine[i + (long)j * fsx + (long)k * fsxy] != 0.0f) any = 1.0f;
                }
                coarse[I + (long)J * csx + (long)K * csxy] = any;
            }
}
