/* Lifetimes: destroying a context detaches everything made on it. Calls on
 * the detached objects return DG_ERR_NO_CONTEXT, destroying them afterwards
 * frees their host memory without touching freed memory (this test runs
 * under ASan+UBSan with leak checking in the sanitizer build: a
 * use-after-free or a leaked context fails it), and their stale GL names
 * never reach another live context (whose texture of the same GL name
 * survives). */
#include "dgtest.h"
#include "dmgl/dmgl.h"

#include <GLES2/gl2.h>
#include <stdio.h>
#include <string.h>

typedef struct objects {
    dg_mesh *mesh;
    dg_texture *tex;
    dg_render_target *rt;
    dg_fluid2d *f2;
    dg_fluid3d *f3;
    bool f2_gpu, f3_gpu;
    dg_texture *cube, *slide;
    dg_shadow_map *shadow;
    dg_billboard_batch *bb;
    dg_projector *proj;
    dg_envmap *env;
    dg_bumpmap *bump;
    dg_volume_renderer *vr;
} objects;

static void make_objects(dg_context *ctx, objects *o) {
    memset(o, 0, sizeof *o);
    dg_mesh_data md;
    DGT_CHECK_OK(dg_mesh_data_sphere(1.0f, 8, 6, &md));
    DGT_CHECK_OK(dg_mesh_create(ctx, &md, &o->mesh));
    dg_mesh_data_free(&md);
    dg_texture_desc td;
    memset(&td, 0, sizeof td);
    td.width = td.height = 4;
    DGT_CHECK_OK(dg_texture_create(ctx, &td, &o->tex));
    dg_render_target_desc rd;
    memset(&rd, 0, sizeof rd);
    rd.width = rd.height = 8;
    DGT_CHECK_OK(dg_render_target_create(ctx, &rd, &o->rt));
    dg_fluid2d_desc fd;
    memset(&fd, 0, sizeof fd);
    fd.width = fd.height = 8;
    DGT_CHECK_OK(dg_fluid2d_create(ctx, &fd, &o->f2)); /* GPU where the context runs it, else CPU */
    o->f2_gpu = o->f2 && dg_fluid2d_get_engine(o->f2) == DG_FLUID2D_ENGINE_GPU;
    dg_fluid3d_desc f3;
    memset(&f3, 0, sizeof f3);
    f3.width = f3.height = f3.depth = 4;
    DGT_CHECK_OK(dg_fluid3d_create(ctx, &f3, &o->f3));
    o->f3_gpu = o->f3 && dg_fluid3d_get_engine(o->f3) == DG_FLUID3D_ENGINE_GPU;
    /* effects and a volume renderer (where the profile has them) */
    const dg_caps *caps = dg_context_caps(ctx);
    if (caps->cube_map) {
        td.type = DG_TEXTURE_CUBE;
        DGT_CHECK_OK(dg_texture_create(ctx, &td, &o->cube));
        td.type = DG_TEXTURE_2D;
        dg_envmap_desc ed;
        memset(&ed, 0, sizeof ed);
        ed.kind = DG_ENVMAP_CUBE;
        ed.texture = o->cube;
        DGT_CHECK_OK(dg_envmap_create(ctx, &ed, &o->env));
    }
    DGT_CHECK_OK(dg_texture_create(ctx, &td, &o->slide));
    dg_projector_desc pd;
    memset(&pd, 0, sizeof pd);
    pd.position = dg_v3(0, 0, 3);
    pd.fovy_deg = 40;
    pd.aspect = 1;
    pd.slide = o->slide;
    DGT_CHECK_OK(dg_projector_create(ctx, &pd, &o->proj));
    dg_shadow_map_desc sd;
    memset(&sd, 0, sizeof sd);
    sd.size = 16;
    if (dg_shadow_map_create(ctx, &sd, &o->shadow) != DG_OK) printf("no shadow map here: %s\n", dg_last_error());
    dg_billboard_batch_desc bd;
    memset(&bd, 0, sizeof bd);
    bd.capacity = 4;
    DGT_CHECK_OK(dg_billboard_batch_create(ctx, &bd, &o->bb));
    dg_bumpmap_desc bmd;
    memset(&bmd, 0, sizeof bmd);
    dg_image hm;
    DGT_CHECK_OK(dg_image_noise(8, 8, 1, 7, &hm));
    bmd.height_map = &hm;
    DGT_CHECK_OK(dg_bumpmap_create(ctx, &bmd, &o->bump));
    dg_image_free(&hm);
    dg_volume_renderer_desc vd;
    memset(&vd, 0, sizeof vd);
    vd.method = DG_VOLUME_SHEAR_WARP_CPU;
    DGT_CHECK_OK(dg_volume_renderer_create(ctx, &vd, &o->vr));
    if (o->f2) DGT_CHECK_OK(dg_fluid2d_step(o->f2, 0.1f));
    if (o->f3) DGT_CHECK_OK(dg_fluid3d_step(o->f3, 0.1f));
}

static void destroy_objects(objects *o) {
    dg_mesh_destroy(o->mesh);
    dg_texture_destroy(o->tex);
    dg_render_target_destroy(o->rt);
    dg_fluid2d_destroy(o->f2);
    dg_fluid3d_destroy(o->f3);
    dg_envmap_destroy(o->env);
    dg_texture_destroy(o->cube);
    dg_projector_destroy(o->proj);
    dg_texture_destroy(o->slide);
    dg_shadow_map_destroy(o->shadow);
    dg_billboard_batch_destroy(o->bb);
    dg_bumpmap_destroy(o->bump);
    dg_volume_renderer_destroy(o->vr);
}

/* A projector whose slide was destroyed fails cleanly at the next draw (it
 * read freed memory), and works again with a new slide. */
static void test_destroyed_slide(dg_context *ctx) {
    objects o;
    make_objects(ctx, &o);
    if (!o.proj || !o.mesh) return;
    dg_set_camera_look_at(ctx, dg_v3(0, 0, 3), dg_v3(0, 0, 0), dg_v3(0, 1, 0), 45, 1, 0.1f, 10);
    DGT_CHECK_OK(dg_draw(ctx, &(dg_draw_desc){.mesh = o.mesh, .projector = o.proj}));
    dg_texture_destroy(o.slide);
    o.slide = NULL;
    if (dgt_profile() == DG_PROFILE_ES1) { /* ES 1.1 projectors draw their own copy of the slide */
        DGT_CHECK_OK(dg_draw(ctx, &(dg_draw_desc){.mesh = o.mesh, .projector = o.proj}));
        DGT_CHECK_ERR(dg_projector_refresh_slide(o.proj), DG_ERR_STATE); /* re-reads the slide */
    } else {
        DGT_CHECK_ERR(dg_draw(ctx, &(dg_draw_desc){.mesh = o.mesh, .projector = o.proj}), DG_ERR_STATE);
    }
    DGT_CHECK(strstr(dg_last_error(), "slide texture was destroyed") != NULL);
    dg_texture_desc td;
    memset(&td, 0, sizeof td);
    td.width = td.height = 4;
    DGT_CHECK_OK(dg_texture_create(ctx, &td, &o.slide));
    dg_projector_desc pd;
    DGT_CHECK_OK(dg_projector_get_desc(o.proj, &pd));
    pd.slide = o.slide;
    DGT_CHECK_OK(dg_projector_update(o.proj, &pd));
    DGT_CHECK_OK(dg_draw(ctx, &(dg_draw_desc){.mesh = o.mesh, .projector = o.proj}));
    /* the same for a bump map's and an envmap's textures they do not own */
    if (o.env) {
        dg_texture_destroy(o.cube);
        o.cube = NULL;
        DGT_CHECK_ERR(dg_draw(ctx, &(dg_draw_desc){.mesh = o.mesh, .envmap = o.env}), DG_ERR_STATE);
    }
    destroy_objects(&o);
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    dg_context *a = dgt_context(16, 16);
    if (!a) return dgt_end();
    objects o;
    make_objects(a, &o);
    printf("fluid2d on the %s engine, fluid3d on the %s engine\n", o.f2_gpu ? "GPU" : "CPU", o.f3_gpu ? "GPU" : "CPU");

    /* a second context with a texture that has the same GL name as one of a's */
    dg_context *b = dgt_context(16, 16);
    dg_texture *tb = NULL;
    if (b) {
        dg_texture_desc td;
        memset(&td, 0, sizeof td);
        td.width = td.height = 4;
        DGT_CHECK_OK(dg_texture_create(b, &td, &tb));
    }

    dg_context_destroy(a);
    dg_context_destroy(a); /* twice: ignored while its objects keep it */

    /* calls on the context and on its objects: DG_ERR_NO_CONTEXT */
    uint8_t px[4 * 4 * 4] = {0};
    DGT_CHECK_ERR(dg_texture_update(o.tex, 0, px), DG_ERR_NO_CONTEXT);
    DGT_CHECK(strstr(dg_last_error(), "context was destroyed") != NULL);
    DGT_CHECK_ERR(dg_render_target_bind(o.rt), DG_ERR_NO_CONTEXT);
    DGT_CHECK_ERR(dg_draw(a, &(dg_draw_desc){.mesh = o.mesh}), DG_ERR_NO_CONTEXT);
    dg_image img;
    DGT_CHECK_ERR(dg_read_pixels(a, 0, 0, 4, 4, &img), DG_ERR_NO_CONTEXT);
    DGT_CHECK(img.pixels == NULL);
    DGT_CHECK_ERR(dg_fluid2d_render(o.f2, NULL), DG_ERR_NO_CONTEXT);
    DGT_CHECK_ERR(dg_projector_refresh_slide(o.proj), DG_ERR_NO_CONTEXT);
    DGT_CHECK_ERR(dg_billboard_batch_draw(o.bb, NULL), DG_ERR_NO_CONTEXT);
    if (o.shadow) {
        dg_shadow_caster caster;
        memset(&caster, 0, sizeof caster);
        caster.mesh = o.mesh;
        DGT_CHECK_ERR(dg_shadow_map_render(o.shadow, &(dg_shadow_view){.radius = 1}, &caster, 1), DG_ERR_NO_CONTEXT);
    }
    DGT_CHECK_ERR(dg_volume_renderer_draw_intermediate(o.vr, -1, -1, 1, 1), DG_ERR_NO_CONTEXT);
    if (o.f2_gpu) {
        DGT_CHECK_ERR(dg_fluid2d_step(o.f2, 0.1f), DG_ERR_NO_CONTEXT);
        float field[8 * 8];
        DGT_CHECK_ERR(dg_fluid2d_read(o.f2, DG_FLUID2D_PRESSURE, field, 64), DG_ERR_NO_CONTEXT);
    } else if (o.f2) {
        DGT_CHECK_OK(dg_fluid2d_step(o.f2, 0.1f)); /* the CPU engine runs on */
    }
    if (o.f3_gpu) DGT_CHECK_ERR(dg_fluid3d_step(o.f3, 0.1f), DG_ERR_NO_CONTEXT);
    else if (o.f3) DGT_CHECK_OK(dg_fluid3d_step(o.f3, 0.1f));

    /* b is current while a's objects go: their GL names must not reach it */
    if (b) DGT_CHECK_OK(dg_context_make_current(b));
    destroy_objects(&o); /* the last one frees a's struct */
    if (b && tb) {
        DGT_CHECK_OK(dg_context_make_current(b));
        DGT_CHECK_MSG(glIsTexture(dg_texture_gl_name(tb)), "b's texture %u survives a's objects' destruction",
                      dg_texture_gl_name(tb));
        DGT_CHECK_OK(dg_texture_update(tb, 0, px));
        /* b still draws and reads */
        dg_clear(b, 0, 1, 0, 1);
        DGT_CHECK_OK(dg_read_pixels(b, 0, 0, 16, 16, &img));
        if (img.pixels) DGT_CHECK(img.pixels[0] == 0 && img.pixels[1] == 255);
        dg_image_free(&img);
        dg_texture_destroy(tb);
    }
    dg_context_destroy(b);

    /* objects destroyed before their context: the ordinary order still works */
    dg_context *c = dgt_context(16, 16);
    if (c) {
        make_objects(c, &o);
        destroy_objects(&o);
        dg_clear(c, 1, 0, 0, 1);
        DGT_CHECK_OK(dg_read_pixels(c, 0, 0, 16, 16, &img));
        if (img.pixels) DGT_CHECK(img.pixels[0] == 255);
        dg_image_free(&img);
        test_destroyed_slide(c);
        dg_context_destroy(c);
    }
    return dgt_end();
}
