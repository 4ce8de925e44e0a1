/* Context loss, forced natively: the application's EGL context (here one
 * DMGL made, standing for the application's) is adopted, then destroyed
 * behind the adopting context's back. Every call then returns
 * DG_ERR_CONTEXT_LOST, dg_read_pixels hands back no bytes (never
 * uninitialised ones), nothing crashes or touches a freed or stale GL name
 * (ASan+UBSan+LSan in the sanitizer build), and a new context works
 * afterwards.
 *
 * Restore: a scene of several object kinds (a textured lit sphere, a
 * billboard batch with a texture, a smoke volume drawn by the context's
 * volume renderer, a 2D simulation drawn over it, a 3D simulation read
 * back) is drawn, the context lost, a new one made
 * current and dg_context_restore called; the scene's pixels after the
 * restore equal those before, bit for bit, and so do the simulations'
 * fields (from their snapshots). The same for a context DMGL made itself,
 * lost through dg_context_notify_lost. A second scene, lost both ways,
 * holds the effects: projector, shadow map (shader backend), static,
 * dynamic and lat-long environment maps, bump map. */
#include "dgtest.h"
#include "dmgl/dmgl.h"

#include <stdio.h>
#include <string.h>

#define SCENE 48

typedef struct scene {
    dg_render_target *rt;
    dg_mesh *sphere;
    dg_texture *checker, *unkept;
    dg_billboard_batch *sprites;
    dg_fluid2d *smoke;
    dg_fluid3d *volume;
    dg_volume *smoke_box;
    dg_transfer_function *tf;
    dg_volume_renderer *volume_renderer;
} scene;

static void scene_make(dg_context *ctx, scene *s) {
    memset(s, 0, sizeof *s);
    DGT_CHECK_OK(dg_render_target_create(ctx, &(dg_render_target_desc){.width = SCENE, .height = SCENE}, &s->rt));
    dg_mesh_data md;
    DGT_CHECK_OK(dg_mesh_data_sphere(1, 16, 12, &md));
    DGT_CHECK_OK(dg_mesh_create(ctx, &md, &s->sphere));
    dg_mesh_data_free(&md);
    dg_image img;
    DGT_CHECK_OK(dg_image_checker(16, 16, 4, (const uint8_t[4]){255, 200, 40, 255}, (const uint8_t[4]){30, 60, 220, 255}, &img));
    DGT_CHECK_OK(dg_texture_from_image(ctx, &img, &(dg_texture_desc){.filter = DG_FILTER_NEAREST}, &s->checker));
    dg_image_free(&img);
    uint8_t px[4 * 4 * 4];
    memset(px, 90, sizeof px);
    DGT_CHECK_OK(dg_texture_create(ctx, &(dg_texture_desc){.width = 4, .height = 4, .data = {px}, .no_restore_copy = true},
                                   &s->unkept));
    DGT_CHECK_OK(dg_billboard_batch_create(ctx, &(dg_billboard_batch_desc){.capacity = 4}, &s->sprites));
    dg_vec3 pos[3] = {{-1.2f, 1.1f, 0.5f}, {1.2f, -1.0f, 0.8f}, {0.0f, 1.4f, -0.5f}};
    dg_vec4 col[3] = {{1, 0.3f, 0.3f, 1}, {0.3f, 1, 0.3f, 1}, {1, 1, 1, 1}};
    if (s->sprites)
        DGT_CHECK_OK(dg_billboard_batch_set(s->sprites, 3, &(dg_billboard_data){.positions = pos, .size = {0.6f, 0.6f}, .colors = col}));
    DGT_CHECK_OK(dg_fluid2d_create(ctx, &(dg_fluid2d_desc){.width = 24, .height = 24}, &s->smoke));
    DGT_CHECK_OK(dg_fluid3d_create(ctx, &(dg_fluid3d_desc){.width = 8, .height = 8, .depth = 8}, &s->volume));
    DGT_CHECK_OK(dg_volume_create(&(dg_volume_desc){.nx = 12, .ny = 12, .nz = 12}, &s->smoke_box));
    if (s->smoke_box) DGT_CHECK_OK(dg_volume_fill_smoke(s->smoke_box, 0.5f));
    dg_transfer_function_desc tfd = dg_transfer_function_smoke(8.0f);
    DGT_CHECK_OK(dg_transfer_function_create(&tfd, &s->tf));
    DGT_CHECK_OK(dg_volume_renderer_create(ctx, NULL, &s->volume_renderer));
    for (int k = 0; k < 3 && s->smoke && s->volume; ++k) {
        DGT_CHECK_OK(dg_fluid2d_splat(s->smoke, &(dg_fluid2d_splat_desc){.position = {12, 6}, .radius = 3, .velocity = {2, 20}, .dye = {0.9f, 0.5f, 0.2f}}));
        DGT_CHECK_OK(dg_fluid2d_step(s->smoke, 0.05f));
        DGT_CHECK_OK(dg_fluid3d_splat(s->volume, &(dg_fluid3d_splat_desc){.position = {4, 2, 4}, .radius = 2, .velocity = {0, 8, 0}, .density = 1}));
        DGT_CHECK_OK(dg_fluid3d_step(s->volume, 0.05f));
    }
}

static void scene_destroy(scene *s) {
    dg_volume_renderer_destroy(s->volume_renderer);
    dg_transfer_function_destroy(s->tf);
    dg_volume_destroy(s->smoke_box);
    dg_fluid3d_destroy(s->volume);
    dg_fluid2d_destroy(s->smoke);
    dg_billboard_batch_destroy(s->sprites);
    dg_texture_destroy(s->unkept);
    dg_texture_destroy(s->checker);
    dg_mesh_destroy(s->sphere);
    dg_render_target_destroy(s->rt);
}

/* Draw the scene into its target and read it back (empty image on error). */
static dg_image scene_draw(dg_context *ctx, scene *s) {
    dg_image img;
    memset(&img, 0, sizeof img);
    if (!s->rt || dg_render_target_bind(s->rt) != DG_OK) return img;
    dg_clear(ctx, 0.1f, 0.15f, 0.2f, 1);
    DGT_CHECK_OK(dg_set_camera_look_at(ctx, dg_v3(0, 0, 5), dg_v3(0, 0, 0), dg_v3(0, 1, 0), 45, 1, 0.5f, 20));
    DGT_CHECK_OK(dg_set_light(ctx, &(dg_light){.direction = {-0.4f, -0.6f, -1}, .color = {1, 1, 1}, .ambient = {0.2f, 0.2f, 0.2f}}));
    dg_material mat = {.diffuse = {1, 1, 1, 1}, .texture = s->checker};
    DGT_CHECK_OK(dg_draw(ctx, &(dg_draw_desc){.mesh = s->sphere, .material = &mat}));
    DGT_CHECK_OK(dg_billboard_batch_draw(s->sprites, &(dg_billboard_draw_desc){.texture = s->checker}));
    dg_volume_view view = {.model = dg_mat4_mul(dg_mat4_translate(dg_v3(1.1f, -0.6f, 1.0f)), dg_mat4_scale(dg_v3(1.5f, 1.5f, 1.5f)))};
    DGT_CHECK_OK(dg_volume_renderer_draw(s->volume_renderer, s->smoke_box, s->tf, &view, NULL));
    DGT_CHECK_OK(dg_fluid2d_render(s->smoke, &(dg_fluid2d_render_desc){.x = 0, .y = 0, .width = SCENE / 2, .height = SCENE / 2}));
    DGT_CHECK_OK(dg_read_pixels(ctx, 0, 0, SCENE, SCENE, &img));
    DGT_CHECK_OK(dg_context_bind_default(ctx));
    return img;
}

/* Fields to compare across the restore. */
typedef struct fields {
    float dye[24 * 24 * 3], density[8 * 8 * 8];
} fields;
static void read_fields(scene *s, fields *f) {
    memset(f, 0, sizeof *f);
    DGT_CHECK_OK(dg_fluid2d_read(s->smoke, DG_FLUID2D_DYE, f->dye, 24 * 24 * 3));
    DGT_CHECK_OK(dg_fluid3d_read(s->volume, DG_FLUID3D_DENSITY, f->density, 8 * 8 * 8));
}
static void check_fields(const fields *a, const fields *b, const char *what) {
    int dye_diff = 0, density_diff = 0;
    for (size_t i = 0; i < sizeof a->dye / sizeof a->dye[0]; ++i) dye_diff += a->dye[i] != b->dye[i];
    for (size_t i = 0; i < sizeof a->density / sizeof a->density[0]; ++i) density_diff += a->density[i] != b->density[i];
    DGT_CHECK_MSG(dye_diff == 0 && density_diff == 0, "%s: %d dye and %d density values differ after the restore", what,
                  dye_diff, density_diff);
}

static bool has_pixels(const dg_image *img) { return img->pixels && img->width == SCENE && img->height == SCENE; }

/* The effects' scene: a floor lit by a projector and, on the shader
 * backend, shadowed through a shadow map; a sphere mirroring a static cube
 * map, one mirroring a dynamic cube map (drawn again by every
 * dg_envmap_update), one mirroring a lat-long map (its top and bottom rows
 * differ, so its clamp in t shows at the poles) and a bump-mapped cube with
 * a generated normal map. */
typedef struct fx_scene {
    dg_render_target *rt;
    dg_mesh *floor, *ball, *box;
    dg_texture *slide;
    dg_projector *projector;
    dg_envmap *sky, *mirror, *latlong;
    dg_bumpmap *bump;
    dg_shadow_map *shadow; /* NULL on ES 1.1 (refused there) */
} fx_scene;

static void fx_mirror_scene(dg_context *ctx, const dg_mat4 *view, const dg_mat4 *proj, void *user) {
    (void)view;
    (void)proj;
    fx_scene *s = user;
    dg_material mat = {.diffuse = {1, 1, 1, 1}, .texture = s->slide};
    dg_draw(ctx, &(dg_draw_desc){.mesh = s->floor, .model = dg_mat4_translate(dg_v3(0, -1, 0)), .material = &mat});
}

static void fx_make(dg_context *ctx, fx_scene *s) {
    memset(s, 0, sizeof *s);
    DGT_CHECK_OK(dg_render_target_create(ctx, &(dg_render_target_desc){.width = SCENE, .height = SCENE}, &s->rt));
    dg_mesh_data md;
    DGT_CHECK_OK(dg_mesh_data_plane(6, 8, 2, &md));
    DGT_CHECK_OK(dg_mesh_create(ctx, &md, &s->floor));
    dg_mesh_data_free(&md);
    DGT_CHECK_OK(dg_mesh_data_sphere(0.6f, 16, 12, &md));
    DGT_CHECK_OK(dg_mesh_create(ctx, &md, &s->ball));
    dg_mesh_data_free(&md);
    DGT_CHECK_OK(dg_mesh_data_cube(0.9f, &md));
    DGT_CHECK_OK(dg_mesh_create(ctx, &md, &s->box));
    dg_mesh_data_free(&md);
    dg_image img;
    DGT_CHECK_OK(dg_image_checker(16, 16, 4, (const uint8_t[4]){250, 240, 90, 255}, (const uint8_t[4]){40, 200, 220, 255}, &img));
    DGT_CHECK_OK(dg_texture_from_image(ctx, &img, &(dg_texture_desc){.filter = DG_FILTER_NEAREST}, &s->slide));
    if (s->slide)
        DGT_CHECK_OK(dg_projector_create(ctx, &(dg_projector_desc){.position = {0.5f, 4, 2}, .target = {0, -1, 0},
                                                                   .fovy_deg = 50, .aspect = 1, .slide = s->slide},
                                         &s->projector));
    DGT_CHECK_OK(dg_bumpmap_create(ctx, &(dg_bumpmap_desc){.height_map = &img, .gen = {.strength = 4}}, &s->bump));
    dg_image_free(&img);
    dg_image faces[6];
    static const uint8_t tint[6][4] = {{220, 60, 60, 255},  {60, 220, 60, 255}, {60, 60, 220, 255},
                                       {220, 220, 60, 255}, {60, 220, 220, 255}, {220, 60, 220, 255}};
    for (int f = 0; f < 6; ++f) DGT_CHECK_OK(dg_image_checker(8, 8, 2, tint[f], (const uint8_t[4]){20, 20, 20, 255}, &faces[f]));
    DGT_CHECK_OK(dg_envmap_create(ctx, &(dg_envmap_desc){.kind = DG_ENVMAP_CUBE, .faces = faces, .strength = 0.8f}, &s->sky));
    for (int f = 0; f < 6; ++f) dg_image_free(&faces[f]);
    DGT_CHECK_OK(dg_image_checker(32, 16, 2, (const uint8_t[4]){240, 120, 30, 255}, (const uint8_t[4]){30, 90, 240, 255}, &img));
    DGT_CHECK_OK(dg_envmap_create(ctx, &(dg_envmap_desc){.kind = DG_ENVMAP_LATLONG, .image = &img}, &s->latlong));
    dg_image_free(&img);
    DGT_CHECK_OK(dg_envmap_create(ctx,
                                  &(dg_envmap_desc){.kind = DG_ENVMAP_CUBE, .dynamic = true, .size = 16,
                                                    .draw_scene = fx_mirror_scene, .user = s,
                                                    .clear_color = {0.9f, 0.3f, 0.1f, 1}, .strength = 0.9f},
                                  &s->mirror));
    dg_result r = dg_shadow_map_create(ctx, &(dg_shadow_map_desc){.size = 64}, &s->shadow);
    if (dgt_profile() == DG_PROFILE_ES1) DGT_CHECK_MSG(r == DG_ERR_UNSUPPORTED, "ES 1.1 shadow map: %s", dg_result_string(r));
    else DGT_CHECK_OK(r);
}

static void fx_destroy(fx_scene *s) {
    dg_shadow_map_destroy(s->shadow);
    dg_bumpmap_destroy(s->bump);
    dg_envmap_destroy(s->latlong);
    dg_envmap_destroy(s->mirror);
    dg_envmap_destroy(s->sky);
    dg_projector_destroy(s->projector);
    dg_texture_destroy(s->slide);
    dg_mesh_destroy(s->box);
    dg_mesh_destroy(s->ball);
    dg_mesh_destroy(s->floor);
    dg_render_target_destroy(s->rt);
}

static dg_image fx_draw(dg_context *ctx, fx_scene *s) {
    dg_image img;
    memset(&img, 0, sizeof img);
    if (!s->rt) return img;
    dg_light light = {.direction = {-0.3f, -1, -0.4f}, .color = {1, 1, 1}, .ambient = {0.25f, 0.25f, 0.25f}};
    DGT_CHECK_OK(dg_set_light(ctx, &light));
    DGT_CHECK_OK(dg_envmap_update(s->mirror, dg_v3(1.3f, 0, 0)));
    dg_mat4 ball_l = dg_mat4_translate(dg_v3(-1.3f, 0, 0)), ball_r = dg_mat4_translate(dg_v3(1.3f, 0, 0));
    dg_mat4 floor_m = dg_mat4_translate(dg_v3(0, -1, 0)), box_m = dg_mat4_translate(dg_v3(0, 0.2f, 0.6f));
    if (s->shadow) {
        dg_shadow_caster casters[3] = {{.mesh = s->ball, .model = ball_l}, {.mesh = s->box, .model = box_m},
                                       {.mesh = s->floor, .model = floor_m}};
        DGT_CHECK_OK(dg_shadow_map_render(s->shadow, &(dg_shadow_view){.center = {0, -0.3f, 0}, .radius = 3}, casters, 3));
        DGT_CHECK_OK(dg_set_shadow_map(ctx, s->shadow));
    }
    if (dg_render_target_bind(s->rt) != DG_OK) return img;
    dg_clear(ctx, 0.1f, 0.15f, 0.2f, 1);
    DGT_CHECK_OK(dg_set_camera_look_at(ctx, dg_v3(0, 2, 5), dg_v3(0, -0.3f, 0), dg_v3(0, 1, 0), 50, 1, 0.5f, 20));
    dg_material mat = {.diffuse = {0.9f, 0.9f, 0.9f, 1}};
    DGT_CHECK_OK(dg_draw(ctx, &(dg_draw_desc){.mesh = s->floor, .model = floor_m, .material = &mat, .projector = s->projector}));
    DGT_CHECK_OK(dg_draw(ctx, &(dg_draw_desc){.mesh = s->ball, .model = ball_l, .material = &mat, .envmap = s->sky}));
    DGT_CHECK_OK(dg_draw(ctx, &(dg_draw_desc){.mesh = s->ball, .model = ball_r, .material = &mat, .envmap = s->mirror}));
    DGT_CHECK_OK(dg_draw(ctx, &(dg_draw_desc){.mesh = s->ball, .model = dg_mat4_translate(dg_v3(0, 1.2f, -0.8f)),
                                              .material = &mat, .envmap = s->latlong}));
    DGT_CHECK_OK(dg_draw(ctx, &(dg_draw_desc){.mesh = s->box, .model = box_m, .material = &mat, .bump = s->bump}));
    DGT_CHECK_OK(dg_read_pixels(ctx, 0, 0, SCENE, SCENE, &img));
    DGT_CHECK_OK(dg_context_bind_default(ctx));
    if (s->shadow) DGT_CHECK_OK(dg_set_shadow_map(ctx, NULL));
    return img;
}

/* The effects lost and restored twice: a context DMGL made, through
 * dg_context_notify_lost, and an adopted one destroyed behind DMGL's back. */
static void restore_effects(bool adopted) {
    dg_context *app = dgt_context(SCENE, SCENE), *ctx = app, *app2 = NULL;
    if (!app) return;
    if (adopted) {
        DGT_CHECK_OK(dg_context_make_current(app));
        ctx = NULL;
        DGT_CHECK_OK(dg_context_create_from_current(dgt_profile(), &ctx));
        if (!ctx) {
            dg_context_destroy(app);
            return;
        }
    }
    fx_scene s;
    fx_make(ctx, &s);
    dg_image a = fx_draw(ctx, &s);
    DGT_CHECK(has_pixels(&a));
    if (has_pixels(&a)) dgt_save(&a, adopted ? "restore_effects_adopted" : "restore_effects");
    if (adopted) {
        dg_context_destroy(app);
        app = NULL;
        DGT_CHECK_ERR(dg_draw(ctx, &(dg_draw_desc){.mesh = s.floor, .projector = s.projector}), DG_ERR_CONTEXT_LOST);
        app2 = dgt_context(SCENE, SCENE);
        if (app2) DGT_CHECK_OK(dg_context_make_current(app2));
    } else {
        dg_context_notify_lost(ctx);
    }
    DGT_CHECK(dg_context_is_lost(ctx));
    DGT_CHECK_OK(dg_context_restore(ctx));
    DGT_CHECK(!dg_context_is_lost(ctx));
    dg_image b = fx_draw(ctx, &s);
    DGT_CHECK(has_pixels(&b));
    if (has_pixels(&a) && has_pixels(&b)) {
        dgt_save(&b, adopted ? "restore_effects_adopted_after" : "restore_effects_after");
        dgt_check_similar(&a, &b, adopted ? "restore_effects_adopted" : "restore_effects", 0, 0.0);
    }
    dg_image_free(&a);
    dg_image_free(&b);
    fx_destroy(&s);
    if (adopted) dg_context_destroy(ctx);
    dg_context_destroy(app2);
    dg_context_destroy(app);
}

/* An adopted context: the application destroys it, makes a new one
 * current and calls dg_context_restore. */
static void restore_adopted(void) {
    dg_context *app = dgt_context(SCENE, SCENE);
    if (!app) return;
    DGT_CHECK_OK(dg_context_make_current(app));
    dg_context *ctx = NULL;
    DGT_CHECK_OK(dg_context_create_from_current(dgt_profile(), &ctx));
    if (!ctx) return;
    scene s;
    scene_make(ctx, &s);
    DGT_CHECK_OK(dg_fluid2d_snapshot(s.smoke));
    DGT_CHECK_OK(dg_fluid3d_snapshot(s.volume));
    fields before, after;
    read_fields(&s, &before);
    dg_image a = scene_draw(ctx, &s);
    DGT_CHECK(has_pixels(&a));
    if (has_pixels(&a)) dgt_save(&a, "restore_scene");

    /* nothing lost: a no-op */
    DGT_CHECK(!dg_context_is_lost(ctx));
    DGT_CHECK_OK(dg_context_restore(ctx));
    dg_image a2 = scene_draw(ctx, &s);
    if (has_pixels(&a) && has_pixels(&a2)) dgt_check_similar(&a, &a2, "restore_noop", 0, 0.0);
    dg_image_free(&a2);

    dg_context_destroy(app); /* lost behind DMGL's back */
    DGT_CHECK_ERR(dg_draw(ctx, &(dg_draw_desc){.mesh = s.sphere}), DG_ERR_CONTEXT_LOST);
    if (dg_fluid2d_get_engine(s.smoke) == DG_FLUID2D_ENGINE_GPU) /* (a CPU engine steps on) */
        DGT_CHECK_ERR(dg_fluid2d_step(s.smoke, 0.05f), DG_ERR_CONTEXT_LOST);
    DGT_CHECK(dg_context_is_lost(ctx));
    /* no GL context current: refused, still lost, and it can be tried again */
    DGT_CHECK_ERR(dg_context_restore(ctx), DG_ERR_NO_CONTEXT);
    DGT_CHECK(dg_context_is_lost(ctx));

    dg_context *app2 = dgt_context(SCENE, SCENE);
    if (app2) {
        DGT_CHECK_OK(dg_context_make_current(app2));
        /* the texture made with no_restore_copy comes back cleared: named, the rest restored */
        DGT_CHECK_ERR(dg_context_restore(ctx), DG_ERR_STATE);
        DGT_CHECK_MSG(strstr(dg_last_error(), "no_restore_copy") != NULL, "message: %s", dg_last_error());
        DGT_CHECK(!dg_context_is_lost(ctx));
        uint8_t px[4 * 4 * 4];
        memset(px, 7, sizeof px);
        DGT_CHECK_OK(dg_texture_update(s.unkept, 0, px)); /* the application fills it again */
        read_fields(&s, &after);
        check_fields(&before, &after, "adopted");
        dg_image b = scene_draw(ctx, &s);
        DGT_CHECK(has_pixels(&b));
        if (has_pixels(&a) && has_pixels(&b)) dgt_check_similar(&a, &b, "restore_adopted", 0, 0.0);
        dg_image_free(&b);
        DGT_CHECK_OK(dg_context_restore(ctx)); /* restored already: a no-op */
        DGT_CHECK_OK(dg_fluid2d_step(s.smoke, 0.05f));
        DGT_CHECK_OK(dg_fluid3d_step(s.volume, 0.05f));
    }
    dg_image_free(&a);
    scene_destroy(&s);
    dg_context_destroy(ctx);
    dg_context_destroy(app2);
}

/* A context DMGL made: lost by the platform's word, restored in place. */
static void restore_own(void) {
    dg_context *ctx = dgt_context(SCENE, SCENE);
    if (!ctx) return;
    scene s;
    scene_make(ctx, &s);
    dg_image a = scene_draw(ctx, &s);
    DGT_CHECK_OK(dg_fluid2d_snapshot(s.smoke));
    DGT_CHECK_OK(dg_fluid3d_snapshot(s.volume));
    fields before, after;
    read_fields(&s, &before);
    dg_context_notify_lost(ctx);
    DGT_CHECK(dg_context_is_lost(ctx));
    DGT_CHECK_ERR(dg_render_target_bind(s.rt), DG_ERR_CONTEXT_LOST);
    DGT_CHECK_ERR(dg_context_restore(ctx), DG_ERR_STATE); /* the unkept texture again */
    read_fields(&s, &after);
    check_fields(&before, &after, "own");
    dg_image b = scene_draw(ctx, &s);
    if (has_pixels(&a) && has_pixels(&b)) dgt_check_similar(&a, &b, "restore_own", 0, 0.0);
    dg_image_free(&a);
    dg_image_free(&b);
    scene_destroy(&s);
    dg_context_destroy(ctx);
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    restore_adopted();
    restore_own();
    restore_effects(false);
    restore_effects(true);
    dg_context *app = dgt_context(16, 16);
    if (!app) return dgt_end();
    DGT_CHECK_OK(dg_context_make_current(app));
    dg_context *ctx = NULL;
    DGT_CHECK_OK(dg_context_create_from_current(dgt_profile(), &ctx));
    if (!ctx) return dgt_end();

    /* before the loss: a render target of the adopted context draws and reads */
    dg_render_target_desc rd;
    memset(&rd, 0, sizeof rd);
    rd.width = rd.height = 16;
    dg_render_target *rt = NULL;
    DGT_CHECK_OK(dg_render_target_create(ctx, &rd, &rt));
    dg_texture_desc td;
    memset(&td, 0, sizeof td);
    td.width = td.height = 4;
    dg_texture *tex = NULL;
    DGT_CHECK_OK(dg_texture_create(ctx, &td, &tex));
    dg_mesh_data md;
    DGT_CHECK_OK(dg_mesh_data_sphere(1, 8, 6, &md));
    dg_mesh *mesh = NULL;
    DGT_CHECK_OK(dg_mesh_create(ctx, &md, &mesh));
    dg_mesh_data_free(&md);
    dg_image img;
    if (rt) {
        DGT_CHECK_OK(dg_render_target_bind(rt));
        dg_clear(ctx, 1, 0, 0, 1);
        DGT_CHECK_OK(dg_read_pixels(ctx, 0, 0, 16, 16, &img));
        if (img.pixels) DGT_CHECK(img.pixels[0] == 255 && img.pixels[1] == 0 && img.pixels[3] == 255);
        dg_image_free(&img);
        DGT_CHECK_OK(dg_context_bind_default(ctx));
    }

    /* the application destroys its EGL context behind DMGL's back */
    dg_context_destroy(app);

    DGT_CHECK_ERR(dg_render_target_bind(rt), DG_ERR_CONTEXT_LOST);
    DGT_CHECK(dg_last_error_code() == DG_ERR_CONTEXT_LOST);
    DGT_CHECK(strstr(dg_last_error(), "lost") != NULL);
    DGT_CHECK(!strcmp(dg_result_string(DG_ERR_CONTEXT_LOST), "DG_ERR_CONTEXT_LOST"));
    dg_clear(ctx, 0, 1, 0, 1); /* no result to give: does nothing */
    memset(&img, 0xAB, sizeof img);
    DGT_CHECK_ERR(dg_read_pixels(ctx, 0, 0, 16, 16, &img), DG_ERR_CONTEXT_LOST);
    DGT_CHECK(img.pixels == NULL && img.width == 0);
    float f[4] = {-1, -1, -1, -1};
    DGT_CHECK_ERR(dg_read_pixels_float(ctx, 0, 0, 1, 1, f), DG_ERR_CONTEXT_LOST);
    uint8_t px[4 * 4 * 4] = {0};
    DGT_CHECK_ERR(dg_texture_update(tex, 0, px), DG_ERR_CONTEXT_LOST);
    DGT_CHECK_ERR(dg_draw(ctx, &(dg_draw_desc){.mesh = mesh}), DG_ERR_CONTEXT_LOST);
    DGT_CHECK_ERR(dg_context_make_current(ctx), DG_ERR_CONTEXT_LOST);
    DGT_CHECK_ERR(dg_context_check_gl(ctx, "after the loss"), DG_ERR_CONTEXT_LOST);
    dg_mesh *m2 = NULL;
    dg_mesh_data md2;
    DGT_CHECK_OK(dg_mesh_data_sphere(1, 8, 6, &md2));
    DGT_CHECK_ERR(dg_mesh_create(ctx, &md2, &m2), DG_ERR_CONTEXT_LOST);
    DGT_CHECK(m2 == NULL);
    dg_mesh_data_free(&md2);

    /* destroying everything sends no GL anywhere and frees the memory */
    dg_mesh_destroy(mesh);
    dg_texture_destroy(tex);
    dg_render_target_destroy(rt);
    dg_context_destroy(ctx);

    /* the library is still usable */
    dg_context *fresh = dgt_context(16, 16);
    if (fresh) {
        dg_clear(fresh, 0, 0, 1, 1);
        DGT_CHECK_OK(dg_read_pixels(fresh, 0, 0, 16, 16, &img));
        if (img.pixels) DGT_CHECK(img.pixels[2] == 255 && img.pixels[0] == 0);
        dg_image_free(&img);
        dg_context_destroy(fresh);
    }
    return dgt_end();
}
