/* fluid3d: a moving mesh pushes the smoke (inject_mesh with the previous
 * and current transforms). A cube of edge 4 cells moves along +x at
 * SPEED through a closed 32x16x16 box, away from a blob of smoke behind it:
 *   - the velocity in the cells just behind it (the first fluid cells
 *     behind its back face, inside its cross-section) points along its
 *     motion: the cosine of their mean velocity with +x is above the bound
 *     beside the check;
 *   - the wake draws the smoke after it: its centroid moves along +x by
 *     more than the bound beyond where it moves with the cube held still
 *     at its start (which removes the same smoke from the cells it covers
 *     at the first step, but pushes nothing), so the check can fail.
 * CPU engine (no --profile, label cpu), GPU engine (es2, es3; also the
 * agreement of both engines). */
#include "f3test.h"

#include <stdio.h>

dg_context *dgt_context(int w, int h);

enum { NX = 32, NY = 16, NZ = 16, STEPS = 10 };
static const float DT = 0.05f, SPEED = 10.0f, X0 = 6.0f;
static const char *g_name = "cpu";

typedef struct wake {
    double cosine, shift;
    float *vel;
} wake;

static wake run(dg_context *ctx, bool pushing) {
    wake w = {0, 0, NULL};
    dg_fluid3d_desc d;
    memset(&d, 0, sizeof d);
    d.width = NX;
    d.height = NY;
    d.depth = NZ;
    d.engine = ctx ? DG_FLUID3D_ENGINE_GPU : DG_FLUID3D_ENGINE_CPU;
    d.threads = 1;
    d.params.pressure = DG_FLUID3D_PRESSURE_MULTIGRID;
    d.params.iterations = 4;
    dg_fluid3d *f = NULL;
    DGT_CHECK_OK(dg_fluid3d_create(ctx, &d, &f));
    if (!f) return w;
    const size_t nc = (size_t)NX * NY * NZ;
    float *den = (float *)calloc(nc, sizeof(float));
    for (int z = 0; z < NZ; ++z)
        for (int y = 0; y < NY; ++y)
            for (int x = 0; x < NX; ++x) {
                float dx = x + 0.5f - 2.5f, dy = y + 0.5f - 8.0f, dz = z + 0.5f - 8.0f;
                den[(size_t)x + NX * ((size_t)y + NY * (size_t)z)] = expf(-(dx * dx + dy * dy + dz * dz) / 6.25f);
            }
    double m0 = 0.0, c0 = 0.0;
    for (size_t i = 0; i < nc; ++i) {
        m0 += den[i];
        c0 += den[i] * ((double)(i % NX) + 0.5);
    }
    c0 /= m0;
    DGT_CHECK_OK(dg_fluid3d_write(f, DG_FLUID3D_DENSITY, den, nc));
    dg_mesh_data cube;
    DGT_CHECK_OK(dg_mesh_data_cube(4.0f, &cube));
    float cx = X0;
    for (int s = 0; s < STEPS; ++s) {
        float next = pushing ? cx + SPEED * DT : cx;
        dg_mat4 prev = dg_mat4_translate(dg_v3(cx, 8.0f, 8.0f)), now = dg_mat4_translate(dg_v3(next, 8.0f, 8.0f));
        DGT_CHECK_OK(dg_fluid3d_inject_mesh(f, &cube, prev, now, DT));
        DGT_CHECK_OK(dg_fluid3d_step(f, DT));
        cx = next;
    }
    /* the first fluid cells behind the back face (at cx - 2) */
    w.vel = (float *)calloc(3 * nc, sizeof(float));
    DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_VELOCITY, w.vel, 3 * nc));
    DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_OBSTACLE, den, nc));
    int xb = (int)floorf(cx - 2.0f);
    while (xb > 0 && den[(size_t)xb + NX * ((size_t)8 + NY * (size_t)8)] != 0.0f) xb--;
    double m[3] = {0, 0, 0};
    for (int z = 7; z <= 8; ++z)
        for (int y = 7; y <= 8; ++y)
            for (int c = 0; c < 3; ++c) m[c] += w.vel[3 * ((size_t)xb + NX * ((size_t)y + NY * (size_t)z)) + (size_t)c];
    double len = sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
    w.cosine = len > 0.0 ? m[0] / len : 0.0;
    DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_DENSITY, den, nc));
    double m1 = 0.0, c1 = 0.0;
    for (size_t i = 0; i < nc; ++i) {
        m1 += den[i];
        c1 += den[i] * ((double)(i % NX) + 0.5);
    }
    w.shift = c1 / m1 - c0;
    printf("%s %s, cube %s: first fluid cells behind it at x = %d, mean velocity (%.3f, %.3f, %.3f), cosine with +x %.4f; smoke centroid moved "
           "%.3f cells along x\n",
           g_name, ctx ? "gpu" : "cpu", pushing ? "moving" : "still", xb, m[0] / 4, m[1] / 4, m[2] / 4, w.cosine, w.shift);
    dg_mesh_data_free(&cube);
    free(den);
    dg_fluid3d_destroy(f);
    return w;
}

static float *check(dg_context *ctx) {
    wake mv = run(ctx, true), st = run(ctx, false);
    /* measured 1.0000 (both engines; mean 10.11 cells/s, the cube's 10);
     * bound 0.9 */
    DGT_CHECK_MSG(mv.cosine > 0.9, "%s: the flow behind the moving cube points %.3f along its motion", g_name, mv.cosine);
    /* measured +0.660 moving, -0.299 still (both engines); bound 0.5 cells
     * apart */
    DGT_CHECK_MSG(mv.shift - st.shift > 0.5, "%s: the moving cube drew the smoke %.3f cells, the still one %.3f",
                  g_name, mv.shift, st.shift);
    free(st.vel);
    return mv.vel;
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    if (!dgt_profile_name()) {
        free(check(NULL));
        return dgt_end();
    }
    dg_context *ctx = dgt_context(16, 16);
    if (!ctx) return dgt_end();
    g_name = dgt_profile_name();
    const dg_caps *caps = dg_context_caps(ctx);
    if (caps->float_render || (caps->half_float_render && caps->half_float_texture)) {
        float *cpu = check(NULL), *gpu = check(ctx);
        float e = 0.0f, m = 0.0f;
        for (size_t i = 0; cpu && gpu && i < (size_t)3 * NX * NY * NZ; ++i) {
            e = fmaxf(e, fabsf(cpu[i] - gpu[i]));
            m = fmaxf(m, fabsf(cpu[i]));
        }
        printf("%s: GPU engine's velocity %.2e of the largest off the CPU engine's\n", g_name, (double)(e / m));
        /* measured 7.4e-7 (es3 float32), 1.9e-3 (es2 half floats); bound
         * 1e-4 (float32), 3e-2 (half floats) */
        DGT_CHECK_MSG(e <= (caps->float_render ? 1e-4f : 3e-2f) * m, "%s: the engines' wakes differ by %g", g_name, e);
        free(cpu);
        free(gpu);
    } else {
        printf("no float render targets on %s: nothing to run the GPU engine on\n", g_name);
    }
    dg_context_destroy(ctx);
    return dgt_end();
}
