/* fluid3d scenes, rendered with the volume renderers (ray marching on the
 * shader backend, fixed-pipeline shear-warp on ES 1.1):
 *   fluid3d_smoke_gpu     rising smoke from a rotating view, simulated by the
 *                         GPU engine on es2 (half-float atlas) and es3 (3D
 *                         textures), by the CPU engine on es1;
 *   fluid3d_fire_obstacle fire (fuel burning into heat and smoke) rising
 *                         past a solid ball;
 *   fluid3d_suzanne       smoke pushed by a moving, turning Suzanne: the
 *                         mesh is voxelised every step with the velocity of
 *                         its previous and current transforms, and the smoke
 *                         is composited against the depth of the lit head.
 * The fields reach the renderers as floats: dg_fluid3d_read into the
 * dg_volume's arrays (see dmgl/fluid3d.h). With the case argument
 * "detail" (default off: the simulated grid as it is) fluid3d_smoke_gpu
 * and fluid3d_suzanne hand over the 2x render-time detail field instead
 * (dg_fluid3d_read_detail) in a volume of twice the grid per axis. */
#include "scene.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct f3s_state {
    dg_fluid3d *fluid;
    dg_volume *vol;
    dg_transfer_function *tf;
    dg_volume_renderer *renderer;
    dg_mesh *mesh;
    int n[3];
    int steps;
    float scale;          /* world size of the longest grid side */
    dg_mat4 prev_world;   /* Suzanne's world transform one step ago */
    dg_volume_shadow *smoke_shadow; /* the smoke's shadow on the scene (shader backend) */
    dg_mesh *floor;
    int detail;           /* render-time detail factor (case argument "detail"), 0: off */
} f3s_state;

#define F3S_DT (1.0f / 24.0f)

static dg_result common_setup(dg_context *ctx, f3s_state *s, const dg_fluid3d_desc *fd, bool temperature,
                              const dg_transfer_function_desc *td) {
    s->n[0] = fd->width;
    s->n[1] = fd->height;
    s->n[2] = fd->depth;
    dg_fluid3d_desc d = *fd;
    /* The GPU engine needs the context; on ES 1.1 AUTO gives the CPU engine. */
    dg_result r = dg_fluid3d_create(d.engine == DG_FLUID3D_ENGINE_CPU ? NULL : ctx, &d, &s->fluid);
    int k = s->detail > 1 ? s->detail : 1;
    dg_volume_desc vd = {k * s->n[0], k * s->n[1], k * s->n[2], {0, 0, 0}, temperature};
    if (r == DG_OK) r = dg_volume_create(&vd, &s->vol);
    if (r == DG_OK) r = dg_transfer_function_create(td, &s->tf);
    if (r == DG_OK) r = dg_volume_renderer_create(ctx, NULL, &s->renderer);
    return r;
}

/* Fields to the volume renderer's host volume. */
static dg_result hand_over(f3s_state *s) {
    size_t n = (size_t)s->n[0] * s->n[1] * s->n[2];
    if (s->detail > 1) {
        dg_fluid3d_detail_desc dd;
        memset(&dd, 0, sizeof dd);
        dd.factor = s->detail;
        dd.phase = 0.5f * (float)s->steps * F3S_DT; /* a new noise pattern every 2 s */
        n *= (size_t)(s->detail * s->detail * s->detail);
        dg_result r = dg_fluid3d_read_detail(s->fluid, DG_FLUID3D_DENSITY, &dd, dg_volume_density(s->vol), n);
        if (r == DG_OK && dg_volume_has_temperature(s->vol))
            r = dg_fluid3d_read_detail(s->fluid, DG_FLUID3D_TEMPERATURE, &dd, dg_volume_temperature(s->vol), n);
        if (r == DG_OK) r = dg_volume_touch(s->vol);
        return r;
    }
    dg_result r = dg_fluid3d_read(s->fluid, DG_FLUID3D_DENSITY, dg_volume_density(s->vol), n);
    if (r == DG_OK && dg_volume_has_temperature(s->vol))
        r = dg_fluid3d_read(s->fluid, DG_FLUID3D_TEMPERATURE, dg_volume_temperature(s->vol), n);
    if (r == DG_OK) r = dg_volume_touch(s->vol);
    return r;
}

static int steps_for(const dgs_params *p) { return (int)floorf(p->time / F3S_DT + 0.5f) + 1; }

static dg_volume_view volume_view(const f3s_state *s) {
    dg_volume_view v;
    memset(&v, 0, sizeof v);
    v.model = dg_mat4_scale(dg_v3(s->scale, s->scale, s->scale));
    return v;
}

static dg_volume_draw_desc smoke_light(dg_context *ctx) {
    dg_volume_draw_desc d;
    memset(&d, 0, sizeof d);
    d.edge_fade = 0.12f; /* no flat top or straight sides where the smoke meets the box */
    d.jitter = true;     /* no banding from the march's step */
    if (dg_context_backend(ctx) == DG_BACKEND_SHADER) {
        d.light_dir = dg_v3(-0.5f, -1.0f, -0.35f);
        d.ambient = dg_v3(0.3f, 0.32f, 0.38f);
        d.light_steps = 6;
    }
    return d;
}

static void f3s_destroy(dg_context *ctx, void *state) {
    f3s_state *s = state;
    dg_volume_renderer_destroy(s->renderer);
    dg_transfer_function_destroy(s->tf);
    dg_volume_destroy(s->vol);
    dg_fluid3d_destroy(s->fluid);
    dg_mesh_destroy(s->mesh);
    dg_set_volume_shadow(ctx, NULL);
    dg_volume_shadow_destroy(s->smoke_shadow);
    dg_mesh_destroy(s->floor);
}

/* ---- smoke on the GPU engine ---------------------------------------------- */

static dg_result smoke_init(dg_context *ctx, void *state, const dgs_params *p) {
    f3s_state *s = state;
    dg_fluid3d_desc fd = dg_fluid3d_desc_default();
    fd.width = 32;
    fd.height = 48;
    fd.depth = 32;
    fd.engine = DG_FLUID3D_ENGINE_AUTO;
    s->steps = -8; /* a plume already rising at the first frame */
    fd.params.buoyancy_temperature = 9.0f;
    fd.params.buoyancy_density = 0.6f;
    fd.params.vorticity = 3.0f;
    fd.params.temperature_dissipation = 0.3f;
    fd.params.open_faces = DG_FLUID3D_OPEN_ALL & ~DG_FLUID3D_OPEN_NEG_Y; /* smoke leaves by the top and sides */
    s->scale = 1.5f;
    dg_transfer_function_desc td = dg_transfer_function_smoke(6.0f);
    s->detail = p->arg && strstr(p->arg, "detail") ? 2 : 0;
    return common_setup(ctx, s, &fd, false, &td);
}

static dg_result smoke_frame(dg_context *ctx, void *state, const dgs_params *p) {
    f3s_state *s = state;
    dg_result r = DG_OK;
    for (int target = steps_for(p); s->steps < target && r == DG_OK; s->steps++) {
        float t = (float)s->steps * F3S_DT;
        dg_fluid3d_splat_desc sp;
        memset(&sp, 0, sizeof sp);
        sp.position = dg_v3(16.0f + 3.0f * sinf(2.1f * t), 4.0f, 16.0f + 3.0f * cosf(1.7f * t));
        sp.radius = 3.0f;
        sp.velocity = dg_v3(8.0f * cosf(3.3f * t), 14.0f, 8.0f * sinf(2.9f * t));
        sp.density = 0.6f;
        sp.temperature = 0.9f;
        r = dg_fluid3d_splat(s->fluid, &sp);
        if (r == DG_OK) r = dg_fluid3d_step(s->fluid, F3S_DT);
    }
    if (r == DG_OK) r = hand_over(s);
    if (r != DG_OK) return r;
    dg_clear(ctx, 0.09f, 0.10f, 0.13f, 1.0f);
    dgs_orbit_camera(ctx, p, 0.3f + 0.35f * p->time, 0.15f, 2.2f);
    dg_volume_view v = volume_view(s);
    dg_volume_draw_desc d = smoke_light(ctx);
    return dg_volume_renderer_draw(s->renderer, s->vol, s->tf, &v, &d);
}

/* ---- fire past a ball ------------------------------------------------------ */

static dg_result fire_init(dg_context *ctx, void *state, const dgs_params *p) {
    (void)p;
    f3s_state *s = state;
    dg_fluid3d_desc fd = dg_fluid3d_desc_default();
    fd.width = 36;
    fd.height = 56;
    fd.depth = 36;
    fd.engine = DG_FLUID3D_ENGINE_CPU;
    fd.params.advection = DG_FLUID3D_ADVECT_MACCORMACK;
    fd.params.buoyancy_temperature = 14.0f;
    fd.params.buoyancy_density = 0.4f;
    fd.params.vorticity = 2.5f;
    fd.params.temperature_dissipation = 1.5f;
    fd.params.density_dissipation = 0.3f;
    fd.params.burn_rate = 3.0f;
    fd.params.ignition_temperature = 0.15f;
    fd.params.burn_heat = 2.0f;
    fd.params.burn_smoke = 0.5f;
    fd.params.open_faces = DG_FLUID3D_OPEN_ALL & ~DG_FLUID3D_OPEN_NEG_Y; /* smoke leaves by the top and sides */
    s->scale = 1.6f;
    /* blackbody: the burners' hottest gas (about 2.4) at x = 0.5 (3250 K,
     * yellow), the cooling plume through orange and red to dark soot */
    dg_transfer_function_desc td = dg_transfer_function_fire(6.0f, 40.0f, 0.0f, 4.8f);
    dg_result r = common_setup(ctx, s, &fd, true, &td);
    if (r != DG_OK) return r;
    /* A ball of radius 5 cells, 12 cells above the burner. */
    size_t cells = (size_t)fd.width * fd.height * fd.depth;
    uint8_t *solid = (uint8_t *)calloc(cells, 1);
    if (!solid) return DG_ERR_OUT_OF_MEMORY;
    for (int z = 0; z < fd.depth; z++)
        for (int y = 0; y < fd.height; y++)
            for (int x = 0; x < fd.width; x++) {
                float dx = x + 0.5f - 18.0f, dy = y + 0.5f - 22.0f, dz = z + 0.5f - 18.0f;
                if (dx * dx + dy * dy + dz * dz < 25.0f) solid[x + fd.width * (y + (size_t)fd.height * z)] = 1;
            }
    r = dg_fluid3d_set_obstacles(s->fluid, solid, NULL);
    free(solid);
    if (r != DG_OK) return r;
    dg_mesh_data ball;
    r = dg_mesh_data_sphere(1.0f, 32, 16, &ball);
    if (r == DG_OK) r = dg_mesh_create(ctx, &ball, &s->mesh);
    dg_mesh_data_free(&ball);
    return r;
}

/* Grid position -> world, for a volume of `scale` on its longest side. */
static dg_vec3 grid_to_world(const f3s_state *s, dg_vec3 g) {
    float m = (float)(s->n[0] > s->n[1] ? (s->n[0] > s->n[2] ? s->n[0] : s->n[2]) : (s->n[1] > s->n[2] ? s->n[1] : s->n[2]));
    float k = s->scale / m;
    return dg_v3((g.x - 0.5f * s->n[0]) * k, (g.y - 0.5f * s->n[1]) * k, (g.z - 0.5f * s->n[2]) * k);
}

static dg_result draw_ball(dg_context *ctx, const f3s_state *s, dg_vec3 centre_grid, float radius_grid, dg_vec4 colour) {
    dg_light light;
    memset(&light, 0, sizeof light);
    light.type = DG_LIGHT_DIRECTIONAL;
    light.direction = dg_v3(-0.4f, -1.0f, -0.3f);
    light.color = dg_v3(1.0f, 0.85f, 0.7f);
    light.ambient = dg_v3(0.2f, 0.12f, 0.08f);
    dg_set_light(ctx, &light);
    dg_material m = dg_material_default();
    m.diffuse = colour;
    dg_draw_desc dd;
    memset(&dd, 0, sizeof dd);
    dd.mesh = s->mesh;
    dd.material = &m;
    float m_ = (float)(s->n[0] > s->n[1] ? s->n[0] : s->n[1]);
    if ((float)s->n[2] > m_) m_ = (float)s->n[2];
    float r = radius_grid * s->scale / m_;
    dd.model = dg_mat4_mul(dg_mat4_translate(grid_to_world(s, centre_grid)), dg_mat4_scale(dg_v3(r, r, r)));
    return dg_draw(ctx, &dd);
}

static dg_result fire_frame(dg_context *ctx, void *state, const dgs_params *p) {
    f3s_state *s = state;
    dg_result r = DG_OK;
    for (int target = steps_for(p); s->steps < target && r == DG_OK; s->steps++) {
        float t = (float)s->steps * F3S_DT;
        /* Three burners flickering around the centre. */
        for (int b = 0; b < 3 && r == DG_OK; b++) {
            float a = 2.0944f * (float)b + 0.4f * sinf(3.0f * t + (float)b);
            dg_fluid3d_splat_desc sp;
            memset(&sp, 0, sizeof sp);
            sp.position = dg_v3(18.0f + 4.0f * cosf(a), 4.0f, 18.0f + 4.0f * sinf(a));
            sp.radius = 2.5f;
            sp.velocity = dg_v3(0.0f, 8.0f, 0.0f);
            sp.fuel = 0.9f;
            sp.temperature = 0.6f;
            r = dg_fluid3d_splat(s->fluid, &sp);
        }
        if (r == DG_OK) r = dg_fluid3d_step(s->fluid, F3S_DT);
    }
    if (r == DG_OK) r = hand_over(s);
    if (r != DG_OK) return r;
    dg_clear(ctx, 0.10f, 0.10f, 0.14f, 1.0f); /* a night sky, not black */
    dgs_orbit_camera(ctx, p, 0.6f + 0.2f * p->time, 0.12f, 2.0f);
    r = draw_ball(ctx, s, dg_v3(18.0f, 22.0f, 18.0f), 4.8f, dg_v4(0.45f, 0.42f, 0.4f, 1.0f));
    if (r != DG_OK) return r;
    dg_volume_view v = volume_view(s);
    dg_volume_draw_desc d;
    memset(&d, 0, sizeof d); /* fire lights itself */
    d.edge_fade = 0.12f;
    d.jitter = true;
    if (dg_context_backend(ctx) == DG_BACKEND_SHADER) {
        d.depth = DG_VOLUME_DEPTH_FRAMEBUFFER;
        /* blackbody radiance to the display (ES 1.1 shows it linear, clamped) */
        d.tone = DG_VOLUME_TONE_ACES;
        d.exposure = 2.0f;
    }
    return dg_volume_renderer_draw(s->renderer, s->vol, s->tf, &v, &d);
}

/* ---- smoke around a moving Suzanne ----------------------------------------- */

/* Suzanne's world transform at time t: sweeping from right to left and back
 * through the smoke, turning as she goes; fast enough (up to 19 cells/s,
 * against the 5 cells/s the curtain is launched with) that her wake shows. */
static dg_mat4 suzanne_world(float t) {
    float x = 0.4f * cosf(1.6f * t), yaw = -0.8f * sinf(1.6f * t);
    return dg_mat4_mul(dg_mat4_translate(dg_v3(x, -0.2f, 0.0f)),
                       dg_mat4_mul(dg_mat4_rotate(dg_v3(0, 1, 0), yaw), dg_mat4_scale(dg_v3(0.3f, 0.3f, 0.3f))));
}

/* World -> grid space of the simulation. */
static dg_mat4 world_to_grid(const f3s_state *s) {
    float m = (float)(s->n[0] > s->n[1] ? (s->n[0] > s->n[2] ? s->n[0] : s->n[2]) : (s->n[1] > s->n[2] ? s->n[1] : s->n[2]));
    float k = m / s->scale;
    return dg_mat4_mul(dg_mat4_translate(dg_v3(0.5f * s->n[0], 0.5f * s->n[1], 0.5f * s->n[2])), dg_mat4_scale(dg_v3(k, k, k)));
}

static dg_result suzanne_init(dg_context *ctx, void *state, const dgs_params *p) {
    f3s_state *s = state;
    dg_fluid3d_desc fd = dg_fluid3d_desc_default();
    fd.width = 48;
    fd.height = 40;
    fd.depth = 32;
    fd.engine = DG_FLUID3D_ENGINE_CPU;
    fd.params.buoyancy_temperature = 3.0f;
    fd.params.buoyancy_density = 0.3f;
    fd.params.vorticity = 1.5f;
    fd.params.temperature_dissipation = 0.5f;
    fd.params.density_dissipation = 0.08f;
    fd.params.open_faces = DG_FLUID3D_OPEN_ALL & ~DG_FLUID3D_OPEN_NEG_Y; /* smoke leaves by the top and sides */
    s->scale = 1.6f;
    dg_transfer_function_desc td = dg_transfer_function_smoke(4.0f);
    s->detail = p->arg && strstr(p->arg, "detail") ? 2 : 0;
    dg_result r = common_setup(ctx, s, &fd, false, &td);
    if (r == DG_OK) r = dgs_load_suzanne(ctx, p, &s->mesh);
    if (r == DG_OK && dg_context_backend(ctx) == DG_BACKEND_SHADER) {
        /* a floor under the curtain, darkened by the smoke's shadow */
        dg_mesh_data pd;
        r = dg_volume_shadow_create(ctx, NULL, &s->smoke_shadow);
        if (r == DG_OK) r = dg_mesh_data_plane(3.0f, 1, 1.0f, &pd);
        if (r == DG_OK) {
            r = dg_mesh_create(ctx, &pd, &s->floor);
            dg_mesh_data_free(&pd);
        }
    }
    /* Start 1.5 s earlier, so the curtain of smoke stands at the first frame. */
    s->steps = -36;
    s->prev_world = suzanne_world((float)(s->steps - 1) * F3S_DT);
    return r;
}

static dg_result suzanne_frame(dg_context *ctx, void *state, const dgs_params *p) {
    f3s_state *s = state;
    dg_result r = DG_OK;
    const dg_mesh_data *md = dg_mesh_get_data(s->mesh);
    dg_mat4 g = world_to_grid(s);
    for (int target = steps_for(p); s->steps < target && r == DG_OK; s->steps++) {
        float t = (float)s->steps * F3S_DT;
        /* A wide curtain of smoke rising from the floor. */
        for (int i = 0; i < 4 && r == DG_OK; i++) {
            dg_fluid3d_splat_desc sp;
            memset(&sp, 0, sizeof sp);
            sp.position = dg_v3(9.0f + 10.0f * (float)i + 2.0f * sinf(1.7f * t + (float)i), 3.0f, 16.0f);
            sp.radius = 2.5f;
            sp.velocity = dg_v3(0.0f, 5.0f, 0.0f);
            sp.density = 0.3f;
            sp.temperature = 0.4f;
            r = dg_fluid3d_splat(s->fluid, &sp);
        }
        dg_mat4 now = suzanne_world(t);
        if (r == DG_OK) r = dg_fluid3d_inject_mesh(s->fluid, md, dg_mat4_mul(g, s->prev_world), dg_mat4_mul(g, now), F3S_DT);
        s->prev_world = now;
        if (r == DG_OK) r = dg_fluid3d_step(s->fluid, F3S_DT);
    }
    if (r == DG_OK) r = hand_over(s);
    if (r != DG_OK) return r;
    dg_clear(ctx, 0.10f, 0.11f, 0.14f, 1.0f);
    dgs_orbit_camera(ctx, p, 0.2f, 0.15f, 2.1f);
    dg_light light;
    memset(&light, 0, sizeof light);
    light.type = DG_LIGHT_DIRECTIONAL;
    light.direction = dg_v3(-0.5f, -1.0f, -0.35f);
    light.color = dg_v3(1.0f, 1.0f, 1.0f);
    light.ambient = dg_v3(0.18f, 0.18f, 0.22f);
    dg_set_light(ctx, &light);
    dg_volume_view v = volume_view(s);
    if (s->smoke_shadow) {
        /* the smoke's deep opacity map from the light: the floor and
         * Suzanne darken under the curtain */
        r = dg_volume_shadow_update(s->smoke_shadow, s->vol, s->tf, &v.model, light.direction);
        if (r == DG_OK) r = dg_set_volume_shadow(ctx, s->smoke_shadow);
        dg_material fm = dg_material_default();
        fm.diffuse = dg_v4(0.55f, 0.55f, 0.6f, 1.0f);
        dg_draw_desc fd;
        memset(&fd, 0, sizeof fd);
        fd.mesh = s->floor;
        fd.material = &fm;
        fd.model = dg_mat4_translate(dg_v3(0.0f, -0.5f * s->scale * (float)s->n[1] / (float)s->n[0], 0.0f));
        if (r == DG_OK) r = dg_draw(ctx, &fd);
        if (r != DG_OK) return r;
    }
    dg_material m = dg_material_default();
    m.diffuse = dg_v4(0.85f, 0.55f, 0.3f, 1.0f);
    m.specular = dg_v3(0.35f, 0.35f, 0.35f);
    dg_draw_desc dd;
    memset(&dd, 0, sizeof dd);
    dd.mesh = s->mesh;
    dd.material = &m;
    dd.model = s->prev_world;
    r = dg_draw(ctx, &dd);
    if (r == DG_OK) r = dg_set_volume_shadow(ctx, NULL); /* only the floor and Suzanne take it */
    if (r != DG_OK) return r;
    dg_volume_draw_desc d = smoke_light(ctx);
    if (dg_context_backend(ctx) == DG_BACKEND_SHADER) d.depth = DG_VOLUME_DEPTH_FRAMEBUFFER;
    return dg_volume_renderer_draw(s->renderer, s->vol, s->tf, &v, &d);
}

/* ---- registry ---------------------------------------------------------------- */

static const dgs_scene k_smoke = {
    .name = "fluid3d_smoke_gpu",
    .title = "3D smoke from a rotating view, 32x48x32: simulated on the GPU engine (slice atlas: float on es3, "
             "half float on es2; es1: CPU engine), ray marched / shear-warped",
    .group = "volume",
    .profiles = DGS_ALL,
    .gallery_frames = 48,
    .gallery_save_every = 4,
    .animate = true,
    .state_size = sizeof(f3s_state),
    .init = smoke_init,
    .frame = smoke_frame,
    .destroy = f3s_destroy,
};

static const dgs_scene k_fire = {
    .name = "fluid3d_fire_obstacle",
    .title = "3D fire (fuel burning into heat and smoke, MacCormack advection) rising past a solid ball, "
             "36x56x36 CPU engine",
    .group = "volume",
    .profiles = DGS_ALL,
    .gallery_frames = 48,
    .gallery_save_every = 4,
    .animate = true,
    .state_size = sizeof(f3s_state),
    .init = fire_init,
    .frame = fire_frame,
    .destroy = f3s_destroy,
};

static const dgs_scene k_suzanne = {
    .name = "fluid3d_suzanne",
    .title = "Smoke pushed by a moving Suzanne: the mesh voxelised every step with the velocity of its previous and "
             "current transforms (48x40x32 CPU engine); smoke composited against the head's depth, and its shadow "
             "(deep opacity map) on the floor and the head, on es2/es3",
    .group = "volume",
    .profiles = DGS_ALL,
    .gallery_frames = 48,
    .gallery_save_every = 4,
    .animate = true,
    .state_size = sizeof(f3s_state),
    .init = suzanne_init,
    .frame = suzanne_frame,
    .destroy = f3s_destroy,
};

void dgs_register_fluid3d(void) {
    dgs_register(&k_smoke);
    dgs_register(&k_fire);
    dgs_register(&k_suzanne);
}
