/* A sprite atlas does not bleed: the centre image of a 3x3 atlas, opaque
 * green to its edges, surrounded by opaque red and blue neighbours, drawn
 * magnified 8x, at 1x, and minified to 1/2, 1/4 and 1/8 (mipmapped), turned
 * in the screen plane and tilted away from the viewer, shows no red or blue
 * at all (every channel <= 2/255 of rounding). The same draws from a packed
 * atlas (dg_billboard_atlas_cell, no gutters) do bleed: the check can fail. */
#include "dgtest.h"

#include "dmgl/dmgl.h"

#include <math.h>
#include <string.h>

#define CELL 64
#define SIZE 600

static dg_image solid(uint8_t r, uint8_t g, uint8_t b) {
    dg_image im;
    memset(&im, 0, sizeof im);
    if (dg_image_alloc(CELL, CELL, 4, &im) != DG_OK) return im;
    for (int i = 0; i < CELL * CELL; ++i) {
        im.pixels[4 * i] = r;
        im.pixels[4 * i + 1] = g;
        im.pixels[4 * i + 2] = b;
        im.pixels[4 * i + 3] = 255;
    }
    return im;
}

/* Pixels showing a neighbour's colour (red or blue above 2/255), and the
 * pixels of the sprite itself (green above 128). */
static void count(dg_context *ctx, long *bleed, long *sprite) {
    dg_image img = dgt_read(ctx);
    *bleed = *sprite = 0;
    for (int i = 0; i < img.width * img.height; ++i) {
        const uint8_t *p = img.pixels + 4 * i;
        *bleed += p[0] > 2 || p[2] > 2;
        *sprite += p[1] > 128;
    }
    dg_image_free(&img);
}

/* A quad of `size` pixels at the screen's centre (ortho camera, one unit a
 * pixel), turned by `spin` in the screen plane and tilted by `tilt` about X. */
static dg_result draw_quad(dg_context *ctx, const dg_mesh *quad, dg_texture *tex, float size, float spin, float tilt) {
    dg_material m = dg_material_default();
    m.diffuse = dg_v4(1, 1, 1, 1);
    m.texture = tex;
    dg_draw_desc d;
    memset(&d, 0, sizeof d);
    d.mesh = quad;
    d.material = &m;
    d.unlit = true;
    d.blend = DG_BLEND_PREMULTIPLIED;
    d.model = dg_mat4_mul(dg_mat4_rotate(dg_v3(1, 0, 0), tilt),
                          dg_mat4_mul(dg_mat4_rotate(dg_v3(0, 0, 1), spin), dg_mat4_scale(dg_v3(size, size, 1))));
    return dg_draw(ctx, &d);
}

/* The unit quad with its uvs mapped onto rect. */
static dg_result make_quad(dg_context *ctx, dg_vec4 rect, dg_mesh **out) {
    dg_mesh_data md;
    dg_result r = dg_billboard_quad_data(&md);
    if (r != DG_OK) return r;
    for (uint32_t i = 0; i < md.vertex_count; ++i) {
        float *uv = md.vertices[i].uv;
        uv[0] = rect.x + uv[0] * (rect.z - rect.x);
        uv[1] = rect.y + uv[1] * (rect.w - rect.y);
    }
    r = dg_mesh_create(ctx, &md, out);
    dg_mesh_data_free(&md);
    return r;
}

static const float k_sizes[] = {8.0f * CELL, CELL, CELL / 2.0f, CELL / 4.0f, CELL / 8.0f};
static const float k_spins[] = {0.0f, 0.5f, 1.1f};
static const float k_tilts[] = {0.0f, 1.0f};

/* Every scale, spin and tilt; returns the most bleeding pixels of one draw. */
static long run_all(dg_context *ctx, const dg_mesh *quad, dg_texture *tex, const char *what, bool expect_clean) {
    long worst = 0;
    for (size_t a = 0; a < sizeof k_sizes / sizeof *k_sizes; ++a)
        for (size_t b = 0; b < sizeof k_spins / sizeof *k_spins; ++b)
            for (size_t c = 0; c < sizeof k_tilts / sizeof *k_tilts; ++c) {
                dg_clear(ctx, 0, 0, 0, 1);
                DGT_CHECK_OK(draw_quad(ctx, quad, tex, k_sizes[a], k_spins[b], k_tilts[c]));
                long bleed, sprite;
                count(ctx, &bleed, &sprite);
                if (bleed > worst) worst = bleed;
                if (expect_clean) {
                    /* the sprite is there: at least a third of its projected area is green */
                    double area = k_sizes[a] * k_sizes[a] * cos(k_tilts[c]);
                    DGT_CHECK_MSG(sprite >= area / 3 - 4, "%s: %.0f px at spin %.1f tilt %.1f shows %ld green pixels (area %.0f)",
                                  what, k_sizes[a], k_spins[b], k_tilts[c], sprite, area);
                    DGT_CHECK_MSG(bleed == 0, "%s: %.0f px at spin %.1f tilt %.1f shows %ld pixels of a neighbour's colour",
                                  what, k_sizes[a], k_spins[b], k_tilts[c], bleed);
                }
            }
    return worst;
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    dg_context *ctx = dgt_context(SIZE, SIZE);
    if (!ctx) return dgt_end();
    /* one world unit a pixel, the quad at the centre */
    DGT_CHECK_OK(dg_set_camera(ctx, dg_mat4_look_at(dg_v3(0, 0, 1000), dg_v3(0, 0, 0), dg_v3(0, 1, 0)),
                               dg_mat4_ortho(-SIZE / 2.0f, SIZE / 2.0f, -SIZE / 2.0f, SIZE / 2.0f, 1.0f, 3000.0f)));
    dg_image cells[9];
    for (int i = 0; i < 9; ++i) cells[i] = i == 4 ? solid(0, 255, 0) : (i & 1) ? solid(255, 0, 0) : solid(0, 0, 255);

    /* the atlas: every neighbour opaque to its edge, the sprite too */
    dg_sprite_atlas_desc ad;
    memset(&ad, 0, sizeof ad);
    ad.cells = cells;
    ad.cell_count = 9;
    dg_sprite_atlas *atlas = NULL;
    DGT_CHECK_OK(dg_sprite_atlas_create(ctx, &ad, &atlas));
    DGT_CHECK_MSG(dg_sprite_atlas_clean_levels(atlas) >= 3, "clean down to 1/8 scale: levels 0..%d",
                  dg_sprite_atlas_clean_levels(atlas));
    dg_vec4 rect;
    DGT_CHECK_OK(dg_sprite_atlas_cell(atlas, 4, &rect));
    dg_mesh *quad = NULL;
    if (atlas && make_quad(ctx, rect, &quad) == DG_OK) {
        run_all(ctx, quad, dg_sprite_atlas_texture(atlas), "sprite atlas", true);
        dg_mesh_destroy(quad);
        quad = NULL;
    }

    /* the packed atlas: the same images edge to edge, the plain grid cell */
    dg_image packed;
    if (dg_image_alloc(3 * CELL, 3 * CELL, 4, &packed) == DG_OK) {
        for (int i = 0; i < 9; ++i)
            for (int y = 0; y < CELL; ++y)
                memcpy(packed.pixels + (((size_t)(i / 3) * CELL + y) * 3 * CELL + (size_t)(i % 3) * CELL) * 4,
                       cells[i].pixels + (size_t)y * CELL * 4, CELL * 4);
        dg_texture_desc td;
        memset(&td, 0, sizeof td);
        td.mipmaps = dgt_profile() != DG_PROFILE_ES2 && dgt_profile() != DG_PROFILE_ES1; /* 192 texels: NPOT */
        td.wrap = DG_WRAP_CLAMP;
        dg_texture *tex = NULL;
        DGT_CHECK_OK(dg_texture_from_image(ctx, &packed, &td, &tex));
        DGT_CHECK_OK(dg_billboard_atlas_cell(3, 3, 4, &rect));
        if (tex && make_quad(ctx, rect, &quad) == DG_OK) {
            long worst = run_all(ctx, quad, tex, "packed atlas", false);
            DGT_CHECK_MSG(worst > 0, "the packed atlas bleeds somewhere (worst draw: %ld pixels)", worst);
            printf("packed atlas without gutters: up to %ld pixels of a neighbour's colour in one draw\n", worst);
            dg_mesh_destroy(quad);
        }
        dg_texture_destroy(tex);
        dg_image_free(&packed);
    }

    /* bad input: a clear error, nothing made */
    dg_sprite_atlas *bad = (dg_sprite_atlas *)1;
    DGT_CHECK_ERR(dg_sprite_atlas_create(ctx, NULL, &bad), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK(bad == NULL);
    ad.cell_count = 0;
    DGT_CHECK_ERR(dg_sprite_atlas_create(ctx, &ad, &bad), DG_ERR_INVALID_ARGUMENT);
    ad.cell_count = 9;
    ad.gutter = -1;
    DGT_CHECK_ERR(dg_sprite_atlas_create(ctx, &ad, &bad), DG_ERR_INVALID_ARGUMENT);
    ad.gutter = 0;
    dg_image three;
    if (dg_image_alloc(8, 8, 3, &three) == DG_OK) {
        ad.cells = &three;
        ad.cell_count = 1;
        DGT_CHECK_ERR(dg_sprite_atlas_create(ctx, &ad, &bad), DG_ERR_INVALID_ARGUMENT);
        dg_image_free(&three);
    }
    DGT_CHECK_ERR(dg_sprite_atlas_cell(atlas, 9, &rect), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_sprite_atlas_cell(NULL, 0, &rect), DG_ERR_INVALID_ARGUMENT);
    dg_sprite_atlas_destroy(NULL);

    dg_sprite_atlas_destroy(atlas);
    for (int i = 0; i < 9; ++i) dg_image_free(&cells[i]);
    dg_context_destroy(ctx);
    return dgt_end();
}
