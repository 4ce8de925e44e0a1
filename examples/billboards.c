/* Billboards: 600 glowing sparks swirl round Suzanne. Each spark is a
 * screen-aligned quad; the whole batch is one draw call.
 * usage: example_billboards [es1|es2|es3] [out.png] */
#include <dmgl/dmgl.h>
#include <math.h>
#include <stdio.h>

#define SPARKS 600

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

    /* A soft round spot, premultiplied (white core, transparent rim). */
    static uint8_t spot[32 * 32 * 4];
    for (int i = 0; i < 32 * 32; ++i) {
        float x = (i % 32 - 15.5f) / 16, y = (i / 32 - 15.5f) / 16, a = fmaxf(0, 1 - x * x - y * y);
        for (int k = 0; k < 4; ++k) spot[4 * i + k] = (uint8_t)(255 * a * a);
    }
    dg_texture *tex;
    dg_texture_create(ctx, &(dg_texture_desc){.width = 32, .height = 32, .data = {spot}}, &tex);
    dg_billboard_batch *sparks;
    if (dg_billboard_batch_create(ctx, &(dg_billboard_batch_desc){.capacity = SPARKS}, &sparks) != DG_OK)
        return fprintf(stderr, "%s\n", dg_last_error()), 1;

    dg_set_camera_look_at(ctx, dg_v3(0, 0.8f, 3.6f), dg_v3(0, 0, 0), dg_v3(0, 1, 0), 45, 320.0f / 240, 0.1f, 50);
    dg_set_light(ctx, &(dg_light){.direction = {-0.5f, -0.6f, -0.7f}, .ambient = {0.15f, 0.15f, 0.15f}});
    dg_material gold = {.diffuse = {0.85f, 0.6f, 0.25f, 1}, .specular = {0.6f, 0.6f, 0.5f}, .shininess = 40};
    static dg_vec3 pos[SPARKS];
    static dg_vec4 color[SPARKS];

    for (int frame = 0; frame < 10; ++frame) {
        for (int i = 0; i < SPARKS; ++i) { /* a rising spiral; sparks fade as they climb */
            float age = fmodf(i * 0.5698403f + frame * 0.02f, 1), a = 6.2832f * fmodf(i * 0.7548777f, 1) + 3 * age;
            pos[i] = dg_v3((1.1f + 0.3f * age) * cosf(a), 2.4f * age - 1.1f, (1.1f + 0.3f * age) * sinf(a));
            color[i] = dg_v4(1 - age, (1 - age) * (0.5f + 0.5f * age), 0.2f * (1 - age), 1);
        }
        dg_billboard_batch_set(sparks, SPARKS, &(dg_billboard_data){.positions = pos, .colors = color,
                                                                     .size = {0.12f, 0.12f}});
        dg_clear(ctx, 0.05f, 0.05f, 0.08f, 1);
        dg_draw(ctx, &(dg_draw_desc){.mesh = mesh, .material = &gold,
                                     .model = dg_mat4_rotate(dg_v3(0, 1, 0), frame * 0.05f)});
        /* additive glow: no sorting needed, and no depth writes so sparks never hide each other */
        if (dg_billboard_batch_draw(sparks, &(dg_billboard_draw_desc){.texture = tex, .blend = DG_BLEND_ADD,
                                                                      .no_depth_write = true}) != DG_OK)
            return fprintf(stderr, "%s\n", dg_last_error()), 1;
        dg_context_finish_frame(ctx);
    }
    dg_save_framebuffer_png(ctx, argc > 2 ? argv[2] : "billboards.png");
    dg_billboard_batch_destroy(sparks);
    dg_texture_destroy(tex);
    dg_mesh_destroy(mesh);
    dg_context_destroy(ctx);
    return 0;
}
