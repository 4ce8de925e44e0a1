/* Sprite atlases that do not bleed: each image sits centred in a
 * power-of-two slot aligned to its size, the rest of the slot repeating the
 * image's edge texels (a gutter), colours premultiplied by alpha. Mipmaps
 * made by 2x2 averaging then never mix two slots, and a bilinear (or
 * trilinear) sample at mip level L reads texels within 2^L level-0 texels
 * of its position: with the texture rectangle inset by half a texel, levels
 * whose texels are no larger than the narrowest gutter read only their own
 * slot (dg_sprite_atlas_clean_levels). See include/dmgl/effect_billboard.h. */
#include "core/internal.h"
#include "dmgl/effect_billboard.h"

#include <string.h>

struct dg_sprite_atlas {
    dg_texture *texture;
    int count, columns, rows, slot, width, height, clean_levels;
    int *image_w, *image_h; /* per cell */
};

static int pot_at_least(int n) {
    int p = 1;
    while (p < n) p <<= 1;
    return p;
}

/* 88 lines: the argument checks, the layout and the upload read best as
 * one sequence. */
dg_result dg_sprite_atlas_create(dg_context *ctx, const dg_sprite_atlas_desc *desc, dg_sprite_atlas **out) {
    static const char *fn = "dg_sprite_atlas_create";
    DGI_CHECK_ARG(out, fn, "out is NULL");
    *out = NULL;
    DGI_CHECK_ARG(ctx, fn, "ctx is NULL");
    DGI_CHECK_ARG(desc, fn, "desc is NULL");
    DGI_CHECK_ARG(desc->cells && desc->cell_count >= 1 && desc->cell_count <= 4096, fn,
                  "cells must hold 1..4096 images");
    DGI_CHECK_ARG(desc->columns >= 0 && desc->columns <= 4096, fn, "columns must be 0..4096");
    DGI_CHECK_ARG(desc->gutter >= 0 && desc->gutter <= 256, fn, "gutter must be 0..256 texels");
    int largest = 1;
    for (int i = 0; i < desc->cell_count; ++i) {
        const dg_image *im = &desc->cells[i];
        if (!im->pixels || im->channels != 4 || im->width < 1 || im->height < 1 || im->width > 4096 ||
            im->height > 4096)
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: cell %d is not an RGBA image of 1..4096 texels a side", fn, i);
        if (im->width > largest) largest = im->width;
        if (im->height > largest) largest = im->height;
    }
    /* 8 texels: levels 0..3 (down to 1/8 scale) stay clean */
    int gutter = pot_at_least(desc->gutter > 0 ? desc->gutter : 8);
    int slot = pot_at_least(largest + 2 * gutter);
    int columns = desc->columns > 0 ? desc->columns : 1;
    if (desc->columns == 0)
        while (columns * columns < desc->cell_count) columns++;
    int rows = (desc->cell_count + columns - 1) / columns;
    long long w = (long long)pot_at_least(columns * slot), h = (long long)pot_at_least(rows * slot);
    if (w > 8192 || h > 8192)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: the atlas would be %lldx%lld texels (at most 8192 a side)", fn, w, h);
    dg_sprite_atlas *a = dgi_calloc(1, sizeof *a);
    int *sizes = dgi_calloc((size_t)desc->cell_count * 2, sizeof *sizes);
    dg_image img;
    memset(&img, 0, sizeof img);
    dg_result r = a && sizes ? dg_image_alloc((int)w, (int)h, 4, &img) : dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory", fn);
    if (r != DG_OK) {
        dgi_free(a);
        dgi_free(sizes);
        return r;
    }
    memset(img.pixels, 0, (size_t)w * (size_t)h * 4);
    int narrowest = slot;
    for (int i = 0; i < desc->cell_count; ++i) {
        const dg_image *im = &desc->cells[i];
        int sx = (i % columns) * slot, sy = (i / columns) * slot;
        int ox = (slot - im->width) / 2, oy = (slot - im->height) / 2;
        int g = ox < oy ? ox : oy;
        if (slot - im->width - ox < g) g = slot - im->width - ox;
        if (slot - im->height - oy < g) g = slot - im->height - oy;
        if (g < narrowest) narrowest = g;
        for (int y = 0; y < slot; ++y) {
            int iy = y - oy < 0 ? 0 : y - oy >= im->height ? im->height - 1 : y - oy; /* edge repeated */
            for (int x = 0; x < slot; ++x) {
                int ix = x - ox < 0 ? 0 : x - ox >= im->width ? im->width - 1 : x - ox;
                const uint8_t *s = im->pixels + ((size_t)iy * (size_t)im->width + (size_t)ix) * 4;
                uint8_t *d = img.pixels + ((size_t)(sy + y) * (size_t)w + (size_t)(sx + x)) * 4;
                for (int c = 0; c < 3; ++c)
                    d[c] = desc->premultiplied ? s[c] : (uint8_t)((s[c] * s[3] + 127) / 255);
                d[3] = s[3];
            }
        }
        sizes[2 * i] = im->width;
        sizes[2 * i + 1] = im->height;
    }
    int clean = 0;
    while ((2 << clean) <= narrowest) clean++;
    dg_texture_desc td;
    memset(&td, 0, sizeof td);
    td.mipmaps = !desc->no_mipmaps;
    td.wrap = DG_WRAP_CLAMP;
    r = dg_texture_from_image(ctx, &img, &td, &a->texture);
    dg_image_free(&img);
    if (r != DG_OK) {
        dgi_free(sizes);
        dgi_free(a);
        return r;
    }
    a->count = desc->cell_count;
    a->columns = columns;
    a->rows = rows;
    a->slot = slot;
    a->width = (int)w;
    a->height = (int)h;
    a->clean_levels = desc->no_mipmaps ? 0 : clean;
    a->image_w = sizes;
    a->image_h = sizes + 1;
    *out = a;
    return DG_OK;
}

void dg_sprite_atlas_destroy(dg_sprite_atlas *a) {
    if (!a) return;
    dg_texture_destroy(a->texture);
    dgi_free(a->image_w);
    dgi_free(a);
}

dg_texture *dg_sprite_atlas_texture(const dg_sprite_atlas *a) { return a ? a->texture : NULL; }

int dg_sprite_atlas_clean_levels(const dg_sprite_atlas *a) { return a ? a->clean_levels : 0; }

dg_result dg_sprite_atlas_cell(const dg_sprite_atlas *a, int index, dg_vec4 *out) {
    static const char *fn = "dg_sprite_atlas_cell";
    DGI_CHECK_ARG(out, fn, "out is NULL");
    *out = dg_v4(0, 0, 1, 1);
    DGI_CHECK_ARG(a, fn, "atlas is NULL");
    DGI_CHECK_ARG(index >= 0 && index < a->count, fn, "index outside the atlas");
    int iw = a->image_w[2 * index], ih = a->image_h[2 * index];
    int x0 = (index % a->columns) * a->slot + (a->slot - iw) / 2;
    int y0 = (index / a->columns) * a->slot + (a->slot - ih) / 2;
    /* the image's texel centres at its edges: half a texel in, so that
     * magnified sampling never reaches the gutter */
    float u0 = (x0 + 0.5f) / a->width, u1 = (x0 + iw - 0.5f) / a->width;
    /* image row 0 is the top, which dg_texture_from_image puts at v = 1 */
    float v1 = 1.0f - (y0 + 0.5f) / a->height, v0 = 1.0f - (y0 + ih - 0.5f) / a->height;
    *out = dg_v4(u0, v0, u1, v1);
    return DG_OK;
}
