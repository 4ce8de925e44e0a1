/* Shadows: Suzanne in a box casting projected planar shadows on the floor
 * and three walls under a moving point light (every profile), and a
 * shadow-mapped scene with curved receivers (shader backend). */
#include "scene.h"

#include <math.h>
#include <string.h>

#define BOX_HALF 2.2f
#define BOX_FLOOR -1.0f
#define BOX_TOP 2.4f

typedef struct box_state {
    dg_mesh *suzanne, *panel, *lamp;
    dg_mat4 panel_model[4];
    dg_shadow_receiver receivers[4];
    dg_material panel_material[4];
} box_state;

/* One full orbit over the gallery's frames; 0.9 rad/s when open-ended. */
static float orbit_angle(const dgs_params *p) {
    if (p->frame_count > 1) return 2.0f * DG_PI * (float)p->frame / (float)p->frame_count;
    return 0.9f * p->time;
}

/* The same frame without shadows: "no_shadows" times the pass alone in the
 * bench, the baseline is the gallery's "without" image. */
static bool no_shadows(const dgs_params *p) { return p->arg && (!strcmp(p->arg, "no_shadows") || DGS_IS_BASELINE(p)); }

static dg_result box_init(dg_context *ctx, void *state, const dgs_params *p) {
    box_state *s = state;
    dg_result r = dgs_load_suzanne(ctx, p, &s->suzanne);
    if (r != DG_OK) return r;
    /* A unit panel subdivided so per-vertex (ES 1.1) point lighting looks smooth. */
    dg_mesh_data md;
    r = dg_mesh_data_plane(1.0f, 12, 1.0f, &md);
    if (r != DG_OK) return r;
    r = dg_mesh_create(ctx, &md, &s->panel);
    dg_mesh_data_free(&md);
    if (r != DG_OK) return r;
    r = dg_mesh_data_sphere(0.06f, 16, 8, &md);
    if (r != DG_OK) return r;
    r = dg_mesh_create(ctx, &md, &s->lamp);
    dg_mesh_data_free(&md);
    if (r != DG_OK) return r;
    const float B = BOX_HALF, h = BOX_TOP - BOX_FLOOR, mid = 0.5f * (BOX_TOP + BOX_FLOOR);
    /* floor, back wall (z = -B), left (x = -B), right (x = +B); normals into the box */
    s->panel_model[0] = dg_mat4_mul(dg_mat4_translate(dg_v3(0, BOX_FLOOR, 0)), dg_mat4_scale(dg_v3(2 * B, 1, 2 * B)));
    s->panel_model[1] = dg_mat4_mul(dg_mat4_translate(dg_v3(0, mid, -B)),
                                    dg_mat4_mul(dg_mat4_rotate(dg_v3(1, 0, 0), DG_PI / 2), dg_mat4_scale(dg_v3(2 * B, 1, h))));
    s->panel_model[2] = dg_mat4_mul(dg_mat4_translate(dg_v3(-B, mid, 0)),
                                    dg_mat4_mul(dg_mat4_rotate(dg_v3(0, 0, 1), -DG_PI / 2), dg_mat4_scale(dg_v3(h, 1, 2 * B))));
    s->panel_model[3] = dg_mat4_mul(dg_mat4_translate(dg_v3(B, mid, 0)),
                                    dg_mat4_mul(dg_mat4_rotate(dg_v3(0, 0, 1), DG_PI / 2), dg_mat4_scale(dg_v3(h, 1, 2 * B))));
    const dg_vec4 planes[4] = {{0, 1, 0, -BOX_FLOOR}, {0, 0, 1, B}, {1, 0, 0, B}, {-1, 0, 0, B}};
    const dg_vec4 colors[4] = {{0.78f, 0.76f, 0.72f, 1}, {0.45f, 0.6f, 0.85f, 1}, {0.85f, 0.6f, 0.45f, 1}, {0.55f, 0.8f, 0.55f, 1}};
    for (int i = 0; i < 4; ++i) {
        memset(&s->receivers[i], 0, sizeof s->receivers[i]);
        s->receivers[i].plane = planes[i];
        s->receivers[i].mesh = s->panel; /* marked where the panel is visible */
        s->receivers[i].model = s->panel_model[i];
        s->panel_material[i] = dg_material_default();
        s->panel_material[i].diffuse = colors[i];
    }
    return DG_OK;
}

static dg_result box_frame(dg_context *ctx, void *state, const dgs_params *p) {
    box_state *s = state;
    dg_clear(ctx, 0.08f, 0.08f, 0.1f, 1.0f);
    float aspect = p->height > 0 ? (float)p->width / (float)p->height : 1.0f;
    dg_result r = dg_set_camera_look_at(ctx, dg_v3(0.6f, 1.3f, 6.2f), dg_v3(0, 0.2f, -0.4f), dg_v3(0, 1, 0), 50.0f,
                                        aspect, 0.1f, 50.0f);
    /* The light circles Suzanne inside the box at the height of her eyes,
     * so her shadow runs over the floor and climbs the far wall. */
    float t = 0.6f + orbit_angle(p);
    dg_light light;
    memset(&light, 0, sizeof light);
    light.type = DG_LIGHT_POINT;
    light.position = dg_v3(1.75f * cosf(t), 0.95f, -0.4f + 1.5f * sinf(t));
    light.ambient = dg_v3(0.22f, 0.22f, 0.24f);
    light.constant_attenuation = 1.0f;
    light.linear_attenuation = 0.08f;
    if (r == DG_OK) r = dg_set_light(ctx, &light);
    dg_draw_desc d;
    memset(&d, 0, sizeof d);
    d.mesh = s->panel;
    for (int i = 0; i < 4 && r == DG_OK; ++i) {
        d.model = s->panel_model[i];
        d.material = &s->panel_material[i];
        r = dg_draw(ctx, &d);
    }
    dg_material m = dg_material_default();
    m.diffuse = dg_v4(0.85f, 0.55f, 0.3f, 1.0f);
    m.specular = dg_v3(0.5f, 0.5f, 0.5f);
    m.shininess = 40.0f;
    dg_mat4 monkey = dg_mat4_mul(dg_mat4_translate(dg_v3(0, 0.35f, -0.4f)),
                                 dg_mat4_mul(dg_mat4_rotate(dg_v3(0, 1, 0), 0.4f * p->time - 0.3f),
                                             dg_mat4_scale(dg_v3(0.65f, 0.65f, 0.65f))));
    d.mesh = s->suzanne;
    d.model = monkey;
    d.material = &m;
    if (r == DG_OK) r = dg_draw(ctx, &d);
    dg_material bulb = dg_material_default();
    bulb.diffuse = dg_v4(1.0f, 0.95f, 0.7f, 1.0f);
    d.mesh = s->lamp;
    d.model = dg_mat4_translate(light.position);
    d.material = &bulb;
    d.unlit = true;
    if (r == DG_OK) r = dg_draw(ctx, &d);
    dg_shadow_caster caster = {.mesh = s->suzanne, .model = monkey, .closed = true}; /* see test_shadow_planar */
    dg_planar_shadow_desc sd;
    memset(&sd, 0, sizeof sd);
    sd.casters = &caster;
    sd.caster_count = 1;
    sd.receivers = s->receivers;
    sd.receiver_count = 4;
    sd.color = dg_v3(0.02f, 0.02f, 0.05f);
    sd.opacity = 0.55f;
    /* arg "no_shadows" (the bench) or the baseline (the gallery's pair): the
     * same scene without the shadow pass */
    if (r == DG_OK && !no_shadows(p)) r = dg_draw_planar_shadows(ctx, &sd);
    return r;
}

static void box_destroy(dg_context *ctx, void *state) {
    (void)ctx;
    box_state *s = state;
    dg_mesh_destroy(s->suzanne);
    dg_mesh_destroy(s->panel);
    dg_mesh_destroy(s->lamp);
}

static const dgs_scene k_planar = {
    .name = "shadow_planar_box",
    .title = "Projected planar shadows: Suzanne in a box, shadows on floor and walls (stencil), moving light",
    .group = "effects",
    .profiles = DGS_ALL,
    .gallery_frames = 8,
    .gallery_save_every = 2,
    .animate = true,
    .bench = true,
    .gallery_pair = true,
    .state_size = sizeof(box_state),
    .init = box_init,
    .frame = box_frame,
    .destroy = box_destroy,
};

/* ---- The reference scene plus a floor and Suzanne's planar shadow (bench) -- */

typedef struct floor_state {
    dg_mesh *suzanne, *floor;
} floor_state;

static dg_result floor_init(dg_context *ctx, void *state, const dgs_params *p) {
    floor_state *s = state;
    dg_result r = dgs_load_suzanne(ctx, p, &s->suzanne);
    dg_mesh_data md;
    if (r == DG_OK) r = dg_mesh_data_plane(8.0f, 8, 1.0f, &md);
    if (r == DG_OK) {
        r = dg_mesh_create(ctx, &md, &s->floor);
        dg_mesh_data_free(&md);
    }
    return r;
}

/* Camera, light, material and motion of "lit_suzanne" (tools/scenes/core.c). */
static dg_result floor_frame(dg_context *ctx, void *state, const dgs_params *p) {
    floor_state *s = state;
    dg_clear(ctx, 0.12f, 0.13f, 0.16f, 1.0f);
    dgs_reference_camera(ctx, p);
    dg_result r = dgs_reference_light(ctx);
    dg_material m = dgs_reference_material();
    dg_material fm = dg_material_default();
    fm.diffuse = dg_v4(0.6f, 0.6f, 0.62f, 1.0f);
    dg_mat4 floor_model = dg_mat4_translate(dg_v3(0, -1.05f, 0));
    dg_draw_desc d;
    memset(&d, 0, sizeof d);
    d.mesh = s->floor;
    d.model = floor_model;
    d.material = &fm;
    if (r == DG_OK) r = dg_draw(ctx, &d);
    d.mesh = s->suzanne;
    d.material = &m;
    d.model = dgs_reference_model(p);
    if (r == DG_OK) r = dg_draw(ctx, &d);
    dg_shadow_caster caster = {.mesh = s->suzanne, .model = d.model, .closed = true}; /* see test_shadow_planar */
    dg_shadow_receiver recv;
    memset(&recv, 0, sizeof recv);
    recv.plane = dg_v4(0, 1, 0, 1.05f);
    recv.mesh = s->floor;
    recv.model = floor_model;
    dg_planar_shadow_desc sd;
    memset(&sd, 0, sizeof sd);
    sd.casters = &caster;
    sd.caster_count = 1;
    sd.receivers = &recv;
    sd.receiver_count = 1;
    sd.opacity = 0.6f;
    if (r == DG_OK && !no_shadows(p)) r = dg_draw_planar_shadows(ctx, &sd);
    return r;
}

static void floor_destroy(dg_context *ctx, void *state) {
    (void)ctx;
    floor_state *s = state;
    dg_mesh_destroy(s->suzanne);
    dg_mesh_destroy(s->floor);
}

static const dgs_scene k_floor = {
    .name = "shadow_planar_floor",
    .title = "Projected planar shadow: the reference lit Suzanne over a floor (directional light)",
    .group = "effects",
    .profiles = DGS_ALL,
    .gallery_frames = 1,
    .bench = true,
    .gallery_pair = true,
    .state_size = sizeof(floor_state),
    .init = floor_init,
    .frame = floor_frame,
    .destroy = floor_destroy,
};

/* ---- Shadow map: Suzanne and a torus over a hill (shader backend) ----------- */

typedef struct map_state {
    dg_mesh *suzanne, *torus, *hill;
    dg_shadow_map *map;
} map_state;

static dg_result map_init(dg_context *ctx, void *state, const dgs_params *p) {
    map_state *s = state;
    dg_result r = dgs_load_suzanne(ctx, p, &s->suzanne);
    dg_mesh_data md;
    if (r == DG_OK) r = dg_mesh_data_torus(0.55f, 0.18f, 48, 24, &md);
    if (r == DG_OK) {
        r = dg_mesh_create(ctx, &md, &s->torus);
        dg_mesh_data_free(&md);
    }
    if (r == DG_OK) r = dg_mesh_data_sphere(4.0f, 64, 32, &md); /* the hill: the top of a big sphere */
    if (r == DG_OK) {
        r = dg_mesh_create(ctx, &md, &s->hill);
        dg_mesh_data_free(&md);
    }
    dg_shadow_map_desc sd;
    memset(&sd, 0, sizeof sd);
    sd.size = 512; /* texel 0.011 world units over the view sphere */
    sd.pcf_width = 2;
    if (r == DG_OK) r = dg_shadow_map_create(ctx, &sd, &s->map);
    return r;
}

static dg_result map_frame(dg_context *ctx, void *state, const dgs_params *p) {
    map_state *s = state;
    dg_clear(ctx, 0.5f, 0.62f, 0.78f, 1.0f);
    float aspect = p->height > 0 ? (float)p->width / (float)p->height : 1.0f;
    dg_result r = dg_set_camera_look_at(ctx, dg_v3(0.0f, 2.4f, 5.2f), dg_v3(0, 0.0f, 0), dg_v3(0, 1, 0), 45.0f, aspect,
                                        0.1f, 50.0f);
    float t = orbit_angle(p);
    dg_light light;
    memset(&light, 0, sizeof light);
    light.type = DG_LIGHT_DIRECTIONAL;
    light.direction = dg_v3(0.7f * cosf(t), -1.0f, 0.7f * sinf(t) - 0.3f);
    light.ambient = dg_v3(0.25f, 0.26f, 0.3f);
    if (r == DG_OK) r = dg_set_light(ctx, &light);
    dg_mat4 hill = dg_mat4_translate(dg_v3(0, -4.9f, 0));
    dg_mat4 monkey = dg_mat4_mul(dg_mat4_translate(dg_v3(-0.5f, 0.35f, 0.2f)), dg_mat4_rotate(dg_v3(0, 1, 0), 0.3f));
    dg_mat4 ring = dg_mat4_mul(dg_mat4_translate(dg_v3(1.1f, 0.1f, -0.3f)),
                               dg_mat4_mul(dg_mat4_rotate(dg_v3(0, 1, 0), p->time), dg_mat4_rotate(dg_v3(1, 0, 0), 1.1f)));
    dg_shadow_caster casters[3] = {{.mesh = s->hill, .model = hill}, {.mesh = s->suzanne, .model = monkey},
                                   {.mesh = s->torus, .model = ring}};
    dg_shadow_view view;
    memset(&view, 0, sizeof view);
    view.center = dg_v3(0, -0.3f, 0);
    view.radius = 2.8f;
    /* arg "no_shadows": the same draws without the shadow map, to time it alone */
    bool shadows = !no_shadows(p);
    if (r == DG_OK && shadows) r = dg_shadow_map_render(s->map, &view, casters, 3);
    if (r == DG_OK && shadows) r = dg_set_shadow_map(ctx, s->map);
    dg_material mats[3];
    for (int i = 0; i < 3; ++i) mats[i] = dg_material_default();
    mats[0].diffuse = dg_v4(0.55f, 0.72f, 0.4f, 1);
    mats[1].diffuse = dg_v4(0.85f, 0.55f, 0.3f, 1);
    mats[1].specular = dg_v3(0.4f, 0.4f, 0.4f);
    mats[2].diffuse = dg_v4(0.75f, 0.75f, 0.8f, 1);
    mats[2].specular = dg_v3(0.6f, 0.6f, 0.6f);
    for (int i = 0; i < 3 && r == DG_OK; ++i) {
        dg_draw_desc d;
        memset(&d, 0, sizeof d);
        d.mesh = casters[i].mesh;
        d.model = casters[i].model;
        d.material = &mats[i];
        r = dg_draw(ctx, &d);
    }
    dg_set_shadow_map(ctx, NULL);
    return r;
}

static void map_destroy(dg_context *ctx, void *state) {
    map_state *s = state;
    dg_set_shadow_map(ctx, NULL);
    dg_shadow_map_destroy(s->map);
    dg_mesh_destroy(s->suzanne);
    dg_mesh_destroy(s->torus);
    dg_mesh_destroy(s->hill);
}

static const dgs_scene k_map = {
    .name = "shadow_map",
    .title = "Shadow map with PCF (shader backend): Suzanne and a torus over a curved hill, moving sun",
    .group = "effects",
    .profiles = DGS_SHADER,
    .gallery_frames = 6,
    .gallery_save_every = 2,
    .animate = true,
    .bench = true,
    .gallery_pair = true,
    .gallery_still_frame = 12, /* the sun behind the camera's left: the shadows fall towards it */
    .state_size = sizeof(map_state),
    .init = map_init,
    .frame = map_frame,
    .destroy = map_destroy,
};

void dgs_register_effect_shadow(void) {
    dgs_register(&k_floor);
    dgs_register(&k_planar);
    dgs_register(&k_map);
}
