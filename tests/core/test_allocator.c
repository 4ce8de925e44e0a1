/* dg_set_allocator: with a counting hook installed before the first context,
 * every module's allocations come from the hook and go back to it: a
 * workload over the context, meshes, textures, images, model loading, every
 * effect, both fluid engines in 2D and 3D and the volume renderers must show
 * allocations from each module and, once everything is destroyed, none
 * outstanding (blocks or bytes). The hook marks its blocks, so that a block
 * it did not make reaching its free, or one freed twice, is caught; a block
 * it made that reached plain free() aborts the test. The hook off again,
 * malloc serves. dg_set_assert_hook: a failed internal check reaches the
 * hook with its expression, file and line. */
#include "dgtest.h"

#include "core/internal.h"
#include "dmgl/dmgl.h"
#include "dmgl/hooks.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAGIC 0x44474d4cu /* "DGML" */

typedef struct counts {
    long allocs, frees, live, foreign;
    size_t bytes, live_bytes;
} counts;

typedef union header {
    struct {
        unsigned magic;
        size_t size;
    } h;
    max_align_t align;
} header;

static void *count_alloc(size_t size, void *user) {
    counts *c = user;
    header *b = malloc(sizeof *b + size);
    if (!b) return NULL;
    b->h.magic = MAGIC;
    b->h.size = size;
    c->allocs++;
    c->live++;
    c->bytes += size;
    c->live_bytes += size;
    return b + 1;
}

static void count_free(void *p, void *user) {
    counts *c = user;
    header *b = (header *)p - 1;
    if (b->h.magic != MAGIC) { /* not ours (or freed twice): leak it rather than corrupt the heap */
        c->foreign++;
        return;
    }
    b->h.magic = 0;
    c->frees++;
    c->live--;
    c->live_bytes -= b->h.size;
    free(b);
}

static counts g_counts;

/* Allocations seen by the hook while one module's part of the workload ran. */
static long g_phase_start;
static void phase_begin(void) { g_phase_start = g_counts.allocs; }
static void phase_end(const char *module, bool expect) {
    long n = g_counts.allocs - g_phase_start;
    printf("  %-22s %5ld allocations through the hook\n", module, n);
    if (expect) DGT_CHECK_MSG(n > 0, "%s allocates through the hook (%ld blocks)", module, n);
}

static const dg_mat4 k_zero; /* all zeros: identity model */

static void draw_mesh(dg_context *ctx, const dg_mesh *mesh) {
    DGT_CHECK_OK(dg_draw(ctx, &(dg_draw_desc){.mesh = mesh, .model = k_zero}));
}

/* Context, meshes, textures, render targets, read-back. */
static void core_workload(dg_context *ctx, dg_mesh **sphere) {
    phase_begin();
    dg_mesh_data md;
    DGT_CHECK_OK(dg_mesh_data_sphere(1.0f, 12, 8, &md));
    DGT_CHECK_OK(dg_mesh_create(ctx, &md, sphere));
    dg_mesh_data_free(&md);
    dg_mesh_data box;
    DGT_CHECK_OK(dg_mesh_data_cube(1, &box));
    dg_mesh *m = NULL;
    DGT_CHECK_OK(dg_mesh_create(ctx, &box, &m));
    dg_mesh_data_free(&box);
    dg_clear(ctx, 0, 0, 0, 1);
    draw_mesh(ctx, *sphere);
    dg_mesh_destroy(m);
    phase_end("mesh", true);

    phase_begin();
    dg_texture_desc td = {.width = 8, .height = 8};
    dg_texture *t = NULL;
    uint8_t px[8 * 8 * 4];
    memset(px, 200, sizeof px);
    DGT_CHECK_OK(dg_texture_create(ctx, &td, &t));
    DGT_CHECK_OK(dg_texture_update(t, 0, px));
    dg_texture_destroy(t);
    dg_render_target *rt = NULL;
    DGT_CHECK_OK(dg_render_target_create(ctx, &(dg_render_target_desc){.width = 16, .height = 16}, &rt));
    DGT_CHECK_OK(dg_render_target_bind(rt));
    dg_clear(ctx, 1, 0, 0, 1);
    dg_context_bind_default(ctx);
    dg_render_target_destroy(rt);
    dg_image img;
    DGT_CHECK_OK(dg_read_pixels(ctx, 0, 0, 16, 16, &img));
    dg_image_free(&img);
    phase_end("texture", true);
}

/* Images (generated, PNG written and read back) and model files. */
static void file_workload(void) {
    phase_begin();
    dg_image chk, back, copy;
    const uint8_t a[4] = {255, 0, 0, 255}, b[4] = {0, 0, 255, 255};
    DGT_CHECK_OK(dg_image_checker(16, 16, 4, a, b, &chk));
    char path[1024];
    snprintf(path, sizeof path, "%s/allocator_checker.png", dgt_out_dir());
    DGT_CHECK_OK(dg_image_save_png(&chk, path));
    DGT_CHECK_OK(dg_image_load(path, 4, &back));
    DGT_CHECK_OK(dg_image_copy(&back, &copy));
    DGT_CHECK_MSG(back.pixels && memcmp(chk.pixels, back.pixels, 16 * 16 * 4) == 0, "the PNG reads back as written");
    dg_image_free(&chk);
    dg_image_free(&back);
    dg_image_free(&copy);
    phase_end("image", true);

    phase_begin();
    dg_mesh_data obj;
    DGT_CHECK_OK(dg_model_load(dgt_asset_path("models/suzanne.obj"), NULL, &obj));
    DGT_CHECK(obj.vertex_count > 0);
    dg_mesh_data_free(&obj);
    if (dg_model_loading_available()) { /* assimp's own memory is its own; what DMGL copies out is ours */
        dg_mesh_data glb;
        DGT_CHECK_OK(dg_model_load(dgt_asset_path("models/suzanne.glb"), NULL, &glb));
        dg_mesh_data_free(&glb);
    }
    phase_end("model", true);
}

static void envmap_scene(dg_context *ctx, const dg_mat4 *view, const dg_mat4 *proj, void *user) {
    (void)view;
    (void)proj;
    draw_mesh(ctx, user);
}

static void effects_workload(dg_context *ctx, dg_mesh *sphere) {
    const dg_caps *caps = dg_context_caps(ctx);
    const bool shader = dgt_profile() != DG_PROFILE_ES1;
    /* Fog has no object: on the shader backend its draw builds the lit
     * program's fog variant; glFog (ES 1.1) allocates nothing. */
    phase_begin();
    DGT_CHECK_OK(dg_set_fog(ctx, &(dg_fog){.mode = DG_FOG_LINEAR, .start = 1, .end = 6}));
    draw_mesh(ctx, sphere);
    DGT_CHECK_OK(dg_set_fog(ctx, NULL));
    phase_end("fog", shader);

    phase_begin();
    if (caps->cube_map) {
        dg_envmap *env = NULL;
        DGT_CHECK_OK(dg_envmap_create(ctx,
                                      &(dg_envmap_desc){.kind = DG_ENVMAP_CUBE, .dynamic = true, .size = 16,
                                                        .draw_scene = envmap_scene, .user = sphere},
                                      &env));
        DGT_CHECK_OK(dg_envmap_update(env, dg_v3(0, 0, 2)));
        DGT_CHECK_OK(dg_envmap_draw_background(ctx, env));
        DGT_CHECK_OK(dg_draw(ctx, &(dg_draw_desc){.mesh = sphere, .envmap = env}));
        dg_envmap_destroy(env);
    }
    dg_image sky;
    const uint8_t top[4] = {90, 120, 255, 255}, bottom[4] = {40, 30, 20, 255};
    DGT_CHECK_OK(dg_image_gradient(32, 16, top, bottom, &sky));
    dg_envmap *sph = NULL;
    DGT_CHECK_OK(dg_envmap_create(ctx, &(dg_envmap_desc){.kind = DG_ENVMAP_SPHERE, .image = &sky}, &sph));
    DGT_CHECK_OK(dg_draw(ctx, &(dg_draw_desc){.mesh = sphere, .envmap = sph}));
    dg_envmap_destroy(sph);
    dg_image_free(&sky);
    phase_end("envmap", true);

    phase_begin();
    dg_image hm;
    DGT_CHECK_OK(dg_image_noise(16, 16, 2, 7, &hm));
    dg_bumpmap *bump = NULL;
    DGT_CHECK_OK(dg_bumpmap_create(ctx, &(dg_bumpmap_desc){.height_map = &hm}, &bump));
    DGT_CHECK_OK(dg_draw(ctx, &(dg_draw_desc){.mesh = sphere, .bump = bump}));
    dg_bumpmap_destroy(bump);
    dg_image_free(&hm);
    phase_end("bump", true);

    phase_begin();
    dg_shadow_caster caster = {.mesh = sphere, .closed = true};
    dg_shadow_receiver floor = {.plane = dg_plane_from_point_normal(dg_v3(0, -1.2f, 0), dg_v3(0, 1, 0)),
                                .origin = {-2, -1.2f, 2}, .edge_u = {4, 0, 0}, .edge_v = {0, 0, -4}};
    DGT_CHECK_OK(dg_draw_planar_shadows(ctx, &(dg_planar_shadow_desc){.casters = &caster, .caster_count = 1,
                                                                       .receivers = &floor, .receiver_count = 1}));
    phase_end("shadow (planar)", shader);

    phase_begin();
    if (shader) {
        dg_shadow_map *map = NULL;
        DGT_CHECK_OK(dg_shadow_map_create(ctx, &(dg_shadow_map_desc){.size = 64}, &map));
        DGT_CHECK_OK(dg_shadow_map_render(map, &(dg_shadow_view){.radius = 2}, &caster, 1));
        DGT_CHECK_OK(dg_set_shadow_map(ctx, map));
        draw_mesh(ctx, sphere);
        DGT_CHECK_OK(dg_set_shadow_map(ctx, NULL));
        dg_shadow_map_destroy(map);
    }
    phase_end("shadow map", shader);

    phase_begin();
    dg_texture *slide = NULL;
    DGT_CHECK_OK(dg_texture_create(ctx, &(dg_texture_desc){.width = 8, .height = 8}, &slide));
    dg_projector *proj = NULL;
    DGT_CHECK_OK(dg_projector_create(
        ctx, &(dg_projector_desc){.position = {0, 0, 3}, .fovy_deg = 40, .aspect = 1, .slide = slide}, &proj));
    DGT_CHECK_OK(dg_draw(ctx, &(dg_draw_desc){.mesh = sphere, .projector = proj}));
    dg_projector_destroy(proj);
    dg_texture_destroy(slide);
    phase_end("projector", true);

    phase_begin();
    const dg_vec3 pos[3] = {{-0.5f, 0, 0}, {0, 0, 0}, {0.5f, 0, 0}};
    dg_billboard_batch *bb = NULL;
    DGT_CHECK_OK(dg_billboard_batch_create(ctx, &(dg_billboard_batch_desc){.capacity = 64}, &bb));
    DGT_CHECK_OK(dg_billboard_batch_set(bb, 3, &(dg_billboard_data){.positions = pos, .size = {0.3f, 0.3f}}));
    DGT_CHECK_OK(dg_billboard_batch_draw(bb, &(dg_billboard_draw_desc){.sort = true}));
    dg_billboard_batch_destroy(bb);
    dg_image cells[2];
    const uint8_t white[4] = {255, 255, 255, 255}, clear[4] = {0, 0, 0, 0};
    DGT_CHECK_OK(dg_image_checker(8, 8, 2, white, clear, &cells[0]));
    DGT_CHECK_OK(dg_image_checker(8, 8, 4, white, clear, &cells[1]));
    dg_sprite_atlas *atlas = NULL;
    DGT_CHECK_OK(dg_sprite_atlas_create(ctx, &(dg_sprite_atlas_desc){.cells = cells, .cell_count = 2}, &atlas));
    dg_sprite_atlas_destroy(atlas);
    dg_image_free(&cells[0]);
    dg_image_free(&cells[1]);
    phase_end("billboard", true);
}

static void fluid_workload(dg_context *ctx) {
    const bool shader = dgt_profile() != DG_PROFILE_ES1;
    dg_mesh_data box;
    DGT_CHECK_OK(dg_mesh_data_cube(0.2f, &box));
    for (int e = 0; e < 2; ++e) {
        bool gpu = e == 1;
        if (gpu && !shader) continue;
        phase_begin();
        dg_fluid2d_desc d = dg_fluid2d_desc_default();
        d.width = d.height = 16;
        d.engine = gpu ? DG_FLUID2D_ENGINE_GPU : DG_FLUID2D_ENGINE_CPU;
        dg_fluid2d *f = NULL;
        DGT_CHECK_OK(dg_fluid2d_create(ctx, &d, &f));
        if (f) {
            uint8_t solid[16 * 16] = {0};
            solid[5 * 16 + 5] = 1;
            DGT_CHECK_OK(dg_fluid2d_set_obstacles(f, solid, NULL));
            DGT_CHECK_OK(dg_fluid2d_splat(f, &(dg_fluid2d_splat_desc){.position = {8, 4}, .radius = 2,
                                                                       .velocity = {0, 5}, .dye = {1, 1, 1},
                                                                       .temperature = 1, .fuel = 1}));
            dg_mat4 mvp = dg_mat4_translate(dg_v3(0, 0, 0.5f)); /* in front of the eye (w = 1) */
            DGT_CHECK_OK(dg_fluid2d_inject_mesh(f, &box, mvp, mvp, 0.05f));
            DGT_CHECK_OK(dg_fluid2d_step(f, 0.05f));
            DGT_CHECK_OK(dg_fluid2d_step(f, 0.05f));
            float dye[16 * 16 * 3];
            DGT_CHECK_OK(dg_fluid2d_read(f, DG_FLUID2D_DYE, dye, 16 * 16 * 3));
            DGT_CHECK_OK(dg_fluid2d_write(f, DG_FLUID2D_DYE, dye, 16 * 16 * 3));
            DGT_CHECK_OK(dg_fluid2d_render(f, NULL));
            dg_fluid2d_destroy(f);
        }
        phase_end(gpu ? "fluid2d (GPU engine)" : "fluid2d (CPU engine)", true);
    }
    for (int e = 0; e < 2; ++e) {
        bool gpu = e == 1;
        if (gpu && !shader) continue;
        phase_begin();
        dg_fluid3d_desc d = dg_fluid3d_desc_default();
        d.width = d.height = d.depth = 8;
        d.engine = gpu ? DG_FLUID3D_ENGINE_GPU : DG_FLUID3D_ENGINE_CPU;
        dg_fluid3d *f = NULL;
        DGT_CHECK_OK(dg_fluid3d_create(ctx, &d, &f));
        if (f) {
            uint8_t solid[8 * 8 * 8] = {0};
            solid[4 + 8 * (2 + 8 * 4)] = 1;
            DGT_CHECK_OK(dg_fluid3d_set_obstacles(f, solid, NULL));
            DGT_CHECK_OK(dg_fluid3d_splat(f, &(dg_fluid3d_splat_desc){.position = {4, 2, 4}, .radius = 2,
                                                                       .velocity = {0, 4, 0}, .density = 1,
                                                                       .temperature = 1, .fuel = 1}));
            dg_mat4 model = dg_mat4_mul(dg_mat4_translate(dg_v3(4, 5, 4)), dg_mat4_scale(dg_v3(10, 10, 10)));
            DGT_CHECK_OK(dg_fluid3d_inject_mesh(f, &box, model, model, 0.05f));
            DGT_CHECK_OK(dg_fluid3d_step(f, 0.05f));
            DGT_CHECK_OK(dg_fluid3d_step(f, 0.05f));
            float dens[8 * 8 * 8];
            DGT_CHECK_OK(dg_fluid3d_read(f, DG_FLUID3D_DENSITY, dens, 8 * 8 * 8));
            DGT_CHECK_OK(dg_fluid3d_write(f, DG_FLUID3D_DENSITY, dens, 8 * 8 * 8));
            dg_fluid3d_destroy(f);
        }
        phase_end(gpu ? "fluid3d (GPU engine)" : "fluid3d (CPU engine)", true);
    }
    dg_mesh_data_free(&box);
}

static void volume_workload(dg_context *ctx) {
    phase_begin();
    dg_volume *vol = NULL;
    DGT_CHECK_OK(dg_volume_create(&(dg_volume_desc){.nx = 16, .ny = 16, .nz = 16, .temperature = true}, &vol));
    DGT_CHECK_OK(dg_volume_fill_smoke(vol, 0.5f));
    dg_transfer_function *tf = NULL;
    dg_transfer_function_desc tfd = dg_transfer_function_smoke(8);
    DGT_CHECK_OK(dg_transfer_function_create(&tfd, &tf));
    dg_volume_view view = {.model = dg_mat4_translate(dg_v3(-0.5f, -0.5f, -0.5f)),
                           .view = dg_mat4_look_at(dg_v3(0.3f, 0.4f, 2.5f), dg_v3(0, 0, 0), dg_v3(0, 1, 0)),
                           .projection = dg_mat4_perspective(45, 1, 0.1f, 10)};
    dg_volume_image ref;
    DGT_CHECK_OK(dg_volume_image_alloc(16, 16, &ref));
    DGT_CHECK_OK(dg_volume_raycast_cpu(vol, tf, &view, NULL, &ref));
    dg_volume_image_free(&ref);
    dg_shear_warp *sw = NULL;
    DGT_CHECK_OK(dg_shear_warp_create(&(dg_shear_warp_desc){0}, &sw));
    dg_volume_image out;
    DGT_CHECK_OK(dg_volume_image_alloc(16, 16, &out));
    DGT_CHECK_OK(dg_shear_warp_render_cpu(sw, vol, tf, &view, &out));
    DGT_CHECK_OK(dg_shear_warp_render_cpu(sw, vol, tf, &view, &out)); /* the kept encoding: runs built */
    dg_volume_image_free(&out);
    dg_shear_warp_destroy(sw);
    const dg_volume_method methods[] = {DG_VOLUME_AUTO, DG_VOLUME_SHEAR_WARP_CPU};
    for (int i = 0; i < 2; ++i) {
        dg_volume_renderer *r = NULL;
        DGT_CHECK_OK(dg_volume_renderer_create(ctx, &(dg_volume_renderer_desc){.method = methods[i]}, &r));
        DGT_CHECK_OK(dg_volume_renderer_draw(r, vol, tf, &view, NULL));
        dg_volume_renderer_destroy(r);
    }
    dg_transfer_function_destroy(tf);
    dg_volume_destroy(vol);
    phase_end("volume", true);
}

static void module_workload(void) {
    memset(&g_counts, 0, sizeof g_counts);
    dg_set_allocator(&(dg_allocator){.alloc = count_alloc, .free = count_free, .user = &g_counts});
    phase_begin();
    dg_context *ctx = dgt_context(32, 32);
    phase_end("context", ctx != NULL);
    if (ctx) {
        dg_set_camera_look_at(ctx, dg_v3(0, 0, 4), dg_v3(0, 0, 0), dg_v3(0, 1, 0), 45, 1, 0.1f, 20);
        DGT_CHECK_OK(dg_set_light(ctx, &(dg_light){.type = DG_LIGHT_DIRECTIONAL, .direction = {-0.3f, -1, -0.2f}}));
        dg_mesh *sphere = NULL;
        core_workload(ctx, &sphere);
        file_workload();
        if (sphere) effects_workload(ctx, sphere);
        fluid_workload(ctx); /* leaves the caller's framebuffer bound: the volumes draw into it */
        volume_workload(ctx);
        dg_mesh_destroy(sphere);
        dg_context_destroy(ctx);
    }
    printf("  all: %ld allocations, %zu bytes; after destroying everything %ld blocks, %zu bytes live\n",
           g_counts.allocs, g_counts.bytes, g_counts.live, g_counts.live_bytes);
    DGT_CHECK_MSG(g_counts.live == 0 && g_counts.live_bytes == 0,
                  "every block went back to the hook (%ld blocks, %zu bytes still live)", g_counts.live,
                  g_counts.live_bytes);
    DGT_CHECK_MSG(g_counts.foreign == 0, "the hook freed no block it did not make (%ld)", g_counts.foreign);
    dg_set_allocator(NULL);
}

static const char *g_expr;
static int g_line;
static void on_assert(const char *expr, const char *file, int line, void *user) {
    (void)file;
    *(int *)user += 1;
    g_expr = expr;
    g_line = line;
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    module_workload();

    counts c;
    memset(&c, 0, sizeof c);
    dg_set_allocator(&(dg_allocator){.alloc = count_alloc, .free = count_free, .user = &c});
    void *p = dgi_malloc(100), *q = dgi_calloc(10, 10);
    q = dgi_realloc(q, 100, 1000);
    DGT_CHECK_MSG(p && q, "dgi_malloc / dgi_calloc / dgi_realloc through the hook");
    dgi_free(p);
    dgi_free(q);
    DGT_CHECK_MSG(c.allocs == 3, "the internal allocators used the hook (%ld of %ld)", c.allocs, 3L);
    DGT_CHECK_MSG(c.live == 0, "every block went back to the hook (%ld still live)", c.live);
    DGT_CHECK_MSG(dgi_malloc(0) == NULL && dgi_calloc((size_t)-1, 16) == NULL, "zero and overflowing sizes give NULL");
    dg_set_allocator(NULL);

    long before = c.allocs;
    void *m = dgi_malloc(64);
    DGT_CHECK_MSG(m && c.allocs == before, "with the hook off, malloc serves");
    free(m); /* malloc's block: plain free works again */

    /* A bad allocator desc restores the default instead of half a hook. */
    dg_set_allocator(&(dg_allocator){.alloc = count_alloc, .user = &c});
    m = dgi_malloc(8);
    DGT_CHECK_MSG(m && c.allocs == before, "an allocator without free is refused");
    dgi_free(m);

    int hits = 0;
    dg_set_assert_hook(on_assert, &hits);
    DGI_ASSERT(1 + 1 == 3);
    DGT_CHECK_MSG(hits == 1 && g_expr && strstr(g_expr, "1 + 1 == 3") && g_line > 0,
                  "a failed check reaches the assert hook (%d, \"%s\")", hits, g_expr ? g_expr : "");
    DGI_ASSERT(1 + 1 == 2);
    DGT_CHECK_MSG(hits == 1, "a passing check does not");
    dg_set_assert_hook(NULL, NULL);
    return dgt_end();
}
