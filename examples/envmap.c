/* Environment mapping: a chrome Suzanne reflects a sky over a checkered
 * plain, and the same map fills the background. The camera circles her.
 * usage: example_envmap [es1|es2|es3] [out.png] */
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

    /* A lat-long panorama (+Y is the zenith): sky above, a checkered plain below. */
    dg_image pano;
    dg_image_alloc(512, 256, 3, &pano);
    for (int y = 0; y < 256; ++y)
        for (int x = 0; x < 512; ++x) {
            dg_vec3 d = dg_envmap_latlong_direction((x + 0.5f) / 512, (y + 0.5f) / 256), c;
            float k = -1 / d.y; /* below the horizon the ray meets the plain y = -1 at d * k */
            if (d.y >= 0) c = dg_vec3_lerp(dg_v3(0.85f, 0.9f, 1), dg_v3(0.15f, 0.35f, 0.8f), sqrtf(d.y));
            else if (((int)floorf(d.x * k) + (int)floorf(d.z * k)) & 1) c = dg_v3(0.8f, 0.75f, 0.65f);
            else c = dg_v3(0.25f, 0.3f, 0.35f);
            uint8_t *p = dg_image_at(&pano, x, y);
            p[0] = (uint8_t)(255 * c.x), p[1] = (uint8_t)(255 * c.y), p[2] = (uint8_t)(255 * c.z);
        }
    /* CUBE from a lat-long image: converted once, so ES 1.1 can use reflection texgen. */
    dg_envmap *env;
    dg_envmap_desc ed = {.kind = DG_ENVMAP_CUBE, .image = &pano, .strength = 0.8f}; /* strength 1: a mirror */
    if (dg_envmap_create(ctx, &ed, &env) != DG_OK)
        return fprintf(stderr, "%s\n", dg_last_error()), 1;
    dg_image_free(&pano);

    dg_set_light(ctx, &(dg_light){.direction = {-0.5f, -0.6f, -0.7f}, .ambient = {0.15f, 0.15f, 0.15f}});
    dg_material chrome = {.diffuse = {0.35f, 0.35f, 0.38f, 1}, .specular = {0.9f, 0.9f, 0.9f}, .shininess = 80};

    for (int frame = 0; frame < 10; ++frame) {
        float a = 0.06f * frame - 0.3f;
        dg_set_camera_look_at(ctx, dg_v3(3 * sinf(a), 0.4f, 3 * cosf(a)), dg_v3(0, 0, 0), dg_v3(0, 1, 0), 50,
                              320.0f / 240, 0.1f, 50);
        dg_clear(ctx, 0, 0, 0, 1);
        if (dg_draw(ctx, &(dg_draw_desc){.mesh = mesh, .material = &chrome, .envmap = env}) != DG_OK)
            return fprintf(stderr, "%s\n", dg_last_error()), 1;
        dg_envmap_draw_background(ctx, env); /* after the opaque draws: fills only what they left */
        dg_context_finish_frame(ctx);
    }
    dg_save_framebuffer_png(ctx, argc > 2 ? argv[2] : "envmap.png");
    dg_envmap_destroy(env);
    dg_mesh_destroy(mesh);
    dg_context_destroy(ctx);
    return 0;
}
