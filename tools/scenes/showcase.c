/* The combined scene: Suzanne in a box, its planar shadows on the floor and
 * the walls, bump-mapped brick walls, a light circling above. */
#include "scene.h"

#include <math.h>
#include <string.h>

typedef struct showcase {
    dg_mesh *suzanne, *wall, *floor_mesh;
    dg_texture *floor_tex, *brick_tex;
    dg_bumpmap *bricks;
} showcase;

#define ROOM 2.0f /* half size of the box */

static dg_result showcase_init(dg_context *ctx, void *state, const dgs_params *p) {
    showcase *s = state;
    dg_result r = dgs_load_suzanne(ctx, p, &s->suzanne);
    dg_mesh_data md;
    if (r == DG_OK) r = dg_mesh_data_plane(2 * ROOM, 16, 2.0f, &md);
    if (r == DG_OK) {
        r = dg_mesh_create(ctx, &md, &s->wall);
        dg_mesh_data_free(&md);
    }
    if (r == DG_OK) r = dg_mesh_data_plane(2 * ROOM, 16, 4.0f, &md);
    if (r == DG_OK) {
        r = dg_mesh_create(ctx, &md, &s->floor_mesh);
        dg_mesh_data_free(&md);
    }
    const uint8_t a[4] = {200, 200, 190, 255}, b[4] = {90, 95, 110, 255};
    dg_image img;
    if (r == DG_OK) r = dg_image_checker(64, 64, 2, a, b, &img);
    if (r == DG_OK) {
        dg_texture_desc td = {.mipmaps = true};
        r = dg_texture_from_image(ctx, &img, &td, &s->floor_tex);
        dg_image_free(&img);
    }
    dg_image height, colour;
    memset(&height, 0, sizeof height);
    memset(&colour, 0, sizeof colour);
    if (r == DG_OK) r = dgs_brick_images(&height, &colour);
    if (r == DG_OK) {
        dg_texture_desc td = {.mipmaps = true};
        r = dg_texture_from_image(ctx, &colour, &td, &s->brick_tex);
    }
    if (r == DG_OK) {
        dg_bumpmap_desc bd = {.height_map = &height, .gen = {.strength = 3.0f}};
        r = dg_bumpmap_create(ctx, &bd, &s->bricks);
    }
    dg_image_free(&height);
    dg_image_free(&colour);
    return r;
}

static dg_result showcase_frame(dg_context *ctx, void *state, const dgs_params *p) {
    showcase *s = state;
    dg_clear(ctx, 0.05f, 0.05f, 0.07f, 1.0f);
    dgs_orbit_camera(ctx, p, 0.35f, 0.28f, 6.4f);
    float a = 0.9f * p->time + 0.6f;
    dg_light light;
    memset(&light, 0, sizeof light);
    light.type = DG_LIGHT_POINT;
    light.position = dg_v3(1.2f * cosf(a), 0.75f + 0.35f * sinf(1.7f * a), 1.2f * sinf(a) + 0.3f);
    light.color = dg_v3(1.0f, 0.95f, 0.85f);
    light.ambient = dg_v3(0.18f, 0.18f, 0.2f);
    light.constant_attenuation = 1.0f;
    light.linear_attenuation = 0.08f;
    dg_result r = dg_set_light(ctx, &light);

    /* walls: the XZ plane stood up; each faces the inside of the box */
    const dg_mat4 walls[3] = {
        dg_mat4_mul(dg_mat4_translate(dg_v3(0, ROOM * 0.5f, -ROOM)), dg_mat4_rotate(dg_v3(1, 0, 0), DG_PI / 2)),
        dg_mat4_mul(dg_mat4_translate(dg_v3(-ROOM, ROOM * 0.5f, 0)),
                    dg_mat4_mul(dg_mat4_rotate(dg_v3(0, 1, 0), DG_PI / 2), dg_mat4_rotate(dg_v3(1, 0, 0), DG_PI / 2))),
        dg_mat4_mul(dg_mat4_translate(dg_v3(ROOM, ROOM * 0.5f, 0)),
                    dg_mat4_mul(dg_mat4_rotate(dg_v3(0, 1, 0), -DG_PI / 2), dg_mat4_rotate(dg_v3(1, 0, 0), DG_PI / 2))),
    };
    const dg_vec3 wall_normals[3] = {{0, 0, 1}, {1, 0, 0}, {-1, 0, 0}};
    const dg_vec3 wall_points[3] = {{0, 0, -ROOM}, {-ROOM, 0, 0}, {ROOM, 0, 0}};
    dg_material brick = dg_material_default();
    brick.diffuse = dg_v4(1, 1, 1, 1);
    brick.specular = dg_v3(0.15f, 0.15f, 0.15f);
    brick.shininess = 24;
    brick.texture = s->brick_tex;
    dg_draw_desc d;
    for (int i = 0; i < 3 && r == DG_OK; ++i) {
        memset(&d, 0, sizeof d);
        d.mesh = s->wall;
        d.model = walls[i];
        d.material = &brick;
        d.bump = s->bricks;
        r = dg_draw(ctx, &d);
    }
    dg_material floor_m = dg_material_default();
    floor_m.diffuse = dg_v4(0.9f, 0.9f, 0.9f, 1);
    floor_m.texture = s->floor_tex;
    const dg_mat4 floor_model = dg_mat4_translate(dg_v3(0, -ROOM * 0.5f, 0));
    memset(&d, 0, sizeof d);
    d.mesh = s->floor_mesh;
    d.model = floor_model;
    d.material = &floor_m;
    if (r == DG_OK) r = dg_draw(ctx, &d);

    dg_material gold = dg_material_default();
    gold.diffuse = dg_v4(0.85f, 0.6f, 0.25f, 1);
    gold.specular = dg_v3(0.6f, 0.55f, 0.4f);
    gold.shininess = 48;
    dg_mat4 suzanne_model = dg_mat4_mul(dg_mat4_translate(dg_v3(0, -0.15f, -0.4f)),
                                        dg_mat4_mul(dg_mat4_rotate(dg_v3(0, 1, 0), 0.4f * p->time - 0.3f),
                                                    dg_mat4_scale(dg_v3(0.6f, 0.6f, 0.6f))));
    memset(&d, 0, sizeof d);
    d.mesh = s->suzanne;
    d.model = suzanne_model;
    d.material = &gold;
    if (r == DG_OK) r = dg_draw(ctx, &d);

    /* shadows on the floor and on each wall, stencil-bounded by the receiver meshes */
    dg_shadow_caster caster = {.mesh = s->suzanne, .model = suzanne_model, .closed = true}; /* see test_shadow_planar */
    dg_shadow_receiver receivers[4];
    memset(receivers, 0, sizeof receivers);
    receivers[0].plane = dg_plane_from_point_normal(dg_v3(0, -ROOM * 0.5f, 0), dg_v3(0, 1, 0));
    receivers[0].mesh = s->floor_mesh;
    receivers[0].model = floor_model;
    for (int i = 0; i < 3; ++i) {
        receivers[i + 1].plane = dg_plane_from_point_normal(wall_points[i], wall_normals[i]);
        receivers[i + 1].mesh = s->wall;
        receivers[i + 1].model = walls[i];
    }
    dg_planar_shadow_desc sd;
    memset(&sd, 0, sizeof sd);
    sd.casters = &caster;
    sd.caster_count = 1;
    sd.receivers = receivers;
    sd.receiver_count = 4;
    sd.opacity = 0.6f;
    if (r == DG_OK) r = dg_draw_planar_shadows(ctx, &sd);
    return r;
}

static void showcase_destroy(dg_context *ctx, void *state) {
    (void)ctx;
    showcase *s = state;
    dg_mesh_destroy(s->suzanne);
    dg_mesh_destroy(s->wall);
    dg_mesh_destroy(s->floor_mesh);
    dg_texture_destroy(s->floor_tex);
    dg_texture_destroy(s->brick_tex);
    dg_bumpmap_destroy(s->bricks);
}

static const dgs_scene k_showcase = {
    .name = "showcase_box",
    .title = "Combined: Suzanne in a box, planar shadows on floor and walls, bump-mapped brick walls, moving light",
    .group = "showcase",
    .profiles = DGS_ALL,
    .gallery_frames = 48,
    .gallery_save_every = 4,
    .animate = true,
    .state_size = sizeof(showcase),
    .init = showcase_init,
    .frame = showcase_frame,
    .destroy = showcase_destroy,
};

void dgs_register_showcase(void) { dgs_register(&k_showcase); }
