/* Big draws split into parts with a flush between (llvmpipe, see
 * DGI_DRAW_SPLIT_LLVMPIPE) draw exactly the pixels of one draw: meshes
 * (lit, planar-shadow casters), billboards as points, instanced quads,
 * expanded quads and ES 1.1 quads, a mesh pushing the GPU fluid, sorted and alpha-blended so a part drawn
 * out of order or from the wrong offset would change the image. The split
 * size is forced small and odd so that parts end mid-quad. */
#include "dgtest.h"

#include "core/context_internal.h"
#include "dmgl/dmgl.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define W 96
#define H 96
#define NEVER (1 << 30)
#define SMALL 61

static int count_differences(const dg_image *a, const dg_image *b) {
    int n = 0;
    for (int i = 0; i < a->width * a->height * 4; ++i) n += a->pixels[i] != b->pixels[i];
    return n;
}

static int count_lit(const dg_image *img) {
    int n = 0;
    for (int i = 0; i < img->width * img->height; ++i)
        n += img->pixels[4 * i] + img->pixels[4 * i + 1] + img->pixels[4 * i + 2] > 30;
    return n;
}

/* A fine sphere over a floor with its planar shadow. */
static dg_image draw_meshes(dg_context *ctx, dg_mesh *sphere, dg_mesh *floor) {
    dg_clear(ctx, 0, 0, 0, 1);
    dg_material m = dg_material_default();
    dg_draw_desc d;
    memset(&d, 0, sizeof d);
    d.mesh = floor;
    d.material = &m;
    d.model = dg_mat4_translate(dg_v3(0, -1.0f, 0));
    DGT_CHECK_OK(dg_draw(ctx, &d));
    d.mesh = sphere;
    d.model = dg_mat4_translate(dg_v3(0, 0.2f, 0));
    DGT_CHECK_OK(dg_draw(ctx, &d));
    dg_shadow_caster caster = {.mesh = sphere, .model = d.model, .closed = true};
    dg_shadow_receiver recv;
    memset(&recv, 0, sizeof recv);
    recv.plane = dg_v4(0, 1, 0, 1.0f);
    recv.mesh = floor;
    recv.model = dg_mat4_translate(dg_v3(0, -1.0f, 0));
    dg_planar_shadow_desc sd;
    memset(&sd, 0, sizeof sd);
    sd.casters = &caster;
    sd.caster_count = 1;
    sd.receivers = &recv;
    sd.receiver_count = 1;
    DGT_CHECK_OK(dg_draw_planar_shadows(ctx, &sd));
    return dgt_read(ctx);
}

#define NBB 3000

static dg_image draw_billboards(dg_context *ctx, dg_billboard_mode mode, dg_texture *tex, int *draw_calls,
                                bool *points) {
    dg_billboard_style style;
    memset(&style, 0, sizeof style);
    style.mode = mode;
    dg_billboard_batch_desc bd;
    memset(&bd, 0, sizeof bd);
    bd.capacity = NBB;
    bd.style = style;
    dg_billboard_batch *b = NULL;
    DGT_CHECK_OK(dg_billboard_batch_create(ctx, &bd, &b));
    static dg_vec3 pos[NBB];
    static dg_vec4 col[NBB];
    for (int i = 0; i < NBB; ++i) {
        float a = (float)i * 2.39996f, r = 1.6f * sqrtf((float)i / NBB);
        pos[i] = dg_v3(r * cosf(a), r * sinf(a), 0.8f * sinf((float)i * 0.7f));
        col[i] = dg_v4(0.3f + 0.7f * (float)(i % 7) / 6.0f, 0.2f + 0.8f * (float)(i % 5) / 4.0f, 1.0f - (float)(i % 3) / 3.0f,
                       0.45f);
    }
    dg_billboard_data data;
    memset(&data, 0, sizeof data);
    data.positions = pos;
    data.colors = col;
    data.size = (dg_vec2){0.16f, 0.16f};
    DGT_CHECK_OK(dg_billboard_batch_set(b, NBB, &data));
    dg_billboard_draw_desc dd;
    memset(&dd, 0, sizeof dd);
    dd.texture = tex;
    dd.blend = DG_BLEND_ALPHA;
    dd.sort = true;
    dd.no_depth_write = true;
    dg_clear(ctx, 0, 0, 0, 1);
    DGT_CHECK_OK(dg_billboard_batch_draw(b, &dd));
    dg_billboard_stats st;
    DGT_CHECK_OK(dg_billboard_batch_stats(b, &st));
    *draw_calls = st.draw_calls;
    *points = st.point_sprites;
    dg_image img = dgt_read(ctx);
    dg_billboard_batch_destroy(b);
    return img;
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    dg_context *ctx = dgt_context(W, H);
    if (!ctx) return dgt_end();
    const dg_caps *caps = dg_context_caps(ctx);
    if (strstr(caps->renderer, "llvmpipe")) {
        DGT_CHECK_MSG(caps->software_rasterizer, "llvmpipe is a software rasteriser");
        DGT_CHECK_MSG(dgi_draw_split(ctx) == DGI_DRAW_SPLIT_LLVMPIPE, "llvmpipe splits big draws (%d)",
                      dgi_draw_split(ctx));
    }
    DGT_CHECK_OK(dg_set_camera_look_at(ctx, dg_v3(0.5f, 1.2f, 4.0f), dg_v3(0, 0, 0), dg_v3(0, 1, 0), 45.0f, 1.0f, 0.5f,
                                       20.0f));
    dg_light light;
    memset(&light, 0, sizeof light);
    light.direction = dg_v3(-0.4f, -1.0f, -0.3f);
    DGT_CHECK_OK(dg_set_light(ctx, &light));

    /* meshes: 48 x 24 sphere, about 2,200 triangles, 37 parts */
    dg_mesh_data md;
    dg_mesh *sphere = NULL, *floor = NULL;
    DGT_CHECK_OK(dg_mesh_data_sphere(1.0f, 48, 24, &md));
    DGT_CHECK_OK(dg_mesh_create(ctx, &md, &sphere));
    dg_mesh_data_free(&md);
    DGT_CHECK_OK(dg_mesh_data_plane(6.0f, 12, 1.0f, &md));
    DGT_CHECK_OK(dg_mesh_create(ctx, &md, &floor));
    dg_mesh_data_free(&md);
    dgi_draw_split_override = NEVER;
    dg_image whole = draw_meshes(ctx, sphere, floor);
    dgi_draw_split_override = SMALL;
    dg_image parts = draw_meshes(ctx, sphere, floor);
    DGT_CHECK_MSG(count_lit(&whole) > W * H / 4, "the scene is drawn (%d lit pixels)", count_lit(&whole));
    int diff = count_differences(&whole, &parts);
    DGT_CHECK_MSG(diff == 0, "meshes: %d channel values differ between one draw and parts", diff);
    if (diff) {
        dgt_save(&whole, "draw_split_mesh_whole");
        dgt_save(&parts, "draw_split_mesh_parts");
    }
    dg_image_free(&whole);
    dg_image_free(&parts);

    /* billboards: screen-aligned (points on ES 2/3) and world-oriented (quads) */
    uint8_t dot[8 * 8 * 4];
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x) {
            float du = (x + 0.5f) / 4.0f - 1.0f, dv = (y + 0.5f) / 4.0f - 1.0f, rr = du * du + dv * dv;
            uint8_t *p = dot + (y * 8 + x) * 4;
            p[0] = p[1] = p[2] = 255;
            p[3] = (uint8_t)(rr < 1 ? 255.0f * (1 - rr) + 0.5f : 0);
        }
    dg_texture_desc td;
    memset(&td, 0, sizeof td);
    td.width = td.height = 8;
    td.wrap = DG_WRAP_CLAMP;
    td.data[0] = dot;
    dg_texture *tex = NULL;
    DGT_CHECK_OK(dg_texture_create(ctx, &td, &tex));
    const dg_billboard_mode modes[2] = {DG_BILLBOARD_SCREEN, DG_BILLBOARD_WORLD};
    for (int k = 0; k < 2; ++k) {
        int calls_whole = 0, calls_parts = 0;
        bool points_whole = false, points_parts = false;
        dgi_draw_split_override = NEVER;
        whole = draw_billboards(ctx, modes[k], tex, &calls_whole, &points_whole);
        dgi_draw_split_override = SMALL;
        parts = draw_billboards(ctx, modes[k], tex, &calls_parts, &points_parts);
        const char *kind = points_whole ? "points" : "quads";
        DGT_CHECK_MSG(count_lit(&whole) > W * H / 8, "%s: billboards drawn (%d lit pixels)", kind, count_lit(&whole));
        DGT_CHECK_MSG(points_whole == points_parts, "%s: same pipeline", kind);
        DGT_CHECK_MSG(calls_whole == 1, "%s: one draw call unsplit (%d)", kind, calls_whole);
        int prims = points_whole ? NBB : 2 * NBB;
        /* parts of at most SMALL primitives (whole quads for instances) */
        DGT_CHECK_MSG(calls_parts >= prims / (SMALL + 1) && calls_parts <= dgi_draw_parts(ctx, prims),
                      "%s: %d parts for %d primitives", kind, calls_parts, prims);
        diff = count_differences(&whole, &parts);
        DGT_CHECK_MSG(diff == 0, "%s: %d channel values differ between one draw and parts", kind, diff);
        if (diff) {
            dgt_save(&whole, k ? "draw_split_quads_whole" : "draw_split_points_whole");
            dgt_save(&parts, k ? "draw_split_quads_parts" : "draw_split_points_parts");
        }
        dg_image_free(&whole);
        dg_image_free(&parts);
    }
    /* the fluid2d GPU engine rasterises a moving mesh into its grid */
    if (dgt_profile() != DG_PROFILE_ES1) {
        DGT_CHECK_OK(dg_mesh_data_sphere(0.8f, 48, 24, &md));
        dg_mat4 cur = dg_mat4_mul(dg_mat4_perspective(45.0f, 1.0f, 0.1f, 20.0f), dg_mat4_translate(dg_v3(0, 0, -4)));
        dg_mat4 prev = dg_mat4_mul(cur, dg_mat4_translate(dg_v3(-0.06f, 0.02f, 0)));
        float *field[2][2];
        for (int k = 0; k < 2; ++k) {
            dgi_draw_split_override = k ? SMALL : NEVER;
            dg_fluid2d_desc fd;
            memset(&fd, 0, sizeof fd);
            fd.width = fd.height = 48;
            fd.engine = DG_FLUID2D_ENGINE_GPU;
            dg_fluid2d *fl = NULL;
            DGT_CHECK_OK(dg_fluid2d_create(ctx, &fd, &fl));
            DGT_CHECK_OK(dg_fluid2d_inject_mesh(fl, &md, prev, cur, 0.02f));
            DGT_CHECK_OK(dg_fluid2d_step(fl, 0.02f));
            field[k][0] = calloc(48 * 48 * 2, sizeof(float));
            field[k][1] = calloc(48 * 48, sizeof(float));
            DGT_CHECK_OK(dg_fluid2d_read(fl, DG_FLUID2D_VELOCITY_FACES, field[k][0], 48 * 48 * 2));
            DGT_CHECK_OK(dg_fluid2d_read(fl, DG_FLUID2D_OBSTACLE, field[k][1], 48 * 48));
            dg_fluid2d_destroy(fl);
        }
        int solid = 0, moving = 0, vel_diff = 0, obs_diff = 0;
        for (int i = 0; i < 48 * 48; ++i) {
            solid += field[0][1][i] > 0.5f;
            obs_diff += field[0][1][i] != field[1][1][i];
        }
        for (int i = 0; i < 48 * 48 * 2; ++i) {
            moving += field[0][0][i] != 0.0f;
            vel_diff += field[0][0][i] != field[1][0][i];
        }
        DGT_CHECK_MSG(solid > 50 && moving > 50, "fluid: the mesh is rasterised (%d solid cells, %d moving faces)", solid,
                      moving);
        DGT_CHECK_MSG(vel_diff == 0 && obs_diff == 0, "fluid: %d velocity and %d obstacle values differ in parts",
                      vel_diff, obs_diff);
        for (int k = 0; k < 2; ++k) {
            free(field[k][0]);
            free(field[k][1]);
        }
        dg_mesh_data_free(&md);
    }
    dgi_draw_split_override = 0;
    dg_texture_destroy(tex);
    dg_mesh_destroy(sphere);
    dg_mesh_destroy(floor);
    dg_context_destroy(ctx);
    return dgt_end();
}
