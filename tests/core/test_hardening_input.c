/* Hostile input to the core: rectangles and sizes near INT_MAX, image files
 * that are not PNG or JPEG, truncated, corrupt or over the pixel budget, and
 * a log callback that calls a failing DMGL function. Every case gets a clear
 * error (the message is checked), nothing crashes (this test runs under
 * ASan+UBSan in the sanitizer build), and the library keeps working. */
#include "dgtest.h"
#include "dmgl/dmgl.h"

#include <limits.h>
#include <math.h>
#include <stb_image_write.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- in-memory files ---------------------------------------------------- */

typedef struct buf {
    uint8_t *d;
    size_t n;
} buf;

static void buf_write(void *user, void *data, int size) {
    buf *b = user;
    uint8_t *p = realloc(b->d, b->n + (size_t)size);
    if (!p) return;
    memcpy(p + b->n, data, (size_t)size);
    b->d = p;
    b->n += (size_t)size;
}

static void put_be32(uint8_t *p, uint32_t v) {
    p[0] = (uint8_t)(v >> 24), p[1] = (uint8_t)(v >> 16), p[2] = (uint8_t)(v >> 8), p[3] = (uint8_t)v;
}

/* A 16x12 RGB gradient as PNG or JPEG, made by stb_image_write. */
static buf encode(bool jpeg) {
    enum { W = 16, H = 12 };
    uint8_t px[W * H * 3];
    for (int i = 0; i < W * H; ++i) px[i * 3] = (uint8_t)(i % W * 16), px[i * 3 + 1] = (uint8_t)(i / W * 20), px[i * 3 + 2] = 128;
    buf b = {0};
    if (jpeg) stbi_write_jpg_to_func(buf_write, &b, W, H, 3, px, 95);
    else stbi_write_png_to_func(buf_write, &b, W, H, 3, px, W * 3);
    return b;
}

static bool msg_has(const char *needle) {
    bool ok = strstr(dg_last_error(), needle) != NULL;
    if (!ok) fprintf(stderr, "  message \"%s\" lacks \"%s\"\n", dg_last_error(), needle);
    return ok;
}

/* Load from memory and from a file: both give `code` (and the message
 * holds `needle`), and a failure leaves the image empty. */
static void check_load(const char *name, const uint8_t *d, size_t n, dg_result code, const char *needle) {
    dg_image img;
    dg_result r = dg_image_load_memory(d, n, 4, &img);
    DGT_CHECK_MSG(r == code, "%s from memory: %s, want %s (%s)", name, dg_result_string(r), dg_result_string(code),
                  dg_last_error());
    if (r != DG_OK) {
        DGT_CHECK(img.pixels == NULL);
        if (needle) DGT_CHECK_MSG(msg_has(needle), "%s: message names the cause", name);
    }
    dg_image_free(&img);

    char path[4096];
    snprintf(path, sizeof path, "%s/hardening_%s.bin", dgt_out_dir(), name);
    FILE *f = fopen(path, "wb");
    if (!f) return;
    fwrite(d, 1, n, f);
    fclose(f);
    r = dg_image_load(path, 4, &img);
    DGT_CHECK_MSG(r == code, "%s from a file: %s, want %s (%s)", name, dg_result_string(r), dg_result_string(code), dg_last_error());
    if (r != DG_OK && needle) DGT_CHECK_MSG(msg_has(needle), "%s (file): message names the cause", name);
    dg_image_free(&img);
}

static void test_images(void) {
    buf png = encode(false), jpg = encode(true);
    DGT_CHECK(png.n > 60 && jpg.n > 100);
    /* the good files load, at their size, with the pixels they hold */
    dg_image img;
    DGT_CHECK_OK(dg_image_load_memory(png.d, png.n, 4, &img));
    DGT_CHECK(img.width == 16 && img.height == 12 && img.channels == 4);
    if (img.pixels) DGT_CHECK(img.pixels[(5 * 16 + 3) * 4] == 48 && img.pixels[(5 * 16 + 3) * 4 + 1] == 100); /* exact: lossless */
    dg_image_free(&img);
    DGT_CHECK_OK(dg_image_load_memory(jpg.d, jpg.n, 3, &img));
    DGT_CHECK(img.width == 16 && img.height == 12 && img.channels == 3);
    if (img.pixels) { /* quality 95: within 24 of the source (measured max 6) */
        int d = abs((int)img.pixels[(5 * 16 + 3) * 3 + 1] - 100);
        DGT_CHECK_MSG(d <= 24, "JPEG pixel off by %d", d);
    }
    dg_image_free(&img);
    check_load("png", png.d, png.n, DG_OK, NULL);
    check_load("jpeg", jpg.d, jpg.n, DG_OK, NULL);

    /* truncated: half the file, and everything but the last byte */
    check_load("png_half", png.d, png.n / 2, DG_ERR_FORMAT, "truncated");
    check_load("png_short", png.d, png.n - 1, DG_ERR_FORMAT, "truncated");
    check_load("jpeg_half", jpg.d, jpg.n / 2, DG_ERR_FORMAT, "truncated");
    check_load("jpeg_short", jpg.d, jpg.n - 1, DG_ERR_FORMAT, "truncated");

    /* a PNG claiming 100000^2 pixels: refused for the budget, not as "unknown" */
    uint8_t *big = malloc(png.n);
    memcpy(big, png.d, png.n);
    put_be32(big + 16, 100000);
    put_be32(big + 20, 100000);
    check_load("png_100000", big, png.n, DG_ERR_UNSUPPORTED, "exceeds the image pixel budget");
    /* the same header alone (a bomb cut after IHDR) */
    check_load("png_100000_header", big, 33, DG_ERR_UNSUPPORTED, "budget");
    free(big);

    /* a JPEG frame header claiming 16000^2 and nothing after it */
    static const uint8_t jpeg_bomb[] = {0xFF, 0xD8, 0xFF, 0xC0, 0x00, 0x11, 0x08, 0x3E, 0x80, 0x3E, 0x80, 0x03, 0x01,
                                        0x22, 0x00, 0x02, 0x11, 0x01, 0x03, 0x11, 0x01, 0xFF, 0xD9};
    check_load("jpeg_16000", jpeg_bomb, sizeof jpeg_bomb, DG_ERR_UNSUPPORTED, "16000x16000");
    /* a Huffman table whose 16 counts sum to 4080 (stb writes past its arrays) */
    uint8_t dht[4 + 17 + 16];
    memcpy(dht, (const uint8_t[]){0xFF, 0xD8, 0xFF, 0xC4}, 4);
    memset(dht + 4, 0, sizeof dht - 4);
    dht[4] = 0, dht[5] = (uint8_t)(sizeof dht - 4); /* length */
    dht[6] = 0x00;                                  /* class 0, id 0 */
    for (int i = 0; i < 16 && 7 + i < (int)sizeof dht; ++i) dht[7 + i] = 255;
    check_load("jpeg_dht", dht, sizeof dht, DG_ERR_FORMAT, "Huffman");

    /* the budget is settable and its default documented */
    DGT_CHECK(dg_image_pixel_budget() == DG_IMAGE_DEFAULT_PIXEL_BUDGET);
    DGT_CHECK(DG_IMAGE_DEFAULT_PIXEL_BUDGET == 64u * 1024 * 1024);
    dg_set_image_pixel_budget(16 * 12 - 1);
    check_load("png_over_budget", png.d, png.n, DG_ERR_UNSUPPORTED, "budget of 191");
    check_load("jpeg_over_budget", jpg.d, jpg.n, DG_ERR_UNSUPPORTED, "budget of 191");
    dg_set_image_pixel_budget(16 * 12);
    check_load("png_at_budget", png.d, png.n, DG_OK, NULL);
    dg_set_image_pixel_budget(0);
    DGT_CHECK(dg_image_pixel_budget() == DG_IMAGE_DEFAULT_PIXEL_BUDGET);

    /* formats nobody asked for, named in the refusal */
    static const char pgm16[] = "P5\n4 4\n65535\n0123456789abcdef0123456789abcdef";
    check_load("pgm16", (const uint8_t *)pgm16, sizeof pgm16 - 1, DG_ERR_FORMAT, "PNM");
    uint8_t bmp[54] = {'B', 'M'};
    check_load("bmp", bmp, sizeof bmp, DG_ERR_FORMAT, "BMP file");
    static const uint8_t gif[] = "GIF89a\x01\x00\x01\x00";
    check_load("gif", gif, sizeof gif - 1, DG_ERR_FORMAT, "GIF");
    uint8_t tga[18 + 4] = {0, 0, 2, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 1, 0, 32, 0};
    check_load("tga", tga, sizeof tga, DG_ERR_FORMAT, "not a PNG or JPEG");
    check_load("one_byte", png.d, 1, DG_ERR_FORMAT, "not a PNG or JPEG");
    DGT_CHECK_ERR(dg_image_load_memory(png.d, 0, 4, &img), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_image_load_memory(NULL, 10, 4, &img), DG_ERR_INVALID_ARGUMENT);
    /* still usable */
    DGT_CHECK_OK(dg_image_load_memory(png.d, png.n, 0, &img));
    DGT_CHECK(img.channels == 3);
    dg_image_free(&img);
    free(png.d);
    free(jpg.d);
}

/* ---- sizes near INT_MAX --------------------------------------------------- */

static void test_checker(void) {
    const uint8_t a[4] = {10, 20, 30, 255}, b[4] = {200, 100, 50, 255};
    dg_image img;
    /* cells = INT_MAX: cell indices near INT_MAX; cx + cy overflowed int */
    DGT_CHECK_OK(dg_image_checker(32, 8, INT_MAX, a, b, &img));
    int wrong = 0;
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 32; ++x) {
            long long cx = (long long)x * INT_MAX / 32, cy = (long long)y * INT_MAX / 8;
            const uint8_t *want = ((cx + cy) & 1) ? b : a;
            if (memcmp(dg_image_at(&img, x, y), want, 4)) ++wrong;
        }
    DGT_CHECK_MSG(wrong == 0, "checker with INT_MAX cells: %d pixels of the wrong colour (exact)", wrong);
    dg_image_free(&img);
    DGT_CHECK_ERR(dg_image_checker(INT_MAX, INT_MAX, 2, a, b, &img), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_image_alloc(INT_MAX, 2, 4, &img), DG_ERR_INVALID_ARGUMENT);
}

static void test_read_pixels(dg_context *ctx) {
    dg_clear(ctx, 1, 0, 0, 1);
    dg_image img;
    static const int rects[][4] = {
        {1, 1, INT_MAX, 4}, {1, 1, 4, INT_MAX}, {INT_MAX, 0, 1, 1}, {INT_MAX - 1, 0, 2, 2}, {0, INT_MAX - 1, 2, 2},
        {2, 2, INT_MAX - 1, INT_MAX - 1}, {-1, 0, 4, 4}, {0, 0, 0, 4}, {INT_MIN, 0, 4, 4}, {0, 0, 33, 32},
    };
    for (size_t i = 0; i < sizeof rects / sizeof rects[0]; ++i) {
        const int *q = rects[i];
        dg_result r = dg_read_pixels(ctx, q[0], q[1], q[2], q[3], &img);
        DGT_CHECK_MSG(r == DG_ERR_INVALID_ARGUMENT && img.pixels == NULL, "dg_read_pixels(%d,%d %dx%d): %s", q[0], q[1], q[2], q[3],
                      dg_result_string(r));
        DGT_CHECK(msg_has("outside the 32x32 framebuffer"));
        float f[16];
        r = dg_read_pixels_float(ctx, q[0], q[1], q[2], q[3], f);
        DGT_CHECK_MSG(r == DG_ERR_INVALID_ARGUMENT, "dg_read_pixels_float(%d,%d %dx%d): %s", q[0], q[1], q[2], q[3], dg_result_string(r));
    }
    /* the whole framebuffer and its last pixel still read */
    DGT_CHECK_OK(dg_read_pixels(ctx, 31, 31, 1, 1, &img));
    if (img.pixels) DGT_CHECK(img.pixels[0] == 255 && img.pixels[1] == 0);
    dg_image_free(&img);
    DGT_CHECK_OK(dg_read_pixels(ctx, 0, 0, 32, 32, &img));
    dg_image_free(&img);
}

/* ---- envmap sizes: refused, never clamped ---------------------------------- */

static void test_envmap_size(dg_context *ctx) {
    dg_image ll;
    DGT_CHECK_OK(dg_image_noise(64, 32, 2, 3, &ll));
    dg_image faces[6];
    /* 100000^2 faces: refused at once (it was converted for seconds into gigabytes) */
    DGT_CHECK_ERR(dg_envmap_cube_from_latlong(&ll, 100000, faces), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK(msg_has("pixel budget"));
    DGT_CHECK(faces[0].pixels == NULL);
    DGT_CHECK_ERR(dg_envmap_cube_from_latlong(&ll, 3345, faces), DG_ERR_INVALID_ARGUMENT); /* 6 x 3345^2 > 64 Mi */
    DGT_CHECK_OK(dg_envmap_cube_from_latlong(&ll, 8, faces));
    for (int f = 0; f < 6; ++f) dg_image_free(&faces[f]);
    const dg_caps *caps = dg_context_caps(ctx);
    if (caps->cube_map) {
        dg_envmap_desc ed;
        memset(&ed, 0, sizeof ed);
        ed.kind = DG_ENVMAP_CUBE;
        ed.image = &ll;
        dg_envmap *env = NULL;
        ed.size = 1 << 30;
        DGT_CHECK_ERR(dg_envmap_create(ctx, &ed, &env), DG_ERR_INVALID_ARGUMENT);
        DGT_CHECK(env == NULL && msg_has("out of range"));
        ed.size = caps->max_cube_map_size + 1;
        DGT_CHECK_ERR(dg_envmap_create(ctx, &ed, &env), DG_ERR_INVALID_ARGUMENT);
        ed.size = 4096; /* within llvmpipe's 16384, over the budget */
        if (caps->max_cube_map_size >= 4096) DGT_CHECK_ERR(dg_envmap_create(ctx, &ed, &env), DG_ERR_INVALID_ARGUMENT);
        ed.size = 0; /* the default fits */
        DGT_CHECK_OK(dg_envmap_create(ctx, &ed, &env));
        dg_envmap_destroy(env);
    }
    dg_image_free(&ll);
}

/* ---- meshes: NaN vertices and absurd sizes are refused ------------------------ */

static void test_meshes(dg_context *ctx) {
    dg_mesh_data md;
    DGT_CHECK_ERR(dg_mesh_data_sphere(3e38f, 8, 6, &md), DG_ERR_INVALID_ARGUMENT); /* was accepted and drawn */
    DGT_CHECK(md.vertices == NULL);
    DGT_CHECK_ERR(dg_mesh_data_cube(DG_MESH_MAX_COORD * 2, &md), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_mesh_data_torus(1e30f, 1, 8, 8, &md), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_mesh_data_cylinder(1, 1e30f, 8, &md), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_mesh_data_plane(1e30f, 1, 1, &md), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_OK(dg_mesh_data_sphere(DG_MESH_MAX_COORD, 8, 6, &md));
    dg_mesh *m = NULL;
    DGT_CHECK_OK(dg_mesh_create(ctx, &md, &m)); /* the limit itself is taken */
    dg_mesh_destroy(m);
    m = NULL;
    const float bad[] = {NAN, INFINITY, -INFINITY, DG_MESH_MAX_COORD * 4};
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; ++k) {
        float keep = md.vertices[3].position[1];
        md.vertices[3].position[1] = bad[k];
        DGT_CHECK_MSG(dg_mesh_create(ctx, &md, &m) == DG_ERR_INVALID_ARGUMENT && m == NULL, "position %g refused", (double)bad[k]);
        DGT_CHECK(msg_has("vertex 3"));
        md.vertices[3].position[1] = keep;
    }
    md.vertices[5].normal[0] = NAN;
    DGT_CHECK_ERR(dg_mesh_create(ctx, &md, &m), DG_ERR_INVALID_ARGUMENT);
    md.vertices[5].normal[0] = 0;
    md.vertices[2].uv[1] = INFINITY;
    DGT_CHECK_ERR(dg_mesh_create(ctx, &md, &m), DG_ERR_INVALID_ARGUMENT);
    dg_mesh_data_free(&md);
}

/* ---- a log callback that calls DMGL --------------------------------------- */

static int g_calls, g_depth, g_max_depth;
static char g_inner_seen[256];
static void reentrant_log(dg_log_level level, const char *msg, void *user) {
    (void)user;
    if (level < DG_LOG_ERROR) return;
    ++g_calls;
    if (++g_depth > g_max_depth) g_max_depth = g_depth;
    if (g_depth > 50) { /* without the guard: stop before the stack does */
        --g_depth;
        return;
    }
    char outer[256];
    snprintf(outer, sizeof outer, "%s", msg);
    dg_image img;
    dg_result r = dg_image_alloc(-7, 1, 4, &img); /* fails inside the callback */
    /* the inner error is recorded... */
    if (r == DG_ERR_INVALID_ARGUMENT) snprintf(g_inner_seen, sizeof g_inner_seen, "%s", dg_last_error());
    /* ...and the message this callback got is intact */
    if (strcmp(outer, msg)) snprintf(g_inner_seen, sizeof g_inner_seen, "msg changed under the callback");
    --g_depth;
}

static void test_reentrant_log(void) {
    dg_set_log_callback(reentrant_log, NULL, DG_LOG_WARN);
    dg_image img;
    DGT_CHECK_ERR(dg_image_alloc(3, 0, 4, &img), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_MSG(g_calls == 1 && g_max_depth == 1, "callback ran %d times, %d deep (want once, 1 deep)", g_calls, g_max_depth);
    DGT_CHECK_MSG(strstr(g_inner_seen, "-7x1") != NULL, "inner error recorded: \"%s\"", g_inner_seen);
    /* the call's own error is the last one afterwards */
    DGT_CHECK(msg_has("3x0"));
    DGT_CHECK(dg_last_error_code() == DG_ERR_INVALID_ARGUMENT);
    /* and the callback still gets the next error */
    DGT_CHECK_ERR(dg_image_alloc(1, 1, 2, &img), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK(g_calls == 2);
    dg_set_log_callback(NULL, NULL, DG_LOG_WARN);
}

/* GLB chunk lengths beyond the file: a 2 KB GLB whose JSON chunk claimed
 * 2.4 GB made assimp allocate 2.4 GB (fuzz_assimp); refused first now,
 * as is a BIN chunk longer than the file. Only where DMGL reads glTF (a
 * build with assimp: the GLB among the assets loads). */
static void write_file(const char *path, const uint8_t *d, size_t n) {
    FILE *f = fopen(path, "wb");
    if (f) fwrite(d, 1, n, f), fclose(f);
}
static void test_glb_chunks(void) {
    dg_mesh_data m;
    if (dg_model_load(dgt_asset_path("models/suzanne.glb"), NULL, &m) != DG_OK) {
        printf("no glTF reader in this build: GLB checks skipped (%s)\n", dg_last_error());
        return;
    }
    dg_mesh_data_free(&m);
    static const uint8_t huge_json[28] = {'g', 'l', 'T', 'F', 2, 0, 0, 0, 28, 0, 0, 0, 0xa4, 0x02, 0x00, 0x8e,
                                          'J', 'S', 'O', 'N', '{', '}', ' ', ' ', 0, 0, 0, 0};
    static const uint8_t huge_bin[36] = {'g', 'l', 'T', 'F', 2, 0, 0, 0, 36, 0, 0, 0, 4, 0, 0, 0, 'J', 'S', 'O', 'N',
                                         '{', '}', ' ', ' ', 0, 0, 0, 0x40, 'B', 'I', 'N', 0, 1, 2, 3, 4};
    const struct { const char *name; const uint8_t *d; size_t n; } cases[] = {{"glb_json_2g4", huge_json, sizeof huge_json},
                                                                           {"glb_bin_1g", huge_bin, sizeof huge_bin}};
    for (int i = 0; i < 2; ++i) {
        char path[4096];
        snprintf(path, sizeof path, "%s/hardening_%s.glb", dgt_out_dir(), cases[i].name);
        write_file(path, cases[i].d, cases[i].n);
        dg_result r = dg_model_load(path, NULL, &m);
        DGT_CHECK_MSG(r == DG_ERR_FORMAT, "%s: %s, want DG_ERR_FORMAT (%s)", cases[i].name, dg_result_string(r), dg_last_error());
        DGT_CHECK(m.vertices == NULL);
        if (r != DG_OK) DGT_CHECK_MSG(msg_has("GLB header claims"), "%s: message names the chunk", cases[i].name);
        dg_mesh_data_free(&m);
    }
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    test_reentrant_log();
    test_glb_chunks();
    test_images();
    test_checker();
    dg_context *ctx = dgt_context(32, 32);
    if (ctx) {
        test_read_pixels(ctx);
        test_envmap_size(ctx);
        test_meshes(ctx);
        dg_context_destroy(ctx);
    }
    return dgt_end();
}
