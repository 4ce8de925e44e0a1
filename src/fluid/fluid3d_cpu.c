/* fluid3d CPU engine: the reference discretisation (see dmgl/fluid3d.h).
 *
 * Storage: every field is a float array over the grid padded by one ghost
 * cell on each side, x fastest: index(i, j, k) = i + sx * (j + sy * k) with
 * interior cells 1..n. The three scalars are interleaved four floats per
 * cell (density, temperature, fuel, unused), so one trilinear tap serves
 * them all with 4-wide loads. Cell i's centre is at padded coordinate i, the x face
 * u[i] lies between cells i-1 and i (coordinate i - 0.5), so u runs over
 * 1..nx+1 (the two walls included); likewise v in y and w in z.
 *
 * Obstacles and walls: fl = 1 in fluid cells and in the ghosts of open faces,
 * 0 in solid cells and the ghosts of closed walls. Pressure is kept 0 in solid
 * cells and in every ghost, so the Jacobi update over all six neighbours,
 *     p = inv_n * (sum of neighbour p - div),   inv_n = 1 / (fluid neighbours),
 * is the Neumann condition at solids and walls and p = 0 outside open faces.
 *
 * Loops run over contiguous x rows with restrict pointers so the compiler
 * vectorises them; passes split their z range between threads where the
 * engine has more than one.
 */
#if defined(__GNUC__) && !defined(__clang__)
/* -O2 on GCC 12 only vectorises loops whose trip count is a known multiple
 * of the vector width; the stencil rows here are not. */
#pragma GCC optimize("O3")
#endif

#include "fluid/fluid3d_cpu_internal.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

/* ------------------------------------------------------------------------ */
/* Helpers                                                                   */

/* Fill the ghosts of a (comps floats per cell), outside the index box
 * [lo, hi] per axis, with the nearest value inside (clamp to edge). */
static void fill_clamp_n(float *a, int comps, long sx, long sy, long sz, int lox, int hix, int loy, int hiy, int loz,
                         int hiz) {
    long sxy = sx * sy;
    size_t cs = (size_t)comps * sizeof(float);
    for (int k = loz; k <= hiz; k++)
        for (int j = loy; j <= hiy; j++) {
            float *row = a + ((long)k * sxy + (long)j * sx) * comps;
            for (int i = 0; i < lox; i++) memcpy(row + (long)i * comps, row + (long)lox * comps, cs);
            for (int i = hix + 1; i < sx; i++) memcpy(row + (long)i * comps, row + (long)hix * comps, cs);
        }
    for (int k = loz; k <= hiz; k++) {
        float *plane = a + (long)k * sxy * comps;
        for (int j = 0; j < loy; j++) memcpy(plane + (long)j * sx * comps, plane + (long)loy * sx * comps, cs * (size_t)sx);
        for (int j = hiy + 1; j < sy; j++) memcpy(plane + (long)j * sx * comps, plane + (long)hiy * sx * comps, cs * (size_t)sx);
    }
    for (int k = 0; k < loz; k++) memcpy(a + (long)k * sxy * comps, a + (long)loz * sxy * comps, cs * (size_t)sxy);
    for (int k = hiz + 1; k < sz; k++) memcpy(a + (long)k * sxy * comps, a + (long)hiz * sxy * comps, cs * (size_t)sxy);
}

static void fill_clamp(float *a, long sx, long sy, long sz, int lox, int hix, int loy, int hiy, int loz, int hiz) {
    fill_clamp_n(a, 1, sx, sy, sz, lox, hix, loy, hiy, loz, hiz);
}

/* Obstacles                                                                 */

static void level_flags(f3_level *L, unsigned open) {
    int sx = L->sx, sy = L->sy, sz = L->sz;
    long sxy = L->sxy;
    /* Ghost faces. */
    for (int k = 0; k < sz; k++)
        for (int j = 0; j < sy; j++) {
            L->fl[(long)j * sx + (long)k * sxy] = (open & DG_FLUID3D_OPEN_NEG_X) ? 1.0f : 0.0f;
            L->fl[sx - 1 + (long)j * sx + (long)k * sxy] = (open & DG_FLUID3D_OPEN_POS_X) ? 1.0f : 0.0f;
        }
    for (int k = 0; k < sz; k++)
        for (int i = 0; i < sx; i++) {
            L->fl[i + (long)k * sxy] = (open & DG_FLUID3D_OPEN_NEG_Y) ? 1.0f : 0.0f;
            L->fl[i + (long)(sy - 1) * sx + (long)k * sxy] = (open & DG_FLUID3D_OPEN_POS_Y) ? 1.0f : 0.0f;
        }
    for (int j = 0; j < sy; j++)
        for (int i = 0; i < sx; i++) {
            L->fl[i + (long)j * sx] = (open & DG_FLUID3D_OPEN_NEG_Z) ? 1.0f : 0.0f;
            L->fl[i + (long)j * sx + (long)(sz - 1) * sxy] = (open & DG_FLUID3D_OPEN_POS_Z) ? 1.0f : 0.0f;
        }
    for (int k = 1; k <= L->nz; k++)
        for (int j = 1; j <= L->ny; j++)
            for (int i = 1; i <= L->nx; i++) {
                long q = i + (long)j * sx + (long)k * sxy;
                float n = 0.0f;
                if (L->fl[q] != 0.0f)
                    n = L->fl[q - 1] + L->fl[q + 1] + L->fl[q - sx] + L->fl[q + sx] + L->fl[q - sxy] + L->fl[q + sxy];
                L->nn[q] = n;
                L->inv_n[q] = n > 0.0f ? 1.0f / n : 0.0f;
            }
}

/* The ghost cells of an inflow face move with its velocity, so the
 * boundary pass sets the face's normal velocity like a moving wall's. */
static void inflow_ghosts(f3_cpu *c, const dg_fluid3d_params *prm) {
    float *vel[3] = {c->su, c->sv, c->sw};
    const int n[3] = {c->nx, c->ny, c->nz};
    const long stride[3] = {1, c->sx, c->sxy};
    for (int face = 0; face < DG_FLUID3D_FACE_COUNT; face++) {
        int a = face / 2, b = (a + 1) % 3, d = (a + 2) % 3;
        long plane = (face & 1) ? (long)(n[a] + 1) * stride[a] : 0;
        float v[3];
        dgi_fluid3d_inflow_velocity(prm, face, v);
        for (int y = 0; y < n[d] + 2; y++)
            for (int x = 0; x < n[b] + 2; x++) {
                long q = plane + (long)x * stride[b] + (long)y * stride[d];
                for (int m = 0; m < 3; m++) vel[m][q] = v[m];
            }
    }
}

static void build_obstacles(dg_fluid3d *f, const uint8_t *solid, const float *velocity) {
    f3_cpu *c = F3(f);
    unsigned open = f->params.open_faces;
    int solid_cells = 0;
    for (int k = 1; k <= c->nz; k++)
        for (int j = 1; j <= c->ny; j++)
            for (int i = 1; i <= c->nx; i++) {
                long q = i + (long)j * c->sx + (long)k * c->sxy;
                size_t e = (size_t)(i - 1) + (size_t)c->nx * ((size_t)(j - 1) + (size_t)c->ny * (size_t)(k - 1));
                bool s = solid && solid[e];
                c->fl[q] = s ? 0.0f : 1.0f;
                c->su[q] = s && velocity ? velocity[3 * e + 0] : 0.0f;
                c->sv[q] = s && velocity ? velocity[3 * e + 1] : 0.0f;
                c->sw[q] = s && velocity ? velocity[3 * e + 2] : 0.0f;
                if (s) {
                    /* Pressure must be 0 in solids for the Jacobi form; the
                     * scalars are emptied after the next advection. */
                    solid_cells++;
                    c->p[q] = 0.0f;
                }
            }
    inflow_ghosts(c, &f->params);
    level_flags(&c->lv[0], open);
    for (int l = 1; l < c->levels; l++) {
        f3_level *F = &c->lv[l - 1], *C = &c->lv[l];
        const int fn[3] = {F->nx, F->ny, F->nz}, cn[3] = {C->nx, C->ny, C->nz};
        dgi_f3_coarse_flags(F->fl, F->sx, F->sxy, fn, C->fl, C->sx, C->sxy, cn);
        level_flags(C, open);
    }
    c->solid_cells = solid_cells;
    c->built = f->params;
    c->obstacles_built = true;
}

static dg_result cpu_set_obstacles(dg_fluid3d *f, const uint8_t *solid, const float *velocity) {
    build_obstacles(f, solid, velocity);
    return DG_OK;
}

/* ------------------------------------------------------------------------ */
/* Step                                                                      */

/* Vorticity of the centred velocity into s1 (wx, wy, wz, |w|). */
static void compute_vorticity(f3_cpu *c, f3_pass *ps) {
    f3_run(c, dgi_f3_cpu_center_velocity, ps, 1, c->nz + 1);
    fill_clamp(c->u1, c->sx, c->sy, c->sz, 1, c->nx, 1, c->ny, 1, c->nz);
    fill_clamp(c->v1, c->sx, c->sy, c->sz, 1, c->nx, 1, c->ny, 1, c->nz);
    fill_clamp(c->w1, c->sx, c->sy, c->sz, 1, c->nx, 1, c->ny, 1, c->nz);
    f3_run(c, dgi_f3_cpu_vorticity, ps, 1, c->nz + 1);
}

static void swap(float **a, float **b) {
    float *t = *a;
    *a = *b;
    *b = t;
}

static void fill_velocity_ghosts(f3_cpu *c) {
    fill_clamp(c->u, c->sx, c->sy, c->sz, 1, c->nx + 1, 1, c->ny, 1, c->nz);
    fill_clamp(c->v, c->sx, c->sy, c->sz, 1, c->nx, 1, c->ny + 1, 1, c->nz);
    fill_clamp(c->w, c->sx, c->sy, c->sz, 1, c->nx, 1, c->ny, 1, c->nz + 1);
}

static void enforce_boundary(f3_cpu *c, f3_pass *ps) {
    f3_run(c, dgi_f3_cpu_boundary, ps, 1, c->nz + 2);
}

/* The mass-conserving correction (dg_fluid3d_params.conserve_mass): the
 * totals of smoke and fuel before the advection and what crosses the
 * box's faces in the step, upwind: out with the boundary cell's value,
 * in with the ghost's (0 at open faces, the inflow's values at inflow
 * faces), by the face velocities the advection uses. */
typedef struct f3_mass {
    double density, fuel, flux_density, flux_fuel;
} f3_mass;

static void mass_before(const f3_cpu *c, const dg_fluid3d_params *prm, float dt, f3_mass *m) {
    memset(m, 0, sizeof *m);
    for (int k = 1; k <= c->nz; k++)
        for (int j = 1; j <= c->ny; j++)
            for (int i = 1; i <= c->nx; i++) {
                const float *s = c->s + 4 * (i + (long)j * c->sx + (long)k * c->sxy);
                m->density += s[0];
                m->fuel += s[2];
            }
    float ghost[DG_FLUID3D_FACE_COUNT][4];
    unsigned crossing = dgi_fluid3d_ghosts(prm, ghost);
    const float *vel[3] = {c->u, c->v, c->w};
    const int n[3] = {c->nx, c->ny, c->nz};
    const long stride[3] = {1, c->sx, c->sxy};
    for (int face = 0; face < DG_FLUID3D_FACE_COUNT; face++) {
        if (!(crossing & (1u << face))) continue;
        int a = face / 2, b = (a + 1) % 3, d = (a + 2) % 3;
        bool high = face & 1;
        long cellplane = (high ? n[a] : 1) * stride[a], faceplane = (high ? n[a] + 1 : 1) * stride[a];
        for (int y = 1; y <= n[d]; y++)
            for (int x = 1; x <= n[b]; x++) {
                long off = (long)x * stride[b] + (long)y * stride[d];
                float outward = high ? vel[a][faceplane + off] : -vel[a][faceplane + off];
                const float *s = c->s + 4 * (cellplane + off);
                if (outward > 0.0f) {
                    m->flux_density += (double)(outward * dt) * s[0];
                    m->flux_fuel += (double)(outward * dt) * s[2];
                } else {
                    m->flux_density += (double)(outward * dt) * ghost[face][0];
                }
            }
    }
}

/* After the advection (and the burning, whose burned fuel each cell left
 * in its fourth channel): scale smoke and fuel so that their totals are
 * the expected ones. */
static void conserve_mass(f3_cpu *c, const dg_fluid3d_params *prm, float dt, const f3_mass *m) {
    double density = 0.0, fuel = 0.0, burned = 0.0;
    for (int k = 1; k <= c->nz; k++)
        for (int j = 1; j <= c->ny; j++)
            for (int i = 1; i <= c->nx; i++) {
                const float *s = c->s + 4 * (i + (long)j * c->sx + (long)k * c->sxy);
                density += s[0];
                fuel += s[2];
                burned += s[3];
            }
    float sd, sf;
    dgi_fluid3d_mass_scale(prm, dt, m->density, m->fuel, m->flux_density, m->flux_fuel, density, fuel, burned, &sd, &sf);
    if (sd == 1.0f && sf == 1.0f) return;
    for (int k = 1; k <= c->nz; k++)
        for (int j = 1; j <= c->ny; j++) {
            float *s = c->s + 4 * (1 + (long)j * c->sx + (long)k * c->sxy);
            for (int i = 0; i < c->nx; i++) {
                s[4 * i] *= sd;
                s[4 * i + 2] *= sf;
            }
        }
}

static dg_result cpu_step(dg_fluid3d *f, float dt) {
    f3_cpu *c = F3(f);
    const dg_fluid3d_params *prm = &f->params;
    if (!c->obstacles_built || dgi_fluid3d_boundary_differs(&c->built, prm)) build_obstacles(f, NULL, NULL);
    f3_pass ps = {0};
    ps.c = c;
    ps.prm = prm;
    ps.dt = dt;
    ps.ghosts = dgi_fluid3d_ghosts(prm, ps.ghost);
    f3_mass before;
    if (prm->conserve_mass) mass_before(c, prm, dt, &before);

    /* 1. Advection by the current (projected) velocity. */
    fill_velocity_ghosts(c);
    f3_run(c, dgi_f3_cpu_advect_velocity, &ps, 1, c->nz + 1);
    f3_run(c, dgi_f3_cpu_advect_scalars, &ps, 1, c->nz + 1);
    if (prm->advection == DG_FLUID3D_ADVECT_MACCORMACK) {
        /* The forward results are in u1.. / d1..; the corrected ones go to u2.. / d2.. */
        f3_run(c, dgi_f3_cpu_maccormack_velocity, &ps, 1, c->nz + 1);
        f3_run(c, dgi_f3_cpu_maccormack_scalars, &ps, 1, c->nz + 1);
        swap(&c->u, &c->u2);
        swap(&c->v, &c->v2);
        swap(&c->w, &c->w2);
        swap(&c->s, &c->s2);
    } else {
        swap(&c->u, &c->u1);
        swap(&c->v, &c->v1);
        swap(&c->w, &c->w1);
        swap(&c->s, &c->s1);
    }

    if (prm->conserve_mass) conserve_mass(c, prm, dt, &before);

    /* 2. Combustion and dissipation of the scalars happened in their
     * advection; the velocity's dissipation: */
    if (prm->velocity_dissipation > 0.0f) {
        float kv = 1.0f / (1.0f + prm->velocity_dissipation * dt);
        for (size_t q = 0; q < c->size; q++) {
            c->u[q] *= kv;
            c->v[q] *= kv;
            c->w[q] *= kv;
        }
    }

    /* 3. Forces. */
    bool buoyant = prm->buoyancy_density != 0.0f || prm->buoyancy_temperature != 0.0f;
    bool gravity = prm->gravity.x != 0.0f || prm->gravity.y != 0.0f || prm->gravity.z != 0.0f;
    if (prm->vorticity != 0.0f) {
        compute_vorticity(c, &ps);
        fill_clamp_n(c->s1, 4, c->sx, c->sy, c->sz, 1, c->nx, 1, c->ny, 1, c->nz);
    }
    if (prm->vorticity != 0.0f || buoyant || gravity) {
        f3_run(c, dgi_f3_cpu_center_force, &ps, 1, c->nz + 1);
        f3_run(c, dgi_f3_cpu_apply_force, &ps, 1, c->nz + 1);
    }

    /* 4. Obstacles and walls, 5. projection. */
    enforce_boundary(c, &ps);
    ps.dst = c->div;
    f3_run(c, dgi_f3_cpu_divergence, &ps, 1, c->nz + 1);
    c->lv[0].x = c->p;
    c->lv[0].r = c->p2;
    dgi_f3_cpu_solve_pressure(f);
    f3_run(c, dgi_f3_cpu_subtract_gradient, &ps, 1, c->nz + 2);
    f->stats.solid_cells = c->solid_cells;
    return DG_OK;
}

/* ------------------------------------------------------------------------ */
/* Splats, fields                                                            */

static void splat_array(f3_cpu *c, float *a, int stride, float amount, float px, float py, float pz, float r,
                        int ilo, int ihi, int jlo, int jhi, int klo, int khi) {
    /* (px, py, pz): the splat centre in this array's index coordinates. The
     * Gaussian is separable: one exp per axis and cell index, not per cell. */
    float reach = 3.0f * r, inv_r2 = 1.0f / (r * r);
    int i0 = (int)floorf(px - reach), i1 = (int)ceilf(px + reach);
    int j0 = (int)floorf(py - reach), j1 = (int)ceilf(py + reach);
    int k0 = (int)floorf(pz - reach), k1 = (int)ceilf(pz + reach);
    if (i0 < ilo) i0 = ilo;
    if (j0 < jlo) j0 = jlo;
    if (k0 < klo) k0 = klo;
    if (i1 > ihi) i1 = ihi;
    if (j1 > jhi) j1 = jhi;
    if (k1 > khi) k1 = khi;
    if (i0 > i1 || j0 > j1 || k0 > k1) return;
    float *g = (float *)dgi_malloc(sizeof(float) * (size_t)((i1 - i0 + 1) + (j1 - j0 + 1) + (k1 - k0 + 1)));
    if (!g) return;
    float *gx = g, *gy = gx + (i1 - i0 + 1), *gz = gy + (j1 - j0 + 1);
    for (int i = i0; i <= i1; i++) gx[i - i0] = expf(-((float)i - px) * ((float)i - px) * inv_r2);
    for (int j = j0; j <= j1; j++) gy[j - j0] = expf(-((float)j - py) * ((float)j - py) * inv_r2);
    for (int k = k0; k <= k1; k++) gz[k - k0] = amount * expf(-((float)k - pz) * ((float)k - pz) * inv_r2);
    for (int k = k0; k <= k1; k++)
        for (int j = j0; j <= j1; j++) {
            float w = gz[k - k0] * gy[j - j0];
            float *row = a + ((long)j * c->sx + (long)k * c->sxy) * stride;
            for (int i = i0; i <= i1; i++) row[(long)i * stride] += w * gx[i - i0];
        }
    dgi_free(g);
}

static dg_result cpu_splat(dg_fluid3d *f, const dg_fluid3d_splat_desc *s) {
    f3_cpu *c = F3(f);
    /* Grid x -> centre index coordinate x + 0.5, x-face index coordinate x + 1. */
    float cx = s->position.x + 0.5f, cy = s->position.y + 0.5f, cz = s->position.z + 0.5f;
    int nx = c->nx, ny = c->ny, nz = c->nz;
    if (s->density != 0.0f) splat_array(c, c->s, 4, s->density, cx, cy, cz, s->radius, 1, nx, 1, ny, 1, nz);
    if (s->temperature != 0.0f) splat_array(c, c->s + 1, 4, s->temperature, cx, cy, cz, s->radius, 1, nx, 1, ny, 1, nz);
    if (s->fuel != 0.0f) splat_array(c, c->s + 2, 4, s->fuel, cx, cy, cz, s->radius, 1, nx, 1, ny, 1, nz);
    if (s->velocity.x != 0.0f) splat_array(c, c->u, 1, s->velocity.x, cx + 0.5f, cy, cz, s->radius, 1, nx + 1, 1, ny, 1, nz);
    if (s->velocity.y != 0.0f) splat_array(c, c->v, 1, s->velocity.y, cx, cy + 0.5f, cz, s->radius, 1, nx, 1, ny + 1, 1, nz);
    if (s->velocity.z != 0.0f) splat_array(c, c->w, 1, s->velocity.z, cx, cy, cz + 0.5f, s->radius, 1, nx, 1, ny, 1, nz + 1);
    return DG_OK;
}

/* Where a one-float field lives: base pointer and floats per cell. */
static float *scalar_array(f3_cpu *c, dg_fluid3d_field field, int *stride) {
    *stride = 4;
    switch (field) {
    case DG_FLUID3D_DENSITY: return c->s;
    case DG_FLUID3D_TEMPERATURE: return c->s + 1;
    case DG_FLUID3D_FUEL: return c->s + 2;
    case DG_FLUID3D_PRESSURE: *stride = 1; return c->p;
    default: *stride = 1; return NULL;
    }
}

static dg_result cpu_read(dg_fluid3d *f, dg_fluid3d_field field, float *out) {
    f3_cpu *c = F3(f);
    if (!c->obstacles_built) build_obstacles(f, NULL, NULL);
    f3_pass ps = {0};
    ps.c = c;
    int stride;
    const float *a = scalar_array(c, field, &stride);
    if (field == DG_FLUID3D_DIVERGENCE) {
        ps.dst = c->p2;
        f3_run(c, dgi_f3_cpu_divergence, &ps, 1, c->nz + 1);
        a = ps.dst;
    } else if (field == DG_FLUID3D_OBSTACLE) {
        a = c->fl;
    } else if (field == DG_FLUID3D_VORTICITY) {
        compute_vorticity(c, &ps);
    }
    size_t e = 0;
    for (int k = 1; k <= c->nz; k++)
        for (int j = 1; j <= c->ny; j++)
            for (int i = 1; i <= c->nx; i++, e++) {
                long q = i + (long)j * c->sx + (long)k * c->sxy;
                switch (field) {
                case DG_FLUID3D_VELOCITY: vel_at_center(c, q, &out[3 * e], &out[3 * e + 1], &out[3 * e + 2]); break;
                case DG_FLUID3D_VELOCITY_FACES:
                    out[3 * e] = c->u[q + 1];
                    out[3 * e + 1] = c->v[q + c->sx];
                    out[3 * e + 2] = c->w[q + c->sxy];
                    break;
                case DG_FLUID3D_VORTICITY:
                    for (int m = 0; m < 3; m++) out[3 * e + m] = c->s1[4 * q + m];
                    break;
                case DG_FLUID3D_OBSTACLE: out[e] = 1.0f - a[q]; break;
                default: out[e] = a[stride * q]; break;
                }
            }
    return DG_OK;
}

static dg_result cpu_write(dg_fluid3d *f, dg_fluid3d_field field, const float *data) {
    f3_cpu *c = F3(f);
    if (field == DG_FLUID3D_VELOCITY_FACES) {
        size_t e = 0;
        for (int k = 1; k <= c->nz; k++)
            for (int j = 1; j <= c->ny; j++)
                for (int i = 1; i <= c->nx; i++, e++) {
                    long q = i + (long)j * c->sx + (long)k * c->sxy;
                    c->u[q + 1] = data[3 * e];
                    c->v[q + c->sx] = data[3 * e + 1];
                    c->w[q + c->sxy] = data[3 * e + 2];
                }
        return DG_OK;
    }
    if (field == DG_FLUID3D_VELOCITY) {
        /* Each face gets the mean of the centre values on both sides (the
         * single side at the walls). */
        int nx = c->nx, ny = c->ny, nz = c->nz;
#define CEL(i, j, k, m) data[3 * ((size_t)((i) - 1) + (size_t)nx * ((size_t)((j) - 1) + (size_t)ny * (size_t)((k) - 1))) + (m)]
        for (int k = 1; k <= nz + 1; k++)
            for (int j = 1; j <= ny + 1; j++)
                for (int i = 1; i <= nx + 1; i++) {
                    long q = i + (long)j * c->sx + (long)k * c->sxy;
                    int ic = i > nx ? nx : i, jc = j > ny ? ny : j, kc = k > nz ? nz : k;
                    if (j <= ny && k <= nz) c->u[q] = 0.5f * (CEL(i > 1 ? i - 1 : 1, j, k, 0) + CEL(ic, j, k, 0));
                    if (i <= nx && k <= nz) c->v[q] = 0.5f * (CEL(i, j > 1 ? j - 1 : 1, k, 1) + CEL(i, jc, k, 1));
                    if (i <= nx && j <= ny) c->w[q] = 0.5f * (CEL(i, j, k > 1 ? k - 1 : 1, 2) + CEL(i, j, kc, 2));
                }
#undef CEL
        return DG_OK;
    }
    int stride;
    float *a = scalar_array(c, field, &stride);
    size_t e = 0;
    for (int k = 1; k <= c->nz; k++)
        for (int j = 1; j <= c->ny; j++)
            for (int i = 1; i <= c->nx; i++, e++) a[stride * (i + (long)j * c->sx + (long)k * c->sxy)] = data[e];
    return DG_OK;
}

static dg_result cpu_clear(dg_fluid3d *f) {
    f3_cpu *c = F3(f);
    float *arrays[] = {c->u, c->v, c->w, c->p, c->p2, c->div};
    for (size_t a = 0; a < sizeof arrays / sizeof arrays[0]; a++) memset(arrays[a], 0, sizeof(float) * c->size);
    memset(c->s, 0, 4 * sizeof(float) * c->size);
    return DG_OK;
}

static dg_result cpu_divergence(dg_fluid3d *f, dg_fluid3d_divergence *out) {
    f3_cpu *c = F3(f);
    if (!c->obstacles_built) build_obstacles(f, NULL, NULL);
    f3_pass ps = {0};
    ps.c = c;
    ps.dst = c->p2;
    f3_run(c, dgi_f3_cpu_divergence, &ps, 1, c->nz + 1);
    double s2 = 0.0, mx = 0.0;
    long fluid = 0;
    for (int k = 1; k <= c->nz; k++)
        for (int j = 1; j <= c->ny; j++)
            for (int i = 1; i <= c->nx; i++) {
                long q = i + (long)j * c->sx + (long)k * c->sxy;
                if (c->fl[q] == 0.0f) continue;
                double dv = c->p2[q];
                s2 += dv * dv;
                if (fabs(dv) > mx || dv != dv) mx = dv != dv ? (double)NAN : fabs(dv);
                fluid++;
            }
    out->rms = fluid ? (float)sqrt(s2 / (double)fluid) : 0.0f;
    out->max_abs = (float)mx;
    return DG_OK;
}

static void cpu_destroy(dg_fluid3d *f) {
    f3_cpu *c = F3(f);
    if (!c) return;
    float *arrays[] = {c->u, c->v, c->w, c->s, c->u1, c->v1, c->w1, c->s1, c->u2, c->v2, c->w2, c->s2,
                       c->p, c->p2, c->div, c->fl, c->nn, c->inv_n, c->su, c->sv, c->sw};
    for (size_t a = 0; a < sizeof arrays / sizeof arrays[0]; a++) dgi_free(arrays[a]);
    for (int l = 1; l < c->levels; l++) {
        f3_level *L = &c->lv[l];
        dgi_free(L->x);
        dgi_free(L->b);
        dgi_free(L->r);
        dgi_free(L->fl);
        dgi_free(L->nn);
        dgi_free(L->inv_n);
    }
    dgi_f3_pool_destroy(c->pool);
    dgi_free(c);
    f->impl = NULL;
}

static dg_result cpu_texture_info(const dg_fluid3d *f, dg_fluid3d_field field, dg_fluid3d_texture_info *out) {
    (void)f;
    (void)field;
    (void)out;
    return dgi_fail(DG_ERR_STATE, "dg_fluid3d_texture_info: the CPU engine keeps its fields in host memory (use dg_fluid3d_read)");
}

static void cpu_info(const dg_fluid3d *f, dg_fluid3d_info *out) {
    const f3_cpu *c = F3(f);
    size_t bytes = (21 + 3 * 3) * c->size * sizeof(float);
    for (int l = 1; l < c->levels; l++) bytes += 6 * c->lv[l].size * sizeof(float);
    out->threads = dgi_f3_pool_threads(c->pool);
    out->host_bytes = bytes;
    /* velocity (3), density, temperature, fuel, pressure */
    out->minimal_bytes = f->cells * 7 * sizeof(float);
    snprintf(out->path, sizeof out->path, "cpu %d thread%s", out->threads, out->threads == 1 ? "" : "s");
}

const dgi_fluid3d_ops dgi_fluid3d_cpu_ops = {
    cpu_destroy, cpu_set_obstacles, cpu_step, cpu_splat, cpu_read, cpu_write, cpu_clear, cpu_divergence, cpu_texture_info,
    cpu_info, dgi_f3_cpu_read_detail,
};

static float *alloc_field(size_t n) { return (float *)dgi_calloc(n, sizeof(float)); }

static bool level_alloc(f3_level *L, int nx, int ny, int nz, bool own) {
    L->nx = nx;
    L->ny = ny;
    L->nz = nz;
    L->sx = nx + 2;
    L->sy = ny + 2;
    L->sz = nz + 2;
    L->sxy = (long)L->sx * L->sy;
    L->size = (size_t)L->sxy * (size_t)L->sz;
    L->owns = own;
    if (!own) return true;
    L->x = alloc_field(L->size);
    L->b = alloc_field(L->size);
    L->r = alloc_field(L->size);
    L->fl = alloc_field(L->size);
    L->nn = alloc_field(L->size);
    L->inv_n = alloc_field(L->size);
    return L->x && L->b && L->r && L->fl && L->nn && L->inv_n;
}

dg_result dgi_fluid3d_cpu_create(dg_fluid3d *f) {
    f3_cpu *c = (f3_cpu *)dgi_calloc(1, sizeof *c);
    if (!c) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid3d_create: out of memory");
    f->impl = c;
    f->ops = &dgi_fluid3d_cpu_ops;
    c->nx = f->nx;
    c->ny = f->ny;
    c->nz = f->nz;
    c->sx = c->nx + 2;
    c->sy = c->ny + 2;
    c->sz = c->nz + 2;
    c->sxy = (long)c->sx * c->sy;
    c->size = (size_t)c->sxy * (size_t)c->sz;
    float **arrays[] = {&c->u, &c->v, &c->w, &c->u1, &c->v1, &c->w1, &c->u2, &c->v2, &c->w2, &c->p, &c->p2, &c->div,
                        &c->fl, &c->nn, &c->inv_n, &c->su, &c->sv, &c->sw};
    bool ok = true;
    for (size_t a = 0; a < sizeof arrays / sizeof arrays[0]; a++) {
        *arrays[a] = alloc_field(c->size);
        ok = ok && *arrays[a];
    }
    c->s = alloc_field(4 * c->size);
    c->s1 = alloc_field(4 * c->size);
    c->s2 = alloc_field(4 * c->size);
    ok = ok && c->s && c->s1 && c->s2;
    /* Multigrid hierarchy: halve (rounding up) while every axis has 8 cells or more. */
    ok = ok && level_alloc(&c->lv[0], c->nx, c->ny, c->nz, false);
    c->levels = 1;
    if (ok) {
        f3_level *L0 = &c->lv[0];
        L0->x = c->p;
        L0->b = c->div;
        L0->r = c->p2;
        L0->fl = c->fl;
        L0->nn = c->nn;
        L0->inv_n = c->inv_n;
        while (ok && c->levels < F3_MAX_LEVELS) {
            f3_level *F = &c->lv[c->levels - 1];
            if (F->nx < 8 || F->ny < 8 || F->nz < 8) break;
            ok = level_alloc(&c->lv[c->levels], (F->nx + 1) / 2, (F->ny + 1) / 2, (F->nz + 1) / 2, true);
            c->levels++;
        }
    }
    if (!ok) {
        cpu_destroy(f);
        return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid3d_create: out of memory for a %dx%dx%d grid", f->nx, f->ny, f->nz);
    }
    if (f->threads > 1) {
        c->pool = dgi_f3_pool_create(f->threads);
        if (!c->pool) dgi_log(DG_LOG_WARN, "dg_fluid3d_create: could not start %d threads, running on one", f->threads);
    }
    return DG_OK;
}
