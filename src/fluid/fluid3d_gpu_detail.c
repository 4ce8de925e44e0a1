/* fluid3d GPU engine: render-time detail (dg_fluid3d_read_detail). One
 * cells pass writes each cell's amplitude; the noise tile (made on the
 * host, dgi_fluid3d_detail_tile) is a 2D texture; then each plane draw
 * writes four fine z slices into the RGBA channels of a (factor width) x
 * (factor height) target, read back into the caller's array. The same
 * arithmetic as the CPU engine (fluid3d_detail.c). */
#include "fluid/fluid3d_gpu_internal.h"
#include "core/texture_internal.h"

#include <string.h>

static dg_result upload_tile(g3 *g, int T, const float *tile) {
    size_t n = (size_t)T * T * T;
    float *rgba = (float *)dgi_calloc(n * 4, sizeof(float));
    uint16_t *halves = g->upload_type != GL_FLOAT ? (uint16_t *)dgi_malloc(n * 4 * sizeof(uint16_t)) : NULL;
    if (!rgba || (g->upload_type != GL_FLOAT && !halves)) {
        dgi_free(rgba);
        dgi_free(halves);
        return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid3d_read_detail: out of memory");
    }
    /* texel (x, y + T z) holds fine cell (x, y, z) of the tile: the tile's own order */
    for (size_t i = 0; i < n; i++)
        for (int c = 0; c < 3; c++) rgba[4 * i + (size_t)c] = tile[3 * i + (size_t)c];
    if (halves)
        for (size_t i = 0; i < n * 4; i++) halves[i] = dgi_float_to_half(rgba[i]);
    if (!g->detail_tile) glGenTextures(1, &g->detail_tile);
    glBindTexture(GL_TEXTURE_2D, g->detail_tile);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, g->internal, T, T * T, 0, GL_RGBA, g->upload_type,
                 halves ? (const void *)halves : (const void *)rgba);
    glBindTexture(GL_TEXTURE_2D, 0);
    dgi_free(rgba);
    dgi_free(halves);
    return dgi_gl_check_always(g->ctx, "dg_fluid3d_read_detail: noise tile");
}

static dg_result detail_passes(dg_fluid3d *f, dg_fluid3d_field field, const dg_fluid3d_detail_desc *d, const float *tile,
                               float *out) {
    g3 *g = G3(f);
    g3_level *L = &g->lv[0];
    const int F = d->factor, T = DGI_F3_DETAIL_TILE_CELLS * F;
    const int FX = F * f->nx, FY = F * f->ny, FZ = F * f->nz;
    dg_result r = dgi_f3_gpu_ensure_tex(g, L, &g->detail_amp);
    if (r == DG_OK) r = upload_tile(g, T, tile);
    if (r == DG_OK) r = dgi_f3_gpu_plane_ensure(g, &g->detail, FX, FY);
    if (r != DG_OK) return r;
    {
        USE(g, G3_P_DETAIL_AMP, L, NULL);
        dgi_f3_gpu_bind_tex(g, prog, "u_vel", 0, &g->vel[g->vel_cur]);
        glUniform1f(dgi_uniform(prog, "u_strength"), d->strength);
        dgi_f3_gpu_draw(g, prog, L, &g->detail_amp, G3_CELLS);
    }
    float *rgba = (float *)dgi_malloc((size_t)FX * FY * 4 * sizeof(float));
    if (!rgba) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid3d_read_detail: out of memory");
    dgi_program *prog = dgi_f3_gpu_use(g, G3_P_DETAIL, L, NULL);
    if (!prog) {
        dgi_free(rgba);
        return dg_last_error_code();
    }
    dgi_f3_gpu_bind_tex(g, prog, "u_scal", 0, &g->scal[g->scal_cur]);
    dgi_f3_gpu_bind_tex(g, prog, "u_amp", 1, &g->detail_amp);
    glActiveTexture(GL_TEXTURE2);
    glBindTexture(GL_TEXTURE_2D, g->detail_tile);
    glUniform1i(dgi_uniform(prog, "u_tile"), 2);
    glUniform1f(dgi_uniform(prog, "u_factor"), (float)F);
    glUniform1f(dgi_uniform(prog, "u_tile_n"), (float)T);
    glUniform2f(dgi_uniform(prog, "u_inv_tile"), 1.0f / (float)T, 1.0f / (float)(T * T));
    glUniform1f(dgi_uniform(prog, "u_fz"), (float)FZ);
    glUniform1f(dgi_uniform(prog, "u_channel"), field == DG_FLUID3D_TEMPERATURE ? 1.0f : field == DG_FLUID3D_FUEL ? 2.0f : 0.0f);
    const size_t slice = (size_t)FX * FY;
    for (int k0 = 0; k0 < FZ && r == DG_OK; k0 += 4) {
        glUniform1f(dgi_uniform(prog, "u_k0"), (float)k0);
        dgi_f3_gpu_plane_draw(g, &g->detail, 0, 0, FX, FY);
        r = dgi_f3_gpu_read_bound(g, FX, FY, rgba);
        for (int m = 0; m < 4 && k0 + m < FZ && r == DG_OK; m++) {
            float *o = out + slice * (size_t)(k0 + m);
            for (size_t i = 0; i < slice; i++) o[i] = rgba[4 * i + (size_t)m];
        }
    }
    dgi_free(rgba);
    if (r == DG_OK) r = dgi_gl_check_always(g->ctx, "dg_fluid3d_read_detail");
    return r;
}

dg_result dgi_f3_gpu_read_detail(dg_fluid3d *f, dg_fluid3d_field field, const dg_fluid3d_detail_desc *d,
                                 const float *tile, float *out) {
    g3 *g = G3(f);
    dgi_f3_gpu_save_state(g);
    dg_result r = detail_passes(f, field, d, tile, out);
    dgi_f3_gpu_restore_state(g);
    return r;
}

void dgi_f3_gpu_detail_destroy(g3 *g) {
    dgi_f3_gpu_delete_tex(&g->detail_amp);
    dgi_f3_gpu_plane_delete(&g->detail);
    if (g->detail_tile) glDeleteTextures(1, &g->detail_tile);
    g->detail_tile = 0;
}
