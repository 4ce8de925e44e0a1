/* Bump mapping: a brick wall under a point light sweeping across it, and
 * the reference Suzanne with a stone relief under a circling light (same
 * camera, mesh and material as "lit_suzanne"). Per pixel with specular on
 * es2/es3; DOT3 diffuse on es1. Both honour the bench baseline: the same
 * frame drawn without the bump map. */
#include "scene.h"

#include <math.h>
#include <string.h>

#define BRICK_TEX 256
#define BRICK_ROWS 8
#define BRICK_W 64
#define MORTAR 4.0f
#define BEVEL 5.0f

static float smooth01(float x) {
    x = x < 0 ? 0 : x > 1 ? 1 : x;
    return x * x * (3 - 2 * x);
}

static uint32_t hash2(int a, int b) {
    uint32_t h = (uint32_t)a * 73856093u ^ (uint32_t)b * 19349663u;
    h ^= h >> 13;
    h *= 0x5bd1e995u;
    return h ^ (h >> 15);
}

/* Tileable running-bond bricks: height (bevelled bricks over recessed
 * mortar, with grain) and colour (per-brick tint). */
static dg_result make_bricks(dg_image *height, dg_image *color) {
    dg_image noise;
    dg_result r = dg_image_noise(BRICK_TEX, BRICK_TEX, 4, 7u, &noise);
    if (r == DG_OK) r = dg_image_alloc(BRICK_TEX, BRICK_TEX, 1, height);
    if (r == DG_OK) r = dg_image_alloc(BRICK_TEX, BRICK_TEX, 3, color);
    if (r != DG_OK) {
        dg_image_free(&noise);
        dg_image_free(height);
        dg_image_free(color);
        return r;
    }
    const int bh = BRICK_TEX / BRICK_ROWS;
    for (int y = 0; y < BRICK_TEX; ++y) {
        int row = y / bh;
        int shift = (row & 1) ? BRICK_W / 2 : 0;
        for (int x = 0; x < BRICK_TEX; ++x) {
            int xs = (x + shift) % BRICK_TEX;
            int col = xs / BRICK_W;
            float fx = (float)(xs % BRICK_W) + 0.5f, fy = (float)(y % bh) + 0.5f;
            float edge = fminf(fminf(fx, BRICK_W - fx), fminf(fy, bh - fy)) - MORTAR * 0.5f;
            float n = noise.pixels[y * BRICK_TEX + x] / 255.0f;
            float brick = smooth01(edge / BEVEL);
            uint32_t hsh = hash2(col, row);
            float tint = ((hsh & 255u) / 255.0f - 0.5f) * 0.25f;
            float hgt = 0.15f + 0.7f * brick + 0.15f * n - (edge > 0 ? 0.05f * ((hsh >> 8) & 3u) : 0.0f);
            height->pixels[y * BRICK_TEX + x] = (uint8_t)(255.0f * fminf(fmaxf(hgt, 0.0f), 1.0f));
            uint8_t *c = dg_image_at(color, x, y);
            float m = 0.85f + 0.3f * (n - 0.5f);
            float br[3] = {(0.66f + tint) * m, (0.30f + 0.5f * tint) * m, (0.22f + 0.3f * tint) * m};
            float mo[3] = {0.72f * m, 0.70f * m, 0.66f * m};
            for (int k = 0; k < 3; ++k) {
                float v = mo[k] + (br[k] - mo[k]) * brick;
                c[k] = (uint8_t)(255.0f * fminf(fmaxf(v, 0.0f), 1.0f));
            }
        }
    }
    dg_image_free(&noise);
    return DG_OK;
}

typedef struct wall_state {
    dg_mesh *wall, *marker;
    dg_texture *color;
    dg_bumpmap *bump;
} wall_state;

static dg_result wall_init(dg_context *ctx, void *state, const dgs_params *p) {
    (void)p;
    wall_state *s = state;
    dg_mesh_data md;
    /* finely tessellated: ES 1.1 interpolates the light vector per vertex */
    dg_result r = dg_mesh_data_plane(6.0f, 32, 1.5f, &md);
    if (r != DG_OK) return r;
    r = dg_mesh_create(ctx, &md, &s->wall);
    dg_mesh_data_free(&md);
    if (r == DG_OK) r = dg_mesh_data_sphere(0.06f, 16, 8, &md);
    if (r != DG_OK) return r;
    r = dg_mesh_create(ctx, &md, &s->marker);
    dg_mesh_data_free(&md);
    if (r != DG_OK) return r;
    dg_image height, color;
    r = make_bricks(&height, &color);
    if (r != DG_OK) return r;
    dg_texture_desc td;
    memset(&td, 0, sizeof td);
    td.format = DG_FORMAT_RGB8;
    td.mipmaps = true;
    r = dg_texture_from_image(ctx, &color, &td, &s->color);
    dg_bumpmap_desc bd;
    memset(&bd, 0, sizeof bd);
    bd.height_map = &height;
    bd.gen.strength = 4.0f;
    if (r == DG_OK) r = dg_bumpmap_create(ctx, &bd, &s->bump);
    dg_image_free(&height);
    dg_image_free(&color);
    return r;
}

static dg_result wall_frame(dg_context *ctx, void *state, const dgs_params *p) {
    wall_state *s = state;
    dg_clear(ctx, 0.05f, 0.05f, 0.07f, 1.0f);
    float aspect = p->height > 0 ? (float)p->width / (float)p->height : 1.0f;
    dg_set_camera_look_at(ctx, dg_v3(1.0f, 0.35f, 3.6f), dg_v3(0, 0, 0), dg_v3(0, 1, 0), 45.0f, aspect, 0.1f, 50.0f);
    float t = 1.2f * p->time;
    dg_vec3 lp = dg_v3(1.5f * sinf(t), 0.8f * sinf(0.7f * t + 0.5f), 0.8f);
    dg_light light;
    memset(&light, 0, sizeof light);
    light.type = DG_LIGHT_POINT;
    light.position = lp;
    light.color = dg_v3(1.0f, 0.95f, 0.85f);
    light.ambient = dg_v3(0.16f, 0.16f, 0.18f);
    light.constant_attenuation = 1.0f;
    light.linear_attenuation = 0.05f;
    light.quadratic_attenuation = 0.04f;
    dg_result r = dg_set_light(ctx, &light);
    dg_material m = dg_material_default();
    m.diffuse = dg_v4(1.0f, 1.0f, 1.0f, 1.0f);
    m.specular = dg_v3(0.25f, 0.25f, 0.25f);
    m.shininess = 24.0f;
    m.texture = s->color;
    dg_draw_desc d;
    memset(&d, 0, sizeof d);
    d.mesh = s->wall;
    d.material = &m;
    d.model = dg_mat4_rotate(dg_v3(1, 0, 0), DG_PI * 0.5f); /* the XZ plane turned to face +Z */
    d.bump = DGS_IS_BASELINE(p) ? NULL : s->bump;
    if (r == DG_OK) r = dg_draw(ctx, &d);
    dg_material glow = dg_material_default();
    glow.diffuse = dg_v4(1.0f, 0.95f, 0.7f, 1.0f);
    memset(&d, 0, sizeof d);
    d.mesh = s->marker;
    d.material = &glow;
    d.model = dg_mat4_translate(lp);
    d.unlit = true;
    if (r == DG_OK) r = dg_draw(ctx, &d);
    return r;
}

static void wall_destroy(dg_context *ctx, void *state) {
    (void)ctx;
    wall_state *s = state;
    dg_bumpmap_destroy(s->bump);
    dg_texture_destroy(s->color);
    dg_mesh_destroy(s->wall);
    dg_mesh_destroy(s->marker);
}

typedef struct suzanne_state {
    dg_mesh *suzanne;
    dg_bumpmap *bump;
} suzanne_state;

static dg_result suzanne_init(dg_context *ctx, void *state, const dgs_params *p) {
    suzanne_state *s = state;
    dg_result r = dgs_load_suzanne(ctx, p, &s->suzanne);
    if (r != DG_OK) return r;
    dg_image noise;
    r = dg_image_noise(256, 256, 4, 42u, &noise); /* tileable: no seam where the spherical uvs wrap */
    if (r != DG_OK) return r;
    dg_bumpmap_desc bd;
    memset(&bd, 0, sizeof bd);
    bd.height_map = &noise;
    bd.gen.strength = 30.0f;
    r = dg_bumpmap_create(ctx, &bd, &s->bump);
    dg_image_free(&noise);
    return r;
}

static dg_result suzanne_frame(dg_context *ctx, void *state, const dgs_params *p) {
    suzanne_state *s = state;
    dg_clear(ctx, 0.12f, 0.13f, 0.16f, 1.0f);
    dgs_reference_camera(ctx, p);
    float a = 1.5f * p->time;
    dg_light light;
    memset(&light, 0, sizeof light);
    light.direction = dg_v3(-0.9f * sinf(a), -0.6f, -0.9f * cosf(a));
    light.ambient = dg_v3(0.15f, 0.15f, 0.18f);
    dg_result r = dg_set_light(ctx, &light);
    dg_material m = dgs_reference_material();
    dg_draw_desc d = dgs_reference_draw(s->suzanne, &m, p);
    d.bump = DGS_IS_BASELINE(p) ? NULL : s->bump;
    if (r == DG_OK) r = dg_draw(ctx, &d);
    return r;
}

static void suzanne_destroy(dg_context *ctx, void *state) {
    (void)ctx;
    suzanne_state *s = state;
    dg_bumpmap_destroy(s->bump);
    dg_mesh_destroy(s->suzanne);
}

static const dgs_scene k_bump_wall = {
    .name = "bump_wall",
    .title = "Bump mapping: brick wall, moving point light (per pixel + specular on es2/es3, DOT3 on es1)",
    .group = "effects",
    .profiles = DGS_ALL,
    .gallery_frames = 48,
    .gallery_save_every = 6,
    .animate = true,
    .bench = true,
    .has_baseline = true, /* the same wall lit without the bump map */
    .state_size = sizeof(wall_state),
    .init = wall_init,
    .frame = wall_frame,
    .destroy = wall_destroy,
};

static const dgs_scene k_bump_suzanne = {
    .name = "bump_suzanne",
    .title = "Bump mapping: stone-relief Suzanne, circling light (the lit_suzanne scene plus a bump map)",
    .group = "effects",
    .profiles = DGS_ALL,
    .gallery_frames = 48,
    .gallery_save_every = 6,
    .animate = true,
    .bench = true,
    .has_baseline = true, /* lit_suzanne's frame, with a moving light */
    .gallery_still_frame = 10, /* the light from the front left: later frames are backlit */
    .state_size = sizeof(suzanne_state),
    .init = suzanne_init,
    .frame = suzanne_frame,
    .destroy = suzanne_destroy,
};

void dgs_register_effect_bump(void) {
    dgs_register(&k_bump_wall);
    dgs_register(&k_bump_suzanne);
}
