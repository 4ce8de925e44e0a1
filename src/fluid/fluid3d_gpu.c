/* fluid3d GPU engine: the CPU engine's steps as fragment-shader passes over
 * floating-point render targets (see src/fluid/shaders/f3_common.glsl for the layouts).
 *
 * Layouts: by default (and on ES 2.0) the (n+2) slices are tiles of one 2D
 * atlas and a pass draws all tiles' quads with one call. By choice on ES 3
 * (or where the atlas does not fit), each field is a 3D texture of (n+2)^3
 * texels; a pass attaches up to 8 consecutive layers to as many colour
 * attachments (glFramebufferTextureLayer) and draws one quad for them, the
 * fragment shader running the pass once per layer. Obstacles are voxelised
 * on the host (as for the CPU engine) and uploaded with their flags and
 * neighbour counts for every multigrid level. Nothing is read back inside a
 * step, except for the adaptive solve's checks.
 */
#include "fluid/fluid3d_gpu_internal.h"
#include "core/texture_internal.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

int dgi_f3_gpu_layers_per_draw = 0;

/* ------------------------------------------------------------------------ */
/* Capabilities                                                              */

typedef struct g3_layout {
    int cols, aw, ah;
} g3_layout;

static bool atlas_layout(int tw, int th, int td, int max, g3_layout *out) {
    if (tw > max || th > max) return false;
    int cols = (int)ceil(sqrt((double)td));
    if (cols * tw > max) cols = max / tw;
    if (cols < 1) return false;
    int rows = (td + cols - 1) / cols;
    if ((long)rows * th > max) return false;
    out->cols = cols;
    out->aw = cols * tw;
    out->ah = rows * th;
    return true;
}

dg_result dgi_fluid3d_gpu_check(dg_context *ctx, int nx, int ny, int nz, dg_fluid3d_storage *storage,
                                dg_fluid3d_format *format) {
    static const char *fn = "dg_fluid3d_create";
    if (!dgi_is_shader(ctx))
        return dgi_fail(DG_ERR_UNSUPPORTED, "%s: the GPU engine needs the shader backend (ES 2.0 or later); "
                        "this is an ES 1.1 context, use the CPU engine", fn);
    const dg_caps *c = &ctx->caps;
    if (*format == DG_FLUID3D_FORMAT_FLOAT32 && !c->float_render)
        return dgi_fail(DG_ERR_UNSUPPORTED, "%s: the context cannot render to RGBA32F textures (GPU engine, FORMAT_FLOAT32)", fn);
    if (*format == DG_FLUID3D_FORMAT_HALF && !(c->half_float_render && c->half_float_texture))
        return dgi_fail(DG_ERR_UNSUPPORTED, "%s: the context cannot render to half-float textures (GPU engine, FORMAT_HALF)", fn);
    if (*format == DG_FLUID3D_FORMAT_AUTO) {
        if (c->float_render)
            *format = DG_FLUID3D_FORMAT_FLOAT32;
        else if (c->half_float_render && c->half_float_texture)
            *format = DG_FLUID3D_FORMAT_HALF;
        else
            return dgi_fail(DG_ERR_UNSUPPORTED, "%s: the GPU engine needs float or half-float render targets "
                            "(EXT_color_buffer_float / EXT_color_buffer_half_float), which this context lacks", fn);
    }
    int tw = nx + 2, th = ny + 2, td = nz + 2;
    bool fits3d = c->texture_3d && tw <= c->max_3d_texture_size && th <= c->max_3d_texture_size && td <= c->max_3d_texture_size;
    g3_layout lay;
    bool fits_atlas = atlas_layout(tw, th, td, c->max_texture_size, &lay);
    if (*storage == DG_FLUID3D_STORAGE_TEXTURE_3D) {
        if (!c->texture_3d)
            return dgi_fail(DG_ERR_UNSUPPORTED, "%s: STORAGE_TEXTURE_3D needs 3D textures (ES 3); use the atlas", fn);
        if (!fits3d)
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: grid %dx%dx%d needs %dx%dx%d texels, beyond the context's "
                            "3D texture size %d", fn, nx, ny, nz, tw, th, td, c->max_3d_texture_size);
    } else if (*storage == DG_FLUID3D_STORAGE_ATLAS) {
        if (!fits_atlas)
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: grid %dx%dx%d does not fit an atlas of %d slices of %dx%d "
                            "within the context's texture size %d", fn, nx, ny, nz, td, tw, th, c->max_texture_size);
    } else {
        /* the atlas first: a pass is one draw into one target, where 3D
         * textures take a draw and framebuffer changes per batch of up to 8
         * layers (at 32^3 on llvmpipe about half the steps per second; on
         * tiled GPUs each batch is a render pass) */
        if (fits_atlas)
            *storage = DG_FLUID3D_STORAGE_ATLAS;
        else if (fits3d)
            *storage = DG_FLUID3D_STORAGE_TEXTURE_3D;
        else
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "%s: grid %dx%dx%d is beyond the context's texture limits "
                            "(3D %d, 2D %d)", fn, nx, ny, nz, c->max_3d_texture_size, c->max_texture_size);
    }
    return DG_OK;
}

/* ------------------------------------------------------------------------ */
/* Engine operations                                                         */

static dg_result gpu_set_obstacles(dg_fluid3d *f, const uint8_t *solid, const float *velocity) {
    g3 *g = G3(f);
    dgi_f3_gpu_save_state(g);
    dg_result r = dgi_f3_gpu_set_obstacles_impl(f, solid, velocity);
    dgi_f3_gpu_restore_state(g);
    return r;
}

static dg_result gpu_step(dg_fluid3d *f, float dt) {
    g3 *g = G3(f);
    const dg_fluid3d_params *prm = &f->params;
    dgi_f3_gpu_save_state(g);
    g->draws = 0;
    dg_result r = DG_OK;
    if (!g->flags_uploaded || dgi_fluid3d_boundary_differs(&g->built, prm)) r = dgi_f3_gpu_set_obstacles_impl(f, NULL, NULL);
    if (r == DG_OK && prm->conserve_mass) r = dgi_f3_gpu_mass_sums(g, prm, dt, false);
    if (r == DG_OK) r = dgi_f3_gpu_pass_advect(g, prm, dt);
    if (r == DG_OK && prm->conserve_mass) r = dgi_f3_gpu_conserve_mass(f, dt);
    if (r == DG_OK) r = dgi_f3_gpu_pass_forces(g, prm, dt);
    g3_level *L0 = &g->lv[0];
    if (r == DG_OK) r = dgi_f3_gpu_pass_divergence(g, &L0->x[1 - L0->cur], prm->cold_start);
    if (r == DG_OK) {
        L0->cur = 1 - L0->cur;
        r = dgi_f3_gpu_solve_pressure(f);
    }
    if (r == DG_OK) r = dgi_f3_gpu_pass_gradient(g);
    if (r == DG_OK) r = dgi_gl_check(g->ctx, "dg_fluid3d_step");
    f->stats.passes = g->draws;
    f->stats.solid_cells = g->solid_cells;
    dgi_f3_gpu_restore_state(g);
    return r;
}

static dg_result gpu_splat(dg_fluid3d *f, const dg_fluid3d_splat_desc *s) {
    /* One splat per call (the front end queues them); both textures. */
    g3 *g = G3(f);
    g3_level *L = &g->lv[0];
    dgi_f3_gpu_save_state(g);
    dg_result r = DG_OK;
    dgi_program *prog = dgi_f3_gpu_use(g, G3_P_SPLAT, L, NULL);
    if (!prog) {
        dgi_f3_gpu_restore_state(g);
        return dg_last_error_code();
    }
    /* The CPU engine's index coordinates: centres at grid x + 0.5. */
    float sp[4] = {s->position.x + 0.5f, s->position.y + 0.5f, s->position.z + 0.5f, s->radius};
    glUniform1f(dgi_uniform(prog, "u_count"), 1.0f);
    glUniform4fv(dgi_uniform(prog, "u_sp"), 1, sp);
    if (s->velocity.x != 0.0f || s->velocity.y != 0.0f || s->velocity.z != 0.0f) {
        float sa[4] = {s->velocity.x, s->velocity.y, s->velocity.z, 0.0f};
        glUniform4fv(dgi_uniform(prog, "u_sa"), 1, sa);
        glUniform1f(dgi_uniform(prog, "u_faces"), 1.0f);
        int v1 = dgi_f3_gpu_next_of(g, g->vel_cur, -1);
        dgi_f3_gpu_bind_tex(g, prog, "u_src", 0, &g->vel[g->vel_cur]);
        dgi_f3_gpu_draw(g, prog, L, &g->vel[v1], G3_FACES);
        g->vel_cur = v1;
    }
    if (s->density != 0.0f || s->temperature != 0.0f || s->fuel != 0.0f) {
        float sa[4] = {s->density, s->temperature, s->fuel, 0.0f};
        glUniform4fv(dgi_uniform(prog, "u_sa"), 1, sa);
        glUniform1f(dgi_uniform(prog, "u_faces"), 0.0f);
        int s1 = dgi_f3_gpu_next_of(g, g->scal_cur, -1);
        dgi_f3_gpu_bind_tex(g, prog, "u_src", 0, &g->scal[g->scal_cur]);
        dgi_f3_gpu_draw(g, prog, L, &g->scal[s1], G3_CELLS);
        g->scal_cur = s1;
    }
    r = dgi_gl_check(g->ctx, "dg_fluid3d_splat");
    dgi_f3_gpu_restore_state(g);
    return r;
}

/* Read a level-0 texture into g->host (padded RGBA). */
dg_result dgi_f3_gpu_read_level0(g3 *g, const g3_tex *t) { return dgi_f3_gpu_download(g, &g->lv[0], t, g->host); }

static dg_result gpu_read(dg_fluid3d *f, dg_fluid3d_field field, float *out) {
    g3 *g = G3(f);
    g3_level *L = &g->lv[0];
    dgi_f3_gpu_save_state(g);
    dg_result r = DG_OK;
    if (!g->flags_uploaded) r = dgi_f3_gpu_set_obstacles_impl(f, NULL, NULL);
    int ch = 0;
    const g3_tex *t = NULL;
    switch (field) {
    case DG_FLUID3D_VELOCITY:
    case DG_FLUID3D_VELOCITY_FACES: t = &g->vel[g->vel_cur]; break;
    case DG_FLUID3D_PRESSURE: t = &L->x[L->cur]; break;
    case DG_FLUID3D_DENSITY: t = &g->scal[g->scal_cur]; break;
    case DG_FLUID3D_TEMPERATURE: t = &g->scal[g->scal_cur]; ch = 1; break;
    case DG_FLUID3D_FUEL: t = &g->scal[g->scal_cur]; ch = 2; break;
    case DG_FLUID3D_DIVERGENCE:
        if (r == DG_OK) r = dgi_f3_gpu_pass_divergence(g, &L->r, true);
        t = &L->r;
        ch = 1;
        break;
    case DG_FLUID3D_VORTICITY:
        if (r == DG_OK) r = dgi_f3_gpu_pass_vorticity(g);
        t = &g->vort;
        break;
    case DG_FLUID3D_OBSTACLE: t = &L->flag; break;
    default: break;
    }
    if (r == DG_OK) r = dgi_f3_gpu_read_level0(g, t);
    dgi_f3_gpu_restore_state(g);
    if (r != DG_OK) return r;
    long sx = L->tw, sxy = (long)L->tw * L->th;
    const float *h = g->host;
    size_t e = 0;
    for (int k = 1; k <= f->nz; k++)
        for (int j = 1; j <= f->ny; j++)
            for (int i = 1; i <= f->nx; i++, e++) {
                long q = i + (long)j * sx + (long)k * sxy;
                switch (field) {
                case DG_FLUID3D_VELOCITY:
                    out[3 * e] = 0.5f * (h[4 * q] + h[4 * (q + 1)]);
                    out[3 * e + 1] = 0.5f * (h[4 * q + 1] + h[4 * (q + sx) + 1]);
                    out[3 * e + 2] = 0.5f * (h[4 * q + 2] + h[4 * (q + sxy) + 2]);
                    break;
                case DG_FLUID3D_VELOCITY_FACES:
                    out[3 * e] = h[4 * (q + 1)];
                    out[3 * e + 1] = h[4 * (q + sx) + 1];
                    out[3 * e + 2] = h[4 * (q + sxy) + 2];
                    break;
                case DG_FLUID3D_VORTICITY:
                    for (int c = 0; c < 3; c++) out[3 * e + c] = h[4 * q + c];
                    break;
                case DG_FLUID3D_OBSTACLE: out[e] = 1.0f - h[4 * q]; break;
                default: out[e] = h[4 * q + ch]; break;
                }
            }
    return DG_OK;
}

static dg_result gpu_write(dg_fluid3d *f, dg_fluid3d_field field, const float *data) {
    g3 *g = G3(f);
    g3_level *L = &g->lv[0];
    dgi_f3_gpu_save_state(g);
    g3_tex *t = field == DG_FLUID3D_VELOCITY || field == DG_FLUID3D_VELOCITY_FACES ? &g->vel[g->vel_cur]
                : field == DG_FLUID3D_PRESSURE                                     ? &L->x[L->cur]
                                                                                   : &g->scal[g->scal_cur];
    int ch = field == DG_FLUID3D_TEMPERATURE ? 1 : (field == DG_FLUID3D_FUEL ? 2 : 0);
    dg_result r = dgi_f3_gpu_read_level0(g, t);
    if (r != DG_OK) {
        dgi_f3_gpu_restore_state(g);
        return r;
    }
    long sx = L->tw, sxy = (long)L->tw * L->th;
    float *h = g->host;
    int nx = f->nx, ny = f->ny, nz = f->nz;
    if (field == DG_FLUID3D_VELOCITY) {
#define CEL(i, j, k, m) data[3 * ((size_t)((i) - 1) + (size_t)nx * ((size_t)((j) - 1) + (size_t)ny * (size_t)((k) - 1))) + (m)]
        for (int k = 1; k <= nz + 1; k++)
            for (int j = 1; j <= ny + 1; j++)
                for (int i = 1; i <= nx + 1; i++) {
                    long q = i + (long)j * sx + (long)k * sxy;
                    int ic = i > nx ? nx : i, jc = j > ny ? ny : j, kc = k > nz ? nz : k;
                    if (j <= ny && k <= nz) h[4 * q] = 0.5f * (CEL(i > 1 ? i - 1 : 1, j, k, 0) + CEL(ic, j, k, 0));
                    if (i <= nx && k <= nz) h[4 * q + 1] = 0.5f * (CEL(i, j > 1 ? j - 1 : 1, k, 1) + CEL(i, jc, k, 1));
                    if (i <= nx && j <= ny) h[4 * q + 2] = 0.5f * (CEL(i, j, k > 1 ? k - 1 : 1, 2) + CEL(i, j, kc, 2));
                }
#undef CEL
    } else {
        size_t e = 0;
        for (int k = 1; k <= nz; k++)
            for (int j = 1; j <= ny; j++)
                for (int i = 1; i <= nx; i++, e++) {
                    long q = i + (long)j * sx + (long)k * sxy;
                    if (field == DG_FLUID3D_VELOCITY_FACES) {
                        h[4 * (q + 1)] = data[3 * e];
                        h[4 * (q + sx) + 1] = data[3 * e + 1];
                        h[4 * (q + sxy) + 2] = data[3 * e + 2];
                    } else {
                        h[4 * q + ch] = data[e];
                    }
                }
    }
    r = dgi_f3_gpu_upload(g, L, t, h);
    dgi_f3_gpu_restore_state(g);
    return r;
}

static dg_result gpu_clear(dg_fluid3d *f) {
    g3 *g = G3(f);
    dgi_f3_gpu_save_state(g);
    dg_result r = DG_OK;
    for (int i = 0; i < g->nbuf && r == DG_OK; i++) r = dgi_f3_gpu_upload(g, &g->lv[0], &g->vel[i], NULL);
    for (int i = 0; i < g->nbuf && r == DG_OK; i++) r = dgi_f3_gpu_upload(g, &g->lv[0], &g->scal[i], NULL);
    /* Pressure back to zero, its ghosts keeping the walls. */
    if (r == DG_OK && g->flags_uploaded) r = dgi_f3_gpu_upload_level_flags(g, &g->lv[0], true);
    dgi_f3_gpu_restore_state(g);
    return r;
}

static dg_result gpu_divergence(dg_fluid3d *f, dg_fluid3d_divergence *out) {
    g3 *g = G3(f);
    g3_level *L = &g->lv[0];
    dgi_f3_gpu_save_state(g);
    dg_result r = DG_OK;
    if (!g->flags_uploaded) r = dgi_f3_gpu_set_obstacles_impl(f, NULL, NULL);
    if (r == DG_OK) r = dgi_f3_gpu_pass_divergence(g, &L->r, true);
    if (r == DG_OK) r = dgi_f3_gpu_read_level0(g, &L->r);
    dgi_f3_gpu_restore_state(g);
    if (r != DG_OK) return r;
    long sx = L->tw, sxy = (long)L->tw * L->th;
    double s2 = 0.0, mx = 0.0;
    long fluid = 0;
    for (int k = 1; k <= f->nz; k++)
        for (int j = 1; j <= f->ny; j++)
            for (int i = 1; i <= f->nx; i++) {
                long q = i + (long)j * sx + (long)k * sxy;
                if (L->host_fl[q] == 0.0f) continue;
                double d = g->host[4 * q + 1];
                s2 += d * d;
                if (d != d) mx = (double)NAN;
                else if (fabs(d) > mx) mx = fabs(d);
                fluid++;
            }
    out->rms = fluid ? (float)sqrt(s2 / (double)fluid) : 0.0f;
    out->max_abs = (float)mx;
    return DG_OK;
}

static dg_result gpu_texture_info(const dg_fluid3d *f, dg_fluid3d_field field, dg_fluid3d_texture_info *out) {
    const g3 *g = G3(f);
    const g3_level *L = &g->lv[0];
    const g3_tex *t = NULL;
    int ch = 0;
    switch (field) {
    case DG_FLUID3D_VELOCITY_FACES: t = &g->vel[g->vel_cur]; break;
    case DG_FLUID3D_PRESSURE: t = &L->x[L->cur]; break;
    case DG_FLUID3D_DENSITY: t = &g->scal[g->scal_cur]; break;
    case DG_FLUID3D_TEMPERATURE: t = &g->scal[g->scal_cur]; ch = 1; break;
    case DG_FLUID3D_FUEL: t = &g->scal[g->scal_cur]; ch = 2; break;
    default:
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_fluid3d_get_texture: field %d is not kept as a texture (use "
                        "VELOCITY_FACES, PRESSURE, DENSITY, TEMPERATURE or FUEL)", (int)field);
    }
    out->gl_name = t->name;
    out->gl_target = g->tex3d ? GL_TEXTURE_3D : GL_TEXTURE_2D;
    out->channel = ch;
    out->atlas_columns = g->tex3d ? 0 : L->cols;
    out->tile_width = L->tw;
    out->tile_height = L->th;
    out->texture_width = g->tex3d ? L->tw : L->aw;
    out->texture_height = g->tex3d ? L->th : L->ah;
    out->texture_depth = g->tex3d ? L->td : 1;
    return DG_OK;
}

static void gpu_info(const dg_fluid3d *f, dg_fluid3d_info *out) {
    const g3 *g = G3(f);
    out->texture_bytes = g->texture_bytes;
    out->minimal_bytes = f->cells * 7 * (g->half ? 2 : 4);
    snprintf(out->path, sizeof out->path, "gpu %s %s %s", g->es3 ? "es3" : "es2", g->tex3d ? "texture3d" : "atlas",
             g->half ? "rgba16f" : "rgba32f");
}

static void gpu_destroy(dg_fluid3d *f) {
    g3 *g = G3(f);
    if (!g) return;
    dgi_ensure_current(g->ctx);
    for (int i = 0; i < 3; i++) {
        dgi_f3_gpu_delete_tex(&g->vel[i]);
        dgi_f3_gpu_delete_tex(&g->scal[i]);
    }
    dgi_f3_gpu_delete_tex(&g->solid);
    dgi_f3_gpu_delete_tex(&g->vort);
    dgi_f3_gpu_delete_tex(&g->force);
    for (int l = 0; l < g->levels; l++) {
        g3_level *L = &g->lv[l];
        dgi_f3_gpu_delete_tex(&L->x[0]);
        dgi_f3_gpu_delete_tex(&L->x[1]);
        dgi_f3_gpu_delete_tex(&L->r);
        dgi_f3_gpu_delete_tex(&L->flag);
        if (L->vbo) glDeleteBuffers(1, &L->vbo);
        dgi_free(L->host_fl);
    }
    for (int p = 0; p < G3_P_COUNT; p++)
        if (g->prog_ready[p]) dgi_program_destroy(&g->prog[p]);
    dgi_f3_gpu_mass_destroy(g);
    dgi_f3_gpu_detail_destroy(g);
    if (g->fbo3d) glDeleteFramebuffers(1, &g->fbo3d);
    dgi_free(g->host);
    dgi_free(g->host_half);
    dgi_free(g);
    f->impl = NULL;
}

const dgi_fluid3d_ops dgi_fluid3d_gpu_ops = {
    gpu_destroy, gpu_set_obstacles, gpu_step, gpu_splat, gpu_read, gpu_write, gpu_clear, gpu_divergence, gpu_texture_info,
    gpu_info, dgi_f3_gpu_read_detail,
};

static void level_dims(g3 *g, g3_level *L, int nx, int ny, int nz) {
    L->nx = nx;
    L->ny = ny;
    L->nz = nz;
    L->tw = nx + 2;
    L->th = ny + 2;
    L->td = nz + 2;
    if (!g->tex3d) {
        g3_layout lay = {0};
        atlas_layout(L->tw, L->th, L->td, g->ctx->caps.max_texture_size, &lay);
        L->cols = lay.cols;
        L->aw = lay.aw;
        L->ah = lay.ah;
    }
}

dg_result dgi_fluid3d_gpu_create(dg_fluid3d *f) {
    g3 *g = (g3 *)dgi_calloc(1, sizeof *g);
    if (!g) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid3d_create: out of memory");
    f->impl = g;
    f->ops = &dgi_fluid3d_gpu_ops;
    g->ctx = f->ctx;
    g->es3 = f->ctx->caps.es3;
    g->tex3d = f->storage == DG_FLUID3D_STORAGE_TEXTURE_3D;
    g->half = f->format == DG_FLUID3D_FORMAT_HALF;
    g->limit = g->half ? G3_HALF_LIMIT : G3_FLOAT_LIMIT;
    if (g->es3) {
        g->internal = g->half ? GL_RGBA16F : GL_RGBA32F;
        g->upload_type = GL_FLOAT;
    } else {
        g->internal = GL_RGBA;
        g->upload_type = GL_HALF_FLOAT_OES;
    }
    g->splats_per_pass = 1;
    if (!g->es3 && !f->ctx->caps.highp_fragment)
        dgi_log(DG_LOG_WARN, "dg_fluid3d_create: the fragment shaders have only mediump floats here; the GPU engine "
                "runs with reduced precision");
    dgi_ensure_current(g->ctx);
    dgi_f3_gpu_save_state(g);
    dg_result r = DG_OK;
    if (g->tex3d) glGenFramebuffers(1, &g->fbo3d);
    g->layers = 1;
    if (g->tex3d) { /* as many layers per draw as the context writes at once, up to 8 */
        GLint bufs = 1, atts = 1;
        glGetIntegerv(GL_MAX_DRAW_BUFFERS, &bufs);
        glGetIntegerv(GL_MAX_COLOR_ATTACHMENTS, &atts);
        int n = bufs < atts ? bufs : atts;
        g->layers = n > 8 ? 8 : n < 1 ? 1 : n;
        if (dgi_f3_gpu_layers_per_draw > 0 && dgi_f3_gpu_layers_per_draw < g->layers) g->layers = dgi_f3_gpu_layers_per_draw;
    }
    /* Levels as the CPU engine: halve (rounding up) while every axis has 8 cells or more. */
    level_dims(g, &g->lv[0], f->nx, f->ny, f->nz);
    g->levels = 1;
    while (g->levels < G3_MAX_LEVELS) {
        g3_level *F = &g->lv[g->levels - 1];
        if (F->nx < 8 || F->ny < 8 || F->nz < 8) break;
        level_dims(g, &g->lv[g->levels], (F->nx + 1) / 2, (F->ny + 1) / 2, (F->nz + 1) / 2);
        g->levels++;
    }
    size_t host = (size_t)g->lv[0].tw * g->lv[0].th * g->lv[0].td * 4;
    g->host = (float *)dgi_malloc(host * sizeof(float));
    if (!g->host) r = dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid3d_create: out of memory");
    g3_level *L0 = &g->lv[0];
    g->nbuf = 2;
    for (int i = 0; i < 2 && r == DG_OK; i++) r = dgi_f3_gpu_create_tex(g, L0, &g->vel[i]);
    for (int i = 0; i < 2 && r == DG_OK; i++) r = dgi_f3_gpu_create_tex(g, L0, &g->scal[i]);
    if (r == DG_OK) r = dgi_f3_gpu_create_tex(g, L0, &g->solid);
    for (int l = 0; l < 1 && r == DG_OK; l++) {
        g3_level *L = &g->lv[l];
        r = dgi_f3_gpu_create_tex(g, L, &L->x[0]);
        if (r == DG_OK) r = dgi_f3_gpu_create_tex(g, L, &L->x[1]);
        if (r == DG_OK) r = dgi_f3_gpu_create_tex(g, L, &L->flag);
        if (r == DG_OK) r = dgi_f3_gpu_level_geometry(g, L);
        if (r == DG_OK) {
            L->host_fl = (float *)dgi_calloc((size_t)L->tw * L->th * L->td, sizeof(float));
            if (!L->host_fl) r = dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid3d_create: out of memory");
        }
    }
    /* The passes every step needs, compiled now so a shader problem shows at creation. */
    int needed[] = {G3_P_ADVECT_VEL, G3_P_ADVECT_SCAL, G3_P_APPLY, G3_P_DIV, G3_P_RELAX, G3_P_GRAD};
    for (size_t i = 0; i < sizeof needed / sizeof needed[0] && r == DG_OK; i++)
        if (!dgi_f3_gpu_program(g, needed[i])) r = dg_last_error_code();
    if (r == DG_OK) r = dgi_f3_gpu_set_obstacles_impl(f, NULL, NULL);
    dgi_f3_gpu_restore_state(g);
    if (r != DG_OK) {
        gpu_destroy(f);
        return r;
    }
    return DG_OK;
}
