/* Shadow maps (shader backend): Suzanne and a torus cast soft (PCF)
 * shadows on a curved hill and on each other. The depth comparison needs
 * fragment shaders, so on ES 1.1 the example prints a note and stops;
 * planar shadows (example_shadows) work there.
 * usage: example_shadow_map [es1|es2|es3] [out.png] */
#include <dmgl/dmgl.h>
#include <stdio.h>

int main(int argc, char **argv) {
    dg_context_desc cd = {.width = 320, .height = 240};
    if (argc > 1) dg_profile_parse(argv[1], &cd.profile);
    dg_context *ctx;
    if (dg_context_create(&cd, &ctx) != DG_OK) return fprintf(stderr, "%s\n", dg_last_error()), 1;
    dg_shadow_map *map;
    dg_result r = dg_shadow_map_create(ctx, &(dg_shadow_map_desc){.size = 512, .pcf_width = 3}, &map);
    if (r == DG_ERR_UNSUPPORTED) { /* ES 1.1 */
        printf("note: no shadow maps on %s: they need fragment shaders to compare depths (ES 2.0+); "
               "planar shadows work there (example_shadows)\n", dg_profile_name(dg_context_profile(ctx)));
        dg_context_destroy(ctx);
        return 0;
    }
    if (r != DG_OK) return fprintf(stderr, "%s\n", dg_last_error()), 1;
    char path[1024]; /* DMGL's own copy of the model, found from any working directory */
    dg_mesh_data data;
    if (dg_asset_path("models/suzanne.obj", path, sizeof path) != DG_OK ||
        dg_model_load(path, &(dg_model_load_desc){.center_and_scale = true}, &data) != DG_OK)
        return fprintf(stderr, "%s\n", dg_last_error()), 1;
    dg_mesh_data_transform(&data, dg_mat4_rotate(dg_v3(1, 0, 0), -DG_PI / 4)); /* she looks 45 degrees down */
    dg_mesh *mesh[3];
    dg_mesh_create(ctx, &data, &mesh[0]);
    dg_mesh_data_free(&data);
    dg_mesh_data_torus(0.55f, 0.18f, 48, 24, &data);
    dg_mesh_create(ctx, &data, &mesh[1]);
    dg_mesh_data_free(&data);
    dg_mesh_data_sphere(4.0f, 64, 32, &data); /* the hill: the top of a big sphere */
    dg_mesh_create(ctx, &data, &mesh[2]);
    dg_mesh_data_free(&data);

    dg_set_camera_look_at(ctx, dg_v3(0, 2.4f, 5.2f), dg_v3(0, 0, 0), dg_v3(0, 1, 0), 45, 320.0f / 240, 0.1f, 50);
    dg_set_light(ctx, &(dg_light){.direction = {-0.9f, -1, 0.3f}, .ambient = {0.25f, 0.25f, 0.3f}});
    dg_material mat[3] = {{.diffuse = {0.85f, 0.55f, 0.3f, 1}}, {.diffuse = {0.75f, 0.75f, 0.8f, 1}},
                          {.diffuse = {0.55f, 0.72f, 0.4f, 1}}};
    dg_shadow_caster casters[3] = {{.mesh = mesh[0], .model = dg_mat4_translate(dg_v3(-0.5f, 0.35f, 0.2f))},
                                   {.mesh = mesh[1]},
                                   {.mesh = mesh[2], .model = dg_mat4_translate(dg_v3(0, -4.9f, 0))}};
    /* The light camera covers this sphere: everything that casts or receives. */
    dg_shadow_view view = {.center = {0, -0.3f, 0}, .radius = 2.8f};

    for (int frame = 0; frame < 10; ++frame) {
        casters[1].model = dg_mat4_mul(dg_mat4_translate(dg_v3(1.1f, 0.1f, -0.3f)),
                                       dg_mat4_rotate(dg_v3(1, 0, 0), 1.1f + 0.1f * frame));
        if (dg_shadow_map_render(map, &view, casters, 3) != DG_OK) /* the casters' depth, seen from the light */
            return fprintf(stderr, "%s\n", dg_last_error()), 1;
        dg_set_shadow_map(ctx, map); /* lit draws now look it up */
        dg_clear(ctx, 0.5f, 0.62f, 0.78f, 1);
        for (int i = 0; i < 3; ++i)
            dg_draw(ctx, &(dg_draw_desc){.mesh = mesh[i], .material = &mat[i], .model = casters[i].model});
        dg_context_finish_frame(ctx);
    }
    dg_save_framebuffer_png(ctx, argc > 2 ? argv[2] : "shadow_map.png");
    dg_set_shadow_map(ctx, NULL);
    dg_shadow_map_destroy(map);
    for (int i = 0; i < 3; ++i) dg_mesh_destroy(mesh[i]);
    dg_context_destroy(ctx);
    return 0;
}
