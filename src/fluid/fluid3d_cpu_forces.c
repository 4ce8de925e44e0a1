/* fluid3d CPU engine: the forces of a step (vorticity confinement,
 * buoyancy from temperature and smoke) and the boundary velocities at
 * walls and solids. */
#if defined(__GNUC__) && !defined(__clang__)
/* -O2 on GCC 12 only vectorises loops whose trip count is a known multiple
 * of the vector width; the stencil rows here are not. */
#pragma GCC optimize("O3")
#endif

#include "fluid/fluid3d_cpu_internal.h"

#include <math.h>
#include <string.h>

/* 1 / sqrt(x) for x >= 0 to float precision: a bit-level estimate refined
 * by three Newton steps. Unlike sqrtf (which may set errno, so compilers
 * keep it scalar) it vectorises. x = 0 gives a large finite value. */
static inline float rsqrtf(float x) {
    union {
        float f;
        uint32_t i;
    } u;
    x += 1e-30f;
    u.f = x;
    u.i = 0x5f375a86u - (u.i >> 1);
    float y = u.f, h = 0.5f * x;
    y = y * (1.5f - h * y * y);
    y = y * (1.5f - h * y * y);
    y = y * (1.5f - h * y * y);
    return y;
}

static void center_velocity_row(int nx, long sx, long sxy, const float *restrict u, const float *restrict v,
                                const float *restrict w, float *restrict cu, float *restrict cv, float *restrict cw) {
    for (int i = 1; i <= nx; i++) {
        cu[i] = 0.5f * (u[i] + u[i + 1]);
        cv[i] = 0.5f * (v[i] + v[i + sx]);
        cw[i] = 0.5f * (w[i] + w[i + sxy]);
    }
}

/* Centred velocity (for vorticity) into u1, v1, w1. */
void dgi_f3_cpu_center_velocity(void *arg, int kb, int ke) {
    f3_pass *ps = (f3_pass *)arg;
    f3_cpu *c = ps->c;
    for (int k = kb; k < ke; k++)
        for (int j = 1; j <= c->ny; j++) {
            long row = (long)j * c->sx + (long)k * c->sxy;
            center_velocity_row(c->nx, c->sx, c->sxy, c->u + row, c->v + row, c->w + row, c->u1 + row, c->v1 + row,
                                c->w1 + row);
        }
}

static void vorticity_row(int nx, long sx, long sxy, const float *restrict cu, const float *restrict cv,
                          const float *restrict cw, float *restrict o4) {
    for (int i = 1; i <= nx; i++) {
        float wx = 0.5f * ((cw[i + sx] - cw[i - sx]) - (cv[i + sxy] - cv[i - sxy]));
        float wy = 0.5f * ((cu[i + sxy] - cu[i - sxy]) - (cw[i + 1] - cw[i - 1]));
        float wz = 0.5f * ((cv[i + 1] - cv[i - 1]) - (cu[i + sx] - cu[i - sx]));
        float q = wx * wx + wy * wy + wz * wz;
        o4[4 * i] = wx;
        o4[4 * i + 1] = wy;
        o4[4 * i + 2] = wz;
        o4[4 * i + 3] = q * rsqrtf(q);
    }
}

/* Vorticity (central differences of the centred velocity) and its
 * magnitude into s1, interleaved (wx, wy, wz, |w|). */
void dgi_f3_cpu_vorticity(void *arg, int kb, int ke) {
    f3_pass *ps = (f3_pass *)arg;
    f3_cpu *c = ps->c;
    for (int k = kb; k < ke; k++)
        for (int j = 1; j <= c->ny; j++) {
            long row = (long)j * c->sx + (long)k * c->sxy;
            vorticity_row(c->nx, c->sx, c->sxy, c->u1 + row, c->v1 + row, c->w1 + row, c->s1 + 4 * row);
        }
}

/* One row of the centred force (restrict parameters let the compiler
 * vectorise it): o4 interleaved vorticity, s4 interleaved scalars. */
static void force_row(int nx, long sx, long sxy, float eps, float alpha, float beta, const float *restrict o4,
                      const float *restrict s4, const float *restrict fl, float *restrict fx, float *restrict fy,
                      float *restrict fz) {
    const long sx4 = 4 * sx, sxy4 = 4 * sxy;
    for (int i = 1; i <= nx; i++) {
        const float *o = o4 + 4 * i;
        float gx = 0.5f * (o[4 + 3] - o[-4 + 3]);
        float gy = 0.5f * (o[sx4 + 3] - o[-sx4 + 3]);
        float gz = 0.5f * (o[sxy4 + 3] - o[-sxy4 + 3]);
        float inv = rsqrtf(gx * gx + gy * gy + gz * gz);
        gx *= inv;
        gy *= inv;
        gz *= inv;
        float s = eps * fl[i];
        fx[i] = s * (gy * o[2] - gz * o[1]);
        fy[i] = s * (gz * o[0] - gx * o[2]) + (beta * s4[4 * i + 1] - alpha * s4[4 * i]) * fl[i];
        fz[i] = s * (gx * o[1] - gy * o[0]);
    }
}

static void buoyancy_row(int nx, float alpha, float beta, const float *restrict s4, const float *restrict fl,
                         float *restrict fx, float *restrict fy, float *restrict fz) {
    for (int i = 1; i <= nx; i++) {
        fx[i] = 0.0f;
        fy[i] = (beta * s4[4 * i + 1] - alpha * s4[4 * i]) * fl[i];
        fz[i] = 0.0f;
    }
}

/* Centred force: vorticity confinement eps * (N x omega), N = grad|w|/|grad|w||,
 * plus buoyancy along +Y; into u1, v1, w1 (zero in solids). */
void dgi_f3_cpu_center_force(void *arg, int kb, int ke) {
    f3_pass *ps = (f3_pass *)arg;
    f3_cpu *c = ps->c;
    const dg_fluid3d_params *prm = ps->prm;
    float eps = prm->vorticity, alpha = prm->buoyancy_density, beta = prm->buoyancy_temperature;
    long sx = c->sx;
    long sxy = c->sxy;
    for (int k = kb; k < ke; k++)
        for (int j = 1; j <= c->ny; j++) {
            long row = (long)j * sx + (long)k * sxy;
            if (eps != 0.0f)
                force_row(c->nx, sx, sxy, eps, alpha, beta, c->s1 + 4 * row, c->s + 4 * row, c->fl + row, c->u1 + row,
                          c->v1 + row, c->w1 + row);
            else
                buoyancy_row(c->nx, alpha, beta, c->s + 4 * row, c->fl + row, c->u1 + row, c->v1 + row, c->w1 + row);
        }
}

/* Faces between two interior cells gain dt * (average of the centred
 * forces on both sides + gravity). */
void dgi_f3_cpu_apply_force(void *arg, int kb, int ke) {
    f3_pass *ps = (f3_pass *)arg;
    f3_cpu *c = ps->c;
    float dt = ps->dt;
    const dg_fluid3d_params *prm = ps->prm;
    float gx = prm->gravity.x * dt, gy = prm->gravity.y * dt, gz = prm->gravity.z * dt;
    float h = 0.5f * dt;
    long sx = c->sx;
    long sxy = c->sxy;
    for (int k = kb; k < ke; k++)
        for (int j = 1; j <= c->ny; j++) {
            long row = (long)j * sx + (long)k * sxy;
            float *restrict u = c->u + row, *restrict v = c->v + row, *restrict w = c->w + row;
            const float *restrict fx = c->u1 + row, *restrict fy = c->v1 + row, *restrict fz = c->w1 + row;
            for (int i = 2; i <= c->nx; i++) u[i] += h * (fx[i - 1] + fx[i]) + gx;
            if (j >= 2)
                for (int i = 1; i <= c->nx; i++) v[i] += h * (fy[i - sx] + fy[i]) + gy;
            if (k >= 2)
                for (int i = 1; i <= c->nx; i++) w[i] += h * (fz[i - sxy] + fz[i]) + gz;
        }
}

/* Faces touching a solid cell or a closed wall take the solid's velocity. */
void dgi_f3_cpu_boundary(void *arg, int kb, int ke) {
    f3_pass *ps = (f3_pass *)arg;
    f3_cpu *c = ps->c;
    long sx = c->sx;
    long sxy = c->sxy;
    for (int k = kb; k < ke; k++) {
        for (int j = 1; j <= c->ny + 1; j++) {
            long row = (long)j * sx + (long)k * sxy;
            const float *restrict fl = c->fl + row;
            if (j <= c->ny && k <= c->nz) {
                float *restrict u = c->u + row;
                const float *restrict s = c->su + row;
                for (int i = 1; i <= c->nx + 1; i++) {
                    float open = fl[i] * fl[i - 1];
                    float sv = (1.0f - fl[i]) * s[i] + fl[i] * s[i - 1];
                    u[i] = open * u[i] + (1.0f - open) * sv;
                }
            }
            if (k <= c->nz) {
                float *restrict v = c->v + row;
                const float *restrict s = c->sv + row;
                const float *restrict flb = c->fl + row - sx;
                const float *restrict sb = c->sv + row - sx;
                for (int i = 1; i <= c->nx; i++) {
                    float open = fl[i] * flb[i];
                    float sv = (1.0f - fl[i]) * s[i] + fl[i] * sb[i];
                    v[i] = open * v[i] + (1.0f - open) * sv;
                }
            }
            if (j <= c->ny) {
                float *restrict w = c->w + row;
                const float *restrict s = c->sw + row;
                const float *restrict flb = c->fl + row - sxy;
                const float *restrict sb = c->sw + row - sxy;
                for (int i = 1; i <= c->nx; i++) {
                    float open = fl[i] * flb[i];
                    float sv = (1.0f - fl[i]) * s[i] + fl[i] * sb[i];
                    w[i] = open * w[i] + (1.0f - open) * sv;
                }
            }
        }
    }
}
