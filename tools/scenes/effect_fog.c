/* Fog: a row of Suzannes receding into linear, exp and exp2 fog. */
#include "scene.h"

#include <string.h>

typedef struct fog_state {
    dg_mesh *suzanne, *floor;
} fog_state;

static dg_result fog_init(dg_context *ctx, void *state, const dgs_params *p) {
    fog_state *s = state;
    dg_result r = dgs_load_suzanne(ctx, p, &s->suzanne);
    if (r != DG_OK) return r;
    dg_mesh_data md;
    r = dg_mesh_data_plane(60.0f, 8, 30.0f, &md);
    if (r != DG_OK) return r;
    r = dg_mesh_create(ctx, &md, &s->floor);
    dg_mesh_data_free(&md);
    return r;
}

static dg_result fog_draw(dg_context *ctx, fog_state *s, const dgs_params *p, dg_fog_mode mode) {
    const dg_vec3 fog_color = {0.62f, 0.66f, 0.72f};
    dg_clear(ctx, fog_color.x, fog_color.y, fog_color.z, 1.0f);
    float aspect = (float)p->width / (float)p->height;
    /* the nearest Suzanne whole in the frame, the row fading into the fog behind her */
    dg_set_camera_look_at(ctx, dg_v3(2.2f, 1.3f, 6.6f), dg_v3(-0.6f, -0.1f, -5.0f), dg_v3(0, 1, 0), 45.0f, aspect, 0.1f,
                          100.0f);
    dg_light light;
    memset(&light, 0, sizeof light);
    light.direction = dg_v3(-0.3f, -1.0f, -0.4f);
    light.ambient = dg_v3(0.25f, 0.25f, 0.25f);
    dg_set_light(ctx, &light);
    dg_fog fog;
    memset(&fog, 0, sizeof fog);
    fog.mode = mode;
    fog.color = fog_color;
    fog.start = 2.0f;
    fog.end = 22.0f;
    fog.density = mode == DG_FOG_EXP ? 0.12f : 0.09f;
    dg_result r = DGS_IS_BASELINE(p) ? dg_set_fog(ctx, NULL) : dg_set_fog(ctx, &fog);
    dg_material m = dg_material_default();
    m.diffuse = dg_v4(0.8f, 0.35f, 0.25f, 1.0f);
    m.specular = dg_v3(0.4f, 0.4f, 0.4f);
    dg_material floor_m = dg_material_default();
    floor_m.diffuse = dg_v4(0.45f, 0.55f, 0.4f, 1.0f);
    dg_draw_desc d;
    memset(&d, 0, sizeof d);
    d.mesh = s->floor;
    d.material = &floor_m;
    d.model = dg_mat4_translate(dg_v3(0, -1.0f, -10.0f));
    if (r == DG_OK) r = dg_draw(ctx, &d);
    for (int i = 0; i < 8 && r == DG_OK; ++i) {
        d.mesh = s->suzanne;
        d.material = &m;
        d.model = dg_mat4_mul(dg_mat4_translate(dg_v3((i % 2 ? 1.2f : -1.2f), 0, 1.0f - 3.0f * i)),
                              dg_mat4_rotate(dg_v3(0, 1, 0), 0.5f * p->time + 0.3f * i));
        r = dg_draw(ctx, &d);
    }
    dg_set_fog(ctx, NULL);
    return r;
}

static dg_result fog_linear(dg_context *c, void *s, const dgs_params *p) { return fog_draw(c, s, p, DG_FOG_LINEAR); }
static dg_result fog_exp(dg_context *c, void *s, const dgs_params *p) { return fog_draw(c, s, p, DG_FOG_EXP); }
static dg_result fog_exp2(dg_context *c, void *s, const dgs_params *p) { return fog_draw(c, s, p, DG_FOG_EXP2); }

static void fog_destroy(dg_context *ctx, void *state) {
    (void)ctx;
    fog_state *s = state;
    dg_mesh_destroy(s->suzanne);
    dg_mesh_destroy(s->floor);
}

#define FOG_SCENE(id, fn, title_)                                                                           \
    static const dgs_scene id = {.name = #id, .title = title_, .group = "effects", .profiles = DGS_ALL,     \
                                 .gallery_frames = 1, .bench = true, .has_baseline = true, .state_size = sizeof(fog_state),       \
                                 .init = fog_init, .frame = fn, .destroy = fog_destroy}
FOG_SCENE(fog_linear_scene, fog_linear, "Fog, linear (start 2, end 22)");
FOG_SCENE(fog_exp_scene, fog_exp, "Fog, exp (density 0.12)");
FOG_SCENE(fog_exp2_scene, fog_exp2, "Fog, exp2 (density 0.09)");

/* The classic table's case: the reference lit Suzanne (camera, light,
 * material and motion of "lit_suzanne") in linear fog over her own depth,
 * so that the back of the head fades into the fog colour. */
static dg_result fog_suzanne(dg_context *ctx, void *state, const dgs_params *p) {
    fog_state *s = state;
    const dg_vec3 fog_color = {0.55f, 0.6f, 0.68f};
    dg_clear(ctx, fog_color.x, fog_color.y, fog_color.z, 1.0f);
    dgs_reference_camera(ctx, p);
    dgs_reference_light(ctx);
    dg_fog fog;
    memset(&fog, 0, sizeof fog);
    fog.mode = DG_FOG_LINEAR;
    fog.color = fog_color;
    fog.start = 2.4f;
    fog.end = 4.6f;
    dg_result r = DGS_IS_BASELINE(p) ? dg_set_fog(ctx, NULL) : dg_set_fog(ctx, &fog);
    dg_material m = dgs_reference_material();
    dg_draw_desc d = dgs_reference_draw(s->suzanne, &m, p);
    if (r == DG_OK) r = dg_draw(ctx, &d);
    dg_set_fog(ctx, NULL);
    return r;
}
FOG_SCENE(fog_suzanne_scene, fog_suzanne, "Fog, linear over the reference Suzanne (start 2.4, end 4.6)");

void dgs_register_effect_fog(void) {
    dgs_register(&fog_suzanne_scene);
    dgs_register(&fog_linear_scene);
    dgs_register(&fog_exp_scene);
    dgs_register(&fog_exp2_scene);
}
