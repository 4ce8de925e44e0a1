/* GL volume renderers on each profile: the fixed-pipeline shear-warp on es1,
 * ray marching on es2/es3, the CPU shear-warp drawn as a quad everywhere.
 * Checks: exp(-sigma L) through a uniform cube, agreement with the CPU
 * shear-warp for random views, scene depth compositing, self-shadowing,
 * bad input. */
#include "dgtest.h"
#include "dmgl/dmgl.h"
#include "vtest_common.h"

#include <string.h>

#define W 48
#define H 48

static dg_context *g_ctx;
static dg_render_target *g_rt;
static bool g_float_rt;

/* Render into a float target where the context has one (es3 RGBA32F, es2
 * RGBA16F), else RGBA8 (es1), cleared to transparent black. */
static void setup_target(void) {
    const dg_caps *c = dg_context_caps(g_ctx);
    dg_render_target_desc d;
    memset(&d, 0, sizeof d);
    d.width = W;
    d.height = H;
    d.color_format = c->float_render ? DG_FORMAT_RGBA32F : c->half_float_render ? DG_FORMAT_RGBA16F : DG_FORMAT_RGBA8;
    g_float_rt = d.color_format != DG_FORMAT_RGBA8;
    DGT_CHECK_OK(dg_render_target_create(g_ctx, &d, &g_rt));
}

static void begin(void) {
    dg_render_target_bind(g_rt);
    dg_clear(g_ctx, 0, 0, 0, 0);
}

static void read_back(dg_volume_image *img) { DGT_CHECK_OK(dg_read_pixels_float(g_ctx, 0, 0, W, H, img->rgba)); }

static dg_volume_renderer *make_renderer(dg_volume_method m) {
    dg_volume_renderer_desc d;
    memset(&d, 0, sizeof d);
    d.method = m;
    dg_volume_renderer *r = NULL;
    DGT_CHECK_OK(dg_volume_renderer_create(g_ctx, &d, &r));
    return r;
}

/* The GPU renderer of this backend. */
static dg_volume_renderer *native_renderer(void) { return make_renderer(DG_VOLUME_AUTO); }

static bool is_es1(void) { return dg_context_backend(g_ctx) == DG_BACKEND_FIXED; }

static void save(const dg_volume_image *img, const char *name) {
    dg_image out;
    if (dg_volume_image_to_image(img, NULL, &out) != DG_OK) return;
    char n[128];
    snprintf(n, sizeof n, "volume_%s", name);
    dgt_save(&out, n);
    dg_image_free(&out);
}

/* exp(-sigma L) through the uniform cube, as in the CPU test. Tolerance 2 %
 * of T; es1 composites in 8 bits: there the bound adds the rounding of the
 * result (0.5/255 of opacity) and of the 16 slices' blends (16 x 0.5/255
 * relative to T; the slices' own 8-bit opacities are dithered, so their
 * rounding averages out along a ray). */
static void test_uniform_cube(void) {
    dg_volume *cube = vt_uniform_cube(16, 1.0f);
    const float sigma = 1.5f;
    dg_transfer_function_desc td = dg_transfer_function_smoke(sigma);
    dg_transfer_function *tf = NULL;
    DGT_CHECK_OK(dg_transfer_function_create(&td, &tf));
    dg_volume_renderer *r = native_renderer();
    dg_shear_warp *sw = NULL;
    DGT_CHECK_OK(dg_shear_warp_create(NULL, &sw));
    dg_volume_image img, cpu;
    DGT_CHECK_OK(dg_volume_image_alloc(W, H, &img));
    DGT_CHECK_OK(dg_volume_image_alloc(W, H, &cpu));
    struct {
        float yaw, pitch;
        bool persp;
    } views[] = {{0.0f, 0.0f, false}, {0.0f, 0.0f, true}, {0.45f, -0.3f, false}, {0.5f, 0.3f, true}, {1.4f, 0.1f, false}};
    for (size_t v = 0; v < sizeof views / sizeof views[0] && r; ++v) {
        dg_volume_view view = vt_orbit_view(views[v].yaw, views[v].pitch, 3.0f, views[v].persp);
        begin();
        DGT_CHECK_OK(dg_volume_renderer_draw(r, cube, tf, &view, NULL));
        read_back(&img);
        /* shear-warp integrates whole slices: check it on the rays through
         * the faces of its principal axis (see test_volume_cpu.c) */
        int axis = -1;
        if (is_es1()) {
            DGT_CHECK_OK(dg_shear_warp_render_cpu(sw, cube, tf, &view, &cpu));
            dg_shear_warp_info info;
            DGT_CHECK_OK(dg_shear_warp_get_info(sw, &info));
            axis = info.principal_axis;
        }
        int checked = 0, bad = 0;
        double worst = 0.0;
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) {
                double L;
                if (!vt_cube_path(&view, x, y, W, H, 2.5 / 16.0, axis, &L)) continue;
                double T = exp(-sigma * L), got = 1.0 - img.rgba[(y * W + x) * 4 + 3];
                double tol = 0.02 * T;
                if (!g_float_rt) tol += (0.5 / 255.0) + 16.0 * (0.5 / 255.0) * T;
                double err = fabs(got - T);
                if (err / T > worst) worst = err / T;
                bad += err > tol;
                ++checked;
            }
        DGT_CHECK_MSG(checked >= 20, "view %zu: only %d interior pixels", v, checked);
        DGT_CHECK_MSG(bad == 0, "view %zu (%s): %d of %d pixels off exp(-sigma L) (worst %.2f%%)", v,
                      dg_volume_method_name(dg_volume_renderer_method(r)), bad, checked, worst * 100.0);
        if (v == 3) save(&img, "cube");
    }
    dg_volume_image_free(&img);
    dg_volume_image_free(&cpu);
    dg_shear_warp_destroy(sw);
    dg_volume_renderer_destroy(r);
    dg_transfer_function_destroy(tf);
    dg_volume_destroy(cube);
}

/* The backend's GPU renderer against the CPU shear-warp for random views of
 * smooth smoke and of fire. Stated tolerances (RMSE, 0..1 scale):
 *  - ray marching (es2/es3): 0.012; the two sample the same field
 *    differently (trilinear at half-voxel steps vs bilinear on slices, a
 *    half-float volume texture), measured 0.005 on llvmpipe;
 *  - fixed shear-warp (es1): 0.015; the same algorithm with 8-bit slices
 *    and blending and pre-classification, measured 0.002;
 *  - the CPU shear-warp drawn as a quad: 0.002 (float) / 0.003 (8-bit). */
static void test_against_cpu(void) {
    dg_volume *smoke = vt_blobs(20, 20, 20, false, 11u);
    dg_volume *fire = vt_blobs(16, 20, 16, true, 5u);
    dg_transfer_function_desc sd = dg_transfer_function_smoke(6.0f), fd = dg_transfer_function_fire(4.0f, 2.0f, 0, 1);
    dg_transfer_function *stf = NULL, *ftf = NULL;
    DGT_CHECK_OK(dg_transfer_function_create(&sd, &stf));
    DGT_CHECK_OK(dg_transfer_function_create(&fd, &ftf));
    dg_volume_renderer *gpu = native_renderer(), *quad = make_renderer(DG_VOLUME_SHEAR_WARP_CPU);
    dg_shear_warp *sw = NULL;
    DGT_CHECK_OK(dg_shear_warp_create(NULL, &sw));
    dg_volume_image img, cpu;
    DGT_CHECK_OK(dg_volume_image_alloc(W, H, &img));
    DGT_CHECK_OK(dg_volume_image_alloc(W, H, &cpu));
    const double tol_gpu = is_es1() ? 0.015 : 0.012, tol_quad = g_float_rt ? 0.002 : 0.003;
    uint32_t seed = 99u;
    double worst = 0.0;
    for (int v = 0; v < 5 && gpu && quad; ++v) {
        bool use_fire = v == 4;
        dg_volume *vol = use_fire ? fire : smoke;
        dg_transfer_function *tf = use_fire ? ftf : stf;
        float yaw = vt_rand(&seed) * 6.2832f, pitch = (vt_rand(&seed) - 0.5f) * 2.6f;
        dg_volume_view view = vt_orbit_view(yaw, pitch, 2.6f, v % 2 == 1);
        DGT_CHECK_OK(dg_shear_warp_render_cpu(sw, vol, tf, &view, &cpu));
        begin();
        DGT_CHECK_OK(dg_volume_renderer_draw(gpu, vol, tf, &view, NULL));
        read_back(&img);
        double rmse = 1.0;
        DGT_CHECK_OK(dg_volume_image_rmse(&img, &cpu, &rmse));
        DGT_CHECK_MSG(rmse <= tol_gpu, "view %d%s: %s vs CPU shear-warp RMSE %.4f > %.3f", v, use_fire ? " (fire)" : "",
                      dg_volume_method_name(dg_volume_renderer_method(gpu)), rmse, tol_gpu);
        if (rmse > worst) worst = rmse;
        if (v == 0) {
            save(&img, "gpu");
            save(&cpu, "cpu");
        }
        begin();
        DGT_CHECK_OK(dg_volume_renderer_draw(quad, vol, tf, &view, NULL));
        read_back(&img);
        DGT_CHECK_OK(dg_volume_image_rmse(&img, &cpu, &rmse));
        DGT_CHECK_MSG(rmse <= tol_quad, "view %d: CPU shear-warp drawn as a quad differs, RMSE %.4f", v, rmse);
    }
    printf("%s vs CPU shear-warp: worst RMSE %.4f\n", gpu ? dg_volume_method_name(dg_volume_renderer_method(gpu)) : "-",
           worst);
    if (gpu && is_es1()) {
        /* the "after shear" stage can be drawn */
        begin();
        DGT_CHECK_OK(dg_volume_renderer_draw_intermediate(gpu, -1, -1, 1, 1));
    }
    dg_volume_image_free(&img);
    dg_volume_image_free(&cpu);
    dg_shear_warp_destroy(sw);
    dg_volume_renderer_destroy(gpu);
    dg_volume_renderer_destroy(quad);
    dg_transfer_function_destroy(stf);
    dg_transfer_function_destroy(ftf);
    dg_volume_destroy(smoke);
    dg_volume_destroy(fire);
}

/* An opaque blue wall at z = zw (facing the camera, covering x < 0) drawn
 * into the depth buffer, then the uniform cube with depth compositing. Left
 * of the wall's edge the smoke ends at the wall: red = 0.85 (1 - T) with
 * T = exp(-sigma (0.5 - zw)); right of it the whole cube counts. Twice:
 * with the bound framebuffer's depth (es3 copies it exactly, 2 %; es2 uses
 * 8 depth slabs: within one slab, 1/8 of the cube's depth), then drawn into
 * a render target with a depth texture passed as DG_VOLUME_DEPTH_TEXTURE,
 * exact on es2 as well. */
static void test_depth(void) {
    if (is_es1()) return; /* ray marching only */
    dg_volume *cube = vt_uniform_cube(16, 1.0f);
    const float sigma = 2.0f;
    dg_transfer_function_desc td = dg_transfer_function_smoke(sigma);
    dg_transfer_function *tf = NULL;
    DGT_CHECK_OK(dg_transfer_function_create(&td, &tf));
    dg_volume_renderer *r = native_renderer();
    dg_mesh_data md;
    DGT_CHECK_OK(dg_mesh_data_plane(1.0f, 1, 1.0f, &md));
    dg_mesh *wall = NULL;
    DGT_CHECK_OK(dg_mesh_create(g_ctx, &md, &wall));
    dg_mesh_data_free(&md);
    dg_volume_view view = vt_orbit_view(0.0f, 0.0f, 3.0f, true);
    const float zw = 0.1f;
    dg_volume_image img;
    DGT_CHECK_OK(dg_volume_image_alloc(W, H, &img));
    dg_render_target *depth_rt = NULL;
    if (dg_context_caps(g_ctx)->depth_texture) {
        dg_render_target_desc rd;
        memset(&rd, 0, sizeof rd);
        rd.width = W;
        rd.height = H;
        rd.color_format = dg_texture_format(dg_render_target_texture(g_rt));
        rd.depth_texture = true;
        DGT_CHECK_OK(dg_render_target_create(g_ctx, &rd, &depth_rt));
    }
    for (int mode = 0; mode < (depth_rt ? 2 : 1); ++mode) {
        DGT_CHECK_OK(dg_render_target_bind(mode ? depth_rt : g_rt));
        dg_clear(g_ctx, 0, 0, 0, 0);
        DGT_CHECK_OK(dg_set_camera(g_ctx, view.view, view.projection));
        dg_material mat = dg_material_default();
        mat.diffuse = dg_v4(0, 0, 1, 1);
        dg_draw_desc dd;
        memset(&dd, 0, sizeof dd);
        dd.mesh = wall;
        dd.material = &mat;
        dd.unlit = true;
        /* plane XZ -> facing +z, shifted to x in [-1, 0] */
        dd.model = dg_mat4_mul(dg_mat4_translate(dg_v3(-0.5f, 0.0f, zw)),
                               dg_mat4_mul(dg_mat4_rotate(dg_v3(1, 0, 0), DG_PI / 2), dg_mat4_scale(dg_v3(1, 1, 2))));
        DGT_CHECK_OK(dg_draw(g_ctx, &dd));
        dg_volume_draw_desc vd;
        memset(&vd, 0, sizeof vd);
        if (mode == 0) {
            vd.depth = DG_VOLUME_DEPTH_FRAMEBUFFER;
        } else {
            vd.depth = DG_VOLUME_DEPTH_TEXTURE;
            vd.depth_texture = dg_texture_gl_name(dg_render_target_depth_texture(depth_rt));
        }
        if (r) DGT_CHECK_OK(dg_volume_renderer_draw(r, cube, tf, &view, &vd));
        read_back(&img);
        save(&img, mode ? "depth_texture" : "depth");
        const float *left = img.rgba + ((size_t)(H / 2) * W + W / 2 - 4) * 4;
        const float *right = img.rgba + ((size_t)(H / 2) * W + W / 2 + 4) * 4;
        double c = 0.85;
        /* the rays are slightly oblique: path lengths from the analytic helper */
        double L_left_front = 0.0, L_right = 0.0;
        vt_cube_path(&view, W / 2 + 4, H / 2, W, H, 0.0, -1, &L_right);
        vt_cube_path(&view, W / 2 - 4, H / 2, W, H, 0.0, -1, &L_left_front);
        L_left_front *= (0.5 - zw) / 1.0; /* the front part, up to the wall */
        double T_right = exp(-sigma * L_right);
        DGT_CHECK_NEAR(right[0], c * (1.0 - T_right), 0.02 * c);
        DGT_CHECK_NEAR(right[2], c * 0.88 / 0.85 * (1.0 - T_right), 0.02 * c); /* nothing blue behind */
        if (dg_context_caps(g_ctx)->es3 || mode == 1) {
            double T = exp(-sigma * L_left_front);
            DGT_CHECK_MSG(fabs(left[0] - c * (1.0 - T)) <= 0.02 * T + 0.005, "mode %d: red %.4f, expected %.4f", mode,
                          (double)left[0], c * (1.0 - T));
            DGT_CHECK_MSG(fabs(left[2] - (0.88 * (1.0 - T) + T)) <= 0.02 * T + 0.005, /* the wall shows through */
                          "mode %d: blue %.4f, expected %.4f", mode, (double)left[2], 0.88 * (1.0 - T) + T);
        } else {
            double slab = 1.0 / 8.0;
            double lo = c * (1.0 - exp(-sigma * (L_left_front - slab))), hi = c * (1.0 - exp(-sigma * (L_left_front + slab)));
            DGT_CHECK_MSG(left[0] >= lo - 0.01 && left[0] <= hi + 0.01, "es2 depth slabs: red %.3f not in [%.3f, %.3f]",
                          (double)left[0], lo, hi);
        }
    }
    dg_render_target_destroy(depth_rt);
    dg_volume_image_free(&img);
    dg_mesh_destroy(wall);
    dg_volume_renderer_destroy(r);
    dg_transfer_function_destroy(tf);
    dg_volume_destroy(cube);
}

/* Self-shadowing: light travelling along -x through the uniform cube seen
 * along -z (parallel). A sample at x receives exp(-sigma (0.5 - x)), so
 * pixel columns x1, x2 differ by exp(sigma (x1 - x2)) (3 %). */
static void test_light(void) {
    if (is_es1()) return;
    dg_volume *cube = vt_uniform_cube(16, 1.0f);
    const float sigma = 2.0f;
    dg_transfer_function_desc td = dg_transfer_function_smoke(sigma);
    dg_transfer_function *tf = NULL;
    DGT_CHECK_OK(dg_transfer_function_create(&td, &tf));
    dg_volume_renderer *r = native_renderer();
    dg_volume_view view = vt_orbit_view(0.0f, 0.0f, 3.0f, false);
    dg_volume_draw_desc vd;
    memset(&vd, 0, sizeof vd);
    vd.light_dir = dg_v3(-1, 0, 0);
    vd.ambient = dg_v3(1e-6f, 1e-6f, 1e-6f);
    vd.light_steps = 16;
    dg_volume_image img;
    DGT_CHECK_OK(dg_volume_image_alloc(W, H, &img));
    begin();
    if (r) DGT_CHECK_OK(dg_volume_renderer_draw(r, cube, tf, &view, &vd));
    read_back(&img);
    save(&img, "light");
    /* pixel centre x in object units: ortho +-0.9 over W pixels */
    int x1 = W / 2 - 8, x2 = W / 2 + 8;
    double o1 = -0.9 + 1.8 * (x1 + 0.5) / W, o2 = -0.9 + 1.8 * (x2 + 0.5) / W;
    float r1 = img.rgba[((size_t)(H / 2) * W + x1) * 4], r2 = img.rgba[((size_t)(H / 2) * W + x2) * 4];
    double ratio = r2 > 0 ? r1 / r2 : 0.0, expect = exp(sigma * (o1 - o2));
    DGT_CHECK_MSG(fabs(ratio / expect - 1.0) < 0.03, "shadow ratio %.4f, expected %.4f", ratio, expect);
    dg_volume_image_free(&img);
    dg_volume_renderer_destroy(r);
    dg_transfer_function_destroy(tf);
    dg_volume_destroy(cube);
}

/* es1: the fixed shear-warp with gradient lighting against the CPU one
 * with the same light (RMSE 0.015, as unlit). */
static void test_fixed_gradient_light(void) {
    if (!is_es1()) return;
    dg_volume *vol = vt_blobs(20, 20, 20, false, 17u);
    dg_transfer_function_desc td = dg_transfer_function_smoke(6.0f);
    dg_transfer_function *tf = NULL;
    DGT_CHECK_OK(dg_transfer_function_create(&td, &tf));
    dg_volume_renderer_desc rd;
    memset(&rd, 0, sizeof rd);
    rd.shear_warp.light.direction = dg_v3(-1.0f, -0.5f, 0.0f);
    dg_volume_renderer *r = NULL;
    DGT_CHECK_OK(dg_volume_renderer_create(g_ctx, &rd, &r));
    dg_shear_warp *sw = NULL;
    DGT_CHECK_OK(dg_shear_warp_create(&rd.shear_warp, &sw));
    dg_volume_image img, cpu;
    DGT_CHECK_OK(dg_volume_image_alloc(W, H, &img));
    DGT_CHECK_OK(dg_volume_image_alloc(W, H, &cpu));
    dg_volume_view view = vt_orbit_view(0.7f, 0.3f, 2.6f, false);
    begin();
    if (r) DGT_CHECK_OK(dg_volume_renderer_draw(r, vol, tf, &view, NULL));
    read_back(&img);
    DGT_CHECK_OK(dg_shear_warp_render_cpu(sw, vol, tf, &view, &cpu));
    double rmse = 1.0;
    DGT_CHECK_OK(dg_volume_image_rmse(&img, &cpu, &rmse));
    DGT_CHECK_MSG(rmse <= 0.015, "lit fixed vs lit CPU shear-warp: RMSE %.4f", rmse);
    dg_volume_image_free(&img);
    dg_volume_image_free(&cpu);
    dg_shear_warp_destroy(sw);
    dg_volume_renderer_destroy(r);
    dg_transfer_function_destroy(tf);
    dg_volume_destroy(vol);
}

static void test_bad_input(void) {
    dg_volume_renderer *r = NULL;
    dg_volume_renderer_desc d;
    memset(&d, 0, sizeof d);
    d.method = is_es1() ? DG_VOLUME_RAY_MARCH : DG_VOLUME_SHEAR_WARP_FIXED;
    DGT_CHECK_ERR(dg_volume_renderer_create(g_ctx, &d, &r), DG_ERR_UNSUPPORTED);
    d.method = (dg_volume_method)42;
    DGT_CHECK_ERR(dg_volume_renderer_create(g_ctx, &d, &r), DG_ERR_INVALID_ARGUMENT);
    d.method = DG_VOLUME_AUTO;
    d.step = -1.0f;
    DGT_CHECK_ERR(dg_volume_renderer_create(g_ctx, &d, &r), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_volume_renderer_create(NULL, NULL, &r), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_volume_renderer_create(g_ctx, NULL, NULL), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK(r == NULL);
    r = native_renderer();
    if (!r) return;
    dg_volume_desc vd = {8, 8, 8, {0, 0, 0}, false};
    dg_volume *vol = NULL;
    DGT_CHECK_OK(dg_volume_create(&vd, &vol));
    dg_transfer_function_desc td = dg_transfer_function_smoke(4.0f);
    dg_transfer_function *tf = NULL;
    DGT_CHECK_OK(dg_transfer_function_create(&td, &tf));
    dg_volume_view view = vt_orbit_view(0.3f, 0.2f, 3.0f, false);
    begin();
    DGT_CHECK_ERR(dg_volume_renderer_draw(r, vol, tf, &view, NULL), DG_ERR_STATE); /* empty */
    DGT_CHECK_ERR(dg_volume_renderer_draw_intermediate(r, -1, -1, 1, 1),
                  is_es1() ? DG_ERR_STATE : DG_ERR_UNSUPPORTED);
    float *f = dg_volume_density(vol);
    for (int i = 0; i < 512; ++i) f[i] = 0.5f;
    f[33] = NAN;
    DGT_CHECK_OK(dg_volume_touch(vol));
    DGT_CHECK_ERR(dg_volume_renderer_draw(r, vol, tf, &view, NULL), DG_ERR_INVALID_ARGUMENT); /* NaN */
    f[33] = 0.5f;
    DGT_CHECK_OK(dg_volume_touch(vol));
    DGT_CHECK_ERR(dg_volume_renderer_draw(r, NULL, tf, &view, NULL), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_volume_renderer_draw(r, vol, NULL, &view, NULL), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_volume_renderer_draw(r, vol, tf, NULL, NULL), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_volume_renderer_draw(NULL, vol, tf, &view, NULL), DG_ERR_INVALID_ARGUMENT);
    dg_volume_view bad = view;
    bad.model = dg_mat4_scale(dg_v3(0, 1, 1));
    DGT_CHECK_ERR(dg_volume_renderer_draw(r, vol, tf, &bad, NULL), DG_ERR_INVALID_ARGUMENT); /* degenerate */
    bad = view;
    bad.view.m[0] = INFINITY;
    DGT_CHECK_ERR(dg_volume_renderer_draw(r, vol, tf, &bad, NULL), DG_ERR_INVALID_ARGUMENT);
    dg_volume_draw_desc dd;
    memset(&dd, 0, sizeof dd);
    dd.light_steps = 1000;
    DGT_CHECK_ERR(dg_volume_renderer_draw(r, vol, tf, &view, &dd), DG_ERR_INVALID_ARGUMENT);
    memset(&dd, 0, sizeof dd);
    dd.depth = DG_VOLUME_DEPTH_TEXTURE; /* without a texture */
    DGT_CHECK_ERR(dg_volume_renderer_draw(r, vol, tf, &view, &dd), DG_ERR_INVALID_ARGUMENT);
    dd.depth = (dg_volume_depth)9;
    DGT_CHECK_ERR(dg_volume_renderer_draw(r, vol, tf, &view, &dd), DG_ERR_INVALID_ARGUMENT);
    memset(&dd, 0, sizeof dd);
    dd.light_dir = dg_v3(NAN, 0, 0);
    DGT_CHECK_ERR(dg_volume_renderer_draw(r, vol, tf, &view, &dd), DG_ERR_INVALID_ARGUMENT);
    memset(&dd, 0, sizeof dd);
    dd.edge_fade = 0.7f;
    DGT_CHECK_ERR(dg_volume_renderer_draw(r, vol, tf, &view, &dd), DG_ERR_INVALID_ARGUMENT);
    dd.edge_fade = 0.0f;
    dd.exposure = NAN;
    DGT_CHECK_ERR(dg_volume_renderer_draw(r, vol, tf, &view, &dd), DG_ERR_INVALID_ARGUMENT);
    dd.exposure = 0.0f;
    dd.tone = (dg_volume_tone)5;
    DGT_CHECK_ERR(dg_volume_renderer_draw(r, vol, tf, &view, &dd), DG_ERR_INVALID_ARGUMENT);
    if (is_es1()) {
        /* the fixed shear-warp has no depth compositing and no tone curve;
         * it self-shadows (test_volume_light) */
        memset(&dd, 0, sizeof dd);
        dd.depth = DG_VOLUME_DEPTH_FRAMEBUFFER;
        DGT_CHECK_ERR(dg_volume_renderer_draw(r, vol, tf, &view, &dd), DG_ERR_UNSUPPORTED);
        memset(&dd, 0, sizeof dd);
        dd.tone = DG_VOLUME_TONE_ACES;
        DGT_CHECK_ERR(dg_volume_renderer_draw(r, vol, tf, &view, &dd), DG_ERR_UNSUPPORTED);
        memset(&dd, 0, sizeof dd);
        dd.light_dir = dg_v3(0, -1, 0);
        DGT_CHECK_OK(dg_volume_renderer_draw(r, vol, tf, &view, &dd));
        /* shear-warp needs the eye outside the volume */
        bad = vt_orbit_view(0.3f, 0.2f, 0.1f, true);
        DGT_CHECK_ERR(dg_volume_renderer_draw(r, vol, tf, &bad, NULL), DG_ERR_INVALID_ARGUMENT);
    }
    /* still usable, and it drew something */
    DGT_CHECK_OK(dg_volume_renderer_draw(r, vol, tf, &view, NULL));
    dg_volume_image img;
    DGT_CHECK_OK(dg_volume_image_alloc(W, H, &img));
    read_back(&img);
    DGT_CHECK(img.rgba[((size_t)(H / 2) * W + W / 2) * 4 + 3] > 0.5f);
    dg_volume_image_free(&img);
    dg_volume_renderer_destroy(r);
    dg_volume_renderer_destroy(NULL);
    dg_transfer_function_destroy(tf);
    dg_volume_destroy(vol);
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    g_ctx = dgt_context(W, H);
    if (g_ctx) {
        setup_target();
        test_uniform_cube();
        test_against_cpu();
        test_depth();
        test_light();
        test_fixed_gradient_light();
        test_bad_input();
        dg_render_target_destroy(g_rt);
    }
    dg_context_destroy(g_ctx);
    return dgt_end();
}
