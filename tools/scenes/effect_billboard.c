/* Billboards: Suzanne with axial trees (alpha-tested foliage from a
 * texture atlas) and a fountain of screen-aligned sparks: "billboards"
 * (the bench scene, on lit_suzanne's camera) and "billboards_forest" (the
 * gallery's forest on a ground under fog); and
 * the bench scenes "billboards_10k" / "billboards_100k": Suzanne inside a
 * swirling cloud of 10,000 / 100,000 textured alpha-blended particles
 * carried by a curl-noise flow every frame and sorted back to front every
 * frame (smaller ones at 100,000, so the cloud covers the same area). The
 * sprites come from a dg_sprite_atlas: no bleeding between cells,
 * premultiplied alpha through blending and fog. */
#include "scene.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

enum { CELL_CONIFER = 0, CELL_ROUND_TREE, CELL_SMOKE, CELL_SPARK };
#define ATLAS_CELL 112

static void put(dg_image *img, int x, int y, int r, int g, int b, int a) {
    uint8_t *p = img->pixels + ((size_t)y * (size_t)img->width + (size_t)x) * 4;
    p[0] = (uint8_t)r;
    p[1] = (uint8_t)g;
    p[2] = (uint8_t)b;
    p[3] = (uint8_t)a;
}

/* Procedural atlas of four sprites (conifer, round tree, soft smoke puff,
 * spark) in a dg_sprite_atlas: each in its own slot with a gutter of its
 * edge texels and colours premultiplied, so no sprite shows a streak of
 * its neighbour and mipmapped trees keep no dark fringe. 112 texels a
 * sprite, sharp when a tree comes close; 128-texel slots (8-texel gutters,
 * clean down to 1/8 scale). */
static dg_result make_atlas(dg_context *ctx, dg_sprite_atlas **out) {
    dg_image cells[4];
    memset(cells, 0, sizeof cells);
    dg_result r = DG_OK;
    const int S = ATLAS_CELL;
    for (int cell = 0; cell < 4 && r == DG_OK; ++cell) {
        r = dg_image_alloc(S, S, 4, &cells[cell]);
        if (r != DG_OK) break;
        dg_image *img = &cells[cell];
        memset(img->pixels, 0, (size_t)S * S * 4);
        for (int y = 0; y < S; ++y)
            for (int x = 0; x < S; ++x) {
                float u = (x + 0.5f) / S, v = (y + 0.5f) / S; /* v from the top */
                float shade = 0.75f + 0.25f * sinf(17.0f * u + 11.0f * v) * cosf(23.0f * v);
                if (cell == CELL_CONIFER) {
                    bool trunk = fabsf(u - 0.5f) < 0.05f && v > 0.78f && v < 0.98f;
                    /* three stacked triangles */
                    bool leaf = false;
                    for (int k = 0; k < 3; ++k) {
                        float top = 0.04f + 0.22f * k, bottom = top + 0.36f;
                        if (v > top && v < bottom && fabsf(u - 0.5f) < 0.42f * (v - top) / (bottom - top) * (0.7f + 0.15f * k))
                            leaf = true;
                    }
                    if (leaf) put(img, x, y, (int)(30 * shade), (int)(110 * shade), (int)(45 * shade), 255);
                    else if (trunk) put(img, x, y, 90, 60, 30, 255);
                } else if (cell == CELL_ROUND_TREE) {
                    float du = u - 0.5f, dv = v - 0.38f;
                    bool crown = du * du + dv * dv < 0.33f * 0.33f;
                    bool trunk = fabsf(u - 0.5f) < 0.06f && v > 0.6f && v < 0.98f;
                    if (crown) put(img, x, y, (int)(70 * shade), (int)(140 * shade), (int)(40 * shade), 255);
                    else if (trunk) put(img, x, y, 100, 70, 40, 255);
                } else {
                    float du = (u - 0.5f) * 2, dv = (v - 0.5f) * 2, rr = du * du + dv * dv;
                    if (rr >= 0.96f) continue; /* transparent at the slot's edge */
                    float a = cell == CELL_SMOKE ? (1 - rr) * (1 - rr) : powf(1 - rr, 4.0f);
                    int A = (int)(255 * a + 0.5f);
                    if (cell == CELL_SMOKE) put(img, x, y, 255, 255, 255, A);
                    else put(img, x, y, 255, 204, 128, A); /* a warm glow (premultiplied by the atlas) */
                }
            }
    }
    dg_sprite_atlas_desc ad;
    memset(&ad, 0, sizeof ad);
    ad.cells = cells;
    ad.cell_count = 4;
    ad.columns = 2;
    if (r == DG_OK) r = dg_sprite_atlas_create(ctx, &ad, out);
    for (int i = 0; i < 4; ++i) dg_image_free(&cells[i]);
    return r;
}

/* A small soft dot for particles a few pixels across: 8x8 texels,
 * bilinear without mipmaps (trilinear sampling would cost llvmpipe twice
 * as much per pixel for no visible gain at this size). */
static dg_result make_dot(dg_context *ctx, dg_texture **out) {
    uint8_t px[8 * 8 * 4];
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x) {
            float du = (x + 0.5f) / 4.0f - 1.0f, dv = (y + 0.5f) / 4.0f - 1.0f, rr = du * du + dv * dv;
            float a = rr < 1 ? (1 - rr) * (1 - rr) : 0;
            uint8_t *p = px + (y * 8 + x) * 4;
            p[0] = p[1] = p[2] = 255;
            p[3] = (uint8_t)(255 * a + 0.5f);
        }
    dg_texture_desc td;
    memset(&td, 0, sizeof td);
    td.width = td.height = 8;
    td.wrap = DG_WRAP_CLAMP;
    td.data[0] = px;
    return dg_texture_create(ctx, &td, out);
}

static float hash01(uint32_t i) {
    i ^= i >> 16;
    i *= 0x7feb352du;
    i ^= i >> 15;
    i *= 0x846ca68bu;
    i ^= i >> 16;
    return (float)(i >> 8) / 16777216.0f;
}

static void set_light(dg_context *ctx) { dgs_reference_light(ctx); }

static dg_result draw_suzanne(dg_context *ctx, const dg_mesh *suzanne, const dgs_params *p) {
    dg_material m = dgs_reference_material();
    dg_draw_desc d = dgs_reference_draw(suzanne, &m, p);
    return dg_draw(ctx, &d);
}

/* ---- foliage and sparks ------------------------------------------------------ */

#define TREES 48
#define SPARKS 1500

typedef struct foliage_state {
    bool forest;      /* the gallery's forest; the bench scene is lighter */
    int trees_n, sparks_n;
    dg_mesh *suzanne, *ground;
    dg_sprite_atlas *atlas;
    dg_billboard_batch *trees, *sparks;
    dg_vec3 spark_pos[SPARKS];
    dg_vec4 spark_col[SPARKS];
    dg_vec2 spark_size[SPARKS];
} foliage_state;

static dg_result foliage_init(dg_context *ctx, void *state, const dgs_params *p, bool forest) {
    foliage_state *s = state;
    s->forest = forest;
    s->trees_n = forest ? TREES : TREES / 4;
    s->sparks_n = forest ? SPARKS : SPARKS / 4;
    dg_result r = dgs_load_suzanne(ctx, p, &s->suzanne);
    if (r == DG_OK) r = make_atlas(ctx, &s->atlas);
    dg_mesh_data md;
    if (r == DG_OK && forest) {
        r = dg_mesh_data_plane(16.0f, 4, 8.0f, &md);
        if (r == DG_OK) {
            r = dg_mesh_create(ctx, &md, &s->ground);
            dg_mesh_data_free(&md);
        }
    }
    /* Trees: two rings around Suzanne, turning about +Y, rooted at their base. */
    dg_billboard_batch_desc bd;
    memset(&bd, 0, sizeof bd);
    bd.style.mode = DG_BILLBOARD_AXIAL;
    bd.style.axis = dg_v3(0, 1, 0);
    bd.style.pivot = (dg_vec2){0, -0.5f};
    bd.capacity = s->trees_n;
    if (r == DG_OK) r = dg_billboard_batch_create(ctx, &bd, &s->trees);
    if (r == DG_OK) {
        dg_vec3 pos[TREES];
        dg_vec2 size[TREES];
        dg_vec4 uv[TREES];
        for (int i = 0; i < s->trees_n; ++i) {
            /* the bench scene keeps its trees far behind Suzanne */
            float ring = !forest ? 9.0f : i < TREES / 3 ? 2.4f : 4.0f;
            float a = (float)i * 2.39996f + hash01((uint32_t)i) * 0.4f;
            float rad = ring + hash01((uint32_t)i + 77u) * 1.2f;
            float h = 1.1f + hash01((uint32_t)i + 99u) * 0.9f;
            if (!forest) a = 3.14159f * (0.15f + 0.7f * (float)i / (float)s->trees_n);
            pos[i] = dg_v3(rad * cosf(a), -1.0f, -rad * sinf(a));
            size[i] = (dg_vec2){h * 0.75f, h};
            dg_sprite_atlas_cell(s->atlas, (i % 3) ? CELL_CONIFER : CELL_ROUND_TREE, &uv[i]);
        }
        dg_billboard_data d;
        memset(&d, 0, sizeof d);
        d.positions = pos;
        d.sizes = size;
        d.uv_rects = uv;
        r = dg_billboard_batch_set(s->trees, s->trees_n, &d);
    }
    memset(&bd, 0, sizeof bd);
    bd.capacity = s->sparks_n;
    if (r == DG_OK) r = dg_billboard_batch_create(ctx, &bd, &s->sparks);
    return r;
}

static dg_result foliage_frame(dg_context *ctx, void *state, const dgs_params *p) {
    foliage_state *s = state;
    const dg_vec3 sky = {0.55f, 0.62f, 0.72f};
    dg_result r = DG_OK;
    if (s->forest) {
        dg_clear(ctx, sky.x, sky.y, sky.z, 1.0f);
        dgs_orbit_camera(ctx, p, 0.35f * p->time + 0.3f, 0.22f, 5.2f);
        dg_fog fog;
        memset(&fog, 0, sizeof fog);
        fog.mode = DG_FOG_LINEAR;
        fog.color = sky;
        fog.start = 4.0f;
        fog.end = 12.0f;
        r = dg_set_fog(ctx, &fog);
    } else { /* the camera and Suzanne of lit_suzanne, which the bench compares with */
        dg_clear(ctx, 0.12f, 0.13f, 0.16f, 1.0f);
        dgs_reference_camera(ctx, p);
    }
    set_light(ctx);
    if (s->forest) {
        dg_material gm = dg_material_default();
        gm.diffuse = dg_v4(0.35f, 0.45f, 0.25f, 1.0f);
        dg_draw_desc d;
        memset(&d, 0, sizeof d);
        d.mesh = s->ground;
        d.material = &gm;
        d.model = dg_mat4_translate(dg_v3(0, -1.0f, 0));
        if (r == DG_OK) r = dg_draw(ctx, &d);
    }
    if (r == DG_OK) r = draw_suzanne(ctx, s->suzanne, p);
    /* Foliage: premultiplied, so the soft edges of filtered texels blend
     * instead of darkening; alpha-tested at 1/2 and depth-written, sorted
     * back to front for the edges that blend over trees behind. */
    dg_billboard_draw_desc bd;
    memset(&bd, 0, sizeof bd);
    bd.texture = dg_sprite_atlas_texture(s->atlas);
    bd.blend = DG_BLEND_PREMULTIPLIED;
    bd.sort = true;
    bd.alpha_test = 0.5f;
    if (r == DG_OK) r = dg_billboard_batch_draw(s->trees, &bd);
    /* Sparks rising in a spiral around Suzanne, fading as they age. */
    dg_vec4 uv;
    dg_sprite_atlas_cell(s->atlas, CELL_SPARK, &uv);
    for (int i = 0; i < s->sparks_n; ++i) {
        float age = fmodf(hash01((uint32_t)i) + p->time * 0.3f, 1.0f);
        float a = hash01((uint32_t)i + 5000u) * 6.2832f + age * 3.0f;
        float rad = 0.9f + 0.5f * age + 0.2f * hash01((uint32_t)i + 9000u);
        s->spark_pos[i] = dg_v3(rad * cosf(a), -0.9f + 2.6f * age, rad * sinf(a));
        float fade = 1.0f - age;
        s->spark_col[i] = dg_v4(fade, fade, fade, fade);
        float sz = (0.05f + 0.06f * fade) * (s->forest ? 1.0f : 0.5f);
        s->spark_size[i] = (dg_vec2){sz, sz};
    }
    dg_billboard_data sd;
    memset(&sd, 0, sizeof sd);
    sd.positions = s->spark_pos;
    sd.colors = s->spark_col;
    sd.sizes = s->spark_size;
    sd.uv_rect = uv; /* every spark uses the spark cell */
    if (r == DG_OK) r = dg_billboard_batch_set(s->sparks, s->sparks_n, &sd);
    memset(&bd, 0, sizeof bd);
    bd.texture = dg_sprite_atlas_texture(s->atlas);
    bd.blend = DG_BLEND_PREMULTIPLIED;
    bd.no_depth_write = true;
    if (r == DG_OK) r = dg_billboard_batch_draw(s->sparks, &bd);
    dg_set_fog(ctx, NULL);
    return r;
}

static void foliage_destroy(dg_context *ctx, void *state) {
    (void)ctx;
    foliage_state *s = state;
    dg_billboard_batch_destroy(s->trees);
    dg_billboard_batch_destroy(s->sparks);
    dg_sprite_atlas_destroy(s->atlas);
    dg_mesh_destroy(s->suzanne);
    dg_mesh_destroy(s->ground);
}

/* ---- particle clouds (bench) -------------------------------------------------- */

typedef struct cloud_state {
    dg_mesh *suzanne;
    dg_texture *atlas; /* the particle dot */
    dg_billboard_batch *batch;
    int count;
    float size;
    dg_vec3 *pos;
    dg_vec4 *col;
    uint32_t *restarts;   /* times each particle has started again */
    float time;           /* scene time the positions are at */
} cloud_state;

/* Where particle i starts (and starts again when the flow carries it out):
 * a thick ring round Suzanne, denser inside, its height spread like a bell
 * (a sum of three uniforms) so the cloud has no hard top or bottom. */
static dg_vec3 cloud_seed(int i, uint32_t round) {
    uint32_t k = (uint32_t)i * 7u + round * 7919u;
    float rad = 1.3f + 1.7f * sqrtf(hash01(k + 1u));
    float a = 6.2832f * hash01(k + 2u);
    float h = (hash01(k + 3u) + hash01(k + 4u) + hash01(k + 5u) - 1.5f) * 0.9f;
    return dg_v3(rad * cosf(a), h, rad * sinf(a));
}

/* The flow that shapes the cloud: the curl of a smooth vector potential
 * (three products of sinusoids drifting in time), divergence-free so it
 * folds the cloud into swirls and sheets without clumping ("curl noise"),
 * plus the swirl round Suzanne (angular speed ~ r^-1.5) and a weak pull
 * back towards the ring. */
static dg_vec3 cloud_flow(dg_vec3 q, float t) {
    const float a = 1.3f, b = 0.9f;
    float y1 = a * q.y + 0.7f * t, z1 = b * q.z + 1.1f;        /* A.x = sin(y1) cos(z1) */
    float z2 = a * q.z - 0.5f * t + 2.0f, x2 = b * q.x + 0.3f; /* A.y = sin(z2) cos(x2) */
    float x3 = a * q.x + 0.6f * t + 4.0f, y3 = b * q.y - 0.8f; /* A.z = sin(x3) cos(y3) */
    float dAx_dy = a * cosf(y1) * cosf(z1), dAx_dz = -b * sinf(y1) * sinf(z1);
    float dAy_dz = a * cosf(z2) * cosf(x2), dAy_dx = -b * sinf(z2) * sinf(x2);
    float dAz_dx = a * cosf(x3) * cosf(y3), dAz_dy = -b * sinf(x3) * sinf(y3);
    dg_vec3 v = dg_v3(dAz_dy - dAy_dz, dAx_dz - dAz_dx, dAy_dx - dAx_dy);
    v = dg_vec3_scale(v, 0.45f);
    float r = sqrtf(q.x * q.x + q.z * q.z) + 1e-3f;
    float swirl = 1.5f / (r * sqrtf(r)) * r; /* tangential speed */
    float pull = (2.1f - r) * 0.25f;
    v.x += -q.z / r * swirl + q.x / r * pull;
    v.z += q.x / r * swirl + q.z / r * pull;
    v.y += -0.3f * q.y;
    return v;
}

/* The particles from the previous time to `to` (midpoint steps of at most
 * 1/30 s, at most max_steps of them); the flow carries out too far start
 * again on the ring. */
static void cloud_advect(cloud_state *s, float to, int max_steps) {
    float span = to - s->time;
    int steps = span > 0 ? (int)ceilf(span * 30.0f) : 0;
    if (steps > max_steps) steps = max_steps; /* after a long pause, no more than that */
    for (int k = 0; k < steps; ++k) {
        float h = span / (float)steps, t = s->time + (float)k * h;
        for (int i = 0; i < s->count; ++i) {
            dg_vec3 q = s->pos[i];
            dg_vec3 mid = dg_vec3_add(q, dg_vec3_scale(cloud_flow(q, t), 0.5f * h));
            q = dg_vec3_add(q, dg_vec3_scale(cloud_flow(mid, t + 0.5f * h), h));
            if (q.x * q.x + q.z * q.z > 3.6f * 3.6f || fabsf(q.y) > 1.8f) q = cloud_seed(i, ++s->restarts[i]);
            s->pos[i] = q;
        }
    }
    s->time = to;
}

/* The seeds carried by three seconds of flow (from time -3): the cloud at
 * time 0 has already folded into the flow's shape. */
static void cloud_start(cloud_state *s) {
    for (int i = 0; i < s->count; ++i) {
        s->restarts[i] = 0;
        s->pos[i] = cloud_seed(i, 0);
    }
    s->time = -3.0f;
    cloud_advect(s, 0.0f, 90);
}

static dg_result cloud_init(dg_context *ctx, void *state, const dgs_params *p, int count) {
    cloud_state *s = state;
    s->count = count;
    /* The same cloud density at any count: the particles' total area stays
     * that of 10,000 particles of 0.035 (about 6 px across at 1280x720). */
    s->size = 0.035f * sqrtf(10000.0f / (float)count);
    dg_result r = dgs_load_suzanne(ctx, p, &s->suzanne);
    if (r == DG_OK) r = make_dot(ctx, &s->atlas);
    s->pos = malloc(sizeof *s->pos * (size_t)count);
    s->col = malloc(sizeof *s->col * (size_t)count);
    s->restarts = malloc(sizeof *s->restarts * (size_t)count);
    if (!s->pos || !s->col || !s->restarts) return DG_ERR_OUT_OF_MEMORY;
    for (int i = 0; i < count; ++i) {
        float t = hash01((uint32_t)i + 12345u);
        s->col[i] = dg_v4(0.5f + 0.5f * t, 0.6f, 1.0f - 0.5f * t, 0.35f);
    }
    cloud_start(s);
    dg_billboard_batch_desc bd;
    memset(&bd, 0, sizeof bd);
    bd.capacity = count;
    if (r == DG_OK) r = dg_billboard_batch_create(ctx, &bd, &s->batch);
    return r;
}

static dg_result cloud_frame(dg_context *ctx, void *state, const dgs_params *p) {
    cloud_state *s = state;
    dg_clear(ctx, 0.05f, 0.05f, 0.08f, 1.0f);
    dgs_orbit_camera(ctx, p, 0.2f * p->time, 0.25f, 5.0f);
    set_light(ctx);
    dg_result r = draw_suzanne(ctx, s->suzanne, p);
    if (p->time < s->time) cloud_start(s); /* a restart from time 0 */
    cloud_advect(s, p->time, 30);
    dg_billboard_data d;
    memset(&d, 0, sizeof d);
    d.positions = s->pos;
    d.colors = s->col;
    d.size = (dg_vec2){s->size, s->size};
    if (r == DG_OK) r = dg_billboard_batch_set(s->batch, s->count, &d);
    dg_billboard_draw_desc bd;
    memset(&bd, 0, sizeof bd);
    bd.texture = s->atlas;
    bd.blend = DG_BLEND_ALPHA;
    bd.sort = true;
    bd.no_depth_write = true;
    if (r == DG_OK) r = dg_billboard_batch_draw(s->batch, &bd);
    return r;
}

static void cloud_destroy(dg_context *ctx, void *state) {
    (void)ctx;
    cloud_state *s = state;
    dg_billboard_batch_destroy(s->batch);
    dg_texture_destroy(s->atlas);
    dg_mesh_destroy(s->suzanne);
    free(s->pos);
    free(s->col);
    free(s->restarts);
}

static dg_result foliage_init_bench(dg_context *c, void *s, const dgs_params *p) { return foliage_init(c, s, p, false); }
static dg_result foliage_init_forest(dg_context *c, void *s, const dgs_params *p) { return foliage_init(c, s, p, true); }
static dg_result cloud_init_10k(dg_context *c, void *s, const dgs_params *p) { return cloud_init(c, s, p, 10000); }
static dg_result cloud_init_100k(dg_context *c, void *s, const dgs_params *p) { return cloud_init(c, s, p, 100000); }

static const dgs_scene k_foliage = {
    .name = "billboards",
    .title = "Billboards: lit Suzanne, axial alpha-tested trees from an atlas behind, screen-aligned sparks",
    .group = "effects",
    .profiles = DGS_ALL,
    .gallery_frames = 1,
    .bench = true,
    .state_size = sizeof(foliage_state),
    .init = foliage_init_bench,
    .frame = foliage_frame,
    .destroy = foliage_destroy,
};
static const dgs_scene k_forest = {
    .name = "billboards_forest",
    .title = "Billboards: a forest of axial trees (atlas, alpha test), rising sparks, linear fog on both",
    .group = "effects",
    .profiles = DGS_ALL,
    .gallery_frames = 24,
    .gallery_save_every = 6,
    .animate = true,
    .state_size = sizeof(foliage_state),
    .init = foliage_init_forest,
    .frame = foliage_frame,
    .destroy = foliage_destroy,
};
static const dgs_scene k_cloud_10k = {
    .name = "billboards_10k",
    .title = "10,000 particles carried by a curl-noise flow, sorted back to front every frame, one draw call",
    .group = "effects",
    .profiles = DGS_ALL,
    .gallery_frames = 60,
    .animate = true,
    .bench = true,
    .state_size = sizeof(cloud_state),
    .init = cloud_init_10k,
    .frame = cloud_frame,
    .destroy = cloud_destroy,
};
static const dgs_scene k_cloud_100k = {
    .name = "billboards_100k",
    .title = "100,000 particles carried by a curl-noise flow, sorted back to front every frame, one draw call",
    .group = "effects",
    .profiles = DGS_ALL,
    .gallery_frames = 1,
    .bench = true,
    .state_size = sizeof(cloud_state),
    .init = cloud_init_100k,
    .frame = cloud_frame,
    .destroy = cloud_destroy,
};

void dgs_register_effect_billboard(void) {
    dgs_register(&k_foliage);
    dgs_register(&k_forest);
    dgs_register(&k_cloud_10k);
    dgs_register(&k_cloud_100k);
}
