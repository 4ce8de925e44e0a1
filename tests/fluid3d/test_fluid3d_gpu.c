/* fluid3d GPU engine against the CPU engine: ES 3 with 3D textures and with
 * the atlas, ES 2 with the half-float atlas; plus the context checks, the
 * divergence bound, obstacles and moving meshes on the GPU. On es1 the
 * GPU engine is refused and AUTO runs the CPU engine. */
#include "f3test.h"

#include <stdio.h>

dg_context *dgt_context(int w, int h);

#define N 16
#define CELLS ((size_t)N * N * N)

typedef struct scenario {
    const char *name;
    dg_fluid3d_params params;
    bool obstacles; /* a static block and a moving sphere */
    int steps;
} scenario;

static dg_fluid3d *make(dg_context *ctx, dg_fluid3d_engine engine, dg_fluid3d_storage storage, dg_fluid3d_format format,
                        const dg_fluid3d_params *p) {
    dg_fluid3d_desc d;
    memset(&d, 0, sizeof d);
    d.width = d.height = d.depth = N;
    d.engine = engine;
    d.storage = storage;
    d.format = format;
    d.threads = 1;
    if (p) d.params = *p;
    dg_fluid3d *f = NULL;
    dg_result r = dg_fluid3d_create(engine == DG_FLUID3D_ENGINE_CPU ? NULL : ctx, &d, &f);
    DGT_CHECK_MSG(r == DG_OK, "create %s: %s", dg_fluid3d_engine_name(engine), dg_last_error());
    return f;
}

/* Run the scenario; the fields are returned in out (density, temperature,
 * fuel, pressure, then velocity faces). */
static void run(dg_fluid3d *f, const scenario *sc, dg_mesh_data *sphere, float *out) {
    uint8_t *solid = NULL;
    if (sc->obstacles) {
        solid = (uint8_t *)calloc(CELLS, 1);
        for (int z = 9; z < 12; z++)
            for (int y = 10; y < 13; y++)
                for (int x = 3; x < 7; x++) solid[x + N * (y + N * z)] = 1;
        DGT_CHECK_OK(dg_fluid3d_set_obstacles(f, solid, NULL));
    }
    const float dt = 0.1f;
    for (int s = 0; s < sc->steps; s++) {
        dg_fluid3d_splat_desc sp;
        memset(&sp, 0, sizeof sp);
        sp.position = dg_v3(8.0f + 2.0f * sinf((float)s), 3.0f, 7.5f);
        sp.radius = 2.0f;
        sp.velocity = dg_v3(4.0f * cosf((float)s), 6.0f, 1.5f);
        sp.density = 1.0f;
        sp.temperature = 0.8f;
        sp.fuel = 0.5f;
        DGT_CHECK_OK(dg_fluid3d_splat(f, &sp));
        if (sc->obstacles) {
            float x0 = 9.0f + 0.3f * (float)s;
            dg_mat4 prev = dg_mat4_mul(dg_mat4_translate(dg_v3(x0 - 0.3f, 9.0f, 8.0f)), dg_mat4_rotate(dg_v3(0, 1, 0), 0.1f * (float)(s - 1)));
            dg_mat4 cur = dg_mat4_mul(dg_mat4_translate(dg_v3(x0, 9.0f, 8.0f)), dg_mat4_rotate(dg_v3(0, 1, 0), 0.1f * (float)s));
            DGT_CHECK_OK(dg_fluid3d_inject_mesh(f, sphere, prev, cur, dt));
        }
        DGT_CHECK_OK(dg_fluid3d_step(f, dt));
    }
    DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_DENSITY, out, CELLS));
    DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_TEMPERATURE, out + CELLS, CELLS));
    DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_FUEL, out + 2 * CELLS, CELLS));
    DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_PRESSURE, out + 3 * CELLS, CELLS));
    DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_VELOCITY_FACES, out + 4 * CELLS, 3 * CELLS));
    free(solid);
}

/* Largest difference over a field relative to the field's largest magnitude. */
static float rel_err(const float *a, const float *b, size_t n) {
    float d = 0.0f, m = 1e-6f;
    for (size_t i = 0; i < n; i++) {
        float e = fabsf(a[i] - b[i]);
        d = e > d || e != e ? e : d;
        m = fabsf(a[i]) > m ? fabsf(a[i]) : m;
    }
    return d / m;
}

static void compare(dg_context *ctx, dg_fluid3d_storage storage, dg_fluid3d_format format, const scenario *sc, float tol,
                    dg_mesh_data *sphere) {
    dg_fluid3d *cpu = make(ctx, DG_FLUID3D_ENGINE_CPU, DG_FLUID3D_STORAGE_AUTO, DG_FLUID3D_FORMAT_AUTO, &sc->params);
    dg_fluid3d *gpu = make(ctx, DG_FLUID3D_ENGINE_GPU, storage, format, &sc->params);
    if (!cpu || !gpu) {
        dg_fluid3d_destroy(cpu);
        dg_fluid3d_destroy(gpu);
        return;
    }
    dg_fluid3d_info info;
    DGT_CHECK_OK(dg_fluid3d_get_info(gpu, &info));
    float *a = (float *)malloc(7 * CELLS * sizeof(float)), *b = (float *)malloc(7 * CELLS * sizeof(float));
    double t0 = dg_time_seconds();
    run(cpu, sc, sphere, a);
    double t1 = dg_time_seconds();
    run(gpu, sc, sphere, b);
    double t2 = dg_time_seconds();
    const char *names[] = {"density", "temperature", "fuel", "pressure", "velocity"};
    size_t off[] = {0, CELLS, 2 * CELLS, 3 * CELLS, 4 * CELLS}, len[] = {CELLS, CELLS, CELLS, CELLS, 3 * CELLS};
    dg_fluid3d_stats st;
    DGT_CHECK_OK(dg_fluid3d_get_stats(gpu, &st));
    printf("%s on %s (%d draws/step; cpu %.1f ms, gpu %.1f ms):", sc->name, info.path, st.passes, 1e3 * (t1 - t0),
           1e3 * (t2 - t1));
    for (int fld = 0; fld < 5; fld++) {
        float e = rel_err(a + off[fld], b + off[fld], len[fld]);
        printf(" %s %.2e", names[fld], e);
        DGT_CHECK_MSG(e <= tol, "%s on %s: %s differs from the CPU engine by %g of its range (tolerance %g)", sc->name,
                      info.path, names[fld], e, tol);
    }
    printf("\n");
    DGT_CHECK(f3t_all_finite(b, 7 * CELLS));
    DGT_CHECK(f3t_max_abs(a, CELLS) > 0.1f); /* something happened */
    free(a);
    free(b);
    dg_fluid3d_destroy(cpu);
    dg_fluid3d_destroy(gpu);
}

/* Projection on the GPU: multigrid brings the divergence of a random field
 * to the float floor, Jacobi lowers it step by step. */
static void gpu_projection(dg_context *ctx, dg_fluid3d_storage storage, float bound) {
    float *faces = f3t_random_faces(N, N, N, 5u, 0.5f);
    float prev = 1e30f, first = 0.0f;
    int its[] = {2, 10, 40};
    for (int i = 0; i < 3; i++) {
        dg_fluid3d_params p;
        memset(&p, 0, sizeof p);
        p.iterations = its[i];
        p.cold_start = true;
        dg_fluid3d *f = make(ctx, DG_FLUID3D_ENGINE_GPU, storage, DG_FLUID3D_FORMAT_AUTO, &p);
        if (!f) break;
        DGT_CHECK_OK(dg_fluid3d_write(f, DG_FLUID3D_VELOCITY_FACES, faces, 3 * CELLS));
        dg_fluid3d_divergence d0, d;
        DGT_CHECK_OK(dg_fluid3d_measure_divergence(f, &d0));
        DGT_CHECK_OK(dg_fluid3d_step(f, 1e-6f));
        DGT_CHECK_OK(dg_fluid3d_measure_divergence(f, &d));
        if (i == 0) first = d0.max_abs;
        DGT_CHECK_MSG(d.rms < prev, "GPU jacobi %d: rms %g not below %g", its[i], d.rms, prev);
        prev = d.rms;
        dg_fluid3d_destroy(f);
    }
    dg_fluid3d_params p;
    memset(&p, 0, sizeof p);
    p.pressure = DG_FLUID3D_PRESSURE_MULTIGRID;
    p.iterations = 6;
    p.cold_start = true;
    dg_fluid3d *f = make(ctx, DG_FLUID3D_ENGINE_GPU, storage, DG_FLUID3D_FORMAT_AUTO, &p);
    if (f) {
        DGT_CHECK_OK(dg_fluid3d_write(f, DG_FLUID3D_VELOCITY_FACES, faces, 3 * CELLS));
        DGT_CHECK_OK(dg_fluid3d_step(f, 1e-6f));
        dg_fluid3d_divergence d;
        DGT_CHECK_OK(dg_fluid3d_measure_divergence(f, &d));
        printf("GPU multigrid 6 cycles: max |div| %.3g (start %.3g, bound %.0e of it)\n", d.max_abs, first, bound);
        DGT_CHECK_MSG(d.max_abs <= bound * first, "GPU multigrid: max |div| %g > %g * %g", d.max_abs, bound, first);
        dg_fluid3d_destroy(f);
    }
    free(faces);
}

/* A wall across the box on the GPU: no flow through its faces. */
static void gpu_wall(dg_context *ctx, dg_fluid3d_storage storage) {
    dg_fluid3d *f = make(ctx, DG_FLUID3D_ENGINE_GPU, storage, DG_FLUID3D_FORMAT_AUTO, NULL);
    if (!f) return;
    uint8_t *solid = (uint8_t *)calloc(CELLS, 1);
    for (int z = 0; z < N; z++)
        for (int y = 0; y < N; y++) solid[8 + N * (y + N * z)] = solid[9 + N * (y + N * z)] = 1;
    DGT_CHECK_OK(dg_fluid3d_set_obstacles(f, solid, NULL));
    float *faces = (float *)malloc(3 * CELLS * sizeof(float)), *d = (float *)malloc(CELLS * sizeof(float));
    float flux = 0.0f, right = 0.0f;
    for (int s = 0; s < 6; s++) {
        dg_fluid3d_splat_desc sp;
        memset(&sp, 0, sizeof sp);
        sp.position = dg_v3(4, 8, 8);
        sp.radius = 1.5f;
        sp.velocity = dg_v3(6, 0, 0);
        sp.density = 1.0f;
        DGT_CHECK_OK(dg_fluid3d_splat(f, &sp));
        DGT_CHECK_OK(dg_fluid3d_step(f, 0.1f));
    }
    DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_VELOCITY_FACES, faces, 3 * CELLS));
    DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_DENSITY, d, CELLS));
    for (int z = 0; z < N; z++)
        for (int y = 0; y < N; y++) {
            flux = fmaxf(flux, fabsf(faces[3 * (7 + N * (y + N * z))]));
            flux = fmaxf(flux, fabsf(faces[3 * (9 + N * (y + N * z))]));
            for (int x = 10; x < N; x++) right += d[x + N * (y + N * z)];
        }
    DGT_CHECK_MSG(flux == 0.0f, "GPU: flow through the wall %g", flux);
    DGT_CHECK_MSG(right == 0.0f, "GPU: smoke crossed the wall %g", right);
    free(solid);
    free(faces);
    free(d);
    dg_fluid3d_destroy(f);
}

/* 10x the CFL limit and huge forces on the GPU: finite and bounded. Half
 * floats saturate at 65504; the passes clamp to +-65000 so nothing
 * overflows to Inf. */
static void gpu_stability(dg_context *ctx, dg_fluid3d_storage storage, dg_fluid3d_format format, float speed) {
    dg_fluid3d_params p;
    memset(&p, 0, sizeof p);
    p.vorticity = 2.0f;
    p.buoyancy_temperature = 5.0f;
    p.advection = DG_FLUID3D_ADVECT_MACCORMACK;
    dg_fluid3d *f = make(ctx, DG_FLUID3D_ENGINE_GPU, storage, format, &p);
    if (!f) return;
    float *faces = f3t_random_faces(N, N, N, 9u, 0.5f);
    for (size_t i = 0; i < 3 * CELLS; i++) faces[i] *= 10.0f;
    float dt = 10.0f / f3t_max_abs(faces, 3 * CELLS);
    DGT_CHECK_OK(dg_fluid3d_write(f, DG_FLUID3D_VELOCITY_FACES, faces, 3 * CELLS));
    const int steps = 6;
    const float amount = 10.0f;
    for (int s = 0; s < steps; s++) {
        dg_fluid3d_splat_desc sp;
        memset(&sp, 0, sizeof sp);
        sp.position = dg_v3(8, 4, 8);
        sp.radius = 2.0f;
        sp.velocity = dg_v3(speed, speed, -speed);
        sp.density = amount;
        sp.temperature = amount;
        DGT_CHECK_OK(dg_fluid3d_splat(f, &sp));
        DGT_CHECK_OK(dg_fluid3d_step(f, dt));
    }
    DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_VELOCITY_FACES, faces, 3 * CELLS));
    bool finite = f3t_all_finite(faces, 3 * CELLS);
    float vmax = f3t_max_abs(faces, 3 * CELLS);
    float *d = (float *)malloc(CELLS * sizeof(float));
    DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_DENSITY, d, CELLS));
    finite = finite && f3t_all_finite(d, CELLS);
    float dmax = f3t_max_abs(d, CELLS);
    printf("GPU stability (splat speed %g, dt %.3f): max |u| %.3g, max density %.3g\n", speed, dt, vmax, dmax);
    DGT_CHECK_MSG(finite, "GPU: NaN or Inf at 10x CFL with huge forces");
    /* As on the CPU: scalars never exceed what the splats put in; velocity
     * within 10x the splat speed. */
    DGT_CHECK(dmax <= steps * amount * 1.001f);
    DGT_CHECK(vmax <= 10.0f * speed);
    free(d);
    free(faces);
    dg_fluid3d_destroy(f);
}

static void bad_input(dg_context *ctx) {
    const dg_caps *caps = dg_context_caps(ctx);
    dg_fluid3d *f = NULL;
    dg_fluid3d_desc d;
    memset(&d, 0, sizeof d);
    d.engine = DG_FLUID3D_ENGINE_GPU;
    d.width = d.height = d.depth = 8;
    if (!caps->texture_3d) {
        d.storage = DG_FLUID3D_STORAGE_TEXTURE_3D;
        DGT_CHECK_ERR(dg_fluid3d_create(ctx, &d, &f), DG_ERR_UNSUPPORTED);
        d.storage = DG_FLUID3D_STORAGE_AUTO;
    } else {
        /* One cell beyond the 3D texture size (with the border). */
        d.storage = DG_FLUID3D_STORAGE_TEXTURE_3D;
        d.width = caps->max_3d_texture_size - 1;
        d.height = d.depth = 2;
        DGT_CHECK_ERR(dg_fluid3d_create(ctx, &d, &f), DG_ERR_INVALID_ARGUMENT);
        d.width = d.height = d.depth = 8;
        d.storage = DG_FLUID3D_STORAGE_AUTO;
    }
    if (!caps->float_render) {
        d.format = DG_FLUID3D_FORMAT_FLOAT32;
        DGT_CHECK_ERR(dg_fluid3d_create(ctx, &d, &f), DG_ERR_UNSUPPORTED);
        d.format = DG_FLUID3D_FORMAT_AUTO;
    }
    /* An atlas tile wider than the 2D texture size. */
    d.storage = DG_FLUID3D_STORAGE_ATLAS;
    d.width = caps->max_texture_size - 1;
    d.height = d.depth = 2;
    DGT_CHECK_ERR(dg_fluid3d_create(ctx, &d, &f), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK(f == NULL);
    d.width = 0;
    d.height = d.depth = 8;
    d.width = -3;
    DGT_CHECK_ERR(dg_fluid3d_create(ctx, &d, &f), DG_ERR_INVALID_ARGUMENT);
    /* Still usable; GPU-engine calls reject bad values as the CPU engine does. */
    d.width = 8;
    d.storage = DG_FLUID3D_STORAGE_AUTO;
    DGT_CHECK_OK(dg_fluid3d_create(ctx, &d, &f));
    if (!f) return;
    DGT_CHECK(dg_fluid3d_get_engine(f) == DG_FLUID3D_ENGINE_GPU);
    DGT_CHECK_ERR(dg_fluid3d_step(f, NAN), DG_ERR_INVALID_ARGUMENT);
    float buf[512];
    DGT_CHECK_ERR(dg_fluid3d_read(f, DG_FLUID3D_DENSITY, buf, 100), DG_ERR_INVALID_ARGUMENT);
    dg_fluid3d_texture_info ti;
    DGT_CHECK_OK(dg_fluid3d_get_texture(f, DG_FLUID3D_DENSITY, &ti));
    DGT_CHECK(ti.gl_name != 0 && ti.channel == 0);
    DGT_CHECK_ERR(dg_fluid3d_get_texture(f, DG_FLUID3D_DIVERGENCE, &ti), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_OK(dg_fluid3d_step(f, 0.1f));
    DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_DENSITY, buf, 512));
    dg_fluid3d_destroy(f);
}

/* ES 1.1: the CPU engine serves the fixed backend; the GPU engine is refused. */
static void es1_path(dg_context *ctx) {
    dg_fluid3d_desc d;
    memset(&d, 0, sizeof d);
    d.width = d.height = d.depth = 8;
    d.engine = DG_FLUID3D_ENGINE_GPU;
    dg_fluid3d *f = NULL;
    DGT_CHECK_ERR(dg_fluid3d_create(ctx, &d, &f), DG_ERR_UNSUPPORTED);
    d.engine = DG_FLUID3D_ENGINE_AUTO;
    DGT_CHECK_OK(dg_fluid3d_create(ctx, &d, &f));
    if (!f) return;
    DGT_CHECK(dg_fluid3d_get_engine(f) == DG_FLUID3D_ENGINE_CPU);
    dg_fluid3d_splat_desc sp;
    memset(&sp, 0, sizeof sp);
    sp.position = dg_v3(4.5f, 4.5f, 4.5f); /* the centre of cell (4, 4, 4) */
    sp.radius = 1.5f;
    sp.density = 1.0f;
    DGT_CHECK_OK(dg_fluid3d_splat(f, &sp));
    DGT_CHECK_OK(dg_fluid3d_step(f, 0.1f));
    float dens[512];
    DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_DENSITY, dens, 512));
    DGT_CHECK_NEAR(dens[4 + 8 * (4 + 8 * 4)], 1.0f, 1e-6f);
    dg_fluid3d_destroy(f);
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    dg_context *ctx = dgt_context(64, 64);
    if (!ctx) return dgt_end();
    const char *profile = dgt_profile_name() ? dgt_profile_name() : "es3";
    if (!strcmp(profile, "es1")) {
        es1_path(ctx);
        dg_context_destroy(ctx);
        return dgt_end();
    }
    dg_mesh_data sphere;
    DGT_CHECK_OK(dg_mesh_data_sphere(2.5f, 16, 8, &sphere));
    scenario smoke;
    memset(&smoke, 0, sizeof smoke);
    smoke.name = "smoke";
    smoke.params.buoyancy_temperature = 3.0f;
    smoke.params.buoyancy_density = 0.5f;
    smoke.params.vorticity = 1.0f;
    /* Ignition at 0: a threshold inside the plume would make the burned
     * amount jump where the engines' rounding puts a cell on either side
     * (the threshold itself is tested on the CPU engine). */
    smoke.params.burn_rate = 1.0f;
    smoke.params.density_dissipation = 0.1f;
    smoke.steps = 8;
    scenario fire = smoke;
    fire.name = "maccormack+multigrid+obstacles";
    fire.params.advection = DG_FLUID3D_ADVECT_MACCORMACK;
    fire.params.pressure = DG_FLUID3D_PRESSURE_MULTIGRID;
    fire.params.gravity = dg_v3(0.0f, -1.0f, 0.0f);
    fire.params.open_faces = DG_FLUID3D_OPEN_POS_Y;
    fire.obstacles = true;
    fire.steps = 6;
    bool es3 = dg_context_caps(ctx)->es3;
    /* Tolerances, relative to each field's range after the run: float32
     * storage agrees with the CPU engine to rounding (measured <= 1.2e-6,
     * allowed 1e-4 for other GPUs' arithmetic); half-float storage (ES 2)
     * rounds every pass to 11 bits and the differences grow along the steps
     * (measured <= 1.1e-2, allowed 5e-2). */
    if (es3) {
        compare(ctx, DG_FLUID3D_STORAGE_TEXTURE_3D, DG_FLUID3D_FORMAT_FLOAT32, &smoke, 1e-4f, &sphere);
        compare(ctx, DG_FLUID3D_STORAGE_TEXTURE_3D, DG_FLUID3D_FORMAT_FLOAT32, &fire, 1e-4f, &sphere);
        compare(ctx, DG_FLUID3D_STORAGE_ATLAS, DG_FLUID3D_FORMAT_FLOAT32, &smoke, 1e-4f, &sphere);
        compare(ctx, DG_FLUID3D_STORAGE_ATLAS, DG_FLUID3D_FORMAT_FLOAT32, &fire, 1e-4f, &sphere);
        compare(ctx, DG_FLUID3D_STORAGE_TEXTURE_3D, DG_FLUID3D_FORMAT_HALF, &smoke, 5e-2f, &sphere);
        gpu_projection(ctx, DG_FLUID3D_STORAGE_TEXTURE_3D, 1e-4f);
        gpu_wall(ctx, DG_FLUID3D_STORAGE_TEXTURE_3D);
        gpu_stability(ctx, DG_FLUID3D_STORAGE_TEXTURE_3D, DG_FLUID3D_FORMAT_FLOAT32, 1e6f);
        gpu_stability(ctx, DG_FLUID3D_STORAGE_TEXTURE_3D, DG_FLUID3D_FORMAT_HALF, 1e6f);
    } else {
        compare(ctx, DG_FLUID3D_STORAGE_ATLAS, DG_FLUID3D_FORMAT_HALF, &smoke, 5e-2f, &sphere);
        compare(ctx, DG_FLUID3D_STORAGE_ATLAS, DG_FLUID3D_FORMAT_HALF, &fire, 5e-2f, &sphere);
        /* Half floats: the divergence floor is the storage's rounding. */
        gpu_projection(ctx, DG_FLUID3D_STORAGE_ATLAS, 1e-2f);
        gpu_wall(ctx, DG_FLUID3D_STORAGE_ATLAS);
        gpu_stability(ctx, DG_FLUID3D_STORAGE_ATLAS, DG_FLUID3D_FORMAT_HALF, 1e6f);
    }
    bad_input(ctx);
    dg_mesh_data_free(&sphere);
    dg_context_destroy(ctx);
    return dgt_end();
}
