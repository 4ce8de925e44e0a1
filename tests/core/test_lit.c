/* The reference scene: a Blinn-Phong lit sphere. The pixel values are
 * checked against the lighting formula evaluated analytically at the
 * surface point each pixel sees: per pixel on the shader backend, per
 * vertex (Gouraud, viewer at infinity) on the fixed backend. */
#include "dgtest.h"

#include <string.h>

#define W 96
#define H 96

static const float kFovDeg = 40.0f;
static const dg_vec3 kEye = {0, 0, 3};

/* Blinn-Phong as documented in render.h (directional light). */
static dg_vec3 shade(dg_vec3 n, dg_vec3 l, dg_vec3 v, const dg_light *light, const dg_material *m) {
    dg_vec3 h = dg_vec3_normalize(dg_vec3_add(l, v));
    float ndl = dg_vec3_dot(n, l);
    float spec = ndl > 0 ? powf(fmaxf(dg_vec3_dot(n, h), 0), m->shininess) : 0;
    float d = fmaxf(ndl, 0);
    float c[3];
    const float kd[3] = {m->diffuse.x, m->diffuse.y, m->diffuse.z};
    const float ks[3] = {m->specular.x, m->specular.y, m->specular.z};
    const float la[3] = {light->ambient.x, light->ambient.y, light->ambient.z};
    for (int k = 0; k < 3; ++k) {
        c[k] = la[k] * kd[k] + kd[k] * d + ks[k] * spec;
        c[k] = c[k] > 1 ? 1 : c[k];
    }
    return dg_v3(c[0], c[1], c[2]);
}

/* Ray from the eye through pixel (px, py) (py from the top) hitting the unit
 * sphere at the origin: true and the normal there, or false. */
static bool sphere_hit(int px, int py, dg_vec3 *n) {
    float t = tanf(kFovDeg * 0.5f * DG_PI / 180.0f);
    float x = ((px + 0.5f) / W * 2 - 1) * t, y = (1 - (py + 0.5f) / H * 2) * t;
    dg_vec3 d = dg_vec3_normalize(dg_v3(x, y, -1));
    float b = dg_vec3_dot(kEye, d), c = dg_vec3_dot(kEye, kEye) - 1;
    float disc = b * b - c;
    if (disc < 0) return false;
    float s = -b - sqrtf(disc);
    *n = dg_vec3_add(kEye, dg_vec3_scale(d, s));
    return true;
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    dg_context *ctx = dgt_context(W, H);
    if (!ctx) return dgt_end();
    bool fixed = dg_context_backend(ctx) == DG_BACKEND_FIXED;

    dg_mesh_data sd;
    DGT_CHECK_OK(dg_mesh_data_sphere(1.0f, 96, 64, &sd));
    dg_mesh *sphere = NULL;
    DGT_CHECK_OK(dg_mesh_create(ctx, &sd, &sphere));
    dg_mesh_data_free(&sd);

    DGT_CHECK_OK(dg_set_camera_look_at(ctx, kEye, dg_v3(0, 0, 0), dg_v3(0, 1, 0), kFovDeg, 1.0f, 0.5f, 10.0f));
    dg_light light;
    memset(&light, 0, sizeof light);
    light.type = DG_LIGHT_DIRECTIONAL;
    light.direction = dg_v3(-0.4f, -0.3f, -1.0f); /* from upper right front */
    light.ambient = dg_v3(0.1f, 0.1f, 0.1f);
    DGT_CHECK_OK(dg_set_light(ctx, &light));
    dg_light stored;
    DGT_CHECK(dg_get_light(ctx, &stored));
    dg_material mat = dg_material_default();
    mat.diffuse = dg_v4(0.5f, 0.4f, 0.2f, 1.0f);
    mat.specular = dg_v3(0.3f, 0.3f, 0.3f);
    mat.shininess = 16.0f;

    dg_clear(ctx, 0.0f, 0.0f, 0.25f, 1.0f);
    dg_draw_desc d;
    memset(&d, 0, sizeof d);
    d.mesh = sphere;
    d.material = &mat;
    DGT_CHECK_OK(dg_draw(ctx, &d));
    dg_image img = dgt_read(ctx);
    dgt_save(&img, "lit_sphere");

    dg_vec3 l = dg_vec3_normalize(dg_vec3_scale(light.direction, -1));
    /* Tolerances: the shader evaluates the formula per pixel on a
     * tessellated sphere (normals interpolated across 96x64 facets): 3/255.
     * The fixed backend interpolates vertex colours: 6/255 away from the
     * highlight, where Gouraud shading is close to the true value. */
    int checked = 0;
    for (int py = 8; py < H; py += 8)
        for (int px = 8; px < W; px += 8) {
            dg_vec3 n;
            float rgba[4];
            dgt_pixel(&img, px, py, rgba);
            if (!sphere_hit(px, py, &n)) {
                DGT_CHECK_MSG(fabsf(rgba[2] - 0.25f) < 2.0f / 255 && rgba[0] < 1.0f / 255,
                              "background at %d,%d is %.3f %.3f %.3f", px, py, rgba[0], rgba[1], rgba[2]);
                continue;
            }
            if (n.z < 0.35f) continue; /* silhouette pixels mix with the background */
            dg_vec3 p = n; /* unit sphere: the hit point is the normal */
            dg_vec3 v = fixed ? dg_v3(0, 0, 1) : dg_vec3_normalize(dg_vec3_sub(kEye, p));
            dg_vec3 c = shade(n, l, v, &light, &mat);
            dg_vec3 h = dg_vec3_normalize(dg_vec3_add(l, v));
            bool near_highlight = dg_vec3_dot(n, h) > 0.9f;
            float tol = fixed ? (near_highlight ? 40.0f : 6.0f) / 255.0f : 3.0f / 255.0f;
            DGT_CHECK_MSG(fabsf(rgba[0] - c.x) <= tol && fabsf(rgba[1] - c.y) <= tol && fabsf(rgba[2] - c.z) <= tol,
                          "pixel %d,%d: got %.4f %.4f %.4f expected %.4f %.4f %.4f (tol %.4f)", px, py, rgba[0],
                          rgba[1], rgba[2], c.x, c.y, c.z, tol);
            ++checked;
        }
    DGT_CHECK_MSG(checked > 30, "only %d sphere pixels checked", checked);

    /* The centre pixel looks straight down the normal (n = v): local and
     * infinite viewer agree, so both backends must hit the formula. */
    float centre[4];
    dgt_pixel(&img, W / 2, H / 2, centre);
    dg_vec3 nc;
    DGT_CHECK(sphere_hit(W / 2, H / 2, &nc));
    dg_vec3 cc = shade(nc, l, dg_vec3_normalize(dg_vec3_sub(kEye, nc)), &light, &mat);
    DGT_CHECK_NEAR(centre[0], cc.x, 4.0 / 255);
    DGT_CHECK_NEAR(centre[1], cc.y, 4.0 / 255);
    DGT_CHECK_NEAR(centre[2], cc.z, 4.0 / 255);
    dg_image_free(&img);

    /* A point light: attenuation 1/(1 + 0.5 d) at the centre of the sphere's
     * front, light on the axis at distance 2 from the surface. */
    memset(&light, 0, sizeof light);
    light.type = DG_LIGHT_POINT;
    light.position = dg_v3(0, 0, 3);
    light.constant_attenuation = 1.0f;
    light.linear_attenuation = 0.5f;
    DGT_CHECK_OK(dg_set_light(ctx, &light));
    mat.specular = dg_v3(0, 0, 0);
    dg_clear(ctx, 0, 0, 0, 1);
    DGT_CHECK_OK(dg_draw(ctx, &d));
    img = dgt_read(ctx);
    dgt_pixel(&img, W / 2, H / 2, centre);
    float att = 1.0f / (1.0f + 0.5f * 2.0f);
    DGT_CHECK_NEAR(centre[0], 0.5f * att, 3.0 / 255);
    DGT_CHECK_NEAR(centre[1], 0.4f * att, 3.0 / 255);
    dg_image_free(&img);

    /* Unlit draws show Kd exactly; a texture modulates it. */
    d.unlit = true;
    mat.diffuse = dg_v4(0.2f, 0.6f, 1.0f, 1.0f);
    uint8_t white[4] = {255, 255, 255, 255}, grey[4] = {128, 128, 128, 255};
    dg_image checker;
    DGT_CHECK_OK(dg_image_checker(64, 64, 2, white, grey, &checker));
    dg_texture *tex = NULL;
    DGT_CHECK_OK(dg_texture_from_image(ctx, &checker, NULL, &tex));
    dg_image_free(&checker);
    dg_clear(ctx, 0, 0, 0, 1);
    DGT_CHECK_OK(dg_draw(ctx, &d));
    img = dgt_read(ctx);
    dgt_pixel(&img, W / 2, H / 2, centre);
    DGT_CHECK_NEAR(centre[0], 0.2, 1.5 / 255);
    DGT_CHECK_NEAR(centre[1], 0.6, 1.5 / 255);
    DGT_CHECK_NEAR(centre[2], 1.0, 1.5 / 255);
    dg_image_free(&img);
    mat.texture = tex;
    dg_clear(ctx, 0, 0, 0, 1);
    DGT_CHECK_OK(dg_draw(ctx, &d));
    img = dgt_read(ctx);
    dgt_pixel(&img, W / 2, H / 2, centre); /* uv (0.5, 0.5) sits on a cell corner: sample nearby */
    float a[4], b[4];
    dgt_pixel(&img, W / 2 - 10, H / 2 - 10, a);
    dgt_pixel(&img, W / 2 + 10, H / 2 - 10, b);
    float hi = fmaxf(a[1], b[1]), lo = fminf(a[1], b[1]);
    DGT_CHECK_NEAR(hi, 0.6, 3.0 / 255);
    DGT_CHECK_NEAR(lo, 0.6 * 128 / 255.0, 3.0 / 255);
    dg_image_free(&img);

    dg_texture_destroy(tex);
    dg_mesh_destroy(sphere);
    dg_context_destroy(ctx);
    return dgt_end();
}
