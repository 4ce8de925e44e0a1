/* Reviewed reference images of gallery scenes, per profile. Regenerate with
 *   DMGL_UPDATE_REFERENCES=1 ctest --test-dir build -R test_reference
 * and review the PNGs in tests/reference/ before committing them.
 *
 * Three checks, so that a reference is neither loose nor merely the last
 * run's output:
 *  1. the render against its reference with BOTH bounds: every channel of
 *     every pixel within a max difference and the RMSE within a bound
 *     (llvmpipe renders the same pixels run after run: measured max 0,
 *     RMSE 0; bounds 3/255 and 0.002 for rasteriser and driver updates);
 *  2. the references themselves against the scene description, worked out
 *     here: in the fog scenes, sky pixels hold the fog colour and floor
 *     pixels the floor's Lambert colour (material, ambient and directional
 *     light of the scene) fogged by the factor of the mode at the pixel's
 *     eye depth (camera and floor plane of the scene, ray-plane
 *     intersection); in lit_suzanne, the background holds the clear colour
 *     and (es2/es3) the head's pixels the Blinn-Phong colour of the scene's
 *     light and material at the normal of the model triangle each pixel's
 *     ray hits;
 *  3. (es3 run) the es2 and es3 references against each other: the same
 *     shaders, so within a small bound. */
#include "dgtest.h"
#include "scene.h"

#include <stdlib.h>
#include <string.h>

static const char *const k_scenes[] = {"lit_suzanne", "fog_linear_scene", "fog_exp_scene", "fog_exp2_scene"};

#define W 160
#define H 120

typedef struct vec3d {
    double x, y, z;
} vec3d;
static vec3d v3d(double x, double y, double z) { return (vec3d){x, y, z}; }
static vec3d vsub(vec3d a, vec3d b) { return v3d(a.x - b.x, a.y - b.y, a.z - b.z); }
static vec3d vadd(vec3d a, vec3d b) { return v3d(a.x + b.x, a.y + b.y, a.z + b.z); }
static vec3d vscale(vec3d a, double s) { return v3d(a.x * s, a.y * s, a.z * s); }
static double vdot(vec3d a, vec3d b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static vec3d vcross(vec3d a, vec3d b) { return v3d(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x); }
static vec3d vnorm(vec3d a) { return vscale(a, 1.0 / sqrt(vdot(a, a))); }

static bool load_reference(const char *scene, const char *profile, dg_image *out) {
    char rel[256];
    snprintf(rel, sizeof rel, "%s.%s.png", scene, profile);
    return dg_image_load(dgt_reference_path(rel), 4, out) == DG_OK;
}

/* The fog scenes (tools/scenes/effect_fog.c): camera from (2.2, 1.3, 6.6)
 * at (-0.6, -0.1, -5), 45 degrees; fog colour (0.62, 0.66, 0.72) also the
 * clear colour; start 2, end 22, density 0.12 (exp) / 0.09 (exp2); a floor
 * plane at y = -1 (60 x 60 around z = -10), diffuse (0.45, 0.55, 0.4), no
 * specular; light direction (-0.3, -1, -0.4), ambient 0.25, white; eight
 * Suzannes (radius <= 1) at x = +-1.2, z = 1 - 3i on y = 0. mode: 0 linear,
 * 1 exp, 2 exp2. Returns the pixels checked; *worst the largest channel
 * difference (0..255). */
static int check_fog_reference(const dg_image *img, int mode, double *worst, int *sky) {
    const vec3d eye = v3d(2.2, 1.3, 6.6), target = v3d(-0.6, -0.1, -5.0);
    const vec3d fwd = vnorm(vsub(target, eye)), right = vnorm(vcross(fwd, v3d(0, 1, 0))), up = vcross(right, fwd);
    const double t = tan(0.5 * 45.0 * 3.14159265358979 / 180.0), aspect = (double)W / H;
    const double fog[3] = {0.62, 0.66, 0.72}, kd[3] = {0.45, 0.55, 0.4};
    const double ndl = vdot(v3d(0, 1, 0), vnorm(v3d(0.3, 1.0, 0.4)));
    int checked = 0;
    *worst = 0;
    *sky = 0;
    for (int py = 2; py < H; py += 6)
        for (int px = 2; px < W; px += 6) {
            double nx = 2.0 * (px + 0.5) / W - 1.0, ny = 1.0 - 2.0 * (py + 0.5) / H;
            vec3d dir = vnorm(vadd(fwd, vadd(vscale(right, nx * t * aspect), vscale(up, ny * t))));
            /* stay two pixels clear of every Suzanne's bounding sphere (radius
             * 2.2: the model is scaled to span 2 units, ears included,
             * and turned) */
            bool near_head = false;
            for (int i = 0; i < 8; ++i) {
                vec3d c = v3d(i % 2 ? 1.2 : -1.2, 0, 1.0 - 3.0 * i), oc = vsub(c, eye);
                double along = vdot(oc, dir);
                double miss2 = vdot(oc, oc) - along * along;
                double margin = 2.2 + 2.0 * (2.0 * t / H) * along;
                if (along > 0 && miss2 < margin * margin) near_head = true;
            }
            if (near_head) continue;
            double want[3];
            if (dir.y >= -1e-3) {
                /* above the horizon: the clear colour, which is the fog colour */
                for (int k = 0; k < 3; ++k) want[k] = fog[k];
                ++*sky;
            } else {
                double s = (-1.0 - eye.y) / dir.y;
                vec3d hit = vadd(eye, vscale(dir, s));
                double d = s * vdot(dir, fwd); /* eye depth */
                /* inside the floor, and nearer than 15 units: beyond, the
                 * grazing floor's depth changes by a unit within a pixel */
                if (fabs(hit.x) > 28.0 || hit.z < -38.0 || hit.z > 18.0 || d > 15.0) continue;
                double f = mode == 0 ? (22.0 - d) / 20.0 : mode == 1 ? exp(-0.12 * d) : exp(-(0.09 * d) * (0.09 * d));
                f = fmin(fmax(f, 0.0), 1.0);
                for (int k = 0; k < 3; ++k) {
                    double lit = fmin(0.25 * kd[k] + kd[k] * ndl, 1.0);
                    want[k] = fog[k] + (lit - fog[k]) * f;
                }
            }
            float got[4];
            dgt_pixel(img, px, py, got);
            for (int k = 0; k < 3; ++k) *worst = fmax(*worst, fabs(got[k] - want[k]) * 255.0);
            ++checked;
        }
    return checked;
}

/* lit_suzanne (tools/scenes/core.c): cleared to (0.12, 0.13, 0.16); the
 * head sits in the middle, so the border pixels are background. */
static int check_lit_background(const dg_image *img, double *worst) {
    const double clear[3] = {0.12, 0.13, 0.16};
    int checked = 0;
    *worst = 0;
    for (int py = 0; py < H; py += 3)
        for (int px = 0; px < W; px += 3) {
            if (px > 12 && px < W - 12 && py > 6 && py < H - 6) continue;
            float got[4];
            dgt_pixel(img, px, py, got);
            for (int k = 0; k < 3; ++k) *worst = fmax(*worst, fabs(got[k] - clear[k]) * 255.0);
            ++checked;
        }
    return checked;
}

/* lit_suzanne on the shader backend: pixels inside the head, lit per pixel.
 * The test loads the same model the way the scene does (centred, unit
 * ball, turned -45 degrees about x, then the reference model rotation
 * -0.35 about y at t = 0), casts each pixel's ray (camera on the orbit yaw
 * 0, pitch 0.15, distance 3.2, 45 degrees), interpolates the hit
 * triangle's normal and evaluates the documented Blinn-Phong of the
 * reference light (direction (-0.5, -0.6, -0.7), white, ambient
 * (0.15, 0.15, 0.18)) and material (diffuse (0.85, 0.55, 0.3), specular
 * 0.5, shininess 40). Pixels next to a silhouette or a depth step are left
 * out. Returns the pixels checked. */
static int check_lit_head(const dg_image *img, double *worst) {
    *worst = 0;
    dg_model_load_desc ld;
    memset(&ld, 0, sizeof ld);
    ld.center_and_scale = true;
    dg_mesh_data md;
    memset(&md, 0, sizeof md);
    if (dg_model_load(dgt_asset_path("models/suzanne.obj"), &ld, &md) != DG_OK) {
        DGT_CHECK_MSG(0, "cannot load suzanne.obj: %s", dg_last_error());
        return 0;
    }
    dg_mat4 m = dg_mat4_mul(dg_mat4_rotate(dg_v3(0, 1, 0), -0.35f), dg_mat4_rotate(dg_v3(1, 0, 0), -DG_PI / 4));
    DGT_CHECK_OK(dg_mesh_data_transform(&md, m));
    const vec3d eye = v3d(0, 3.2 * sin(0.15), 3.2 * cos(0.15));
    const vec3d fwd = vnorm(vscale(eye, -1.0)), right = vnorm(vcross(fwd, v3d(0, 1, 0))), up = vcross(right, fwd);
    const double t = tan(0.5 * 45.0 * 3.14159265358979 / 180.0), aspect = (double)W / H;
    const vec3d l = vnorm(v3d(0.5, 0.6, 0.7));
    const double kd[3] = {0.85, 0.55, 0.3}, amb[3] = {0.15, 0.15, 0.18};
    int checked = 0;
    /* nearest hit of the ray through (px, py): distance, normal */
    double dist[3][3];
    vec3d nrm[3][3];
    for (int py = 30; py < 96; py += 5)
        for (int px = 50; px < 112; px += 5) {
            bool ok = true;
            for (int dy = -1; dy <= 1 && ok; ++dy)
                for (int dx = -1; dx <= 1 && ok; ++dx) {
                    double nx = 2.0 * (px + dx + 0.5) / W - 1.0, ny = 1.0 - 2.0 * (py + dy + 0.5) / H;
                    vec3d dir = vnorm(vadd(fwd, vadd(vscale(right, nx * t * aspect), vscale(up, ny * t))));
                    double best = 1e30;
                    vec3d bn = v3d(0, 0, 0);
                    for (uint32_t k = 0; k + 2 < md.index_count; k += 3) {
                        const dg_vertex *A = &md.vertices[md.indices[k]], *B = &md.vertices[md.indices[k + 1]],
                                        *C = &md.vertices[md.indices[k + 2]];
                        vec3d a = v3d(A->position[0], A->position[1], A->position[2]);
                        vec3d e1 = vsub(v3d(B->position[0], B->position[1], B->position[2]), a);
                        vec3d e2 = vsub(v3d(C->position[0], C->position[1], C->position[2]), a);
                        vec3d pv = vcross(dir, e2);
                        double det = vdot(e1, pv);
                        if (fabs(det) < 1e-12) continue;
                        vec3d tv = vsub(eye, a);
                        double u = vdot(tv, pv) / det;
                        if (u < 0 || u > 1) continue;
                        vec3d qv = vcross(tv, e1);
                        double v = vdot(dir, qv) / det;
                        if (v < 0 || u + v > 1) continue;
                        double s = vdot(e2, qv) / det;
                        if (s <= 0 || s >= best) continue;
                        best = s;
                        double w0 = 1 - u - v;
                        bn = v3d(w0 * A->normal[0] + u * B->normal[0] + v * C->normal[0],
                                 w0 * A->normal[1] + u * B->normal[1] + v * C->normal[1],
                                 w0 * A->normal[2] + u * B->normal[2] + v * C->normal[2]);
                    }
                    dist[dy + 1][dx + 1] = best;
                    nrm[dy + 1][dx + 1] = bn;
                    ok = best < 1e29;
                }
            if (!ok) continue;
            /* smooth surroundings: no depth step over the 3 x 3 pixels */
            for (int k = 0; k < 9 && ok; ++k) ok = fabs(dist[k / 3][k % 3] - dist[1][1]) < 0.03;
            if (!ok) continue;
            double nx = 2.0 * (px + 0.5) / W - 1.0, ny = 1.0 - 2.0 * (py + 0.5) / H;
            vec3d dir = vnorm(vadd(fwd, vadd(vscale(right, nx * t * aspect), vscale(up, ny * t))));
            vec3d n = vnorm(nrm[1][1]), v = vscale(dir, -1.0);
            double ndl = vdot(n, l);
            vec3d hv = vnorm(vadd(l, v));
            double spec = ndl > 0 ? pow(fmax(vdot(n, hv), 0.0), 40.0) : 0.0;
            float got[4];
            dgt_pixel(img, px, py, got);
            for (int k = 0; k < 3; ++k) {
                double want = fmin(fmax(amb[k] * kd[k] + kd[k] * fmax(ndl, 0.0) + 0.5 * spec, 0.0), 1.0);
                *worst = fmax(*worst, fabs(got[k] - want) * 255.0);
            }
            ++checked;
        }
    dg_mesh_data_free(&md);
    return checked;
}

static void check_against_description(const char *scene, const char *profile) {
    dg_image ref;
    if (!load_reference(scene, profile, &ref)) {
        DGT_CHECK_MSG(0, "reference %s.%s.png missing", scene, profile);
        return;
    }
    double worst = 0;
    int sky = 0, n;
    /* tolerance in 8-bit steps (measured worst over the three fog modes:
     * es2/es3 2.51/255, es1 4.07/255, where glFog interpolates the factor
     * across the floor's 7.5-unit cells). A wrong fog mode, density, colour
     * or light is off by tens of steps. */
    double tol = strcmp(profile, "es1") ? 3.5 : 6.0;
    if (!strcmp(scene, "lit_suzanne")) {
        n = check_lit_background(&ref, &worst);
        tol = 1.0; /* the clear colour, rounded to 8 bits once */
        DGT_CHECK_MSG(worst <= tol, "reference %s.%s.png: background off the clear colour by %.2f/255", scene,
                      profile, worst);
        if (strcmp(profile, "es1")) {
            /* per pixel: measured worst 0.49/255 over 42 smooth head pixels */
            n = check_lit_head(&ref, &worst);
            tol = 1.5;
            DGT_CHECK_MSG(n >= 30, "%s: only %d head pixels checked", scene, n);
        }
    } else {
        int mode = strstr(scene, "linear") ? 0 : strstr(scene, "exp2") ? 2 : 1;
        n = check_fog_reference(&ref, mode, &worst, &sky);
        DGT_CHECK_MSG(sky >= 20 && n - sky >= 60, "%s: only %d sky and %d floor pixels checked", scene, sky, n - sky);
    }
    printf("  %s.%s reference vs its scene description: %d pixels (%d sky), worst %.2f/255 (tol %.1f)\n", scene,
           profile, n, sky, worst, tol);
    DGT_CHECK_MSG(worst <= tol, "reference %s.%s.png is off its scene description by %.2f/255 > %.1f", scene, profile,
                  worst, tol);
    dg_image_free(&ref);
}

/* es2 and es3 run the same shaders: their references agree within a small
 * bound (measured on llvmpipe: identical, max 0, RMSE 0), checked with both
 * bounds: max 2/255 and RMSE 0.002. */
static void check_es2_vs_es3(const char *scene) {
    dg_image a, b;
    if (!load_reference(scene, "es2", &a)) return;
    if (!load_reference(scene, "es3", &b)) {
        dg_image_free(&a);
        return;
    }
    dg_image_diff diff;
    DGT_CHECK_OK(dg_image_compare(&a, &b, 0, &diff, NULL));
    printf("  %s: es2 vs es3 references: max diff %d, RMSE %.5f\n", scene, diff.max_abs, diff.rmse);
    DGT_CHECK_MSG(diff.max_abs <= 2 && diff.rmse <= 0.002, "%s: es2 and es3 references differ: max %d, RMSE %.5f",
                  scene, diff.max_abs, diff.rmse);
    dg_image_free(&a);
    dg_image_free(&b);
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    dg_context *ctx = dgt_context(W, H);
    if (!ctx) return dgt_end();
    dgs_register_all();
    const char *profile = dgt_profile_name() ? dgt_profile_name() : "es3";
    for (size_t i = 0; i < sizeof k_scenes / sizeof k_scenes[0]; ++i) {
        const dgs_scene *s = dgs_find(k_scenes[i]);
        DGT_CHECK_MSG(s != NULL, "scene %s not registered", k_scenes[i]);
        if (!s) continue;
        dgs_params p;
        memset(&p, 0, sizeof p);
        p.width = W;
        p.height = H;
        p.frame_count = 1;
        p.dt = 1.0f / 30;
        void *state = calloc(1, s->state_size ? s->state_size : 1);
        dg_context_bind_default(ctx);
        DGT_CHECK_OK(s->init(ctx, state, &p));
        dg_context_bind_default(ctx);
        DGT_CHECK_OK(s->frame(ctx, state, &p));
        dg_context_bind_default(ctx);
        dg_image img = dgt_read(ctx);
        dgt_check_reference(&img, s->name, 3, 0.002);
        dg_image_free(&img);
        if (s->destroy) s->destroy(ctx, state);
        free(state);
        const char *update = getenv("DMGL_UPDATE_REFERENCES");
        if (update && *update == '1') continue;
        check_against_description(s->name, profile);
        if (!strcmp(profile, "es3")) check_es2_vs_es3(s->name);
    }
    dg_context_destroy(ctx);
    return dgt_end();
}
