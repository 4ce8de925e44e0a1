/* 2D smoke pushed by a moving mesh: Suzanne crosses bands of smoke from
 * right to left and shoves them aside (Stable Fluids; GPU engine on
 * es2/es3, CPU engine on es1). The mesh is rasterised into the grid every
 * step with the velocity of its previous and current positions.
 * usage: example_smoke2d [es1|es2|es3] [out.png] */
#include <dmgl/dmgl.h>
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

    dg_fluid2d *fluid; /* the grid covers the viewport: W x H cells, the same aspect */
    dg_fluid2d_desc fd = {.width = W, .height = H, .params = {.vorticity = 0.2f, .velocity_dissipation = 0.3f}};
    if (dg_fluid2d_create(ctx, &fd, &fluid) != DG_OK) return fprintf(stderr, "%s\n", dg_last_error()), 1;
    static float dye[W * H * 3]; /* four orange bands across the width (rows bottom to top) */
    for (int i = 0; i < W * H; ++i) {
        int band = (i / W) * 8 / H;
        if (band % 2) dye[3 * i] = 0.9f, dye[3 * i + 1] = 0.25f + 0.08f * band, dye[3 * i + 2] = 0.3f;
    }
    dg_fluid2d_write(fluid, DG_FLUID2D_DYE, dye, W * H * 3);

    dg_set_camera_look_at(ctx, dg_v3(0, 0, 4.5f), dg_v3(0, 0, 0), dg_v3(0, 1, 0), 45, 320.0f / 240, 0.1f, 50);
    dg_set_light(ctx, &(dg_light){.direction = {-0.4f, -0.6f, -0.7f}, .ambient = {0.2f, 0.2f, 0.2f}});
    dg_material white = {.diffuse = {0.8f, 0.78f, 0.75f, 1}, .specular = {0.4f, 0.4f, 0.4f}};
    dg_mat4 view, proj, prev_mvp;
    dg_get_camera(ctx, &view, &proj);
    const float dt = 1.0f / 30;

    for (int frame = 0; frame < 45; ++frame) {
        dg_mat4 model = dg_mat4_mul(dg_mat4_translate(dg_v3(2.0f - 0.08f * frame, 0, 0)),
                                    dg_mat4_rotate(dg_v3(0, 1, 0), 0.6f - 0.03f * frame));
        dg_mat4 mvp = dg_mat4_mul(proj, dg_mat4_mul(view, model)); /* clip space maps onto the grid */
        if (frame == 0) prev_mvp = mvp;
        /* an obstacle for one step, moving as it moved since the last step */
        if (dg_fluid2d_inject_mesh(fluid, dg_mesh_get_data(mesh), prev_mvp, mvp, dt) != DG_OK ||
            dg_fluid2d_step(fluid, dt) != DG_OK)
            return fprintf(stderr, "%s\n", dg_last_error()), 1;
        prev_mvp = mvp;
        dg_clear(ctx, 0.07f, 0.08f, 0.11f, 1);
        dg_fluid2d_render(fluid, &(dg_fluid2d_render_desc){.density_scale = 2.5f, .shade = true});
        dg_draw(ctx, &(dg_draw_desc){.mesh = mesh, .material = &white, .model = model}); /* in front of the smoke */
        dg_context_finish_frame(ctx);
    }
    dg_save_framebuffer_png(ctx, argc > 2 ? argv[2] : "smoke2d.png");
    dg_fluid2d_destroy(fluid);
    dg_mesh_destroy(mesh);
    dg_context_destroy(ctx);
    return 0;
}
