/* Bad input to the envmap API returns errors (and nothing leaks or
 * crashes); cube maps on a context without them are unsupported (the
 * context's caps are switched off through the internal header to
 * exercise that path); the library stays usable afterwards. */
#include "dgtest.h"

#include "core/context_internal.h"

#include <string.h>

static void scene_noop(dg_context *ctx, const dg_mat4 *view, const dg_mat4 *proj, void *user) {
    (void)ctx;
    (void)view;
    (void)proj;
    (void)user;
}

static void solid_faces(dg_image faces[6], int size) {
    for (int f = 0; f < 6; ++f) {
        DGT_CHECK_OK(dg_image_alloc(size, size, 4, &faces[f]));
        memset(faces[f].pixels, 40 * f, (size_t)size * size * 4);
    }
}

static void free_faces(dg_image faces[6]) {
    for (int f = 0; f < 6; ++f) dg_image_free(&faces[f]);
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    dg_context *ctx = dgt_context(32, 32);
    if (!ctx) return dgt_end();
    const dg_result BAD = DG_ERR_INVALID_ARGUMENT;
    dg_envmap *env = (dg_envmap *)(uintptr_t)1;
    dg_envmap_desc d;
    memset(&d, 0, sizeof d);
    dg_image ll;
    DGT_CHECK_OK(dg_image_alloc(64, 32, 3, &ll));
    dg_image faces[6];
    solid_faces(faces, 8);

    /* Arguments. */
    DGT_CHECK_ERR(dg_envmap_create(ctx, &d, NULL), BAD);
    DGT_CHECK_ERR(dg_envmap_create(NULL, &d, &env), BAD);
    DGT_CHECK(env == NULL); /* out is cleared on failure */
    DGT_CHECK_ERR(dg_envmap_create(ctx, NULL, &env), BAD);
    d.kind = (dg_envmap_kind)7;
    d.image = &ll;
    DGT_CHECK_ERR(dg_envmap_create(ctx, &d, &env), BAD);
    d.kind = DG_ENVMAP_LATLONG;
    d.strength = NAN;
    DGT_CHECK_ERR(dg_envmap_create(ctx, &d, &env), BAD);
    d.strength = 1.5f;
    DGT_CHECK_ERR(dg_envmap_create(ctx, &d, &env), BAD);
    d.strength = -0.1f;
    DGT_CHECK_ERR(dg_envmap_create(ctx, &d, &env), BAD);
    d.strength = 0;
    d.size = -1;
    DGT_CHECK_ERR(dg_envmap_create(ctx, &d, &env), BAD);
    d.size = 0;

    /* Sources: none, several, NULL or empty images, zero sizes. */
    memset(&d, 0, sizeof d);
    d.kind = DG_ENVMAP_CUBE;
    DGT_CHECK_ERR(dg_envmap_create(ctx, &d, &env), BAD);
    d.faces = faces;
    d.image = &ll;
    DGT_CHECK_ERR(dg_envmap_create(ctx, &d, &env), BAD);
    d.image = NULL;
    uint8_t *keep = faces[2].pixels;
    faces[2].pixels = NULL; /* a NULL image */
    DGT_CHECK_ERR(dg_envmap_create(ctx, &d, &env), BAD);
    faces[2].pixels = keep;
    faces[4].width = 0; /* zero size */
    DGT_CHECK_ERR(dg_envmap_create(ctx, &d, &env), BAD);
    faces[4].width = 8;
    faces[1].height = 4; /* non-square */
    DGT_CHECK_ERR(dg_envmap_create(ctx, &d, &env), BAD);
    faces[1].height = 8;
    dg_image big;
    DGT_CHECK_OK(dg_image_alloc(16, 16, 4, &big));
    dg_image f5 = faces[5];
    faces[5] = big; /* mismatched sizes */
    DGT_CHECK_ERR(dg_envmap_create(ctx, &d, &env), BAD);
    faces[5] = f5;
    dg_image_free(&big);
    faces[0].channels = 2;
    DGT_CHECK_ERR(dg_envmap_create(ctx, &d, &env), BAD);
    faces[0].channels = 4;
    DGT_CHECK_OK(dg_envmap_create(ctx, &d, &env));
    DGT_CHECK(dg_envmap_get_kind(env) == DG_ENVMAP_CUBE);
    DGT_CHECK(dg_texture_get_type(dg_envmap_texture(env)) == DG_TEXTURE_CUBE);
    DGT_CHECK_ERR(dg_envmap_update(env, dg_v3(0, 0, 0)), DG_ERR_STATE); /* not dynamic */
    /* Nearest-mip filtering by default, trilinear on request; the sky's
     * temporary bilinear filter is put back. */
    GLint filter = 0;
    GLuint name = dg_texture_gl_name(dg_envmap_texture(env));
    DGT_CHECK_OK(dg_set_camera_look_at(ctx, dg_v3(0, 0, 0), dg_v3(0, 0, -1), dg_v3(0, 1, 0), 10, 1, 0.1f, 10));
    DGT_CHECK_OK(dg_envmap_draw_background(ctx, env));
    glBindTexture(GL_TEXTURE_CUBE_MAP, name);
    glGetTexParameteriv(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MIN_FILTER, &filter);
    DGT_CHECK(filter == GL_LINEAR_MIPMAP_NEAREST);
    glBindTexture(GL_TEXTURE_CUBE_MAP, 0);
    dg_envmap_destroy(env);
    d.trilinear = true;
    DGT_CHECK_OK(dg_envmap_create(ctx, &d, &env));
    glBindTexture(GL_TEXTURE_CUBE_MAP, dg_texture_gl_name(dg_envmap_texture(env)));
    glGetTexParameteriv(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MIN_FILTER, &filter);
    DGT_CHECK(filter == GL_LINEAR_MIPMAP_LINEAR);
    glBindTexture(GL_TEXTURE_CUBE_MAP, 0);
    dg_envmap_destroy(env);

    memset(&d, 0, sizeof d);
    d.kind = DG_ENVMAP_LATLONG;
    DGT_CHECK_ERR(dg_envmap_create(ctx, &d, &env), BAD); /* no image */
    d.faces = faces;
    DGT_CHECK_ERR(dg_envmap_create(ctx, &d, &env), BAD); /* faces need CUBE */
    d.faces = NULL;
    d.dynamic = true;
    DGT_CHECK_ERR(dg_envmap_create(ctx, &d, &env), BAD); /* dynamic needs CUBE */
    d.dynamic = false;
    dg_image zero = ll;
    zero.height = 0;
    d.image = &zero;
    DGT_CHECK_ERR(dg_envmap_create(ctx, &d, &env), BAD);
    d.kind = DG_ENVMAP_SPHERE;
    DGT_CHECK_ERR(dg_envmap_create(ctx, &d, &env), BAD);
    zero = ll;
    zero.pixels = NULL;
    DGT_CHECK_ERR(dg_envmap_create(ctx, &d, &env), BAD);

    /* Textures: wrong type, another context. */
    dg_texture *cube_tex = NULL, *tex2d = NULL;
    DGT_CHECK_OK(dg_texture_cube_from_images(ctx, faces, NULL, &cube_tex));
    DGT_CHECK_OK(dg_texture_from_image(ctx, &ll, NULL, &tex2d));
    memset(&d, 0, sizeof d);
    d.kind = DG_ENVMAP_CUBE;
    d.texture = tex2d;
    DGT_CHECK_ERR(dg_envmap_create(ctx, &d, &env), BAD);
    d.kind = DG_ENVMAP_SPHERE;
    d.texture = cube_tex;
    DGT_CHECK_ERR(dg_envmap_create(ctx, &d, &env), BAD);
    d.texture = tex2d;
    DGT_CHECK_OK(dg_envmap_create(ctx, &d, &env)); /* a texture the caller keeps */
    DGT_CHECK(dg_envmap_texture(env) == tex2d);
    DGT_CHECK_ERR(dg_envmap_draw_background(ctx, env), DG_ERR_UNSUPPORTED); /* sphere maps */
    dg_envmap_destroy(env);
    d.kind = DG_ENVMAP_LATLONG;
    dg_result r = dg_envmap_create(ctx, &d, &env);
    if (dg_context_backend(ctx) == DG_BACKEND_FIXED) {
        DGT_CHECK(r == DG_ERR_UNSUPPORTED); /* the fixed backend converts images on the CPU */
    } else {
        DGT_CHECK(r == DG_OK);
        dg_envmap_destroy(env);
    }

    dg_context_desc cd;
    memset(&cd, 0, sizeof cd);
    cd.profile = dgt_profile();
    cd.width = cd.height = 16;
    dg_context *other = NULL;
    DGT_CHECK_OK(dg_context_create(&cd, &other));
    dg_envmap *other_env = NULL;
    if (other) {
        dg_envmap_desc od;
        memset(&od, 0, sizeof od);
        od.kind = DG_ENVMAP_CUBE;
        od.texture = cube_tex; /* belongs to ctx */
        DGT_CHECK_ERR(dg_envmap_create(other, &od, &other_env), BAD);
        od.texture = NULL;
        od.faces = faces;
        DGT_CHECK_OK(dg_envmap_create(other, &od, &other_env));
        dg_context_make_current(ctx);
    }

    /* Dynamic maps. */
    memset(&d, 0, sizeof d);
    d.kind = DG_ENVMAP_CUBE;
    d.dynamic = true;
    DGT_CHECK_ERR(dg_envmap_create(ctx, &d, &env), BAD); /* no callback */
    d.draw_scene = scene_noop;
    d.size = 1 << 20;
    DGT_CHECK_ERR(dg_envmap_create(ctx, &d, &env), BAD);
    d.size = 16;
    d.znear = 2;
    d.zfar = 1;
    DGT_CHECK_ERR(dg_envmap_create(ctx, &d, &env), BAD);
    d.znear = 0.1f;
    d.zfar = INFINITY;
    DGT_CHECK_ERR(dg_envmap_create(ctx, &d, &env), BAD);
    d.zfar = 0;
    d.clear_color = dg_v4(NAN, 0, 0, 1);
    DGT_CHECK_ERR(dg_envmap_create(ctx, &d, &env), BAD);
    d.clear_color = dg_v4(0, 0, 0, 1);
    DGT_CHECK_OK(dg_envmap_create(ctx, &d, &env));
    DGT_CHECK_ERR(dg_envmap_update(NULL, dg_v3(0, 0, 0)), BAD);
    DGT_CHECK_ERR(dg_envmap_update(env, dg_v3(0, NAN, 0)), BAD);
    DGT_CHECK_OK(dg_envmap_update(env, dg_v3(0, 0, 0)));

    /* Strength, background, draws. */
    DGT_CHECK_ERR(dg_envmap_set_strength(NULL, 0.5f), BAD);
    DGT_CHECK_ERR(dg_envmap_set_strength(env, NAN), BAD);
    DGT_CHECK_ERR(dg_envmap_set_strength(env, 2), BAD);
    DGT_CHECK_NEAR(dg_envmap_get_strength(env), 1.0, 0); /* unchanged by the failures */
    DGT_CHECK_ERR(dg_envmap_draw_background(NULL, env), BAD);
    DGT_CHECK_ERR(dg_envmap_draw_background(ctx, NULL), BAD);
    DGT_CHECK_OK(dg_set_camera_look_at(ctx, dg_v3(0, 0, 3), dg_v3(0, 0, 0), dg_v3(0, 1, 0), 45, 1, 0.1f, 10));
    DGT_CHECK_OK(dg_envmap_draw_background(ctx, env));
    dg_mesh_data md;
    DGT_CHECK_OK(dg_mesh_data_sphere(1, 12, 8, &md));
    dg_mesh *mesh = NULL;
    DGT_CHECK_OK(dg_mesh_create(ctx, &md, &mesh));
    dg_mesh_data_free(&md);
    dg_draw_desc dd;
    memset(&dd, 0, sizeof dd);
    dd.mesh = mesh;
    dd.envmap = env;
    DGT_CHECK_OK(dg_draw(ctx, &dd));
    if (other_env) {
        dd.envmap = other_env;
        DGT_CHECK_ERR(dg_draw(ctx, &dd), BAD);
        DGT_CHECK_ERR(dg_envmap_draw_background(ctx, other_env), BAD);
    }

    /* Cube maps on a context without them: unsupported. A lat-long image
     * still works: a 2D map on the shader backend, the CPU sphere-map
     * fallback on the fixed backend (whose background is unsupported). */
    dg_caps saved = ctx->caps;
    ctx->caps.cube_map = false;
    ctx->caps.cube_map_texgen = false;
    memset(&d, 0, sizeof d);
    d.kind = DG_ENVMAP_CUBE;
    d.faces = faces;
    dg_envmap *none = NULL;
    DGT_CHECK_ERR(dg_envmap_create(ctx, &d, &none), DG_ERR_UNSUPPORTED);
    d.faces = NULL;
    d.image = &ll;
    DGT_CHECK_ERR(dg_envmap_create(ctx, &d, &none), DG_ERR_UNSUPPORTED);
    d.image = NULL;
    d.dynamic = true;
    d.draw_scene = scene_noop;
    DGT_CHECK_ERR(dg_envmap_create(ctx, &d, &none), DG_ERR_UNSUPPORTED);
    memset(&d, 0, sizeof d);
    d.kind = DG_ENVMAP_LATLONG;
    d.image = &ll;
    DGT_CHECK_OK(dg_envmap_create(ctx, &d, &none));
    if (dg_context_backend(ctx) == DG_BACKEND_FIXED) {
        DGT_CHECK_ERR(dg_envmap_draw_background(ctx, none), DG_ERR_UNSUPPORTED);
        DGT_CHECK(dg_texture_get_type(dg_envmap_texture(none)) == DG_TEXTURE_2D);
    }
    dd.envmap = none;
    DGT_CHECK_OK(dg_draw(ctx, &dd));
    dg_envmap_destroy(none);
    ctx->caps = saved;

    /* Still usable: a cube-mapped draw after all the failures. */
    dd.envmap = env;
    DGT_CHECK_OK(dg_draw(ctx, &dd));
    DGT_CHECK_OK(dg_context_check_gl(ctx, "after the envmap errors"));

    dg_envmap_destroy(NULL);
    dg_envmap_destroy(env);
    dg_mesh_destroy(mesh);
    dg_texture_destroy(cube_tex);
    dg_texture_destroy(tex2d);
    free_faces(faces);
    dg_image_free(&ll);
    if (other) {
        dg_envmap_destroy(other_env);
        dg_context_destroy(other);
    }
    dg_context_destroy(ctx);
    return dgt_end();
}
