/* fluid3d render-time detail (dg_fluid3d_read_detail): the argument checks,
 * the noise tile both engines use, and the CPU engine's fine field. The
 * GPU engine's passes are in fluid3d_gpu_detail.c. */
#include "fluid/fluid3d_cpu_internal.h"
#include "core/context_internal.h"

#include <math.h>
#include <string.h>

/* ------------------------------------------------------------------------ */
/* Noise                                                                     */

static uint32_t hash3(uint32_t x, uint32_t y, uint32_t z, uint32_t s) {
    uint32_t h = x * 0x8da6b343u ^ y * 0xd8163841u ^ z * 0xcb1ab31fu ^ s * 0x165667b1u;
    h ^= h >> 15;
    h *= 0x2c1b3c6du;
    h ^= h >> 12;
    h *= 0x297a2d39u;
    h ^= h >> 15;
    return h;
}

static float lattice(int x, int y, int z, int comp, uint32_t seed) {
    return (float)(hash3((uint32_t)x, (uint32_t)y, (uint32_t)z, seed * 3u + (uint32_t)comp) >> 8) / 8388608.0f - 1.0f;
}

/* quintic fade: C2 between lattice points, so the curl is C1 */
static float fade(float t) { return t * t * t * (t * (t * 6.0f - 15.0f) + 10.0f); }

void dgi_fluid3d_detail_tile(int factor, float phase, float *tile) {
    const int L = DGI_F3_DETAIL_TILE_CELLS, T = L * factor;
    const size_t n = (size_t)T * T * T;
    float *psi = (float *)dgi_malloc(n * 3 * sizeof(float));
    if (!psi) {
        memset(tile, 0, n * 3 * sizeof(float));
        return;
    }
    /* the potential's lattice values blend between two random sets as the
     * phase moves from one integer to the next (cos / sin weights keep the
     * variance) */
    float fl = floorf(phase), f = phase - fl;
    uint32_t s0 = (uint32_t)(int32_t)fl;
    float w0 = cosf(1.5707963f * f), w1 = sinf(1.5707963f * f);
    for (int z = 0; z < T; z++)
        for (int y = 0; y < T; y++)
            for (int x = 0; x < T; x++) {
                float p[3] = {((float)x + 0.5f) / (float)factor, ((float)y + 0.5f) / (float)factor,
                              ((float)z + 0.5f) / (float)factor};
                int i0[3];
                float t[3];
                for (int a = 0; a < 3; a++) {
                    float q = p[a] - 0.5f; /* lattice points at cell centres */
                    float b = floorf(q);
                    i0[a] = (int)b;
                    t[a] = fade(q - b);
                }
                size_t e = (size_t)x + (size_t)T * ((size_t)y + (size_t)T * (size_t)z);
                for (int c = 0; c < 3; c++) {
                    float v = 0.0f;
                    for (int k = 0; k < 8; k++) {
                        int X = (i0[0] + (k & 1) + L) % L, Y = (i0[1] + ((k >> 1) & 1) + L) % L,
                            Z = (i0[2] + ((k >> 2) & 1) + L) % L;
                        float wt = ((k & 1) ? t[0] : 1.0f - t[0]) * ((k & 2) ? t[1] : 1.0f - t[1]) *
                                   ((k & 4) ? t[2] : 1.0f - t[2]);
                        v += wt * (w0 * lattice(X, Y, Z, c, s0) + w1 * lattice(X, Y, Z, c, s0 + 1u));
                    }
                    psi[3 * e + (size_t)c] = v;
                }
            }
    /* curl by central differences over the periodic tile, then unit RMS */
    double sum2 = 0.0;
#define PSI(X, Y, Z, C) psi[3 * ((size_t)(((X) + T) % T) + (size_t)T * ((size_t)(((Y) + T) % T) + (size_t)T * (size_t)(((Z) + T) % T))) + (C)]
    for (int z = 0; z < T; z++)
        for (int y = 0; y < T; y++)
            for (int x = 0; x < T; x++) {
                float dzy = PSI(x, y + 1, z, 2) - PSI(x, y - 1, z, 2), dyz = PSI(x, y, z + 1, 1) - PSI(x, y, z - 1, 1);
                float dxz = PSI(x, y, z + 1, 0) - PSI(x, y, z - 1, 0), dzx = PSI(x + 1, y, z, 2) - PSI(x - 1, y, z, 2);
                float dyx = PSI(x + 1, y, z, 1) - PSI(x - 1, y, z, 1), dxy = PSI(x, y + 1, z, 0) - PSI(x, y - 1, z, 0);
                float *o = tile + 3 * ((size_t)x + (size_t)T * ((size_t)y + (size_t)T * (size_t)z));
                o[0] = dzy - dyz;
                o[1] = dxz - dzx;
                o[2] = dyx - dxy;
                sum2 += (double)o[0] * o[0] + (double)o[1] * o[1] + (double)o[2] * o[2];
            }
#undef PSI
    float k = sum2 > 0.0 ? (float)(1.0 / sqrt(sum2 / (double)n)) : 0.0f;
    for (size_t i = 0; i < 3 * n; i++) tile[i] *= k;
    dgi_free(psi);
}

/* ------------------------------------------------------------------------ */
/* CPU engine                                                                */

static inline float trilerp1(const float *a, int stride, long sx, long sxy, const float p[3], const int n[3]) {
    float x = dgi_clampf(p[0], 1.0f, (float)n[0]), y = dgi_clampf(p[1], 1.0f, (float)n[1]),
          z = dgi_clampf(p[2], 1.0f, (float)n[2]);
    float xi = fminf(floorf(x), (float)n[0] - 1.0f), yi = fminf(floorf(y), (float)n[1] - 1.0f),
          zi = fminf(floorf(z), (float)n[2] - 1.0f);
    float fx = x - xi, fy = y - yi, fz = z - zi;
    const float *b = a + stride * ((long)xi + (long)yi * sx + (long)zi * sxy);
    long X = stride, Y = stride * sx, Z = stride * sxy;
    float c00 = b[0] + fx * (b[X] - b[0]), c10 = b[Y] + fx * (b[Y + X] - b[Y]);
    float c01 = b[Z] + fx * (b[Z + X] - b[Z]), c11 = b[Z + Y] + fx * (b[Z + Y + X] - b[Z + Y]);
    float c0 = c00 + fy * (c10 - c00), c1 = c01 + fy * (c11 - c01);
    return c0 + fz * (c1 - c0);
}

dg_result dgi_f3_cpu_read_detail(dg_fluid3d *f, dg_fluid3d_field field, const dg_fluid3d_detail_desc *d,
                                 const float *tile, float *out) {
    f3_cpu *c = F3(f);
    const int F = d->factor, T = DGI_F3_DETAIL_TILE_CELLS * F;
    const int n[3] = {c->nx, c->ny, c->nz};
    const long sx = c->sx, sxy = c->sxy;
    /* amplitude per cell (padded, ghosts clamped) */
    float *amp = (float *)dgi_calloc(c->size, sizeof(float));
    if (!amp) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid3d_read_detail: out of memory");
    for (int k = 1; k <= c->nz; k++)
        for (int j = 1; j <= c->ny; j++)
            for (int i = 1; i <= c->nx; i++) {
                long q = i + (long)j * sx + (long)k * sxy;
                float cc[3], nb[6][3];
                vel_at_center(c, q, &cc[0], &cc[1], &cc[2]);
                const int off[6][3] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};
                for (int m = 0; m < 6; m++) {
                    int I = i + off[m][0], J = j + off[m][1], K = k + off[m][2];
                    I = I < 1 ? 1 : (I > c->nx ? c->nx : I);
                    J = J < 1 ? 1 : (J > c->ny ? c->ny : J);
                    K = K < 1 ? 1 : (K > c->nz ? c->nz : K);
                    vel_at_center(c, I + (long)J * sx + (long)K * sxy, &nb[m][0], &nb[m][1], &nb[m][2]);
                }
                amp[q] = dgi_fluid3d_detail_amp(cc, nb, d->strength);
            }
    const float *src = c->s + (field == DG_FLUID3D_TEMPERATURE ? 1 : field == DG_FLUID3D_FUEL ? 2 : 0);
    const float inv = 1.0f / (float)F;
    const int FX = F * c->nx, FY = F * c->ny, FZ = F * c->nz;
    size_t e = 0;
    for (int K = 0; K < FZ; K++)
        for (int J = 0; J < FY; J++)
            for (int I = 0; I < FX; I++, e++) {
                /* padded index coordinates of the fine cell's centre */
                float p[3] = {((float)I + 0.5f) * inv + 0.5f, ((float)J + 0.5f) * inv + 0.5f, ((float)K + 0.5f) * inv + 0.5f};
                float a = trilerp1(amp, 1, sx, sxy, p, n);
                const float *t = tile + 3 * ((size_t)(I % T) + (size_t)T * ((size_t)(J % T) + (size_t)T * (size_t)(K % T)));
                float q[3] = {p[0] - a * t[0], p[1] - a * t[1], p[2] - a * t[2]};
                out[e] = trilerp1(src, 4, sx, sxy, q, n);
            }
    dgi_free(amp);
    return DG_OK;
}

/* ------------------------------------------------------------------------ */
/* API                                                                       */

dg_result dg_fluid3d_read_detail(dg_fluid3d *fluid, dg_fluid3d_field field, const dg_fluid3d_detail_desc *desc,
                                 float *out, size_t count) {
    static const char *fn = "dg_fluid3d_read_detail";
    DGI_CHECK_ARG(fluid != NULL, fn, "fluid is NULL");
    if (fluid->engine == DG_FLUID3D_ENGINE_GPU) DGI_CHECK_ALIVE(fluid->ctx, fn);
    DGI_CHECK_ARG(out != NULL, fn, "out is NULL");
    DGI_CHECK_ARG(field == DG_FLUID3D_DENSITY || field == DG_FLUID3D_TEMPERATURE || field == DG_FLUID3D_FUEL, fn,
                  "field must be DENSITY, TEMPERATURE or FUEL");
    dg_fluid3d_detail_desc d;
    if (desc)
        d = *desc;
    else
        memset(&d, 0, sizeof d);
    if (d.factor == 0) d.factor = 2;
    if (d.strength == 0.0f) d.strength = 0.25f;
    if (d.factor < 2 || d.factor > 4)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: desc.factor = %d is outside 2..4", fn, d.factor);
    if (!dgi_finite(d.strength) || d.strength < 0.0f || d.strength > 100.0f)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: desc.strength = %g is outside 0..100 seconds", fn, (double)d.strength);
    if (!dgi_finite(d.phase) || fabsf(d.phase) > 1e6f)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: desc.phase = %g is not finite within +-1e6", fn, (double)d.phase);
    size_t need = fluid->cells * (size_t)d.factor * (size_t)d.factor * (size_t)d.factor;
    if (count < need)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: out holds %zu floats, the %dx detail field needs %zu", fn, count,
                        d.factor, need);
    const size_t T = (size_t)DGI_F3_DETAIL_TILE_CELLS * (size_t)d.factor;
    float *tile = (float *)dgi_malloc(T * T * T * 3 * sizeof(float));
    if (!tile) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory", fn);
    dgi_fluid3d_detail_tile(d.factor, d.phase, tile);
    dg_result r = fluid->ops->read_detail(fluid, field, &d, tile, out);
    dgi_free(tile);
    return r;
}
