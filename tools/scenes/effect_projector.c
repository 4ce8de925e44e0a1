/* Projective texture lighting: a slide projector circling Suzanne.
 *  - projector_suzanne: the reference scene (lit_suzanne: same camera,
 *    light, material, motion) plus a moving projector in add mode, so the
 *    bench ratio to lit_suzanne is the projector's own cost;
 *  - projector_room: Suzanne on a floor before a wall, the slide thrown
 *    across all three by a projector moving round them (add mode);
 *  - projector_dark_room: the same lit only through the slide (modulate,
 *    with distance attenuation).
 * The bench baseline (DGS_ARG_BASELINE) draws the same frames without the
 * projector; the viewer's projector_fov control sets the field of view. */
#include "scene.h"

#include <math.h>
#include <string.h>

typedef struct proj_state {
    dg_mesh *suzanne, *floor, *wall;
    dg_texture *slide;
    dg_projector *proj;
} proj_state;

/* A colour wheel in rings inside a white frame: easy to read on any
 * surface, and its orientation shows (a red-orange marker at the top). */
static dg_result make_slide(dg_context *ctx, dg_texture **out) {
    const int n = 256;
    dg_image img;
    dg_result r = dg_image_alloc(n, n, 4, &img);
    if (r != DG_OK) return r;
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            float u = (x + 0.5f) / n * 2 - 1, v = 1 - (y + 0.5f) / n * 2; /* v up */
            float rad = sqrtf(u * u + v * v), ang = atan2f(v, u);
            float c[3];
            for (int k = 0; k < 3; ++k) c[k] = 0.5f + 0.5f * cosf(ang - 2.0944f * (float)k);
            float ring = 0.55f + 0.45f * cosf(rad * 28.0f);
            for (int k = 0; k < 3; ++k) c[k] *= ring;
            if (rad > 0.92f) c[0] = c[1] = c[2] = 0.05f;
            bool frame = fabsf(u) > 0.94f || fabsf(v) > 0.94f;
            bool marker = v > 0.78f && fabsf(u) < 0.08f;
            uint8_t *o = dg_image_at(&img, x, y);
            for (int k = 0; k < 3; ++k) {
                float val = frame ? 1.0f : marker ? (k == 0 ? 1.0f : k == 1 ? 0.45f : 0.1f) : c[k];
                o[k] = (uint8_t)(val * 255.0f + 0.5f);
            }
            o[3] = 255;
        }
    dg_texture_desc td;
    memset(&td, 0, sizeof td);
    td.wrap = DG_WRAP_CLAMP;
    r = dg_texture_from_image(ctx, &img, &td, out);
    dg_image_free(&img);
    return r;
}

static dg_result make_plane(dg_context *ctx, float size, dg_mesh **out) {
    dg_mesh_data md;
    dg_result r = dg_mesh_data_plane(size, 8, 1.0f, &md);
    if (r != DG_OK) return r;
    r = dg_mesh_create(ctx, &md, out);
    dg_mesh_data_free(&md);
    return r;
}

/* The projector's pose at scene time t: swinging round in front of the
 * wall, aimed past Suzanne so the slide falls on her, the floor and the wall. */
static void pose(float t, dg_vec3 *pos, dg_vec3 *target) {
    float a = 0.9f * sinf(0.8f * t) + 0.5f;
    *pos = dg_v3(4.0f * sinf(a), 1.8f, 4.0f * cosf(a));
    *target = dg_v3(0.0f, 0.0f, -0.6f);
}

static dg_result proj_init_mode(dg_context *ctx, proj_state *s, const dgs_params *p, bool room, dg_projector_mode mode,
                                bool attenuation) {
    dg_result r = dgs_load_suzanne(ctx, p, &s->suzanne);
    /* wider than the view: the room shows no edge of its floor or wall */
    if (r == DG_OK && room) r = make_plane(ctx, 20.0f, &s->floor);
    if (r == DG_OK && room) r = make_plane(ctx, 20.0f, &s->wall);
    if (r == DG_OK) r = make_slide(ctx, &s->slide);
    if (r != DG_OK) return r;
    dg_projector_desc d;
    memset(&d, 0, sizeof d);
    pose(0, &d.position, &d.target);
    d.up = dg_v3(0, 1, 0);
    /* modulate lights only what the slide covers: a wide slide so the dark
     * room is seen, not guessed (its still averaged 8/255 at 34 degrees) */
    d.fovy_deg = !room ? 26.0f : mode == DG_PROJECTOR_MODULATE ? 64.0f : 34.0f;
    d.aspect = 1.0f;
    d.slide = s->slide;
    d.mode = mode;
    d.intensity = mode == DG_PROJECTOR_ADD ? 0.9f : 2.8f;
    d.attenuation = attenuation;
    d.constant_attenuation = 0.2f;
    d.quadratic_attenuation = 0.08f;
    return dg_projector_create(ctx, &d, &s->proj);
}

static dg_result init_suzanne(dg_context *c, void *s, const dgs_params *p) {
    return proj_init_mode(c, s, p, false, DG_PROJECTOR_ADD, false);
}
static dg_result init_room(dg_context *c, void *s, const dgs_params *p) {
    return proj_init_mode(c, s, p, true, DG_PROJECTOR_ADD, false);
}
static dg_result init_dark(dg_context *c, void *s, const dgs_params *p) {
    return proj_init_mode(c, s, p, true, DG_PROJECTOR_MODULATE, true);
}

/* The bench baseline: the same frame without the projector attached. */
static const dg_projector *attached(const proj_state *s, const dgs_params *p) {
    return DGS_IS_BASELINE(p) ? NULL : s->proj;
}

/* Per frame: the new pose, and the viewer's field of view if it set one. */
static dg_result move_projector(proj_state *s, const dgs_params *p) {
    dg_vec3 pos, target;
    pose(p->time, &pos, &target);
    dg_result r = dg_projector_set_pose(s->proj, pos, target, dg_v3(0, 1, 0));
    float fov = p->controls ? p->controls->projector_fov : 0.0f;
    if (r == DG_OK && fov > 0) {
        dg_projector_desc d;
        dg_projector_get_desc(s->proj, &d);
        if (d.fovy_deg != fov) {
            d.fovy_deg = fov;
            d.slide = NULL; /* keep it: no copy again */
            r = dg_projector_update(s->proj, &d);
        }
    }
    return r;
}

/* lit_suzanne's frame with the projector attached. */
static dg_result frame_suzanne(dg_context *ctx, void *state, const dgs_params *p) {
    proj_state *s = state;
    dg_result r = move_projector(s, p);
    if (r != DG_OK) return r;
    dg_clear(ctx, 0.12f, 0.13f, 0.16f, 1.0f);
    dgs_reference_camera(ctx, p);
    dgs_reference_light(ctx);
    dg_material m = dgs_reference_material();
    dg_draw_desc d = dgs_reference_draw(s->suzanne, &m, p);
    d.projector = attached(s, p);
    return dg_draw(ctx, &d);
}

static dg_result frame_room(dg_context *ctx, void *state, const dgs_params *p) {
    proj_state *s = state;
    dg_result r = move_projector(s, p);
    if (r != DG_OK) return r;
    dg_projector_desc pd;
    dg_projector_get_desc(s->proj, &pd);
    bool dark = pd.mode == DG_PROJECTOR_MODULATE;
    dg_clear(ctx, 0.05f, 0.05f, 0.07f, 1.0f);
    dgs_orbit_camera(ctx, p, -0.1f, 0.26f, 7.2f); /* the slide whole wherever the projector swings */
    dg_light light;
    memset(&light, 0, sizeof light);
    light.direction = dg_v3(-0.3f, -1.0f, -0.5f);
    light.color = dark ? dg_v3(0.7f, 0.7f, 0.7f) : dg_v3(0.35f, 0.35f, 0.38f);
    light.ambient = dark ? dg_v3(0.3f, 0.3f, 0.3f) : dg_v3(0.12f, 0.12f, 0.14f);
    dg_set_light(ctx, &light);
    dg_material floor_m = dg_material_default(), wall_m = dg_material_default(), suz_m = dg_material_default();
    floor_m.diffuse = dg_v4(0.75f, 0.72f, 0.68f, 1.0f);
    wall_m.diffuse = dg_v4(0.7f, 0.74f, 0.8f, 1.0f);
    suz_m.diffuse = dg_v4(0.85f, 0.85f, 0.85f, 1.0f);
    suz_m.specular = dg_v3(0.3f, 0.3f, 0.3f);
    dg_draw_desc d;
    memset(&d, 0, sizeof d);
    d.projector = attached(s, p);
    d.mesh = s->floor;
    d.material = &floor_m;
    d.model = dg_mat4_translate(dg_v3(0, -1.0f, 0));
    r = dg_draw(ctx, &d);
    d.mesh = s->wall;
    d.material = &wall_m;
    d.model = dg_mat4_mul(dg_mat4_translate(dg_v3(0, 5.0f, -3.0f)), dg_mat4_rotate(dg_v3(1, 0, 0), 0.5f * DG_PI));
    if (r == DG_OK) r = dg_draw(ctx, &d);
    d.mesh = s->suzanne;
    d.material = &suz_m;
    d.model = dg_mat4_rotate(dg_v3(0, 1, 0), 0.4f * p->time);
    if (r == DG_OK) r = dg_draw(ctx, &d);
    return r;
}

static void proj_destroy(dg_context *ctx, void *state) {
    (void)ctx;
    proj_state *s = state;
    dg_projector_destroy(s->proj);
    dg_texture_destroy(s->slide);
    dg_mesh_destroy(s->suzanne);
    dg_mesh_destroy(s->floor);
    dg_mesh_destroy(s->wall);
}

static const dgs_scene k_suzanne = {
    .name = "projector_suzanne",
    .title = "Slide projector (add) circling the lit Suzanne",
    .group = "effects",
    .profiles = DGS_ALL,
    .gallery_frames = 1,
    .bench = true,
    .has_baseline = true,
    .state_size = sizeof(proj_state),
    .init = init_suzanne,
    .frame = frame_suzanne,
    .destroy = proj_destroy,
};

static const dgs_scene k_room = {
    .name = "projector_room",
    .title = "Slide projector (add) moving round Suzanne, a floor and a wall",
    .group = "effects",
    .profiles = DGS_ALL,
    .gallery_frames = 36,
    .gallery_save_every = 6,
    .animate = true,
    .bench = true,
    .has_baseline = true,
    .gallery_still_frame = 1, /* the slide facing the room; at the end of the swing it runs off the left */
    .state_size = sizeof(proj_state),
    .init = init_room,
    .frame = frame_room,
    .destroy = proj_destroy,
};

static const dgs_scene k_dark = {
    .name = "projector_dark_room",
    .title = "Slide projector (modulate, distance attenuation): the room seen only through the slide",
    .group = "effects",
    .profiles = DGS_ALL,
    .gallery_frames = 1,
    .bench = false,
    .has_baseline = true,
    .state_size = sizeof(proj_state),
    .init = init_dark,
    .frame = frame_room,
    .destroy = proj_destroy,
};

void dgs_register_effect_projector(void) {
    dgs_register(&k_suzanne);
    dgs_register(&k_room);
    dgs_register(&k_dark);
}
