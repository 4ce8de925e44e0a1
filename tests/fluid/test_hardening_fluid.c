/* Extreme but accepted input to the fluid engines, and input just beyond
 * the documented ranges (DG_FLUID2D_* / DG_FLUID3D_* limits in the
 * headers). Beyond: refused with DG_ERR_INVALID_ARGUMENT, the same on 2D
 * and 3D (a 1e-30 radius filled the fields with NaN, a 1e9 radius was
 * dropped by the CPU engine and applied by the GPU one, forces of 1e9 gave
 * NaN on the GPU and 1e27 on the CPU, 2D refused dt = 1e7 where 3D took
 * it). At the limits: one step gives finite fields and the GPU engine
 * agrees with the CPU engine (the reference) within the tolerances of
 * test_fluid2d_gpu, on float32, half and FIXED8 storage (the latter two on
 * the cases that fit their range). */
#include "f2_util.h"

#include <stdio.h>

static dg_fluid2d_splat_desc splat2(float x, float y, float r, float vx, float vy, float dye, float t) {
    dg_fluid2d_splat_desc s;
    memset(&s, 0, sizeof s);
    s.position = (dg_vec2){x, y};
    s.radius = r;
    s.velocity = (dg_vec2){vx, vy};
    s.dye = dg_v3(dye, dye, dye);
    s.temperature = t;
    return s;
}

static void test_refusals_2d(void) {
    dg_fluid2d_desc d = f2_desc(16, 16);
    dg_fluid2d *f = NULL;
    DGT_CHECK_OK(dg_fluid2d_create(NULL, &d, &f));
    if (!f) return;
    const float bad_radius[] = {1e-30f, 0.0f, -1.0f, DG_FLUID2D_SPLAT_RADIUS_MIN * 0.99f, DG_FLUID2D_SPLAT_RADIUS_MAX * 1.01f, 1e9f};
    for (size_t k = 0; k < sizeof bad_radius / sizeof bad_radius[0]; ++k) {
        dg_fluid2d_splat_desc s = splat2(8, 8, bad_radius[k], 1, 0, 1, 0);
        DGT_CHECK_MSG(dg_fluid2d_splat(f, &s) == DG_ERR_INVALID_ARGUMENT, "2D radius %g refused", (double)bad_radius[k]);
        DGT_CHECK(strstr(dg_last_error(), "radius") != NULL);
    }
    dg_fluid2d_splat_desc s = splat2(DG_FLUID2D_MAX_COORD * 2, 8, 2, 1, 0, 1, 0);
    DGT_CHECK_ERR(dg_fluid2d_splat(f, &s), DG_ERR_INVALID_ARGUMENT);
    s = splat2(8, 8, 2, DG_FLUID2D_MAX_AMOUNT * 2, 0, 1, 0);
    DGT_CHECK_ERR(dg_fluid2d_splat(f, &s), DG_ERR_INVALID_ARGUMENT);
    s = splat2(8, 8, 2, 0, 0, 0, -DG_FLUID2D_MAX_AMOUNT * 2);
    DGT_CHECK_ERR(dg_fluid2d_splat(f, &s), DG_ERR_INVALID_ARGUMENT);
    /* the limits themselves are taken */
    s = splat2(-DG_FLUID2D_MAX_COORD, DG_FLUID2D_MAX_COORD, DG_FLUID2D_SPLAT_RADIUS_MAX, DG_FLUID2D_MAX_AMOUNT, 0, 1, 0);
    DGT_CHECK_OK(dg_fluid2d_splat(f, &s));
    s = splat2(8, 8, DG_FLUID2D_SPLAT_RADIUS_MIN, 0, 0, 1, 0);
    DGT_CHECK_OK(dg_fluid2d_splat(f, &s));
    DGT_CHECK_OK(dg_fluid2d_step(f, DG_FLUID2D_MAX_DT));

    const float bad_dt[] = {1e7f, DG_FLUID2D_MAX_DT * 1.01f, 0.0f, -1.0f};
    for (size_t k = 0; k < sizeof bad_dt / sizeof bad_dt[0]; ++k)
        DGT_CHECK_MSG(dg_fluid2d_step(f, bad_dt[k]) == DG_ERR_INVALID_ARGUMENT, "2D dt %g refused", (double)bad_dt[k]);
    dg_fluid2d_params p;
    DGT_CHECK_OK(dg_fluid2d_get_params(f, &p));
    dg_fluid2d_params q = p;
    q.vorticity = 1e9f;
    DGT_CHECK_ERR(dg_fluid2d_set_params(f, &q), DG_ERR_INVALID_ARGUMENT);
    q = p;
    q.buoyancy_temperature = DG_FLUID2D_MAX_FORCE * 1.5f;
    DGT_CHECK_ERR(dg_fluid2d_set_params(f, &q), DG_ERR_INVALID_ARGUMENT);
    q = p;
    q.buoyancy_density = -1e9f;
    DGT_CHECK_ERR(dg_fluid2d_set_params(f, &q), DG_ERR_INVALID_ARGUMENT);
    q = p;
    q.gravity.y = -2 * DG_FLUID2D_MAX_FORCE;
    DGT_CHECK_ERR(dg_fluid2d_set_params(f, &q), DG_ERR_INVALID_ARGUMENT);
    q = p;
    q.vorticity = DG_FLUID2D_MAX_FORCE;
    q.buoyancy_temperature = -DG_FLUID2D_MAX_FORCE;
    DGT_CHECK_OK(dg_fluid2d_set_params(f, &q));
    dg_fluid2d_destroy(f);
}

static void test_refusals_3d(void) {
    dg_fluid3d_desc d;
    memset(&d, 0, sizeof d);
    d.width = d.height = d.depth = 8;
    d.engine = DG_FLUID3D_ENGINE_CPU;
    d.threads = 1;
    dg_fluid3d *f = NULL;
    DGT_CHECK_OK(dg_fluid3d_create(NULL, &d, &f));
    if (!f) return;
    dg_fluid3d_splat_desc s;
    memset(&s, 0, sizeof s);
    s.position = dg_v3(4, 4, 4);
    s.velocity = dg_v3(1, 2, 3);
    s.density = 1;
    const float bad_radius[] = {1e-30f, 0.0f, DG_FLUID3D_SPLAT_RADIUS_MIN * 0.99f, DG_FLUID3D_SPLAT_RADIUS_MAX * 1.01f, 1e9f};
    for (size_t k = 0; k < sizeof bad_radius / sizeof bad_radius[0]; ++k) {
        s.radius = bad_radius[k];
        DGT_CHECK_MSG(dg_fluid3d_splat(f, &s) == DG_ERR_INVALID_ARGUMENT, "3D radius %g refused", (double)bad_radius[k]);
    }
    s.radius = 2;
    s.position.z = -2 * DG_FLUID3D_MAX_COORD;
    DGT_CHECK_ERR(dg_fluid3d_splat(f, &s), DG_ERR_INVALID_ARGUMENT);
    s.position.z = 4;
    s.fuel = 2 * DG_FLUID3D_MAX_AMOUNT;
    DGT_CHECK_ERR(dg_fluid3d_splat(f, &s), DG_ERR_INVALID_ARGUMENT);
    s.fuel = 0;
    s.radius = DG_FLUID3D_SPLAT_RADIUS_MIN;
    DGT_CHECK_OK(dg_fluid3d_splat(f, &s));
    s.radius = DG_FLUID3D_SPLAT_RADIUS_MAX;
    s.velocity = dg_v3(DG_FLUID3D_MAX_AMOUNT, 0, 0);
    DGT_CHECK_OK(dg_fluid3d_splat(f, &s));
    /* the same dt range as 2D */
    DGT_CHECK_ERR(dg_fluid3d_step(f, 1e7f), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_fluid3d_step(f, DG_FLUID3D_MAX_DT * 1.01f), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK(DG_FLUID3D_MAX_DT == DG_FLUID2D_MAX_DT && DG_FLUID3D_MAX_FORCE == DG_FLUID2D_MAX_FORCE &&
              DG_FLUID3D_SPLAT_RADIUS_MIN == DG_FLUID2D_SPLAT_RADIUS_MIN && DG_FLUID3D_MAX_AMOUNT == DG_FLUID2D_MAX_AMOUNT);
    DGT_CHECK_OK(dg_fluid3d_step(f, DG_FLUID3D_MAX_DT));
    size_t n = 8 * 8 * 8 * 3;
    float *v = calloc(n, sizeof(float));
    DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_VELOCITY, v, n));
    bool finite = true;
    for (size_t k = 0; k < n; ++k) finite = finite && isfinite(v[k]);
    DGT_CHECK_MSG(finite, "3D CPU: velocity finite after a step at the limits");
    free(v);
    dg_fluid3d_params p;
    DGT_CHECK_OK(dg_fluid3d_get_params(f, &p));
    dg_fluid3d_params q = p;
    q.vorticity = 1e9f;
    DGT_CHECK_ERR(dg_fluid3d_set_params(f, &q), DG_ERR_INVALID_ARGUMENT);
    q = p;
    q.buoyancy_temperature = 1e9f;
    DGT_CHECK_ERR(dg_fluid3d_set_params(f, &q), DG_ERR_INVALID_ARGUMENT);
    q = p;
    q.vorticity = DG_FLUID3D_MAX_FORCE;
    DGT_CHECK_OK(dg_fluid3d_set_params(f, &q));
    dg_fluid3d_destroy(f);
}

/* ---- CPU == GPU at the limits ------------------------------------------- */

typedef struct scenario {
    const char *name;
    dg_fluid2d_params params;
    dg_fluid2d_splat_desc splats[3];
    int splat_count;
    float dt;
    int steps;
} scenario;

static bool all_finite(const float *a, size_t n) {
    for (size_t k = 0; k < n; ++k)
        if (!isfinite(a[k])) return false;
    return true;
}

static void compare(const char *name, dg_fluid2d *gpu, dg_fluid2d *cpu, dg_fluid2d_field field, double rel_tol) {
    size_t n = 24 * 24 * (size_t)dg_fluid2d_field_components(field);
    float *a = f2_read(gpu, field), *b = f2_read(cpu, field);
    bool fa = all_finite(a, n), fb = all_finite(b, n);
    DGT_CHECK_MSG(fa && fb, "%s field %d: finite on GPU %d, CPU %d", name, (int)field, fa, fb);
    double scale = 0, maxd = 0;
    for (size_t k = 0; k < n; ++k) scale = fmax(scale, fabs(b[k]));
    for (size_t k = 0; k < n; ++k) maxd = fmax(maxd, fabs((double)a[k] - b[k]));
    printf("  %-14s field %d: scale %9.4g max diff %9.3g (%.2e)\n", name, (int)field, scale, maxd, scale > 0 ? maxd / scale : 0);
    DGT_CHECK_MSG(maxd <= rel_tol * fmax(scale, 1e-3), "%s field %d: max difference %g > %g x %g", name, (int)field, maxd,
                  rel_tol, scale);
    free(a);
    free(b);
}

/* Storages and the scenarios they run (bit k: sc[k]) with their tolerance.
 * Float32: every scenario, rounding only (1e-4 as test_fluid2d_gpu).
 * Half floats and 16-bit fixed point: the scenarios whose fields stay
 * within their range (half: 65504; FIXED8: the default fixed_ranges,
 * velocity 512, pressure 256, scalars 8) at test_fluid2d_gpu's 3e-2; the
 * 1e8 amounts and the forces' pressures beyond are documented to
 * overflow (half) or saturate (FIXED8). Measured and left out: half with
 * the maximum forces differs by 9.5e-2 of the velocity (vorticity 1e4
 * amplifies the half rounding), FIXED8 at dt = 1000 by 0.0135 absolute on
 * a velocity of 0.0126 (under two steps of its 512 / 32767 quantum). */
static void test_agreement(dg_context *ctx) {
    const dg_caps *caps = dg_context_caps(ctx);
    const struct {
        dg_fluid2d_storage storage;
        bool available;
        unsigned scenarios;
        double tol;
        const char *name;
    } storages[] = {
        {DG_FLUID2D_STORAGE_FLOAT32, caps->float_render, 31, 1e-4, "float32"},
        {DG_FLUID2D_STORAGE_HALF, caps->half_float_render && caps->half_float_texture, 1 | 2 | 16, 3e-2, "half"},
        {DG_FLUID2D_STORAGE_FIXED8, true, 1 | 2, 3e-2, "fixed8"},
    };
    scenario sc[5];
    memset(sc, 0, sizeof sc);
    sc[0].name = "min radius";
    sc[0].splats[0] = splat2(12.5f, 12.5f, DG_FLUID2D_SPLAT_RADIUS_MIN, 3.0f, -2.0f, 1.0f, 1.0f);
    sc[0].splats[1] = splat2(6.0f, 12.5f, 0.5f, 3.0f, 1.0f, 1.0f, 1.0f);
    sc[0].splat_count = 2;
    sc[0].dt = 0.1f;
    sc[0].steps = 2;
    sc[1].name = "max radius";
    sc[1].splats[0] = splat2(12.0f, 12.0f, DG_FLUID2D_SPLAT_RADIUS_MAX, 5.0f, 2.0f, 1.0f, 0.5f);
    sc[1].splat_count = 1;
    sc[1].dt = 0.1f;
    sc[1].steps = 2;
    sc[2].name = "far + max amount";
    sc[2].splats[0] = splat2(DG_FLUID2D_MAX_COORD, -DG_FLUID2D_MAX_COORD, 100.0f, DG_FLUID2D_MAX_AMOUNT, 0, 1, 1);
    sc[2].splats[1] = splat2(10.0f, 8.0f, 3.0f, DG_FLUID2D_MAX_AMOUNT, -DG_FLUID2D_MAX_AMOUNT, DG_FLUID2D_MAX_AMOUNT, 0);
    sc[2].splat_count = 2;
    sc[2].dt = 1e-6f;
    sc[2].steps = 1;
    sc[3].name = "max forces";
    sc[3].params.vorticity = DG_FLUID2D_MAX_FORCE;
    sc[3].params.buoyancy_temperature = DG_FLUID2D_MAX_FORCE;
    sc[3].params.buoyancy_density = DG_FLUID2D_MAX_FORCE;
    sc[3].params.gravity = (dg_vec2){DG_FLUID2D_MAX_FORCE, -DG_FLUID2D_MAX_FORCE};
    sc[3].splats[0] = splat2(12.0f, 10.0f, 3.0f, 2.0f, 1.0f, 1.0f, 2.0f);
    sc[3].splat_count = 1;
    sc[3].dt = 0.01f;
    sc[3].steps = 2;
    sc[4].name = "max dt";
    sc[4].params.buoyancy_temperature = 1.0f;
    sc[4].splats[0] = splat2(12.0f, 8.0f, 3.0f, 0.01f, 0.02f, 1.0f, 1.0f);
    sc[4].splat_count = 1;
    sc[4].dt = DG_FLUID2D_MAX_DT;
    sc[4].steps = 1;

    for (size_t st = 0; st < sizeof storages / sizeof storages[0]; ++st) {
    if (!storages[st].available) {
        printf("no %s storage here\n", storages[st].name);
        continue;
    }
    printf("%s storage:\n", storages[st].name);
    dg_fluid2d_desc dg = f2_desc(24, 24), dc = f2_desc(24, 24);
    dg.engine = DG_FLUID2D_ENGINE_GPU;
    dg.storage = storages[st].storage;
    dg_fluid2d *gpu = NULL, *cpu = NULL;
    DGT_CHECK_OK(dg_fluid2d_create(ctx, &dg, &gpu));
    DGT_CHECK_OK(dg_fluid2d_create(NULL, &dc, &cpu));
    for (int k = 0; gpu && cpu && k < 5; ++k) {
        if (!(storages[st].scenarios & (1u << k))) continue;
        dg_fluid2d *pair[2] = {gpu, cpu};
        for (int e = 0; e < 2; ++e) {
            DGT_CHECK_OK(dg_fluid2d_clear(pair[e]));
            DGT_CHECK_OK(dg_fluid2d_set_params(pair[e], &sc[k].params));
            for (int s = 0; s < sc[k].steps; ++s) {
                for (int i = 0; i < sc[k].splat_count; ++i) DGT_CHECK_OK(dg_fluid2d_splat(pair[e], &sc[k].splats[i]));
                DGT_CHECK_OK(dg_fluid2d_step(pair[e], sc[k].dt));
            }
        }
        const double tol = storages[st].tol;
        compare(sc[k].name, gpu, cpu, DG_FLUID2D_VELOCITY_FACES, tol);
        compare(sc[k].name, gpu, cpu, DG_FLUID2D_PRESSURE, tol);
        compare(sc[k].name, gpu, cpu, DG_FLUID2D_DYE, tol);
        compare(sc[k].name, gpu, cpu, DG_FLUID2D_TEMPERATURE, tol);
    }
    dg_fluid2d_destroy(gpu);
    dg_fluid2d_destroy(cpu);
    }
}

/* Obstacle meshes crossing the eye plane or scaled 1e10: refused on both
 * engines (they rasterised them differently); an ordinary moving one is
 * taken and pushes the fluid the same way on both (float32: 1e-4, half:
 * 3e-2 of the largest velocity, as test_fluid2d_gpu). */
static void test_inject_limits(dg_context *ctx) {
    dg_mesh_data md;
    DGT_CHECK_OK(dg_mesh_data_sphere(0.3f, 12, 8, &md));
    dg_mat4 ok = dg_mat4_identity(), before = dg_mat4_translate(dg_v3(-0.1f, 0, 0));
    dg_mat4 persp = dg_mat4_perspective(60, 1, 0.1f, 10); /* the eye at the sphere's centre */
    dg_mat4 huge = dg_mat4_scale(dg_v3(1e10f, 1e10f, 1));
    const dg_caps *caps = dg_context_caps(ctx);
    dg_fluid2d_desc dg = f2_desc(24, 24), dc = f2_desc(24, 24);
    dg.engine = DG_FLUID2D_ENGINE_GPU;
    dg.storage = caps->float_render ? DG_FLUID2D_STORAGE_FLOAT32 : DG_FLUID2D_STORAGE_AUTO;
    dg_fluid2d *pair[2] = {NULL, NULL};
    DGT_CHECK_OK(dg_fluid2d_create(ctx, &dg, &pair[0]));
    DGT_CHECK_OK(dg_fluid2d_create(NULL, &dc, &pair[1]));
    for (int e = 0; e < 2; ++e) {
        if (!pair[e]) continue;
        DGT_CHECK_ERR(dg_fluid2d_inject_mesh(pair[e], &md, ok, persp, 0.1f), DG_ERR_INVALID_ARGUMENT);
        DGT_CHECK(strstr(dg_last_error(), "eye plane") != NULL);
        DGT_CHECK_ERR(dg_fluid2d_inject_mesh(pair[e], &md, huge, ok, 0.1f), DG_ERR_INVALID_ARGUMENT);
        DGT_CHECK(strstr(dg_last_error(), "beyond") != NULL);
        DGT_CHECK_OK(dg_fluid2d_inject_mesh(pair[e], &md, before, ok, 0.1f));
        DGT_CHECK_OK(dg_fluid2d_step(pair[e], 0.1f));
    }
    if (pair[0] && pair[1]) {
        dg_fluid2d_info info;
        DGT_CHECK_OK(dg_fluid2d_get_info(pair[0], &info));
        double tol = info.storage == DG_FLUID2D_STORAGE_FLOAT32 ? 1e-4 : 3e-2;
        DGT_CHECK(f2_max_abs(pair[1], DG_FLUID2D_VELOCITY_FACES) > 0.1f); /* the mesh moved the fluid */
        compare("moving mesh", pair[0], pair[1], DG_FLUID2D_VELOCITY_FACES, tol);
    }
    dg_fluid2d_destroy(pair[0]);
    dg_fluid2d_destroy(pair[1]);
    dg_mesh_data_free(&md);
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    test_refusals_2d();
    test_refusals_3d();
    dg_context *ctx = dgt_context(32, 32);
    if (ctx) {
        test_agreement(ctx);
        test_inject_limits(ctx);
        dg_context_destroy(ctx);
    }
    return dgt_end();
}
