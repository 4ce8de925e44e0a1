/* Volume rendering scenes: the shear-warp stage pair, procedural smoke from
 * a rotating view, procedural fire, smoke around Suzanne (depth
 * compositing), and 3D smoke and fire from the fluid3d solver. */
#include "scene.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static void background(dg_context *ctx) { dg_clear(ctx, 0.10f, 0.11f, 0.14f, 1.0f); }

/* ---- shear / warp stage pair -------------------------------------------- */

typedef struct stages_state {
    dg_volume *vol;
    dg_transfer_function *tf;
    dg_shear_warp *sw;
    dg_texture *tex[2];
} stages_state;

static dg_result stages_init(dg_context *ctx, void *state, const dgs_params *p) {
    (void)ctx;
    (void)p;
    stages_state *s = state;
    dg_volume_desc vd = {64, 64, 64, {0, 0, 0}, false};
    dg_result r = dg_volume_create(&vd, &s->vol);
    if (r == DG_OK) r = dg_volume_fill_smoke(s->vol, 0.7f);
    dg_transfer_function_desc td = dg_transfer_function_smoke(9.0f);
    if (r == DG_OK) r = dg_transfer_function_create(&td, &s->tf);
    if (r == DG_OK) r = dg_shear_warp_create(NULL, &s->sw);
    return r;
}

/* Fit an image of aspect a into the NDC rectangle, centred. */
static void fit_rect(float a, float x0, float y0, float x1, float y1, float out[4], float screen_aspect) {
    float w = x1 - x0, h = y1 - y0;
    float ra = a / screen_aspect; /* wanted w/h in NDC units */
    if (w / h > ra) {
        float nw = h * ra;
        x0 += 0.5f * (w - nw);
        x1 = x0 + nw;
    } else {
        float nh = w / ra;
        y0 += 0.5f * (h - nh);
        y1 = y0 + nh;
    }
    out[0] = x0;
    out[1] = y0;
    out[2] = x1;
    out[3] = y1;
}

static dg_result upload(dg_context *ctx, const dg_volume_image *img, dg_texture **tex) {
    static const float bg[3] = {0.02f, 0.02f, 0.03f};
    dg_image rgba;
    dg_result r = dg_volume_image_to_image(img, bg, &rgba);
    if (r != DG_OK) return r;
    dg_texture_destroy(*tex);
    *tex = NULL;
    dg_texture_desc td;
    memset(&td, 0, sizeof td);
    td.wrap = DG_WRAP_CLAMP;
    r = dg_texture_from_image(ctx, &rgba, &td, tex);
    dg_image_free(&rgba);
    return r;
}

static dg_result stages_frame(dg_context *ctx, void *state, const dgs_params *p) {
    stages_state *s = state;
    background(ctx);
    /* an oblique parallel view: the slices are visibly sheared */
    dg_volume_view v;
    v.model = dg_mat4_identity();
    v.view = dg_mat4_look_at(dg_v3(1.7f, 1.2f, 1.5f), dg_v3(0, 0, 0), dg_v3(0, 1, 0));
    v.projection = dg_mat4_ortho(-0.95f, 0.95f, -0.95f, 0.95f, 0.1f, 10.0f);
    int side = p->height < p->width / 2 ? p->height : p->width / 2;
    dg_volume_image final_img, inter;
    dg_result r = dg_volume_image_alloc(side, side, &final_img);
    if (r != DG_OK) return r;
    r = dg_shear_warp_render_cpu(s->sw, s->vol, s->tf, &v, &final_img);
    if (r == DG_OK) r = dg_shear_warp_copy_intermediate(s->sw, &inter);
    if (r == DG_OK) {
        r = upload(ctx, &inter, &s->tex[0]);
        float ia = (float)inter.width / (float)inter.height;
        dg_volume_image_free(&inter);
        if (r == DG_OK) r = upload(ctx, &final_img, &s->tex[1]);
        const float screen = (float)p->width / (float)p->height;
        static const float white[4] = {1, 1, 1, 1};
        float rect[4];
        if (r == DG_OK) {
            fit_rect(ia, -0.97f, -0.9f, -0.03f, 0.9f, rect, screen);
            r = dg_draw_texture_rect(ctx, s->tex[0], rect[0], rect[1], rect[2], rect[3], white, DG_BLEND_NONE);
        }
        if (r == DG_OK) {
            fit_rect(1.0f, 0.03f, -0.9f, 0.97f, 0.9f, rect, screen);
            r = dg_draw_texture_rect(ctx, s->tex[1], rect[0], rect[1], rect[2], rect[3], white, DG_BLEND_NONE);
        }
    }
    dg_volume_image_free(&final_img);
    return r;
}

static void stages_destroy(dg_context *ctx, void *state) {
    (void)ctx;
    stages_state *s = state;
    dg_texture_destroy(s->tex[0]);
    dg_texture_destroy(s->tex[1]);
    dg_shear_warp_destroy(s->sw);
    dg_transfer_function_destroy(s->tf);
    dg_volume_destroy(s->vol);
}

/* ---- procedural smoke and fire, native renderer -------------------------- */

typedef struct smoke_state {
    dg_volume *vol;
    dg_transfer_function *tf;
    dg_volume_renderer *renderer;
    dg_mesh *suzanne;
} smoke_state;

static dg_result smoke_setup(dg_context *ctx, smoke_state *s, int n, bool fire) {
    dg_volume_desc vd = {n, n, n, {0, 0, 0}, fire};
    dg_result r = dg_volume_create(&vd, &s->vol);
    /* blackbody: the base (temperature 0.8 and over) white-hot, the tongues
     * (0.3..0.5) orange at 2400..4000 K */
    dg_transfer_function_desc td = fire ? dg_transfer_function_fire(5.0f, 20.0f, 0.0f, 0.8f)
                                        : dg_transfer_function_smoke(10.0f);
    if (r == DG_OK) r = dg_transfer_function_create(&td, &s->tf);
    if (r == DG_OK) r = dg_volume_renderer_create(ctx, NULL, &s->renderer);
    return r;
}

static dg_result smoke_init(dg_context *ctx, void *state, const dgs_params *p) {
    (void)p;
    return smoke_setup(ctx, state, 64, false);
}

static dg_result fire_init(dg_context *ctx, void *state, const dgs_params *p) {
    (void)p;
    return smoke_setup(ctx, state, 64, true);
}

/* What every volume scene asks for: the box's faces faded (no flat top or
 * straight sides), rays started at a jittered fraction of a step (no
 * banding). */
static dg_volume_draw_desc look_draw(void) {
    dg_volume_draw_desc d;
    memset(&d, 0, sizeof d);
    d.edge_fade = 0.12f;
    d.jitter = true;
    return d;
}

static dg_volume_draw_desc lit_draw(dg_context *ctx) {
    dg_volume_draw_desc d = look_draw();
    if (dg_context_backend(ctx) == DG_BACKEND_SHADER) {
        d.light_dir = dg_v3(-0.4f, -1.0f, -0.3f);
        d.ambient = dg_v3(0.35f, 0.36f, 0.42f);
        d.light_steps = 6;
    }
    return d;
}

/* Fire: blackbody emission taken to the display by exposure and the ACES
 * curve where the pipeline has one (ES 1.1 composites in the blending unit
 * and shows the linear radiance, clamped). */
static dg_volume_draw_desc fire_draw(dg_context *ctx, float exposure) {
    dg_volume_draw_desc d = look_draw();
    if (dg_context_backend(ctx) == DG_BACKEND_SHADER) {
        d.tone = DG_VOLUME_TONE_ACES;
        d.exposure = exposure;
    }
    return d;
}

static dg_result smoke_frame(dg_context *ctx, void *state, const dgs_params *p) {
    smoke_state *s = state;
    background(ctx);
    dg_result r = dg_volume_fill_smoke(s->vol, p->time);
    if (r != DG_OK) return r;
    dgs_orbit_camera(ctx, p, 0.6f + 0.5f * p->time, 0.25f, 2.0f);
    dg_volume_view v;
    memset(&v, 0, sizeof v); /* the context's camera */
    dg_volume_draw_desc d = lit_draw(ctx);
    return dg_volume_renderer_draw(s->renderer, s->vol, s->tf, &v, &d);
}

static dg_result fire_frame(dg_context *ctx, void *state, const dgs_params *p) {
    smoke_state *s = state;
    dg_clear(ctx, 0.10f, 0.10f, 0.14f, 1.0f); /* a night sky, not black: the gallery's stills stay readable */
    dg_result r = dg_volume_fill_smoke(s->vol, p->time);
    if (r != DG_OK) return r;
    dgs_orbit_camera(ctx, p, 0.4f + 0.3f * p->time, 0.15f, 1.6f); /* the whole flame, base included, large */
    dg_volume_view v;
    memset(&v, 0, sizeof v);
    dg_volume_draw_desc d = fire_draw(ctx, 3.0f);
    return dg_volume_renderer_draw(s->renderer, s->vol, s->tf, &v, &d);
}

static void smoke_destroy(dg_context *ctx, void *state) {
    (void)ctx;
    smoke_state *s = state;
    dg_mesh_destroy(s->suzanne);
    dg_volume_renderer_destroy(s->renderer);
    dg_transfer_function_destroy(s->tf);
    dg_volume_destroy(s->vol);
}

/* ---- smoke around Suzanne: scene depth compositing ------------------------ */

static dg_result depth_init(dg_context *ctx, void *state, const dgs_params *p) {
    smoke_state *s = state;
    dg_result r = smoke_setup(ctx, s, 64, false);
    if (r == DG_OK) r = dgs_load_suzanne(ctx, p, &s->suzanne);
    return r;
}

static dg_result depth_frame(dg_context *ctx, void *state, const dgs_params *p) {
    smoke_state *s = state;
    background(ctx);
    dgs_orbit_camera(ctx, p, 0.3f + 0.4f * p->time, 0.2f, 2.6f);
    dg_light light;
    memset(&light, 0, sizeof light);
    light.direction = dg_v3(-0.4f, -1.0f, -0.3f);
    light.ambient = dg_v3(0.15f, 0.15f, 0.18f);
    dg_set_light(ctx, &light);
    dg_material m = dg_material_default();
    m.diffuse = dg_v4(0.85f, 0.55f, 0.3f, 1.0f);
    m.specular = dg_v3(0.4f, 0.4f, 0.4f);
    dg_draw_desc dd;
    memset(&dd, 0, sizeof dd);
    dd.mesh = s->suzanne;
    dd.material = &m;
    dd.model = dg_mat4_mul(dg_mat4_translate(dg_v3(0.05f, -0.15f, 0.0f)), dg_mat4_scale(dg_v3(0.42f, 0.42f, 0.42f)));
    dg_result r = dg_draw(ctx, &dd);
    if (r == DG_OK) r = dg_volume_fill_smoke(s->vol, p->time);
    if (r != DG_OK) return r;
    dg_volume_view v;
    memset(&v, 0, sizeof v);
    v.model = dg_mat4_scale(dg_v3(1.9f, 1.9f, 1.9f));
    dg_volume_draw_desc d = lit_draw(ctx);
    d.depth = DG_VOLUME_DEPTH_FRAMEBUFFER;
    return dg_volume_renderer_draw(s->renderer, s->vol, s->tf, &v, &d);
}

/* ---- 3D smoke and fire from the fluid3d solver ---------------------------- */

typedef struct sim_state {
    dg_fluid3d *fluid;
    dg_volume *vol;
    dg_transfer_function *tf;
    dg_volume_renderer *renderer;
    int n[3];
    bool fire;
    int steps;
} sim_state;

static dg_result sim_setup(dg_context *ctx, sim_state *s, bool fire) {
    s->fire = fire;
    s->n[0] = 40;
    s->n[1] = 56;
    s->n[2] = 40;
    dg_fluid3d_desc fd = dg_fluid3d_desc_default();
    fd.width = s->n[0];
    fd.height = s->n[1];
    fd.depth = s->n[2];
    fd.engine = DG_FLUID3D_ENGINE_CPU;
    fd.params.vorticity = fire ? 0.4f : 0.4f;
    fd.params.buoyancy_temperature = fire ? 8.0f : 4.0f;
    fd.params.buoyancy_density = fire ? 0.5f : 1.0f;
    fd.params.temperature_dissipation = fire ? 2.5f : 0.3f;
    fd.params.density_dissipation = fire ? 0.4f : 0.05f;
    if (fire) {
        fd.params.burn_rate = 3.0f;
        fd.params.burn_heat = 2.0f;
        fd.params.burn_smoke = 0.6f;
        fd.params.ignition_temperature = 0.1f;
    }
    fd.params.open_faces = DG_FLUID3D_OPEN_ALL & ~DG_FLUID3D_OPEN_NEG_Y; /* smoke leaves by the top and sides */
    dg_result r = dg_fluid3d_create(NULL, &fd, &s->fluid);
    dg_volume_desc vd = {s->n[0], s->n[1], s->n[2], {0, 0, 0}, fire};
    if (r == DG_OK) r = dg_volume_create(&vd, &s->vol);
    /* blackbody: the burner's hottest gas (about 3) at x = 0.5 (3250 K) */
    dg_transfer_function_desc td = fire ? dg_transfer_function_fire(4.0f, 40.0f, 0.0f, 6.4f)
                                        : dg_transfer_function_smoke(3.0f);
    if (r == DG_OK) r = dg_transfer_function_create(&td, &s->tf);
    if (r == DG_OK) r = dg_volume_renderer_create(ctx, NULL, &s->renderer);
    return r;
}

static dg_result smoke3d_init(dg_context *ctx, void *state, const dgs_params *p) {
    (void)p;
    return sim_setup(ctx, state, false);
}
static dg_result fire3d_init(dg_context *ctx, void *state, const dgs_params *p) {
    (void)p;
    return sim_setup(ctx, state, true);
}

static dg_result sim_frame(dg_context *ctx, void *state, const dgs_params *p) {
    sim_state *s = state;
    /* steps of the solver up to this frame's time (the gallery renders
     * frames in order; a fixed step keeps the run deterministic) */
    const float dt = 1.0f / 30.0f;
    int target = 2 * (int)floorf(p->time / dt + 0.5f) + 2; /* simulated time runs at twice the scene's */
    dg_result r = DG_OK;
    while (s->steps < target && r == DG_OK) {
        dg_fluid3d_splat_desc sp;
        memset(&sp, 0, sizeof sp);
        float t = (float)s->steps * dt;
        sp.position = dg_v3(0.5f * s->n[0] + 3.0f * sinf(1.3f * t), 4.0f, 0.5f * s->n[2] + 3.0f * cosf(0.9f * t));
        sp.radius = 5.0f;
        sp.velocity = dg_v3(0.0f, 5.0f, 0.0f);
        if (s->fire) {
            sp.fuel = 0.8f;
            sp.temperature = 1.0f;
        } else {
            sp.density = 0.3f;
            sp.temperature = 0.6f;
        }
        r = dg_fluid3d_splat(s->fluid, &sp);
        if (r == DG_OK) r = dg_fluid3d_step(s->fluid, dt);
        s->steps++;
    }
    if (r != DG_OK) return r;
    size_t n = (size_t)s->n[0] * s->n[1] * s->n[2];
    r = dg_fluid3d_read(s->fluid, DG_FLUID3D_DENSITY, dg_volume_density(s->vol), n);
    if (r == DG_OK && s->fire) r = dg_fluid3d_read(s->fluid, DG_FLUID3D_TEMPERATURE, dg_volume_temperature(s->vol), n);
    if (r == DG_OK) r = dg_volume_touch(s->vol);
    if (r != DG_OK) return r;
    if (s->fire)
        dg_clear(ctx, 0.10f, 0.10f, 0.14f, 1.0f);
    else
        background(ctx);
    dgs_orbit_camera(ctx, p, 0.5f + 0.25f * p->time, 0.15f, 1.6f);
    dg_volume_view v;
    memset(&v, 0, sizeof v);
    dg_volume_draw_desc d = s->fire ? fire_draw(ctx, 2.0f) : lit_draw(ctx); /* fire lights itself */
    return dg_volume_renderer_draw(s->renderer, s->vol, s->tf, &v, &d);
}

static void sim_destroy(dg_context *ctx, void *state) {
    (void)ctx;
    sim_state *s = state;
    dg_volume_renderer_destroy(s->renderer);
    dg_transfer_function_destroy(s->tf);
    dg_volume_destroy(s->vol);
    dg_fluid3d_destroy(s->fluid);
}

/* ---- registry -------------------------------------------------------------- */

static const dgs_scene k_stages = {
    .name = "volume_shear_warp_stages",
    .title = "Shear-warp stages (Lacroute & Levoy 1994): after shear, the intermediate image of the composited "
             "sheared slices (left), and after warp, the final image (right); 64^3 smoke, CPU",
    .group = "volume",
    .profiles = DGS_ALL,
    .gallery_frames = 1,
    .state_size = sizeof(stages_state),
    .init = stages_init,
    .frame = stages_frame,
    .destroy = stages_destroy,
};

static const dgs_scene k_smoke = {
    .name = "volume_smoke_rotating",
    .title = "Procedural smoke, 64^3 and changing every frame, from a rotating camera: fixed-pipeline shear-warp "
             "on es1, ray marching with self-shadowing on es2/es3",
    .group = "volume",
    .profiles = DGS_ALL,
    .gallery_frames = 24,
    .gallery_save_every = 2,
    .animate = true,
    .state_size = sizeof(smoke_state),
    .init = smoke_init,
    .frame = smoke_frame,
    .destroy = smoke_destroy,
};

static const dgs_scene k_fire = {
    .name = "volume_fire_procedural",
    .title = "Procedural fire: emission from temperature through the fire transfer function (64^3)",
    .group = "volume",
    .profiles = DGS_ALL,
    .gallery_frames = 24,
    .gallery_save_every = 3,
    .animate = true,
    .state_size = sizeof(smoke_state),
    .init = fire_init,
    .frame = fire_frame,
    .destroy = smoke_destroy,
};

static const dgs_scene k_depth = {
    .name = "volume_smoke_suzanne_depth",
    .title = "Ray-marched smoke composited against the scene depth: Suzanne inside the plume (es3: depth copied to "
             "a texture; es2: 8 depth slabs)",
    .group = "volume",
    .profiles = DGS_SHADER,
    .gallery_frames = 16,
    .gallery_save_every = 2,
    .animate = true,
    .state_size = sizeof(smoke_state),
    .init = depth_init,
    .frame = depth_frame,
    .destroy = smoke_destroy,
};

static const dgs_scene k_smoke3d = {
    .name = "volume_smoke3d_solver",
    .title = "3D smoke from the fluid3d solver (CPU engine, 40x56x40), rendered by the backend's volume renderer",
    .group = "volume",
    .profiles = DGS_ALL,
    .gallery_frames = 36,
    .gallery_save_every = 3,
    .animate = true,
    .state_size = sizeof(sim_state),
    .init = smoke3d_init,
    .frame = sim_frame,
    .destroy = sim_destroy,
};

static const dgs_scene k_fire3d = {
    .name = "volume_fire3d_solver",
    .title = "3D fire from the fluid3d solver (fuel, temperature, smoke; CPU engine 40x56x40): emission by "
             "temperature",
    .group = "volume",
    .profiles = DGS_ALL,
    .gallery_frames = 36,
    .gallery_save_every = 3,
    .animate = true,
    .state_size = sizeof(sim_state),
    .init = fire3d_init,
    .frame = sim_frame,
    .destroy = sim_destroy,
};

void dgs_register_volume(void) {
    dgs_register(&k_stages);
    dgs_register(&k_smoke);
    dgs_register(&k_fire);
    dgs_register(&k_depth);
    dgs_register(&k_smoke3d);
    dgs_register(&k_fire3d);
}
