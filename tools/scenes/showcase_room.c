/* The showcase: every effect and the fire in one room (1280x720 in the
 * gallery), on every profile.
 *  - brick walls, bump-mapped (DOT3 texture combine on ES 1.1);
 *  - Suzanne in polished gold reflecting the room through a dynamic cube
 *    map rendered from her centre each frame (cube-map texgen on ES 1.1);
 *  - a slide projector throwing its slide onto the back wall;
 *  - Suzanne's planar shadows on the floor and the walls, and on ES 2+ a
 *    shadow map for the pedestal, the brazier and the swinging ball;
 *  - fire and smoke from the Stable Fluids solver (GPU engine on ES 2+, the
 *    CPU engine on ES 1.1), drawn on a quad above a brazier; a ball swings
 *    through the flame and pushes the smoke (injected as a moving obstacle);
 *  - embers: additive billboards rising from the fire;
 *  - exp2 fog, and a camera swaying round the room.
 * dgs_params.arg turns parts off (tools/common/showcase.h). */
#include "showcase.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

const char *const dgs_showcase_parts[DGS_SHOWCASE_PART_COUNT] = {"bump",       "envmap", "projector", "shadows",
                                                                  "shadow_map", "billboards", "fog",    "fire"};

#define HALF 2.5f     /* room half-width (x) and half-depth (z) */
#define FLOOR_Y -1.0f
#define EMBERS 48
#define GRID_W 64     /* the fire's grid: the quad's 2:3 */
#define GRID_H 96

static const dg_vec3 k_suzanne_pos = {-0.1f, 0.38f, -0.7f};
static const float k_suzanne_scale = 0.78f;
static const dg_vec3 k_fire_base = {1.45f, -0.5f, -1.5f}; /* bottom centre of the fire quad */
static const float k_fire_w = 1.2f, k_fire_h = 1.8f;
static const dg_vec3 k_brazier_pos = {1.45f, -0.75f, -1.5f};
static const dg_vec3 k_pedestal_pos = {0.0f, -0.7f, -0.7f};
static const dg_vec3 k_light_pos = {2.0f, 3.3f, 1.6f};
static const dg_vec3 k_proj_pos = {-1.9f, 1.7f, 1.8f}, k_proj_target = {-1.2f, 1.75f, -HALF};
static const float k_proj_fov = 22.0f;

typedef struct room {
    dg_mesh *suzanne, *wall, *floor_mesh, *pedestal, *brazier, *ball, *quad;
    dg_mesh_data ball_data; /* injected into the fire's grid */
    dg_texture *floor_tex, *brick_tex, *slide, *ember_tex;
    dg_bumpmap *bricks;
    dg_envmap *mirror;
    dg_projector *projector;
    dg_shadow_map *map;     /* ES 2+ */
    dg_fluid2d *fire;
    dg_render_target *fire_rt;
    dg_billboard_batch *embers;
    bool on[DGS_SHOWCASE_PART_COUNT];
    float time;
    bool fire_drawn;        /* the fire texture holds this frame's flame */
} room;

enum { BUMP, ENVMAP, PROJECTOR, SHADOWS, SHADOW_MAP, BILLBOARDS, FOG, FIRE };

static void read_parts(const dgs_params *p, bool on[DGS_SHOWCASE_PART_COUNT]) {
    for (int i = 0; i < DGS_SHOWCASE_PART_COUNT; ++i) {
        char word[32];
        snprintf(word, sizeof word, "no_%s", dgs_showcase_parts[i]);
        on[i] = !DGS_IS_BASELINE(p);
        if (p->arg) {
            /* whole words only: "no_shadows" must not turn off "shadow_map" */
            for (const char *s = strstr(p->arg, word); s; s = strstr(s + 1, word)) {
                bool start = s == p->arg || s[-1] == ' ' || s[-1] == ',';
                char end = s[strlen(word)];
                if (start && (end == '\0' || end == ' ' || end == ',')) on[i] = false;
            }
        }
    }
}

/* ---- content --------------------------------------------------------------- */

/* The slide: a colour wheel in rings inside a white frame, an arrow up. */
static dg_result make_slide(dg_context *ctx, dg_texture **out) {
    const int n = 256;
    dg_image img;
    dg_result r = dg_image_alloc(n, n, 4, &img);
    if (r != DG_OK) return r;
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            float u = (x + 0.5f) / n * 2 - 1, v = 1 - (y + 0.5f) / n * 2;
            float rad = sqrtf(u * u + v * v), ang = atan2f(v, u);
            float c[3];
            for (int k = 0; k < 3; ++k) c[k] = (0.5f + 0.5f * cosf(ang - 2.0944f * (float)k)) * (0.55f + 0.45f * cosf(rad * 22.0f));
            if (rad > 0.9f) c[0] = c[1] = c[2] = 0.0f;
            bool frame = fabsf(u) > 0.93f || fabsf(v) > 0.93f;
            bool arrow = v > 0.2f && v < 0.75f && fabsf(u) < 0.08f * (0.75f - v) / 0.55f + 0.03f;
            uint8_t *o = dg_image_at(&img, x, y);
            for (int k = 0; k < 3; ++k) o[k] = (uint8_t)((frame || arrow ? 1.0f : c[k]) * 255.0f + 0.5f);
            o[3] = 255;
        }
    r = dg_texture_from_image(ctx, &img, &(dg_texture_desc){.wrap = DG_WRAP_CLAMP}, out);
    dg_image_free(&img);
    return r;
}

/* An ember: a soft round glow, premultiplied (colour = alpha). */
static dg_result make_ember(dg_context *ctx, dg_texture **out) {
    const int n = 32;
    dg_image img;
    dg_result r = dg_image_alloc(n, n, 4, &img);
    if (r != DG_OK) return r;
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            float u = (x + 0.5f) / n * 2 - 1, v = (y + 0.5f) / n * 2 - 1;
            float a = 1.0f - sqrtf(u * u + v * v);
            a = a < 0 ? 0 : a * a;
            uint8_t *o = dg_image_at(&img, x, y);
            o[0] = o[1] = o[2] = o[3] = (uint8_t)(a * 255.0f + 0.5f);
        }
    r = dg_texture_from_image(ctx, &img, &(dg_texture_desc){.wrap = DG_WRAP_CLAMP}, out);
    dg_image_free(&img);
    return r;
}

static dg_result mesh_from(dg_context *ctx, dg_result r, dg_mesh_data *md, dg_mesh **out, bool keep) {
    if (r != DG_OK) return r;
    r = dg_mesh_create(ctx, md, out);
    if (!keep) dg_mesh_data_free(md);
    return r;
}

/* The fire's quad: [-0.5, 0.5] x [0, 1] in the XY plane facing +Z, uv (0,0)
 * at the bottom left as the fire's render target has it. */
static dg_result make_quad(dg_context *ctx, dg_mesh **out) {
    dg_vertex v[4];
    memset(v, 0, sizeof v);
    const float xy[4][2] = {{-0.5f, 0}, {0.5f, 0}, {0.5f, 1}, {-0.5f, 1}};
    for (int i = 0; i < 4; ++i) {
        v[i].position[0] = xy[i][0];
        v[i].position[1] = xy[i][1];
        v[i].normal[2] = 1;
        v[i].uv[0] = xy[i][0] + 0.5f;
        v[i].uv[1] = xy[i][1];
        v[i].tangent[0] = v[i].tangent[3] = 1;
    }
    uint32_t idx[6] = {0, 1, 2, 0, 2, 3};
    dg_mesh_data md = {.vertices = v, .vertex_count = 4, .indices = idx, .index_count = 6};
    return dg_mesh_create(ctx, &md, out);
}

static void room_scene(dg_context *ctx, const dg_mat4 *view, const dg_mat4 *proj, void *user);

static dg_result room_init(dg_context *ctx, void *state, const dgs_params *p) {
    room *s = state;
    read_parts(p, s->on);
    bool shader = dg_context_backend(ctx) == DG_BACKEND_SHADER;
    dg_result r = dgs_load_suzanne(ctx, p, &s->suzanne);
    dg_mesh_data md;
    if (r == DG_OK) r = mesh_from(ctx, dg_mesh_data_plane(2 * HALF, 16, 2.5f, &md), &md, &s->wall, false);
    if (r == DG_OK) r = mesh_from(ctx, dg_mesh_data_plane(2 * HALF, 16, 5.0f, &md), &md, &s->floor_mesh, false);
    if (r == DG_OK) r = mesh_from(ctx, dg_mesh_data_cube(0.6f, &md), &md, &s->pedestal, false);
    if (r == DG_OK) r = mesh_from(ctx, dg_mesh_data_cylinder(0.28f, 0.5f, 24, &md), &md, &s->brazier, false);
    if (r == DG_OK) r = mesh_from(ctx, dg_mesh_data_sphere(0.17f, 24, 14, &s->ball_data), &s->ball_data, &s->ball, true);
    if (r == DG_OK) r = make_quad(ctx, &s->quad);
    const uint8_t a[4] = {170, 160, 140, 255}, b[4] = {70, 66, 60, 255};
    dg_image img;
    if (r == DG_OK) r = dg_image_checker(64, 64, 2, a, b, &img);
    if (r == DG_OK) {
        r = dg_texture_from_image(ctx, &img, &(dg_texture_desc){.mipmaps = true}, &s->floor_tex);
        dg_image_free(&img);
    }
    dg_image height, colour;
    memset(&height, 0, sizeof height);
    memset(&colour, 0, sizeof colour);
    if (r == DG_OK) r = dgs_brick_images(&height, &colour);
    if (r == DG_OK) r = dg_texture_from_image(ctx, &colour, &(dg_texture_desc){.mipmaps = true}, &s->brick_tex);
    if (r == DG_OK) {
        dg_bumpmap_desc bd = {.height_map = &height, .gen = {.strength = 3.0f}};
        r = dg_bumpmap_create(ctx, &bd, &s->bricks);
    }
    dg_image_free(&height);
    dg_image_free(&colour);
    if (r == DG_OK) r = make_slide(ctx, &s->slide);
    if (r == DG_OK) r = make_ember(ctx, &s->ember_tex);
    if (r == DG_OK) {
        dg_projector_desc d = {.position = k_proj_pos, .target = k_proj_target, .up = {0, 1, 0}, .fovy_deg = k_proj_fov,
                               .aspect = 1.0f, .slide = s->slide, .mode = DG_PROJECTOR_ADD, .intensity = 0.7f};
        r = dg_projector_create(ctx, &d, &s->projector);
    }
    if (r == DG_OK) {
        dg_envmap_desc d = {.kind = DG_ENVMAP_CUBE, .dynamic = true, .size = 128, .draw_scene = room_scene, .user = s,
                            .znear = 0.05f, .zfar = 30.0f, .clear_color = {0.05f, 0.05f, 0.07f, 1}, .strength = 0.55f};
        r = dg_envmap_create(ctx, &d, &s->mirror);
    }
    if (r == DG_OK && shader) r = dg_shadow_map_create(ctx, &(dg_shadow_map_desc){.size = 1024, .pcf_width = 3}, &s->map);
    if (r == DG_OK) {
        dg_fluid2d_desc d = dg_fluid2d_desc_default();
        d.width = GRID_W;
        d.height = GRID_H;
        float k = (float)GRID_W / 128.0f; /* the fluid2d_fire scene's forces, scaled to this grid */
        d.params.vorticity = 0.35f;
        d.params.buoyancy_temperature = 30.0f * k;
        d.params.velocity_dissipation = 0.2f;
        d.params.temperature_dissipation = 3.0f;
        d.params.dye_dissipation = 0.35f;
        d.params.fuel_dissipation = 0.3f;
        d.params.burn_rate = 2.5f;
        d.params.ignition_temperature = 0.25f;
        d.params.burn_heat = 1.0f;
        d.params.burn_smoke = 0.8f;
        d.params.smoke_color = dg_v3(0.3f, 0.29f, 0.28f);
        d.params.open_edges = DG_FLUID2D_OPEN_TOP;
        r = dg_fluid2d_create(ctx, &d, &s->fire);
    }
    if (r == DG_OK)
        r = dg_render_target_create(ctx, &(dg_render_target_desc){.width = 2 * GRID_W, .height = 2 * GRID_H, .no_depth = true,
                                                                  .filter = DG_FILTER_LINEAR},
                                    &s->fire_rt);
    if (r == DG_OK) r = dg_billboard_batch_create(ctx, &(dg_billboard_batch_desc){.capacity = EMBERS}, &s->embers);
    return r;
}

/* ---- motion ---------------------------------------------------------------- */

static void camera_at(float t, const dgs_params *p, dg_vec3 *eye, dg_vec3 *target) {
    float a = 0.32f * sinf(0.21f * t) + 0.12f;
    float yaw = p->controls ? p->controls->yaw : 0, pitch = p->controls ? p->controls->pitch : 0;
    float dist = 5.0f * (p->controls && p->controls->zoom > 0 ? p->controls->zoom : 1.0f);
    a += yaw;
    *target = dg_v3(0.2f, 0.3f, -1.0f);
    *eye = dg_v3(target->x + dist * sinf(a), 1.1f + 0.25f * sinf(0.33f * t) + 3.0f * pitch, target->z + dist * cosf(a));
}

static void set_camera(dg_context *ctx, const dgs_params *p) {
    dg_vec3 eye, target;
    camera_at(p->time, p, &eye, &target);
    float aspect = p->height > 0 ? (float)p->width / (float)p->height : 16.0f / 9.0f;
    dg_set_camera_look_at(ctx, eye, target, dg_v3(0, 1, 0), 50.0f, aspect, 0.1f, 40.0f);
}

static dg_mat4 ball_model(float t) {
    dg_vec3 c = dg_v3(k_fire_base.x + 0.62f * sinf(1.4f * t), k_fire_base.y + 0.75f + 0.12f * cosf(2.8f * t), k_fire_base.z);
    return dg_mat4_translate(c);
}

static dg_mat4 suzanne_model(float t) {
    return dg_mat4_mul(dg_mat4_translate(k_suzanne_pos),
                       dg_mat4_mul(dg_mat4_rotate(dg_v3(0, 1, 0), 0.5f * sinf(0.45f * t) + 0.25f),
                                   dg_mat4_scale(dg_v3(k_suzanne_scale, k_suzanne_scale, k_suzanne_scale))));
}

static dg_mat4 fire_model(void) {
    return dg_mat4_mul(dg_mat4_translate(k_fire_base), dg_mat4_scale(dg_v3(k_fire_w, k_fire_h, 1)));
}

/* World -> the fire grid's clip space: the quad's rectangle onto NDC. */
static dg_mat4 fire_grid_matrix(void) {
    return dg_mat4_mul(dg_mat4_scale(dg_v3(2.0f / k_fire_w, 2.0f / k_fire_h, 1.0f)),
                       dg_mat4_translate(dg_v3(-k_fire_base.x, -(k_fire_base.y + 0.5f * k_fire_h), -k_fire_base.z)));
}

/* The walls: the XZ plane stood up, each facing into the room. */
static void wall_models(dg_mat4 m[3]) {
    float cy = FLOOR_Y + HALF;
    m[0] = dg_mat4_mul(dg_mat4_translate(dg_v3(0, cy, -HALF)), dg_mat4_rotate(dg_v3(1, 0, 0), DG_PI / 2));
    m[1] = dg_mat4_mul(dg_mat4_translate(dg_v3(-HALF, cy, 0)),
                       dg_mat4_mul(dg_mat4_rotate(dg_v3(0, 1, 0), DG_PI / 2), dg_mat4_rotate(dg_v3(1, 0, 0), DG_PI / 2)));
    m[2] = dg_mat4_mul(dg_mat4_translate(dg_v3(HALF, cy, 0)),
                       dg_mat4_mul(dg_mat4_rotate(dg_v3(0, 1, 0), -DG_PI / 2), dg_mat4_rotate(dg_v3(1, 0, 0), DG_PI / 2)));
}

static dg_light room_light(void) {
    dg_light l;
    memset(&l, 0, sizeof l);
    l.type = DG_LIGHT_POINT;
    l.position = k_light_pos;
    l.color = dg_v3(1.0f, 0.93f, 0.82f);
    l.ambient = dg_v3(0.2f, 0.2f, 0.24f);
    l.constant_attenuation = 0.9f;
    l.linear_attenuation = 0.03f;
    return l;
}

/* ---- drawing --------------------------------------------------------------- */

/* The room without Suzanne (what her cube map sees), or with the view's
 * effects (bump mapping, the projector) when `full`. */
static dg_result draw_room(dg_context *ctx, room *s, bool full) {
    dg_mat4 walls[3];
    wall_models(walls);
    const dg_projector *proj = full && s->on[PROJECTOR] ? s->projector : NULL;
    dg_material brick = dg_material_default();
    brick.diffuse = dg_v4(1, 1, 1, 1);
    brick.specular = dg_v3(0.12f, 0.12f, 0.12f);
    brick.shininess = 24;
    brick.texture = s->brick_tex;
    dg_result r = DG_OK;
    for (int i = 0; i < 3 && r == DG_OK; ++i)
        r = dg_draw(ctx, &(dg_draw_desc){.mesh = s->wall, .model = walls[i], .material = &brick,
                                         .bump = full && s->on[BUMP] ? s->bricks : NULL, .projector = proj});
    dg_material floor_m = dg_material_default();
    floor_m.diffuse = dg_v4(0.95f, 0.95f, 0.95f, 1);
    floor_m.specular = dg_v3(0.2f, 0.2f, 0.2f);
    floor_m.texture = s->floor_tex;
    if (r == DG_OK)
        r = dg_draw(ctx, &(dg_draw_desc){.mesh = s->floor_mesh, .model = dg_mat4_translate(dg_v3(0, FLOOR_Y, 0)),
                                         .material = &floor_m, .projector = proj});
    dg_material stone = dg_material_default();
    stone.diffuse = dg_v4(0.55f, 0.56f, 0.6f, 1);
    stone.specular = dg_v3(0.2f, 0.2f, 0.2f);
    if (r == DG_OK)
        r = dg_draw(ctx, &(dg_draw_desc){.mesh = s->pedestal,
                                         .model = dg_mat4_mul(dg_mat4_translate(k_pedestal_pos), dg_mat4_scale(dg_v3(1, 1, 1))),
                                         .material = &stone, .projector = proj});
    dg_material iron = dg_material_default();
    iron.diffuse = dg_v4(0.22f, 0.2f, 0.2f, 1);
    iron.specular = dg_v3(0.5f, 0.45f, 0.4f);
    iron.shininess = 40;
    if (r == DG_OK) r = dg_draw(ctx, &(dg_draw_desc){.mesh = s->brazier, .model = dg_mat4_translate(k_brazier_pos), .material = &iron});
    dg_material ball = dg_material_default();
    ball.diffuse = dg_v4(0.2f, 0.35f, 0.85f, 1);
    ball.specular = dg_v3(0.6f, 0.6f, 0.6f);
    ball.shininess = 64;
    if (r == DG_OK) r = dg_draw(ctx, &(dg_draw_desc){.mesh = s->ball, .model = ball_model(s->time), .material = &ball});
    if (r == DG_OK && s->on[FIRE] && s->fire_drawn) {
        /* the flame: premultiplied, unfogged (fog would tint its clear texels) */
        dg_material flame = dg_material_default();
        flame.diffuse = dg_v4(1, 1, 1, 1);
        flame.texture = dg_render_target_texture(s->fire_rt);
        r = dg_draw(ctx, &(dg_draw_desc){.mesh = s->quad, .model = fire_model(), .material = &flame, .unlit = true,
                                         .no_fog = true, .no_shadow_map = true, .blend = DG_BLEND_PREMULTIPLIED,
                                         .no_depth_write = true});
    }
    return r;
}

static void room_scene(dg_context *ctx, const dg_mat4 *view, const dg_mat4 *proj, void *user) {
    (void)view;
    (void)proj;
    draw_room(ctx, user, false);
}

/* One step of the fire: the burner, the ball through the flame, then the
 * flame drawn into its render target. */
static dg_result fire_step(dg_context *ctx, room *s, const dgs_params *p) {
    float dt = p->dt > 0 ? p->dt : 1.0f / 30.0f;
    dg_fluid2d_splat_desc sp;
    memset(&sp, 0, sizeof sp);
    sp.position = (dg_vec2){(0.5f + 0.03f * sinf(2.3f * p->time)) * GRID_W, 0.07f * GRID_H};
    sp.radius = 0.09f * GRID_W;
    sp.velocity = (dg_vec2){0.0f, 0.12f * GRID_H};
    sp.fuel = 0.35f;
    sp.temperature = 0.35f;
    dg_result r = dg_fluid2d_splat(s->fire, &sp);
    dg_mat4 grid = fire_grid_matrix();
    if (r == DG_OK)
        r = dg_fluid2d_inject_mesh(s->fire, &s->ball_data, dg_mat4_mul(grid, ball_model(p->time - dt)),
                                   dg_mat4_mul(grid, ball_model(p->time)), dt);
    if (r == DG_OK) r = dg_fluid2d_step(s->fire, dt);
    if (r == DG_OK) r = dg_render_target_bind(s->fire_rt);
    if (r != DG_OK) return r;
    dg_set_fog(ctx, NULL);
    dg_clear(ctx, 0, 0, 0, 0);
    dg_fluid2d_render_desc rd = {.density_scale = 3.0f, .fire_temperature = 1.6f, .fire_intensity = 1.15f, .shade = true};
    r = dg_fluid2d_render(s->fire, &rd);
    dg_result rb = dg_context_bind_default(ctx);
    s->fire_drawn = r == DG_OK;
    return r == DG_OK ? rb : r;
}

static dg_result draw_embers(room *s, const dgs_params *p) {
    dg_vec3 pos[EMBERS];
    dg_vec2 size[EMBERS];
    dg_vec4 col[EMBERS];
    for (int i = 0; i < EMBERS; ++i) {
        float phase = (float)i * 0.618034f;
        float life = fmodf(0.45f * p->time + phase, 1.0f);
        float sway = sinf(3.1f * (float)i + 2.0f * p->time * (0.6f + 0.1f * (float)(i % 5)));
        pos[i] = dg_v3(k_fire_base.x + (0.18f + 0.35f * life) * sway, k_fire_base.y + 0.2f + 2.1f * life,
                       k_fire_base.z + 0.15f * cosf(2.7f * (float)i));
        float sz = 0.12f * (1.0f - 0.6f * life);
        size[i] = (dg_vec2){sz, sz};
        float glow = 1.0f - life;
        col[i] = dg_v4(1.0f * glow, (0.55f - 0.3f * life) * glow, 0.15f * glow * glow, glow);
    }
    dg_billboard_data d = {.positions = pos, .sizes = size, .colors = col};
    dg_result r = dg_billboard_batch_set(s->embers, EMBERS, &d);
    if (r == DG_OK)
        r = dg_billboard_batch_draw(s->embers, &(dg_billboard_draw_desc){.texture = s->ember_tex, .blend = DG_BLEND_ADD,
                                                                          .no_fog = true, .no_depth_write = true});
    return r;
}

static dg_result room_frame(dg_context *ctx, void *state, const dgs_params *p) {
    room *s = state;
    read_parts(p, s->on);
    s->time = p->time;
    bool shader = dg_context_backend(ctx) == DG_BACKEND_SHADER;
    dg_result r = s->on[FIRE] ? fire_step(ctx, s, p) : DG_OK;
    dg_light light = room_light();
    if (r == DG_OK) r = dg_set_light(ctx, &light);
    dg_fog fog = {.mode = DG_FOG_EXP2, .color = {0.05f, 0.05f, 0.07f}, .density = 0.12f};
    if (r == DG_OK) r = dg_set_fog(ctx, s->on[FOG] ? &fog : NULL);
    /* the shadow map: the pedestal, the brazier and the ball (Suzanne casts planar shadows) */
    bool mapped = shader && s->map && s->on[SHADOW_MAP];
    if (r == DG_OK && mapped) {
        dg_shadow_caster casters[3] = {{.mesh = s->pedestal, .model = dg_mat4_translate(k_pedestal_pos)},
                                       {.mesh = s->brazier, .model = dg_mat4_translate(k_brazier_pos)},
                                       {.mesh = s->ball, .model = ball_model(p->time)}};
        dg_shadow_view view = {.center = dg_v3(0.6f, -0.4f, -1.0f), .radius = 1.9f};
        r = dg_shadow_map_render(s->map, &view, casters, 3);
    }
    if (r == DG_OK) r = dg_set_shadow_map(ctx, mapped ? s->map : NULL);
    if (r == DG_OK && s->on[ENVMAP]) r = dg_envmap_update(s->mirror, k_suzanne_pos);
    if (r == DG_OK) r = dg_context_bind_default(ctx);
    dg_clear(ctx, 0.05f, 0.05f, 0.07f, 1.0f);
    set_camera(ctx, p);
    if (r == DG_OK) r = draw_room(ctx, s, true);
    dg_material gold = dg_material_default();
    gold.diffuse = dg_v4(0.8f, 0.58f, 0.25f, 1);
    gold.specular = dg_v3(0.7f, 0.62f, 0.45f);
    gold.shininess = 60;
    dg_mat4 monkey = suzanne_model(p->time);
    if (r == DG_OK)
        r = dg_draw(ctx, &(dg_draw_desc){.mesh = s->suzanne, .model = monkey, .material = &gold,
                                         .envmap = s->on[ENVMAP] ? s->mirror : NULL,
                                         .projector = s->on[PROJECTOR] ? s->projector : NULL});
    if (r == DG_OK && s->on[SHADOWS]) {
        dg_mat4 walls[3];
        wall_models(walls);
        const dg_vec3 normals[3] = {{0, 0, 1}, {1, 0, 0}, {-1, 0, 0}};
        const dg_vec3 points[3] = {{0, 0, -HALF}, {-HALF, 0, 0}, {HALF, 0, 0}};
        dg_shadow_receiver rec[4];
        memset(rec, 0, sizeof rec);
        rec[0].plane = dg_plane_from_point_normal(dg_v3(0, FLOOR_Y, 0), dg_v3(0, 1, 0));
        rec[0].mesh = s->floor_mesh;
        rec[0].model = dg_mat4_translate(dg_v3(0, FLOOR_Y, 0));
        for (int i = 0; i < 3; ++i) {
            rec[i + 1].plane = dg_plane_from_point_normal(points[i], normals[i]);
            rec[i + 1].mesh = s->wall;
            rec[i + 1].model = walls[i];
        }
        dg_shadow_caster caster = {.mesh = s->suzanne, .model = monkey, .closed = true};
        r = dg_draw_planar_shadows(ctx, &(dg_planar_shadow_desc){.casters = &caster, .caster_count = 1, .receivers = rec,
                                                                 .receiver_count = 4, .opacity = 0.55f});
    }
    if (r == DG_OK && s->on[BILLBOARDS]) r = draw_embers(s, p);
    dg_set_shadow_map(ctx, NULL);
    return r;
}

static void room_destroy(dg_context *ctx, void *state) {
    room *s = state;
    dg_set_shadow_map(ctx, NULL);
    dg_mesh_destroy(s->suzanne);
    dg_mesh_destroy(s->wall);
    dg_mesh_destroy(s->floor_mesh);
    dg_mesh_destroy(s->pedestal);
    dg_mesh_destroy(s->brazier);
    dg_mesh_destroy(s->ball);
    dg_mesh_destroy(s->quad);
    dg_mesh_data_free(&s->ball_data);
    dg_texture_destroy(s->floor_tex);
    dg_texture_destroy(s->brick_tex);
    dg_texture_destroy(s->slide);
    dg_texture_destroy(s->ember_tex);
    dg_bumpmap_destroy(s->bricks);
    dg_envmap_destroy(s->mirror);
    dg_projector_destroy(s->projector);
    dg_shadow_map_destroy(s->map);
    dg_fluid2d_destroy(s->fire);
    dg_render_target_destroy(s->fire_rt);
    dg_billboard_batch_destroy(s->embers);
}

/* ---- where each part shows (tests) ------------------------------------------ */

typedef struct box2 {
    float x0, y0, x1, y1;
    int n;
} box2;

static void add_point(box2 *b, dg_mat4 vp, dg_vec3 w, const dgs_params *p) {
    dg_vec4 c = dg_mat4_mul_vec4(vp, dg_v4(w.x, w.y, w.z, 1));
    if (c.w <= 0.01f) return;
    float x = (c.x / c.w * 0.5f + 0.5f) * (float)p->width, y = (0.5f - c.y / c.w * 0.5f) * (float)p->height;
    if (!b->n++) b->x0 = b->x1 = x, b->y0 = b->y1 = y;
    b->x0 = fminf(b->x0, x), b->x1 = fmaxf(b->x1, x), b->y0 = fminf(b->y0, y), b->y1 = fmaxf(b->y1, y);
}

static void add_box(box2 *b, dg_mat4 vp, dg_vec3 lo, dg_vec3 hi, const dgs_params *p) {
    for (int i = 0; i < 8; ++i)
        add_point(b, vp, dg_v3(i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z), p);
}

bool dgs_showcase_region(const char *part, const dgs_params *p, int rect[4]) {
    dg_vec3 eye, target;
    camera_at(p->time, p, &eye, &target);
    float aspect = p->height > 0 ? (float)p->width / (float)p->height : 16.0f / 9.0f;
    dg_mat4 vp = dg_mat4_mul(dg_mat4_perspective(50.0f * DG_PI / 180.0f, aspect, 0.1f, 40.0f),
                             dg_mat4_look_at(eye, target, dg_v3(0, 1, 0)));
    box2 b = {0, 0, 0, 0, 0};
    float sr = k_suzanne_scale;
    dg_vec3 sz = k_suzanne_pos;
    if (!strcmp(part, "bump")) {
        add_box(&b, vp, dg_v3(-HALF, FLOOR_Y, -HALF), dg_v3(HALF, FLOOR_Y + 2 * HALF, -HALF), p);
        add_box(&b, vp, dg_v3(-HALF, FLOOR_Y, -HALF), dg_v3(-HALF, FLOOR_Y + 2 * HALF, HALF), p);
        add_box(&b, vp, dg_v3(HALF, FLOOR_Y, -HALF), dg_v3(HALF, FLOOR_Y + 2 * HALF, HALF), p);
    } else if (!strcmp(part, "envmap")) {
        add_box(&b, vp, dg_v3(sz.x - sr, sz.y - sr, sz.z - sr), dg_v3(sz.x + sr, sz.y + sr, sz.z + sr), p);
    } else if (!strcmp(part, "projector")) {
        float d = sqrtf(powf(k_proj_target.x - k_proj_pos.x, 2) + powf(k_proj_target.y - k_proj_pos.y, 2) +
                        powf(k_proj_target.z - k_proj_pos.z, 2));
        float rr = d * tanf(0.5f * k_proj_fov * DG_PI / 180.0f) * 1.5f;
        add_box(&b, vp, dg_v3(k_proj_target.x - rr, k_proj_target.y - rr, -HALF), dg_v3(k_proj_target.x + rr, k_proj_target.y + rr, -HALF), p);
        add_box(&b, vp, dg_v3(sz.x - sr, sz.y - sr, sz.z - sr), dg_v3(sz.x + sr, sz.y + sr, sz.z + sr), p);
    } else if (!strcmp(part, "shadows")) {
        /* Suzanne's centre seen from the light, onto the floor */
        float t = (FLOOR_Y - k_light_pos.y) / (sz.y - k_light_pos.y);
        dg_vec3 c = dg_v3(k_light_pos.x + t * (sz.x - k_light_pos.x), FLOOR_Y, k_light_pos.z + t * (sz.z - k_light_pos.z));
        float rr = sr * t * 1.3f;
        add_box(&b, vp, dg_v3(c.x - rr, FLOOR_Y, c.z - rr), dg_v3(c.x + rr, FLOOR_Y, c.z + rr), p);
    } else if (!strcmp(part, "shadow_map")) {
        add_box(&b, vp, dg_v3(-1.4f, FLOOR_Y, -HALF), dg_v3(1.6f, FLOOR_Y + 1.2f, 0.2f), p);
    } else if (!strcmp(part, "billboards")) {
        add_box(&b, vp, dg_v3(k_fire_base.x - 0.6f, k_fire_base.y, k_fire_base.z - 0.2f),
                dg_v3(k_fire_base.x + 0.6f, k_fire_base.y + 2.4f, k_fire_base.z + 0.2f), p);
    } else if (!strcmp(part, "fire")) {
        add_box(&b, vp, dg_v3(k_fire_base.x - 0.5f * k_fire_w, k_fire_base.y, k_fire_base.z),
                dg_v3(k_fire_base.x + 0.5f * k_fire_w, k_fire_base.y + k_fire_h, k_fire_base.z), p);
    } else if (!strcmp(part, "fog")) {
        b = (box2){0, 0, (float)p->width, (float)p->height, 1};
    } else {
        return false;
    }
    rect[0] = (int)fmaxf(0, floorf(b.x0));
    rect[1] = (int)fmaxf(0, floorf(b.y0));
    rect[2] = (int)fminf((float)p->width, ceilf(b.x1));
    rect[3] = (int)fminf((float)p->height, ceilf(b.y1));
    return b.n > 0;
}

static const dgs_scene k_room = {
    .name = "showcase",
    .title = "Showcase: bump-mapped brick room, Suzanne reflecting it (dynamic cube map), a projector's slide, planar "
             "shadows and a shadow map (ES 2+), Stable Fluids fire and smoke pushed by a swinging ball, ember "
             "billboards, fog, moving camera",
    .group = "showcase",
    .profiles = DGS_ALL,
    .gallery_frames = 72,
    .gallery_still_frame = 48,
    .animate = true,
    .bench = true,
    .has_baseline = true,
    .state_size = sizeof(room),
    .init = room_init,
    .frame = room_frame,
    .destroy = room_destroy,
};

void dgs_register_showcase_room(void) { dgs_register(&k_room); }
