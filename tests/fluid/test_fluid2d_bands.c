/* fluid2d GPU engine: the banded field layout (a small grid laid out in
 * bands side by side so that llvmpipe spreads its passes over several
 * tiles, fluid2d_gpu.c) gives exactly the numbers of the plain layout.
 *
 * Both simulations sample bilinearly in the shader (the banded layout
 * always does), so the arithmetic is the same term by term and every
 * field must match bit for bit, on each storage path, for grids whose
 * bands end mid-stencil (a band of 4 rows is narrower than the fused
 * Jacobi diamond and the vorticity stencil), with obstacles, a moving
 * mesh, MacCormack, fire and multigrid, and every render view drawn from
 * them pixel for pixel. Also: the engine picks bands for
 * a one-tile grid on llvmpipe and none for an odd height, and write then
 * read round-trips through the banded layout. */
#include "f2_util.h"
#include "core/context_internal.h"
#include "fluid/fluid2d_gpu.h"

#include <stdio.h>

dg_context *dgt_context(int w, int h);

static const dg_fluid2d_field k_fields[] = {DG_FLUID2D_VELOCITY_FACES, DG_FLUID2D_PRESSURE, DG_FLUID2D_DYE,
                                            DG_FLUID2D_TEMPERATURE, DG_FLUID2D_FUEL};

static dg_fluid2d *make(dg_context *ctx, int w, int h, dg_fluid2d_storage storage, int bands,
                        const dg_fluid2d_params *params) {
    dg_fluid2d_desc d = f2_desc(w, h);
    d.engine = DG_FLUID2D_ENGINE_GPU;
    d.storage = storage;
    d.params = *params;
    dgi_f2_gpu_force_manual_filter = true;
    dgi_f2_gpu_bands = bands;
    dg_fluid2d *f = NULL;
    dg_result r = dg_fluid2d_create(ctx, &d, &f);
    dgi_f2_gpu_force_manual_filter = false;
    dgi_f2_gpu_bands = 0;
    DGT_CHECK_MSG(r == DG_OK, "create %dx%d %s bands %d: %s", w, h, dg_fluid2d_storage_name(storage), bands,
                  dg_last_error());
    return f;
}

static void drive(dg_fluid2d *f, int w, int h, int step, bool mesh, bool fire) {
    dg_fluid2d_splat_desc s;
    memset(&s, 0, sizeof s);
    s.position = (dg_vec2){(0.3f + 0.04f * (float)(step % 5)) * (float)w, 0.3f * (float)h};
    s.radius = 0.1f * (float)w;
    s.velocity = (dg_vec2){6.0f, 20.0f};
    s.dye = dg_v3(0.8f, 0.5f, 0.2f);
    s.temperature = 0.6f;
    s.fuel = fire ? 0.5f : 0.0f;
    DGT_CHECK_OK(dg_fluid2d_splat(f, &s));
    if (mesh) {
        dg_mesh_data sphere;
        memset(&sphere, 0, sizeof sphere);
        DGT_CHECK_OK(dg_mesh_data_sphere(0.25f, 12, 8, &sphere));
        dg_mat4 prev = dg_mat4_translate(dg_v3(0.3f - 0.03f * (float)step, 0.05f, 0.0f));
        dg_mat4 cur = dg_mat4_translate(dg_v3(0.3f - 0.03f * (float)(step + 1), 0.05f, 0.0f));
        DGT_CHECK_OK(dg_fluid2d_inject_mesh(f, &sphere, prev, cur, 1.0f / 30.0f));
        dg_mesh_data_free(&sphere);
    }
    DGT_CHECK_OK(dg_fluid2d_step(f, 1.0f / 30.0f));
}

/* Cells of every field that differ (bit for bit) between a and b. */
static long differing(dg_fluid2d *a, dg_fluid2d *b, const char *what) {
    int w, h;
    dg_fluid2d_size(a, &w, &h);
    long bad = 0;
    for (size_t k = 0; k < sizeof k_fields / sizeof k_fields[0]; ++k) {
        size_t n = (size_t)w * (size_t)h * (size_t)dg_fluid2d_field_components(k_fields[k]);
        float *x = f2_read(a, k_fields[k]), *y = f2_read(b, k_fields[k]);
        long field_bad = 0;
        double scale = 0.0;
        for (size_t i = 0; i < n; ++i) {
            field_bad += memcmp(&x[i], &y[i], sizeof(float)) != 0;
            scale = fmax(scale, fabs(y[i]));
        }
        if (field_bad) printf("  %s: field %d differs in %ld of %zu values\n", what, (int)k_fields[k], field_bad, n);
        /* the fields must carry something, or equality proves nothing */
        if (k_fields[k] == DG_FLUID2D_VELOCITY_FACES || k_fields[k] == DG_FLUID2D_DYE)
            DGT_CHECK_MSG(scale > 1e-3, "%s: field %d is empty", what, (int)k_fields[k]);
        bad += field_bad;
        free(x);
        free(y);
    }
    return bad;
}

typedef struct scene {
    const char *name;
    bool obstacles, mesh, fire;
    dg_fluid2d_advection advection;
    dg_fluid2d_pressure pressure;
    float vorticity;
    int iterations;
    bool render; /* also compare the pictures of every view */
} scene;

static void compare_layouts(dg_context *ctx, int w, int h, int bands, dg_fluid2d_storage storage, const scene *sc) {
    dg_fluid2d_params p = dg_fluid2d_desc_default().params;
    p.buoyancy_temperature = 20.0f;
    p.velocity_dissipation = 0.1f;
    p.vorticity = sc->vorticity;
    p.advection = sc->advection;
    p.pressure = sc->pressure;
    p.iterations = sc->iterations;
    p.open_edges = sc->obstacles ? DG_FLUID2D_OPEN_TOP : 0u;
    if (sc->fire) {
        p.burn_rate = 1.0f;
        p.ignition_temperature = 0.3f;
    }
    dg_fluid2d *plain = make(ctx, w, h, storage, 1, &p), *banded = make(ctx, w, h, storage, bands, &p);
    if (!plain || !banded) {
        dg_fluid2d_destroy(plain);
        dg_fluid2d_destroy(banded);
        return;
    }
    dg_fluid2d_info info;
    dg_fluid2d_get_info(banded, &info);
    char want[32];
    snprintf(want, sizeof want, "%d bands", bands);
    DGT_CHECK_MSG(strstr(info.path, want) != NULL, "%s: path '%s' lacks '%s'", sc->name, info.path, want);
    if (sc->obstacles) {
        uint8_t *m = calloc((size_t)w * (size_t)h, 1);
        float *v = calloc(2 * (size_t)w * (size_t)h, sizeof(float));
        /* a block across the first band boundary (row h / bands) */
        for (int j = h / bands - 3; j < h / bands + 3; ++j)
            for (int i = w / 2; i < w / 2 + 4; ++i) {
                m[j * w + i] = 1;
                v[2 * (j * w + i) + 1] = 3.0f;
            }
        DGT_CHECK_OK(dg_fluid2d_set_obstacles(plain, m, v));
        DGT_CHECK_OK(dg_fluid2d_set_obstacles(banded, m, v));
        free(m);
        free(v);
    }
    for (int s = 0; s < 6; ++s) {
        drive(plain, w, h, s, sc->mesh, sc->fire);
        drive(banded, w, h, s, sc->mesh, sc->fire);
    }
    char what[128];
    snprintf(what, sizeof what, "%s %dx%d %s, %d bands", sc->name, w, h, dg_fluid2d_storage_name(storage), bands);
    long bad = differing(banded, plain, what);
    printf("%-44s %s\n", what, bad ? "DIFFERS" : "identical");
    DGT_CHECK_MSG(bad == 0, "%s: %ld values differ from the plain layout", what, bad);
    if (sc->render) {
        /* every view drawn from the banded fields: the same pixels */
        static const dg_fluid2d_view views[] = {DG_FLUID2D_VIEW_SMOKE, DG_FLUID2D_VIEW_VELOCITY, DG_FLUID2D_VIEW_PRESSURE,
                                                DG_FLUID2D_VIEW_TEMPERATURE, DG_FLUID2D_VIEW_OBSTACLES};
        for (size_t v = 0; v < sizeof views / sizeof views[0]; ++v) {
            dg_image img[2];
            for (int k = 0; k < 2; ++k) {
                DGT_CHECK_OK(dg_context_bind_default(ctx));
                dg_clear(ctx, 0.1f, 0.1f, 0.15f, 1.0f);
                dg_fluid2d_render_desc rd;
                memset(&rd, 0, sizeof rd);
                rd.view = views[v];
                rd.shade = true;
                rd.nearest = true;
                DGT_CHECK_OK(dg_fluid2d_render(k ? banded : plain, &rd));
                img[k] = dgt_read(ctx);
            }
            long px = 0, lit = 0;
            size_t n = (size_t)img[0].width * (size_t)img[0].height * 4;
            for (size_t i = 0; img[0].pixels && img[1].pixels && i < n; ++i) {
                px += img[0].pixels[i] != img[1].pixels[i];
                lit += (i % 4 != 3) && img[0].pixels[i] > 60;
            }
            printf("  view %d: %ld bytes differ (%ld lit)\n", (int)views[v], px, lit);
            DGT_CHECK_MSG(img[0].pixels && px == 0, "%s view %d: %ld bytes differ", what, (int)views[v], px);
            /* obstacles only show where there are any; the others always show something */
            if (views[v] != DG_FLUID2D_VIEW_OBSTACLES || sc->obstacles)
                DGT_CHECK_MSG(lit > 0, "%s view %d: an empty picture", what, (int)views[v]);
            dg_image_free(&img[0]);
            dg_image_free(&img[1]);
        }
    }
    dg_fluid2d_destroy(plain);
    dg_fluid2d_destroy(banded);
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    dg_context *ctx = dgt_context(64, 64);
    if (!ctx) return dgt_end();
    const dg_caps *caps = dg_context_caps(ctx);
    const dg_fluid2d_storage own = caps->float_render ? DG_FLUID2D_STORAGE_FLOAT32 : DG_FLUID2D_STORAGE_HALF;

    /* The engine's choice on this renderer. */
    {
        dg_fluid2d_params p = dg_fluid2d_desc_default().params;
        const struct {
            int w, h;
            bool banded;
        } cases[] = {{64, 64, true}, {32, 32, true}, {64, 63, false}, {8, 8, false}, {256, 256, false}};
        bool llvmpipe = strstr(caps->renderer, "llvmpipe") != NULL;
        for (size_t k = 0; k < sizeof cases / sizeof cases[0]; ++k) {
            dg_fluid2d_desc d = f2_desc(cases[k].w, cases[k].h);
            d.engine = DG_FLUID2D_ENGINE_GPU;
            d.params = p;
            dg_fluid2d *f = NULL;
            DGT_CHECK_OK(dg_fluid2d_create(ctx, &d, &f));
            if (!f) continue;
            dg_fluid2d_info info;
            dg_fluid2d_get_info(f, &info);
            printf("%dx%d: %s\n", cases[k].w, cases[k].h, info.path);
            /* one band on GPUs, on llvmpipe with one thread, for an odd height
             * and where no band count adds a tile (8x8 bands of 4 rows: one tile) */
            bool expect = cases[k].banded && llvmpipe && ctx->quirks.raster_threads >= 2;
            DGT_CHECK_MSG((strstr(info.path, "bands") != NULL) == expect, "%dx%d: path '%s'", cases[k].w, cases[k].h,
                          info.path);
            /* the memory is the plain layout's: the same texels */
            DGT_CHECK_MSG(info.texture_bytes <= info.minimal_bytes * 3 / 2, "%dx%d: %zu texture bytes for %zu minimal",
                          cases[k].w, cases[k].h, info.texture_bytes, info.minimal_bytes);
            dg_fluid2d_destroy(f);
        }
    }

    /* Write then read through the banded layout: every cell in place. */
    {
        dg_fluid2d_params p = dg_fluid2d_desc_default().params;
        const dg_fluid2d_storage st[] = {own, DG_FLUID2D_STORAGE_FIXED8};
        for (int s = 0; s < 2; ++s) {
            const int w = 48, h = 40;
            dg_fluid2d *f = make(ctx, w, h, st[s], 4, &p);
            if (!f) continue;
            size_t n = (size_t)w * h;
            float *dye = malloc(3 * n * sizeof(float));
            for (int j = 0; j < h; ++j)
                for (int i = 0; i < w; ++i)
                    for (int c = 0; c < 3; ++c) dye[3 * (j * w + i) + c] = (float)(i + 2 * j + 5 * c) / 300.0f;
            DGT_CHECK_OK(dg_fluid2d_write(f, DG_FLUID2D_DYE, dye, 3 * n));
            float *back = f2_read(f, DG_FLUID2D_DYE);
            double worst = 0.0;
            for (size_t k = 0; k < 3 * n; ++k) worst = fmax(worst, fabs((double)back[k] - dye[k]));
            /* float32 exact; half and 16-bit fixed point round once */
            double tol = st[s] == DG_FLUID2D_STORAGE_FLOAT32 ? 0.0 : 1e-3;
            printf("write/read %s, 4 bands: worst %.3g\n", dg_fluid2d_storage_name(st[s]), worst);
            DGT_CHECK_MSG(worst <= tol, "%s: write/read through the bands off by %g", dg_fluid2d_storage_name(st[s]),
                          worst);
            free(back);
            free(dye);
            dg_fluid2d_destroy(f);
        }
    }

    /* Banded == plain, bit for bit. */
    const scene smoke = {"smoke+vorticity", false, false, false, DG_FLUID2D_ADVECT_SEMI_LAGRANGIAN,
                         DG_FLUID2D_PRESSURE_JACOBI, 0.4f, 20, false};
    const scene obst = {"obstacles+odd sweeps", true, false, false, DG_FLUID2D_ADVECT_SEMI_LAGRANGIAN,
                        DG_FLUID2D_PRESSURE_JACOBI, 0.0f, 7, false};
    const scene fire = {"fire+maccormack", false, false, true, DG_FLUID2D_ADVECT_MACCORMACK, DG_FLUID2D_PRESSURE_JACOBI,
                        0.2f, 20, false};
    const scene shown = {"obstacles+fire, rendered", true, false, true, DG_FLUID2D_ADVECT_SEMI_LAGRANGIAN,
                         DG_FLUID2D_PRESSURE_JACOBI, 0.2f, 20, true};
    const scene mg = {"multigrid", true, false, false, DG_FLUID2D_ADVECT_SEMI_LAGRANGIAN, DG_FLUID2D_PRESSURE_MULTIGRID,
                      0.0f, 2, false};
    const scene mesh = {"mesh", false, true, false, DG_FLUID2D_ADVECT_SEMI_LAGRANGIAN, DG_FLUID2D_PRESSURE_JACOBI, 0.0f,
                        20, false};
    compare_layouts(ctx, 64, 64, 2, own, &smoke);
    compare_layouts(ctx, 64, 64, 2, own, &fire);
    compare_layouts(ctx, 64, 64, 2, own, &mesh);
    compare_layouts(ctx, 64, 64, 2, own, &shown);
    compare_layouts(ctx, 32, 32, 8, own, &smoke); /* bands of 4 rows: narrower than the stencils */
    compare_layouts(ctx, 48, 40, 4, own, &obst);
    compare_layouts(ctx, 64, 64, 4, own, &mg);
    compare_layouts(ctx, 40, 24, 2, DG_FLUID2D_STORAGE_FIXED8, &fire);
    compare_layouts(ctx, 40, 24, 2, DG_FLUID2D_STORAGE_FIXED8, &obst);
    if (own != DG_FLUID2D_STORAGE_HALF) compare_layouts(ctx, 32, 32, 4, DG_FLUID2D_STORAGE_HALF, &smoke);
    dg_context_destroy(ctx);
    return dgt_end();
}
