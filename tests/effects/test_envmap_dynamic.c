/* Dynamic cube maps (dg_envmap_update): the six faces of a known scene,
 * read back through a render target on the cube texture, match six direct
 * renders made with the OpenGL specification's face cameras (written out
 * here, independently of the library); the sky background drawn from the
 * map matches a direct render from its centre; moving an object changes
 * the next update; the bound framebuffer and camera are restored; the
 * scene callback cannot draw with the map it updates. */
#include "dgtest.h"

#include "core/gl.h"

#include <string.h>

#define W 64
#define H 64
#define FACE 64

typedef struct scene {
    dg_mesh *cube, *plane;
    dg_vec3 red_pos;
    int draws;
    const dg_envmap *self; /* drawn with by the misbehaving callback */
    dg_envmap *self_mut;
    dg_result self_draw, self_update;
} scene;

static void draw_box(dg_context *ctx, dg_mesh *mesh, dg_mat4 model, float r, float g, float b) {
    dg_material m = dg_material_default();
    m.diffuse = dg_v4(r, g, b, 1);
    /* diffuse only: view-independent shading, so that every camera at the
     * centre sees the same colours (the fixed backend's specular uses a
     * viewer at infinity along each camera's axis) */
    dg_draw_desc d;
    memset(&d, 0, sizeof d);
    d.mesh = mesh;
    d.model = model;
    d.material = &m;
    DGT_CHECK_OK(dg_draw(ctx, &d));
}

/* Objects in every direction from the centre (0, 0.5, 0), several across
 * face edges, lit by a directional light. */
static void draw_scene(dg_context *ctx, const dg_mat4 *view, const dg_mat4 *proj, void *user) {
    (void)view;
    (void)proj;
    scene *s = user;
    s->draws++;
    draw_box(ctx, s->plane, dg_mat4_translate(dg_v3(0, -1, 0)), 0.6f, 0.6f, 0.55f);
    draw_box(ctx, s->cube, dg_mat4_translate(s->red_pos), 0.9f, 0.1f, 0.1f);
    draw_box(ctx, s->cube, dg_mat4_translate(dg_v3(-3, 1.2f, 1)), 0.1f, 0.8f, 0.2f);
    draw_box(ctx, s->cube, dg_mat4_mul(dg_mat4_translate(dg_v3(0.5f, 0.5f, -3)), dg_mat4_rotate(dg_v3(0, 1, 0), 0.6f)),
             0.2f, 0.3f, 0.9f);
    draw_box(ctx, s->cube, dg_mat4_translate(dg_v3(2, 0.5f, 2)), 0.9f, 0.8f, 0.1f); /* across the +X/+Z edge */
    draw_box(ctx, s->cube, dg_mat4_translate(dg_v3(0.3f, 3.5f, 0.2f)), 0.8f, 0.2f, 0.8f);
    if (s->self) {
        dg_draw_desc d;
        memset(&d, 0, sizeof d);
        d.mesh = s->cube;
        d.envmap = s->self;
        s->self_draw = dg_draw(ctx, &d);
        s->self_update = dg_envmap_update(s->self_mut, dg_v3(0, 0, 0));
        dg_set_light(ctx, NULL); /* restored by the update */
        dg_set_fog(ctx, NULL);
    }
}

static const dg_vec3 kCentre = {0, 0.5f, 0};

/* The face cameras of the OpenGL specification's cube-map table. */
static void spec_camera(int f, dg_mat4 *view, dg_mat4 *proj) {
    static const dg_vec3 axis[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    static const dg_vec3 up[6] = {{0, -1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}, {0, -1, 0}, {0, -1, 0}};
    *view = dg_mat4_look_at(kCentre, dg_vec3_add(kCentre, axis[f]), up[f]);
    *proj = dg_mat4_perspective(DG_PI / 2, 1, 0.1f, 50);
}

static const float kClear[4] = {0.1f, 0.2f, 0.3f, 1};

/* Hue classes of the lit boxes (shading varies, hue does not). */
static bool is_red(const uint8_t *p) { return p[0] > 40 && p[0] > 3 * p[1] && p[0] > 3 * p[2]; }
static bool is_yellow(const uint8_t *p) { return p[1] > 40 && p[0] > 3 * p[2] && p[1] > 3 * p[2] && p[0] * 2 > p[1]; }

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    dg_context *ctx = dgt_context(W, H);
    if (!ctx) return dgt_end();
    scene s;
    memset(&s, 0, sizeof s);
    dg_mesh_data md;
    DGT_CHECK_OK(dg_mesh_data_cube(1.0f, &md));
    DGT_CHECK_OK(dg_mesh_create(ctx, &md, &s.cube));
    dg_mesh_data_free(&md);
    DGT_CHECK_OK(dg_mesh_data_plane(12.0f, 8, 1, &md));
    DGT_CHECK_OK(dg_mesh_create(ctx, &md, &s.plane));
    dg_mesh_data_free(&md);
    s.red_pos = dg_v3(3, 0.3f, 0.6f);
    dg_light light;
    memset(&light, 0, sizeof light);
    light.direction = dg_v3(-0.4f, -1, -0.3f);
    light.ambient = dg_v3(0.2f, 0.2f, 0.2f);
    DGT_CHECK_OK(dg_set_light(ctx, &light));

    dg_envmap_desc ed;
    memset(&ed, 0, sizeof ed);
    ed.kind = DG_ENVMAP_CUBE;
    ed.dynamic = true;
    ed.size = FACE;
    ed.draw_scene = draw_scene;
    ed.user = &s;
    ed.znear = 0.1f;
    ed.zfar = 50;
    ed.clear_color = dg_v4(kClear[0], kClear[1], kClear[2], kClear[3]);
    dg_envmap *env = NULL;
    DGT_CHECK_OK(dg_envmap_create(ctx, &ed, &env));
    if (!env) return dgt_end();

    /* The camera and framebuffer in place before the update come back. */
    DGT_CHECK_OK(dg_context_bind_default(ctx));
    DGT_CHECK_OK(dg_set_camera_look_at(ctx, dg_v3(4, 3, 5), dg_v3(0, 0, 0), dg_v3(0, 1, 0), 50, 1, 0.1f, 50));
    dg_mat4 view0, proj0, view1, proj1;
    dg_get_camera(ctx, &view0, &proj0);
    DGT_CHECK_OK(dg_envmap_update(env, kCentre));
    DGT_CHECK(s.draws == 6);
    dg_get_camera(ctx, &view1, &proj1);
    DGT_CHECK(!memcmp(&view0, &view1, sizeof view0) && !memcmp(&proj0, &proj1, sizeof proj0));
    GLint vp[4];
    glGetIntegerv(GL_VIEWPORT, vp);
    DGT_CHECK(vp[2] == W && vp[3] == H);

    /* Faces through a render target on the cube vs direct renders: the
     * same pipeline draws the same scene with the same matrices, so they
     * agree to rounding (tolerance 2/255 on every pixel). */
    dg_render_target_desc rd;
    memset(&rd, 0, sizeof rd);
    rd.cube = dg_envmap_texture(env);
    dg_render_target *face_rt = NULL, *direct_rt = NULL;
    DGT_CHECK_OK(dg_render_target_create(ctx, &rd, &face_rt));
    memset(&rd, 0, sizeof rd);
    rd.width = rd.height = FACE;
    DGT_CHECK_OK(dg_render_target_create(ctx, &rd, &direct_rt));
    dg_image faces[6];
    for (int f = 0; f < 6; ++f) {
        DGT_CHECK_OK(dg_render_target_bind(face_rt));
        DGT_CHECK_OK(dg_render_target_set_face(face_rt, (dg_cube_face)f));
        faces[f] = dgt_read(ctx);
        DGT_CHECK_OK(dg_render_target_bind(direct_rt));
        dg_mat4 v, p;
        spec_camera(f, &v, &p);
        DGT_CHECK_OK(dg_set_camera(ctx, v, p));
        dg_clear(ctx, kClear[0], kClear[1], kClear[2], kClear[3]);
        draw_scene(ctx, &v, &p, &s);
        dg_image direct = dgt_read(ctx);
        char name[64];
        snprintf(name, sizeof name, "envmap_dynamic_face%d", f);
        dgt_check_similar(&faces[f], &direct, name, 2, 0.0);
        dgt_save(&faces[f], name);
        dg_image_free(&direct);
    }
    /* The faces see the scene: red in +X, green in -X, magenta in +Y, the
     * floor in -Y, blue in -Z, yellow in +X and +Z (across their edge). */
    int red = 0, yellow_px = 0, yellow_pz = 0;
    for (int i = 0; i < FACE * FACE; ++i) {
        const uint8_t *p = faces[DG_CUBE_POS_X].pixels + i * 4;
        red += is_red(p);
        yellow_px += is_yellow(p);
        p = faces[DG_CUBE_POS_Z].pixels + i * 4;
        yellow_pz += is_yellow(p);
    }
    DGT_CHECK_MSG(red > 50 && yellow_px > 20 && yellow_pz > 20, "faces: red %d, yellow +X %d +Z %d", red, yellow_px,
                  yellow_pz);
    for (int f = 0; f < 6; ++f) dg_image_free(&faces[f]);

    /* The background drawn from the map, seen from the centre, matches a
     * direct render along the same rays. It resamples 64-texel faces (1.4
     * degrees) into 1-degree pixels, which blurs object edges: up to 6% of
     * the pixels (the edge pixels; 4.4% measured) may differ by more than
     * 16/255. */
    const dg_vec3 looks[2] = {{1, 0.2f, 0.8f}, {-0.7f, -0.4f, -1}};
    for (int k = 0; k < 2; ++k) {
        DGT_CHECK_OK(dg_context_bind_default(ctx));
        DGT_CHECK_OK(dg_set_camera_look_at(ctx, kCentre, dg_vec3_add(kCentre, looks[k]), dg_v3(0, 1, 0), 60, 1, 0.1f, 50));
        dg_mat4 v, p;
        dg_get_camera(ctx, &v, &p);
        dg_clear(ctx, kClear[0], kClear[1], kClear[2], kClear[3]);
        draw_scene(ctx, &v, &p, &s);
        dg_image direct = dgt_read(ctx);
        dg_clear(ctx, 0, 0, 0, 1);
        DGT_CHECK_OK(dg_envmap_draw_background(ctx, env));
        dg_image sky = dgt_read(ctx);
        char name[64];
        snprintf(name, sizeof name, "envmap_dynamic_sky%d", k);
        dgt_check_similar(&sky, &direct, name, 16, 0.06);
        dgt_save(&sky, name);
        dg_image_free(&direct);
        dg_image_free(&sky);
    }

    /* Every frame: move the red cube to -X and update; +X loses it. */
    s.red_pos = dg_v3(-3, 0.3f, -0.8f);
    DGT_CHECK_OK(dg_envmap_update(env, kCentre));
    DGT_CHECK_OK(dg_render_target_bind(face_rt));
    int red_px = 0, red_nx = 0;
    for (int f = 0; f < 2; ++f) {
        DGT_CHECK_OK(dg_render_target_set_face(face_rt, (dg_cube_face)f));
        dg_image img = dgt_read(ctx);
        for (int i = 0; i < FACE * FACE; ++i) {
            const uint8_t *p = img.pixels + i * 4;
            *(f ? &red_nx : &red_px) += is_red(p);
        }
        dg_image_free(&img);
    }
    DGT_CHECK_MSG(red_px == 0 && red_nx > 50, "after the move: red in +X %d, in -X %d", red_px, red_nx);

    /* The callback may not draw with, or update, the map being updated. */
    s.self = env;
    s.self_mut = env;
    DGT_CHECK_OK(dg_envmap_update(env, kCentre));
    DGT_CHECK(s.self_draw == DG_ERR_STATE);
    DGT_CHECK(s.self_update == DG_ERR_STATE);
    dg_light back;
    DGT_CHECK(dg_get_light(ctx, &back) && fabsf(back.direction.x + 0.4f) < 1e-6f);
    s.self = NULL;

    /* A mirror cube at the centre reflects its surroundings. */
    DGT_CHECK_OK(dg_context_bind_default(ctx));
    DGT_CHECK_OK(dg_set_camera_look_at(ctx, dg_v3(0, 0.5f, 1.6f), kCentre, dg_v3(0, 1, 0), 60, 1, 0.1f, 50));
    dg_clear(ctx, 0, 0, 0, 1);
    dg_draw_desc dd;
    memset(&dd, 0, sizeof dd);
    dd.mesh = s.cube;
    dd.model = dg_mat4_translate(kCentre);
    dd.envmap = env;
    DGT_CHECK_OK(dg_draw(ctx, &dd));
    dg_image img = dgt_read(ctx);
    dgt_save(&img, "envmap_dynamic_mirror_cube");
    /* The front face (normal +Z) reflects the ray to its centre straight
     * back: +Z, where the clear colour is (the yellow cube is off to the
     * side at (2, 0.5, 2)). */
    float px[4];
    dgt_pixel(&img, W / 2, H / 2, px);
    DGT_CHECK_MSG(fabsf(px[0] - kClear[0]) < 3.0f / 255 && fabsf(px[2] - kClear[2]) < 3.0f / 255,
                  "mirror cube centre %.3f %.3f %.3f", px[0], px[1], px[2]);
    dg_image_free(&img);

    dg_render_target_destroy(face_rt);
    dg_render_target_destroy(direct_rt);
    dg_envmap_destroy(env);
    dg_mesh_destroy(s.cube);
    dg_mesh_destroy(s.plane);
    dg_context_destroy(ctx);
    return dgt_end();
}
