/* Textures, render targets, read-back, procedural meshes on each profile. */
#include "dgtest.h"

#include <string.h>

static void check_mesh(const dg_mesh_data *m, const char *name, float expect_radius) {
    DGT_CHECK_MSG(m->vertex_count > 0 && m->index_count % 3 == 0, "%s: empty", name);
    int bad_tangent = 0, bad_normal = 0;
    for (uint32_t i = 0; i < m->vertex_count; ++i) {
        const dg_vertex *v = &m->vertices[i];
        dg_vec3 n = dg_v3(v->normal[0], v->normal[1], v->normal[2]);
        dg_vec3 t = dg_v3(v->tangent[0], v->tangent[1], v->tangent[2]);
        if (fabsf(dg_vec3_length(n) - 1) > 1e-4f) bad_normal++;
        if (fabsf(dg_vec3_length(t) - 1) > 1e-4f || fabsf(dg_vec3_dot(n, t)) > 1e-3f) bad_tangent++;
        if (fabsf(v->tangent[3]) != 1.0f) bad_tangent++;
        if (expect_radius > 0) {
            dg_vec3 p = dg_v3(v->position[0], v->position[1], v->position[2]);
            if (fabsf(dg_vec3_length(p) - expect_radius) > 1e-4f) bad_normal++;
        }
    }
    DGT_CHECK_MSG(bad_normal == 0, "%s: %d bad normals/positions", name, bad_normal);
    DGT_CHECK_MSG(bad_tangent == 0, "%s: %d bad tangents", name, bad_tangent);
    /* every triangle winds counter-clockwise seen from outside: its face
     * normal agrees with the vertex normals */
    int wrong = 0;
    for (uint32_t t = 0; t < m->index_count; t += 3) {
        const dg_vertex *a = &m->vertices[m->indices[t]], *b = &m->vertices[m->indices[t + 1]],
                        *c = &m->vertices[m->indices[t + 2]];
        dg_vec3 pa = dg_v3(a->position[0], a->position[1], a->position[2]);
        dg_vec3 e1 = dg_vec3_sub(dg_v3(b->position[0], b->position[1], b->position[2]), pa);
        dg_vec3 e2 = dg_vec3_sub(dg_v3(c->position[0], c->position[1], c->position[2]), pa);
        dg_vec3 fn = dg_vec3_cross(e1, e2);
        if (dg_vec3_length(fn) < 1e-9f) continue; /* pole triangles */
        dg_vec3 vn = dg_v3(a->normal[0] + b->normal[0] + c->normal[0], a->normal[1] + b->normal[1] + c->normal[1],
                           a->normal[2] + b->normal[2] + c->normal[2]);
        if (dg_vec3_dot(fn, vn) <= 0) wrong++;
    }
    DGT_CHECK_MSG(wrong == 0, "%s: %d triangles wound clockwise", name, wrong);
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);

    dg_mesh_data m;
    DGT_CHECK_OK(dg_mesh_data_sphere(2.0f, 16, 8, &m));
    check_mesh(&m, "sphere", 2.0f);
    dg_mesh_data_free(&m);
    DGT_CHECK_OK(dg_mesh_data_cube(1.0f, &m));
    check_mesh(&m, "cube", 0);
    DGT_CHECK(m.vertex_count == 24 && m.index_count == 36);
    dg_mesh_data_free(&m);
    DGT_CHECK_OK(dg_mesh_data_plane(4.0f, 3, 2.0f, &m));
    check_mesh(&m, "plane", 0);
    DGT_CHECK(m.vertex_count == 16 && m.index_count == 54);
    dg_mesh_data_free(&m);
    DGT_CHECK_OK(dg_mesh_data_torus(1.0f, 0.25f, 24, 12, &m));
    check_mesh(&m, "torus", 0);
    dg_mesh_data_free(&m);
    DGT_CHECK_OK(dg_mesh_data_cylinder(0.5f, 2.0f, 12, &m));
    check_mesh(&m, "cylinder", 0);
    dg_vec3 mn, mx;
    DGT_CHECK_OK(dg_mesh_data_bounds(&m, &mn, &mx));
    DGT_CHECK_NEAR(mx.y, 1.0, 1e-6);
    DGT_CHECK_NEAR(mn.y, -1.0, 1e-6);
    dg_mesh_data_free(&m);

    dg_context *ctx = dgt_context(32, 32);
    if (!ctx) return dgt_end();

    /* a render target renders and reads back; the default framebuffer is
     * untouched meanwhile */
    dg_render_target_desc rd;
    memset(&rd, 0, sizeof rd);
    rd.width = 16;
    rd.height = 8;
    rd.stencil = true;
    dg_render_target *rt = NULL;
    DGT_CHECK_OK(dg_render_target_create(ctx, &rd, &rt));
    dg_clear(ctx, 0, 0, 0, 1);
    DGT_CHECK_OK(dg_render_target_bind(rt));
    dg_clear(ctx, 0.0f, 1.0f, 0.0f, 1.0f);
    dg_image img = dgt_read(ctx);
    DGT_CHECK(img.width == 16 && img.height == 8);
    float px[4];
    dgt_pixel(&img, 3, 3, px);
    DGT_CHECK_NEAR(px[1], 1.0, 1e-6);
    dg_image_free(&img);
    /* draw the target's texture onto the default framebuffer's left half */
    DGT_CHECK_OK(dg_context_bind_default(ctx));
    const float tint[4] = {1.0f, 0.5f, 1.0f, 1.0f};
    DGT_CHECK_OK(dg_draw_texture_rect(ctx, dg_render_target_texture(rt), -1, -1, 0, 1, tint, DG_BLEND_NONE));
    img = dgt_read(ctx);
    dgt_pixel(&img, 4, 16, px);
    DGT_CHECK_NEAR(px[1], 0.5, 1.0 / 255); /* green x 0.5 tint */
    dgt_pixel(&img, 28, 16, px);
    DGT_CHECK_NEAR(px[1], 0.0, 1e-6);      /* right half still cleared */
    dg_image_free(&img);
    dg_render_target_destroy(rt);

    /* float read-back of an RGBA8 target returns bytes / 255 */
    float fpx[4 * 4];
    dg_clear(ctx, 0.2f, 0.4f, 0.6f, 1.0f);
    DGT_CHECK_OK(dg_read_pixels_float(ctx, 0, 0, 2, 2, fpx));
    DGT_CHECK_NEAR(fpx[0], 51.0 / 255, 1e-6);

    /* half-float textures round-trip where renderable */
    const dg_caps *caps = dg_context_caps(ctx);
    if (caps->half_float_render) {
        rd.color_format = DG_FORMAT_RGBA16F;
        rd.stencil = false;
        rd.width = rd.height = 4;
        DGT_CHECK_OK(dg_render_target_create(ctx, &rd, &rt));
        dg_render_target_bind(rt);
        dg_clear(ctx, 3.25f, -2.0f, 0.001f, 1.0f); /* out of 0..1: a float target keeps it */
        dg_result r = dg_read_pixels_float(ctx, 0, 0, 1, 1, fpx);
        if (r == DG_OK) {
            DGT_CHECK_NEAR(fpx[0], 3.25, 1e-3);
            DGT_CHECK_NEAR(fpx[1], -2.0, 1e-3);
        }
        dg_render_target_destroy(rt);
        dg_context_bind_default(ctx);
    } else {
        rd.color_format = DG_FORMAT_RGBA16F;
        DGT_CHECK_ERR(dg_render_target_create(ctx, &rd, &rt), DG_ERR_UNSUPPORTED);
    }

    /* half conversion */
    {
        extern uint16_t dgi_float_to_half(float f);
        extern float dgi_half_to_float(uint16_t h);
        const float vals[] = {0.0f, 1.0f, -2.5f, 65504.0f, 6.1035e-05f, 5.96e-08f, 0.333333f, 1e6f};
        for (int i = 0; i < 7; ++i) {
            float back = dgi_half_to_float(dgi_float_to_half(vals[i]));
            DGT_CHECK_MSG(fabsf(back - vals[i]) <= fabsf(vals[i]) * 1e-3f + 6e-8f, "half(%g) = %g", vals[i], back);
        }
        DGT_CHECK(isinf(dgi_half_to_float(dgi_float_to_half(1e6f))));
    }

    /* a cube map from six images */
    dg_image faces[6];
    int cube_ok = 1;
    for (int f = 0; f < 6; ++f) {
        uint8_t c[4] = {(uint8_t)(40 * f), 0, 0, 255};
        cube_ok &= dg_image_checker(8, 8, 1, c, c, &faces[f]) == DG_OK;
    }
    dg_texture *cube = NULL;
    DGT_CHECK(cube_ok);
    DGT_CHECK_OK(dg_texture_cube_from_images(ctx, faces, NULL, &cube));
    DGT_CHECK(dg_texture_get_type(cube) == DG_TEXTURE_CUBE);
    dg_texture_destroy(cube);
    /* mismatched faces are refused */
    dg_image_free(&faces[3]);
    dg_image_alloc(4, 4, 4, &faces[3]);
    DGT_CHECK_ERR(dg_texture_cube_from_images(ctx, faces, NULL, &cube), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK(cube == NULL);
    for (int f = 0; f < 6; ++f) dg_image_free(&faces[f]);

    /* mipmapped 2D texture from a noise image; texture update */
    dg_image noise;
    DGT_CHECK_OK(dg_image_noise(64, 64, 4, 7u, &noise));
    dg_texture_desc td;
    memset(&td, 0, sizeof td);
    td.mipmaps = true;
    td.format = DG_FORMAT_R8;
    dg_texture *tex = NULL;
    DGT_CHECK_OK(dg_texture_from_image(ctx, &noise, &td, &tex));
    int tw, th;
    dg_texture_size(tex, &tw, &th);
    DGT_CHECK(tw == 64 && th == 64 && dg_texture_gl_name(tex) != 0);
    DGT_CHECK_OK(dg_texture_update(tex, 0, noise.pixels));
    DGT_CHECK_ERR(dg_texture_update(tex, 1, noise.pixels), DG_ERR_INVALID_ARGUMENT);
    dg_texture_destroy(tex);
    dg_image_free(&noise);

    /* a loaded model: OBJ always (assimp, or DMGL's own OBJ reader without it) */
    {
        dg_model_load_desc ld;
        memset(&ld, 0, sizeof ld);
        ld.center_and_scale = true;
        DGT_CHECK_OK(dg_model_load(dgt_asset_path("models/suzanne.obj"), &ld, &m));
        DGT_CHECK_MSG(m.index_count / 3 == 3872, "Suzanne has %u triangles", m.index_count / 3);
        float rmax = 0;
        for (uint32_t i = 0; i < m.vertex_count; ++i)
            rmax = fmaxf(rmax, dg_vec3_length(dg_v3(m.vertices[i].position[0], m.vertices[i].position[1],
                                                    m.vertices[i].position[2])));
        DGT_CHECK_NEAR(rmax, 1.0, 1e-4); /* scaled to a unit ball */
        dg_mesh *gm = NULL;
        DGT_CHECK_OK(dg_mesh_create(ctx, &m, &gm));
        DGT_CHECK(dg_mesh_get_data(gm)->vertex_count == m.vertex_count);
        dg_mesh_destroy(gm);
        dg_mesh_data_free(&m);
        if (dg_model_loading_available()) {
            DGT_CHECK_OK(dg_model_load(dgt_asset_path("models/suzanne.glb"), NULL, &m));
            DGT_CHECK(m.index_count / 3 == 3872);
            dg_mesh_data_free(&m);
        } else {
            DGT_CHECK_ERR(dg_model_load(dgt_asset_path("models/suzanne.glb"), NULL, &m), DG_ERR_UNSUPPORTED);
        }
    }
    dg_context_destroy(ctx);
    return dgt_end();
}
