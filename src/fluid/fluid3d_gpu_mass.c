/* fluid3d GPU engine: plane render targets (2D targets of their own size,
 * outside the fields' layouts), the inflow faces' ghosts and the
 * mass-conserving correction (dg_fluid3d_params.conserve_mass): the
 * column sums of the grid before and after the advection in one plane
 * pass each, one read-back of 2 width x height texels, the factors worked
 * out on the host as on the CPU engine (dgi_fluid3d_mass_scale) and one
 * scaling pass. */
#include "fluid/fluid3d_gpu_internal.h"

#include <string.h>

bool dgi_f3_gpu_is_plane_pass(int p) { return p == G3_P_MASS || p == G3_P_DETAIL; }

dg_result dgi_f3_gpu_plane_ensure(g3 *g, g3_plane *pl, int w, int h) {
    if (pl->tex.name && pl->w == w && pl->h == h) return DG_OK;
    dgi_f3_gpu_plane_delete(pl);
    if (!g->plane_vbo) {
        /* one quad over the viewport; origin 0, so the passes read gl_FragCoord */
        const float v[6 * 5] = {-1, -1, 0, 0, 0, 1, -1, 0, 0, 0, -1, 1, 0, 0, 0,
                                -1, 1,  0, 0, 0, 1, -1, 0, 0, 0, 1,  1, 0, 0, 0};
        glGenBuffers(1, &g->plane_vbo);
        glBindBuffer(GL_ARRAY_BUFFER, g->plane_vbo);
        glBufferData(GL_ARRAY_BUFFER, (GLsizeiptr)sizeof v, v, GL_STATIC_DRAW);
        glBindBuffer(GL_ARRAY_BUFFER, 0);
    }
    glGenTextures(1, &pl->tex.name);
    glBindTexture(GL_TEXTURE_2D, pl->tex.name);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glTexImage2D(GL_TEXTURE_2D, 0, g->internal, w, h, 0, GL_RGBA, g->upload_type, NULL);
    glBindTexture(GL_TEXTURE_2D, 0);
    glGenFramebuffers(1, &pl->tex.fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, pl->tex.fbo);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, pl->tex.name, 0);
    GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    pl->w = w;
    pl->h = h;
    dg_result r = dgi_gl_check_always(g->ctx, "dg_fluid3d: plane target");
    if (r == DG_OK && status != GL_FRAMEBUFFER_COMPLETE)
        r = dgi_fail(DG_ERR_UNSUPPORTED, "dg_fluid3d: a %dx%d %s plane target is incomplete (status 0x%x)", w, h,
                     g->half ? "half-float" : "float", (unsigned)status);
    if (r != DG_OK) dgi_f3_gpu_plane_delete(pl);
    return r;
}

void dgi_f3_gpu_plane_delete(g3_plane *pl) {
    dgi_f3_gpu_delete_tex(&pl->tex);
    pl->w = pl->h = 0;
}

/* Draw the bound program over the rectangle (x, y, w, h) of plane pl. */
void dgi_f3_gpu_plane_draw(g3 *g, const g3_plane *pl, int x, int y, int w, int h) {
    glBindFramebuffer(GL_FRAMEBUFFER, pl->tex.fbo);
    glViewport(x, y, w, h);
    glBindBuffer(GL_ARRAY_BUFFER, g->plane_vbo);
    glEnableVertexAttribArray(DGI_ATTR_POSITION);
    glEnableVertexAttribArray(DGI_ATTR_EXTRA0);
    glVertexAttribPointer(DGI_ATTR_POSITION, 2, GL_FLOAT, GL_FALSE, 5 * sizeof(float), (const void *)0);
    glVertexAttribPointer(DGI_ATTR_EXTRA0, 3, GL_FLOAT, GL_FALSE, 5 * sizeof(float), (const void *)(2 * sizeof(float)));
    glDrawArrays(GL_TRIANGLES, 0, 6);
    g->draws++;
    glDisableVertexAttribArray(DGI_ATTR_EXTRA0);
    glDisableVertexAttribArray(DGI_ATTR_POSITION);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
}

/* Inflow faces and open faces for the scalar passes (react() in f3_react.glsl). */
void dgi_f3_gpu_ghost_uniforms(g3 *g, dgi_program *prog, const dg_fluid3d_params *prm) {
    (void)g;
    float ghost[DG_FLUID3D_FACE_COUNT][4];
    unsigned m = dgi_fluid3d_ghosts(prm, ghost);
    glUniform3f(dgi_uniform(prog, "u_ghost_lo"), (m & 1u) ? 1.0f : 0.0f, (m & 4u) ? 1.0f : 0.0f, (m & 16u) ? 1.0f : 0.0f);
    glUniform3f(dgi_uniform(prog, "u_ghost_hi"), (m & 2u) ? 1.0f : 0.0f, (m & 8u) ? 1.0f : 0.0f, (m & 32u) ? 1.0f : 0.0f);
    glUniform4fv(dgi_uniform(prog, "u_ghost"), DG_FLUID3D_FACE_COUNT, &ghost[0][0]);
}

/* The ghost texels of each inflow face move with its velocity in the solid
 * velocity texture (a padded RGBA field), as the CPU engine's su, sv, sw. */
void dgi_f3_gpu_inflow_ghosts(const dg_fluid3d *f, const g3_level *L, float *h) {
    const int n[3] = {L->nx, L->ny, L->nz};
    const long stride[3] = {1, L->tw, (long)L->tw * L->th};
    for (int face = 0; face < DG_FLUID3D_FACE_COUNT; face++) {
        int a = face / 2, b = (a + 1) % 3, d = (a + 2) % 3;
        long plane = (face & 1) ? (long)(n[a] + 1) * stride[a] : 0;
        float v[3];
        dgi_fluid3d_inflow_velocity(&f->params, face, v);
        for (int y = 0; y < n[d] + 2; y++)
            for (int x = 0; x < n[b] + 2; x++) {
                long q = plane + (long)x * stride[b] + (long)y * stride[d];
                for (int m = 0; m < 3; m++) h[4 * q + m] = v[m];
            }
    }
}

/* Column sums into the left (before) or right (after) half of the plane. */
dg_result dgi_f3_gpu_mass_sums(g3 *g, const dg_fluid3d_params *prm, float dt, bool after) {
    g3_level *L = &g->lv[0];
    dg_result r = dgi_f3_gpu_plane_ensure(g, &g->mass, 2 * L->nx, L->ny);
    if (r != DG_OK) return r;
    USE(g, G3_P_MASS, L, NULL);
    dgi_f3_gpu_bind_tex(g, prog, "u_scal", 0, &g->scal[g->scal_cur]);
    dgi_f3_gpu_bind_tex(g, prog, "u_vel", 1, &g->vel[g->vel_cur]);
    float ghost[DG_FLUID3D_FACE_COUNT][4];
    unsigned m = dgi_fluid3d_ghosts(prm, ghost);
    glUniform1f(dgi_uniform(prog, "u_after"), after ? 1.0f : 0.0f);
    glUniform1f(dgi_uniform(prog, "u_dt"), dt);
    glUniform3f(dgi_uniform(prog, "u_cross_lo"), (m & 1u) ? 1.0f : 0.0f, (m & 4u) ? 1.0f : 0.0f, (m & 16u) ? 1.0f : 0.0f);
    glUniform3f(dgi_uniform(prog, "u_cross_hi"), (m & 2u) ? 1.0f : 0.0f, (m & 8u) ? 1.0f : 0.0f, (m & 32u) ? 1.0f : 0.0f);
    glUniform3f(dgi_uniform(prog, "u_gd_lo"), ghost[0][0], ghost[2][0], ghost[4][0]);
    glUniform3f(dgi_uniform(prog, "u_gd_hi"), ghost[1][0], ghost[3][0], ghost[5][0]);
    dgi_f3_gpu_plane_draw(g, &g->mass, after ? L->nx : 0, 0, L->nx, L->ny);
    return DG_OK;
}

/* After the advection: the sums after it, the read-back, the factors and
 * the scaling pass. */
dg_result dgi_f3_gpu_conserve_mass(dg_fluid3d *f, float dt) {
    g3 *g = G3(f);
    const dg_fluid3d_params *prm = &f->params;
    g3_level *L = &g->lv[0];
    dg_result r = dgi_f3_gpu_mass_sums(g, prm, dt, true);
    if (r != DG_OK) return r;
    size_t texels = (size_t)g->mass.w * (size_t)g->mass.h;
    if (!g->mass_host) g->mass_host = (float *)dgi_malloc(texels * 4 * sizeof(float));
    if (!g->mass_host) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid3d_step: out of memory");
    glBindFramebuffer(GL_FRAMEBUFFER, g->mass.tex.fbo);
    r = dgi_f3_gpu_read_bound(g, g->mass.w, g->mass.h, g->mass_host);
    if (r != DG_OK) return r;
    double before[4] = {0, 0, 0, 0}, after[4] = {0, 0, 0, 0};
    for (int y = 0; y < g->mass.h; y++)
        for (int x = 0; x < g->mass.w; x++) {
            const float *t = g->mass_host + 4 * ((size_t)y * (size_t)g->mass.w + (size_t)x);
            double *acc = x < L->nx ? before : after;
            for (int c = 0; c < 4; c++) acc[c] += t[c];
        }
    float sd, sf;
    dgi_fluid3d_mass_scale(prm, dt, before[0], before[1], before[2], before[3], after[0], after[1], after[2], &sd, &sf);
    if (sd == 1.0f && sf == 1.0f) return DG_OK;
    int s1 = dgi_f3_gpu_next_of(g, g->scal_cur, -1);
    USE(g, G3_P_SCALE, L, NULL);
    dgi_f3_gpu_bind_tex(g, prog, "u_scal", 0, &g->scal[g->scal_cur]);
    glUniform4f(dgi_uniform(prog, "u_scale"), sd, 1.0f, sf, 1.0f);
    dgi_f3_gpu_draw(g, prog, L, &g->scal[s1], G3_CELLS);
    g->scal_cur = s1;
    return DG_OK;
}

void dgi_f3_gpu_mass_destroy(g3 *g) {
    dgi_f3_gpu_plane_delete(&g->mass);
    dgi_free(g->mass_host);
    g->mass_host = NULL;
    if (g->plane_vbo) glDeleteBuffers(1, &g->plane_vbo);
    g->plane_vbo = 0;
}
