/* Projected planar shadows on every profile, checked against geometry the
 * test computes itself: the cube's eight vertices are projected onto the
 * receiver plane (ray from the light, checked against the matrix in
 * test_shadow_matrix), then through the camera, and the convex hull of the
 * eight screen points is rasterised here. Receivers are drawn unlit so
 * their colour is exact; a shadowed pixel is colour*(1-a) + shadow*a.
 *
 * Tolerances: pixels within 1 px of a hull or receiver edge are not
 * checked (the issue's +-1 px); elsewhere each channel must match within
 * 2/255 (8-bit rounding of the blend). */
#include "dgtest.h"

#include <math.h>
#include <string.h>

#define W 128
#define H 128
#define MAXP 16

typedef struct poly {
    int n;
    float x[MAXP], y[MAXP]; /* pixels, y from the top, counter-clockwise on screen */
} poly;

static dg_mat4 g_view, g_proj;

/* World point to pixel coordinates (y from the top). */
static void to_screen(dg_vec3 p, float *sx, float *sy) {
    dg_vec4 c = dg_mat4_mul_vec4(dg_mat4_mul(g_proj, g_view), dg_v4(p.x, p.y, p.z, 1));
    *sx = (c.x / c.w * 0.5f + 0.5f) * W;
    *sy = (1.0f - (c.y / c.w * 0.5f + 0.5f)) * H;
}

static float cross2(float ax, float ay, float bx, float by, float cx, float cy) {
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
}

/* Andrew's monotone chain. */
static poly hull(const float *xs, const float *ys, int n) {
    int idx[MAXP];
    for (int i = 0; i < n; ++i) idx[i] = i;
    for (int i = 1; i < n; ++i)
        for (int j = i; j > 0 && (xs[idx[j]] < xs[idx[j - 1]] || (xs[idx[j]] == xs[idx[j - 1]] && ys[idx[j]] < ys[idx[j - 1]])); --j) {
            int t = idx[j];
            idx[j] = idx[j - 1];
            idx[j - 1] = t;
        }
    int h[2 * MAXP], k = 0;
    for (int i = 0; i < n; ++i) {
        while (k >= 2 && cross2(xs[h[k - 2]], ys[h[k - 2]], xs[h[k - 1]], ys[h[k - 1]], xs[idx[i]], ys[idx[i]]) <= 0) k--;
        h[k++] = idx[i];
    }
    for (int i = n - 2, t = k + 1; i >= 0; --i) {
        while (k >= t && cross2(xs[h[k - 2]], ys[h[k - 2]], xs[h[k - 1]], ys[h[k - 1]], xs[idx[i]], ys[idx[i]]) <= 0) k--;
        h[k++] = idx[i];
    }
    poly p;
    p.n = k - 1;
    for (int i = 0; i < p.n; ++i) p.x[i] = xs[h[i]], p.y[i] = ys[h[i]];
    return p;
}

/* Signed distance of (x, y) to a convex polygon: > 0 inside. */
static float poly_dist(const poly *p, float x, float y) {
    float inside = 1e30f, outside = 1e30f;
    bool in = true;
    for (int i = 0; i < p->n; ++i) {
        int j = (i + 1) % p->n;
        float ex = p->x[j] - p->x[i], ey = p->y[j] - p->y[i];
        float len = sqrtf(ex * ex + ey * ey);
        float d = cross2(p->x[i], p->y[i], p->x[j], p->y[j], x, y) / len; /* > 0 on the inner side */
        if (d < 0) in = false;
        if (d < inside) inside = d;
        float t = ((x - p->x[i]) * ex + (y - p->y[i]) * ey) / (len * len);
        t = t < 0 ? 0 : t > 1 ? 1 : t;
        float dx = x - (p->x[i] + t * ex), dy = y - (p->y[i] + t * ey);
        float s = sqrtf(dx * dx + dy * dy);
        if (s < outside) outside = s;
    }
    return in ? inside : -outside;
}

/* The cube's shadow on a plane as a screen polygon; false when some vertex
 * lies beyond the light (no bounded shadow) or none is cast. */
static bool shadow_poly(const dg_vec3 *verts, int n, dg_vec4 plane, const dg_light *light, poly *out) {
    dg_vec3 nrm = dg_v3(plane.x, plane.y, plane.z);
    float xs[MAXP], ys[MAXP];
    for (int i = 0; i < n; ++i) {
        dg_vec3 p = verts[i], hit;
        if (light->type == DG_LIGHT_POINT) {
            dg_vec3 dir = dg_vec3_sub(p, light->position);
            float denom = dg_vec3_dot(nrm, dir);
            float t = -(dg_vec3_dot(nrm, light->position) + plane.w) / denom;
            if (!(t > 1.0f)) return false; /* the ray meets the plane before p or never */
            hit = dg_vec3_add(light->position, dg_vec3_scale(dir, t));
        } else {
            float s = -(dg_vec3_dot(nrm, p) + plane.w) / dg_vec3_dot(nrm, light->direction);
            hit = dg_vec3_add(p, dg_vec3_scale(light->direction, s));
        }
        to_screen(hit, &xs[i], &ys[i]);
    }
    *out = hull(xs, ys, n);
    return true;
}

static poly quad_poly(dg_vec3 o, dg_vec3 u, dg_vec3 v) {
    dg_vec3 c[4] = {o, dg_vec3_add(o, u), dg_vec3_add(dg_vec3_add(o, u), v), dg_vec3_add(o, v)};
    float xs[4], ys[4];
    for (int i = 0; i < 4; ++i) to_screen(c[i], &xs[i], &ys[i]);
    return hull(xs, ys, 4);
}

static void cube_vertices(dg_mat4 model, float size, dg_vec3 out[8]) {
    for (int i = 0; i < 8; ++i) {
        dg_vec3 p = dg_v3((i & 1 ? 0.5f : -0.5f) * size, (i & 2 ? 0.5f : -0.5f) * size, (i & 4 ? 0.5f : -0.5f) * size);
        out[i] = dg_mat4_transform_point(model, p);
    }
}

static bool near_color(const float *px, dg_vec3 c, float tol) {
    return fabsf(px[0] - c.x) <= tol && fabsf(px[1] - c.y) <= tol && fabsf(px[2] - c.z) <= tol;
}

static dg_vec3 blend(dg_vec3 base, dg_vec3 shadow, float a) {
    return dg_vec3_add(dg_vec3_scale(base, 1 - a), dg_vec3_scale(shadow, a));
}

static dg_mesh *make_mesh(dg_context *ctx, dg_mesh_data *md) {
    dg_mesh *m = NULL;
    DGT_CHECK_OK(dg_mesh_create(ctx, md, &m));
    dg_mesh_data_free(md);
    return m;
}

static void draw_unlit(dg_context *ctx, const dg_mesh *mesh, dg_mat4 model, dg_vec3 color) {
    dg_material mat = dg_material_default();
    mat.diffuse = dg_v4(color.x, color.y, color.z, 1);
    dg_draw_desc d;
    memset(&d, 0, sizeof d);
    d.mesh = mesh;
    d.model = model;
    d.material = &mat;
    d.unlit = true;
    DGT_CHECK_OK(dg_draw(ctx, &d));
}

/* The shadows of one caster on one mesh receiver, with the defaults
 * (opacity 0.5, black); light NULL: the context's light. */
static dg_result shadow_on_mesh(dg_context *ctx, dg_shadow_caster caster, dg_vec4 plane, const dg_mesh *mesh,
                                dg_mat4 model, const dg_light *light) {
    dg_shadow_receiver recv;
    memset(&recv, 0, sizeof recv);
    recv.plane = plane;
    recv.mesh = mesh;
    recv.model = model;
    dg_planar_shadow_desc sd;
    memset(&sd, 0, sizeof sd);
    sd.casters = &caster;
    sd.caster_count = 1;
    sd.receivers = &recv;
    sd.receiver_count = 1;
    sd.light = light;
    return dg_draw_planar_shadows(ctx, &sd);
}

static const float kTol = 2.0f / 255.0f;

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    dg_context *ctx = dgt_context(W, H);
    if (!ctx) return dgt_end();

    dg_mesh_data md;
    DGT_CHECK_OK(dg_mesh_data_plane(1.0f, 1, 1, &md));
    dg_mesh *unit_plane = make_mesh(ctx, &md); /* 1x1 in XZ, normal +Y */
    const float cube_size = 0.6f;
    DGT_CHECK_OK(dg_mesh_data_cube(cube_size, &md));
    dg_mesh *cube = make_mesh(ctx, &md);

    /* ---- 1. Silhouette on the floor, point and directional light --------------- */
    dg_vec3 eye = dg_v3(0.3f, 3.2f, 3.4f);
    DGT_CHECK_OK(dg_set_camera_look_at(ctx, eye, dg_v3(0, 0, -0.2f), dg_v3(0, 1, 0), 50.0f, 1.0f, 0.5f, 20.0f));
    dg_get_camera(ctx, &g_view, &g_proj);
    dg_mat4 cube_model = dg_mat4_mul(dg_mat4_translate(dg_v3(0.1f, 0.9f, -0.2f)),
                                     dg_mat4_mul(dg_mat4_rotate(dg_v3(0, 1, 0), 0.5f), dg_mat4_rotate(dg_v3(1, 0, 0), 0.35f)));
    dg_vec3 cv[8];
    cube_vertices(cube_model, cube_size, cv);
    dg_mat4 floor_model = dg_mat4_scale(dg_v3(12, 1, 12)); /* fills the view */
    const dg_vec4 floor_plane = dg_v4(0, 1, 0, 0);
    const dg_vec3 floor_color = dg_v3(0.8f, 0.8f, 0.8f);
    const dg_vec3 background = dg_v3(0.0f, 0.0f, 0.3f);

    dg_light lights[2];
    memset(lights, 0, sizeof lights);
    lights[0].type = DG_LIGHT_POINT;
    lights[0].position = dg_v3(-0.9f, 3.0f, 0.5f);
    lights[1].type = DG_LIGHT_DIRECTIONAL;
    lights[1].direction = dg_v3(0.5f, -1.0f, -0.3f);
    /* each light twice: the cube drawn whole, then as a closed caster
     * (half its triangles: the silhouette must not change) */
    for (int run = 0; run < 4; ++run) {
        const int li = run % 2;
        DGT_CHECK_OK(dg_set_light(ctx, &lights[li]));
        dg_clear(ctx, background.x, background.y, background.z, 1);
        draw_unlit(ctx, unit_plane, floor_model, floor_color);
        dg_shadow_caster caster = {.mesh = cube, .model = cube_model, .closed = run >= 2};
        DGT_CHECK_OK(shadow_on_mesh(ctx, caster, floor_plane, unit_plane, floor_model, NULL));
        dg_image img = dgt_read(ctx);
        if (run < 2) dgt_save(&img, li == 0 ? "shadow_planar_point" : "shadow_planar_directional");
        poly sil;
        DGT_CHECK(shadow_poly(cv, 8, floor_plane, &lights[li], &sil));
        const dg_vec3 dark = blend(floor_color, dg_v3(0, 0, 0), 0.5f);
        int inside = 0, outside = 0, bad_in = 0, bad_out = 0;
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) {
                float px[4];
                dgt_pixel(&img, x, y, px);
                if (near_color(px, background, kTol)) continue; /* above the horizon */
                float d = poly_dist(&sil, x + 0.5f, y + 0.5f);
                if (d > 1.0f) {
                    ++inside;
                    if (!near_color(px, dark, kTol)) {
                        if (bad_in++ < 5)
                            DGT_CHECK_MSG(0, "run %d: pixel %d,%d inside the silhouette is %.3f, expected %.3f", run, x,
                                          y, px[0], dark.x);
                    }
                } else if (d < -1.0f) {
                    ++outside;
                    if (!near_color(px, floor_color, kTol)) {
                        if (bad_out++ < 5)
                            DGT_CHECK_MSG(0, "run %d: pixel %d,%d outside the silhouette is %.3f, expected %.3f", run,
                                          x, y, px[0], floor_color.x);
                    }
                }
            }
        /* Uniform darkness inside (no pixel darkened twice where the cube's
         * front and back faces overlap) and nothing outside. */
        DGT_CHECK_MSG(bad_in == 0 && bad_out == 0, "run %d: %d wrong inside, %d wrong outside", run, bad_in, bad_out);
        DGT_CHECK_MSG(inside > 150 && outside > 2000, "run %d: %d inside, %d outside pixels checked", run, inside,
                      outside);
        dg_image_free(&img);
    }

    /* ---- 2. The caster itself keeps its pixels --------------------------------------- */
    DGT_CHECK_OK(dg_set_light(ctx, &lights[0]));
    dg_clear(ctx, background.x, background.y, background.z, 1);
    draw_unlit(ctx, unit_plane, floor_model, floor_color);
    draw_unlit(ctx, cube, cube_model, dg_v3(1, 0, 0));
    dg_image before = dgt_read(ctx);
    DGT_CHECK_OK(shadow_on_mesh(ctx, (dg_shadow_caster){.mesh = cube, .model = cube_model}, floor_plane, unit_plane,
                                floor_model, NULL));
    dg_image after = dgt_read(ctx);
    int red = 0, changed = 0;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            float a[4], b[4];
            dgt_pixel(&before, x, y, a);
            dgt_pixel(&after, x, y, b);
            if (a[0] > 0.99f && a[1] < 0.01f) {
                ++red;
                if (fabsf(a[0] - b[0]) + fabsf(a[1] - b[1]) + fabsf(a[2] - b[2]) > 0) ++changed;
            }
        }
    DGT_CHECK_MSG(red > 200 && changed == 0, "%d caster pixels, %d changed by the shadow pass", red, changed);
    dg_image_free(&before);
    dg_image_free(&after);

    /* ---- 3. A small receiver rectangle clips the shadow; colour and opacity ---------- */
    {
        dg_clear(ctx, background.x, background.y, background.z, 1);
        draw_unlit(ctx, unit_plane, floor_model, floor_color);
        dg_shadow_caster caster = {.mesh = cube, .model = cube_model};
        dg_shadow_receiver recv;
        memset(&recv, 0, sizeof recv);
        recv.plane = floor_plane;
        recv.origin = dg_v3(0.45f, 0, 0.2f);
        recv.edge_u = dg_v3(0.8f, 0, 0);
        recv.edge_v = dg_v3(0, 0, -0.6f);
        dg_planar_shadow_desc sd;
        memset(&sd, 0, sizeof sd);
        sd.casters = &caster;
        sd.caster_count = 1;
        sd.receivers = &recv;
        sd.receiver_count = 1;
        sd.light = &lights[0];
        sd.color = dg_v3(0.2f, 0.1f, 0.0f);
        sd.opacity = 0.3f;
        DGT_CHECK_OK(dg_draw_planar_shadows(ctx, &sd));
        dg_image img = dgt_read(ctx);
        dgt_save(&img, "shadow_planar_rect");
        poly sil, rect = quad_poly(recv.origin, recv.edge_u, recv.edge_v);
        DGT_CHECK(shadow_poly(cv, 8, floor_plane, &lights[0], &sil));
        const dg_vec3 dark = blend(floor_color, sd.color, 0.3f);
        int in_both = 0, clipped = 0, bad = 0;
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) {
                float px[4];
                dgt_pixel(&img, x, y, px);
                if (near_color(px, background, kTol)) continue;
                float ds = poly_dist(&sil, x + 0.5f, y + 0.5f), dr = poly_dist(&rect, x + 0.5f, y + 0.5f);
                dg_vec3 expect;
                if (ds > 1 && dr > 1) expect = dark, ++in_both;
                else if (ds < -1 || dr < -1) {
                    expect = floor_color;
                    if (ds > 1) ++clipped; /* in the silhouette, off the receiver */
                } else continue;
                if (!near_color(px, expect, kTol) && bad++ < 5)
                    DGT_CHECK_MSG(0, "rect: pixel %d,%d is %.3f %.3f %.3f, expected %.3f %.3f %.3f", x, y, px[0], px[1],
                                  px[2], expect.x, expect.y, expect.z);
            }
        DGT_CHECK_MSG(bad == 0, "rect: %d wrong pixels", bad);
        DGT_CHECK_MSG(in_both > 100 && clipped > 100, "rect: %d shadowed, %d clipped pixels checked", in_both, clipped);
        dg_image_free(&img);
    }

    /* ---- 4. Floor and walls of a box ---------------------------------------------------- */
    {
        DGT_CHECK_OK(dg_set_camera_look_at(ctx, dg_v3(0, 1.6f, 4.6f), dg_v3(0, 0.9f, -0.5f), dg_v3(0, 1, 0), 60.0f, 1.0f,
                                           0.5f, 20.0f));
        dg_get_camera(ctx, &g_view, &g_proj);
        const float B = 1.5f, top = 2.0f;
        /* receivers: floor, back (z=-B), left (x=-B), right (x=+B); normals into the room */
        dg_shadow_receiver recv[4];
        memset(recv, 0, sizeof recv);
        recv[0].plane = dg_v4(0, 1, 0, 0);
        recv[0].origin = dg_v3(-B, 0, B), recv[0].edge_u = dg_v3(2 * B, 0, 0), recv[0].edge_v = dg_v3(0, 0, -2 * B);
        recv[1].plane = dg_v4(0, 0, 1, B);
        recv[1].origin = dg_v3(-B, 0, -B), recv[1].edge_u = dg_v3(2 * B, 0, 0), recv[1].edge_v = dg_v3(0, top, 0);
        recv[2].plane = dg_v4(1, 0, 0, B);
        recv[2].origin = dg_v3(-B, 0, B), recv[2].edge_u = dg_v3(0, 0, -2 * B), recv[2].edge_v = dg_v3(0, top, 0);
        recv[3].plane = dg_v4(-1, 0, 0, B);
        recv[3].origin = dg_v3(B, 0, -B), recv[3].edge_u = dg_v3(0, 0, 2 * B), recv[3].edge_v = dg_v3(0, top, 0);
        const dg_vec3 colors[4] = {{0.8f, 0.8f, 0.8f}, {0.3f, 0.5f, 0.9f}, {0.9f, 0.6f, 0.3f}, {0.5f, 0.9f, 0.5f}};
        /* walls as unit planes rotated into place (the floor: the same mesh scaled) */
        dg_mat4 models[4];
        models[0] = dg_mat4_scale(dg_v3(2 * B, 1, 2 * B));
        models[1] = dg_mat4_mul(dg_mat4_translate(dg_v3(0, top / 2, -B)),
                                dg_mat4_mul(dg_mat4_rotate(dg_v3(1, 0, 0), DG_PI / 2), dg_mat4_scale(dg_v3(2 * B, 1, top))));
        models[2] = dg_mat4_mul(dg_mat4_translate(dg_v3(-B, top / 2, 0)),
                                dg_mat4_mul(dg_mat4_rotate(dg_v3(0, 0, 1), -DG_PI / 2), dg_mat4_scale(dg_v3(top, 1, 2 * B))));
        models[3] = dg_mat4_mul(dg_mat4_translate(dg_v3(B, top / 2, 0)),
                                dg_mat4_mul(dg_mat4_rotate(dg_v3(0, 0, 1), DG_PI / 2), dg_mat4_scale(dg_v3(top, 1, 2 * B))));
        dg_light lamp;
        memset(&lamp, 0, sizeof lamp);
        lamp.type = DG_LIGHT_POINT;
        lamp.position = dg_v3(0.6f, 1.9f, 0.3f);
        DGT_CHECK_OK(dg_set_light(ctx, &lamp));
        dg_mat4 box_cube = dg_mat4_mul(dg_mat4_translate(dg_v3(-0.45f, 1.0f, -0.55f)), dg_mat4_rotate(dg_v3(0, 1, 0), 0.4f));
        dg_vec3 bv[8];
        cube_vertices(box_cube, cube_size, bv);
        dg_clear(ctx, background.x, background.y, background.z, 1);
        for (int i = 0; i < 4; ++i) draw_unlit(ctx, unit_plane, models[i], colors[i]);
        dg_shadow_caster caster = {.mesh = cube, .model = box_cube};
        dg_planar_shadow_desc sd;
        memset(&sd, 0, sizeof sd);
        sd.casters = &caster;
        sd.caster_count = 1;
        sd.receivers = recv;
        sd.receiver_count = 4;
        sd.opacity = 0.6f;
        DGT_CHECK_OK(dg_draw_planar_shadows(ctx, &sd));
        dg_image img = dgt_read(ctx);
        dgt_save(&img, "shadow_planar_box");
        poly faces[4], sil[4];
        bool has[4];
        for (int i = 0; i < 4; ++i) {
            faces[i] = quad_poly(recv[i].origin, recv[i].edge_u, recv[i].edge_v);
            has[i] = shadow_poly(bv, 8, recv[i].plane, &lamp, &sil[i]);
        }
        DGT_CHECK_MSG(has[0] && has[1] && has[2] && !has[3], "test geometry: shadows on floor, back and left wall only");
        int shadowed[4] = {0}, lit[4] = {0}, bad = 0;
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) {
                float px[4];
                dgt_pixel(&img, x, y, px);
                int face = -1;
                for (int i = 0; i < 4; ++i)
                    if (poly_dist(&faces[i], x + 0.5f, y + 0.5f) > 1.0f) face = i;
                if (face < 0) continue;
                float ds = has[face] ? poly_dist(&sil[face], x + 0.5f, y + 0.5f) : -1e30f;
                dg_vec3 expect;
                if (ds > 1) expect = blend(colors[face], dg_v3(0, 0, 0), 0.6f), ++shadowed[face];
                else if (ds < -1) expect = colors[face], ++lit[face];
                else continue;
                if (!near_color(px, expect, kTol) && bad++ < 5)
                    DGT_CHECK_MSG(0, "box face %d: pixel %d,%d is %.3f %.3f %.3f, expected %.3f %.3f %.3f", face, x, y,
                                  px[0], px[1], px[2], expect.x, expect.y, expect.z);
            }
        DGT_CHECK_MSG(bad == 0, "box: %d wrong pixels", bad);
        printf("box: shadowed/lit pixels checked: floor %d/%d, back %d/%d, left %d/%d, right %d/%d\n", shadowed[0],
               lit[0], shadowed[1], lit[1], shadowed[2], lit[2], shadowed[3], lit[3]);
        for (int i = 0; i < 3; ++i)
            DGT_CHECK_MSG(shadowed[i] > 30 && lit[i] > 100, "box face %d: %d shadowed, %d lit pixels checked", i,
                          shadowed[i], lit[i]);
        DGT_CHECK_MSG(lit[3] > 100 && shadowed[3] == 0, "right wall: %d lit pixels", lit[3]);
        dg_image_free(&img);

        /* The light behind a receiver (outside the box, past the left wall):
         * that wall gets nothing, the call still succeeds. */
        lamp.position = dg_v3(-3.0f, 1.5f, 0.0f);
        sd.light = &lamp;
        dg_clear(ctx, background.x, background.y, background.z, 1);
        for (int i = 0; i < 4; ++i) draw_unlit(ctx, unit_plane, models[i], colors[i]);
        sd.receivers = &recv[2];
        sd.receiver_count = 1;
        DGT_CHECK_OK(dg_draw_planar_shadows(ctx, &sd));
        img = dgt_read(ctx);
        int left_changed = 0;
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) {
                float px[4];
                dgt_pixel(&img, x, y, px);
                if (poly_dist(&faces[2], x + 0.5f, y + 0.5f) > 1.0f && !near_color(px, colors[2], kTol)) ++left_changed;
            }
        DGT_CHECK_MSG(left_changed == 0, "a wall lit from behind got %d shadow pixels", left_changed);
        dg_image_free(&img);
    }

    /* ---- 5. Fog: the shadow is fogged like its receiver --------------------------------- */
    {
        DGT_CHECK_OK(dg_set_camera_look_at(ctx, eye, dg_v3(0, 0, -0.2f), dg_v3(0, 1, 0), 50.0f, 1.0f, 0.5f, 20.0f));
        dg_get_camera(ctx, &g_view, &g_proj);
        dg_mat4 inv;
        DGT_CHECK(dg_mat4_inverse(dg_mat4_mul(g_proj, g_view), &inv));
        dg_fog fog;
        memset(&fog, 0, sizeof fog);
        fog.mode = DG_FOG_LINEAR;
        fog.color = dg_v3(0.2f, 0.4f, 0.9f);
        /* every floor vertex between start and end: ES 1.1 fogs per vertex,
         * and clamped vertex factors would not interpolate to the formula */
        fog.start = 0.5f;
        fog.end = 16.0f;
        DGT_CHECK_OK(dg_set_fog(ctx, &fog));
        /* ES 1.1 fogs the shadow only for directional lights (see effect_shadow.h) */
        int nlights = dg_context_backend(ctx) == DG_BACKEND_FIXED ? 1 : 2;
        const int order[2] = {1, 0};
        for (int k = 0; k < nlights; ++k) {
            int li = order[k];
            dg_clear(ctx, background.x, background.y, background.z, 1);
            draw_unlit(ctx, unit_plane, floor_model, floor_color);
            dg_shadow_caster caster = {.mesh = cube, .model = cube_model};
            dg_shadow_receiver recv;
            memset(&recv, 0, sizeof recv);
            recv.plane = floor_plane;
            recv.mesh = unit_plane;
            recv.model = floor_model;
            dg_planar_shadow_desc sd;
            memset(&sd, 0, sizeof sd);
            sd.casters = &caster;
            sd.caster_count = 1;
            sd.receivers = &recv;
            sd.receiver_count = 1;
            sd.light = &lights[li];
            sd.color = dg_v3(0.3f, 0.0f, 0.0f);
            DGT_CHECK_OK(dg_draw_planar_shadows(ctx, &sd));
            dg_image img = dgt_read(ctx);
            dgt_save(&img, li ? "shadow_planar_fog_directional" : "shadow_planar_fog_point");
            poly sil;
            DGT_CHECK(shadow_poly(cv, 8, floor_plane, &lights[li], &sil));
            int inside = 0, bad = 0;
            for (int y = 0; y < H; ++y)
                for (int x = 0; x < W; ++x) {
                    /* the floor point under the pixel centre and its fog factor */
                    float nx = (x + 0.5f) / W * 2 - 1, ny = 1 - (y + 0.5f) / H * 2;
                    dg_vec4 a = dg_mat4_mul_vec4(inv, dg_v4(nx, ny, -1, 1)), b = dg_mat4_mul_vec4(inv, dg_v4(nx, ny, 1, 1));
                    dg_vec3 pa = dg_v3(a.x / a.w, a.y / a.w, a.z / a.w), pb = dg_v3(b.x / b.w, b.y / b.w, b.z / b.w);
                    if (!(pa.y > 0 && pb.y < 0)) continue;
                    dg_vec3 hit = dg_vec3_lerp(pa, pb, pa.y / (pa.y - pb.y));
                    if (fabsf(hit.x) > 5.9f || fabsf(hit.z) > 5.9f) continue;
                    float f = dg_fog_factor(&fog, dg_mat4_transform_point(g_view, hit).z);
                    float d = poly_dist(&sil, x + 0.5f, y + 0.5f);
                    dg_vec3 base;
                    if (d > 1) base = blend(floor_color, sd.color, 0.5f), ++inside;
                    else if (d < -1) base = floor_color;
                    else continue;
                    dg_vec3 expect = dg_vec3_lerp(fog.color, base, f);
                    float px[4];
                    dgt_pixel(&img, x, y, px);
                    if (!near_color(px, expect, 3.0f / 255.0f) && bad++ < 5)
                        DGT_CHECK_MSG(0, "fog, light %d: pixel %d,%d is %.3f %.3f %.3f, expected %.3f %.3f %.3f", li, x, y,
                                      px[0], px[1], px[2], expect.x, expect.y, expect.z);
                }
            /* 3/255: the receiver's fog (glFog per vertex or the lit shader per
             * pixel) and the shadow's are separately rounded. */
            DGT_CHECK_MSG(bad == 0 && inside > 150, "fog, light %d: %d wrong pixels, %d inside", li, bad, inside);
            dg_image_free(&img);
        }
        DGT_CHECK_OK(dg_set_fog(ctx, NULL));
    }

    /* ---- 6. Bad input and missing stencil ------------------------------------------------ */
    {
        dg_shadow_caster caster = {.mesh = cube, .model = cube_model};
        dg_shadow_receiver recv;
        memset(&recv, 0, sizeof recv);
        recv.plane = floor_plane;
        dg_planar_shadow_desc sd;
        memset(&sd, 0, sizeof sd);
        sd.casters = &caster;
        sd.caster_count = 1;
        sd.receivers = &recv;
        sd.receiver_count = 1;
        sd.light = &lights[0];
        DGT_CHECK_OK(dg_draw_planar_shadows(ctx, &sd)); /* unbounded plane */
        DGT_CHECK_ERR(dg_draw_planar_shadows(NULL, &sd), DG_ERR_INVALID_ARGUMENT);
        DGT_CHECK_ERR(dg_draw_planar_shadows(ctx, NULL), DG_ERR_INVALID_ARGUMENT);
        dg_planar_shadow_desc b = sd;
        b.caster_count = 0;
        DGT_CHECK_ERR(dg_draw_planar_shadows(ctx, &b), DG_ERR_INVALID_ARGUMENT);
        b = sd;
        b.receivers = NULL;
        DGT_CHECK_ERR(dg_draw_planar_shadows(ctx, &b), DG_ERR_INVALID_ARGUMENT);
        const float bad_opacity[3] = {-0.1f, 1.5f, NAN};
        for (int i = 0; i < 3; ++i) {
            b = sd;
            b.opacity = bad_opacity[i];
            DGT_CHECK_ERR(dg_draw_planar_shadows(ctx, &b), DG_ERR_INVALID_ARGUMENT);
        }
        b = sd;
        b.color.y = INFINITY;
        DGT_CHECK_ERR(dg_draw_planar_shadows(ctx, &b), DG_ERR_INVALID_ARGUMENT);
        dg_shadow_receiver r2 = recv;
        r2.plane = dg_v4(0, 0, 0, 1); /* degenerate */
        b = sd;
        b.receivers = &r2;
        DGT_CHECK_ERR(dg_draw_planar_shadows(ctx, &b), DG_ERR_INVALID_ARGUMENT);
        r2.plane = dg_v4(0, 1, NAN, 0);
        DGT_CHECK_ERR(dg_draw_planar_shadows(ctx, &b), DG_ERR_INVALID_ARGUMENT);
        dg_light on_plane = lights[0];
        on_plane.position.y = 0; /* light on the floor */
        b = sd;
        b.light = &on_plane;
        DGT_CHECK_ERR(dg_draw_planar_shadows(ctx, &b), DG_ERR_INVALID_ARGUMENT);
        dg_light nan_light = lights[0];
        nan_light.position.z = NAN;
        b.light = &nan_light;
        DGT_CHECK_ERR(dg_draw_planar_shadows(ctx, &b), DG_ERR_INVALID_ARGUMENT);
        r2 = recv;
        r2.origin = dg_v3(0, 0.5f, 0); /* rectangle off its plane */
        r2.edge_u = dg_v3(1, 0, 0);
        r2.edge_v = dg_v3(0, 0, 1);
        b = sd;
        b.receivers = &r2;
        DGT_CHECK_ERR(dg_draw_planar_shadows(ctx, &b), DG_ERR_INVALID_ARGUMENT);
        r2.origin = dg_v3(0, 0, 0);
        r2.edge_v = dg_v3(2, 0, 0); /* parallel edges */
        DGT_CHECK_ERR(dg_draw_planar_shadows(ctx, &b), DG_ERR_INVALID_ARGUMENT);
        r2.edge_v = dg_v3(0, 0, 1);
        r2.mesh = unit_plane; /* mesh and rectangle */
        DGT_CHECK_ERR(dg_draw_planar_shadows(ctx, &b), DG_ERR_INVALID_ARGUMENT);
        dg_shadow_caster c2 = {.mesh = NULL, .model = cube_model};
        b = sd;
        b.casters = &c2;
        DGT_CHECK_ERR(dg_draw_planar_shadows(ctx, &b), DG_ERR_INVALID_ARGUMENT);
        c2.mesh = cube;
        c2.model.m[3] = NAN;
        DGT_CHECK_ERR(dg_draw_planar_shadows(ctx, &b), DG_ERR_INVALID_ARGUMENT);
        /* no light anywhere */
        DGT_CHECK_OK(dg_set_light(ctx, NULL));
        b = sd;
        b.light = NULL;
        DGT_CHECK_ERR(dg_draw_planar_shadows(ctx, &b), DG_ERR_STATE);
        /* A render target without stencil: unsupported; with stencil: works. */
        dg_render_target_desc rd;
        memset(&rd, 0, sizeof rd);
        rd.width = rd.height = 32;
        dg_render_target *rt = NULL;
        DGT_CHECK_OK(dg_render_target_create(ctx, &rd, &rt));
        DGT_CHECK_OK(dg_render_target_bind(rt));
        dg_result r = dg_draw_planar_shadows(ctx, &sd);
        DGT_CHECK_ERR(r, DG_ERR_UNSUPPORTED);
        DGT_CHECK(strstr(dg_last_error(), "stencil") != NULL);
        dg_render_target_destroy(rt);
        rd.stencil = true;
        rt = NULL;
        DGT_CHECK_OK(dg_render_target_create(ctx, &rd, &rt));
        DGT_CHECK_OK(dg_render_target_bind(rt));
        DGT_CHECK_OK(dg_draw_planar_shadows(ctx, &sd));
        dg_render_target_destroy(rt);
        DGT_CHECK_OK(dg_context_bind_default(ctx));
        /* still usable after the errors */
        DGT_CHECK_OK(dg_draw_planar_shadows(ctx, &sd));
    }

    /* ---- Suzanne as a closed caster ---------------------------------------------------
     * The shared Suzanne is not watertight (84 boundary edges round the eyes),
     * so `closed` is the caller's claim that either facing covers her outline.
     * The scenes make that claim: check it, for lights from several sides,
     * a point light among them, and a receiver seen from either side of the
     * light (which flips the winding that is kept). */
    {
        dg_mesh_data sm;
        dg_model_load_desc ld = {.center_and_scale = true};
        if (dg_model_load(dgt_asset_path("models/suzanne.obj"), &ld, &sm) == DG_OK) {
            dg_mesh *suzanne = make_mesh(ctx, &sm);
            dg_mat4 model = dg_mat4_mul(dg_mat4_translate(dg_v3(0, 1.2f, 0)), dg_mat4_rotate(dg_v3(1, 0, 0), -0.785f));
            dg_light ls[4];
            memset(ls, 0, sizeof ls);
            ls[0].direction = dg_v3(-0.5f, -0.6f, -0.7f);
            ls[1].direction = dg_v3(0.7f, -0.5f, 0.3f);
            ls[2].direction = dg_v3(0.05f, -1.0f, 0.1f);
            ls[3].type = DG_LIGHT_POINT;
            ls[3].position = dg_v3(0.6f, 3.5f, 1.4f);
            const dg_vec3 eyes[2] = {dg_v3(0.4f, 3.6f, 3.4f), dg_v3(0.3f, -2.5f, 3.0f)}; /* above, below the floor */
            int worst = 0, shadowed = 0;
            for (int e = 0; e < 2; ++e)
                for (int li = 0; li < 4; ++li) {
                    DGT_CHECK_OK(dg_set_camera_look_at(ctx, eyes[e], dg_v3(0, 0, 0), dg_v3(0, 1, 0), 55.0f, 1.0f, 0.5f, 20.0f));
                    DGT_CHECK_OK(dg_set_light(ctx, &ls[li]));
                    dg_image img[2];
                    for (int k = 0; k < 2; ++k) {
                        dg_clear(ctx, background.x, background.y, background.z, 1);
                        draw_unlit(ctx, unit_plane, floor_model, floor_color);
                        dg_shadow_caster caster = {.mesh = suzanne, .model = model, .closed = k == 1};
                        dg_light lit = ls[li];
                        if (e == 1) { /* the light below as well */
                            lit.direction.y = -lit.direction.y;
                            lit.position.y = -lit.position.y;
                        }
                        const dg_vec4 plane = e == 0 ? floor_plane : dg_v4(0, -1, 0, 0); /* facing this eye */
                        DGT_CHECK_OK(shadow_on_mesh(ctx, caster, plane, unit_plane, floor_model, &lit));
                        img[k] = dgt_read(ctx);
                    }
                    const dg_vec3 dark = blend(floor_color, dg_v3(0, 0, 0), 0.5f);
                    int differ = 0, dark_px = 0;
                    for (int y = 0; y < H; ++y)
                        for (int x = 0; x < W; ++x) {
                            float a[4], b[4];
                            dgt_pixel(&img[0], x, y, a);
                            dgt_pixel(&img[1], x, y, b);
                            if (fabsf(a[0] - b[0]) > kTol || fabsf(a[1] - b[1]) > kTol || fabsf(a[2] - b[2]) > kTol) ++differ;
                            if (near_color(a, dark, kTol)) ++dark_px;
                        }
                    if (e == 0 && li == 0) dgt_save(&img[1], "shadow_planar_suzanne_closed");
                    worst = differ > worst ? differ : worst;
                    shadowed += dark_px;
                    DGT_CHECK_MSG(dark_px > 200, "eye %d light %d: only %d shadow pixels", e, li, dark_px);
                    /* the same pixels: at most a few on the outline, where edge coverage may differ */
                    DGT_CHECK_MSG(differ <= 4, "eye %d light %d: %d pixels differ with the closed caster", e, li, differ);
                    dg_image_free(&img[0]);
                    dg_image_free(&img[1]);
                }
            printf("Suzanne as a closed caster: at most %d of %d shadow pixels differ\n", worst, shadowed);
            dg_mesh_destroy(suzanne);
        } else {
            DGT_CHECK_MSG(0, "the shared Suzanne (%s) is missing", dgt_asset_path("models/suzanne.obj"));
        }
    }

    dg_mesh_destroy(cube);
    dg_mesh_destroy(unit_plane);
    dg_context_destroy(ctx);
    return dgt_end();
}
