/* 3D smoke: a plume rises from the floor of a 24x32x24 grid and parts
 * round Suzanne (voxelised into the grid as an obstacle). The density goes
 * to a host volume, drawn by ray marching on es2/es3 (lit, and stopped by
 * the head's depth) or by shear-warp on the ES 1.1 fixed pipeline.
 * usage: example_smoke3d [es1|es2|es3] [out.png] */
#include <dmgl/dmgl.h>
#include <stdio.h>

enum { NX = 24, NY = 32, NZ = 24 };
#define SIDE 1.6f /* world size of the grid's longest side */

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

    dg_fluid3d *fluid; /* GPU engine on es2/es3, CPU engine on es1 */
    dg_fluid3d_desc fd = {.width = NX, .height = NY, .depth = NZ,
                          .params = {.buoyancy_temperature = 6, .vorticity = 2, .temperature_dissipation = 0.3f,
                                     .open_faces = DG_FLUID3D_OPEN_ALL & ~DG_FLUID3D_OPEN_NEG_Y}}; /* out: top, sides */
    dg_volume *vol; /* the renderers' host volume: the grid's dimensions and layout */
    dg_transfer_function *tf;
    dg_transfer_function_desc smoke = dg_transfer_function_smoke(6);
    dg_volume_renderer *renderer; /* NULL desc: ray march, or shear-warp on ES 1.1 */
    if (dg_fluid3d_create(ctx, &fd, &fluid) != DG_OK ||
        dg_volume_create(&(dg_volume_desc){.nx = NX, .ny = NY, .nz = NZ}, &vol) != DG_OK ||
        dg_transfer_function_create(&smoke, &tf) != DG_OK || dg_volume_renderer_create(ctx, NULL, &renderer) != DG_OK)
        return fprintf(stderr, "%s\n", dg_last_error()), 1;

    /* The volume's box (longest side 1, centred) scaled to SIDE; so grid = world * NY / SIDE + n / 2. */
    dg_volume_view vv = {.model = dg_mat4_scale(dg_v3(SIDE, SIDE, SIDE))};
    dg_mat4 world = dg_mat4_mul(dg_mat4_translate(dg_v3(0, -0.05f, 0)), dg_mat4_scale(dg_v3(0.3f, 0.3f, 0.3f)));
    dg_mat4 grid = dg_mat4_mul(dg_mat4_mul(dg_mat4_translate(dg_v3(NX / 2.0f, NY / 2.0f, NZ / 2.0f)),
                                           dg_mat4_scale(dg_v3(NY / SIDE, NY / SIDE, NY / SIDE))), world);
    dg_set_camera_look_at(ctx, dg_v3(0.5f, 0.3f, 1.9f), dg_v3(0, 0, 0), dg_v3(0, 1, 0), 45, 320.0f / 240, 0.1f, 50);
    dg_set_light(ctx, &(dg_light){.direction = {-0.5f, -1, -0.35f}, .ambient = {0.2f, 0.2f, 0.2f}});
    dg_material gold = {.diffuse = {0.85f, 0.6f, 0.25f, 1}};
    /* ray marching: smoke shadowed along the light, rays stopped by the head's depth; shear-warp draws over */
    bool ray_march = dg_volume_renderer_method(renderer) == DG_VOLUME_RAY_MARCH;
    dg_volume_draw_desc vd = {.light_dir = {-0.5f, -1, -0.35f}, .light_steps = 4, .depth = DG_VOLUME_DEPTH_FRAMEBUFFER};

    for (int frame = 0; frame < 20; ++frame) {
        dg_fluid3d_splat(fluid, &(dg_fluid3d_splat_desc){.position = {NX / 2.0f, 3, NZ / 2.0f}, .radius = 3,
                                                         .velocity = {0, 12, 0}, .density = 0.6f, .temperature = 0.9f});
        dg_fluid3d_inject_mesh(fluid, dg_mesh_get_data(mesh), grid, grid, 1.0f / 12); /* resting: prev == now */
        if (dg_fluid3d_step(fluid, 1.0f / 12) != DG_OK) return fprintf(stderr, "%s\n", dg_last_error()), 1;
        dg_fluid3d_read(fluid, DG_FLUID3D_DENSITY, dg_volume_density(vol), NX * NY * NZ); /* hand the frame over */
        dg_volume_touch(vol);
        dg_clear(ctx, 0.1f, 0.11f, 0.14f, 1);
        dg_draw(ctx, &(dg_draw_desc){.mesh = mesh, .material = &gold, .model = world});
        if (dg_volume_renderer_draw(renderer, vol, tf, &vv, ray_march ? &vd : NULL) != DG_OK)
            return fprintf(stderr, "%s\n", dg_last_error()), 1;
        dg_context_finish_frame(ctx);
    }
    dg_save_framebuffer_png(ctx, argc > 2 ? argv[2] : "smoke3d.png");
    dg_volume_renderer_destroy(renderer);
    dg_transfer_function_destroy(tf);
    dg_volume_destroy(vol);
    dg_fluid3d_destroy(fluid);
    dg_mesh_destroy(mesh);
    dg_context_destroy(ctx);
    return 0;
}
