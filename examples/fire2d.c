/* 2D fire: a burner feeds fuel and a little heat; fuel hotter than its
 * ignition temperature burns into heat and smoke, the heat rises
 * (buoyancy) and glows (black-body-like ramp). Suzanne hangs in the flame
 * as an obstacle it has to flow round.
 * usage: example_fire2d [es1|es2|es3] [out.png] */
#include <dmgl/dmgl.h>
#include <math.h>
#include <stdio.h>

#define W 128
#define H 96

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

    dg_fluid2d_params fire = {.vorticity = 0.35f, .buoyancy_temperature = 30, .velocity_dissipation = 0.2f,
                              .temperature_dissipation = 3, .dye_dissipation = 0.25f, .fuel_dissipation = 0.3f,
                              .burn_rate = 2.5f, .ignition_temperature = 0.25f, .burn_smoke = 0.6f,
                              .open_edges = DG_FLUID2D_OPEN_ALL & ~DG_FLUID2D_OPEN_BOTTOM}; /* out by top and sides */
    dg_fluid2d *fluid; /* GPU engine on es2/es3, CPU engine on es1 */
    if (dg_fluid2d_create(ctx, &(dg_fluid2d_desc){.width = W, .height = H, .params = fire}, &fluid) != DG_OK)
        return fprintf(stderr, "%s\n", dg_last_error()), 1;

    dg_set_camera_look_at(ctx, dg_v3(0, 0, 4.5f), dg_v3(0, 0, 0), dg_v3(0, 1, 0), 45, 320.0f / 240, 0.1f, 50);
    dg_set_light(ctx, &(dg_light){.direction = {0, 0.7f, -1}, .color = {1, 0.6f, 0.3f}, .ambient = {0.1f, 0.1f, 0.1f}});
    dg_mat4 view, proj;
    dg_mat4 model = dg_mat4_mul(dg_mat4_translate(dg_v3(0, 0.5f, 0)), dg_mat4_scale(dg_v3(0.6f, 0.6f, 0.6f)));
    dg_get_camera(ctx, &view, &proj);
    dg_mat4 mvp = dg_mat4_mul(proj, dg_mat4_mul(view, model)); /* clip space maps onto the grid */
    const float dt = 1.0f / 30;

    for (int frame = 0; frame < 60; ++frame) {
        dg_fluid2d_splat_desc burner = {.position = {(0.5f + 0.04f * sinf(0.08f * frame)) * W, 0.09f * H},
                                        .radius = 6, .velocity = {0, 15}, .fuel = 0.3f, .temperature = 0.3f};
        dg_fluid2d_splat(fluid, &burner);
        dg_fluid2d_inject_mesh(fluid, dg_mesh_get_data(mesh), mvp, mvp, dt); /* resting: zero velocity */
        if (dg_fluid2d_step(fluid, dt) != DG_OK) return fprintf(stderr, "%s\n", dg_last_error()), 1;
        dg_clear(ctx, 0.02f, 0.02f, 0.03f, 1);
        dg_fluid2d_render(fluid, &(dg_fluid2d_render_desc){.density_scale = 3, .fire_temperature = 1.6f});
        dg_draw(ctx, &(dg_draw_desc){.mesh = mesh, .model = model});
        dg_context_finish_frame(ctx);
    }
    dg_save_framebuffer_png(ctx, argc > 2 ? argv[2] : "fire2d.png");
    dg_fluid2d_destroy(fluid);
    dg_mesh_destroy(mesh);
    dg_context_destroy(ctx);
    return 0;
}
