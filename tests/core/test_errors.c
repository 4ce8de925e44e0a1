/* Bad input to every core entry point: a clear error, no crash, no leak,
 * and the library keeps working afterwards. */
#include "dgtest.h"

#include <stdio.h>
#include <string.h>

static int g_logged;
static void on_log(dg_log_level level, const char *msg, void *user) {
    (void)msg;
    (void)user;
    if (level >= DG_LOG_ERROR) g_logged++;
}

static void write_file(const char *path, const void *data, size_t n) {
    FILE *f = fopen(path, "wb");
    if (!f) return;
    fwrite(data, 1, n, f);
    fclose(f);
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    dg_set_log_callback(on_log, NULL, DG_LOG_WARN);
    dg_context *ctx = dgt_context(32, 32);
    if (!ctx) return dgt_end();

    /* contexts */
    DGT_CHECK_ERR(dg_context_create(NULL, NULL), DG_ERR_INVALID_ARGUMENT);
    dg_context_desc cd;
    memset(&cd, 0, sizeof cd);
    cd.width = -5;
    dg_context *bad = (dg_context *)1;
    DGT_CHECK_ERR(dg_context_create(&cd, &bad), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK(bad == NULL);
    DGT_CHECK(strstr(dg_last_error(), "dg_context_create") != NULL);
    DGT_CHECK(dg_last_error_code() == DG_ERR_INVALID_ARGUMENT);
    cd.width = 100000;
    DGT_CHECK_ERR(dg_context_create(&cd, &bad), DG_ERR_INVALID_ARGUMENT);
    cd.width = 0;
    cd.profile = (dg_profile)42;
    DGT_CHECK_ERR(dg_context_create(&cd, &bad), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_context_make_current(NULL), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_context_create_from_current(DG_PROFILE_ES2, NULL), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK(dg_context_caps(NULL) == NULL);
    dg_context_destroy(NULL);
    DGT_CHECK(dg_context_finish_frame(NULL) == 0.0);
    DGT_CHECK_ERR(dg_context_bind_default(NULL), DG_ERR_INVALID_ARGUMENT);
    dg_profile pp;
    DGT_CHECK(!dg_profile_parse("es4", &pp));
    DGT_CHECK(!dg_profile_parse(NULL, &pp));

    /* images */
    dg_image img;
    DGT_CHECK_ERR(dg_image_alloc(0, 4, 4, &img), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_image_alloc(4, 4, 2, &img), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_image_alloc(1 << 20, 1 << 20, 4, &img), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_image_load("/nonexistent/file.png", 4, &img), DG_ERR_IO);
    DGT_CHECK(img.pixels == NULL);
    DGT_CHECK_ERR(dg_image_load(NULL, 4, &img), DG_ERR_INVALID_ARGUMENT);
    char path[4096];
    snprintf(path, sizeof path, "%s/corrupt.png", dgt_out_dir());
    const unsigned char junk[] = {0x89, 'P', 'N', 'G', 13, 10, 26, 10, 0, 0, 0, 13, 'I', 'H', 'D', 'R', 1, 2, 3};
    write_file(path, junk, sizeof junk);
    DGT_CHECK_ERR(dg_image_load(path, 4, &img), DG_ERR_FORMAT);
    DGT_CHECK_ERR(dg_image_load_memory(junk, sizeof junk, 4, &img), DG_ERR_FORMAT);
    DGT_CHECK_ERR(dg_image_load_memory(NULL, 10, 4, &img), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_image_save_png(NULL, path), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_OK(dg_image_alloc(4, 4, 4, &img));
    DGT_CHECK_ERR(dg_image_save_png(&img, "/nonexistent/dir/x.png"), DG_ERR_IO);
    dg_image other;
    DGT_CHECK_OK(dg_image_alloc(5, 4, 4, &other));
    dg_image_diff diff;
    DGT_CHECK_ERR(dg_image_compare(&img, &other, 0, &diff, NULL), DG_ERR_INVALID_ARGUMENT);
    dg_image_free(&other);
    uint8_t col[4] = {1, 2, 3, 4};
    DGT_CHECK_ERR(dg_image_checker(8, 8, 0, col, col, &other), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_image_noise(8, 8, 0, 1, &other), DG_ERR_INVALID_ARGUMENT);
    dg_image_free(NULL);

    /* textures */
    dg_texture *tex = (dg_texture *)1;
    dg_texture_desc td;
    memset(&td, 0, sizeof td);
    DGT_CHECK_ERR(dg_texture_create(ctx, &td, &tex), DG_ERR_INVALID_ARGUMENT); /* zero size */
    DGT_CHECK(tex == NULL);
    td.width = td.height = 1 << 20;
    DGT_CHECK_ERR(dg_texture_create(ctx, &td, &tex), DG_ERR_INVALID_ARGUMENT);
    td.width = td.height = 8;
    td.format = (dg_format)99;
    DGT_CHECK_ERR(dg_texture_create(ctx, &td, &tex), DG_ERR_INVALID_ARGUMENT);
    td.format = DG_FORMAT_RGBA8;
    DGT_CHECK_ERR(dg_texture_create(NULL, &td, &tex), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_texture_create(ctx, NULL, &tex), DG_ERR_INVALID_ARGUMENT);
    td.type = DG_TEXTURE_CUBE;
    td.height = 4;
    DGT_CHECK_ERR(dg_texture_create(ctx, &td, &tex), DG_ERR_INVALID_ARGUMENT); /* not square */
    DGT_CHECK_ERR(dg_texture_load(ctx, path, NULL, &tex), DG_ERR_FORMAT);
    DGT_CHECK_ERR(dg_texture_load(ctx, "/nonexistent.png", NULL, &tex), DG_ERR_IO);
    DGT_CHECK_ERR(dg_texture_from_image(ctx, NULL, NULL, &tex), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_texture_update(NULL, 0, junk), DG_ERR_INVALID_ARGUMENT);
    if (dg_context_backend(ctx) == DG_BACKEND_FIXED) {
        td.type = DG_TEXTURE_2D;
        td.width = td.height = 8;
        td.format = DG_FORMAT_RGBA32F;
        DGT_CHECK_ERR(dg_texture_create(ctx, &td, &tex), DG_ERR_UNSUPPORTED);
        DGT_CHECK(strstr(dg_last_error(), "RGBA32F") != NULL);
    }
    dg_texture_destroy(NULL);

    /* render targets */
    dg_render_target *rt = (dg_render_target *)1;
    dg_render_target_desc rd;
    memset(&rd, 0, sizeof rd);
    DGT_CHECK_ERR(dg_render_target_create(ctx, &rd, &rt), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK(rt == NULL);
    rd.width = rd.height = 1 << 20;
    DGT_CHECK_ERR(dg_render_target_create(ctx, &rd, &rt), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_render_target_bind(NULL), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_render_target_set_face(NULL, DG_CUBE_POS_X), DG_ERR_INVALID_ARGUMENT);
    rd.width = rd.height = 8;
    DGT_CHECK_OK(dg_render_target_create(ctx, &rd, &rt));
    DGT_CHECK_ERR(dg_render_target_set_face(rt, DG_CUBE_POS_X), DG_ERR_STATE);
    dg_render_target_destroy(rt);
    dg_render_target_destroy(NULL);
    dg_image_free(&img);
    DGT_CHECK_ERR(dg_read_pixels(ctx, 0, 0, 64, 64, &img), DG_ERR_INVALID_ARGUMENT); /* larger than the framebuffer */
    DGT_CHECK_ERR(dg_read_pixels(ctx, -1, 0, 4, 4, &img), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_read_pixels(NULL, 0, 0, 4, 4, &img), DG_ERR_INVALID_ARGUMENT);

    /* meshes */
    dg_mesh_data md;
    DGT_CHECK_ERR(dg_mesh_data_sphere(0.0f, 8, 8, &md), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_mesh_data_sphere(NAN, 8, 8, &md), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_mesh_data_sphere(1.0f, 2, 8, &md), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_mesh_data_plane(1.0f, 100000, 1, &md), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_mesh_data_torus(1.0f, -1.0f, 8, 8, &md), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_mesh_data_cube(INFINITY, &md), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_mesh_data_cylinder(1.0f, 0.0f, 8, &md), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_mesh_data_cube(1.0f, NULL), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_OK(dg_mesh_data_cube(1.0f, &md));
    md.indices[5] = 1000; /* out of range */
    dg_mesh *mesh = (dg_mesh *)1;
    DGT_CHECK_ERR(dg_mesh_create(ctx, &md, &mesh), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK(mesh == NULL);
    DGT_CHECK_ERR(dg_mesh_data_compute_tangents(&md), DG_ERR_INVALID_ARGUMENT);
    md.indices[5] = 0;
    md.index_count = 35; /* not triangles */
    DGT_CHECK_ERR(dg_mesh_create(ctx, &md, &mesh), DG_ERR_INVALID_ARGUMENT);
    md.index_count = 36;
    dg_mat4 nanm = dg_mat4_identity();
    nanm.m[3] = NAN;
    DGT_CHECK_ERR(dg_mesh_data_transform(&md, nanm), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_mesh_create(NULL, &md, &mesh), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_mesh_create(ctx, NULL, &mesh), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_OK(dg_mesh_create(ctx, &md, &mesh));
    dg_mesh_data_free(&md);
    dg_mesh_data_free(NULL);
    dg_mesh_destroy(NULL);

    /* models */
    DGT_CHECK_ERR(dg_model_load(NULL, NULL, &md), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_model_load("/nonexistent.obj", NULL, &md), DG_ERR_IO);
    snprintf(path, sizeof path, "%s/corrupt.obj", dgt_out_dir());
    const char *obj = "v 0 0 0\nv 1 0 0\nf 1 2 9\nthis is not obj\n";
    write_file(path, obj, strlen(obj));
    DGT_CHECK_ERR(dg_model_load(path, NULL, &md), DG_ERR_FORMAT);
    snprintf(path, sizeof path, "%s/nan.obj", dgt_out_dir());
    const char *nan_obj = "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n";
    write_file(path, nan_obj, strlen(nan_obj));
    DGT_CHECK_ERR(dg_model_load(path, NULL, &md), DG_ERR_FORMAT);
    if (dg_model_loading_available()) {
        snprintf(path, sizeof path, "%s/corrupt.glb", dgt_out_dir());
        const char glb[] = "glTF\x02\0\0\0\xff\xff\0\0garbage";
        write_file(path, glb, sizeof glb);
        DGT_CHECK_ERR(dg_model_load(path, NULL, &md), DG_ERR_FORMAT);
        DGT_CHECK(md.vertices == NULL);
    } else {
        DGT_CHECK_ERR(dg_model_load("model.glb", NULL, &md), DG_ERR_UNSUPPORTED);
    }

    /* camera, light, draw */
    DGT_CHECK_ERR(dg_set_camera(ctx, nanm, dg_mat4_identity()), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_set_camera(ctx, dg_mat4_scale(dg_v3(0, 0, 0)), dg_mat4_identity()), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_set_camera_look_at(ctx, dg_v3(0, 0, 1), dg_v3(0, 0, 1), dg_v3(0, 1, 0), 45, 1, 0.1f, 10),
                  DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_set_camera_look_at(ctx, dg_v3(0, 0, 1), dg_v3(0, 0, 0), dg_v3(0, 1, 0), 0, 1, 0.1f, 10),
                  DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_set_camera_look_at(ctx, dg_v3(0, 0, 1), dg_v3(0, 0, 0), dg_v3(0, 1, 0), 180, 1, 0.1f, 10),
                  DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_set_camera_look_at(ctx, dg_v3(0, 0, 1), dg_v3(0, 0, 0), dg_v3(0, 0, 1), 45, 1, 0.1f, 10),
                  DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_set_camera_look_at(ctx, dg_v3(0, 0, 1), dg_v3(0, 0, 0), dg_v3(0, 1, 0), 45, 1, 1.0f, 0.5f),
                  DG_ERR_INVALID_ARGUMENT);
    dg_light light;
    memset(&light, 0, sizeof light);
    light.color.x = NAN;
    DGT_CHECK_ERR(dg_set_light(ctx, &light), DG_ERR_INVALID_ARGUMENT);
    light.color.x = 1;
    light.type = (dg_light_type)7;
    DGT_CHECK_ERR(dg_set_light(ctx, &light), DG_ERR_INVALID_ARGUMENT);
    light.type = DG_LIGHT_POINT;
    light.linear_attenuation = -1;
    DGT_CHECK_ERR(dg_set_light(ctx, &light), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_draw(ctx, NULL), DG_ERR_INVALID_ARGUMENT);
    dg_draw_desc dd;
    memset(&dd, 0, sizeof dd);
    DGT_CHECK_ERR(dg_draw(ctx, &dd), DG_ERR_INVALID_ARGUMENT); /* no mesh */
    dd.mesh = mesh;
    dd.model = nanm;
    DGT_CHECK_ERR(dg_draw(ctx, &dd), DG_ERR_INVALID_ARGUMENT);
    dd.model = dg_mat4_identity();
    dg_material mat = dg_material_default();
    mat.diffuse.y = INFINITY;
    dd.material = &mat;
    DGT_CHECK_ERR(dg_draw(ctx, &dd), DG_ERR_INVALID_ARGUMENT);
    dd.material = NULL;
    dd.blend = (dg_blend)55;
    DGT_CHECK_ERR(dg_draw(ctx, &dd), DG_ERR_INVALID_ARGUMENT);
    dd.blend = DG_BLEND_NONE;
    DGT_CHECK_ERR(dg_draw(NULL, &dd), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_draw_texture_rect(ctx, NULL, 0, 0, 1, 1, NULL, DG_BLEND_NONE), DG_ERR_INVALID_ARGUMENT);

    /* fog */
    dg_fog fog;
    memset(&fog, 0, sizeof fog);
    fog.mode = DG_FOG_LINEAR;
    fog.start = 5;
    fog.end = 5;
    DGT_CHECK_ERR(dg_set_fog(ctx, &fog), DG_ERR_INVALID_ARGUMENT);
    fog.mode = DG_FOG_EXP;
    fog.density = -1;
    DGT_CHECK_ERR(dg_set_fog(ctx, &fog), DG_ERR_INVALID_ARGUMENT);
    fog.density = NAN;
    DGT_CHECK_ERR(dg_set_fog(ctx, &fog), DG_ERR_INVALID_ARGUMENT);
    fog.mode = (dg_fog_mode)9;
    DGT_CHECK_ERR(dg_set_fog(ctx, &fog), DG_ERR_INVALID_ARGUMENT);
    fog.mode = DG_FOG_EXP;
    fog.density = 0.1f;
    fog.distance = DG_FOG_DISTANCE_RADIAL;
    DGT_CHECK_ERR(dg_set_fog(ctx, &fog),
                  dg_context_backend(ctx) == DG_BACKEND_FIXED ? DG_ERR_UNSUPPORTED : DG_OK);
    DGT_CHECK_OK(dg_set_fog(ctx, NULL));

    /* the library is still usable: a draw of the cube shows it */
    DGT_CHECK(g_logged > 20);
    dg_clear_error();
    DGT_CHECK(dg_last_error()[0] == '\0' && dg_last_error_code() == DG_OK);
    DGT_CHECK_OK(dg_set_camera_look_at(ctx, dg_v3(0, 0, 3), dg_v3(0, 0, 0), dg_v3(0, 1, 0), 45, 1, 0.1f, 10));
    DGT_CHECK_OK(dg_set_light(ctx, NULL));
    dd.unlit = true;
    mat = dg_material_default();
    mat.diffuse = dg_v4(1, 0, 0, 1);
    dd.material = &mat;
    dg_clear(ctx, 0, 0, 0, 1);
    DGT_CHECK_OK(dg_draw(ctx, &dd));
    dg_image_free(&img);
    img = dgt_read(ctx);
    float px[4];
    dgt_pixel(&img, 16, 16, px);
    DGT_CHECK_NEAR(px[0], 1.0, 1e-6);
    DGT_CHECK_OK(dg_context_check_gl(ctx, "after bad input"));
    DGT_CHECK(strcmp(dg_result_string(DG_ERR_UNSUPPORTED), "DG_ERR_UNSUPPORTED") == 0);
    dg_image_free(&img);
    dg_mesh_destroy(mesh);
    dg_context_destroy(ctx);
    dg_set_log_callback(NULL, NULL, DG_LOG_WARN);
    return dgt_end();
}
