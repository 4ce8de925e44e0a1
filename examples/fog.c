/* Fog: a row of spheres fading into exp2 fog.
 * usage: example_fog [es1|es2|es3] [out.png] */
#include <dmgl/dmgl.h>
#include <stdio.h>

int main(int argc, char **argv) {
    dg_context_desc cd = {.width = 320, .height = 240};
    if (argc > 1) dg_profile_parse(argv[1], &cd.profile);
    dg_context *ctx;
    if (dg_context_create(&cd, &ctx) != DG_OK) return fprintf(stderr, "%s\n", dg_last_error()), 1;

    dg_mesh_data data;
    dg_mesh_data_sphere(0.8f, 32, 16, &data);
    dg_mesh *sphere;
    dg_mesh_create(ctx, &data, &sphere);
    dg_mesh_data_free(&data);

    const dg_vec3 haze = {0.6f, 0.65f, 0.7f};
    dg_set_camera_look_at(ctx, dg_v3(2, 1, 3), dg_v3(0, 0, -8), dg_v3(0, 1, 0), 50, 320.0f / 240, 0.1f, 100);
    dg_set_light(ctx, &(dg_light){.direction = {-0.3f, -1, -0.5f}, .ambient = {0.2f, 0.2f, 0.2f}});
    /* exp2: f = exp(-(density * depth)^2), blended towards the fog colour */
    dg_set_fog(ctx, &(dg_fog){.mode = DG_FOG_EXP2, .density = 0.08f, .color = haze});
    dg_material red = {.diffuse = {0.8f, 0.2f, 0.15f, 1}};

    for (int frame = 0; frame < 10; ++frame) {
        dg_clear(ctx, haze.x, haze.y, haze.z, 1);
        for (int i = 0; i < 10; ++i)
            dg_draw(ctx, &(dg_draw_desc){.mesh = sphere, .material = &red,
                                         .model = dg_mat4_translate(dg_v3(i % 2 ? 1.0f : -1.0f, 0, -2.5f * i))});
        dg_context_finish_frame(ctx);
    }
    dg_save_framebuffer_png(ctx, argc > 2 ? argv[2] : "fog.png");
    dg_mesh_destroy(sphere);
    dg_context_destroy(ctx);
    return 0;
}
