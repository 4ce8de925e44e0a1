/* Billboard geometry on every profile: the rendered coverage of screen-
 * aligned, axial and world-oriented billboards is compared with the quads
 * the definitions in effect_billboard.h give, projected analytically here
 * (independently of the library's own corner code). A pixel whose centre
 * lies more than 1 px inside the analytic polygon must be covered, one more
 * than 1 px outside must not be: the +-1 px edge tolerance. Fog and blend
 * colours are checked against the formulas of dg_fog_factor and the blend
 * equations. */
#include "dgtest.h"

#include <string.h>

#define W 128
#define H 128

typedef struct pt2 { float x, y; } pt2; /* pixel coordinates, y from the top */

static dg_mat4 g_view, g_proj;

static void set_camera(dg_context *ctx, dg_vec3 eye, dg_vec3 target, dg_vec3 up, float fov) {
    DGT_CHECK_OK(dg_set_camera_look_at(ctx, eye, target, up, fov, (float)W / H, 0.1f, 50.0f));
    dg_get_camera(ctx, &g_view, &g_proj);
}

static pt2 project(dg_vec3 p) {
    dg_vec4 c = dg_mat4_mul_vec4(dg_mat4_mul(g_proj, g_view), dg_v4(p.x, p.y, p.z, 1));
    pt2 r = {(c.x / c.w * 0.5f + 0.5f) * W, (0.5f - c.y / c.w * 0.5f) * H};
    return r;
}

static float eye_depth(dg_vec3 p) { return -dg_mat4_transform_point(g_view, p).z; }

static bool covered(const dg_image *img, int x, int y) {
    float c[4];
    dgt_pixel(img, x, y, c);
    return c[0] > 0.5f;
}

/* Signed distance of q to the convex polygon (positive inside). */
static float polygon_distance(const pt2 *poly, int n, pt2 q) {
    float area = 0;
    for (int i = 0; i < n; ++i) {
        pt2 a = poly[i], b = poly[(i + 1) % n];
        area += a.x * b.y - b.x * a.y;
    }
    float s = area > 0 ? 1.0f : -1.0f, d = 1e30f;
    for (int i = 0; i < n; ++i) {
        pt2 a = poly[i], b = poly[(i + 1) % n];
        float ex = b.x - a.x, ey = b.y - a.y, len = sqrtf(ex * ex + ey * ey);
        float e = s * (ex * (q.y - a.y) - ey * (q.x - a.x)) / len;
        d = fminf(d, e);
    }
    return d;
}

/* Coverage must match the 2D polygon (pixel coordinates) within 1 px. */
static void check_poly2d(const dg_image *img, const pt2 poly[4], const char *what) {
    int bad = 0;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            float d = polygon_distance(poly, 4, (pt2){x + 0.5f, y + 0.5f});
            bool c = covered(img, x, y);
            if ((d > 1 && !c) || (d < -1 && c)) bad++;
        }
    DGT_CHECK_MSG(bad == 0, "%s: %d pixels off by more than 1 px", what, bad);
}

/* Corners in quad order (-,-) (+,-) (+,+) (-,+) projected; coverage must
 * match the polygon within 1 px. Returns the number of covered pixels. */
static int check_polygon(const dg_image *img, const dg_vec3 corners[4], const char *what) {
    pt2 poly[4];
    for (int i = 0; i < 4; ++i) poly[i] = project(corners[i]);
    int bad = 0, inside = 0, count = 0;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            pt2 q = {x + 0.5f, y + 0.5f};
            float d = polygon_distance(poly, 4, q);
            bool c = covered(img, x, y);
            count += c;
            if (d > 1.0f) {
                inside++;
                if (!c) bad++;
            } else if (d < -1.0f && c) {
                bad++;
            }
        }
    DGT_CHECK_MSG(bad == 0, "%s: %d pixels disagree with the analytic quad by more than 1 px", what, bad);
    DGT_CHECK_MSG(inside > 20, "%s: the analytic quad is too small to test (%d pixels)", what, inside);
    return count;
}

static void check_rect(const dg_image *img, pt2 centre, float half_w, float half_h, const char *what) {
    dg_vec3 dummy[4];
    (void)dummy;
    pt2 poly[4] = {{centre.x - half_w, centre.y + half_h},
                   {centre.x + half_w, centre.y + half_h},
                   {centre.x + half_w, centre.y - half_h},
                   {centre.x - half_w, centre.y - half_h}};
    int bad = 0, minx = W, maxx = -1, miny = H, maxy = -1;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            pt2 q = {x + 0.5f, y + 0.5f};
            float d = polygon_distance(poly, 4, q);
            bool c = covered(img, x, y);
            if ((d > 1.0f && !c) || (d < -1.0f && c)) bad++;
            if (c) {
                minx = x < minx ? x : minx;
                maxx = x > maxx ? x : maxx;
                miny = y < miny ? y : miny;
                maxy = y > maxy ? y : maxy;
            }
        }
    DGT_CHECK_MSG(bad == 0, "%s: %d pixels off the axis-aligned %gx%g px rectangle", what, bad, 2 * half_w, 2 * half_h);
    /* extent of the covered pixels: +-1 px on each side */
    DGT_CHECK_MSG(fabsf((float)(maxx - minx + 1) - 2 * half_w) <= 1.0f && fabsf((float)(maxy - miny + 1) - 2 * half_h) <= 1.0f,
                  "%s: covered %dx%d px, expected %.1fx%.1f", what, maxx - minx + 1, maxy - miny + 1, 2 * half_w,
                  2 * half_h);
}

static dg_billboard_batch *make_batch(dg_context *ctx, dg_billboard_style style, int capacity) {
    dg_billboard_batch_desc bd;
    memset(&bd, 0, sizeof bd);
    bd.style = style;
    bd.capacity = capacity;
    dg_billboard_batch *b = NULL;
    DGT_CHECK_OK(dg_billboard_batch_create(ctx, &bd, &b));
    return b;
}

static dg_image draw_one(dg_context *ctx, dg_billboard_batch *b, dg_vec3 pos, dg_vec2 size, float rot) {
    dg_billboard_data d;
    memset(&d, 0, sizeof d);
    d.positions = &pos;
    d.size = size;
    d.rotations = &rot;
    DGT_CHECK_OK(dg_billboard_batch_set(b, 1, &d));
    dg_clear(ctx, 0, 0, 0, 1);
    DGT_CHECK_OK(dg_billboard_batch_draw(b, NULL));
    return dgt_read(ctx);
}

/* Draw the unit quad mesh with dg_billboard_matrix (the single-billboard path). */
static dg_image draw_matrix(dg_context *ctx, const dg_mesh *quad, const dg_billboard_style *s, dg_vec3 pos,
                            dg_vec2 size, float rot, dg_mat4 *model) {
    DGT_CHECK_OK(dg_billboard_matrix(ctx, s, pos, size, rot, model));
    dg_material m = dg_material_default();
    m.diffuse = dg_v4(1, 1, 1, 1);
    dg_draw_desc dd;
    memset(&dd, 0, sizeof dd);
    dd.mesh = quad;
    dd.model = *model;
    dd.material = &m;
    dd.unlit = true;
    dg_clear(ctx, 0, 0, 0, 1);
    DGT_CHECK_OK(dg_draw(ctx, &dd));
    return dgt_read(ctx);
}

/* A 2x2 nearest-filtered texture, one colour per quarter: the quarter of
 * the quad at (-,-) red, (+,-) green, (-,+) blue, (+,+) white as seen by
 * the viewer, so a mirrored or flipped billboard fails. */
static dg_texture *quarter_texture(dg_context *ctx) {
    const uint8_t texels[16] = {255, 0, 0, 255, 0, 255, 0, 255, /* bottom row (v = 0) */
                                0, 0, 255, 255, 255, 255, 255, 255};
    dg_texture_desc td;
    memset(&td, 0, sizeof td);
    td.width = td.height = 2;
    td.filter = DG_FILTER_NEAREST;
    td.wrap = DG_WRAP_CLAMP;
    td.data[0] = texels;
    dg_texture *tex = NULL;
    DGT_CHECK_OK(dg_texture_create(ctx, &td, &tex));
    return tex;
}

/* Draw one billboard textured with the quarters and check each quarter's
 * centre p + R*(+-w/4) + U*(+-h/4) (world points, analytic R and U; the
 * quad's centre is at c) shows its colour. */
static void check_quarters(dg_context *ctx, dg_billboard_batch *b, const dg_texture *tex, dg_vec3 pos, dg_vec2 size,
                           dg_vec3 c, dg_vec3 R, dg_vec3 U, const char *what) {
    dg_billboard_data d;
    memset(&d, 0, sizeof d);
    d.positions = &pos;
    d.size = size;
    DGT_CHECK_OK(dg_billboard_batch_set(b, 1, &d));
    dg_billboard_draw_desc dd;
    memset(&dd, 0, sizeof dd);
    dd.texture = tex;
    dg_clear(ctx, 0, 0, 0, 1);
    DGT_CHECK_OK(dg_billboard_batch_draw(b, &dd));
    dg_image img = dgt_read(ctx);
    static const float expect[4][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
    for (int q = 0; q < 4; ++q) {
        float sx = (q & 1) ? 0.25f : -0.25f, sy = (q & 2) ? 0.25f : -0.25f;
        dg_vec3 w = dg_vec3_add(c, dg_vec3_add(dg_vec3_scale(R, sx * size.x), dg_vec3_scale(U, sy * size.y)));
        pt2 s = project(w);
        float px[4];
        dgt_pixel(&img, (int)s.x, (int)s.y, px);
        DGT_CHECK_MSG(fabsf(px[0] - expect[q][0]) < 0.02f && fabsf(px[1] - expect[q][1]) < 0.02f &&
                          fabsf(px[2] - expect[q][2]) < 0.02f,
                      "%s: quarter %d shows %.2f %.2f %.2f", what, q, px[0], px[1], px[2]);
    }
    dg_image_free(&img);
}

static void test_screen(dg_context *ctx, const dg_mesh *quad, bool fixed) {
    set_camera(ctx, dg_v3(0.3f, 0.5f, 4.0f), dg_v3(0, 0, 0), dg_v3(0, 1, 0), 50.0f);
    dg_vec3 p = dg_v3(0.4f, -0.3f, 0.5f);
    pt2 c = project(p);

    /* Pixel sizes: a 20x20 px axis-aligned square around the projected pivot. */
    dg_billboard_style s;
    memset(&s, 0, sizeof s);
    s.size_in_pixels = true;
    dg_billboard_batch *b = make_batch(ctx, s, 4);
    dg_image img = draw_one(ctx, b, p, (dg_vec2){20, 20}, 0);
    dgt_save(&img, "billboard_screen_px");
    check_rect(&img, c, 10, 10, "screen-aligned 20 px");
    dg_image_free(&img);

    /* Rotated 30 degrees counter-clockwise as seen: a 30x10 px rectangle. */
    const float th = 30.0f * DG_PI / 180.0f;
    img = draw_one(ctx, b, p, (dg_vec2){30, 10}, th);
    {
        pt2 poly[4];
        const float lx[4] = {-15, 15, 15, -15}, ly[4] = {-5, -5, 5, 5};
        for (int i = 0; i < 4; ++i) { /* rotate in y-up pixels, then flip y */
            poly[i].x = c.x + cosf(th) * lx[i] - sinf(th) * ly[i];
            poly[i].y = c.y - (sinf(th) * lx[i] + cosf(th) * ly[i]);
        }
        check_poly2d(&img, poly, "rotated screen billboard");
    }
    dg_image_free(&img);

    /* Point sprites draw screen-aligned batches on the shader pipelines;
     * they must not pop out when the centre leaves the framebuffer: a
     * 30 px square centred 8 px left of the left edge shows 7 px of it. */
    dg_billboard_stats st;
    DGT_CHECK_OK(dg_billboard_batch_stats(b, &st));
    DGT_CHECK_MSG(st.point_sprites == !fixed, "point sprites used: %d", (int)st.point_sprites);
    {
        /* the point whose projection is (-8, 40): unproject at p's depth */
        dg_mat4 pv = dg_mat4_mul(g_proj, g_view), inv;
        DGT_CHECK(dg_mat4_inverse(pv, &inv));
        dg_vec4 cp = dg_mat4_mul_vec4(pv, dg_v4(p.x, p.y, p.z, 1));
        float nx = -8.0f / W * 2 - 1, ny = 1 - 40.0f / H * 2;
        dg_vec4 wp = dg_mat4_mul_vec4(inv, dg_v4(nx * cp.w, ny * cp.w, cp.z, cp.w));
        dg_vec3 edge = dg_v3(wp.x / wp.w, wp.y / wp.w, wp.z / wp.w);
        img = draw_one(ctx, b, edge, (dg_vec2){30, 30}, 0);
        pt2 e = project(edge);
        DGT_CHECK_NEAR(e.x, -8.0, 0.01);
        pt2 poly[4] = {{e.x - 15, e.y + 15}, {e.x + 15, e.y + 15}, {e.x + 15, e.y - 15}, {e.x - 15, e.y - 15}};
        check_poly2d(&img, poly, "screen billboard across the left edge");
        DGT_CHECK_OK(dg_billboard_batch_stats(b, &st));
        DGT_CHECK(st.point_sprites == !fixed);
        dg_image_free(&img);
        /* Larger than the largest point (255 px): drawn as quads instead. */
        img = draw_one(ctx, b, p, (dg_vec2){300, 12}, 0);
        DGT_CHECK_OK(dg_billboard_batch_stats(b, &st));
        DGT_CHECK(!st.point_sprites && st.draw_calls == 1);
        pt2 big[4] = {{c.x - 150, c.y + 6}, {c.x + 150, c.y + 6}, {c.x + 150, c.y - 6}, {c.x - 150, c.y - 6}};
        check_poly2d(&img, big, "300 px screen billboard");
        dg_image_free(&img);
    }
    dg_billboard_batch_destroy(b);

    /* Screen-aligned textures read upright; world size 0.6 at p. */
    {
        dg_billboard_style s0;
        memset(&s0, 0, sizeof s0);
        dg_billboard_batch *b0 = make_batch(ctx, s0, 1);
        dg_texture *tex = quarter_texture(ctx);
        dg_vec3 R = dg_v3(g_view.m[0], g_view.m[4], g_view.m[8]), U = dg_v3(g_view.m[1], g_view.m[5], g_view.m[9]);
        check_quarters(ctx, b0, tex, p, (dg_vec2){0.6f, 0.6f}, p, R, U, "screen texture");
        dg_texture_destroy(tex);
        dg_billboard_batch_destroy(b0);
    }

    /* World sizes: side s_px = s * P11 * H / 2 / depth. A pivot at the
     * bottom centre puts the square above the projected position. */
    s.size_in_pixels = false;
    s.pivot = (dg_vec2){0, -0.5f};
    b = make_batch(ctx, s, 1);
    const float side = 0.5f;
    float px = side * g_proj.m[5] * H * 0.5f / eye_depth(p);
    img = draw_one(ctx, b, p, (dg_vec2){side, side}, 0);
    check_rect(&img, (pt2){c.x, c.y - px * 0.5f}, px * 0.5f, px * 0.5f, "screen-aligned world size");
    dg_image_free(&img);
    dg_billboard_batch_destroy(b);

    /* The same through dg_billboard_matrix and dg_draw; its normal is the
     * camera's backward axis. */
    dg_mat4 m;
    img = draw_matrix(ctx, quad, &s, p, (dg_vec2){side, side}, 0, &m);
    check_rect(&img, (pt2){c.x, c.y - px * 0.5f}, px * 0.5f, px * 0.5f, "screen-aligned matrix");
    dg_vec3 n = dg_vec3_normalize(dg_v3(m.m[8], m.m[9], m.m[10]));
    dg_vec3 back = dg_v3(g_view.m[2], g_view.m[6], g_view.m[10]);
    DGT_CHECK_NEAR(dg_vec3_dot(n, back), 1.0, 1e-5);
    dg_image_free(&img);
}

static void test_axial(dg_context *ctx) {
    dg_billboard_style s;
    memset(&s, 0, sizeof s);
    s.mode = DG_BILLBOARD_AXIAL;
    s.axis = dg_v3(0.4f, 1.0f, 0.2f);
    s.pivot = (dg_vec2){0, -0.5f};
    dg_vec3 a = dg_vec3_normalize(s.axis);
    dg_billboard_batch *b = make_batch(ctx, s, 1);
    dg_texture *tex = quarter_texture(ctx);
    const dg_vec3 p = dg_v3(0.1f, -0.9f, 0.0f);
    const dg_vec2 size = {0.25f, 1.6f};
    const dg_vec3 eyes[2] = {{1.5f, 0.6f, 3.5f}, {-2.0f, 2.5f, 2.5f}};
    for (int v = 0; v < 2; ++v) {
        set_camera(ctx, eyes[v], dg_v3(0, 0, 0), dg_v3(0, 1, 0), 45.0f);
        dg_image img = draw_one(ctx, b, p, size, 1.0f /* ignored by axial */);
        dgt_save(&img, v ? "billboard_axial_1" : "billboard_axial_0");
        /* Facing the eye as far as the axis allows: right = axis x (eye - p). */
        dg_vec3 r = dg_vec3_normalize(dg_vec3_cross(a, dg_vec3_sub(eyes[v], p)));
        dg_vec3 hw = dg_vec3_scale(r, size.x * 0.5f), top = dg_vec3_add(p, dg_vec3_scale(a, size.y));
        dg_vec3 q[4] = {dg_vec3_sub(p, hw), dg_vec3_add(p, hw), dg_vec3_add(top, hw), dg_vec3_sub(top, hw)};
        check_polygon(&img, q, v ? "axial view 1" : "axial view 0");
        check_quarters(ctx, b, tex, p, size, dg_vec3_add(p, dg_vec3_scale(a, size.y * 0.5f)), r, a, "axial texture");

        /* The axis stays on screen: in each row the centre of the covered
         * span lies on the projected axis (+-1 px), and the covered pixels
         * reach from the projected base to the projected top (+-1 px). */
        pt2 pb = project(p), pt = project(top);
        float dx = pt.x - pb.x, dy = pt.y - pb.y, len = sqrtf(dx * dx + dy * dy);
        int bad_rows = 0, rows = 0;
        float tmin = 1e9f, tmax = -1e9f;
        for (int y = 0; y < H; ++y) {
            int n = 0;
            float sx = 0;
            for (int x = 0; x < W; ++x)
                if (covered(&img, x, y)) {
                    n++;
                    sx += x + 0.5f;
                    float t = ((x + 0.5f - pb.x) * dx + (y + 0.5f - pb.y) * dy) / len;
                    tmin = fminf(tmin, t);
                    tmax = fmaxf(tmax, t);
                }
            float yc = y + 0.5f;
            bool interior = (yc - fminf(pb.y, pt.y)) > 3 && (fmaxf(pb.y, pt.y) - yc) > 3;
            if (!interior || !n) continue;
            rows++;
            float axis_x = pb.x + dx * (yc - pb.y) / dy;
            if (fabsf(sx / n - axis_x) > 1.0f) bad_rows++;
        }
        DGT_CHECK_MSG(rows > 30 && bad_rows == 0, "axial view %d: %d of %d rows off the projected axis", v, bad_rows, rows);
        DGT_CHECK_MSG(fabsf(tmin) <= 1.0f && fabsf(tmax - len) <= 1.0f,
                      "axial view %d: covered %.2f..%.2f along the axis, expected 0..%.2f (+-1 px)", v, tmin, tmax, len);
        dg_image_free(&img);

        /* The single-billboard matrix: N perpendicular to the axis and as
         * close to the eye direction as that allows. */
        dg_mat4 m;
        DGT_CHECK_OK(dg_billboard_matrix(ctx, &s, p, size, 0, &m));
        dg_vec3 n = dg_vec3_normalize(dg_v3(m.m[8], m.m[9], m.m[10]));
        dg_vec3 e = dg_vec3_sub(eyes[v], p);
        dg_vec3 e_perp = dg_vec3_normalize(dg_vec3_sub(e, dg_vec3_scale(a, dg_vec3_dot(e, a))));
        DGT_CHECK_NEAR(dg_vec3_dot(n, a), 0.0, 1e-5);
        DGT_CHECK_NEAR(dg_vec3_dot(n, e_perp), 1.0, 1e-5);
    }
    dg_billboard_batch_destroy(b);
    dg_texture_destroy(tex);
}

static void test_world(dg_context *ctx, const dg_mesh *quad) {
    dg_billboard_style s;
    memset(&s, 0, sizeof s);
    s.mode = DG_BILLBOARD_WORLD;
    dg_billboard_batch *b = make_batch(ctx, s, 1);
    dg_texture *tex = quarter_texture(ctx);
    const dg_vec3 p = dg_v3(0.3f, 0.2f, -0.2f);
    const dg_vec2 size = {0.8f, 0.5f};
    const dg_vec3 eyes[4] = {{0, 0, 4}, {3, 1, 2}, {-2, 2.5f, 2.5f}, {0.5f, -2, 3}};
    for (int v = 0; v < 4; ++v) {
        set_camera(ctx, eyes[v], dg_v3(0, 0, 0), dg_v3(0, 1, 0), 45.0f);
        dg_vec3 n = dg_vec3_normalize(dg_vec3_sub(eyes[v], p));
        dg_vec3 r = dg_vec3_normalize(dg_vec3_cross(dg_v3(0, 1, 0), n));
        dg_vec3 u = dg_vec3_cross(n, r);
        dg_vec3 hx = dg_vec3_scale(r, size.x * 0.5f), hy = dg_vec3_scale(u, size.y * 0.5f);
        dg_vec3 q[4] = {dg_vec3_sub(dg_vec3_sub(p, hx), hy), dg_vec3_sub(dg_vec3_add(p, hx), hy),
                        dg_vec3_add(dg_vec3_add(p, hx), hy), dg_vec3_add(dg_vec3_sub(p, hx), hy)};
        char what[64];
        snprintf(what, sizeof what, "world-oriented view %d", v);
        dg_image img = draw_one(ctx, b, p, size, 0);
        check_polygon(&img, q, what);
        dg_image_free(&img);
        /* The matrix path draws the same quad; its normal points at the eye. */
        dg_mat4 m;
        snprintf(what, sizeof what, "world-oriented matrix view %d", v);
        img = draw_matrix(ctx, quad, &s, p, size, 0, &m);
        check_polygon(&img, q, what);
        dg_image_free(&img);
        dg_vec3 mn = dg_vec3_normalize(dg_v3(m.m[8], m.m[9], m.m[10]));
        DGT_CHECK_NEAR(dg_vec3_dot(mn, n), 1.0, 1e-5);
        check_quarters(ctx, b, tex, p, size, p, r, u, what);
        /* and the quad's corners are the analytic ones (1e-4 world units) */
        dg_vec3 c0 = dg_mat4_transform_point(m, dg_v3(-0.5f, -0.5f, 0));
        DGT_CHECK_NEAR(dg_vec3_length(dg_vec3_sub(c0, q[0])), 0.0, 1e-4);
    }

    /* Eye straight above: up is parallel to the view direction, the
     * camera's right axis takes over and the quad keeps its size. */
    set_camera(ctx, dg_v3(p.x, 4.0f, p.z), p, dg_v3(0, 0, -1), 45.0f);
    dg_image img = draw_one(ctx, b, p, (dg_vec2){0.6f, 0.6f}, 0);
    float px = 0.6f * g_proj.m[5] * H * 0.5f / eye_depth(p);
    check_rect(&img, project(p), px * 0.5f, px * 0.5f, "world-oriented from above");
    dg_image_free(&img);
    dg_billboard_batch_destroy(b);
    dg_texture_destroy(tex);
}

/* Fog through the formula of dg_fog_factor at the billboard's eye depth,
 * and the blend equations. Tolerance 3/255: 8-bit colour storage (1/255)
 * plus the +-2/255 the fog tests allow. */
static void test_fog_and_blend(dg_context *ctx) {
    set_camera(ctx, dg_v3(0, 0, 4), dg_v3(0, 0, 0), dg_v3(0, 1, 0), 45.0f);
    dg_billboard_style s;
    memset(&s, 0, sizeof s);
    dg_billboard_batch *b = make_batch(ctx, s, 1);
    dg_vec3 p = dg_v3(0, 0, 0.5f);
    dg_vec4 col = dg_v4(1.0f, 0.5f, 0.0f, 1.0f);
    dg_billboard_data d;
    memset(&d, 0, sizeof d);
    d.positions = &p;
    d.size = (dg_vec2){1, 1};
    d.colors = &col;
    DGT_CHECK_OK(dg_billboard_batch_set(b, 1, &d));
    const float tol = 3.0f / 255;
    dg_fog fog;
    memset(&fog, 0, sizeof fog);
    fog.color = dg_v3(0.2f, 0.4f, 0.6f);
    for (int mode = 0; mode < 3; ++mode) {
        fog.mode = (dg_fog_mode)mode;
        fog.start = 1.0f;
        fog.end = 6.0f;
        fog.density = 0.25f;
        DGT_CHECK_OK(dg_set_fog(ctx, &fog));
        float f = dg_fog_factor(&fog, 3.5f);
        dg_clear(ctx, 0, 0, 0, 1);
        DGT_CHECK_OK(dg_billboard_batch_draw(b, NULL));
        dg_image img = dgt_read(ctx);
        float c[4];
        dgt_pixel(&img, W / 2, H / 2, c);
        DGT_CHECK_MSG(fabsf(c[0] - (f * 1.0f + (1 - f) * 0.2f)) <= tol && fabsf(c[1] - (f * 0.5f + (1 - f) * 0.4f)) <= tol &&
                          fabsf(c[2] - (1 - f) * 0.6f) <= tol,
                      "fog mode %d: got %.3f %.3f %.3f, f=%.3f", mode, c[0], c[1], c[2], f);
        dg_image_free(&img);
    }
    /* Additive billboards fade out with the fog instead of adding its colour. */
    fog.mode = DG_FOG_LINEAR;
    DGT_CHECK_OK(dg_set_fog(ctx, &fog));
    float f = dg_fog_factor(&fog, 3.5f);
    dg_billboard_draw_desc dd;
    memset(&dd, 0, sizeof dd);
    dd.blend = DG_BLEND_ADD;
    dg_clear(ctx, 0.1f, 0.1f, 0.1f, 1);
    DGT_CHECK_OK(dg_billboard_batch_draw(b, &dd));
    dg_image img = dgt_read(ctx);
    float c[4];
    dgt_pixel(&img, W / 2, H / 2, c);
    DGT_CHECK_NEAR(c[0], 0.1f + f * 1.0f, tol);
    DGT_CHECK_NEAR(c[1], 0.1f + f * 0.5f, tol);
    DGT_CHECK_NEAR(c[2], 0.1f, tol);
    dg_image_free(&img);
    /* Premultiplied: the shader fogs the straight colour and premultiplies
     * again; glFog cannot weight the fog colour by alpha, so ES 1.1 fogs
     * premultiplied billboards towards black (clear texels stay clear). */
    {
        bool fixed = dg_context_backend(ctx) == DG_BACKEND_FIXED;
        dg_vec4 pm = dg_v4(0.4f, 0.2f, 0.0f, 0.5f);
        d.colors = &pm;
        DGT_CHECK_OK(dg_billboard_batch_set(b, 1, &d));
        dd.blend = DG_BLEND_PREMULTIPLIED;
        dg_clear(ctx, 0.0f, 0.0f, 1.0f, 1);
        DGT_CHECK_OK(dg_billboard_batch_draw(b, &dd));
        dg_image pimg = dgt_read(ctx);
        float pc[4], e[3];
        const float straight[3] = {0.8f, 0.4f, 0.0f}, bg[3] = {0, 0, 1}, fc[3] = {0.2f, 0.4f, 0.6f};
        for (int k = 0; k < 3; ++k)
            e[k] = (fixed ? f * straight[k] * 0.5f : 0.5f * (f * straight[k] + (1 - f) * fc[k])) + 0.5f * bg[k];
        dgt_pixel(&pimg, W / 2, H / 2, pc);
        DGT_CHECK_MSG(fabsf(pc[0] - e[0]) <= tol && fabsf(pc[1] - e[1]) <= tol && fabsf(pc[2] - e[2]) <= tol,
                      "premultiplied fog: %.3f %.3f %.3f expected %.3f %.3f %.3f", pc[0], pc[1], pc[2], e[0], e[1], e[2]);
        dg_image_free(&pimg);
        d.colors = &col;
        DGT_CHECK_OK(dg_billboard_batch_set(b, 1, &d));
    }
    /* Radial fog (shader backend): the distance varies across the quad, so
     * a pixel 20 px right of the centre fogs by its own eye distance. */
    if (dg_context_backend(ctx) == DG_BACKEND_SHADER) {
        dg_fog rf = fog;
        rf.distance = DG_FOG_DISTANCE_RADIAL;
        rf.start = 3.0f;
        rf.end = 4.0f; /* steep, so the 20 px offset matters */
        DGT_CHECK_OK(dg_set_fog(ctx, &rf));
        dg_billboard_batch *big = make_batch(ctx, s, 1);
        dg_vec3 bp = dg_v3(0, 0, 0.5f);
        dg_billboard_data bdd;
        memset(&bdd, 0, sizeof bdd);
        bdd.positions = &bp;
        bdd.size = (dg_vec2){2, 2};
        bdd.colors = &col;
        DGT_CHECK_OK(dg_billboard_batch_set(big, 1, &bdd));
        dg_clear(ctx, 0, 0, 0, 1);
        DGT_CHECK_OK(dg_billboard_batch_draw(big, NULL));
        dg_image rimg = dgt_read(ctx);
        float ex_per_px = 2.0f * 3.5f / (g_proj.m[0] * W);
        for (int k = 0; k < 2; ++k) {
            int px = W / 2 + (k ? 40 : 0);
            float dx = (px + 0.5f - W * 0.5f) * ex_per_px, dy = 0.5f * 2.0f * 3.5f / (g_proj.m[5] * H);
            float fr = dg_fog_factor(&rf, sqrtf(dx * dx + dy * dy + 3.5f * 3.5f));
            float rc[4];
            dgt_pixel(&rimg, px, H / 2 - 1, rc);
            DGT_CHECK_MSG(fabsf(rc[0] - (fr + (1 - fr) * 0.2f)) <= tol && fabsf(rc[2] - (1 - fr) * 0.6f) <= tol,
                          "radial fog at +%d px: %.3f %.3f expected f=%.3f", px - W / 2, rc[0], rc[2], fr);
        }
        dg_image_free(&rimg);
        dg_billboard_batch_destroy(big);
        DGT_CHECK_OK(dg_set_fog(ctx, &fog));
    }
    /* no_fog ignores it */
    dd.blend = DG_BLEND_NONE;
    dd.no_fog = true;
    dg_clear(ctx, 0, 0, 0, 1);
    DGT_CHECK_OK(dg_billboard_batch_draw(b, &dd));
    img = dgt_read(ctx);
    dgt_pixel(&img, W / 2, H / 2, c);
    DGT_CHECK_NEAR(c[0], 1.0, tol);
    DGT_CHECK_NEAR(c[1], 0.5, tol);
    dg_image_free(&img);
    DGT_CHECK_OK(dg_set_fog(ctx, NULL));

    /* Blend modes over a known background. */
    struct { dg_blend mode; dg_vec4 src; float bg[3]; float expect[3]; } cases[] = {
        {DG_BLEND_ALPHA, {1, 0, 0, 0.25f}, {0, 0, 1}, {0.25f, 0, 0.75f}},
        {DG_BLEND_PREMULTIPLIED, {0.2f, 0, 0, 0.5f}, {0, 0, 1}, {0.2f, 0, 0.5f}},
        {DG_BLEND_ADD, {0.3f, 0.2f, 0.1f, 1}, {0.2f, 0.2f, 0.2f}, {0.5f, 0.4f, 0.3f}},
        {DG_BLEND_MULTIPLY, {0.5f, 0.5f, 0.5f, 1}, {0.5f, 0.8f, 1.0f}, {0.25f, 0.4f, 0.5f}},
    };
    for (int i = 0; i < 4; ++i) {
        col = cases[i].src;
        DGT_CHECK_OK(dg_billboard_batch_set(b, 1, &d));
        memset(&dd, 0, sizeof dd);
        dd.blend = cases[i].mode;
        dg_clear(ctx, cases[i].bg[0], cases[i].bg[1], cases[i].bg[2], 1);
        DGT_CHECK_OK(dg_billboard_batch_draw(b, &dd));
        img = dgt_read(ctx);
        dgt_pixel(&img, W / 2, H / 2, c);
        DGT_CHECK_MSG(fabsf(c[0] - cases[i].expect[0]) <= tol && fabsf(c[1] - cases[i].expect[1]) <= tol &&
                          fabsf(c[2] - cases[i].expect[2]) <= tol,
                      "blend %d: got %.3f %.3f %.3f expected %.3f %.3f %.3f", (int)cases[i].mode, c[0], c[1], c[2],
                      cases[i].expect[0], cases[i].expect[1], cases[i].expect[2]);
        dg_image_free(&img);
    }
    dg_billboard_batch_destroy(b);
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    dg_context *ctx = dgt_context(W, H);
    if (!ctx) return dgt_end();
    dg_mesh_data qd;
    DGT_CHECK_OK(dg_billboard_quad_data(&qd));
    dg_mesh *quad = NULL;
    DGT_CHECK_OK(dg_mesh_create(ctx, &qd, &quad));
    dg_mesh_data_free(&qd);

    test_screen(ctx, quad, dg_context_backend(ctx) == DG_BACKEND_FIXED);
    test_axial(ctx);
    test_world(ctx, quad);
    test_fog_and_blend(ctx);

    dg_mesh_destroy(quad);
    dg_context_destroy(ctx);
    return dgt_end();
}
