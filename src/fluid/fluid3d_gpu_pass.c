/* fluid3d GPU engine: the programs of the passes, the draw over cells or
 * faces (atlas tiles or 3D layers), the passes of a step and the pressure
 * solve (Jacobi or multigrid V-cycles). */
#include "fluid/fluid3d_gpu_internal.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include <time.h>

#include "dgi_shaders.h"

static const char *const g3_pass_names[G3_P_COUNT] = {
    "fluid3d advect velocity", "fluid3d maccormack velocity", "fluid3d advect scalars", "fluid3d maccormack scalars",
    "fluid3d vorticity",       "fluid3d force",               "fluid3d apply",          "fluid3d divergence",
    "fluid3d relax",           "fluid3d residual",            "fluid3d restrict",       "fluid3d prolong",
    "fluid3d gradient",        "fluid3d splat",               "fluid3d mass sums",      "fluid3d mass scale",
    "fluid3d detail amplitude", "fluid3d detail"};

static const char *pass_source(int p) {
    switch (p) {
    case G3_P_ADVECT_VEL: return dgi_shader_f3_advect_velocity_glsl;
    case G3_P_MC_VEL: return dgi_shader_f3_maccormack_velocity_glsl;
    case G3_P_ADVECT_SCAL: return dgi_shader_f3_advect_scalars_glsl;
    case G3_P_MC_SCAL: return dgi_shader_f3_maccormack_scalars_glsl;
    case G3_P_VORT: return dgi_shader_f3_vorticity_glsl;
    case G3_P_FORCE: return dgi_shader_f3_force_glsl;
    case G3_P_APPLY: return dgi_shader_f3_apply_glsl;
    case G3_P_DIV: return dgi_shader_f3_divergence_glsl;
    case G3_P_RELAX: return dgi_shader_f3_relax_glsl;
    case G3_P_RESID: return dgi_shader_f3_residual_glsl;
    case G3_P_RESTRICT: return dgi_shader_f3_restrict_glsl;
    case G3_P_PROLONG: return dgi_shader_f3_prolong_glsl;
    case G3_P_GRAD: return dgi_shader_f3_gradient_glsl;
    case G3_P_MASS: return dgi_shader_f3_mass_glsl;
    case G3_P_SCALE: return dgi_shader_f3_scale_glsl;
    case G3_P_DETAIL_AMP: return dgi_shader_f3_detail_amp_glsl;
    case G3_P_DETAIL: return dgi_shader_f3_detail_glsl;
    default: return dgi_shader_f3_splat_glsl;
    }
}

/* ------------------------------------------------------------------------ */
/* Passes                                                                    */

dgi_program *dgi_f3_gpu_program(g3 *g, int p) {
    if (g->prog_ready[p]) return &g->prog[p];
    char defines[128];
    snprintf(defines, sizeof defines, "%s#define F3_SPLATS %d\n", g->tex3d ? "#define F3_TEX3D 1\n" : "",
             g->splats_per_pass);
    /* several layers per draw: the pass body becomes a function run once per
     * layer, its results written to one colour attachment each */
    char mrt_head[64] = "", mrt_tail[1024] = "";
    if (g->layers > 1 && !dgi_f3_gpu_is_plane_pass(p)) {
        snprintf(mrt_head, sizeof mrt_head, "#define main f3_layer_main\n");
        size_t k = (size_t)snprintf(mrt_tail, sizeof mrt_tail, "#undef main\n");
        for (int i = 1; i < g->layers; ++i)
            k += (size_t)snprintf(mrt_tail + k, sizeof mrt_tail - k, "layout(location = %d) out vec4 f3_out%d;\n", i, i);
        k += (size_t)snprintf(mrt_tail + k, sizeof mrt_tail - k, "void main() {\n  f3_layer_main();\n  vec4 first = dg_frag_color;\n");
        for (int i = 1; i < g->layers; ++i)
            k += (size_t)snprintf(mrt_tail + k, sizeof mrt_tail - k,
                                  "  g_dz = %d.0;\n  f3_layer_main();\n  f3_out%d = dg_frag_color;\n", i, i);
        snprintf(mrt_tail + k, sizeof mrt_tail - k, "  dg_frag_color = first;\n}\n");
    }
    const bool react = p == G3_P_ADVECT_SCAL || p == G3_P_MC_SCAL;
    dg_result r = dgi_program_build_parts(
        g->ctx, g3_pass_names[p], DGI_GLSL(dgi_shader_f3_fullscreen_vert),
        DGI_GLSL(dgi_shader_f3_common_glsl, mrt_head, react ? dgi_shader_f3_react_glsl : "", pass_source(p), mrt_tail),
        defines, &g->prog[p]);
    if (r != DG_OK) return NULL;
    g->prog_ready[p] = true;
    return &g->prog[p];
}

static void set_level_uniforms(g3 *g, dgi_program *p, const g3_level *L, const g3_level *L2) {
    glUniform3f(dgi_uniform(p, "u_n"), (float)L->nx, (float)L->ny, (float)L->nz);
    glUniform3f(dgi_uniform(p, "u_atlas"), (float)L->cols, (float)L->tw, (float)L->th);
    glUniform2f(dgi_uniform(p, "u_inv_atlas"), 1.0f / (float)(L->aw ? L->aw : 1), 1.0f / (float)(L->ah ? L->ah : 1));
    if (L2) {
        glUniform3f(dgi_uniform(p, "u_atlas2"), (float)L2->cols, (float)L2->tw, (float)L2->th);
        glUniform2f(dgi_uniform(p, "u_inv_atlas2"), 1.0f / (float)(L2->aw ? L2->aw : 1), 1.0f / (float)(L2->ah ? L2->ah : 1));
    }
    glUniform1f(dgi_uniform(p, "u_limit"), g->limit);
}

void dgi_f3_gpu_bind_tex(g3 *g, dgi_program *p, const char *name, int unit, const g3_tex *t) {
    glActiveTexture(GL_TEXTURE0 + (GLenum)unit);
    glBindTexture(g->tex3d ? GL_TEXTURE_3D : GL_TEXTURE_2D, t->name);
    glUniform1i(dgi_uniform(p, name), unit);
}

/* Draw program p over the region of level L into dst. */
void dgi_f3_gpu_draw(g3 *g, dgi_program *p, const g3_level *L, const g3_tex *dst, int region) {
    glBindBuffer(GL_ARRAY_BUFFER, L->vbo);
    glEnableVertexAttribArray(DGI_ATTR_POSITION);
    glEnableVertexAttribArray(DGI_ATTR_EXTRA0);
    glVertexAttribPointer(DGI_ATTR_POSITION, 2, GL_FLOAT, GL_FALSE, 5 * sizeof(float), (const void *)0);
    glVertexAttribPointer(DGI_ATTR_EXTRA0, 3, GL_FLOAT, GL_FALSE, 5 * sizeof(float), (const void *)(2 * sizeof(float)));
    GLint slice = dgi_uniform(p, "u_slice");
    int first = region == G3_CELLS ? 0 : L->cell_verts;
    int count = region == G3_CELLS ? L->cell_verts : L->face_verts;
    if (g->tex3d) {
        glBindFramebuffer(GL_FRAMEBUFFER, g->fbo3d);
        glViewport(0, 0, L->tw, L->th);
        int k1 = region == G3_CELLS ? L->nz : L->nz + 1;
        const int N = g->layers;
        for (int k = 1; k <= k1; k += N) {
            /* layers k .. k + m - 1 on attachments 0 .. m - 1; outputs
             * beyond the last layer go nowhere */
            int m = k1 - k + 1 < N ? k1 - k + 1 : N;
            GLenum bufs[8];
            for (int i = 0; i < N; ++i) {
                if (i < m) glFramebufferTextureLayer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0 + (GLenum)i, dst->name, 0, k + i);
                else if (i > 0) glFramebufferTextureLayer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0 + (GLenum)i, 0, 0, 0);
                bufs[i] = i < m ? GL_COLOR_ATTACHMENT0 + (GLenum)i : GL_NONE;
            }
            if (N > 1) glDrawBuffers(N, bufs);
            glUniform1f(slice, (float)k);
            glDrawArrays(GL_TRIANGLES, first, count);
            g->draws++;
        }
        if (N > 1) { /* back to one attachment: read-back and uploads use attachment 0 */
            for (int i = 1; i < N; ++i) glFramebufferTextureLayer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0 + (GLenum)i, 0, 0, 0);
            const GLenum one = GL_COLOR_ATTACHMENT0;
            glDrawBuffers(1, &one);
        }
    } else {
        glBindFramebuffer(GL_FRAMEBUFFER, dst->fbo);
        glViewport(0, 0, L->aw, L->ah);
        glUniform1f(slice, 0.0f);
        glDrawArrays(GL_TRIANGLES, first, count);
        g->draws++;
    }
    glDisableVertexAttribArray(DGI_ATTR_EXTRA0);
    glDisableVertexAttribArray(DGI_ATTR_POSITION);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
}

dgi_program *dgi_f3_gpu_use(g3 *g, int p, const g3_level *L, const g3_level *L2) {
    dgi_program *prog = dgi_f3_gpu_program(g, p);
    if (!prog) return NULL;
    dgi_program_use(prog);
    set_level_uniforms(g, prog, L, L2);
    return prog;
}

int dgi_f3_gpu_next_of(const g3 *g, int cur, int avoid) {
    for (int i = 0; i < g->nbuf; i++)
        if (i != cur && i != avoid) return i;
    return 0;
}

/* Textures made at their first use, so a simulation holds what its
 * parameters need. */
dg_result dgi_f3_gpu_ensure_tex(g3 *g, const g3_level *L, g3_tex *t) { return t->name ? DG_OK : dgi_f3_gpu_create_tex(g, L, t); }

dg_result dgi_f3_gpu_pass_advect(g3 *g, const dg_fluid3d_params *prm, float dt) {
    g3_level *L = &g->lv[0];
    bool mc = prm->advection == DG_FLUID3D_ADVECT_MACCORMACK;
    float kv = prm->velocity_dissipation > 0.0f ? 1.0f / (1.0f + prm->velocity_dissipation * dt) : 1.0f;
    if (mc && g->nbuf < 3) {
        dg_result r = dgi_f3_gpu_create_tex(g, L, &g->vel[2]);
        if (r == DG_OK) r = dgi_f3_gpu_create_tex(g, L, &g->scal[2]);
        if (r != DG_OK) return r;
        g->nbuf = 3;
    }
    int v0 = g->vel_cur, v1 = dgi_f3_gpu_next_of(g, v0, -1), v2 = dgi_f3_gpu_next_of(g, v0, v1);
    int s0 = g->scal_cur, s1 = dgi_f3_gpu_next_of(g, s0, -1), s2 = dgi_f3_gpu_next_of(g, s0, s1);
    {
        USE(g, G3_P_ADVECT_VEL, L, NULL);
        dgi_f3_gpu_bind_tex(g, prog, "u_vel", 0, &g->vel[v0]);
        glUniform1f(dgi_uniform(prog, "u_dt"), dt);
        glUniform1f(dgi_uniform(prog, "u_kv"), mc ? 1.0f : kv);
        dgi_f3_gpu_draw(g, prog, L, &g->vel[v1], G3_FACES);
    }
    {
        USE(g, G3_P_ADVECT_SCAL, L, NULL);
        dgi_f3_gpu_bind_tex(g, prog, "u_vel", 0, &g->vel[v0]);
        dgi_f3_gpu_bind_tex(g, prog, "u_scal", 1, &g->scal[s0]);
        dgi_f3_gpu_bind_tex(g, prog, "u_flag", 2, &L->flag);
        glUniform1f(dgi_uniform(prog, "u_dt"), dt);
        glUniform1f(dgi_uniform(prog, "u_react"), mc ? 0.0f : 1.0f);
        glUniform3f(dgi_uniform(prog, "u_keep"), 1.0f / (1.0f + prm->density_dissipation * dt),
                    1.0f / (1.0f + prm->temperature_dissipation * dt), 1.0f / (1.0f + prm->fuel_dissipation * dt));
        glUniform4f(dgi_uniform(prog, "u_burn"), prm->burn_rate * dt, prm->ignition_temperature, prm->burn_heat,
                    prm->burn_smoke);
        dgi_f3_gpu_ghost_uniforms(g, prog, prm);
        dgi_f3_gpu_draw(g, prog, L, &g->scal[s1], G3_CELLS);
    }
    if (!mc) {
        g->vel_cur = v1;
        g->scal_cur = s1;
        return DG_OK;
    }
    {
        USE(g, G3_P_MC_VEL, L, NULL);
        dgi_f3_gpu_bind_tex(g, prog, "u_vel", 0, &g->vel[v0]);
        dgi_f3_gpu_bind_tex(g, prog, "u_fwd", 1, &g->vel[v1]);
        glUniform1f(dgi_uniform(prog, "u_dt"), dt);
        glUniform1f(dgi_uniform(prog, "u_kv"), kv);
        dgi_f3_gpu_draw(g, prog, L, &g->vel[v2], G3_FACES);
    }
    {
        USE(g, G3_P_MC_SCAL, L, NULL);
        dgi_f3_gpu_bind_tex(g, prog, "u_vel", 0, &g->vel[v0]);
        dgi_f3_gpu_bind_tex(g, prog, "u_scal", 1, &g->scal[s0]);
        dgi_f3_gpu_bind_tex(g, prog, "u_fwd", 2, &g->scal[s1]);
        dgi_f3_gpu_bind_tex(g, prog, "u_flag", 3, &L->flag);
        glUniform1f(dgi_uniform(prog, "u_dt"), dt);
        glUniform1f(dgi_uniform(prog, "u_react"), 1.0f);
        glUniform3f(dgi_uniform(prog, "u_keep"), 1.0f / (1.0f + prm->density_dissipation * dt),
                    1.0f / (1.0f + prm->temperature_dissipation * dt), 1.0f / (1.0f + prm->fuel_dissipation * dt));
        glUniform4f(dgi_uniform(prog, "u_burn"), prm->burn_rate * dt, prm->ignition_temperature, prm->burn_heat,
                    prm->burn_smoke);
        dgi_f3_gpu_ghost_uniforms(g, prog, prm);
        dgi_f3_gpu_draw(g, prog, L, &g->scal[s2], G3_CELLS);
    }
    g->vel_cur = v2;
    g->scal_cur = s2;
    return DG_OK;
}

dg_result dgi_f3_gpu_pass_vorticity(g3 *g) {
    g3_level *L = &g->lv[0];
    dg_result er = dgi_f3_gpu_ensure_tex(g, L, &g->vort);
    if (er != DG_OK) return er;
    USE(g, G3_P_VORT, L, NULL);
    dgi_f3_gpu_bind_tex(g, prog, "u_vel", 0, &g->vel[g->vel_cur]);
    dgi_f3_gpu_draw(g, prog, L, &g->vort, G3_CELLS);
    return DG_OK;
}

dg_result dgi_f3_gpu_pass_forces(g3 *g, const dg_fluid3d_params *prm, float dt) {
    g3_level *L = &g->lv[0];
    bool buoyant = prm->buoyancy_density != 0.0f || prm->buoyancy_temperature != 0.0f;
    bool gravity = prm->gravity.x != 0.0f || prm->gravity.y != 0.0f || prm->gravity.z != 0.0f;
    bool vortex = prm->vorticity != 0.0f;
    bool forces = vortex || buoyant || gravity;
    if (vortex) {
        dg_result r = dgi_f3_gpu_pass_vorticity(g);
        if (r != DG_OK) return r;
    }
    if (forces) {
        dg_result er = dgi_f3_gpu_ensure_tex(g, L, &g->force);
        if (er != DG_OK) return er;
        USE(g, G3_P_FORCE, L, NULL);
        dgi_f3_gpu_bind_tex(g, prog, "u_vort", 0, vortex ? &g->vort : &L->flag); /* unread without vorticity */
        dgi_f3_gpu_bind_tex(g, prog, "u_scal", 1, &g->scal[g->scal_cur]);
        dgi_f3_gpu_bind_tex(g, prog, "u_flag", 2, &L->flag);
        glUniform1f(dgi_uniform(prog, "u_eps"), prm->vorticity);
        glUniform1f(dgi_uniform(prog, "u_vortex"), vortex ? 1.0f : 0.0f);
        glUniform2f(dgi_uniform(prog, "u_ab"), prm->buoyancy_density, prm->buoyancy_temperature);
        dgi_f3_gpu_draw(g, prog, L, &g->force, G3_CELLS);
    }
    int v0 = g->vel_cur, v1 = dgi_f3_gpu_next_of(g, v0, -1);
    USE(g, G3_P_APPLY, L, NULL);
    dgi_f3_gpu_bind_tex(g, prog, "u_vel", 0, &g->vel[v0]);
    /* Without forces the shader never reads u_force: any texture will do. */
    dgi_f3_gpu_bind_tex(g, prog, "u_force", 1, forces ? &g->force : &L->flag);
    dgi_f3_gpu_bind_tex(g, prog, "u_flag", 2, &L->flag);
    dgi_f3_gpu_bind_tex(g, prog, "u_solid", 3, &g->solid);
    glUniform1f(dgi_uniform(prog, "u_dt"), dt);
    glUniform1f(dgi_uniform(prog, "u_forces"), forces ? 1.0f : 0.0f);
    glUniform3f(dgi_uniform(prog, "u_g"), prm->gravity.x * dt, prm->gravity.y * dt, prm->gravity.z * dt);
    dgi_f3_gpu_draw(g, prog, L, &g->vel[v1], G3_FACES);
    g->vel_cur = v1;
    return DG_OK;
}

/* Divergence of the current velocity into dst (q from P's current level
 * unless cold). */
dg_result dgi_f3_gpu_pass_divergence(g3 *g, g3_tex *dst, bool cold) {
    g3_level *L = &g->lv[0];
    dg_result er = dgi_f3_gpu_ensure_tex(g, L, dst);
    if (er != DG_OK) return er;
    USE(g, G3_P_DIV, L, NULL);
    dgi_f3_gpu_bind_tex(g, prog, "u_vel", 0, &g->vel[g->vel_cur]);
    dgi_f3_gpu_bind_tex(g, prog, "u_flag", 1, &L->flag);
    dgi_f3_gpu_bind_tex(g, prog, "u_p", 2, &L->x[L->cur]);
    glUniform1f(dgi_uniform(prog, "u_cold"), cold ? 1.0f : 0.0f);
    dgi_f3_gpu_draw(g, prog, L, dst, G3_CELLS);
    return DG_OK;
}

static dg_result relax(g3 *g, g3_level *L, float color) {
    USE(g, G3_P_RELAX, L, NULL);
    dgi_f3_gpu_bind_tex(g, prog, "u_x", 0, &L->x[L->cur]);
    glUniform1f(dgi_uniform(prog, "u_color"), color);
    dgi_f3_gpu_draw(g, prog, L, &L->x[1 - L->cur], G3_CELLS);
    L->cur = 1 - L->cur;
    return DG_OK;
}

static dg_result smooth(g3 *g, g3_level *L, int sweeps) {
    for (int s = 0; s < sweeps; s++)
        for (int color = 0; color < 2; color++) {
            dg_result r = relax(g, L, (float)color);
            if (r != DG_OK) return r;
        }
    return DG_OK;
}

#define G3_COARSEST_SWEEPS 24 /* as the CPU engine */

static dg_result residual(g3 *g, g3_level *L) {
    dg_result er = dgi_f3_gpu_ensure_tex(g, L, &L->r);
    if (er != DG_OK) return er;
    USE(g, G3_P_RESID, L, NULL);
    dgi_f3_gpu_bind_tex(g, prog, "u_x", 0, &L->x[L->cur]);
    dgi_f3_gpu_draw(g, prog, L, &L->r, G3_CELLS);
    return DG_OK;
}

static dg_result vcycle(g3 *g, int l, int nu) {
    g3_level *L = &g->lv[l];
    if (l == g->levels - 1) return smooth(g, L, G3_COARSEST_SWEEPS);
    g3_level *C = &g->lv[l + 1];
    dg_result r = smooth(g, L, nu);
    if (r == DG_OK) r = residual(g, L);
    if (r != DG_OK) return r;
    {
        USE(g, G3_P_RESTRICT, C, L);
        dgi_f3_gpu_bind_tex(g, prog, "u_r", 0, &L->r);
        dgi_f3_gpu_bind_tex(g, prog, "u_flag", 1, &C->flag);
        glUniform3f(dgi_uniform(prog, "u_nf"), (float)L->nx, (float)L->ny, (float)L->nz);
        dgi_f3_gpu_draw(g, prog, C, &C->x[C->cur], G3_CELLS);
    }
    r = vcycle(g, l + 1, nu);
    if (r != DG_OK) return r;
    {
        USE(g, G3_P_PROLONG, L, C);
        dgi_f3_gpu_bind_tex(g, prog, "u_x", 0, &L->x[L->cur]);
        dgi_f3_gpu_bind_tex(g, prog, "u_xc", 1, &C->x[C->cur]);
        dgi_f3_gpu_draw(g, prog, L, &L->x[1 - L->cur], G3_CELLS);
        L->cur = 1 - L->cur;
    }
    return smooth(g, L, nu);
}

static int vcycle_work(const g3 *g, int nu) {
    double w = 0.0, fine = (double)g->lv[0].nx * g->lv[0].ny * g->lv[0].nz;
    for (int l = 0; l < g->levels; l++) {
        double cells = (double)g->lv[l].nx * g->lv[l].ny * g->lv[l].nz;
        double sweeps = l == g->levels - 1 ? G3_COARSEST_SWEEPS : 2.0 * nu + 2.0;
        w += sweeps * cells / fine;
    }
    return (int)ceil(w);
}

/* Largest |residual| over the fluid cells (adaptive mode; reads back). */
static dg_result max_residual(g3 *g, float *out) {
    g3_level *L = &g->lv[0];
    dg_result r = residual(g, L);
    if (r == DG_OK) r = dgi_f3_gpu_read_level0(g, &L->r);
    if (r != DG_OK) return r;
    float mx = 0.0f;
    size_t n = (size_t)L->tw * L->th * L->td;
    for (size_t i = 0; i < n; i++) {
        float a = fabsf(g->host[4 * i]);
        mx = a > mx ? a : mx;
    }
    *out = mx;
    return DG_OK;
}

static double now_ms(void) {
    struct timespec ts;
    timespec_get(&ts, TIME_UTC);
    return 1e3 * (double)ts.tv_sec + 1e-6 * (double)ts.tv_nsec;
}

dg_result dgi_f3_gpu_solve_pressure(dg_fluid3d *f) {
    g3 *g = G3(f);
    const dg_fluid3d_params *prm = &f->params;
    g3_level *L0 = &g->lv[0];
    bool mg = prm->pressure == DG_FLUID3D_PRESSURE_MULTIGRID;
    if (mg) {
        dg_result er = dgi_f3_gpu_ensure_levels(g);
        if (er != DG_OK) return er;
    }
    int cap = prm->iterations;
    int block = prm->adaptive == DG_FLUID3D_ADAPTIVE_OFF ? cap : prm->check_interval;
    if (block < 1) block = 1;
    int work = mg ? (g->levels > 1 ? vcycle_work(g, prm->multigrid_smooth) : 2 * prm->multigrid_smooth + 1) : 1;
    double t0 = now_ms();
    int done = 0;
    dg_result r = DG_OK;
    float res = 0.0f;
    if (prm->adaptive == DG_FLUID3D_ADAPTIVE_DIVERGENCE) {
        r = max_residual(g, &res);
        if (r != DG_OK) return r;
        if (res <= prm->divergence_target) cap = 0;
    }
    while (done < cap && r == DG_OK) {
        int n = block < cap - done ? block : cap - done;
        if (!mg)
            for (int i = 0; i < n && r == DG_OK; i++) r = relax(g, L0, -1.0f);
        else if (g->levels > 1)
            for (int i = 0; i < n && r == DG_OK; i++) r = vcycle(g, 0, prm->multigrid_smooth);
        else
            r = smooth(g, L0, n * (2 * prm->multigrid_smooth + 1));
        done += n;
        if (r != DG_OK) break;
        if (prm->adaptive == DG_FLUID3D_ADAPTIVE_DIVERGENCE) {
            r = max_residual(g, &res);
            if (r == DG_OK && res <= prm->divergence_target) break;
        }
        if (prm->adaptive == DG_FLUID3D_ADAPTIVE_TIME) {
            glFinish();
            if (now_ms() - t0 >= prm->time_budget_ms) break;
        }
    }
    f->stats.pressure_seconds = 1e-3 * (now_ms() - t0);
    f->stats.iterations = done;
    f->stats.pressure_work = done * work;
    return r;
}

dg_result dgi_f3_gpu_pass_gradient(g3 *g) {
    g3_level *L = &g->lv[0];
    int v0 = g->vel_cur, v1 = dgi_f3_gpu_next_of(g, v0, -1);
    USE(g, G3_P_GRAD, L, NULL);
    dgi_f3_gpu_bind_tex(g, prog, "u_vel", 0, &g->vel[v0]);
    dgi_f3_gpu_bind_tex(g, prog, "u_p", 1, &L->x[L->cur]);
    dgi_f3_gpu_draw(g, prog, L, &g->vel[v1], G3_FACES);
    g->vel_cur = v1;
    return DG_OK;
}
