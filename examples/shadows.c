/* Projected planar shadows: Suzanne turns above a floor and her shadow,
 * flattened onto the floor plane along the light, darkens it (stencil
 * marked, so the shadow stays on the floor and darkens each pixel once).
 * Every profile. On ES 2.0+ curved receivers can use shadow maps instead
 * (dg_shadow_map_*, see example_shadow_map).
 * usage: example_shadows [es1|es2|es3] [out.png] */
#include <dmgl/dmgl.h>
#include <stdio.h>

int main(int argc, char **argv) {
    dg_context_desc cd = {.width = 320, .height = 240};
    if (argc > 1) dg_profile_parse(argv[1], &cd.profile);
    dg_context *ctx;
    if (dg_context_create(&cd, &ctx) != DG_OK) return fprintf(stderr, "%s\n", dg_last_error()), 1;

    char path[1024]; /* DMGL's own copy of the model, found from any working directory */
    dg_mesh_data data;
    if (dg_asset_path("models/suzanne.obj", path, sizeof path) != DG_OK ||
        dg_model_load(path, &(dg_model_load_desc){.center_and_scale = true}, &data) != DG_OK)
        return fprintf(stderr, "%s\n", dg_last_error()), 1;
    dg_mesh_data_transform(&data, dg_mat4_rotate(dg_v3(1, 0, 0), -DG_PI / 4)); /* she looks 45 degrees down */
    dg_mesh *mesh, *ground;
    dg_mesh_create(ctx, &data, &mesh);
    dg_mesh_data_free(&data);
    dg_mesh_data_plane(6.0f, 8, 1.0f, &data);
    dg_mesh_create(ctx, &data, &ground);
    dg_mesh_data_free(&data);

    dg_set_camera_look_at(ctx, dg_v3(0, 1.8f, 4), dg_v3(0, -0.4f, 0), dg_v3(0, 1, 0), 45, 320.0f / 240, 0.1f, 50);
    dg_set_light(ctx, &(dg_light){.direction = {-0.6f, -1, -0.4f}, .ambient = {0.2f, 0.2f, 0.2f}});
    dg_material gold = {.diffuse = {0.85f, 0.6f, 0.25f, 1}, .specular = {0.5f, 0.5f, 0.4f}, .shininess = 40};
    dg_material stone = {.diffuse = {0.7f, 0.7f, 0.72f, 1}};
    dg_mat4 ground_model = dg_mat4_translate(dg_v3(0, -1.1f, 0));
    /* The receiver: the floor's plane (normal towards the light) and its mesh as the bounds. */
    dg_shadow_receiver ground_receiver = {.plane = dg_plane_from_point_normal(dg_v3(0, -1.1f, 0), dg_v3(0, 1, 0)),
                                         .mesh = ground, .model = ground_model};

    for (int frame = 0; frame < 20; ++frame) {
        dg_mat4 model = dg_mat4_rotate(dg_v3(0, 1, 0), frame * 0.05f);
        dg_clear(ctx, 0.1f, 0.1f, 0.15f, 1);
        dg_draw(ctx, &(dg_draw_desc){.mesh = ground, .material = &stone, .model = ground_model});
        dg_draw(ctx, &(dg_draw_desc){.mesh = mesh, .material = &gold, .model = model});
        /* after the receivers: NULL light means the context's light */
        /* closed: either facing of Suzanne (or the sphere) covers her outline,
         * so the shadow is drawn from half the triangles */
        dg_shadow_caster caster = {.mesh = mesh, .model = model, .closed = true};
        dg_planar_shadow_desc sd = {.casters = &caster, .caster_count = 1, .receivers = &ground_receiver,
                                    .receiver_count = 1, .opacity = 0.6f};
        if (dg_draw_planar_shadows(ctx, &sd) != DG_OK) return fprintf(stderr, "%s\n", dg_last_error()), 1;
        dg_context_finish_frame(ctx);
    }
    dg_save_framebuffer_png(ctx, argc > 2 ? argv[2] : "shadows.png");
    dg_mesh_destroy(ground);
    dg_mesh_destroy(mesh);
    dg_context_destroy(ctx);
    return 0;
}
