/* Projective texture lighting against the analytic projection.
 *
 * Every expectation comes from a small ray caster in this file: a ray from
 * the camera through a pixel hits one of the scene's rectangles (plane
 * meshes under their model matrices); the projector's slide coordinates of
 * that world point follow from the projector's own frame built here by hand
 * (forward, right, up; u = 1/2 + 1/2 x/(q tan_x), v = 1/2 + 1/2 y/(q tan_y),
 * q = depth along the axis). Nothing here uses the library's projector
 * matrices except the check of dg_projector_texture_matrix itself.
 *
 * Region checks ("+-1 px"): a pixel is classified only when the points seen
 * through its centre and through the eight points 1 px away (x and y
 * offsets of -1, 0, +1) agree: all inside the projector's frustum -> the
 * pixel must be lit; all outside (or behind the projector) -> it must be
 * exactly unlit. So the lit region's edges, corners included, land within
 * 1 px (1.5 px on diagonals) of the analytic ones, and nothing is lit
 * behind the projector or outside its frustum. The ES 1.1 fallback path
 * (bordered 2D slide) fades over half a slide texel either side of the
 * frustum edge; the region tests use 64-texel slides so that a texel
 * covers at most ~2 px and the same +-1 px rule holds there. */
#include "dgtest.h"

#include "effects/projector_internal.h"

#include <stdio.h>
#include <string.h>

#define W 128
#define H 128
#define MAX_RECTS 4

typedef struct cam {
    dg_vec3 eye, f, r, u;
    float tan_y, aspect;
} cam;

typedef struct rect {
    dg_mat4 model, inverse;
    float half;
} rect;

typedef struct scene {
    cam c;
    rect rects[MAX_RECTS];
    int count;
} scene;

typedef struct pjr {
    dg_vec3 pos, f, r, u;
    float tan_x, tan_y;
} pjr;

static dg_vec3 norm(dg_vec3 v) {
    float l = sqrtf(v.x * v.x + v.y * v.y + v.z * v.z);
    return dg_v3(v.x / l, v.y / l, v.z / l);
}
static dg_vec3 cross(dg_vec3 a, dg_vec3 b) {
    return dg_v3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
static float dot(dg_vec3 a, dg_vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static dg_vec3 add(dg_vec3 a, dg_vec3 b) { return dg_v3(a.x + b.x, a.y + b.y, a.z + b.z); }
static dg_vec3 sub(dg_vec3 a, dg_vec3 b) { return dg_v3(a.x - b.x, a.y - b.y, a.z - b.z); }
static dg_vec3 scl(dg_vec3 a, float s) { return dg_v3(a.x * s, a.y * s, a.z * s); }

/* A frame looking from eye to target (gluLookAt's convention). */
static void frame(dg_vec3 eye, dg_vec3 target, dg_vec3 up, dg_vec3 *f, dg_vec3 *r, dg_vec3 *u) {
    *f = norm(sub(target, eye));
    *r = norm(cross(*f, up));
    *u = cross(*r, *f);
}

static void set_camera(dg_context *ctx, scene *s, dg_vec3 eye, dg_vec3 target, dg_vec3 up, float fovy) {
    s->c.eye = eye;
    frame(eye, target, up, &s->c.f, &s->c.r, &s->c.u);
    s->c.tan_y = tanf(fovy * 0.5f * DG_PI / 180.0f);
    s->c.aspect = (float)W / H;
    DGT_CHECK_OK(dg_set_camera_look_at(ctx, eye, target, up, fovy, s->c.aspect, 0.5f, 30.0f));
}

static pjr pjr_make(const dg_projector_desc *d) {
    pjr p;
    p.pos = d->position;
    frame(d->position, d->target, d->up, &p.f, &p.r, &p.u);
    p.tan_y = tanf(d->fovy_deg * 0.5f * DG_PI / 180.0f);
    p.tan_x = p.tan_y * d->aspect;
    return p;
}

/* Slide coordinates and depth of world point x; true when inside the
 * frustum in front of the projector. */
static bool pjr_uv(const pjr *p, dg_vec3 x, float *u, float *v, float *q) {
    dg_vec3 e = sub(x, p->pos);
    float d = dot(e, p->f);
    *q = d;
    if (!(d > 0)) {
        *u = *v = -1;
        return false;
    }
    *u = 0.5f + 0.5f * dot(e, p->r) / (d * p->tan_x);
    *v = 0.5f + 0.5f * dot(e, p->u) / (d * p->tan_y);
    return *u >= 0 && *u <= 1 && *v >= 0 && *v <= 1;
}

static void add_rect(scene *s, dg_mat4 model, float size) {
    rect *r = &s->rects[s->count++];
    r->model = model;
    DGT_CHECK(dg_mat4_inverse(model, &r->inverse));
    r->half = 0.5f * size;
}

/* The world point seen through (x, y) (pixels, y from the top). */
static int cast(const scene *s, float x, float y, dg_vec3 *hit) {
    float nx = (x / W) * 2 - 1, ny = 1 - (y / H) * 2;
    dg_vec3 d = norm(add(s->c.f, add(scl(s->c.r, nx * s->c.tan_y * s->c.aspect), scl(s->c.u, ny * s->c.tan_y))));
    int best = -1;
    float best_t = 1e30f;
    for (int i = 0; i < s->count; ++i) {
        const rect *r = &s->rects[i];
        dg_vec4 o4 = dg_mat4_mul_vec4(r->inverse, dg_v4(s->c.eye.x, s->c.eye.y, s->c.eye.z, 1));
        dg_vec4 d4 = dg_mat4_mul_vec4(r->inverse, dg_v4(d.x, d.y, d.z, 0));
        if (fabsf(d4.y) < 1e-9f) continue;
        float t = -o4.y / d4.y;
        if (t <= 0 || t >= best_t) continue;
        float px = o4.x + t * d4.x, pz = o4.z + t * d4.z;
        if (fabsf(px) > r->half || fabsf(pz) > r->half) continue;
        best = i;
        best_t = t;
    }
    if (best >= 0) *hit = add(s->c.eye, scl(d, best_t));
    return best;
}

/* 1 lit, 0 unlit, -1 undecided (near an edge of the frustum or a rectangle). */
static int classify(const scene *s, const pjr *p, int px, int py) {
    int inside = 0, outside = 0, which = -2;
    for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
            dg_vec3 x;
            int w = cast(s, px + 0.5f + dx, py + 0.5f + dy, &x);
            if (w < 0 || (which != -2 && w != which)) return -1;
            which = w;
            float u, v, q;
            if (pjr_uv(p, x, &u, &v, &q)) ++inside;
            else ++outside;
        }
    return inside == 9 ? 1 : outside == 9 ? 0 : -1;
}

static float maxc(const float c[4]) { return fmaxf(c[0], fmaxf(c[1], c[2])); }

/* Check the lit region: lit pixels must exceed the unlit colour by `gain`
 * in their brightest channel, unlit ones must equal `base` within 2/255.
 * Returns the number of pixels classified lit. */
static int check_region(const dg_image *img, const scene *s, const pjr *p, const float base[3], float gain,
                        const char *what) {
    int lit = 0, dark = 0, bad = 0;
    for (int py = 0; py < H; ++py)
        for (int px = 0; px < W; ++px) {
            int c = classify(s, p, px, py);
            if (c < 0) continue;
            float rgba[4];
            dgt_pixel(img, px, py, rgba);
            bool ok;
            if (c == 1) {
                ok = maxc(rgba) >= fmaxf(base[0], fmaxf(base[1], base[2])) + gain;
                ++lit;
            } else {
                ok = fabsf(rgba[0] - base[0]) <= 2.0f / 255 && fabsf(rgba[1] - base[1]) <= 2.0f / 255 &&
                     fabsf(rgba[2] - base[2]) <= 2.0f / 255;
                ++dark;
            }
            if (!ok && bad++ < 5)
                fprintf(stderr, "  %s: pixel %d,%d should be %s, is %.3f %.3f %.3f\n", what, px, py,
                        c ? "lit" : "unlit", rgba[0], rgba[1], rgba[2]);
        }
    DGT_CHECK_MSG(bad == 0, "%s: %d of %d lit / %d unlit pixels wrong", what, bad, lit, dark);
    DGT_CHECK_MSG(dark > 200, "%s: only %d unlit pixels classified", what, dark);
    return lit;
}

/* Pixel nearest to the projection of world point x. */
static void to_pixel(const scene *s, dg_vec3 x, int *px, int *py) {
    dg_vec3 e = sub(x, s->c.eye);
    float z = dot(e, s->c.f);
    float nx = dot(e, s->c.r) / (z * s->c.tan_y * s->c.aspect), ny = dot(e, s->c.u) / (z * s->c.tan_y);
    *px = (int)floorf((nx + 1) * 0.5f * W);
    *py = (int)floorf((1 - ny) * 0.5f * H);
}

/* World point on rectangle 0 (assumed the plane y = y0 of the world) that
 * the projector sees at slide position (u, v). */
static dg_vec3 floor_point(const pjr *p, float u, float v, float y0) {
    dg_vec3 d = add(p->f, add(scl(p->r, (2 * u - 1) * p->tan_x), scl(p->u, (2 * v - 1) * p->tan_y)));
    float t = (y0 - p->pos.y) / d.y;
    return add(p->pos, scl(d, t));
}

static dg_mesh *make_plane(dg_context *ctx, float size) {
    dg_mesh_data md;
    DGT_CHECK_OK(dg_mesh_data_plane(size, 4, 1.0f, &md));
    dg_mesh *m = NULL;
    DGT_CHECK_OK(dg_mesh_create(ctx, &md, &m));
    dg_mesh_data_free(&md);
    return m;
}

/* Quadrant colours of the slides, in slide coordinates (v = 0 bottom). */
static const uint8_t k_quad[4][3] = {
    {255, 0, 0},     /* u < 1/2, v < 1/2 */
    {0, 255, 0},     /* u > 1/2, v < 1/2 */
    {0, 0, 255},     /* u < 1/2, v > 1/2 */
    {255, 255, 255}, /* u > 1/2, v > 1/2 */
};
static const uint8_t k_colors[4][3] = {
    {204, 102, 51},
    {51, 230, 128},
    {128, 128, 255},
    {255, 255, 255},
};

/* GL-order pixels (rows bottom to top) with four quadrants. */
static dg_texture *quadrant_slide(dg_context *ctx, int size, const uint8_t q[4][3]) {
    uint8_t *px = malloc((size_t)size * size * 4);
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            int k = (x >= size / 2 ? 1 : 0) + (y >= size / 2 ? 2 : 0);
            uint8_t *o = px + ((size_t)y * size + x) * 4;
            o[0] = q[k][0];
            o[1] = q[k][1];
            o[2] = q[k][2];
            o[3] = 255;
        }
    dg_texture_desc td;
    memset(&td, 0, sizeof td);
    td.width = td.height = size;
    td.wrap = DG_WRAP_REPEAT; /* the projector must clamp whatever the wrap */
    td.data[0] = px;
    dg_texture *t = NULL;
    DGT_CHECK_OK(dg_texture_create(ctx, &td, &t));
    free(px);
    return t;
}

static dg_draw_desc plain_draw(const dg_mesh *mesh, const dg_material *m, dg_mat4 model, const dg_projector *p) {
    dg_draw_desc d;
    memset(&d, 0, sizeof d);
    d.mesh = mesh;
    d.material = m;
    d.model = model;
    d.projector = p;
    return d;
}

static dg_projector_desc base_desc(dg_texture *slide) {
    dg_projector_desc pd;
    memset(&pd, 0, sizeof pd);
    pd.position = dg_v3(-1.2f, 3.0f, 1.0f);
    pd.target = dg_v3(0.3f, 0.0f, -0.3f);
    pd.up = dg_v3(0, 1, 0);
    pd.fovy_deg = 30.0f;
    pd.aspect = 1.3f;
    pd.slide = slide;
    return pd;
}

/* ---- 1. corners and frustum on a floor ---------------------------------- */
static void test_corners(dg_context *ctx, dg_mesh *floor_mesh, const char *tag) {
    scene s;
    memset(&s, 0, sizeof s);
    set_camera(ctx, &s, dg_v3(0, 5, 0), dg_v3(0, 0, 0), dg_v3(0, 0, -1), 60.0f);
    add_rect(&s, dg_mat4_identity(), 8.0f);

    /* The slide comes from a PNG (rows top to bottom): its top-left quadrant
     * must land at slide (u < 1/2, v > 1/2). */
    dg_image img;
    DGT_CHECK_OK(dg_image_alloc(64, 64, 4, &img));
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) {
            int k = (x >= 32 ? 1 : 0) + (y < 32 ? 2 : 0); /* image top = v > 1/2 */
            uint8_t *o = dg_image_at(&img, x, y);
            o[0] = k_quad[k][0];
            o[1] = k_quad[k][1];
            o[2] = k_quad[k][2];
            o[3] = 255;
        }
    char path[4096];
    snprintf(path, sizeof path, "%s/projector_slide_%s.png", dgt_out_dir(), tag);
    DGT_CHECK_OK(dg_image_save_png(&img, path));
    dg_image_free(&img);

    dg_texture *tmp = quadrant_slide(ctx, 4, k_colors); /* replaced by the loaded slide below */
    dg_projector_desc pd = base_desc(tmp);
    dg_projector *proj = NULL;
    DGT_CHECK_OK(dg_projector_create(ctx, &pd, &proj));
    DGT_CHECK_OK(dg_projector_load_slide(proj, path));
    dg_texture_destroy(tmp); /* the projector now holds its own slide */
    pjr p = pjr_make(&pd);

    dg_material white = dg_material_default();
    white.diffuse = dg_v4(1, 1, 1, 1);
    dg_draw_desc d = plain_draw(floor_mesh, &white, dg_mat4_identity(), proj);
    d.unlit = true;
    dg_clear(ctx, 0, 0, 0, 1);
    DGT_CHECK_OK(dg_draw(ctx, &d));
    dg_image out = dgt_read(ctx);
    char name[64];
    snprintf(name, sizeof name, "projector_corners_%s", tag);
    dgt_save(&out, name);
    const float black[3] = {0, 0, 0};
    int lit = check_region(&out, &s, &p, black, 0.3f, name);
    DGT_CHECK_MSG(lit > 800, "%s: only %d lit pixels", name, lit);

    /* Each corner: 3 px into the slide along its diagonal shows the
     * quadrant of that corner (orientation of u and v). */
    for (int k = 0; k < 4; ++k) {
        float cu = (k & 1) ? 1.0f : 0.0f, cv = (k & 2) ? 1.0f : 0.0f;
        int x0, y0, xi, yi;
        to_pixel(&s, floor_point(&p, cu, cv, 0), &x0, &y0);
        to_pixel(&s, floor_point(&p, 0.5f * cu + 0.25f, 0.5f * cv + 0.25f, 0), &xi, &yi);
        float len = sqrtf((float)((xi - x0) * (xi - x0) + (yi - y0) * (yi - y0)));
        int sx = x0 + (int)lrintf(3.0f * (xi - x0) / len), sy = y0 + (int)lrintf(3.0f * (yi - y0) / len);
        float c[4];
        dgt_pixel(&out, sx, sy, c);
        bool ok = true;
        for (int ch = 0; ch < 3; ++ch) ok = ok && fabsf(c[ch] - k_quad[k][ch] / 255.0f) < 0.1f;
        DGT_CHECK_MSG(ok, "%s: corner %d (u %g v %g) at %d,%d: %.2f %.2f %.2f, expected %d %d %d", name, k, cu, cv, sx,
                      sy, c[0], c[1], c[2], k_quad[k][0], k_quad[k][1], k_quad[k][2]);
    }
    dg_image_free(&out);

    /* The public texture matrix gives the same (u, v) as the analytic frame. */
    dg_mat4 model = dg_mat4_mul(dg_mat4_translate(dg_v3(0.2f, 0.1f, -0.3f)), dg_mat4_rotate(dg_v3(0, 1, 0), 0.4f));
    dg_mat4 tm;
    DGT_CHECK_OK(dg_projector_texture_matrix(proj, model, &tm));
    for (int i = 0; i < 5; ++i) {
        dg_vec3 o = dg_v3(-0.8f + 0.4f * i, 0.05f * i, 0.3f - 0.2f * i);
        dg_vec4 st = dg_mat4_mul_vec4(tm, dg_v4(o.x, o.y, o.z, 1));
        dg_vec4 w4 = dg_mat4_mul_vec4(model, dg_v4(o.x, o.y, o.z, 1));
        float u, v, q;
        pjr_uv(&p, dg_v3(w4.x, w4.y, w4.z), &u, &v, &q);
        DGT_CHECK_NEAR(st.x / st.w, u, 1e-4);
        DGT_CHECK_NEAR(st.y / st.w, v, 1e-4);
        DGT_CHECK_NEAR(st.w, q, 1e-4);
    }
    dg_projector_destroy(proj);
}

/* ---- 2. nothing behind the projector ------------------------------------ */
static void test_behind(dg_context *ctx, dg_mesh *floor_mesh, dg_mesh *small, bool add_mode, const char *tag) {
    scene s;
    memset(&s, 0, sizeof s);
    set_camera(ctx, &s, dg_v3(-1, 6, 0), dg_v3(-1, 0, 0), dg_v3(0, 0, -1), 70.0f);
    /* A ceiling tile at y = 2.5 faces down (rotated about x by pi), the
     * floor at y = 0. The projector at height 1 looks up at 45 degrees
     * towards -x: it lights the tile; its mirrored frustum would reach the
     * floor around x = 0. */
    dg_mat4 tile = dg_mat4_mul(dg_mat4_translate(dg_v3(-2.5f, 2.5f, 0)), dg_mat4_rotate(dg_v3(1, 0, 0), DG_PI));
    add_rect(&s, tile, 1.8f);
    add_rect(&s, dg_mat4_identity(), 8.0f);
    dg_texture *slide = quadrant_slide(ctx, 64, k_quad);
    dg_projector_desc pd;
    memset(&pd, 0, sizeof pd);
    pd.position = dg_v3(-1, 1, 0);
    pd.target = dg_v3(-3, 3, 0);
    pd.up = dg_v3(0, 0, -1);
    pd.fovy_deg = 40.0f;
    pd.aspect = 1.0f;
    pd.slide = slide;
    pd.mode = add_mode ? DG_PROJECTOR_ADD : DG_PROJECTOR_MODULATE;
    pd.intensity = add_mode ? 0.7f : 1.0f;
    dg_projector *proj = NULL;
    DGT_CHECK_OK(dg_projector_create(ctx, &pd, &proj));
    pjr p = pjr_make(&pd);

    dg_material grey = dg_material_default();
    float g = add_mode ? 0.2f : 1.0f;
    grey.diffuse = dg_v4(g, g, g, 1);
    dg_clear(ctx, 0, 0, 0, 1);
    dg_draw_desc d = plain_draw(floor_mesh, &grey, dg_mat4_identity(), proj);
    d.unlit = true;
    DGT_CHECK_OK(dg_draw(ctx, &d));
    d.mesh = small;
    d.model = tile;
    DGT_CHECK_OK(dg_draw(ctx, &d));
    dg_image out = dgt_read(ctx);
    char name[64];
    snprintf(name, sizeof name, "projector_behind_%s_%s", add_mode ? "add" : "modulate", tag);
    dgt_save(&out, name);
    const float base_add[3] = {0.2f, 0.2f, 0.2f}, base_mod[3] = {0, 0, 0};
    int lit = check_region(&out, &s, &p, add_mode ? base_add : base_mod, add_mode ? 0.3f : 0.3f, name);
    DGT_CHECK_MSG(lit > 150, "%s: only %d lit pixels on the tile in front", name, lit);
    /* The point where a back projection would be brightest is dark. */
    dg_vec3 mirror = dg_v3(-1 + 1.0f, 0, 0);
    int mx, my;
    to_pixel(&s, mirror, &mx, &my);
    float c[4];
    dgt_pixel(&out, mx, my, c);
    DGT_CHECK_MSG(maxc(c) <= (add_mode ? 0.2f : 0.0f) + 2.0f / 255, "%s: back projection at %d,%d: %.3f", name, mx, my,
                  maxc(c));
    dg_image_free(&out);
    dg_projector_destroy(proj);
    dg_texture_destroy(slide);
}

/* ---- 3. modulate / add colours ------------------------------------------ */
typedef struct color_case {
    const char *name;
    dg_projector_mode mode;
    dg_vec3 color;
    float intensity;
    bool attenuation;
    bool fog;
    bool base_texture;
    bool bump; /* a flat bump map (constant height): must change nothing */
    bool envmap; /* a uniform cube map E at strength 0.4: (1 - 0.4) c + 0.4 E */
} color_case;

static void test_colors(dg_context *ctx, dg_mesh *floor_mesh, const color_case *cc, const char *tag) {
    scene s;
    memset(&s, 0, sizeof s);
    set_camera(ctx, &s, dg_v3(0, 5, 0), dg_v3(0, 0, 0), dg_v3(0, 0, -1), 60.0f);
    add_rect(&s, dg_mat4_identity(), 8.0f);
    dg_texture *slide = quadrant_slide(ctx, 32, k_colors);
    dg_projector_desc pd = base_desc(slide);
    pd.mode = cc->mode;
    pd.color = cc->color;
    pd.intensity = cc->intensity;
    pd.attenuation = cc->attenuation;
    pd.constant_attenuation = 0.5f;
    pd.linear_attenuation = 0.3f;
    pd.quadratic_attenuation = 0.1f;
    dg_projector *proj = NULL;
    DGT_CHECK_OK(dg_projector_create(ctx, &pd, &proj));
    pjr p = pjr_make(&pd);

    /* Directional light on a flat floor: the same colour per vertex and
     * per pixel, Cl = La*Kd + Ld*Kd*(N.L). */
    dg_light light;
    memset(&light, 0, sizeof light);
    light.direction = dg_v3(0.3f, -1.0f, 0.2f);
    light.ambient = dg_v3(0.2f, 0.2f, 0.2f);
    light.color = dg_v3(0.6f, 0.6f, 0.6f);
    DGT_CHECK_OK(dg_set_light(ctx, &light));
    dg_material m = dg_material_default();
    m.diffuse = dg_v4(0.9f, 0.7f, 0.5f, 1);
    dg_texture *base = NULL;
    const float base_rgb[3] = {128 / 255.0f, 1.0f, 191 / 255.0f};
    if (cc->base_texture) {
        uint8_t px[16 * 4];
        for (int i = 0; i < 16; ++i) {
            px[i * 4 + 0] = 128;
            px[i * 4 + 1] = 255;
            px[i * 4 + 2] = 191;
            px[i * 4 + 3] = 255;
        }
        dg_texture_desc td;
        memset(&td, 0, sizeof td);
        td.width = td.height = 4;
        td.data[0] = px;
        DGT_CHECK_OK(dg_texture_create(ctx, &td, &base));
        m.texture = base;
    }
    dg_fog fog;
    memset(&fog, 0, sizeof fog);
    fog.mode = DG_FOG_LINEAR;
    fog.color = dg_v3(0.3f, 0.5f, 0.9f);
    fog.start = 2.0f;
    fog.end = 12.0f;
    if (cc->fog) DGT_CHECK_OK(dg_set_fog(ctx, &fog));
    dg_bumpmap *bump = NULL;
    if (cc->bump) {
        dg_image flat;
        DGT_CHECK_OK(dg_image_alloc(8, 8, 1, &flat));
        memset(flat.pixels, 128, 64);
        dg_bumpmap_desc bd;
        memset(&bd, 0, sizeof bd);
        bd.height_map = &flat;
        DGT_CHECK_OK(dg_bumpmap_create(ctx, &bd, &bump));
        dg_image_free(&flat);
    }
    dg_envmap *env = NULL;
    const float env_rgb[3] = {51 / 255.0f, 77 / 255.0f, 26 / 255.0f}, env_s = 0.4f;
    if (cc->envmap) {
        dg_image faces[6];
        for (int i = 0; i < 6; ++i) {
            DGT_CHECK_OK(dg_image_alloc(4, 4, 4, &faces[i]));
            for (int t = 0; t < 16; ++t) {
                faces[i].pixels[t * 4 + 0] = 51;
                faces[i].pixels[t * 4 + 1] = 77;
                faces[i].pixels[t * 4 + 2] = 26;
                faces[i].pixels[t * 4 + 3] = 255;
            }
        }
        dg_envmap_desc ed;
        memset(&ed, 0, sizeof ed);
        ed.kind = DG_ENVMAP_CUBE;
        ed.faces = faces;
        ed.strength = env_s;
        DGT_CHECK_OK(dg_envmap_create(ctx, &ed, &env));
        for (int i = 0; i < 6; ++i) dg_image_free(&faces[i]);
    }
    dg_clear(ctx, 0, 0, 0, 1);
    dg_draw_desc d = plain_draw(floor_mesh, &m, dg_mat4_identity(), proj);
    d.bump = bump;
    d.envmap = env;
    DGT_CHECK_OK(dg_draw(ctx, &d));
    dg_image out = dgt_read(ctx);
    char name[96];
    snprintf(name, sizeof name, "projector_%s_%s", cc->name, tag);
    dgt_save(&out, name);

    dg_vec3 l = norm(scl(light.direction, -1));
    float ndl = fmaxf(l.y, 0);
    float lit[3] = {0.2f * 0.9f + 0.6f * 0.9f * ndl, 0.2f * 0.7f + 0.6f * 0.7f * ndl, 0.2f * 0.5f + 0.6f * 0.5f * ndl};
    const float tint[3] = {cc->color.x * cc->intensity, cc->color.y * cc->intensity, cc->color.z * cc->intensity};
    float f = dg_fog_factor(&fog, 5.0f); /* the floor is at depth 5 everywhere */
    /* Tolerance 4/255: 8-bit slide and base texels are exact inside
     * quadrants; the ES 1.1 copy holds tint/scale in 8 bits (scale up to
     * 4: +-2/255), the attenuation ramp 8 bits and linear interpolation
     * (+-1/255), fog and lighting +-1/255. ES 1.1 bump mapping lights
     * through DOT3 with the light vector in an 8-bit vertex colour and
     * clamps per stage: 6/255 there. */
    const float tol = (cc->bump && dg_context_backend(ctx) == DG_BACKEND_FIXED ? 6.0f : 4.0f) / 255;
    int checked = 0;
    for (int k = 0; k < 4; ++k)
        for (int j = 0; j < 2; ++j) {
            /* Two points per quadrant, well inside it. */
            float u = ((k & 1) ? 0.62f : 0.12f) + 0.22f * j, v = ((k & 2) ? 0.6f : 0.14f) + 0.2f * j;
            int px, py;
            to_pixel(&s, floor_point(&p, u, v, 0), &px, &py);
            dg_vec3 x;
            DGT_CHECK(cast(&s, px + 0.5f, py + 0.5f, &x) == 0);
            float pu, pv, q;
            DGT_CHECK(pjr_uv(&p, x, &pu, &pv, &q));
            float att = 1;
            if (cc->attenuation) att = fminf(1.0f, 1.0f / (0.5f + 0.3f * q + 0.1f * q * q));
            float c[4];
            dgt_pixel(&out, px, py, c);
            bool ok = true;
            float e[3];
            for (int ch = 0; ch < 3; ++ch) {
                float surface = fminf(lit[ch], 1.0f) * (cc->base_texture ? base_rgb[ch] : 1.0f);
                if (cc->envmap) surface = (1 - env_s) * surface + env_s * env_rgb[ch];
                float light_ = tint[ch] * k_colors[k][ch] / 255.0f * att;
                float col = cc->mode == DG_PROJECTOR_ADD ? surface + light_ : surface * light_;
                col = fminf(col, 1.0f);
                if (cc->fog) col = f * col + (1 - f) * (ch == 0 ? fog.color.x : ch == 1 ? fog.color.y : fog.color.z);
                e[ch] = col;
                ok = ok && fabsf(c[ch] - col) <= tol;
            }
            DGT_CHECK_MSG(ok, "%s: pixel %d,%d (u %.2f v %.2f d %.2f) is %.4f %.4f %.4f, expected %.4f %.4f %.4f", name,
                          px, py, pu, pv, q, c[0], c[1], c[2], e[0], e[1], e[2]);
            ++checked;
        }
    DGT_CHECK(checked == 8);
    /* Outside the frustum: the plain surface (add) or black (modulate). */
    {
        int px = 4, py = H - 5;
        dg_vec3 x;
        float u, v, q;
        DGT_CHECK(cast(&s, px + 0.5f, py + 0.5f, &x) == 0 && !pjr_uv(&p, x, &u, &v, &q));
        float c[4];
        dgt_pixel(&out, px, py, c);
        for (int ch = 0; ch < 3; ++ch) {
            float surface = fminf(lit[ch], 1.0f) * (cc->base_texture ? base_rgb[ch] : 1.0f);
            if (cc->envmap) surface = (1 - env_s) * surface + env_s * env_rgb[ch];
            float col = cc->mode == DG_PROJECTOR_ADD ? surface : 0.0f;
            if (cc->fog) col = f * col + (1 - f) * (ch == 0 ? fog.color.x : ch == 1 ? fog.color.y : fog.color.z);
            DGT_CHECK_MSG(fabsf(c[ch] - col) <= tol, "%s: outside pixel channel %d is %.4f, expected %.4f", name, ch,
                          c[ch], col);
        }
    }
    dg_image_free(&out);
    dg_set_fog(ctx, NULL);
    dg_set_light(ctx, NULL);
    dg_texture_destroy(base);
    dg_bumpmap_destroy(bump);
    dg_envmap_destroy(env);
    dg_projector_destroy(proj);
    dg_texture_destroy(slide);
}

/* ---- 4. motion: object and projector ------------------------------------ */
static void test_motion(dg_context *ctx, dg_mesh *tile_mesh, const char *tag) {
    scene s;
    memset(&s, 0, sizeof s);
    set_camera(ctx, &s, dg_v3(0.5f, 6, 2), dg_v3(0, 0, 0), dg_v3(0, 1, 0), 50.0f);
    dg_texture *slide = quadrant_slide(ctx, 64, k_quad);
    dg_projector_desc pd = base_desc(slide);
    pd.position = dg_v3(0, 4, 0.5f);
    pd.target = dg_v3(0, 0, 0);
    pd.fovy_deg = 30.0f;
    pd.aspect = 1.0f;
    dg_projector *proj = NULL;
    DGT_CHECK_OK(dg_projector_create(ctx, &pd, &proj));
    dg_material white = dg_material_default();
    white.diffuse = dg_v4(1, 1, 1, 1);
    const float black[3] = {0, 0, 0};
    for (int frame = 0; frame < 3; ++frame) {
        /* Two tiles per frame, each with its own model matrix: both move and
         * tilt from frame to frame; at frame 2 the projector moves too. */
        float t = 0.7f * frame;
        dg_mat4 a = dg_mat4_mul(dg_mat4_translate(dg_v3(-1.3f + 0.3f * t, 0.2f * t, -0.2f)),
                                dg_mat4_rotate(dg_v3(0, 0, 1), 0.25f + 0.2f * t));
        dg_mat4 b = dg_mat4_mul(dg_mat4_translate(dg_v3(1.2f, -0.3f * t, 0.4f - 0.3f * t)),
                                dg_mat4_rotate(dg_v3(1, 0, 0.3f), -0.3f + 0.25f * t));
        if (frame == 2) {
            pd.position = dg_v3(0.6f, 3.5f, 1.2f);
            pd.target = dg_v3(-0.3f, 0, -0.2f);
            DGT_CHECK_OK(dg_projector_set_pose(proj, pd.position, pd.target, pd.up));
        }
        s.count = 0;
        add_rect(&s, a, 2.2f);
        add_rect(&s, b, 2.2f);
        pjr p = pjr_make(&pd);
        dg_clear(ctx, 0, 0, 0, 1);
        dg_draw_desc d = plain_draw(tile_mesh, &white, a, proj);
        d.unlit = true;
        DGT_CHECK_OK(dg_draw(ctx, &d));
        d.model = b;
        DGT_CHECK_OK(dg_draw(ctx, &d));
        dg_image out = dgt_read(ctx);
        char name[64];
        snprintf(name, sizeof name, "projector_motion%d_%s", frame, tag);
        dgt_save(&out, name);
        int lit = check_region(&out, &s, &p, black, 0.3f, name);
        DGT_CHECK_MSG(lit > 500, "%s: only %d lit pixels", name, lit);
        dg_image_free(&out);
    }
    dg_projector_destroy(proj);
    dg_texture_destroy(slide);
}

/* ---- 5. a changed slide after refresh ----------------------------------- */
static void test_refresh(dg_context *ctx, dg_mesh *floor_mesh) {
    scene s;
    memset(&s, 0, sizeof s);
    set_camera(ctx, &s, dg_v3(0, 5, 0), dg_v3(0, 0, 0), dg_v3(0, 0, -1), 60.0f);
    dg_texture *slide = quadrant_slide(ctx, 8, k_quad);
    dg_projector_desc pd = base_desc(slide);
    dg_projector *proj = NULL;
    DGT_CHECK_OK(dg_projector_create(ctx, &pd, &proj));
    uint8_t grey[8 * 8 * 4];
    memset(grey, 100, sizeof grey);
    DGT_CHECK_OK(dg_texture_update(slide, 0, grey));
    DGT_CHECK_OK(dg_projector_refresh_slide(proj));
    dg_material white = dg_material_default();
    white.diffuse = dg_v4(1, 1, 1, 1);
    dg_draw_desc d = plain_draw(floor_mesh, &white, dg_mat4_identity(), proj);
    d.unlit = true;
    dg_clear(ctx, 0, 0, 0, 1);
    DGT_CHECK_OK(dg_draw(ctx, &d));
    dg_image out = dgt_read(ctx);
    pjr p = pjr_make(&pd);
    int px, py;
    to_pixel(&s, floor_point(&p, 0.3f, 0.3f, 0), &px, &py);
    float c[4];
    dgt_pixel(&out, px, py, c);
    DGT_CHECK_NEAR(c[0], 100 / 255.0, 2.0 / 255);
    DGT_CHECK_NEAR(c[1], 100 / 255.0, 2.0 / 255);
    dg_image_free(&out);
    dg_projector_destroy(proj);
    dg_texture_destroy(slide);
}

/* ---- 6. bad parameters -------------------------------------------------- */
static void test_errors(dg_context *ctx, dg_mesh *floor_mesh) {
    dg_texture *slide = quadrant_slide(ctx, 8, k_quad);
    dg_projector_desc good = base_desc(slide);
    dg_projector *p = NULL, *q = NULL;
    DGT_CHECK_ERR(dg_projector_create(NULL, &good, &p), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_projector_create(ctx, NULL, &p), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_projector_create(ctx, &good, NULL), DG_ERR_INVALID_ARGUMENT);
    const float fovs[] = {0.0f, -10.0f, 180.0f, 200.0f, NAN, INFINITY};
    for (int i = 0; i < 6; ++i) {
        dg_projector_desc d = good;
        d.fovy_deg = fovs[i];
        DGT_CHECK_ERR(dg_projector_create(ctx, &d, &p), DG_ERR_INVALID_ARGUMENT);
        DGT_CHECK(p == NULL);
    }
    const float aspects[] = {0.0f, -1.0f, NAN};
    for (int i = 0; i < 3; ++i) {
        dg_projector_desc d = good;
        d.aspect = aspects[i];
        DGT_CHECK_ERR(dg_projector_create(ctx, &d, &p), DG_ERR_INVALID_ARGUMENT);
    }
    dg_projector_desc d = good;
    d.target = d.position;
    DGT_CHECK_ERR(dg_projector_create(ctx, &d, &p), DG_ERR_INVALID_ARGUMENT);
    d = good;
    d.up = sub(good.target, good.position); /* up along the axis */
    DGT_CHECK_ERR(dg_projector_create(ctx, &d, &p), DG_ERR_INVALID_ARGUMENT);
    d = good;
    d.position.y = NAN;
    DGT_CHECK_ERR(dg_projector_create(ctx, &d, &p), DG_ERR_INVALID_ARGUMENT);
    d = good;
    d.slide = NULL;
    DGT_CHECK_ERR(dg_projector_create(ctx, &d, &p), DG_ERR_INVALID_ARGUMENT);
    d = good;
    d.intensity = -1;
    DGT_CHECK_ERR(dg_projector_create(ctx, &d, &p), DG_ERR_INVALID_ARGUMENT);
    d.intensity = 5;
    DGT_CHECK_ERR(dg_projector_create(ctx, &d, &p), DG_ERR_INVALID_ARGUMENT);
    d = good;
    d.color = dg_v3(1.5f, 0, 0);
    DGT_CHECK_ERR(dg_projector_create(ctx, &d, &p), DG_ERR_INVALID_ARGUMENT);
    d = good;
    d.attenuation = true;
    d.linear_attenuation = -0.1f;
    DGT_CHECK_ERR(dg_projector_create(ctx, &d, &p), DG_ERR_INVALID_ARGUMENT);
    d = good;
    d.mode = (dg_projector_mode)7;
    DGT_CHECK_ERR(dg_projector_create(ctx, &d, &p), DG_ERR_INVALID_ARGUMENT);
    if (dg_context_caps(ctx)->cube_map) {
        dg_texture_desc td;
        memset(&td, 0, sizeof td);
        td.type = DG_TEXTURE_CUBE;
        td.width = td.height = 4;
        dg_texture *cube = NULL;
        DGT_CHECK_OK(dg_texture_create(ctx, &td, &cube));
        d = good;
        d.slide = cube;
        DGT_CHECK_ERR(dg_projector_create(ctx, &d, &p), DG_ERR_INVALID_ARGUMENT);
        dg_texture_destroy(cube);
    }

    /* Failed updates keep the projector as it was. */
    DGT_CHECK_OK(dg_projector_create(ctx, &good, &q));
    d = good;
    d.fovy_deg = 0;
    DGT_CHECK_ERR(dg_projector_update(q, &d), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_projector_update(NULL, &good), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_projector_update(q, NULL), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_projector_set_pose(q, good.position, good.position, good.up), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_projector_set_pose(q, dg_v3(NAN, 0, 0), good.target, good.up), DG_ERR_INVALID_ARGUMENT);
    dg_projector_desc now;
    DGT_CHECK_OK(dg_projector_get_desc(q, &now));
    DGT_CHECK(now.fovy_deg == good.fovy_deg && now.position.x == good.position.x && now.slide == slide);
    /* Update with NULL slide keeps the slide. */
    d = good;
    d.slide = NULL;
    d.fovy_deg = 30;
    DGT_CHECK_OK(dg_projector_update(q, &d));
    DGT_CHECK_OK(dg_projector_get_desc(q, &now));
    DGT_CHECK(now.slide == slide && now.fovy_deg == 30);
    DGT_CHECK_ERR(dg_projector_load_slide(q, NULL), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK(dg_projector_load_slide(q, "/nonexistent/slide.png") != DG_OK);
    char empty[4096];
    snprintf(empty, sizeof empty, "%s/projector_empty.png", dgt_out_dir());
    FILE *f = fopen(empty, "wb");
    if (f) fclose(f);
    DGT_CHECK(dg_projector_load_slide(q, empty) != DG_OK); /* zero-size file */
    DGT_CHECK_OK(dg_projector_get_desc(q, &now));
    DGT_CHECK(now.slide == slide);
    dg_mat4 nan_m = dg_mat4_identity(), tm;
    nan_m.m[5] = NAN;
    DGT_CHECK_ERR(dg_projector_texture_matrix(q, nan_m, &tm), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_projector_texture_matrix(q, dg_mat4_identity(), NULL), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_projector_texture_matrix(NULL, dg_mat4_identity(), &tm), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_projector_matrices(NULL, NULL, NULL), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_projector_refresh_slide(NULL), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_projector_get_desc(q, NULL), DG_ERR_INVALID_ARGUMENT);
    /* A draw with a NaN model matrix fails; the projector still draws after. */
    dg_material m = dg_material_default();
    dg_draw_desc dd = plain_draw(floor_mesh, &m, nan_m, q);
    DGT_CHECK_ERR(dg_draw(ctx, &dd), DG_ERR_INVALID_ARGUMENT);
    dd.model = dg_mat4_identity();
    DGT_CHECK_OK(dg_draw(ctx, &dd));
    dg_projector_destroy(q);
    dg_projector_destroy(NULL);
    dg_texture_destroy(slide);
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    dg_context *ctx = dgt_context(W, H);
    if (!ctx) return dgt_end();
    bool fixed = dg_context_backend(ctx) == DG_BACKEND_FIXED;
    dg_mesh *floor_mesh = make_plane(ctx, 8.0f), *tile = make_plane(ctx, 1.8f), *tile2 = make_plane(ctx, 2.2f);

    static const color_case cases[] = {
        {"modulate", DG_PROJECTOR_MODULATE, {1, 1, 1}, 1.0f, false, false, false, false, false},
        {"modulate_tint_x1.5", DG_PROJECTOR_MODULATE, {1.0f, 0.8f, 0.6f}, 1.5f, false, false, false, false, false},
        {"modulate_att", DG_PROJECTOR_MODULATE, {1, 1, 1}, 2.0f, true, false, false, false, false},
        {"add", DG_PROJECTOR_ADD, {0.5f, 0.4f, 0.3f}, 1.0f, false, false, false, false, false},
        {"add_x2.5", DG_PROJECTOR_ADD, {0.6f, 0.3f, 0.15f}, 2.5f, false, false, false, false, false},
        {"add_att", DG_PROJECTOR_ADD, {0.8f, 0.6f, 0.4f}, 1.0f, true, false, false, false, false},
        {"add_att_fog_tex", DG_PROJECTOR_ADD, {0.8f, 0.6f, 0.4f}, 1.0f, true, true, true, false, false},
        {"modulate_fog_tex", DG_PROJECTOR_MODULATE, {1, 1, 1}, 1.2f, false, true, true, false, false},
        {"add_fog", DG_PROJECTOR_ADD, {0.3f, 0.3f, 0.3f}, 1.0f, false, true, false, false, false},
        {"add_bump_fog_tex", DG_PROJECTOR_ADD, {0.3f, 0.3f, 0.3f}, 1.0f, false, true, true, true, false},
        {"modulate_att_bump_fog_tex", DG_PROJECTOR_MODULATE, {1, 1, 1}, 1.8f, true, true, true, true, false},
        {"add_att_bump", DG_PROJECTOR_ADD, {0.5f, 0.4f, 0.3f}, 1.0f, true, false, false, true, false},
        {"modulate_env", DG_PROJECTOR_MODULATE, {1, 1, 1}, 1.5f, false, false, false, false, true},
        {"add_env_bump_fog_tex", DG_PROJECTOR_ADD, {0.3f, 0.3f, 0.3f}, 1.0f, false, true, true, true, true},
        {"add_att_env_bump_fog_tex", DG_PROJECTOR_ADD, {0.3f, 0.3f, 0.3f}, 1.0f, true, true, true, true, true},
    };
    const int ncases = (int)(sizeof cases / sizeof cases[0]);
    /* ES 1.1 runs everything twice: the cube-map path, then the fallback
     * (bordered 2D copy plus q step) that contexts without cube maps use. */
    for (int pass = 0; pass < (fixed ? 2 : 1); ++pass) {
        dgi_projector_force_planar = pass == 1;
        const char *tag = pass == 1 ? "planar" : "main";
        test_corners(ctx, floor_mesh, tag);
        test_behind(ctx, floor_mesh, tile, false, tag);
        test_behind(ctx, floor_mesh, tile, true, tag);
        for (int i = 0; i < ncases; ++i) test_colors(ctx, floor_mesh, &cases[i], tag);
        test_motion(ctx, tile2, tag);
        test_refresh(ctx, floor_mesh);
    }
    dgi_projector_force_planar = false;
    test_errors(ctx, floor_mesh);

    dg_mesh_destroy(floor_mesh);
    dg_mesh_destroy(tile);
    dg_mesh_destroy(tile2);
    dg_context_destroy(ctx);
    return dgt_end();
}
