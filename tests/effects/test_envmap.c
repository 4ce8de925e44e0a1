/* Environment mapping on a mirror sphere and as a sky background, checked
 * at sampled pixels against the analytic reflection / view ray:
 *  - a cube map with six distinct face colours shows the face the
 *    analytic reflection vector selects (pixels near face edges skipped);
 *  - a lat-long map whose colours encode phi and rho decodes to the
 *    formulas' phi and rho (the seam included);
 *  - a sphere map whose colours encode the eye-space reflection decodes
 *    to the analytic one;
 *  - strength blends with the lit colour;
 *  - the sky background shows the face / phi, rho of each view ray.
 * The shader backend reflects per pixel; the fixed backend interpolates
 * per-vertex reflections (texgen or CPU), so its tolerances are wider. */
#include "dgtest.h"

#include "core/context_internal.h"

#include <string.h>

#define W 128
#define H 128

static const float kFov = 40.0f;
static bool g_fixed;

typedef struct cam {
    dg_vec3 eye, target;
    dg_mat4 view, inv_view;
} cam;

static cam make_cam(dg_context *ctx, dg_vec3 eye, dg_vec3 target) {
    cam c;
    c.eye = eye;
    c.target = target;
    c.view = dg_mat4_look_at(eye, target, dg_v3(0, 1, 0));
    dg_mat4_inverse(c.view, &c.inv_view);
    DGT_CHECK_OK(dg_set_camera_look_at(ctx, eye, target, dg_v3(0, 1, 0), kFov, 1.0f, 0.5f, 20.0f));
    return c;
}

/* World direction of the ray through the centre of pixel (px, py), py from the top. */
static dg_vec3 pixel_ray(const cam *c, int px, int py) {
    float t = tanf(kFov * 0.5f * DG_PI / 180.0f);
    float x = ((px + 0.5f) / W * 2 - 1) * t, y = (1 - (py + 0.5f) / H * 2) * t;
    return dg_vec3_normalize(dg_mat4_transform_dir(c->inv_view, dg_v3(x, y, -1)));
}

/* Mirror sphere at centre, radius 1: hit normal and reflection (world). */
static bool sphere_reflect(const cam *c, dg_vec3 centre, int px, int py, dg_vec3 *n_out, dg_vec3 *r_out) {
    dg_vec3 d = pixel_ray(c, px, py);
    dg_vec3 oc = dg_vec3_sub(c->eye, centre);
    float b = dg_vec3_dot(oc, d), cc = dg_vec3_dot(oc, oc) - 1.0f;
    float disc = b * b - cc;
    if (disc < 0) return false;
    float s = -b - sqrtf(disc);
    dg_vec3 n = dg_vec3_normalize(dg_vec3_add(oc, dg_vec3_scale(d, s)));
    *n_out = n;
    *r_out = dg_vec3_sub(d, dg_vec3_scale(n, 2.0f * dg_vec3_dot(n, d))); /* e - 2(n.e)n */
    /* facing ratio for silhouette skipping */
    return true;
}

/* ---- cube map with six face colours -------------------------------------- */

static const uint8_t kFace[6][3] = {
    {230, 30, 30},  /* +X red     */
    {30, 200, 200}, /* -X cyan    */
    {30, 220, 40},  /* +Y green   */
    {200, 40, 200}, /* -Y magenta */
    {40, 40, 230},  /* +Z blue    */
    {220, 220, 40}, /* -Z yellow  */
};

/* Analytic face: largest |component|; margin = (largest - second) / largest. */
static int analytic_face(dg_vec3 r, float *margin) {
    float a[3] = {fabsf(r.x), fabsf(r.y), fabsf(r.z)};
    int k = a[0] >= a[1] && a[0] >= a[2] ? 0 : a[1] >= a[2] ? 1 : 2;
    float second = 0;
    for (int i = 0; i < 3; ++i)
        if (i != k && a[i] > second) second = a[i];
    *margin = (a[k] - second) / a[k];
    float comp = k == 0 ? r.x : k == 1 ? r.y : r.z;
    return k * 2 + (comp >= 0 ? 0 : 1);
}

/* The analytic face is the same for the rays 2 px around (px, py): the
 * pixel's texture filter footprint (trilinear: up to two pixel steps of
 * the reflection vector) stays inside one face. */
static bool mirror_face_stable(const cam *c, dg_vec3 centre, int px, int py, int f) {
    for (int dy = -2; dy <= 2; dy += 2)
        for (int dx = -2; dx <= 2; dx += 2) {
            dg_vec3 n, r;
            float m;
            if (!sphere_reflect(c, centre, px + dx, py + dy, &n, &r) || analytic_face(r, &m) != f) return false;
        }
    return true;
}

static bool close_rgb(const float px[4], const float rgb[3], float tol) {
    return fabsf(px[0] - rgb[0]) <= tol && fabsf(px[1] - rgb[1]) <= tol && fabsf(px[2] - rgb[2]) <= tol;
}

static void face_rgb(int f, float out[3]) {
    for (int k = 0; k < 3; ++k) out[k] = kFace[f][k] / 255.0f;
}

static dg_envmap *make_face_cube(dg_context *ctx, int size) {
    dg_image faces[6];
    for (int f = 0; f < 6; ++f) {
        DGT_CHECK_OK(dg_image_alloc(size, size, 3, &faces[f]));
        for (int i = 0; i < size * size; ++i) memcpy(faces[f].pixels + i * 3, kFace[f], 3);
    }
    dg_envmap_desc d;
    memset(&d, 0, sizeof d);
    d.kind = DG_ENVMAP_CUBE;
    d.faces = faces;
    dg_envmap *env = NULL;
    DGT_CHECK_OK(dg_envmap_create(ctx, &d, &env));
    for (int f = 0; f < 6; ++f) dg_image_free(&faces[f]);
    return env;
}

static void draw_sphere(dg_context *ctx, dg_mesh *sphere, dg_vec3 centre, const dg_envmap *env, const dg_material *m,
                        bool unlit) {
    dg_draw_desc dd;
    memset(&dd, 0, sizeof dd);
    dd.mesh = sphere;
    dd.model = dg_mat4_translate(centre);
    dd.envmap = env;
    dd.material = m;
    dd.unlit = unlit;
    DGT_CHECK_OK(dg_draw(ctx, &dd));
}

/* Pixels near face edges are skipped: a pixel is checked when (a) the
 * analytic reflection's two largest components differ by a margin of at
 * least one texel of the 64-texel faces (seamless filtering blends across
 * edges within half a texel) plus the backend's reflection error (shader:
 * tessellated normals, < 1 degree, 0.02; fixed: per-vertex reflections
 * interpolated across a triangle, 0.06), and (b) its filter footprint
 * stays in one face (mirror_face_stable). Silhouettes (n.v < 0.25) are
 * skipped: pixels there mix with the background. */
static void test_cube_mirror(dg_context *ctx, dg_mesh *sphere) {
    const int face_size = 64;
    dg_envmap *env = make_face_cube(ctx, face_size);
    if (!env) return;
    const dg_vec3 centre = dg_v3(0.3f, -0.2f, 0.1f);
    const dg_vec3 eyes[2] = {{0.3f, -0.2f, 3.6f}, {2.0f, 1.6f, 2.6f}};
    const float margin_tol = 1.0f / face_size + (g_fixed ? 0.06f : 0.02f);
    int faces_seen[6] = {0};
    for (int v = 0; v < 2; ++v) {
        cam c = make_cam(ctx, eyes[v], centre);
        dg_clear(ctx, 0, 0, 0, 1);
        draw_sphere(ctx, sphere, centre, env, NULL, false);
        dg_image img = dgt_read(ctx);
        dgt_save(&img, v ? "envmap_cube_mirror_oblique" : "envmap_cube_mirror");
        int checked = 0;
        for (int py = 2; py < H; py += 3)
            for (int px = 2; px < W; px += 3) {
                dg_vec3 n, r;
                if (!sphere_reflect(&c, centre, px, py, &n, &r)) continue;
                dg_vec3 to_eye = dg_vec3_normalize(dg_vec3_sub(c.eye, dg_vec3_add(centre, n)));
                if (dg_vec3_dot(n, to_eye) < 0.25f) continue;
                float margin;
                int f = analytic_face(r, &margin);
                if (margin < margin_tol || !mirror_face_stable(&c, centre, px, py, f)) continue;
                float px4[4], rgb[3];
                dgt_pixel(&img, px, py, px4);
                face_rgb(f, rgb);
                /* uniform faces: the colour is exact up to 8-bit rounding */
                DGT_CHECK_MSG(close_rgb(px4, rgb, 3.0f / 255), "view %d pixel %d,%d: r=(%.3f %.3f %.3f) face %d margin %.3f: "
                              "got %.3f %.3f %.3f want %.3f %.3f %.3f", v, px, py, r.x, r.y, r.z, f, margin, px4[0],
                              px4[1], px4[2], rgb[0], rgb[1], rgb[2]);
                ++checked;
                faces_seen[f]++;
            }
        DGT_CHECK_MSG(checked > 400, "view %d: only %d pixels checked", v, checked);
        dg_image_free(&img);
    }
    for (int f = 0; f < 6; ++f) DGT_CHECK_MSG(faces_seen[f] > 5, "face %d seen at %d pixels only", f, faces_seen[f]);

    /* Strength 0.5 on an unlit sphere: c = 0.5 Kd + 0.5 face (fixed: s in
     * 8 bits, 128/255, so up to 1/255 more; tolerance 3/255). */
    DGT_CHECK_OK(dg_envmap_set_strength(env, 0.5f));
    DGT_CHECK_NEAR(dg_envmap_get_strength(env), 0.5, 0);
    cam c = make_cam(ctx, eyes[0], centre);
    dg_material m = dg_material_default();
    m.diffuse = dg_v4(0.2f, 0.6f, 1.0f, 1.0f);
    dg_clear(ctx, 0, 0, 0, 1);
    draw_sphere(ctx, sphere, centre, env, &m, true);
    dg_image img = dgt_read(ctx);
    int checked = 0;
    for (int py = 4; py < H; py += 6)
        for (int px = 4; px < W; px += 6) {
            dg_vec3 n, r;
            if (!sphere_reflect(&c, centre, px, py, &n, &r) || n.z < 0.4f) continue;
            float margin;
            int f = analytic_face(r, &margin);
            if (margin < margin_tol || !mirror_face_stable(&c, centre, px, py, f)) continue;
            float px4[4], rgb[3];
            dgt_pixel(&img, px, py, px4);
            face_rgb(f, rgb);
            const float kd[3] = {0.2f, 0.6f, 1.0f};
            for (int k = 0; k < 3; ++k) rgb[k] = 0.5f * kd[k] + 0.5f * rgb[k];
            DGT_CHECK_MSG(close_rgb(px4, rgb, 3.0f / 255), "strength 0.5 pixel %d,%d: got %.3f %.3f %.3f want %.3f %.3f %.3f",
                          px, py, px4[0], px4[1], px4[2], rgb[0], rgb[1], rgb[2]);
            ++checked;
        }
    DGT_CHECK_MSG(checked > 50, "strength: only %d pixels checked", checked);
    dg_image_free(&img);

    /* Strength 0: the plain draw (unlit Kd) exactly. */
    DGT_CHECK_OK(dg_envmap_set_strength(env, 0.0f));
    dg_clear(ctx, 0, 0, 0, 1);
    draw_sphere(ctx, sphere, centre, env, &m, true);
    img = dgt_read(ctx);
    float px4[4];
    dgt_pixel(&img, W / 2, H / 2, px4);
    DGT_CHECK_NEAR(px4[0], 0.2, 1.5 / 255);
    DGT_CHECK_NEAR(px4[1], 0.6, 1.5 / 255);
    DGT_CHECK_NEAR(px4[2], 1.0, 1.5 / 255);
    dg_image_free(&img);

    /* Sky background: each view ray's face (the ray is exact per pixel on
     * both backends: a margin of one texel covers seamless filtering). */
    for (int v = 0; v < 2; ++v) {
        cam sc = make_cam(ctx, v ? dg_v3(1, 2, 3) : dg_v3(0, 0, 0), v ? dg_v3(-2, 1.2f, 0.5f) : dg_v3(1, 0.9f, -1));
        dg_clear(ctx, 0, 0, 0, 1);
        DGT_CHECK_OK(dg_envmap_draw_background(ctx, env));
        img = dgt_read(ctx);
        dgt_save(&img, v ? "envmap_cube_sky_b" : "envmap_cube_sky_a");
        int sky_checked = 0, seen = 0;
        bool faces_hit[6] = {false};
        for (int py = 1; py < H; py += 3)
            for (int px = 1; px < W; px += 3) {
                dg_vec3 d = pixel_ray(&sc, px, py);
                float margin;
                int f = analytic_face(d, &margin);
                if (margin < 1.0f / face_size + 0.005f) continue;
                float rgb[3];
                dgt_pixel(&img, px, py, px4);
                face_rgb(f, rgb);
                DGT_CHECK_MSG(close_rgb(px4, rgb, 3.0f / 255), "sky %d pixel %d,%d: face %d got %.3f %.3f %.3f", v, px, py,
                              f, px4[0], px4[1], px4[2]);
                ++sky_checked;
                if (!faces_hit[f]) seen++;
                faces_hit[f] = true;
            }
        DGT_CHECK_MSG(sky_checked > 1000 && seen >= 2, "sky %d: %d pixels, %d faces", v, sky_checked, seen);
        dg_image_free(&img);
    }

    /* The sky sits at the far plane: geometry drawn first stays in front. */
    c = make_cam(ctx, eyes[0], centre);
    DGT_CHECK_OK(dg_envmap_set_strength(env, 0.0f));
    dg_clear(ctx, 0, 0, 0, 1);
    draw_sphere(ctx, sphere, centre, env, &m, true);
    DGT_CHECK_OK(dg_envmap_draw_background(ctx, env));
    img = dgt_read(ctx);
    dgt_pixel(&img, W / 2, H / 2, px4);
    DGT_CHECK_NEAR(px4[1], 0.6, 1.5 / 255);
    dgt_pixel(&img, 1, 1, px4);
    DGT_CHECK_MSG(px4[0] + px4[1] + px4[2] > 0.3f, "sky missing behind the sphere");
    dg_image_free(&img);
    dg_envmap_destroy(env);
}

/* ---- combined with fog and bump mapping ------------------------------------ */

/* Strength 1 under linear fog (start 0, end 10): the centre pixel of the
 * sphere reflects straight back (+Z, the blue face) at depth 2.5, so it is
 * 0.75 blue + 0.25 fog colour (3/255). A flat (constant) height map on the
 * same draw changes nothing: within 2/255 of the draw without it. */
static void test_combined(dg_context *ctx, dg_mesh *sphere) {
    dg_envmap *env = make_face_cube(ctx, 64);
    if (!env) return;
    const dg_vec3 centre = dg_v3(0.3f, -0.2f, 0.1f);
    make_cam(ctx, dg_v3(0.3f, -0.2f, 3.6f), centre);
    dg_fog fog;
    memset(&fog, 0, sizeof fog);
    fog.mode = DG_FOG_LINEAR;
    fog.color = dg_v3(0.5f, 0.5f, 0.5f);
    fog.start = 0;
    fog.end = 10;
    DGT_CHECK_OK(dg_set_fog(ctx, &fog));
    dg_clear(ctx, 0, 0, 0, 1);
    draw_sphere(ctx, sphere, centre, env, NULL, false);
    dg_image plain = dgt_read(ctx);
    float px4[4], rgb[3];
    dgt_pixel(&plain, W / 2, H / 2, px4);
    face_rgb(DG_CUBE_POS_Z, rgb);
    for (int k = 0; k < 3; ++k) DGT_CHECK_NEAR(px4[k], 0.75f * rgb[k] + 0.25f * 0.5f, 3.0 / 255);

    dg_image flat;
    DGT_CHECK_OK(dg_image_alloc(16, 16, 1, &flat));
    memset(flat.pixels, 128, 16 * 16);
    dg_bumpmap_desc bd;
    memset(&bd, 0, sizeof bd);
    bd.height_map = &flat;
    dg_bumpmap *bump = NULL;
    DGT_CHECK_OK(dg_bumpmap_create(ctx, &bd, &bump));
    dg_image_free(&flat);
    dg_draw_desc dd;
    memset(&dd, 0, sizeof dd);
    dd.mesh = sphere;
    dd.model = dg_mat4_translate(centre);
    dd.envmap = env;
    dd.bump = bump;
    dg_clear(ctx, 0, 0, 0, 1);
    DGT_CHECK_OK(dg_draw(ctx, &dd));
    dg_image bumped = dgt_read(ctx);
    dgt_check_similar(&bumped, &plain, "envmap_fog_bump", 2, 0.0);
    dg_image_free(&bumped);
    dg_image_free(&plain);
    DGT_CHECK_OK(dg_set_fog(ctx, NULL));
    dg_bumpmap_destroy(bump);
    dg_envmap_destroy(env);
}

/* ---- lat-long map encoding phi and rho ------------------------------------ */

/* R, G = 0.5 + 0.5 (cos phi, sin phi), B = rho / pi at texel centres: the
 * colours are continuous across the seam, so every pixel decodes. */
static void make_phi_rho_image(int w, int h, dg_image *img) {
    DGT_CHECK_OK(dg_image_alloc(w, h, 3, img));
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float phi = 2 * DG_PI * (x + 0.5f) / w, v = (y + 0.5f) / h;
            uint8_t *p = dg_image_at(img, x, y);
            p[0] = (uint8_t)lrintf((0.5f + 0.5f * cosf(phi)) * 255);
            p[1] = (uint8_t)lrintf((0.5f + 0.5f * sinf(phi)) * 255);
            p[2] = (uint8_t)lrintf(v * 255);
        }
}

static float angle_diff(float a, float b) {
    float d = fmodf(fabsf(a - b), 2 * DG_PI);
    return d > DG_PI ? 2 * DG_PI - d : d;
}

typedef struct latlong_stats {
    int checked, seam, cut;
    float max_phi, max_rho;
} latlong_stats;

/* Decode a pixel and compare with direction r (world): phi = atan2(r.Z,
 * r.X), rho = acos(r.Y) (the documented frame, pole +Y). */
static void check_latlong_pixel(const float px4[4], dg_vec3 r, float tol_deg, latlong_stats *s, const char *what, int px,
                                int py) {
    r = dg_vec3_normalize(r);
    float phi = atan2f(r.z, r.x), rho = acosf(fmaxf(-1, fminf(1, r.y)));
    float got_phi = atan2f(2 * px4[1] - 1, 2 * px4[0] - 1), got_rho = px4[2] * DG_PI;
    float tol = tol_deg * DG_PI / 180;
    float drho = fabsf(got_rho - rho);
    DGT_CHECK_MSG(drho <= tol, "%s pixel %d,%d: rho %.2f deg, want %.2f", what, px, py, got_rho * 180 / DG_PI,
                  rho * 180 / DG_PI);
    if (drho > s->max_rho) s->max_rho = drho;
    if (sinf(rho) > 0.25f) { /* phi is meaningless at the poles */
        float dphi = angle_diff(got_phi, phi);
        DGT_CHECK_MSG(dphi <= tol, "%s pixel %d,%d: phi %.2f deg, want %.2f (rho %.1f)", what, px, py,
                      got_phi * 180 / DG_PI, phi * 180 / DG_PI, rho * 180 / DG_PI);
        if (dphi > s->max_phi) s->max_phi = dphi;
        if (fabsf(phi) < 0.1f) s->seam++;
        if (fabsf(phi) > DG_PI - 0.1f) s->cut++;
    }
    s->checked++;
}

static void test_latlong(dg_context *ctx, dg_mesh *sphere, const char *tag, float tol_mirror, float tol_sky) {
    dg_image img;
    make_phi_rho_image(256, 128, &img);
    dg_envmap_desc d;
    memset(&d, 0, sizeof d);
    d.kind = DG_ENVMAP_LATLONG;
    d.image = &img;
    dg_envmap *env = NULL;
    DGT_CHECK_OK(dg_envmap_create(ctx, &d, &env));
    dg_image_free(&img);
    if (!env) return;
    const dg_vec3 centre = dg_v3(0, 0, 0);
    const dg_vec3 eyes[2] = {{0, 0, 3.6f}, {-2.2f, 1.4f, -2.4f}};
    char name[64];
    for (int v = 0; v < 2; ++v) {
        cam c = make_cam(ctx, eyes[v], centre);
        dg_clear(ctx, 0, 0, 0, 1);
        draw_sphere(ctx, sphere, centre, env, NULL, false);
        dg_image out = dgt_read(ctx);
        snprintf(name, sizeof name, "envmap_latlong_%s_%d", tag, v);
        dgt_save(&out, name);
        latlong_stats s = {0, 0, 0, 0, 0};
        for (int py = 2; py < H; py += 3)
            for (int px = 2; px < W; px += 3) {
                dg_vec3 n, r;
                if (!sphere_reflect(&c, centre, px, py, &n, &r)) continue;
                dg_vec3 to_eye = dg_vec3_normalize(dg_vec3_sub(c.eye, n));
                if (dg_vec3_dot(n, to_eye) < 0.3f) continue;
                float px4[4];
                dgt_pixel(&out, px, py, px4);
                check_latlong_pixel(px4, r, tol_mirror, &s, name, px, py);
            }
        DGT_CHECK_MSG(s.checked > 500 && s.seam > 3 && s.cut > 3, "%s: %d pixels, %d at the seam, %d at phi = pi", name,
                      s.checked, s.seam, s.cut);
        printf("%s: %d pixels, max error phi %.2f rho %.2f deg\n", name, s.checked, s.max_phi * 180 / DG_PI,
               s.max_rho * 180 / DG_PI);
        dg_image_free(&out);
    }
    if (tol_sky > 0) {
        cam c = make_cam(ctx, dg_v3(0.5f, 0.2f, 0), dg_v3(1.5f, 0.5f, 0.2f)); /* looking along +X: the seam */
        for (int v = 0; v < 2; ++v) {
            if (v) c = make_cam(ctx, dg_v3(0, 0, 0), dg_v3(-1, -0.3f, 0.1f)); /* along -X: atan2's branch cut */
            dg_clear(ctx, 0, 0, 0, 1);
            DGT_CHECK_OK(dg_envmap_draw_background(ctx, env));
            dg_image out = dgt_read(ctx);
            snprintf(name, sizeof name, "envmap_latlong_sky_%s_%d", tag, v);
            dgt_save(&out, name);
            latlong_stats s = {0, 0, 0, 0, 0};
            for (int py = 1; py < H; py += 3)
                for (int px = 1; px < W; px += 3) {
                    float px4[4];
                    dgt_pixel(&out, px, py, px4);
                    check_latlong_pixel(px4, pixel_ray(&c, px, py), tol_sky, &s, name, px, py);
                }
            DGT_CHECK_MSG(s.checked > 1000 && (v ? s.cut : s.seam) > 20, "%s: %d pixels, %d at the seam, %d at pi", name,
                          s.checked, s.seam, s.cut);
            printf("%s: max error phi %.2f rho %.2f deg\n", name, s.max_phi * 180 / DG_PI, s.max_rho * 180 / DG_PI);
            dg_image_free(&out);
        }
    }
    dg_envmap_destroy(env);
}

/* ---- sphere map encoding the eye-space reflection ------------------------ */

static void test_sphere_map(dg_context *ctx, dg_mesh *sphere, float tol_deg) {
    const int n = 128;
    dg_image img;
    DGT_CHECK_OK(dg_image_alloc(n, n, 3, &img));
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            /* s right, t up (t = 1 at the top row); the mirror ball's normal
             * at disc point (a, b) reflects (0,0,-1) into r. */
            float a = 2 * (x + 0.5f) / n - 1, b = 2 * (1 - (y + 0.5f) / n) - 1;
            float rr = a * a + b * b;
            if (rr > 1) {
                a /= sqrtf(rr);
                b /= sqrtf(rr);
                rr = 1;
            }
            float nz = sqrtf(1 - rr);
            float r[3] = {2 * nz * a, 2 * nz * b, 2 * nz * nz - 1};
            uint8_t *p = dg_image_at(&img, x, y);
            for (int k = 0; k < 3; ++k) p[k] = (uint8_t)lrintf((0.5f + 0.5f * r[k]) * 255);
        }
    dg_envmap_desc d;
    memset(&d, 0, sizeof d);
    d.kind = DG_ENVMAP_SPHERE;
    d.image = &img;
    dg_envmap *env = NULL;
    DGT_CHECK_OK(dg_envmap_create(ctx, &d, &env));
    dg_image_free(&img);
    if (!env) return;
    DGT_CHECK_ERR(dg_envmap_draw_background(ctx, env), DG_ERR_UNSUPPORTED);
    const dg_vec3 centre = dg_v3(0.2f, 0.1f, 0);
    const dg_vec3 eyes[2] = {{0.2f, 0.1f, 3.6f}, {2.5f, 2.0f, 1.0f}};
    for (int v = 0; v < 2; ++v) {
        cam c = make_cam(ctx, eyes[v], centre);
        dg_clear(ctx, 0, 0, 0, 1);
        draw_sphere(ctx, sphere, centre, env, NULL, false);
        dg_image out = dgt_read(ctx);
        dgt_save(&out, v ? "envmap_sphere_1" : "envmap_sphere_0");
        int checked = 0;
        float max_err = 0;
        for (int py = 2; py < H; py += 3)
            for (int px = 2; px < W; px += 3) {
                dg_vec3 nw, r;
                if (!sphere_reflect(&c, centre, px, py, &nw, &r)) continue;
                dg_vec3 re = dg_vec3_normalize(dg_mat4_transform_dir(c.view, r)); /* eye space */
                if (re.z < -0.3f) continue; /* the map's rim, where it has no resolution */
                float px4[4];
                dgt_pixel(&out, px, py, px4);
                dg_vec3 got = dg_vec3_normalize(dg_v3(2 * px4[0] - 1, 2 * px4[1] - 1, 2 * px4[2] - 1));
                float err = acosf(fminf(1, dg_vec3_dot(got, re))) * 180 / DG_PI;
                DGT_CHECK_MSG(err <= tol_deg, "sphere map view %d pixel %d,%d: %.2f deg off (r_e %.3f %.3f %.3f)", v, px,
                              py, err, re.x, re.y, re.z);
                if (err > max_err) max_err = err;
                ++checked;
            }
        DGT_CHECK_MSG(checked > 500, "sphere map: %d pixels", checked);
        printf("sphere map view %d: %d pixels, max error %.2f deg\n", v, checked, max_err);
        dg_image_free(&out);
    }
    dg_envmap_destroy(env);
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    dg_context *ctx = dgt_context(W, H);
    if (!ctx) return dgt_end();
    g_fixed = dg_context_backend(ctx) == DG_BACKEND_FIXED;
    dg_mesh_data sd;
    DGT_CHECK_OK(dg_mesh_data_sphere(1.0f, 96, 64, &sd));
    dg_mesh *sphere = NULL;
    DGT_CHECK_OK(dg_mesh_create(ctx, &sd, &sphere));
    dg_mesh_data_free(&sd);
    dg_light light;
    memset(&light, 0, sizeof light);
    light.direction = dg_v3(-0.3f, -1, -0.5f);
    DGT_CHECK_OK(dg_set_light(ctx, &light));

    test_cube_mirror(ctx, sphere);
    test_combined(ctx, sphere);
    /* Tolerances (degrees): the shader decodes within 8-bit quantisation
     * and tessellation (2); the fixed backend adds the cube conversion
     * (64-texel faces, the default for a 256-wide map) and per-vertex
     * interpolation (5; 3 measured); its sky is a
     * per-pixel cube lookup (2). */
    test_latlong(ctx, sphere, "map", g_fixed ? 5.0f : 2.0f, 2.0f);
    test_sphere_map(ctx, sphere, g_fixed ? 6.0f : 3.0f);
    if (g_fixed) {
        /* A fixed context without GL_OES_texture_cube_map (switched off
         * through the internal caps): the lat-long image goes through a CPU
         * sphere map rebuilt for each view and per-vertex coordinates. The
         * sphere map's 256 texels and per-vertex interpolation: 6 degrees. */
        dg_caps saved = *dg_context_caps(ctx);
        ctx->caps.cube_map = ctx->caps.cube_map_texgen = false;
        test_latlong(ctx, sphere, "fallback", 6.0f, 0);
        ctx->caps = saved;
    }

    dg_mesh_destroy(sphere);
    dg_context_destroy(ctx);
    return dgt_end();
}
