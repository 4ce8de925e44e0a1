/* fluid2d scenes: the classic DMGL figure (Suzanne turning and travelling
 * from right to left through bands of smoke, which it pushes aside), and a
 * fire. The GPU engine runs on es2/es3, the CPU engine on es1 (its fields
 * drawn through a texture); the engine is chosen by DG_FLUID2D_ENGINE_AUTO. */
#include "scene.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int grid_of(const dgs_params *p, int fallback) {
    if (p->controls && p->controls->grid_size >= 16 && p->controls->grid_size <= 1024) return p->controls->grid_size;
    return fallback;
}

static void apply_controls(dg_fluid2d_desc *d, const dgs_params *p) {
    const dgs_controls *c = p->controls;
    if (!c) return;
    if (c->pressure_iterations > 0) d->params.iterations = c->pressure_iterations;
    d->params.pressure = c->solver == 1 ? DG_FLUID2D_PRESSURE_MULTIGRID : DG_FLUID2D_PRESSURE_JACOBI;
    if (c->vorticity != 0) d->params.vorticity = c->vorticity > 0 ? c->vorticity : 0;
    d->storage = (dg_fluid2d_storage)c->storage;
}

/* Viewer: drag to push smoke, hold the fire key to add heat and fuel. */
static dg_result pointer_splat(dg_fluid2d *f, const dgs_params *p, dg_vec3 dye) {
    const dgs_controls *c = p->controls;
    if (!c || (!c->pointer_down && !c->add_fire)) return DG_OK;
    int w, h;
    dg_fluid2d_size(f, &w, &h);
    dg_fluid2d_splat_desc s;
    memset(&s, 0, sizeof s);
    s.position = (dg_vec2){c->pointer_x * (float)w, c->pointer_y * (float)h};
    s.radius = 0.03f * (float)w;
    float dt = p->dt > 0 ? p->dt : 1.0f / 30.0f;
    s.velocity = (dg_vec2){c->pointer_dx * (float)w / dt, c->pointer_dy * (float)h / dt};
    s.dye = c->pointer_down ? dye : dg_v3(0, 0, 0);
    if (c->add_fire) {
        s.temperature = 1.0f;
        s.fuel = 1.0f;
    }
    return dg_fluid2d_splat(f, &s);
}

/* ---- Suzanne pushing smoke ------------------------------------------------ */

typedef struct suz_state {
    dg_fluid2d *fluid;
    dg_mesh *suzanne;
    dg_mat4 prev_mvp;
    bool have_prev;
    int generation;
} suz_state;

static const float k_bg[3] = {0.07f, 0.08f, 0.11f};

static dg_result suz_make_fluid(dg_context *ctx, suz_state *s, const dgs_params *p) {
    dg_fluid2d_destroy(s->fluid);
    s->fluid = NULL;
    int n = grid_of(p, 128);
    dg_fluid2d_desc d = dg_fluid2d_desc_default();
    d.width = n;
    d.height = n;
    d.params.vorticity = 0.2f;
    d.params.velocity_dissipation = 0.3f;
    d.params.dye_dissipation = 0.02f;
    apply_controls(&d, p);
    dg_result r = dg_fluid2d_create(ctx, &d, &s->fluid);
    if (r != DG_OK) return r;
    /* Five horizontal bands of coloured smoke across the whole width. */
    size_t cells = (size_t)n * (size_t)n;
    float *dye = calloc(3 * cells, sizeof(float));
    if (!dye) return DG_ERR_OUT_OF_MEMORY;
    const float colors[5][3] = {{1.0f, 0.45f, 0.1f}, {0.2f, 0.8f, 0.7f}, {0.9f, 0.2f, 0.6f},
                                {0.9f, 0.85f, 0.2f}, {0.3f, 0.5f, 1.0f}};
    for (int j = 0; j < n; ++j) {
        float y = (j + 0.5f) / (float)n;
        int band = (int)floorf((y - 0.15f) / 0.14f);
        float in_band = (y - 0.15f) - 0.14f * (float)band;
        if (band < 0 || band > 4 || in_band > 0.09f) continue;
        for (int i = 0; i < n; ++i)
            for (int c = 0; c < 3; ++c) dye[3 * ((size_t)j * (size_t)n + (size_t)i) + (size_t)c] = 0.8f * colors[band][c];
    }
    r = dg_fluid2d_write(s->fluid, DG_FLUID2D_DYE, dye, 3 * cells);
    free(dye);
    s->have_prev = false;
    s->generation = p->controls ? p->controls->generation : 0;
    return r;
}

static dg_result suz_init(dg_context *ctx, void *state, const dgs_params *p) {
    suz_state *s = state;
    dg_result r = dgs_load_suzanne(ctx, p, &s->suzanne);
    if (r != DG_OK) return r;
    return suz_make_fluid(ctx, s, p);
}

static dg_result suz_frame(dg_context *ctx, void *state, const dgs_params *p) {
    suz_state *s = state;
    if (p->controls && p->controls->generation != s->generation) {
        dg_result r = suz_make_fluid(ctx, s, p);
        if (r != DG_OK) return r;
    }
    float dt = p->dt > 0 ? p->dt : 1.0f / 30.0f;
    /* Across the screen from right to left in the gallery's length (3 s),
     * turning about its vertical axis; in the viewer it keeps going round. */
    float period = p->frame_count > 1 ? (float)p->frame_count * dt : 3.0f;
    float u = fmodf(p->time / period, 1.0f);
    float x = 1.7f - 3.4f * u;
    dg_mat4 model = dg_mat4_mul(dg_mat4_translate(dg_v3(x, 0.0f, 0.0f)),
                                dg_mat4_rotate(dg_v3(0, 1, 0), -2.0f * DG_PI * u + 0.6f));
    model = dg_mat4_mul(model, dg_mat4_scale(dg_v3(0.8f, 0.8f, 0.8f)));
    dgs_orbit_camera(ctx, p, 0.0f, 0.0f, 4.5f);
    dg_mat4 view, proj;
    dg_get_camera(ctx, &view, &proj);
    dg_mat4 mvp = dg_mat4_mul(proj, dg_mat4_mul(view, model));
    if (!s->have_prev || u * period < dt * 0.5f) s->prev_mvp = mvp; /* a jump back to the right is not motion */
    dg_result r = dg_fluid2d_inject_mesh(s->fluid, dg_mesh_get_data(s->suzanne), s->prev_mvp, mvp, dt);
    if (r == DG_OK) r = pointer_splat(s->fluid, p, dg_v3(0.9f, 0.9f, 0.9f));
    if (r == DG_OK) r = dg_fluid2d_step(s->fluid, dt);
    if (r != DG_OK) return r;
    s->prev_mvp = mvp;
    s->have_prev = true;
    /* Background, the smoke layer over it, Suzanne in front. */
    dg_clear(ctx, k_bg[0], k_bg[1], k_bg[2], 1.0f);
    dg_fluid2d_render_desc rd;
    memset(&rd, 0, sizeof rd);
    rd.density_scale = 2.5f;
    rd.shade = true;
    if (dg_context_backend(ctx) == DG_BACKEND_SHADER) {
        /* light from the upper left: the smoke shades and shadows itself (ES 2+) */
        rd.light_direction = (dg_vec2){-0.45f, 1.0f};
        rd.rays = 0.55f;
    }
    r = dg_fluid2d_render(s->fluid, &rd);
    if (r != DG_OK) return r;
    dg_light light;
    memset(&light, 0, sizeof light);
    light.direction = dg_v3(-0.4f, -0.6f, -0.7f);
    light.ambient = dg_v3(0.2f, 0.2f, 0.22f);
    dg_set_light(ctx, &light);
    dg_material m = dg_material_default();
    m.diffuse = dg_v4(0.8f, 0.78f, 0.75f, 1.0f);
    m.specular = dg_v3(0.4f, 0.4f, 0.4f);
    m.shininess = 30.0f;
    dg_draw_desc dd;
    memset(&dd, 0, sizeof dd);
    dd.mesh = s->suzanne;
    dd.material = &m;
    dd.model = model;
    return dg_draw(ctx, &dd);
}

static void suz_destroy(dg_context *ctx, void *state) {
    (void)ctx;
    suz_state *s = state;
    dg_fluid2d_destroy(s->fluid);
    dg_mesh_destroy(s->suzanne);
}

static const dgs_scene k_suzanne = {
    .name = "fluid2d_suzanne",
    .title = "Stable Fluids: Suzanne turning from right to left pushes bands of smoke, lit from the upper left with light shafts on es2/es3 (GPU engine on es2/es3, CPU engine on es1)",
    .group = "fluid2d",
    .profiles = DGS_ALL,
    .gallery_frames = 90,
    .gallery_save_every = 3,
    .animate = true,
    .state_size = sizeof(suz_state),
    .init = suz_init,
    .frame = suz_frame,
    .destroy = suz_destroy,
};

/* ---- Fire ------------------------------------------------------------------ */

typedef struct fire_state {
    dg_fluid2d *fluid;
    int generation;
} fire_state;

static dg_result fire_make(dg_context *ctx, fire_state *s, const dgs_params *p) {
    dg_fluid2d_destroy(s->fluid);
    s->fluid = NULL;
    int n = grid_of(p, 128);
    dg_fluid2d_desc d = dg_fluid2d_desc_default();
    d.width = n;
    d.height = n;
    float k = (float)n / 128.0f; /* forces scale with the grid (cells/s^2) */
    d.params.vorticity = 0.35f;
    d.params.buoyancy_temperature = 30.0f * k;
    d.params.velocity_dissipation = 0.2f;
    d.params.temperature_dissipation = 3.0f;
    d.params.dye_dissipation = 0.25f;
    d.params.fuel_dissipation = 0.3f;
    d.params.burn_rate = 2.5f;
    d.params.ignition_temperature = 0.25f;
    d.params.burn_heat = 1.0f;
    d.params.burn_smoke = 0.6f;
    d.params.smoke_color = dg_v3(0.32f, 0.3f, 0.28f);
    d.params.open_edges = DG_FLUID2D_OPEN_ALL & ~DG_FLUID2D_OPEN_BOTTOM; /* hot gas leaves by the top and sides */
    apply_controls(&d, p);
    s->generation = p->controls ? p->controls->generation : 0;
    return dg_fluid2d_create(ctx, &d, &s->fluid);
}

static dg_result fire_init(dg_context *ctx, void *state, const dgs_params *p) { return fire_make(ctx, state, p); }

static dg_result fire_frame(dg_context *ctx, void *state, const dgs_params *p) {
    fire_state *s = state;
    if (p->controls && p->controls->generation != s->generation) {
        dg_result r = fire_make(ctx, s, p);
        if (r != DG_OK) return r;
    }
    int w, h;
    dg_fluid2d_size(s->fluid, &w, &h);
    float dt = p->dt > 0 ? p->dt : 1.0f / 30.0f;
    /* A burner: fuel with a little heat to light it, swaying gently. */
    dg_fluid2d_splat_desc sp;
    memset(&sp, 0, sizeof sp);
    sp.position = (dg_vec2){(0.5f + 0.04f * sinf(2.3f * p->time)) * (float)w, 0.09f * (float)h};
    sp.radius = 0.045f * (float)w;
    sp.velocity = (dg_vec2){0.0f, 0.15f * (float)h};
    sp.fuel = 0.3f;
    sp.temperature = 0.3f;
    dg_result r = dg_fluid2d_splat(s->fluid, &sp);
    if (r == DG_OK && ((int)(p->time * 7.0f) % 3) == 0) {
        /* an occasional gust from the side makes the flame lick */
        dg_fluid2d_splat_desc g;
        memset(&g, 0, sizeof g);
        g.position = (dg_vec2){0.3f * (float)w, 0.35f * (float)h};
        g.radius = 0.08f * (float)w;
        g.velocity = (dg_vec2){0.08f * (float)w * sinf(1.7f * p->time), 0.0f};
        r = dg_fluid2d_splat(s->fluid, &g);
    }
    if (r == DG_OK) r = pointer_splat(s->fluid, p, dg_v3(0.3f, 0.3f, 0.3f));
    if (r == DG_OK) r = dg_fluid2d_step(s->fluid, dt);
    if (r != DG_OK) return r;
    dg_clear(ctx, 0.10f, 0.10f, 0.14f, 1.0f); /* a night sky, not black: the still reads before the fire grows */
    dg_fluid2d_render_desc rd;
    memset(&rd, 0, sizeof rd);
    rd.density_scale = 3.0f;
    rd.fire_temperature = 1.6f;
    rd.fire_intensity = 1.1f;
    if (dg_context_backend(ctx) == DG_BACKEND_SHADER) {
        rd.bloom = 1.2f; /* the glow around the white-hot core (ES 2+) */
        rd.bloom_threshold = 0.55f;
        rd.bloom_radius = 3.0f;
    }
    return dg_fluid2d_render(s->fluid, &rd);
}

static void fire_destroy(dg_context *ctx, void *state) {
    (void)ctx;
    fire_state *s = state;
    dg_fluid2d_destroy(s->fluid);
}

static const dgs_scene k_fire = {
    .name = "fluid2d_fire",
    .title = "Stable Fluids fire: fuel burns above its ignition temperature into heat and smoke, blackbody emission, bloom on es2/es3",
    .group = "fluid2d",
    .profiles = DGS_ALL,
    .gallery_frames = 90,
    .gallery_save_every = 3,
    .animate = true,
    .state_size = sizeof(fire_state),
    .init = fire_init,
    .frame = fire_frame,
    .destroy = fire_destroy,
};

void dgs_register_fluid2d(void) {
    dgs_register(&k_suzanne);
    dgs_register(&k_fire);
}
