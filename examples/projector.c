/* Projective texture lighting: a slide projector swings round Suzanne and
 * throws a checkered slide onto her and onto the wall behind.
 * usage: example_projector [es1|es2|es3] [out.png] */
#include <dmgl/dmgl.h>
#include <math.h>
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
    dg_mesh *mesh, *wall;
    dg_mesh_create(ctx, &data, &mesh);
    dg_mesh_data_free(&data);
    dg_mesh_data_plane(8.0f, 8, 1.0f, &data);
    dg_mesh_create(ctx, &data, &wall);
    dg_mesh_data_free(&data);

    /* The slide is any 2D texture; black adds nothing, and neither does anything outside the frustum. */
    dg_image img;
    dg_image_checker(128, 128, 6, (const uint8_t[4]){255, 190, 60, 255}, (const uint8_t[4]){0, 0, 0, 255}, &img);
    dg_texture *slide;
    dg_texture_from_image(ctx, &img, &(dg_texture_desc){.wrap = DG_WRAP_CLAMP}, &slide);
    dg_image_free(&img);
    dg_projector *proj;
    dg_projector_desc pd = {.target = {0, 0, 0}, .up = {0, 1, 0}, .fovy_deg = 30, .aspect = 1, .slide = slide,
                            .mode = DG_PROJECTOR_ADD, .intensity = 0.8f, .position = {3, 1.5f, 3}};
    if (dg_projector_create(ctx, &pd, &proj) != DG_OK) return fprintf(stderr, "%s\n", dg_last_error()), 1;

    dg_set_camera_look_at(ctx, dg_v3(0, 0.4f, 3.2f), dg_v3(0, 0, -0.4f), dg_v3(0, 1, 0), 50, 320.0f / 240, 0.1f, 50);
    dg_set_light(ctx, &(dg_light){.direction = {-0.3f, -0.6f, -0.7f}, .color = {0.6f, 0.6f, 0.6f},
                                  .ambient = {0.1f, 0.1f, 0.12f}});
    dg_material grey = {.diffuse = {0.8f, 0.8f, 0.8f, 1}, .specular = {0.3f, 0.3f, 0.3f}};
    dg_mat4 wall_model = dg_mat4_mul(dg_mat4_translate(dg_v3(0, 0, -1.5f)), dg_mat4_rotate(dg_v3(1, 0, 0), DG_PI / 2));

    for (int frame = 0; frame < 20; ++frame) {
        float a = 0.6f - 0.04f * frame; /* the projector moves: only its pose changes */
        dg_projector_set_pose(proj, dg_v3(3.5f * sinf(a), 1.5f, 3.5f * cosf(a)), dg_v3(0, 0, 0), dg_v3(0, 1, 0));
        dg_clear(ctx, 0.05f, 0.05f, 0.07f, 1);
        dg_draw(ctx, &(dg_draw_desc){.mesh = wall, .material = &grey, .model = wall_model, .projector = proj});
        if (dg_draw(ctx, &(dg_draw_desc){.mesh = mesh, .material = &grey, .projector = proj,
                                         .model = dg_mat4_rotate(dg_v3(0, 1, 0), frame * 0.03f)}) != DG_OK)
            return fprintf(stderr, "%s\n", dg_last_error()), 1;
        dg_context_finish_frame(ctx);
    }
    dg_save_framebuffer_png(ctx, argc > 2 ? argv[2] : "projector.png");
    dg_projector_destroy(proj);
    dg_texture_destroy(slide);
    dg_mesh_destroy(wall);
    dg_mesh_destroy(mesh);
    dg_context_destroy(ctx);
    return 0;
}
