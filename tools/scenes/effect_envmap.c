/* Environment mapping: a chrome Suzanne in a cube map with the sky drawn
 * from the same map, a lat-long mirror sphere, a sphere-map (matcap)
 * Suzanne, and a dynamic cube map (six faces rendered every frame)
 * reflecting moving objects. The environment is a procedural panorama
 * (sky, sun, hills, a checkered plain) made once per scene. Bench scenes:
 * envmap_static_cube (same camera, mesh and motion as "lit_suzanne", so
 * its ratio measures the reflection alone), envmap_static_cube_sky (the
 * same with the sky background: one more full-screen textured pass) and
 * envmap_dynamic_cube (six faces rendered every frame). */
#include "scene.h"

#include <math.h>
#include <string.h>

#define PANO_W 1024
#define PANO_H 512

static float clamp01(float x) { return x < 0 ? 0 : x > 1 ? 1 : x; }
static dg_vec3 mix3(dg_vec3 a, dg_vec3 b, float t) { return dg_vec3_lerp(a, b, clamp01(t)); }

/* Value noise on a lattice (hash of the corners, smooth interpolation). */
static float lattice(int x, int y) {
    unsigned h = (unsigned)x * 374761393u + (unsigned)y * 668265263u;
    h = (h ^ (h >> 13)) * 1274126177u;
    return (float)((h ^ (h >> 16)) & 0xffff) / 65535.0f;
}
static float value_noise(float x, float y) {
    int ix = (int)floorf(x), iy = (int)floorf(y);
    float fx = x - ix, fy = y - iy;
    fx = fx * fx * (3 - 2 * fx);
    fy = fy * fy * (3 - 2 * fy);
    float a = lattice(ix, iy), b = lattice(ix + 1, iy), c = lattice(ix, iy + 1), e = lattice(ix + 1, iy + 1);
    return (a + (b - a) * fx) + ((c + (e - c) * fx) - (a + (b - a) * fx)) * fy;
}
/* Cloud cover 0..1 where direction d (d.y > 0) meets a cloud layer above. */
static float clouds(dg_vec3 d) {
    float k = 1.0f / fmaxf(d.y + 0.08f, 0.08f); /* the layer flattens towards the horizon */
    float x = d.x * k * 1.6f, z = d.z * k * 1.6f, n = 0, amp = 0.5f;
    for (int o = 0; o < 4; ++o, amp *= 0.5f, x *= 2.03f, z *= 2.03f) n += amp * value_noise(x + 17.0f * o, z - 9.0f * o);
    float cover = clamp01((n - 0.45f) * 3.0f);
    return cover * clamp01(d.y * 6.0f); /* thinning into the haze at the horizon */
}

/* The panorama's colour in world direction d (unit): a sky with a sun and
 * clouds, hills on the horizon and a checkered plain below, so that every
 * reflection shows something. */
static dg_vec3 environment(dg_vec3 d) {
    const dg_vec3 sun = dg_vec3_normalize(dg_v3(0.45f, 0.5f, -0.75f));
    const dg_vec3 horizon = {0.80f, 0.86f, 0.95f}, zenith = {0.16f, 0.34f, 0.74f};
    float phi = atan2f(d.z, d.x);
    float hill = 0.03f + 0.07f * (0.5f + 0.5f * sinf(3 * phi + 1.0f) * sinf(5 * phi + 0.3f)) +
                 0.02f * sinf(17 * phi) * sinf(11 * phi + 2);
    if (d.y >= hill) {
        dg_vec3 c = mix3(horizon, zenith, sqrtf(fmaxf(d.y, 0)));
        float s = fmaxf(dg_vec3_dot(d, sun), 0);
        float glow = powf(s, 12) * 0.35f + (s > 0.9993f ? 2.0f : powf(s, 400) * 0.8f);
        float cloud = clouds(d); /* white, grey underneath, lit towards the sun */
        c = mix3(c, mix3(dg_v3(0.70f, 0.72f, 0.78f), dg_v3(1.0f, 0.98f, 0.94f), 0.5f + 0.5f * s), cloud * 0.9f);
        glow *= 1.0f - 0.8f * cloud;
        return dg_v3(fminf(c.x + glow, 1), fminf(c.y + glow * 0.92f, 1), fminf(c.z + glow * 0.75f, 1));
    }
    if (d.y >= 0) { /* hills, lighter towards the top (haze) */
        float t = d.y / hill;
        return mix3(dg_v3(0.22f, 0.32f, 0.26f), dg_v3(0.50f, 0.60f, 0.62f), 0.3f + 0.5f * t);
    }
    /* a checkered plain 1 unit below, fading into haze */
    float k = -1.0f / fminf(d.y, -1e-4f);
    float x = d.x * k, z = d.z * k, dist = sqrtf(x * x + z * z);
    int cell = ((int)floorf(x * 0.5f) + (int)floorf(z * 0.5f)) & 1;
    dg_vec3 ground = cell ? dg_v3(0.78f, 0.76f, 0.70f) : dg_v3(0.28f, 0.30f, 0.34f);
    return mix3(horizon, ground, expf(-dist / 18.0f));
}

static dg_result make_panorama(dg_image *out) {
    dg_result r = dg_image_alloc(PANO_W, PANO_H, 3, out);
    if (r != DG_OK) return r;
    for (int y = 0; y < PANO_H; ++y)
        for (int x = 0; x < PANO_W; ++x) {
            dg_vec3 c = {0, 0, 0}; /* 2x2 samples: the hills and tiles have hard edges */
            for (int k = 0; k < 4; ++k)
                c = dg_vec3_add(c, environment(dg_envmap_latlong_direction((x + 0.25f + 0.5f * (k & 1)) / PANO_W,
                                                                           (y + 0.25f + 0.5f * (k >> 1)) / PANO_H)));
            c = dg_vec3_scale(c, 0.25f);
            uint8_t *p = dg_image_at(out, x, y);
            p[0] = (uint8_t)(clamp01(c.x) * 255 + 0.5f);
            p[1] = (uint8_t)(clamp01(c.y) * 255 + 0.5f);
            p[2] = (uint8_t)(clamp01(c.z) * 255 + 0.5f);
        }
    return DG_OK;
}

static dg_result make_env(dg_context *ctx, dg_envmap_kind kind, float strength, dg_envmap **out) {
    dg_image pano;
    dg_result r = make_panorama(&pano);
    if (r != DG_OK) return r;
    dg_envmap_desc d;
    memset(&d, 0, sizeof d);
    d.kind = kind; /* CUBE: converted from the panorama (dg_envmap_cube_from_latlong) */
    d.image = &pano;
    d.strength = strength;
    r = dg_envmap_create(ctx, &d, out);
    dg_image_free(&pano);
    return r;
}

static void set_light(dg_context *ctx) { dgs_reference_light(ctx); }

static dg_material chrome(void) {
    dg_material m = dg_material_default();
    m.diffuse = dg_v4(0.35f, 0.35f, 0.38f, 1);
    m.specular = dg_v3(0.9f, 0.9f, 0.9f);
    m.shininess = 80;
    return m;
}

/* ---- chrome Suzanne, static cube map, sky -------------------------------- */

typedef struct static_state {
    dg_mesh *suzanne;
    dg_envmap *env;
} static_state;

static dg_result static_init(dg_context *ctx, void *state, const dgs_params *p) {
    static_state *s = state;
    dg_result r = dgs_load_suzanne(ctx, p, &s->suzanne);
    return r == DG_OK ? make_env(ctx, DG_ENVMAP_CUBE, 0.8f, &s->env) : r;
}

/* The reference scene ("lit_suzanne": camera, light, motion) with a
 * reflective material: what the bench ratio of envmap_static_cube
 * measures is the reflection alone. */
static dg_result static_draw(dg_context *ctx, static_state *s, const dgs_params *p) {
    dg_clear(ctx, 0.12f, 0.13f, 0.16f, 1.0f);
    dgs_reference_camera(ctx, p);
    set_light(ctx);
    dg_material m = chrome();
    dg_draw_desc d = dgs_reference_draw(s->suzanne, &m, p);
    d.envmap = DGS_IS_BASELINE(p) ? NULL : s->env; /* the gallery's pair: the same chrome, nothing reflected */
    return dg_draw(ctx, &d);
}

static dg_result static_frame(dg_context *ctx, void *state, const dgs_params *p) {
    return static_draw(ctx, state, p);
}

static dg_result static_sky_frame(dg_context *ctx, void *state, const dgs_params *p) {
    static_state *s = state;
    dg_result r = static_draw(ctx, s, p);
    /* after the opaque geometry: only background pixels pass the depth test */
    return r == DG_OK ? dg_envmap_draw_background(ctx, s->env) : r;
}

static void static_destroy(dg_context *ctx, void *state) {
    (void)ctx;
    static_state *s = state;
    dg_envmap_destroy(s->env);
    dg_mesh_destroy(s->suzanne);
}

/* ---- lat-long mirror sphere ---------------------------------------------- */

typedef struct latlong_state {
    dg_mesh *sphere, *suzanne;
    dg_envmap *env;
} latlong_state;

static dg_result latlong_init(dg_context *ctx, void *state, const dgs_params *p) {
    latlong_state *s = state;
    dg_mesh_data md;
    dg_result r = dg_mesh_data_sphere(1.0f, 96, 64, &md);
    if (r != DG_OK) return r;
    r = dg_mesh_create(ctx, &md, &s->sphere);
    dg_mesh_data_free(&md);
    if (r == DG_OK) r = dgs_load_suzanne(ctx, p, &s->suzanne);
    return r == DG_OK ? make_env(ctx, DG_ENVMAP_LATLONG, 1.0f, &s->env) : r;
}

static dg_result latlong_frame(dg_context *ctx, void *state, const dgs_params *p) {
    latlong_state *s = state;
    dg_clear(ctx, 0, 0, 0, 1);
    /* looking towards -X: atan2's branch cut (phi = pi) runs through the
     * sphere's reflection and the sky, the image seam (phi = 0) behind */
    /* both whole in the frame: the sphere in front, Suzanne behind beside it */
    dgs_orbit_camera(ctx, p, -1.9f + 0.3f * p->time, 0.12f, 5.6f);
    set_light(ctx);
    dg_material mirror = dg_material_default();
    dg_draw_desc d;
    memset(&d, 0, sizeof d);
    d.mesh = s->sphere;
    d.material = &mirror;
    d.envmap = DGS_IS_BASELINE(p) ? NULL : s->env;
    d.model = dg_mat4_translate(dg_v3(0, 0, 0.7f));
    dg_result r = dg_draw(ctx, &d);
    dg_material gold = chrome();
    gold.diffuse = dg_v4(0.9f, 0.65f, 0.2f, 1);
    d.mesh = s->suzanne;
    d.material = &gold;
    d.model = dg_mat4_mul(dg_mat4_translate(dg_v3(0.2f, 0.1f, -1.5f)), dg_mat4_scale(dg_v3(0.8f, 0.8f, 0.8f)));
    dg_envmap_set_strength(s->env, 0.55f);
    if (r == DG_OK) r = dg_draw(ctx, &d);
    dg_envmap_set_strength(s->env, 1.0f);
    return r == DG_OK ? dg_envmap_draw_background(ctx, s->env) : r;
}

static void latlong_destroy(dg_context *ctx, void *state) {
    (void)ctx;
    latlong_state *s = state;
    dg_envmap_destroy(s->env);
    dg_mesh_destroy(s->sphere);
    dg_mesh_destroy(s->suzanne);
}

/* ---- sphere map (matcap) --------------------------------------------------- */

typedef struct sphere_state {
    dg_mesh *suzanne;
    dg_envmap *env;
} sphere_state;

/* A mirror ball photographed from +Z looking at -Z (eye space = world for
 * that view): texel (s, t) reflects the panorama in direction r. */
static dg_result make_sphere_map(int n, dg_image *out) {
    dg_result r = dg_image_alloc(n, n, 3, out);
    if (r != DG_OK) return r;
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            float a = 2 * (x + 0.5f) / n - 1, b = 1 - 2 * (y + 0.5f) / n, rr = a * a + b * b;
            if (rr > 1) {
                a /= sqrtf(rr);
                b /= sqrtf(rr);
                rr = 1;
            }
            float nz = sqrtf(1 - rr);
            dg_vec3 c = environment(dg_vec3_normalize(dg_v3(2 * nz * a, 2 * nz * b, 2 * nz * nz - 1)));
            uint8_t *p = dg_image_at(out, x, y);
            p[0] = (uint8_t)(clamp01(c.x) * 255 + 0.5f);
            p[1] = (uint8_t)(clamp01(c.y) * 255 + 0.5f);
            p[2] = (uint8_t)(clamp01(c.z) * 255 + 0.5f);
        }
    return DG_OK;
}

static dg_result sphere_init(dg_context *ctx, void *state, const dgs_params *p) {
    sphere_state *s = state;
    dg_result r = dgs_load_suzanne(ctx, p, &s->suzanne);
    if (r != DG_OK) return r;
    dg_image img;
    r = make_sphere_map(256, &img);
    if (r != DG_OK) return r;
    dg_envmap_desc d;
    memset(&d, 0, sizeof d);
    d.kind = DG_ENVMAP_SPHERE;
    d.image = &img;
    d.strength = 0.85f;
    r = dg_envmap_create(ctx, &d, &s->env);
    dg_image_free(&img);
    return r;
}

static dg_result sphere_frame(dg_context *ctx, void *state, const dgs_params *p) {
    sphere_state *s = state;
    dg_clear(ctx, 0.2f, 0.22f, 0.26f, 1.0f);
    dgs_orbit_camera(ctx, p, 0.0f, 0.1f, 3.0f);
    set_light(ctx);
    dg_material m = chrome();
    dg_draw_desc d;
    memset(&d, 0, sizeof d);
    d.mesh = s->suzanne;
    d.material = &m;
    d.envmap = DGS_IS_BASELINE(p) ? NULL : s->env;
    d.model = dg_mat4_rotate(dg_v3(0, 1, 0), 0.6f * p->time - 0.35f);
    return dg_draw(ctx, &d);
}

static void sphere_destroy(dg_context *ctx, void *state) {
    (void)ctx;
    sphere_state *s = state;
    dg_envmap_destroy(s->env);
    dg_mesh_destroy(s->suzanne);
}

/* ---- dynamic cube map ------------------------------------------------------ */

typedef struct dynamic_state {
    dg_mesh *sphere, *ball, *cube, *floor;
    dg_envmap *sky, *mirror;
    float time;
} dynamic_state;

/* Is the sphere (c, r) at least partly inside the frustum of view_proj?
 * (Gribb-Hartmann planes; the cube faces see only a sixth of the scene.) */
static bool sphere_visible(const dg_mat4 *vp, dg_vec3 c, float r) {
    const float *m = vp->m;
    for (int i = 0; i < 6; ++i) {
        int row = i / 2;
        float sgn = (i & 1) ? -1.0f : 1.0f;
        float a = m[3] + sgn * m[row], b = m[7] + sgn * m[4 + row], cc = m[11] + sgn * m[8 + row],
              d = m[15] + sgn * m[12 + row];
        float len = sqrtf(a * a + b * b + cc * cc);
        if ((a * c.x + b * c.y + cc * c.z + d) / len < -r) return false;
    }
    return true;
}

/* Everything but the mirror sphere: sky, floor and the orbiting objects. */
static dg_result draw_surroundings(dg_context *ctx, dynamic_state *s) {
    dg_mat4 view, proj;
    dg_get_camera(ctx, &view, &proj);
    dg_mat4 vp = dg_mat4_mul(proj, view);
    dg_result r = dg_envmap_draw_background(ctx, s->sky);
    dg_material floor_m = dg_material_default();
    floor_m.diffuse = dg_v4(0.55f, 0.55f, 0.5f, 1);
    dg_draw_desc d;
    memset(&d, 0, sizeof d);
    d.mesh = s->floor;
    d.material = &floor_m;
    d.model = dg_mat4_translate(dg_v3(0, -1.2f, 0));
    if (r == DG_OK) r = dg_draw(ctx, &d);
    static const float colors[4][3] = {{0.9f, 0.15f, 0.1f}, {0.15f, 0.75f, 0.2f}, {0.2f, 0.35f, 0.95f}, {0.95f, 0.8f, 0.1f}};
    for (int i = 0; i < 4 && r == DG_OK; ++i) {
        float a = s->time * (1.4f + 0.3f * i) + i * 1.5708f;
        float rad = 2.3f + 0.3f * (i & 1);
        dg_material m = dg_material_default();
        m.diffuse = dg_v4(colors[i][0], colors[i][1], colors[i][2], 1);
        m.specular = dg_v3(0.4f, 0.4f, 0.4f);
        d.material = &m;
        d.mesh = (i & 1) ? s->ball : s->cube;
        dg_vec3 pos = dg_v3(rad * cosf(a), -0.4f + 0.5f * sinf(2 * a + i), rad * sinf(a));
        if (!sphere_visible(&vp, pos, 0.65f)) continue;
        d.model = dg_mat4_mul(dg_mat4_translate(pos), dg_mat4_mul(dg_mat4_rotate(dg_v3(0.3f, 1, 0.2f), 1.3f * a),
                                                                  dg_mat4_scale(dg_v3(0.45f, 0.45f, 0.45f))));
        r = dg_draw(ctx, &d);
    }
    return r;
}

static void dynamic_scene(dg_context *ctx, const dg_mat4 *view, const dg_mat4 *proj, void *user) {
    (void)view;
    (void)proj;
    draw_surroundings(ctx, user);
}

static dg_result dynamic_init(dg_context *ctx, void *state, const dgs_params *p) {
    (void)p;
    dynamic_state *s = state;
    dg_mesh_data md;
    dg_result r = dg_mesh_data_sphere(1.0f, 64, 40, &md);
    if (r != DG_OK) return r;
    r = dg_mesh_create(ctx, &md, &s->sphere);
    dg_mesh_data_free(&md);
    if (r == DG_OK) r = dg_mesh_data_sphere(1.0f, 32, 20, &md); /* the small orbiting balls */
    if (r == DG_OK) {
        r = dg_mesh_create(ctx, &md, &s->ball);
        dg_mesh_data_free(&md);
    }
    if (r == DG_OK) r = dg_mesh_data_cube(1.6f, &md);
    if (r == DG_OK) {
        r = dg_mesh_create(ctx, &md, &s->cube);
        dg_mesh_data_free(&md);
    }
    if (r == DG_OK) r = dg_mesh_data_plane(40.0f, 4, 1.0f, &md);
    if (r == DG_OK) {
        r = dg_mesh_create(ctx, &md, &s->floor);
        dg_mesh_data_free(&md);
    }
    if (r == DG_OK) r = make_env(ctx, DG_ENVMAP_CUBE, 1.0f, &s->sky);
    if (r != DG_OK) return r;
    dg_envmap_desc d;
    memset(&d, 0, sizeof d);
    d.kind = DG_ENVMAP_CUBE;
    d.dynamic = true;
    d.size = 128;
    d.draw_scene = dynamic_scene;
    d.user = s;
    d.znear = 0.05f;
    d.zfar = 50.0f;
    d.strength = 0.9f;
    return dg_envmap_create(ctx, &d, &s->mirror);
}

static dg_result dynamic_frame(dg_context *ctx, void *state, const dgs_params *p) {
    dynamic_state *s = state;
    s->time = p->time;
    set_light(ctx);
    /* every frame: the six faces from the mirror's centre, then the view */
    bool baseline = DGS_IS_BASELINE(p); /* the gallery's pair: a plain sphere, no faces rendered */
    dg_result r = baseline ? DG_OK : dg_envmap_update(s->mirror, dg_v3(0, 0, 0));
    dg_clear(ctx, 0, 0, 0, 1);
    /* far enough back that the orbiting objects stay in the frame */
    dgs_orbit_camera(ctx, p, 0.35f + 0.1f * p->time, 0.3f, 6.6f);
    if (r == DG_OK) r = draw_surroundings(ctx, s);
    dg_material m = chrome();
    dg_draw_desc d;
    memset(&d, 0, sizeof d);
    d.mesh = s->sphere;
    d.material = &m;
    d.envmap = baseline ? NULL : s->mirror;
    return r == DG_OK ? dg_draw(ctx, &d) : r;
}

static void dynamic_destroy(dg_context *ctx, void *state) {
    (void)ctx;
    dynamic_state *s = state;
    dg_envmap_destroy(s->mirror);
    dg_envmap_destroy(s->sky);
    dg_mesh_destroy(s->sphere);
    dg_mesh_destroy(s->ball);
    dg_mesh_destroy(s->cube);
    dg_mesh_destroy(s->floor);
}

static const dgs_scene k_static = {
    .name = "envmap_static_cube",
    .title = "Environment map: chrome Suzanne, static cube map (bench: the reflection alone)",
    .group = "effects",
    .profiles = DGS_ALL,
    .gallery_frames = 1,
    .bench = true,
    .gallery_pair = true,
    .state_size = sizeof(static_state),
    .init = static_init,
    .frame = static_frame,
    .destroy = static_destroy,
};

static const dgs_scene k_static_sky = {
    .name = "envmap_static_cube_sky",
    .title = "Environment map: chrome Suzanne in a static cube map (from a lat-long panorama) with the sky background",
    .group = "effects",
    .profiles = DGS_ALL,
    .gallery_frames = 1,
    .bench = true,
    .gallery_pair = true,
    .state_size = sizeof(static_state),
    .init = static_init,
    .frame = static_sky_frame,
    .destroy = static_destroy,
};

static const dgs_scene k_latlong = {
    .name = "envmap_latlong_sphere",
    .title = "Environment map: lat-long (Blinn-Newell) mirror sphere and gold Suzanne, sky from the same map",
    .group = "effects",
    .profiles = DGS_ALL,
    .gallery_frames = 1,
    .gallery_pair = true,
    .state_size = sizeof(latlong_state),
    .init = latlong_init,
    .frame = latlong_frame,
    .destroy = latlong_destroy,
};

static const dgs_scene k_sphere = {
    .name = "envmap_sphere_map",
    .title = "Environment map: sphere map (eye space, matcap) on Suzanne",
    .group = "effects",
    .profiles = DGS_ALL,
    .gallery_frames = 1,
    .gallery_pair = true,
    .state_size = sizeof(sphere_state),
    .init = sphere_init,
    .frame = sphere_frame,
    .destroy = sphere_destroy,
};

static const dgs_scene k_dynamic = {
    .name = "envmap_dynamic_cube",
    .title = "Environment map: dynamic cube map (six 128x128 faces every frame) reflecting moving objects",
    .group = "effects",
    .profiles = DGS_ALL,
    .gallery_frames = 48,
    .gallery_save_every = 8,
    .animate = true,
    .bench = true,
    .gallery_pair = true,
    .state_size = sizeof(dynamic_state),
    .init = dynamic_init,
    .frame = dynamic_frame,
    .destroy = dynamic_destroy,
};

void dgs_register_effect_envmap(void) {
    dgs_register(&k_static);
    dgs_register(&k_static_sky);
    dgs_register(&k_latlong);
    dgs_register(&k_sphere);
    dgs_register(&k_dynamic);
}
