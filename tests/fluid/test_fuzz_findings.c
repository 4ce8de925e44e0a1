/* Findings of fuzz/fuzz_fluid_api.c (issue 13), each checked here as a
 * focused case beside its input in fuzz/regressions/fluid_api/ (replayed by
 * test_fuzz_regressions.fluid_api).
 *
 * half_storage_inf_es3, half_storage_inf_es2, half_storage_inf_fluid3d_es2_atlas:
 * on half-float storage a write of 1e12 (accepted: the API's bound) became
 * Inf on upload, and splats of 1e8 grew to Inf in the passes; the GPU
 * engines now saturate at the half limit (fluid2d 65504, fluid3d 65000) on
 * upload and on every pass's output, so the fields stay finite.
 *
 * fluid3d_cpu_velocity_inf: dg_fluid3d_write took any finite value, and a
 * velocity of 3e38 overflowed the CPU engine's divergence to Inf in the next
 * step. Writes are now bounded by DG_FLUID3D_MAX_VALUE (1e12, fluid2d's
 * bound); at that bound one step stays finite.
 *
 * fluid3d_es3_float32_velocity_5e-3, fluid3d_open_faces_keep_pressure: a
 * pressure written (or solved) and then a change of open faces: the GPU
 * engine rebuilt its pressure textures with zero pressure, the CPU engine
 * kept its pressure as the next solve's start, so the step after gave
 * other velocities (2.8 against 0 at an open face). The GPU engine now
 * carries the pressure over. */
#include "dgtest.h"
#include "dmgl/dmgl.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { W = 6, H = 5, D = 4, CELLS = W * H * D }; /* the fuzzer's grid */

static bool all_finite(const float *a, size_t n) {
    for (size_t i = 0; i < n; ++i)
        if (!isfinite(a[i])) return false;
    return true;
}

static void test_fluid3d_write_bound(void) {
    dg_fluid3d_desc d;
    memset(&d, 0, sizeof d);
    d.width = W, d.height = H, d.depth = D;
    d.engine = DG_FLUID3D_ENGINE_CPU;
    d.threads = 1;
    dg_fluid3d *f = NULL;
    DGT_CHECK_OK(dg_fluid3d_create(NULL, &d, &f));
    if (!f) return;
    static float v[3 * CELLS], out[3 * CELLS];
    /* the finding's write: 3e38 + 0.037 * (i % 7) */
    for (size_t i = 0; i < 3 * CELLS; ++i) v[i] = 3e38f + 0.037f * (float)(i % 7);
    DGT_CHECK_ERR(dg_fluid3d_write(f, DG_FLUID3D_VELOCITY, v, 3 * CELLS), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK(strstr(dg_last_error(), "beyond") != NULL);
    for (size_t i = 0; i < 3 * CELLS; ++i) v[i] = i == 5 ? -2 * DG_FLUID3D_MAX_VALUE : 1.0f;
    DGT_CHECK_ERR(dg_fluid3d_write(f, DG_FLUID3D_PRESSURE, v, CELLS), DG_ERR_INVALID_ARGUMENT);
    /* at the bound, with the finding's dt and the most Jacobi sweeps the
     * fuzzer sets: finite */
    for (size_t i = 0; i < 3 * CELLS; ++i) v[i] = (i % 2 ? -1.0f : 1.0f) * DG_FLUID3D_MAX_VALUE;
    DGT_CHECK_OK(dg_fluid3d_write(f, DG_FLUID3D_VELOCITY, v, 3 * CELLS));
    dg_fluid3d_params p;
    DGT_CHECK_OK(dg_fluid3d_get_params(f, &p));
    p.iterations = 40;
    p.vorticity = DG_FLUID3D_MAX_FORCE;
    DGT_CHECK_OK(dg_fluid3d_set_params(f, &p));
    const float dts[] = {0.1f, DG_FLUID3D_MAX_DT};
    for (int k = 0; k < 2; ++k) {
        DGT_CHECK_OK(dg_fluid3d_step(f, dts[k]));
        DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_VELOCITY, out, 3 * CELLS));
        DGT_CHECK_MSG(all_finite(out, 3 * CELLS), "velocity finite after a step of %g s from +-1e12", (double)dts[k]);
        DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_PRESSURE, out, CELLS));
        DGT_CHECK_MSG(all_finite(out, CELLS), "pressure finite after a step of %g s from +-1e12", (double)dts[k]);
    }
    dg_fluid3d_destroy(f);
}

static float max_abs(const float *a, size_t n) {
    float m = 0;
    for (size_t i = 0; i < n; ++i) m = fmaxf(m, fabsf(a[i]));
    return m;
}

/* Half storage at the API's bounds: finite, saturated at the half limit. */
static void test_half_saturates(dg_context *ctx) {
    dg_fluid2d_desc d;
    memset(&d, 0, sizeof d);
    d.width = 12, d.height = 10;
    d.engine = DG_FLUID2D_ENGINE_GPU;
    d.storage = DG_FLUID2D_STORAGE_HALF;
    dg_fluid2d *f = NULL;
    DGT_CHECK_OK(dg_fluid2d_create(ctx, &d, &f)); /* llvmpipe has half-float targets on ES 2 and 3 */
    if (!f) return;
    static float v[4 * 120], out[4 * 120];
    for (size_t i = 0; i < 4 * 120; ++i) v[i] = (i % 3 ? 1.0f : -1.0f) * 1e12f;
    DGT_CHECK_OK(dg_fluid2d_write(f, DG_FLUID2D_VELOCITY, v, 2 * 120));
    DGT_CHECK_OK(dg_fluid2d_read(f, DG_FLUID2D_VELOCITY, out, 2 * 120));
    DGT_CHECK_MSG(all_finite(out, 2 * 120) && max_abs(out, 2 * 120) == 65504.0f,
                  "2D half write of +-1e12 reads back saturated at 65504 (max %g)", (double)max_abs(out, 2 * 120));
    dg_fluid2d_splat_desc s;
    memset(&s, 0, sizeof s);
    s.position = (dg_vec2){6, 5};
    s.radius = 3;
    s.velocity = (dg_vec2){DG_FLUID2D_MAX_AMOUNT, -DG_FLUID2D_MAX_AMOUNT};
    s.dye = dg_v3(DG_FLUID2D_MAX_AMOUNT, 1, 1);
    s.temperature = DG_FLUID2D_MAX_AMOUNT;
    DGT_CHECK_OK(dg_fluid2d_splat(f, &s));
    DGT_CHECK_OK(dg_fluid2d_step(f, 0.1f));
    const dg_fluid2d_field fields[] = {DG_FLUID2D_VELOCITY, DG_FLUID2D_PRESSURE, DG_FLUID2D_DYE};
    for (int k = 0; k < 3; ++k) {
        size_t n = (size_t)dg_fluid2d_field_components(fields[k]) * 120;
        DGT_CHECK_OK(dg_fluid2d_read(f, fields[k], out, n));
        DGT_CHECK_MSG(all_finite(out, n) && max_abs(out, n) <= 65504.0f, "2D half field %d finite after 1e8 splats (max %g)",
                      (int)fields[k], (double)max_abs(out, n));
    }
    dg_fluid2d_destroy(f);

    dg_fluid3d_desc d3;
    memset(&d3, 0, sizeof d3);
    d3.width = W, d3.height = H, d3.depth = D;
    d3.engine = DG_FLUID3D_ENGINE_GPU;
    d3.format = DG_FLUID3D_FORMAT_HALF;
    d3.storage = DG_FLUID3D_STORAGE_ATLAS;
    dg_fluid3d *f3 = NULL;
    DGT_CHECK_OK(dg_fluid3d_create(ctx, &d3, &f3));
    if (!f3) return;
    for (size_t i = 0; i < 3 * CELLS; ++i) v[i] = (i % 3 ? 1.0f : -1.0f) * 2e10f;
    DGT_CHECK_OK(dg_fluid3d_write(f3, DG_FLUID3D_VELOCITY, v, 3 * CELLS));
    DGT_CHECK_OK(dg_fluid3d_step(f3, 0.1f));
    DGT_CHECK_OK(dg_fluid3d_read(f3, DG_FLUID3D_VELOCITY, out, 3 * CELLS));
    DGT_CHECK_MSG(all_finite(out, 3 * CELLS) && max_abs(out, 3 * CELLS) <= 65504.0f,
                  "3D half atlas velocity finite after a write of +-2e10 and a step (max %g)", (double)max_abs(out, 3 * CELLS));
    dg_fluid3d_destroy(f3);
}

/* inject_mesh, then set_obstacles, then the step: the GPU engine's pending
 * mesh layer kept the static obstacles of the time of the injection, so the
 * new static block stayed fluid there (a face velocity of -8.99 where the
 * CPU engine has 0). Both engines now combine them at the step. */
static void test_mesh_then_static(dg_context *ctx) {
    dg_fluid2d_desc d;
    memset(&d, 0, sizeof d);
    d.width = 12, d.height = 10;
    d.engine = DG_FLUID2D_ENGINE_GPU;
    d.storage = dgt_profile() == DG_PROFILE_ES2 ? DG_FLUID2D_STORAGE_HALF : DG_FLUID2D_STORAGE_FLOAT32;
    dg_fluid2d *e[2] = {NULL, NULL};
    DGT_CHECK_OK(dg_fluid2d_create(ctx, &d, &e[0]));
    d.engine = DG_FLUID2D_ENGINE_CPU;
    d.threads = 1;
    DGT_CHECK_OK(dg_fluid2d_create(NULL, &d, &e[1]));
    dg_mesh_data cube;
    DGT_CHECK_OK(dg_mesh_data_cube(1.0f, &cube));
    static float v[2 * 120], faces[2][2 * 120], solid[2][120];
    static uint8_t mask[120];
    for (int k = 0; k < 120; ++k) v[2 * k] = -9.0f, v[2 * k + 1] = 0.0f, mask[k] = (k % 12 >= 7 && k % 12 <= 8 && k / 12 >= 2 && k / 12 <= 4);
    /* a small cube moving right in the left half (NDC), the block on the right */
    dg_mat4 prev = dg_mat4_mul(dg_mat4_translate(dg_v3(-0.6f, 0, 0)), dg_mat4_scale(dg_v3(0.3f, 0.3f, 0.3f)));
    dg_mat4 cur = dg_mat4_mul(dg_mat4_translate(dg_v3(-0.5f, 0, 0)), dg_mat4_scale(dg_v3(0.3f, 0.3f, 0.3f)));
    for (int k = 0; k < 2 && e[0] && e[1]; ++k) {
        DGT_CHECK_OK(dg_fluid2d_write(e[k], DG_FLUID2D_VELOCITY, v, 2 * 120));
        DGT_CHECK_OK(dg_fluid2d_inject_mesh(e[k], &cube, prev, cur, 0.1f));
        DGT_CHECK_OK(dg_fluid2d_set_obstacles(e[k], mask, NULL));
        DGT_CHECK_OK(dg_fluid2d_step(e[k], 0.1f));
        DGT_CHECK_OK(dg_fluid2d_read(e[k], DG_FLUID2D_VELOCITY_FACES, faces[k], 2 * 120));
        DGT_CHECK_OK(dg_fluid2d_read(e[k], DG_FLUID2D_OBSTACLE, solid[k], 120));
    }
    if (e[0] && e[1]) {
        int solid_differs = 0, solid_count = 0;
        double maxd = 0, scale = 0;
        for (int k = 0; k < 120; ++k) {
            solid_differs += solid[0][k] != solid[1][k];
            solid_count += solid[1][k] != 0.0f;
        }
        for (int k = 0; k < 2 * 120; ++k) {
            maxd = fmax(maxd, fabs((double)faces[0][k] - faces[1][k]));
            scale = fmax(scale, fabs((double)faces[1][k]));
        }
        DGT_CHECK_MSG(solid_differs == 0 && solid_count > 6, "mesh then static obstacles: solid cells agree (%d differ of %d)",
                      solid_differs, solid_count);
        /* float32 1e-4, half 3e-2 of the field, as test_fluid2d_gpu */
        double tol = (d.storage == DG_FLUID2D_STORAGE_HALF ? 3e-2 : 1e-4) * scale;
        DGT_CHECK_MSG(maxd <= tol, "mesh then static obstacles: faces agree (max diff %g, bound %g)", maxd, tol);
        printf("mesh then static obstacles: faces differ by %g at most (bound %g)\n", maxd, tol);
    }
    dg_mesh_data_free(&cube);
    dg_fluid2d_destroy(e[0]);
    dg_fluid2d_destroy(e[1]);
}

/* Both engines: write a pressure, open a face, step; the velocities agree. */
static void test_open_faces_keep_pressure(dg_context *ctx) {
    dg_fluid3d *e[2] = {NULL, NULL};
    for (int k = 0; k < 2; ++k) {
        dg_fluid3d_desc d = {.width = W, .height = H, .depth = D, .threads = 1,
                             .engine = k ? DG_FLUID3D_ENGINE_GPU : DG_FLUID3D_ENGINE_CPU};
        if (dg_fluid3d_create(k ? ctx : NULL, &d, &e[k]) != DG_OK) {
            DGT_CHECK_MSG(k == 1 && dg_last_error_code() == DG_ERR_UNSUPPORTED, "create: %s", dg_last_error());
            dg_fluid3d_destroy(e[0]);
            return; /* no GPU engine on this context (ES 1.1) */
        }
    }
    static float p[CELLS], v[2][3 * CELLS];
    for (int i = 0; i < CELLS; ++i) p[i] = -10.0f - 0.1f * (float)(i % 7);
    dg_fluid3d_params prm;
    double scale = 0, maxd = 0;
    for (int k = 0; k < 2; ++k) {
        DGT_CHECK_OK(dg_fluid3d_write(e[k], DG_FLUID3D_PRESSURE, p, CELLS));
        DGT_CHECK_OK(dg_fluid3d_get_params(e[k], &prm));
        prm.open_faces = DG_FLUID3D_OPEN_POS_Y;
        DGT_CHECK_OK(dg_fluid3d_set_params(e[k], &prm));
        DGT_CHECK_OK(dg_fluid3d_step(e[k], 0.1f));
        DGT_CHECK_OK(dg_fluid3d_read(e[k], DG_FLUID3D_VELOCITY_FACES, v[k], 3 * CELLS));
    }
    for (int i = 0; i < 3 * CELLS; ++i) {
        scale = fmax(scale, fabs(v[0][i]));
        maxd = fmax(maxd, fabs((double)v[1][i] - (double)v[0][i]));
    }
    dg_fluid3d_info info;
    dg_fluid3d_get_info(e[1], &info);
    double tol = (info.format == DG_FLUID3D_FORMAT_HALF ? 5e-2 : 1e-4) * scale;
    DGT_CHECK_MSG(scale > 1.0, "the written pressure drives a flow through the open face (largest velocity %g)", scale);
    DGT_CHECK_MSG(maxd <= tol, "pressure kept across new open faces: velocities agree (max diff %g, bound %g)", maxd, tol);
    printf("open faces after a written pressure: velocities differ by %g at most (bound %g, largest %g)\n", maxd, tol, scale);
    dg_fluid3d_destroy(e[0]);
    dg_fluid3d_destroy(e[1]);
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    test_fluid3d_write_bound();
    dg_context *ctx = dgt_context(16, 16);
    if (ctx) {
        test_half_saturates(ctx);
        test_mesh_then_static(ctx);
        test_open_faces_keep_pressure(ctx);
        dg_context_destroy(ctx);
    }
    return dgt_end();
}
