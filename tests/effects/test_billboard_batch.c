/* Billboard batches on every profile: one draw call per batch of 10,000 and
 * 20,000 (32-bit indices), back-to-front sorting (order and the composited
 * colour), atlas sub-rectangles, alpha test, re-uploading only what
 * changed, and argument errors. */
#include "dgtest.h"

#include "core/context_internal.h"

#include <stdlib.h>
#include <string.h>

#define W 128
#define H 128

static dg_mat4 g_view, g_proj;

static void set_camera(dg_context *ctx, dg_vec3 eye, dg_vec3 target) {
    DGT_CHECK_OK(dg_set_camera_look_at(ctx, eye, target, dg_v3(0, 1, 0), 45.0f, (float)W / H, 0.1f, 50.0f));
    dg_get_camera(ctx, &g_view, &g_proj);
}

static float z_eye(dg_vec3 p) { return dg_mat4_transform_point(g_view, p).z; }

static void project(dg_vec3 p, float *x, float *y) {
    dg_vec4 c = dg_mat4_mul_vec4(dg_mat4_mul(g_proj, g_view), dg_v4(p.x, p.y, p.z, 1));
    *x = (c.x / c.w * 0.5f + 0.5f) * W;
    *y = (0.5f - c.y / c.w * 0.5f) * H;
}

static uint32_t g_rng = 12345u;
static float frand(void) {
    g_rng = g_rng * 1664525u + 1013904223u;
    return (float)(g_rng >> 8) / 16777216.0f;
}

static dg_billboard_batch *make_batch(dg_context *ctx, dg_billboard_mode mode, bool pixels, int capacity) {
    dg_billboard_batch_desc bd;
    memset(&bd, 0, sizeof bd);
    bd.style.mode = mode;
    bd.style.size_in_pixels = pixels;
    bd.capacity = capacity;
    dg_billboard_batch *b = NULL;
    DGT_CHECK_OK(dg_billboard_batch_create(ctx, &bd, &b));
    return b;
}

static void test_big_batches(dg_context *ctx) {
    const int counts[2] = {10000, 20000};
    for (int t = 0; t < 2; ++t) {
        int n = counts[t];
        /* Straight down -Z first: z_eye = z - 6 exactly, so equal z ties
         * exactly and stability can be checked; then a tilted camera. */
        set_camera(ctx, dg_v3(0, t ? 1.0f : 0.0f, 6), dg_v3(0, 0, 0));
        dg_vec3 *pos = malloc(sizeof *pos * (size_t)n);
        dg_vec4 *col = malloc(sizeof *col * (size_t)n);
        for (int i = 0; i < n; ++i) {
            /* 64 depth levels so that many billboards tie: checks stability */
            pos[i] = dg_v3(frand() * 4 - 2, frand() * 4 - 2, (float)(int)(frand() * 64) / 16.0f - 2.0f);
            col[i] = dg_v4(frand(), frand(), frand(), 0.5f);
        }
        dg_billboard_batch *b = make_batch(ctx, t ? DG_BILLBOARD_WORLD : DG_BILLBOARD_SCREEN, false, n);
        dg_billboard_data d;
        memset(&d, 0, sizeof d);
        d.positions = pos;
        d.colors = col;
        d.size = (dg_vec2){0.03f, 0.03f};
        DGT_CHECK_OK(dg_billboard_batch_set(b, n, &d));
        DGT_CHECK(dg_billboard_batch_count(b) == n);
        dg_billboard_draw_desc dd;
        memset(&dd, 0, sizeof dd);
        dd.blend = DG_BLEND_ALPHA;
        dd.sort = true;
        dd.no_depth_write = true;
        dg_clear(ctx, 0, 0, 0, 1);
        DGT_CHECK_OK(dg_billboard_batch_draw(b, &dd));
        dg_billboard_stats st;
        DGT_CHECK_OK(dg_billboard_batch_stats(b, &st));
        /* one draw call, or on llvmpipe the parts of a split big draw (test_draw_split) */
        int calls = dgi_draw_parts(ctx, st.point_sprites ? n : 2ll * n);
        DGT_CHECK_MSG(st.draw_calls == calls && st.billboards == n && st.sorted,
                      "%d billboards: %d draw calls (expected %d), %d drawn", n, st.draw_calls, calls, st.billboards);
        /* The order is a permutation, back to front (z_eye ascending:
         * farthest first), ties in index order (stable). */
        uint32_t *order = malloc(sizeof *order * (size_t)n);
        char *seen = calloc((size_t)n, 1);
        DGT_CHECK_OK(dg_billboard_batch_order(b, order, n));
        int bad_order = 0, bad_tie = 0, dup = 0;
        for (int i = 0; i < n; ++i) {
            if (order[i] >= (uint32_t)n || seen[order[i]]) {
                dup++;
                continue;
            }
            seen[order[i]] = 1;
            if (i > 0 && order[i - 1] < (uint32_t)n) {
                float za = z_eye(pos[order[i - 1]]), zb = z_eye(pos[order[i]]);
                if (za > zb + 1e-5f) bad_order++;
                else if (t == 0 && pos[order[i - 1]].z == pos[order[i]].z && order[i - 1] > order[i])
                    bad_tie++;
            }
        }
        DGT_CHECK_MSG(dup == 0 && bad_order == 0 && bad_tie == 0, "%d: %d duplicates, %d out of order, %d unstable ties", n,
                      dup, bad_order, bad_tie);
        /* Something was drawn. */
        dg_image img = dgt_read(ctx);
        int lit = 0;
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) {
                float c[4];
                dgt_pixel(&img, x, y, c);
                lit += c[0] + c[1] + c[2] > 0.05f;
            }
        DGT_CHECK_MSG(lit > W * H / 8, "%d billboards lit only %d pixels", n, lit);
        dg_image_free(&img);
        /* Unsorted: one draw call again, index order. */
        dd.sort = false;
        DGT_CHECK_OK(dg_billboard_batch_draw(b, &dd));
        DGT_CHECK_OK(dg_billboard_batch_stats(b, &st));
        DGT_CHECK(st.draw_calls == calls && !st.sorted && st.total_draw_calls == 2 * calls);
        DGT_CHECK_OK(dg_billboard_batch_order(b, order, 3));
        DGT_CHECK(order[0] == 0 && order[1] == 1 && order[2] == 2);
        free(order);
        free(seen);
        free(pos);
        free(col);
        dg_billboard_batch_destroy(b);
    }
}

/* Three half-transparent squares stored front to back. Sorted, they
 * composite back to front: c = a*c_i + (1-a)*c, i from the farthest. Unsorted
 * with depth writes, the front one hides the others. Tolerance 3/255. */
static void test_sort_colour(dg_context *ctx) {
    set_camera(ctx, dg_v3(0, 0, 4), dg_v3(0, 0, 0));
    dg_billboard_batch *b = make_batch(ctx, DG_BILLBOARD_SCREEN, false, 3);
    dg_vec3 pos[3] = {{0, 0, 1.0f}, {0, 0, 0.0f}, {0, 0, -1.0f}};
    dg_vec4 col[3] = {{1, 0, 0, 0.5f}, {0, 1, 0, 0.5f}, {0, 0, 1, 0.5f}};
    dg_billboard_data d;
    memset(&d, 0, sizeof d);
    d.positions = pos;
    d.colors = col;
    d.size = (dg_vec2){0.6f, 0.6f};
    DGT_CHECK_OK(dg_billboard_batch_set(b, 3, &d));
    dg_billboard_draw_desc dd;
    memset(&dd, 0, sizeof dd);
    dd.blend = DG_BLEND_ALPHA;
    dd.sort = true;
    dg_clear(ctx, 0, 0, 0, 1);
    DGT_CHECK_OK(dg_billboard_batch_draw(b, &dd));
    dg_image img = dgt_read(ctx);
    float c[4], e[3] = {0, 0, 0};
    for (int i = 2; i >= 0; --i) {
        e[0] = 0.5f * col[i].x + 0.5f * e[0];
        e[1] = 0.5f * col[i].y + 0.5f * e[1];
        e[2] = 0.5f * col[i].z + 0.5f * e[2];
    }
    dgt_pixel(&img, W / 2, H / 2, c);
    const float tol = 3.0f / 255;
    DGT_CHECK_MSG(fabsf(c[0] - e[0]) <= tol && fabsf(c[1] - e[1]) <= tol && fabsf(c[2] - e[2]) <= tol,
                  "sorted: %.3f %.3f %.3f expected %.3f %.3f %.3f", c[0], c[1], c[2], e[0], e[1], e[2]);
    dg_image_free(&img);
    uint32_t order[3];
    DGT_CHECK_OK(dg_billboard_batch_order(b, order, 3));
    DGT_CHECK(order[0] == 2 && order[1] == 1 && order[2] == 0);
    dd.sort = false;
    dg_clear(ctx, 0, 0, 0, 1);
    DGT_CHECK_OK(dg_billboard_batch_draw(b, &dd));
    img = dgt_read(ctx);
    dgt_pixel(&img, W / 2, H / 2, c);
    DGT_CHECK_NEAR(c[0], 0.5, tol);
    DGT_CHECK_NEAR(c[1], 0.0, tol);
    DGT_CHECK_NEAR(c[2], 0.0, tol);
    dg_image_free(&img);
    /* Viewed from behind the order reverses. */
    set_camera(ctx, dg_v3(0, 0, -4), dg_v3(0, 0, 0));
    dd.sort = true;
    DGT_CHECK_OK(dg_billboard_batch_draw(b, &dd));
    DGT_CHECK_OK(dg_billboard_batch_order(b, order, 3));
    DGT_CHECK(order[0] == 0 && order[1] == 1 && order[2] == 2);
    dg_billboard_batch_destroy(b);
}

/* A 4x4 atlas of 2x2-texel cells, nearest filtering: each cell has its own
 * red/green, each texel of a cell its own blue. A 16 px billboard per cell;
 * the centre of each quarter must show exactly that texel (1/255). */
static void test_atlas(dg_context *ctx) {
    dg_image img;
    DGT_CHECK_OK(dg_image_alloc(8, 8, 4, &img));
    for (int y = 0; y < 8; ++y) /* image rows top to bottom */
        for (int x = 0; x < 8; ++x) {
            uint8_t *p = img.pixels + ((size_t)y * 8 + (size_t)x) * 4;
            p[0] = (uint8_t)(40 + (x / 2) * 60);
            p[1] = (uint8_t)(40 + (y / 2) * 60);
            p[2] = (uint8_t)(((y % 2) * 2 + (x % 2)) * 85); /* 0 top-left, 85 top-right, 170, 255 */
            p[3] = 255;
        }
    dg_texture_desc td;
    memset(&td, 0, sizeof td);
    td.filter = DG_FILTER_NEAREST;
    td.wrap = DG_WRAP_CLAMP;
    dg_texture *tex = NULL;
    DGT_CHECK_OK(dg_texture_from_image(ctx, &img, &td, &tex));
    dg_image_free(&img);

    set_camera(ctx, dg_v3(0, 0, 4), dg_v3(0, 0, 0));
    dg_billboard_batch *b = make_batch(ctx, DG_BILLBOARD_SCREEN, true, 16);
    dg_vec3 pos[16];
    dg_vec4 uv[16];
    for (int i = 0; i < 16; ++i) {
        pos[i] = dg_v3(((i % 4) - 1.5f) * 0.5f, (1.5f - (i / 4)) * 0.5f, 0);
        DGT_CHECK_OK(dg_billboard_atlas_cell(4, 4, i, &uv[i]));
    }
    dg_billboard_data d;
    memset(&d, 0, sizeof d);
    d.positions = pos;
    d.uv_rects = uv;
    d.size = (dg_vec2){16, 16};
    DGT_CHECK_OK(dg_billboard_batch_set(b, 16, &d));
    dg_billboard_draw_desc dd;
    memset(&dd, 0, sizeof dd);
    dd.texture = tex;
    dg_clear(ctx, 0, 0, 0, 1);
    DGT_CHECK_OK(dg_billboard_batch_draw(b, &dd));
    img = dgt_read(ctx);
    dgt_save(&img, "billboard_atlas");
    int bad = 0;
    for (int i = 0; i < 16; ++i) {
        float cx, cy;
        project(pos[i], &cx, &cy);
        for (int q = 0; q < 4; ++q) {
            int x = (int)floorf(cx + ((q % 2) ? 4.0f : -4.0f)), y = (int)floorf(cy + ((q / 2) ? 4.0f : -4.0f));
            float c[4];
            dgt_pixel(&img, x, y, c);
            float er = (40 + (i % 4) * 60) / 255.0f, eg = (40 + (i / 4) * 60) / 255.0f, eb = q * 85 / 255.0f;
            if (fabsf(c[0] - er) > 1.5f / 255 || fabsf(c[1] - eg) > 1.5f / 255 || fabsf(c[2] - eb) > 1.5f / 255) {
                if (bad++ < 4)
                    fprintf(stderr, "atlas cell %d quarter %d at %d,%d: %.3f %.3f %.3f expected %.3f %.3f %.3f\n", i, q,
                            x, y, c[0], c[1], c[2], er, eg, eb);
            }
        }
    }
    DGT_CHECK_MSG(bad == 0, "%d atlas samples wrong", bad);
    dg_image_free(&img);

    /* One rectangle for the whole batch (point sprites take it as a
     * uniform), then one billboard changed to another cell: the batch must
     * notice that its rectangles differ again. */
    for (int pass = 0; pass < 2; ++pass) {
        if (pass == 0) {
            d.uv_rects = NULL;
            DGT_CHECK_OK(dg_billboard_atlas_cell(4, 4, 5, &d.uv_rect));
            DGT_CHECK_OK(dg_billboard_batch_set(b, 16, &d));
        } else {
            dg_billboard_data one;
            memset(&one, 0, sizeof one);
            one.positions = &pos[9];
            DGT_CHECK_OK(dg_billboard_atlas_cell(4, 4, 14, &one.uv_rect));
            one.size = d.size;
            DGT_CHECK_OK(dg_billboard_batch_update(b, 9, 1, &one));
        }
        dg_clear(ctx, 0, 0, 0, 1);
        DGT_CHECK_OK(dg_billboard_batch_draw(b, &dd));
        img = dgt_read(ctx);
        bad = 0;
        for (int i = 0; i < 16; ++i) {
            int cell = pass == 1 && i == 9 ? 14 : 5;
            float cx, cy;
            project(pos[i], &cx, &cy);
            for (int q = 0; q < 4; ++q) {
                int x = (int)floorf(cx + ((q % 2) ? 4.0f : -4.0f)), y = (int)floorf(cy + ((q / 2) ? 4.0f : -4.0f));
                float c[4];
                dgt_pixel(&img, x, y, c);
                float er = (40 + (cell % 4) * 60) / 255.0f, eg = (40 + (cell / 4) * 60) / 255.0f, eb = q * 85 / 255.0f;
                if (fabsf(c[0] - er) > 1.5f / 255 || fabsf(c[1] - eg) > 1.5f / 255 || fabsf(c[2] - eb) > 1.5f / 255) {
                    if (bad++ < 4)
                        fprintf(stderr, "shared rect, pass %d: billboard %d quarter %d: %.3f %.3f %.3f expected %.3f %.3f %.3f\n",
                                pass, i, q, c[0], c[1], c[2], er, eg, eb);
                }
            }
        }
        DGT_CHECK_MSG(bad == 0, "shared rectangle, pass %d: %d samples wrong", pass, bad);
        dg_image_free(&img);
    }
    dg_billboard_batch_destroy(b);
    dg_texture_destroy(tex);
}

/* Foliage: texels with alpha 0 are discarded and write no depth, so a
 * billboard behind shows through them; opaque texels hide it. */
static void test_alpha_test(dg_context *ctx) {
    const uint8_t texels[8] = {255, 255, 255, 0, 255, 255, 255, 255}; /* left clear, right opaque */
    dg_texture_desc td;
    memset(&td, 0, sizeof td);
    td.width = 2;
    td.height = 1;
    td.filter = DG_FILTER_NEAREST;
    td.wrap = DG_WRAP_CLAMP;
    td.data[0] = texels;
    dg_texture *tex = NULL;
    DGT_CHECK_OK(dg_texture_create(ctx, &td, &tex));
    set_camera(ctx, dg_v3(0, 0, 4), dg_v3(0, 0, 0));
    dg_billboard_batch *front = make_batch(ctx, DG_BILLBOARD_SCREEN, false, 1);
    dg_billboard_batch *back = make_batch(ctx, DG_BILLBOARD_SCREEN, false, 1);
    dg_vec3 pf = dg_v3(0, 0, 1), pb = dg_v3(0, 0, 0);
    dg_vec4 red = dg_v4(1, 0, 0, 1);
    dg_billboard_data d;
    memset(&d, 0, sizeof d);
    d.positions = &pf;
    d.size = (dg_vec2){1, 1};
    DGT_CHECK_OK(dg_billboard_batch_set(front, 1, &d));
    d.positions = &pb;
    d.colors = &red;
    d.size = (dg_vec2){2, 2};
    DGT_CHECK_OK(dg_billboard_batch_set(back, 1, &d));
    for (int on = 0; on < 2; ++on) {
        dg_billboard_draw_desc dd;
        memset(&dd, 0, sizeof dd);
        dd.texture = tex;
        dd.alpha_test = on ? 0.5f : 0.0f;
        dg_clear(ctx, 0, 0, 0, 1);
        DGT_CHECK_OK(dg_billboard_batch_draw(front, &dd));
        DGT_CHECK_OK(dg_billboard_batch_draw(back, NULL));
        dg_image img = dgt_read(ctx);
        float l[4], r[4];
        dgt_pixel(&img, W / 2 - 6, H / 2, l);
        dgt_pixel(&img, W / 2 + 6, H / 2, r);
        /* right half: opaque white either way; left: red only with the test */
        DGT_CHECK_MSG(r[0] > 0.99f && r[1] > 0.99f && r[2] > 0.99f, "alpha test %d: right %.3f %.3f %.3f", on, r[0], r[1],
                      r[2]);
        if (on) DGT_CHECK_MSG(l[0] > 0.99f && l[1] < 0.01f, "alpha test on: left %.3f %.3f %.3f", l[0], l[1], l[2]);
        else DGT_CHECK_MSG(l[1] > 0.99f, "alpha test off: left %.3f %.3f %.3f", l[0], l[1], l[2]);
        dg_image_free(&img);
    }
    dg_billboard_batch_destroy(front);
    dg_billboard_batch_destroy(back);
    dg_texture_destroy(tex);
}

/* Only what changed is re-uploaded; the ES 1.1 corners follow the camera. */
static void test_incremental(dg_context *ctx, bool fixed) {
    set_camera(ctx, dg_v3(0, 0, 5), dg_v3(0, 0, 0));
    const int n = 1000;
    dg_vec3 pos[1000];
    for (int i = 0; i < n; ++i) pos[i] = dg_v3(frand() * 2 - 1, frand() * 2 - 1, frand() * 2 - 1);
    for (int mode = 0; mode < 2; ++mode) {
        dg_billboard_batch *b = make_batch(ctx, mode ? DG_BILLBOARD_WORLD : DG_BILLBOARD_SCREEN, false, n);
        dg_billboard_data d;
        memset(&d, 0, sizeof d);
        d.positions = pos;
        d.size = (dg_vec2){0.05f, 0.05f};
        DGT_CHECK_OK(dg_billboard_batch_set(b, n, &d));
        dg_billboard_stats st;
        DGT_CHECK_OK(dg_billboard_batch_draw(b, NULL));
        DGT_CHECK_OK(dg_billboard_batch_stats(b, &st));
        DGT_CHECK(st.rewritten == n);
        DGT_CHECK_OK(dg_billboard_batch_draw(b, NULL));
        DGT_CHECK_OK(dg_billboard_batch_stats(b, &st));
        DGT_CHECK_MSG(st.rewritten == 0, "unchanged redraw rewrote %d", st.rewritten);
        d.positions = pos + 100;
        DGT_CHECK_OK(dg_billboard_batch_update(b, 100, 10, &d));
        DGT_CHECK_OK(dg_billboard_batch_draw(b, NULL));
        DGT_CHECK_OK(dg_billboard_batch_stats(b, &st));
        DGT_CHECK_MSG(st.rewritten == 10, "update of 10 rewrote %d", st.rewritten);
        /* Moving the camera: shader corners are built on the GPU (nothing
         * rewritten); ES 1.1 rewrites every corner, except for world-size
         * screen-aligned billboards under a pure translation. */
        set_camera(ctx, dg_v3(0.5f, 0, 5), dg_v3(0.5f, 0, 0));
        DGT_CHECK_OK(dg_billboard_batch_draw(b, NULL));
        DGT_CHECK_OK(dg_billboard_batch_stats(b, &st));
        int expect = fixed && mode == 1 ? n : 0;
        DGT_CHECK_MSG(st.rewritten == expect, "mode %d after a translation: rewrote %d, expected %d", mode, st.rewritten,
                      expect);
        set_camera(ctx, dg_v3(2, 1, 4), dg_v3(0, 0, 0));
        DGT_CHECK_OK(dg_billboard_batch_draw(b, NULL));
        DGT_CHECK_OK(dg_billboard_batch_stats(b, &st));
        DGT_CHECK(st.rewritten == (fixed ? n : 0));
        /* Sorted redraw with nothing changed reuses the sorted upload. */
        dg_billboard_draw_desc dd;
        memset(&dd, 0, sizeof dd);
        dd.sort = true;
        DGT_CHECK_OK(dg_billboard_batch_draw(b, &dd));
        DGT_CHECK_OK(dg_billboard_batch_draw(b, &dd));
        DGT_CHECK_OK(dg_billboard_batch_stats(b, &st));
        DGT_CHECK(st.rewritten == 0 && st.sorted);
        dg_billboard_batch_destroy(b);
        set_camera(ctx, dg_v3(0, 0, 5), dg_v3(0, 0, 0));
    }

    /* Shrinking and regrowing after a sorted draw draws every billboard at
     * its place: billboard k sits alone at a known pixel. */
    dg_billboard_batch *b = make_batch(ctx, DG_BILLBOARD_SCREEN, true, 8);
    dg_vec3 grid[8];
    for (int i = 0; i < 8; ++i) grid[i] = dg_v3((i - 3.5f) * 0.4f, 0, (float)i * 0.1f);
    dg_billboard_data d;
    memset(&d, 0, sizeof d);
    d.positions = grid;
    d.size = (dg_vec2){6, 6};
    dg_billboard_draw_desc dd;
    memset(&dd, 0, sizeof dd);
    dd.sort = true;
    DGT_CHECK_OK(dg_billboard_batch_set(b, 8, &d));
    DGT_CHECK_OK(dg_billboard_batch_draw(b, &dd));
    DGT_CHECK_OK(dg_billboard_batch_set(b, 4, &d));
    DGT_CHECK_OK(dg_billboard_batch_draw(b, NULL));
    d.positions = grid + 4;
    DGT_CHECK_OK(dg_billboard_batch_update(b, 4, 4, &d));
    DGT_CHECK(dg_billboard_batch_count(b) == 8);
    dg_clear(ctx, 0, 0, 0, 1);
    DGT_CHECK_OK(dg_billboard_batch_draw(b, NULL));
    dg_image img = dgt_read(ctx);
    int found = 0;
    for (int i = 0; i < 8; ++i) {
        float x, y, c[4];
        project(grid[i], &x, &y);
        dgt_pixel(&img, (int)x, (int)y, c);
        found += c[0] > 0.99f;
    }
    DGT_CHECK_MSG(found == 8, "after shrink and regrow %d of 8 billboards drawn", found);
    dg_image_free(&img);
    dg_billboard_batch_clear(b);
    DGT_CHECK_OK(dg_billboard_batch_draw(b, NULL));
    dg_billboard_stats st;
    DGT_CHECK_OK(dg_billboard_batch_stats(b, &st));
    DGT_CHECK(st.draw_calls == 0 && st.billboards == 0);
    dg_billboard_batch_destroy(b);
}

/* A 16:9 render target: screen-aligned billboards (point sprites on the
 * shader pipelines) keep their analytic pixel size, side = s * P11 * H / 2
 * / depth, +-1 px, and rotated non-square ones stay in their rectangle. */
static void test_wide_target(dg_context *ctx, bool fixed) {
    const int tw = 192, th = 108;
    dg_render_target_desc rd;
    memset(&rd, 0, sizeof rd);
    rd.width = tw;
    rd.height = th;
    dg_render_target *rt = NULL;
    DGT_CHECK_OK(dg_render_target_create(ctx, &rd, &rt));
    DGT_CHECK_OK(dg_render_target_bind(rt));
    DGT_CHECK_OK(dg_set_camera_look_at(ctx, dg_v3(0, 0, 4), dg_v3(0, 0, 0), dg_v3(0, 1, 0), 45.0f, (float)tw / th, 0.1f,
                                       50.0f));
    dg_mat4 view, proj;
    dg_get_camera(ctx, &view, &proj);
    dg_billboard_batch *b = make_batch(ctx, DG_BILLBOARD_SCREEN, false, 2);
    dg_vec3 pos[2] = {{-0.8f, 0.0f, 0.0f}, {0.8f, 0.0f, 0.0f}};
    dg_vec2 size[2] = {{0.5f, 0.5f}, {0.6f, 0.3f}};
    float rot[2] = {0, 0.5f};
    dg_billboard_data d;
    memset(&d, 0, sizeof d);
    d.positions = pos;
    d.sizes = size;
    d.rotations = rot;
    DGT_CHECK_OK(dg_billboard_batch_set(b, 2, &d));
    dg_clear(ctx, 0, 0, 0, 1);
    DGT_CHECK_OK(dg_billboard_batch_draw(b, NULL));
    dg_billboard_stats st;
    DGT_CHECK_OK(dg_billboard_batch_stats(b, &st));
    DGT_CHECK_MSG(st.point_sprites == !fixed, "16:9 target: point sprites %d", (int)st.point_sprites);
    dg_image img;
    DGT_CHECK_OK(dg_read_pixels(ctx, 0, 0, tw, th, &img));
    const float ppu = proj.m[5] * th * 0.5f / 4.0f; /* pixels per world unit at depth 4 */
    int bad = 0, covered_n = 0, expect_n = 0;
    for (int y = 0; y < th; ++y)
        for (int x = 0; x < tw; ++x) {
            float c[4];
            dgt_pixel(&img, x, y, c);
            bool cov = c[0] > 0.5f;
            covered_n += cov;
            /* pixel centre in world units around each billboard (y up) */
            float wx = (x + 0.5f - tw * 0.5f) / ppu, wy = (th * 0.5f - (y + 0.5f)) / ppu;
            float inside = -1e9f;
            for (int k = 0; k < 2; ++k) {
                float dx = wx - pos[k].x, dy = wy - pos[k].y, cs = cosf(rot[k]), sn = sinf(rot[k]);
                float lx = cs * dx + sn * dy, ly = -sn * dx + cs * dy; /* into the billboard's frame */
                float m = fminf(size[k].x * 0.5f - fabsf(lx), size[k].y * 0.5f - fabsf(ly)) * ppu;
                inside = fmaxf(inside, m);
            }
            expect_n += inside > 0;
            if ((inside > 1 && !cov) || (inside < -1 && cov)) bad++;
        }
    DGT_CHECK_MSG(bad == 0 && covered_n > 100, "16:9 target: %d pixels off by more than 1 px (%d covered, %d expected)",
                  bad, covered_n, expect_n);
    dg_image_free(&img);
    dg_billboard_batch_destroy(b);
    dg_render_target_destroy(rt);
    DGT_CHECK_OK(dg_context_bind_default(ctx));
}

static void test_errors(dg_context *ctx) {
    dg_billboard_batch_desc bd;
    memset(&bd, 0, sizeof bd);
    dg_billboard_batch *b = NULL;
    DGT_CHECK_ERR(dg_billboard_batch_create(ctx, &bd, &b), DG_ERR_INVALID_ARGUMENT); /* capacity 0 */
    DGT_CHECK(b == NULL);
    bd.capacity = -5;
    DGT_CHECK_ERR(dg_billboard_batch_create(ctx, &bd, &b), DG_ERR_INVALID_ARGUMENT);
    bd.capacity = DG_BILLBOARD_MAX_COUNT + 1;
    DGT_CHECK_ERR(dg_billboard_batch_create(ctx, &bd, &b), DG_ERR_INVALID_ARGUMENT);
    bd.capacity = 4;
    DGT_CHECK_ERR(dg_billboard_batch_create(NULL, &bd, &b), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_billboard_batch_create(ctx, NULL, &b), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_billboard_batch_create(ctx, &bd, NULL), DG_ERR_INVALID_ARGUMENT);
    bd.style.mode = (dg_billboard_mode)7;
    DGT_CHECK_ERR(dg_billboard_batch_create(ctx, &bd, &b), DG_ERR_INVALID_ARGUMENT);
    bd.style.mode = DG_BILLBOARD_AXIAL;
    bd.style.size_in_pixels = true; /* pixels only for screen-aligned */
    DGT_CHECK_ERR(dg_billboard_batch_create(ctx, &bd, &b), DG_ERR_INVALID_ARGUMENT);
    bd.style.size_in_pixels = false;
    bd.style.axis = dg_v3(NAN, 1, 0);
    DGT_CHECK_ERR(dg_billboard_batch_create(ctx, &bd, &b), DG_ERR_INVALID_ARGUMENT);
    bd.style.axis = dg_v3(0, 1, 0);
    bd.style.mode = DG_BILLBOARD_SCREEN;
    DGT_CHECK_OK(dg_billboard_batch_create(ctx, &bd, &b));

    dg_vec3 pos[4] = {{0, 0, 0}, {0.5f, 0, 0}, {-0.5f, 0, 0}, {0, 0.5f, 0}};
    dg_vec2 sizes[4] = {{0.2f, 0.2f}, {0.2f, 0.2f}, {0.2f, 0.2f}, {0.2f, 0.2f}};
    dg_billboard_data d;
    memset(&d, 0, sizeof d);
    d.positions = pos;
    d.sizes = sizes;
    DGT_CHECK_ERR(dg_billboard_batch_set(b, 0, &d), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_billboard_batch_set(b, 5, &d), DG_ERR_INVALID_ARGUMENT); /* beyond capacity */
    DGT_CHECK_ERR(dg_billboard_batch_set(b, 1 << 30, &d), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_billboard_batch_set(b, 4, NULL), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_billboard_batch_set(NULL, 4, &d), DG_ERR_INVALID_ARGUMENT);
    d.positions = NULL;
    DGT_CHECK_ERR(dg_billboard_batch_set(b, 4, &d), DG_ERR_INVALID_ARGUMENT);
    d.positions = pos;
    d.sizes = NULL; /* and no uniform size */
    DGT_CHECK_ERR(dg_billboard_batch_set(b, 4, &d), DG_ERR_INVALID_ARGUMENT);
    d.sizes = sizes;
    pos[3].y = NAN;
    DGT_CHECK_ERR(dg_billboard_batch_set(b, 4, &d), DG_ERR_INVALID_ARGUMENT);
    pos[3].y = INFINITY;
    DGT_CHECK_ERR(dg_billboard_batch_set(b, 4, &d), DG_ERR_INVALID_ARGUMENT);
    pos[3].y = 0.5f;
    sizes[2].x = 0;
    DGT_CHECK_ERR(dg_billboard_batch_set(b, 4, &d), DG_ERR_INVALID_ARGUMENT);
    sizes[2].x = -1;
    DGT_CHECK_ERR(dg_billboard_batch_set(b, 4, &d), DG_ERR_INVALID_ARGUMENT);
    sizes[2].x = 0.2f;
    float rot[4] = {0, 0, NAN, 0};
    d.rotations = rot;
    DGT_CHECK_ERR(dg_billboard_batch_set(b, 4, &d), DG_ERR_INVALID_ARGUMENT);
    d.rotations = NULL;
    dg_vec4 bad_col[4] = {{1, 1, 1, 1}, {1, NAN, 1, 1}, {1, 1, 1, 1}, {1, 1, 1, 1}};
    d.colors = bad_col;
    DGT_CHECK_ERR(dg_billboard_batch_set(b, 4, &d), DG_ERR_INVALID_ARGUMENT);
    d.colors = NULL;
    DGT_CHECK(dg_billboard_batch_count(b) == 0); /* failed calls changed nothing */
    DGT_CHECK_OK(dg_billboard_batch_set(b, 4, &d));
    DGT_CHECK_ERR(dg_billboard_batch_update(b, 3, 2, &d), DG_ERR_INVALID_ARGUMENT); /* past the capacity */
    DGT_CHECK_ERR(dg_billboard_batch_update(b, -1, 1, &d), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_billboard_batch_update(b, 0, 0, &d), DG_ERR_INVALID_ARGUMENT);

    dg_billboard_draw_desc dd;
    memset(&dd, 0, sizeof dd);
    dd.blend = (dg_blend)42;
    DGT_CHECK_ERR(dg_billboard_batch_draw(b, &dd), DG_ERR_INVALID_ARGUMENT);
    dd.blend = DG_BLEND_NONE;
    dd.alpha_test = NAN;
    DGT_CHECK_ERR(dg_billboard_batch_draw(b, &dd), DG_ERR_INVALID_ARGUMENT);
    dd.alpha_test = 1.5f;
    DGT_CHECK_ERR(dg_billboard_batch_draw(b, &dd), DG_ERR_INVALID_ARGUMENT);
    dd.alpha_test = 0;
    DGT_CHECK_ERR(dg_billboard_batch_draw(NULL, &dd), DG_ERR_INVALID_ARGUMENT);
    uint32_t order[8];
    DGT_CHECK_ERR(dg_billboard_batch_order(b, order, 8), DG_ERR_INVALID_ARGUMENT); /* nothing drawn yet */
    dg_billboard_stats st;
    DGT_CHECK_ERR(dg_billboard_batch_stats(b, NULL), DG_ERR_INVALID_ARGUMENT);

    dg_mat4 m;
    dg_billboard_style s;
    memset(&s, 0, sizeof s);
    DGT_CHECK_ERR(dg_billboard_matrix(ctx, &s, dg_v3(NAN, 0, 0), (dg_vec2){1, 1}, 0, &m), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_billboard_matrix(ctx, &s, dg_v3(0, 0, 0), (dg_vec2){0, 1}, 0, &m), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_billboard_matrix(ctx, &s, dg_v3(0, 0, 0), (dg_vec2){1, 1}, INFINITY, &m), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_billboard_matrix(ctx, &s, dg_v3(0, 0, 0), (dg_vec2){1, 1}, 0, NULL), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_billboard_matrix(NULL, &s, dg_v3(0, 0, 0), (dg_vec2){1, 1}, 0, &m), DG_ERR_INVALID_ARGUMENT);
    s.mode = DG_BILLBOARD_WORLD;
    s.size_in_pixels = true;
    DGT_CHECK_ERR(dg_billboard_matrix(ctx, &s, dg_v3(0, 0, 0), (dg_vec2){1, 1}, 0, &m), DG_ERR_INVALID_ARGUMENT);
    dg_vec4 uv;
    DGT_CHECK_ERR(dg_billboard_atlas_cell(0, 4, 0, &uv), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_billboard_atlas_cell(4, 4, 16, &uv), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_billboard_atlas_cell(4, 4, -1, &uv), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_billboard_quad_data(NULL), DG_ERR_INVALID_ARGUMENT);

    /* Still usable: the batch draws its four billboards. */
    set_camera(ctx, dg_v3(0, 0, 4), dg_v3(0, 0, 0));
    dg_clear(ctx, 0, 0, 0, 1);
    DGT_CHECK_OK(dg_billboard_batch_draw(b, NULL));
    DGT_CHECK_OK(dg_billboard_batch_stats(b, &st));
    DGT_CHECK(st.draw_calls == 1 && st.billboards == 4);
    dg_image img = dgt_read(ctx);
    float c[4];
    dgt_pixel(&img, W / 2, H / 2, c);
    DGT_CHECK(c[0] > 0.99f);
    dg_image_free(&img);
    dg_billboard_batch_destroy(b);
    dg_billboard_batch_destroy(NULL);
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    dg_context *ctx = dgt_context(W, H);
    if (!ctx) return dgt_end();
    bool fixed = dg_context_backend(ctx) == DG_BACKEND_FIXED;
    test_big_batches(ctx);
    test_sort_colour(ctx);
    test_atlas(ctx);
    test_alpha_test(ctx);
    test_incremental(ctx, fixed);
    test_wide_target(ctx, fixed);
    test_errors(ctx);
    dg_context_destroy(ctx);
    return dgt_end();
}
