/* fluid3d CPU engine: projection, solvers, stability, obstacles, moving
 * meshes, fire, threads, bad input. */
#include "f3test.h"

#include <stdio.h>

#define N 32
#define CELLS ((size_t)N * N * N)

static dg_fluid3d *make(int n, const dg_fluid3d_params *p, int threads) {
    dg_fluid3d_desc d;
    memset(&d, 0, sizeof d);
    d.width = d.height = d.depth = n;
    d.engine = DG_FLUID3D_ENGINE_CPU;
    d.threads = threads ? threads : 1;
    if (p) d.params = *p;
    dg_fluid3d *f = NULL;
    DGT_CHECK_OK(dg_fluid3d_create(NULL, &d, &f));
    return f;
}

/* Divergence after one projection of a fixed random field. dt is tiny so the
 * advection before the projection leaves the field as it is. */
static dg_fluid3d_divergence project_once(dg_fluid3d_pressure solver, int iterations, const float *faces,
                                          dg_fluid3d_divergence *before, int *work) {
    dg_fluid3d_params p;
    memset(&p, 0, sizeof p);
    p.pressure = solver;
    p.iterations = iterations;
    p.cold_start = true;
    dg_fluid3d *f = make(N, &p, 1);
    dg_fluid3d_divergence d = {0, 0};
    if (!f) return d;
    DGT_CHECK_OK(dg_fluid3d_write(f, DG_FLUID3D_VELOCITY_FACES, faces, 3 * CELLS));
    if (before) DGT_CHECK_OK(dg_fluid3d_measure_divergence(f, before));
    DGT_CHECK_OK(dg_fluid3d_step(f, 1e-6f));
    DGT_CHECK_OK(dg_fluid3d_measure_divergence(f, &d));
    dg_fluid3d_stats st;
    DGT_CHECK_OK(dg_fluid3d_get_stats(f, &st));
    if (work) *work = st.pressure_work;
    dg_fluid3d_destroy(f);
    return d;
}

static void test_projection(void) {
    float *faces = f3t_random_faces(N, N, N, 7u, 0.5f);
    dg_fluid3d_divergence d0;
    int its[] = {1, 5, 20, 80};
    float prev = 1e30f;
    for (int i = 0; i < 4; i++) {
        dg_fluid3d_divergence d = project_once(DG_FLUID3D_PRESSURE_JACOBI, its[i], faces, &d0, NULL);
        printf("jacobi %3d: rms %.3e max %.3e (before: rms %.3e max %.3e)\n", its[i], d.rms, d.max_abs, d0.rms, d0.max_abs);
        /* Each step up in iterations must lower the divergence. */
        DGT_CHECK_MSG(d.rms < prev, "jacobi %d iterations: rms %g not below %g", its[i], d.rms, prev);
        prev = d.rms;
    }
    /* Bound for the default 20 Jacobi sweeps from rest: rms at most 0.3 of
     * the start (measured 0.21; the smooth modes are what Jacobi is slow on). */
    dg_fluid3d_divergence dj = project_once(DG_FLUID3D_PRESSURE_JACOBI, 20, faces, NULL, NULL);
    DGT_CHECK_MSG(dj.rms <= 0.3f * d0.rms, "jacobi 20: rms %g > 0.3 * %g", dj.rms, d0.rms);
    /* Multigrid: each V-cycle cuts the divergence; 10 cycles reach the
     * float floor, max |div| <= 1e-4 of the start. */
    prev = 1e30f;
    for (int c = 1; c <= 10; c *= 2) {
        dg_fluid3d_divergence d = project_once(DG_FLUID3D_PRESSURE_MULTIGRID, c, faces, NULL, NULL);
        printf("multigrid %2d cycles: rms %.3e max %.3e\n", c, d.rms, d.max_abs);
        DGT_CHECK_MSG(d.rms < prev, "multigrid %d cycles: rms %g not below %g", c, d.rms, prev);
        prev = d.rms;
    }
    dg_fluid3d_divergence dm = project_once(DG_FLUID3D_PRESSURE_MULTIGRID, 10, faces, NULL, NULL);
    DGT_CHECK_MSG(dm.max_abs <= 1e-4f * d0.max_abs, "multigrid 10 cycles: max %g > 1e-4 * %g", dm.max_abs, d0.max_abs);

    /* Equal work: two V-cycles against as many Jacobi sweeps as they cost
     * (fine-grid sweep equivalents); multigrid must be 10x lower. */
    int work = 0;
    dg_fluid3d_divergence m2 = project_once(DG_FLUID3D_PRESSURE_MULTIGRID, 2, faces, NULL, &work);
    dg_fluid3d_divergence jw = project_once(DG_FLUID3D_PRESSURE_JACOBI, work, faces, NULL, NULL);
    printf("equal work %d: multigrid rms %.3e, jacobi rms %.3e\n", work, m2.rms, jw.rms);
    DGT_CHECK_MSG(m2.rms * 10.0f <= jw.rms, "multigrid %g not 10x below jacobi %g at %d sweeps of work", m2.rms, jw.rms,
                  work);
    free(faces);
}

/* Delta t at 10x the CFL limit and huge forces: nothing becomes NaN or Inf,
 * and the values stay within what was put in. */
static void test_stability(dg_fluid3d_advection adv) {
    const int n = 24;
    size_t cells = (size_t)n * n * n;
    dg_fluid3d_params p;
    memset(&p, 0, sizeof p);
    p.advection = adv;
    p.vorticity = 2.0f;
    p.buoyancy_temperature = 5.0f;
    p.buoyancy_density = 1.0f;
    p.gravity = dg_v3(0.0f, -3.0f, 0.0f);
    dg_fluid3d *f = make(n, &p, 1);
    if (!f) return;
    float *faces = f3t_random_faces(n, n, n, 11u, 0.5f);
    for (size_t i = 0; i < 3 * cells; i++) faces[i] *= 10.0f;
    float vmax0 = f3t_max_abs(faces, 3 * cells);
    DGT_CHECK_OK(dg_fluid3d_write(f, DG_FLUID3D_VELOCITY_FACES, faces, 3 * cells));
    const float dt = 10.0f / vmax0; /* 10x CFL: moves up to 10 cells per step */
    const float splat_speed = 1e6f, amount = 10.0f;
    const int steps = 25;
    float *buf = (float *)malloc(3 * cells * sizeof(float));
    bool finite = true;
    float vmax = 0.0f, dmax = 0.0f, dmin = 0.0f, tmax = 0.0f;
    for (int s = 0; s < steps; s++) {
        dg_fluid3d_splat_desc sp;
        memset(&sp, 0, sizeof sp);
        sp.position = dg_v3(12.0f + 4.0f * sinf((float)s), 6.0f, 12.0f);
        sp.radius = 2.5f;
        sp.velocity = dg_v3(splat_speed * cosf((float)s), splat_speed, -splat_speed);
        sp.density = amount;
        sp.temperature = amount;
        DGT_CHECK_OK(dg_fluid3d_splat(f, &sp));
        DGT_CHECK_OK(dg_fluid3d_step(f, dt));
        DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_VELOCITY_FACES, buf, 3 * cells));
        finite = finite && f3t_all_finite(buf, 3 * cells);
        float v = f3t_max_abs(buf, 3 * cells);
        vmax = v > vmax ? v : vmax;
        DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_DENSITY, buf, cells));
        finite = finite && f3t_all_finite(buf, cells);
        for (size_t i = 0; i < cells; i++) {
            dmax = buf[i] > dmax ? buf[i] : dmax;
            dmin = buf[i] < dmin ? buf[i] : dmin;
        }
        DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_TEMPERATURE, buf, cells));
        finite = finite && f3t_all_finite(buf, cells);
        float t = f3t_max_abs(buf, cells);
        tmax = t > tmax ? t : tmax;
        DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_PRESSURE, buf, cells));
        finite = finite && f3t_all_finite(buf, cells);
    }
    printf("stability %s: dt %.3f, max |u| %.3g, density [%.3g, %.3g], max T %.3g\n",
           adv == DG_FLUID3D_ADVECT_MACCORMACK ? "maccormack" : "semi-lagrangian", dt, vmax, dmin, dmax, tmax);
    DGT_CHECK_MSG(finite, "NaN or Inf after %d steps at 10x CFL with huge forces", steps);
    /* Advection interpolates (MacCormack is clamped to the interpolation's
     * neighbourhood) and never creates a new maximum; each step adds at most
     * `amount` at a cell, so steps * amount bounds the scalars. */
    DGT_CHECK_MSG(dmax <= steps * amount * 1.0001f && dmin >= 0.0f, "density [%g, %g] outside [0, %g]", dmin, dmax,
                  steps * amount);
    DGT_CHECK_MSG(tmax <= steps * amount * 1.0001f, "temperature %g above %g", tmax, steps * amount);
    /* Velocity: the splats add at most splat_speed per component per step; a
     * generous bound (10x that) catches any blow-up of the scheme. */
    DGT_CHECK_MSG(vmax <= 10.0f * splat_speed, "max |u| %g exploded (bound %g)", vmax, 10.0f * splat_speed);
    free(buf);
    free(faces);
    dg_fluid3d_destroy(f);
}

static size_t cell(int x, int y, int z, int n) { return (size_t)x + (size_t)n * ((size_t)y + (size_t)n * (size_t)z); }

/* A wall two cells thick across the box: smoke pushed at it stays on its
 * side and the faces of the wall carry no flow. A block moving at a known
 * velocity imposes it on its faces. */
static void test_obstacles(void) {
    uint8_t *solid = (uint8_t *)calloc(CELLS, 1);
    for (int z = 0; z < N; z++)
        for (int y = 0; y < N; y++) solid[cell(15, y, z, N)] = solid[cell(16, y, z, N)] = 1;
    dg_fluid3d_params p;
    memset(&p, 0, sizeof p);
    p.vorticity = 1.0f;
    dg_fluid3d *f = make(N, &p, 1);
    if (!f) return;
    DGT_CHECK_OK(dg_fluid3d_set_obstacles(f, solid, NULL));
    float *faces = (float *)malloc(3 * CELLS * sizeof(float));
    float *dens = (float *)malloc(CELLS * sizeof(float));
    float wall_flux = 0.0f, right_density = 0.0f, left_density = 0.0f;
    for (int s = 0; s < 40; s++) {
        dg_fluid3d_splat_desc sp;
        memset(&sp, 0, sizeof sp);
        sp.position = dg_v3(6.0f, 16.0f, 16.0f);
        sp.radius = 2.0f;
        sp.velocity = dg_v3(8.0f, 1.0f, 0.0f);
        sp.density = 1.0f;
        DGT_CHECK_OK(dg_fluid3d_splat(f, &sp));
        DGT_CHECK_OK(dg_fluid3d_step(f, 0.1f));
        DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_VELOCITY_FACES, faces, 3 * CELLS));
        DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_DENSITY, dens, CELLS));
        for (int z = 0; z < N; z++)
            for (int y = 0; y < N; y++) {
                /* +x faces of cells 14 and 16: the two faces of the wall. */
                wall_flux = fmaxf(wall_flux, fabsf(faces[3 * cell(14, y, z, N)]));
                wall_flux = fmaxf(wall_flux, fabsf(faces[3 * cell(16, y, z, N)]));
                for (int x = 17; x < N; x++) right_density += dens[cell(x, y, z, N)];
                for (int x = 0; x < 15; x++) left_density += dens[cell(x, y, z, N)];
            }
    }
    DGT_CHECK_MSG(wall_flux == 0.0f, "flow through the wall: |u| = %g on its faces", wall_flux);
    DGT_CHECK_MSG(right_density == 0.0f, "smoke crossed the wall: %g", right_density);
    DGT_CHECK_MSG(left_density > 0.0f, "no smoke at all on the source side");
    dg_fluid3d_destroy(f);

    /* A block of 6^3 cells moving at (3, -2, 1) cells/s. */
    memset(solid, 0, CELLS);
    float *vel = (float *)calloc(3 * CELLS, sizeof(float));
    for (int z = 12; z < 18; z++)
        for (int y = 12; y < 18; y++)
            for (int x = 12; x < 18; x++) {
                size_t e = cell(x, y, z, N);
                solid[e] = 1;
                vel[3 * e] = 3.0f;
                vel[3 * e + 1] = -2.0f;
                vel[3 * e + 2] = 1.0f;
            }
    f = make(N, NULL, 1);
    DGT_CHECK_OK(dg_fluid3d_set_obstacles(f, solid, vel));
    DGT_CHECK_OK(dg_fluid3d_step(f, 0.05f));
    DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_VELOCITY_FACES, faces, 3 * CELLS));
    float err = 0.0f;
    for (int a = 12; a < 18; a++)
        for (int b = 12; b < 18; b++) {
            /* Faces on the block's sides: the -x side is the +x face of cell 11. */
            err = fmaxf(err, fabsf(faces[3 * cell(11, a, b, N)] - 3.0f));
            err = fmaxf(err, fabsf(faces[3 * cell(17, a, b, N)] - 3.0f));
            err = fmaxf(err, fabsf(faces[3 * cell(a, 11, b, N) + 1] + 2.0f));
            err = fmaxf(err, fabsf(faces[3 * cell(a, 17, b, N) + 1] + 2.0f));
            err = fmaxf(err, fabsf(faces[3 * cell(a, b, 11, N) + 2] - 1.0f));
            err = fmaxf(err, fabsf(faces[3 * cell(a, b, 17, N) + 2] - 1.0f));
        }
    DGT_CHECK_MSG(err == 0.0f, "moving block: its faces differ from its velocity by %g", err);
    float obst[CELLS];
    DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_OBSTACLE, obst, CELLS));
    DGT_CHECK_NEAR(f3t_sum(obst, CELLS), 216.0, 0.0);
    dg_fluid3d_destroy(f);
    free(vel);
    free(solid);
    free(faces);
    free(dens);
}

static dg_mat4 translate(float x, float y, float z) { return dg_mat4_translate(dg_v3(x, y, z)); }

/* Voxelised moving meshes: a translated cube, a rotating cube, a stopped
 * cube, a sphere's volume and an open model. */
static void test_mesh(void) {
    dg_mesh_data cube;
    DGT_CHECK_OK(dg_mesh_data_cube(8.0f, &cube));
    float *obst = (float *)malloc(CELLS * sizeof(float));
    float *faces = (float *)malloc(3 * CELLS * sizeof(float));
    float *vel = (float *)malloc(3 * CELLS * sizeof(float));

    /* Translation by (1.5, -0.5, 0.25) cells in dt = 0.1 s. */
    dg_fluid3d *f = make(N, NULL, 1);
    const float dt = 0.1f;
    DGT_CHECK_OK(dg_fluid3d_inject_mesh(f, &cube, translate(14.5f, 16.5f, 15.75f), translate(16, 16, 16), dt));
    DGT_CHECK_OK(dg_fluid3d_step(f, dt));
    DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_OBSTACLE, obst, CELLS));
    /* The cube [12, 20]^3 holds exactly 8^3 cell centres. */
    DGT_CHECK_NEAR(f3t_sum(obst, CELLS), 512.0, 0.0);
    DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_VELOCITY_FACES, faces, 3 * CELLS));
    float err = 0.0f;
    for (int a = 12; a < 20; a++)
        for (int b = 12; b < 20; b++) {
            /* Faces between fluid and the cube take its velocity (15, -5, 2.5) (+-5 %). */
            err = fmaxf(err, fabsf(faces[3 * cell(19, a, b, N)] - 15.0f) / 15.0f);
            err = fmaxf(err, fabsf(faces[3 * cell(a, 11, b, N) + 1] + 5.0f) / 5.0f);
            err = fmaxf(err, fabsf(faces[3 * cell(a, b, 19, N) + 2] - 2.5f) / 2.5f);
        }
    DGT_CHECK_MSG(err <= 0.05f, "translated cube: relative velocity error %g > 5%%", err);
    /* The fluid ahead is pushed along +x. */
    DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_VELOCITY, vel, 3 * CELLS));
    double ahead = 0.0;
    for (int z = 13; z < 19; z++)
        for (int y = 13; y < 19; y++) ahead += vel[3 * cell(21, y, z, N)];
    ahead /= 36.0;
    printf("translated cube: mean u ahead %.3f cells/s (cube 15)\n", ahead);
    DGT_CHECK_MSG(ahead > 3.0, "fluid ahead of the cube moves at %g, expected clearly forward", ahead);
    /* Stopped: prev == current injects a resting obstacle. */
    DGT_CHECK_OK(dg_fluid3d_clear(f));
    DGT_CHECK_OK(dg_fluid3d_inject_mesh(f, &cube, translate(16, 16, 16), translate(16, 16, 16), dt));
    DGT_CHECK_OK(dg_fluid3d_step(f, dt));
    DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_VELOCITY_FACES, faces, 3 * CELLS));
    DGT_CHECK_MSG(f3t_max_abs(faces, 3 * CELLS) < 1e-6f, "stopped cube still pushes: %g", f3t_max_abs(faces, 3 * CELLS));
    /* Not injected again: the next step has no obstacle. */
    DGT_CHECK_OK(dg_fluid3d_step(f, dt));
    DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_OBSTACLE, obst, CELLS));
    DGT_CHECK_NEAR(f3t_sum(obst, CELLS), 0.0, 0.0);
    dg_fluid3d_destroy(f);

    /* Rotation about +z through the centre at omega = 2 rad/s over a short
     * dt: each solid cell moves with omega x r (within 2 % of omega |r|, the
     * chord of the small turn), and the fluid around turns the same way. */
    f = make(N, NULL, 1);
    const float omega = 2.0f, rdt = 0.01f;
    dg_mat4 cur = dg_mat4_mul(translate(16, 16, 16), dg_mat4_rotate(dg_v3(0, 0, 1), 0.3f));
    dg_mat4 prev = dg_mat4_mul(translate(16, 16, 16), dg_mat4_rotate(dg_v3(0, 0, 1), 0.3f - omega * rdt));
    DGT_CHECK_OK(dg_fluid3d_inject_mesh(f, &cube, prev, cur, rdt));
    DGT_CHECK_OK(dg_fluid3d_step(f, rdt));
    DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_OBSTACLE, obst, CELLS));
    DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_VELOCITY_FACES, faces, 3 * CELLS));
    double solid_count = f3t_sum(obst, CELLS);
    /* Between the cube's volume and the volume of the cube grown by one cell diagonal. */
    DGT_CHECK_MSG(solid_count >= 0.97 * 512.0 && solid_count <= pow(8.0 + 1.732, 3.0),
                  "rotated cube: %g cells, expected 512 to %g", solid_count, pow(8.0 + 1.732, 3.0));
    float rerr = 0.0f;
    for (int z = 1; z < N - 1; z++)
        for (int y = 1; y < N - 1; y++)
            for (int x = 1; x < N - 1; x++) {
                size_t e = cell(x, y, z, N);
                if (obst[e] == 0.0f || obst[cell(x + 1, y, z, N)] == 0.0f || obst[cell(x, y + 1, z, N)] == 0.0f) continue;
                /* Face between two solid cells: the velocity of the cell above it. */
                float rx = (float)x + 1.0f - 16.0f, ry = (float)y + 0.5f - 16.0f;
                float ux = faces[3 * e], uy = faces[3 * e + 1];
                /* +x face of cell e belongs to cell x+1 (centre x+1.5): u = -omega * ry. */
                float ex = -omega * ry, ey = omega * ((float)x + 0.5f - 16.0f);
                (void)rx;
                float scale = omega * sqrtf(2.0f) * 4.5f;
                rerr = fmaxf(rerr, fabsf(ux - ex) / scale);
                rerr = fmaxf(rerr, fabsf(uy - ey) / scale);
            }
    printf("rotating cube: %g solid cells, max velocity error %.4f of omega*r\n", solid_count, rerr);
    DGT_CHECK_MSG(rerr <= 0.02f, "rotating cube: velocity error %g > 2%%", rerr);
    /* The fluid is set turning the same way: positive angular momentum about +z. */
    DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_VELOCITY, vel, 3 * CELLS));
    double lz = 0.0;
    for (int z = 0; z < N; z++)
        for (int y = 0; y < N; y++)
            for (int x = 0; x < N; x++) {
                size_t e = cell(x, y, z, N);
                if (obst[e] != 0.0f) continue;
                lz += (x + 0.5 - 16.0) * vel[3 * e + 1] - (y + 0.5 - 16.0) * vel[3 * e];
            }
    printf("rotating cube: angular momentum of the fluid %.3f\n", lz);
    DGT_CHECK_MSG(lz > 0.0, "fluid around a counter-clockwise cube turns clockwise (L_z %g)", lz);
    dg_fluid3d_destroy(f);

    /* A sphere of radius 8 holds 4/3 pi 8^3 = 2145 cell centres; with the
     * conservative shell it covers at most the sphere of radius 8 + sqrt(3)/2. */
    dg_mesh_data sphere;
    DGT_CHECK_OK(dg_mesh_data_sphere(8.0f, 48, 24, &sphere));
    f = make(N, NULL, 1);
    DGT_CHECK_OK(dg_fluid3d_inject_mesh(f, &sphere, translate(16.2f, 15.9f, 16.1f), translate(16.2f, 15.9f, 16.1f), 0.1f));
    DGT_CHECK_OK(dg_fluid3d_step(f, 0.1f));
    DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_OBSTACLE, obst, CELLS));
    double vol = f3t_sum(obst, CELLS), expect = 4.0 / 3.0 * 3.14159265 * 512.0;
    double grown = 4.0 / 3.0 * 3.14159265 * pow(8.866, 3.0);
    printf("sphere: %g cells, expected %.0f to %.0f\n", vol, expect, grown);
    /* 0.98: the 48x24 polygon is a little inside the sphere. */
    DGT_CHECK_MSG(vol >= 0.98 * expect && vol <= grown, "sphere volume %g, expected %g to %g", vol, expect, grown);
    dg_fluid3d_destroy(f);
    dg_mesh_data_free(&sphere);

    /* An open model (Suzanne has holes): solid cells stay within its bounds,
     * so no parity ray runs off across the grid. */
    const char *path = dgt_asset_path("models/suzanne.obj");
    dg_mesh_data monkey;
    memset(&monkey, 0, sizeof monkey);
    dg_model_load_desc ld;
    memset(&ld, 0, sizeof ld);
    ld.center_and_scale = true;
    if (dg_model_loading_available() && dg_model_load(path, &ld, &monkey) == DG_OK) {
        f = make(N, NULL, 1);
        dg_mat4 m = dg_mat4_mul(translate(16, 16, 16), dg_mat4_scale(dg_v3(10, 10, 10)));
        DGT_CHECK_OK(dg_fluid3d_inject_mesh(f, &monkey, m, m, 0.1f));
        DGT_CHECK_OK(dg_fluid3d_step(f, 0.1f));
        DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_OBSTACLE, obst, CELLS));
        dg_vec3 lo, hi;
        DGT_CHECK_OK(dg_mesh_data_bounds(&monkey, &lo, &hi));
        int outside = 0;
        double count = 0;
        for (int z = 0; z < N; z++)
            for (int y = 0; y < N; y++)
                for (int x = 0; x < N; x++) {
                    if (obst[cell(x, y, z, N)] == 0.0f) continue;
                    count++;
                    float cx = (x + 0.5f - 16.0f) / 10.0f, cy = (y + 0.5f - 16.0f) / 10.0f, cz = (z + 0.5f - 16.0f) / 10.0f;
                    float m1 = 0.1f; /* one cell */
                    if (cx < lo.x - m1 || cx > hi.x + m1 || cy < lo.y - m1 || cy > hi.y + m1 || cz < lo.z - m1 || cz > hi.z + m1)
                        outside++;
                }
        printf("suzanne: %g solid cells, %d outside its bounds\n", count, outside);
        DGT_CHECK(count > 500);
        DGT_CHECK(outside == 0);
        dg_fluid3d_destroy(f);
        dg_mesh_data_free(&monkey);
    } else {
        printf("suzanne: model not available (%s), open-mesh check done on an open box instead\n", path);
        /* Drop the cube's top face (two triangles): an open box. */
        dg_mesh_data open;
        DGT_CHECK_OK(dg_mesh_data_copy(&cube, &open));
        open.index_count -= 6;
        f = make(N, NULL, 1);
        DGT_CHECK_OK(dg_fluid3d_inject_mesh(f, &open, translate(16, 16, 16), translate(16, 16, 16), 0.1f));
        DGT_CHECK_OK(dg_fluid3d_step(f, 0.1f));
        DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_OBSTACLE, obst, CELLS));
        double c = f3t_sum(obst, CELLS);
        DGT_CHECK_MSG(c >= 400 && c <= 600, "open box: %g cells", c);
        dg_fluid3d_destroy(f);
        dg_mesh_data_free(&open);
    }
    dg_mesh_data_free(&cube);
    free(obst);
    free(faces);
    free(vel);
}

/* Fire in still air (no forces): every unit of fuel burned becomes exactly
 * burn_heat of temperature and burn_smoke of smoke; fuel below the ignition
 * temperature does not burn. Dissipation divides by (1 + rate dt) per step. */
static void test_fire(void) {
    const int n = 16;
    size_t cells = (size_t)n * n * n;
    dg_fluid3d_params p;
    memset(&p, 0, sizeof p);
    p.burn_rate = 2.0f;
    p.ignition_temperature = 0.3f;
    p.burn_heat = 3.0f;
    p.burn_smoke = 0.5f;
    dg_fluid3d *f = make(n, &p, 1);
    if (!f) return;
    dg_fluid3d_splat_desc sp;
    memset(&sp, 0, sizeof sp);
    sp.position = dg_v3(5, 8, 8);
    sp.radius = 2.0f;
    sp.fuel = 1.0f;
    sp.temperature = 1.0f;
    DGT_CHECK_OK(dg_fluid3d_splat(f, &sp));
    sp.position = dg_v3(12.5f, 8, 8);
    sp.temperature = 0.0f; /* cold fuel far away */
    DGT_CHECK_OK(dg_fluid3d_splat(f, &sp));
    DGT_CHECK_OK(dg_fluid3d_step(f, 1e-6f)); /* apply the splats */
    float *fu0 = (float *)malloc(cells * sizeof(float)), *t0 = (float *)malloc(cells * sizeof(float));
    float *fu = (float *)malloc(cells * sizeof(float)), *t = (float *)malloc(cells * sizeof(float));
    float *d = (float *)malloc(cells * sizeof(float));
    DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_FUEL, fu0, cells));
    DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_TEMPERATURE, t0, cells));
    for (int s = 0; s < 20; s++) DGT_CHECK_OK(dg_fluid3d_step(f, 0.05f));
    DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_FUEL, fu, cells));
    DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_TEMPERATURE, t, cells));
    DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_DENSITY, d, cells));
    double burned = 0.0, heat = 0.0, smoke = 0.0, cold_change = 0.0;
    for (int z = 0; z < n; z++)
        for (int y = 0; y < n; y++)
            for (int x = 0; x < n; x++) {
                size_t e = cell(x, y, z, n);
                if (x < 9) {
                    burned += fu0[e] - fu[e];
                    heat += t[e] - t0[e];
                    smoke += d[e];
                } else {
                    cold_change += fabs(fu[e] - fu0[e]);
                }
            }
    printf("fire: burned %.4f, heat %.4f (x3), smoke %.4f (x0.5)\n", burned, heat, smoke);
    DGT_CHECK(burned > 0.5);
    DGT_CHECK_NEAR(heat, 3.0 * burned, 1e-3 * burned);
    DGT_CHECK_NEAR(smoke, 0.5 * burned, 1e-3 * burned);
    DGT_CHECK_NEAR(cold_change, 0.0, 1e-6);
    /* The rate: a burning cell loses at most burn_rate * dt per step. */
    DGT_CHECK(fu0[cell(5, 8, 8, n)] - fu[cell(5, 8, 8, n)] <= 2.0f * 0.05f * 20 + 1e-5f);
    dg_fluid3d_destroy(f);

    /* Dissipation: 10 steps of dt 0.1 at rate 0.5 multiply by 1.05^-10. */
    memset(&p, 0, sizeof p);
    p.density_dissipation = 0.5f;
    f = make(n, &p, 1);
    for (size_t i = 0; i < cells; i++) d[i] = 1.0f + (float)(i % 7);
    DGT_CHECK_OK(dg_fluid3d_write(f, DG_FLUID3D_DENSITY, d, cells));
    for (int s = 0; s < 10; s++) DGT_CHECK_OK(dg_fluid3d_step(f, 0.1f));
    DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_DENSITY, t, cells));
    double k = pow(1.0 / 1.05, 10.0);
    float derr = 0.0f;
    for (size_t i = 0; i < cells; i++) derr = fmaxf(derr, fabsf(t[i] - d[i] * (float)k) / d[i]);
    DGT_CHECK_MSG(derr < 1e-5f, "dissipation off by %g (relative)", derr);
    dg_fluid3d_destroy(f);
    free(fu0);
    free(t0);
    free(fu);
    free(t);
    free(d);
}

/* Heat rises: the temperature centroid moves up, not sideways. */
static void test_buoyancy(void) {
    const int n = 16;
    size_t cells = (size_t)n * n * n;
    dg_fluid3d_params p;
    memset(&p, 0, sizeof p);
    p.buoyancy_temperature = 20.0f;
    dg_fluid3d *f = make(n, &p, 1);
    if (!f) return;
    dg_fluid3d_splat_desc sp;
    memset(&sp, 0, sizeof sp);
    sp.position = dg_v3(8, 4, 8);
    sp.radius = 2.0f;
    sp.temperature = 1.0f;
    DGT_CHECK_OK(dg_fluid3d_splat(f, &sp));
    float *t = (float *)malloc(cells * sizeof(float));
    double cy[2] = {0, 0}, cx[2] = {0, 0};
    for (int phase = 0; phase < 2; phase++) {
        DGT_CHECK_OK(dg_fluid3d_step(f, 0.05f));
        if (phase == 1)
            for (int s = 0; s < 19; s++) DGT_CHECK_OK(dg_fluid3d_step(f, 0.05f));
        DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_TEMPERATURE, t, cells));
        double w = 0.0;
        for (int z = 0; z < n; z++)
            for (int y = 0; y < n; y++)
                for (int x = 0; x < n; x++) {
                    float v = t[cell(x, y, z, n)];
                    w += v;
                    cy[phase] += v * (y + 0.5);
                    cx[phase] += v * (x + 0.5);
                }
        cy[phase] /= w;
        cx[phase] /= w;
    }
    printf("buoyancy: centroid y %.3f -> %.3f, x %.3f -> %.3f\n", cy[0], cy[1], cx[0], cx[1]);
    DGT_CHECK_MSG(cy[1] - cy[0] > 1.0, "hot blob rose only %g cells", cy[1] - cy[0]);
    DGT_CHECK_NEAR(cx[1], cx[0], 0.05);
    free(t);
    dg_fluid3d_destroy(f);
}

/* A blob carried by a uniform flow through open ends: both schemes move it
 * by u t; MacCormack keeps the peak better and never overshoots. */
static void test_maccormack(void) {
    const int n = 24;
    size_t cells = (size_t)n * n * n;
    float *vel = (float *)malloc(3 * cells * sizeof(float));
    float *d = (float *)malloc(cells * sizeof(float));
    float peak[2], centre[2], peak0 = 0.0f;
    for (int scheme = 0; scheme < 2; scheme++) {
        dg_fluid3d_params p;
        memset(&p, 0, sizeof p);
        p.advection = scheme ? DG_FLUID3D_ADVECT_MACCORMACK : DG_FLUID3D_ADVECT_SEMI_LAGRANGIAN;
        p.open_faces = DG_FLUID3D_OPEN_NEG_X | DG_FLUID3D_OPEN_POS_X;
        dg_fluid3d *f = make(n, &p, 1);
        if (!f) return;
        for (size_t i = 0; i < cells; i++) {
            vel[3 * i] = 4.0f;
            vel[3 * i + 1] = vel[3 * i + 2] = 0.0f;
        }
        DGT_CHECK_OK(dg_fluid3d_write(f, DG_FLUID3D_VELOCITY, vel, 3 * cells));
        for (int z = 0; z < n; z++)
            for (int y = 0; y < n; y++)
                for (int x = 0; x < n; x++) {
                    float dx = x + 0.5f - 7.0f, dy = y + 0.5f - 12.0f, dz = z + 0.5f - 12.0f;
                    d[cell(x, y, z, n)] = expf(-(dx * dx + dy * dy + dz * dz) / 4.0f);
                }
        peak0 = f3t_max_abs(d, cells);
        DGT_CHECK_OK(dg_fluid3d_write(f, DG_FLUID3D_DENSITY, d, cells));
        for (int s = 0; s < 15; s++) DGT_CHECK_OK(dg_fluid3d_step(f, 0.1f)); /* 6 cells at CFL 0.4 */
        DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_DENSITY, d, cells));
        double w = 0.0, cx = 0.0;
        for (int z = 0; z < n; z++)
            for (int y = 0; y < n; y++)
                for (int x = 0; x < n; x++) {
                    w += d[cell(x, y, z, n)];
                    cx += d[cell(x, y, z, n)] * (x + 0.5);
                }
        peak[scheme] = f3t_max_abs(d, cells);
        centre[scheme] = (float)(cx / w);
        dg_fluid3d_destroy(f);
    }
    printf("advection: peak %.3f -> semi-Lagrangian %.3f, MacCormack %.3f; centre 7 -> %.3f, %.3f\n", peak0, peak[0],
           peak[1], centre[0], centre[1]);
    DGT_CHECK_NEAR(centre[0], 13.0, 0.05);
    /* The clamp shaves the leading side of the peak a little: the blob lags
     * by 0.24 cells after 15 steps, as a 1D model of the same scheme does. */
    DGT_CHECK_NEAR(centre[1], 13.0, 0.4);
    DGT_CHECK_MSG(peak[1] > 1.3f * peak[0], "MacCormack peak %g not clearly above semi-Lagrangian %g", peak[1], peak[0]);
    DGT_CHECK(peak[1] <= peak0 * 1.0001f);
    free(vel);
    free(d);
}

/* Two threads compute the same numbers as one (bit for bit: the work is
 * split by slices and no sum depends on the split). */
static void test_threads(void) {
    const int n = 24;
    size_t cells = (size_t)n * n * n;
    float *out[2];
    for (int t = 0; t < 2; t++) {
        dg_fluid3d_params p;
        memset(&p, 0, sizeof p);
        p.advection = DG_FLUID3D_ADVECT_MACCORMACK;
        p.pressure = t ? DG_FLUID3D_PRESSURE_MULTIGRID : DG_FLUID3D_PRESSURE_MULTIGRID;
        p.vorticity = 1.0f;
        p.buoyancy_temperature = 4.0f;
        dg_fluid3d *f = make(n, &p, t + 1);
        if (!f) return;
        dg_fluid3d_info info;
        DGT_CHECK_OK(dg_fluid3d_get_info(f, &info));
        DGT_CHECK(info.threads == t + 1);
        for (int s = 0; s < 8; s++) {
            dg_fluid3d_splat_desc sp;
            memset(&sp, 0, sizeof sp);
            sp.position = dg_v3(12, 4, 12);
            sp.radius = 2.0f;
            sp.temperature = 1.0f;
            sp.density = 1.0f;
            sp.velocity = dg_v3(3, 0, 1);
            DGT_CHECK_OK(dg_fluid3d_splat(f, &sp));
            DGT_CHECK_OK(dg_fluid3d_step(f, 0.1f));
        }
        out[t] = (float *)malloc(4 * cells * sizeof(float));
        DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_DENSITY, out[t], cells));
        DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_VELOCITY, out[t] + cells, 3 * cells));
        dg_fluid3d_destroy(f);
    }
    DGT_CHECK(memcmp(out[0], out[1], 4 * cells * sizeof(float)) == 0);
    free(out[0]);
    free(out[1]);
}

/* Adaptive solves stop at the divergence target. */
static void test_adaptive(void) {
    float *faces = f3t_random_faces(N, N, N, 3u, 0.2f);
    for (int mg = 0; mg < 2; mg++) {
        dg_fluid3d_params p;
        memset(&p, 0, sizeof p);
        p.pressure = mg ? DG_FLUID3D_PRESSURE_MULTIGRID : DG_FLUID3D_PRESSURE_JACOBI;
        p.adaptive = DG_FLUID3D_ADAPTIVE_DIVERGENCE;
        p.divergence_target = mg ? 1e-4f : 2e-2f;
        p.iterations = mg ? 50 : 20000;
        dg_fluid3d *f = make(N, &p, 1);
        DGT_CHECK_OK(dg_fluid3d_write(f, DG_FLUID3D_VELOCITY_FACES, faces, 3 * CELLS));
        DGT_CHECK_OK(dg_fluid3d_step(f, 1e-6f));
        dg_fluid3d_divergence d;
        dg_fluid3d_stats st;
        DGT_CHECK_OK(dg_fluid3d_measure_divergence(f, &d));
        DGT_CHECK_OK(dg_fluid3d_get_stats(f, &st));
        printf("adaptive %s: %d iterations, max |div| %.3g (target %.3g)\n", mg ? "multigrid" : "jacobi", st.iterations,
               d.max_abs, p.divergence_target);
        DGT_CHECK(d.max_abs <= p.divergence_target * 1.01f);
        DGT_CHECK(st.iterations < p.iterations);
        dg_fluid3d_destroy(f);
    }
    free(faces);
}

/* Open faces: a blob carried up by a uniform flow through an open floor and
 * ceiling leaves the box; in a closed box the walls stop the same flow (the
 * projection removes it) and the smoke stays. */
static void test_open_faces(void) {
    const int n = 16;
    size_t cells = (size_t)n * n * n;
    float *vel = (float *)malloc(3 * cells * sizeof(float)), *d = (float *)malloc(cells * sizeof(float));
    double left[2];
    for (int open = 0; open < 2; open++) {
        dg_fluid3d_params p;
        memset(&p, 0, sizeof p);
        p.open_faces = open ? DG_FLUID3D_OPEN_NEG_Y | DG_FLUID3D_OPEN_POS_Y : 0;
        /* A converged projection: a partly projected flow still squeezes
         * smoke against the walls, where semi-Lagrangian advection loses it. */
        p.pressure = DG_FLUID3D_PRESSURE_MULTIGRID;
        p.iterations = 6;
        dg_fluid3d *f = make(n, &p, 1);
        if (!f) return;
        for (size_t i = 0; i < cells; i++) {
            vel[3 * i] = vel[3 * i + 2] = 0.0f;
            vel[3 * i + 1] = 5.0f;
        }
        DGT_CHECK_OK(dg_fluid3d_write(f, DG_FLUID3D_VELOCITY, vel, 3 * cells));
        dg_fluid3d_splat_desc sp;
        memset(&sp, 0, sizeof sp);
        sp.position = dg_v3(8, 8, 8);
        sp.radius = 2.0f;
        sp.density = 1.0f;
        DGT_CHECK_OK(dg_fluid3d_splat(f, &sp));
        DGT_CHECK_OK(dg_fluid3d_step(f, 1e-6f));
        DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_DENSITY, d, cells));
        double before = f3t_sum(d, cells);
        for (int s = 0; s < 30; s++) DGT_CHECK_OK(dg_fluid3d_step(f, 0.1f)); /* 15 cells at 5 cells/s */
        DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_DENSITY, d, cells));
        left[open] = f3t_sum(d, cells) / before;
        dg_fluid3d_destroy(f);
    }
    printf("open faces: smoke left in the box %.3f closed, %.3f open at floor and ceiling\n", left[0], left[1]);
    /* Closed: semi-Lagrangian advection in a still box keeps the mass within 1 %. */
    DGT_CHECK_NEAR(left[0], 1.0, 0.01);
    /* Open: the blob (radius 2, 3 cells of reach) rose 15 cells past an
     * open ceiling 8 cells away: less than 5 % stays. */
    DGT_CHECK_MSG(left[1] < 0.05, "open ceiling: %g of the smoke still in the box", left[1]);
    free(vel);
    free(d);
}

static void test_bad_input(void) {
    dg_fluid3d *f = NULL;
    dg_fluid3d_desc d;
    memset(&d, 0, sizeof d);
    DGT_CHECK_ERR(dg_fluid3d_create(NULL, &d, NULL), DG_ERR_INVALID_ARGUMENT);
    d.width = -4;
    DGT_CHECK_ERR(dg_fluid3d_create(NULL, &d, &f), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK(f == NULL);
    d.width = 1;
    DGT_CHECK_ERR(dg_fluid3d_create(NULL, &d, &f), DG_ERR_INVALID_ARGUMENT);
    d.width = DG_FLUID3D_MAX_SIZE + 1;
    DGT_CHECK_ERR(dg_fluid3d_create(NULL, &d, &f), DG_ERR_INVALID_ARGUMENT);
    d.width = d.height = d.depth = 1000; /* 10^9 cells */
    DGT_CHECK_ERR(dg_fluid3d_create(NULL, &d, &f), DG_ERR_INVALID_ARGUMENT);
    memset(&d, 0, sizeof d);
    d.engine = DG_FLUID3D_ENGINE_GPU; /* without a context */
    DGT_CHECK_ERR(dg_fluid3d_create(NULL, &d, &f), DG_ERR_INVALID_ARGUMENT);
    d.engine = (dg_fluid3d_engine)7;
    DGT_CHECK_ERR(dg_fluid3d_create(NULL, &d, &f), DG_ERR_INVALID_ARGUMENT);
    memset(&d, 0, sizeof d);
    d.threads = 17;
    DGT_CHECK_ERR(dg_fluid3d_create(NULL, &d, &f), DG_ERR_INVALID_ARGUMENT);
    memset(&d, 0, sizeof d);
    d.params.iterations = -1;
    DGT_CHECK_ERR(dg_fluid3d_create(NULL, &d, &f), DG_ERR_INVALID_ARGUMENT);
    d.params.iterations = 0;
    d.params.vorticity = NAN;
    DGT_CHECK_ERR(dg_fluid3d_create(NULL, &d, &f), DG_ERR_INVALID_ARGUMENT);
    d.params.vorticity = 0.0f;
    d.params.density_dissipation = -1.0f;
    DGT_CHECK_ERR(dg_fluid3d_create(NULL, &d, &f), DG_ERR_INVALID_ARGUMENT);
    d.params.density_dissipation = 0.0f;
    d.params.open_faces = 0x40;
    DGT_CHECK_ERR(dg_fluid3d_create(NULL, &d, &f), DG_ERR_INVALID_ARGUMENT);

    /* Still usable after the errors. */
    memset(&d, 0, sizeof d);
    d.width = d.height = d.depth = 8;
    DGT_CHECK_OK(dg_fluid3d_create(NULL, &d, &f));
    if (!f) return;
    DGT_CHECK(dg_fluid3d_get_engine(f) == DG_FLUID3D_ENGINE_CPU);
    DGT_CHECK_ERR(dg_fluid3d_step(NULL, 0.1f), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_fluid3d_step(f, NAN), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_fluid3d_step(f, INFINITY), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_fluid3d_step(f, -0.1f), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_fluid3d_step(f, 0.0f), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_fluid3d_set_params(f, NULL), DG_ERR_INVALID_ARGUMENT);
    dg_fluid3d_params p;
    memset(&p, 0, sizeof p);
    p.pressure = (dg_fluid3d_pressure)5;
    DGT_CHECK_ERR(dg_fluid3d_set_params(f, &p), DG_ERR_INVALID_ARGUMENT);
    p.pressure = DG_FLUID3D_PRESSURE_JACOBI;
    p.gravity.y = INFINITY;
    DGT_CHECK_ERR(dg_fluid3d_set_params(f, &p), DG_ERR_INVALID_ARGUMENT);
    dg_fluid3d_splat_desc sp;
    memset(&sp, 0, sizeof sp);
    DGT_CHECK_ERR(dg_fluid3d_splat(f, NULL), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_fluid3d_splat(f, &sp), DG_ERR_INVALID_ARGUMENT); /* radius 0 */
    sp.radius = 1.0f;
    sp.density = NAN;
    DGT_CHECK_ERR(dg_fluid3d_splat(f, &sp), DG_ERR_INVALID_ARGUMENT);
    sp.density = 1.0f;
    for (int i = 0; i < DG_FLUID3D_MAX_SPLATS; i++) DGT_CHECK_OK(dg_fluid3d_splat(f, &sp));
    DGT_CHECK_ERR(dg_fluid3d_splat(f, &sp), DG_ERR_STATE);
    DGT_CHECK_OK(dg_fluid3d_step(f, 0.1f));
    DGT_CHECK_OK(dg_fluid3d_splat(f, &sp));
    float buf[3 * 512];
    DGT_CHECK_ERR(dg_fluid3d_read(f, DG_FLUID3D_DENSITY, NULL, 512), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_fluid3d_read(f, DG_FLUID3D_DENSITY, buf, 511), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_fluid3d_read(f, DG_FLUID3D_VELOCITY, buf, 512), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_fluid3d_read(f, DG_FLUID3D_FIELD_COUNT, buf, 512), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_fluid3d_write(f, DG_FLUID3D_DIVERGENCE, buf, 512), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_fluid3d_write(f, DG_FLUID3D_OBSTACLE, buf, 512), DG_ERR_INVALID_ARGUMENT);
    for (int i = 0; i < 512; i++) buf[i] = 0.0f;
    buf[100] = NAN;
    DGT_CHECK_ERR(dg_fluid3d_write(f, DG_FLUID3D_DENSITY, buf, 512), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_fluid3d_measure_divergence(f, NULL), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_fluid3d_measure_divergence(NULL, NULL), DG_ERR_INVALID_ARGUMENT);
    dg_fluid3d_texture_info ti;
    DGT_CHECK_ERR(dg_fluid3d_get_texture(f, DG_FLUID3D_DENSITY, &ti), DG_ERR_STATE);
    float vel[3 * 512];
    for (int i = 0; i < 3 * 512; i++) vel[i] = 0.0f;
    uint8_t solid[512] = {0};
    DGT_CHECK_ERR(dg_fluid3d_set_obstacles(f, NULL, vel), DG_ERR_INVALID_ARGUMENT);
    vel[7] = INFINITY;
    DGT_CHECK_ERR(dg_fluid3d_set_obstacles(f, solid, vel), DG_ERR_INVALID_ARGUMENT);
    dg_mesh_data cube;
    DGT_CHECK_OK(dg_mesh_data_cube(2.0f, &cube));
    dg_mat4 I = dg_mat4_identity(), Z;
    memset(&Z, 0, sizeof Z);
    DGT_CHECK_ERR(dg_fluid3d_inject_mesh(f, NULL, I, I, 0.1f), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_fluid3d_inject_mesh(f, &cube, I, I, NAN), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_fluid3d_inject_mesh(f, &cube, I, Z, 0.1f), DG_ERR_INVALID_ARGUMENT); /* singular */
    dg_mat4 bad = I;
    bad.m[5] = NAN;
    DGT_CHECK_ERR(dg_fluid3d_inject_mesh(f, &cube, bad, I, 0.1f), DG_ERR_INVALID_ARGUMENT);
    cube.indices[4] = cube.vertex_count + 3;
    DGT_CHECK_ERR(dg_fluid3d_inject_mesh(f, &cube, I, I, 0.1f), DG_ERR_INVALID_ARGUMENT);
    cube.indices[4] = 0;
    uint32_t count = cube.index_count;
    cube.index_count = 4;
    DGT_CHECK_ERR(dg_fluid3d_inject_mesh(f, &cube, I, I, 0.1f), DG_ERR_INVALID_ARGUMENT);
    cube.index_count = count;
    dg_mesh_data_free(&cube);
    DGT_CHECK_OK(dg_fluid3d_step(f, 0.1f));
    DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_DENSITY, buf, 512));
    DGT_CHECK(f3t_all_finite(buf, 512));
    dg_fluid3d_destroy(f);
    dg_fluid3d_destroy(NULL);
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    test_projection();
    test_stability(DG_FLUID3D_ADVECT_SEMI_LAGRANGIAN);
    test_stability(DG_FLUID3D_ADVECT_MACCORMACK);
    test_obstacles();
    test_mesh();
    test_fire();
    test_buoyancy();
    test_maccormack();
    test_threads();
    test_adaptive();
    test_open_faces();
    test_bad_input();
    return dgt_end();
}
