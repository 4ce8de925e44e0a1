/* Bump mapping: Suzanne in stone relief. A tileable noise image serves as
 * the height map; DMGL turns it into a tangent-space normal map (classic
 * dgGenBump) and lights each pixel with it as the light circles.
 * usage: example_bump [es1|es2|es3] [out.png] */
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
    dg_mesh *mesh;
    dg_mesh_create(ctx, &data, &mesh);
    dg_mesh_data_free(&data);

    dg_image heights;
    dg_image_noise(256, 256, 4, 42u, &heights); /* tileable: no seam where the uvs wrap */
    dg_bumpmap *bump;
    /* strength: height of a full 0..1 step, in texel widths */
    if (dg_bumpmap_create(ctx, &(dg_bumpmap_desc){.height_map = &heights, .gen = {.strength = 30}}, &bump) != DG_OK)
        return fprintf(stderr, "%s\n", dg_last_error()), 1;
    dg_image_free(&heights);

    dg_set_camera_look_at(ctx, dg_v3(0, 0.5f, 3), dg_v3(0, 0, 0), dg_v3(0, 1, 0), 45, 320.0f / 240, 0.1f, 50);
    dg_material gold = {.diffuse = {0.85f, 0.6f, 0.3f, 1}, .specular = {0.5f, 0.5f, 0.5f}, .shininess = 40};

    for (int frame = 0; frame < 20; ++frame) {
        float a = 0.05f * frame - 0.5f; /* the light swings round Suzanne */
        dg_set_light(ctx, &(dg_light){.direction = {-0.9f * sinf(a), -0.6f, -0.9f * cosf(a)},
                                      .ambient = {0.15f, 0.15f, 0.15f}});
        dg_clear(ctx, 0.1f, 0.1f, 0.15f, 1);
        if (dg_draw(ctx, &(dg_draw_desc){.mesh = mesh, .material = &gold, .bump = bump,
                                         .model = dg_mat4_rotate(dg_v3(0, 1, 0), -0.35f)}) != DG_OK)
            return fprintf(stderr, "%s\n", dg_last_error()), 1;
        dg_context_finish_frame(ctx);
    }
    dg_save_framebuffer_png(ctx, argc > 2 ? argv[2] : "bump.png");
    dg_bumpmap_destroy(bump);
    dg_mesh_destroy(mesh);
    dg_context_destroy(ctx);
    return 0;
}
