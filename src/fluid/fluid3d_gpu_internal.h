/* fluid3d GPU engine internals, shared by its three files: fluid3d_gpu.c
 * (capabilities, the engine operations, creation), fluid3d_gpu_storage.c
 * (GL state, textures and transfers, obstacle flags of every level) and
 * fluid3d_gpu_pass.c (programs, draws, the passes of a step and the
 * pressure solve). Not installed. */
#ifndef DMGL_FLUID3D_GPU_INTERNAL_H
#define DMGL_FLUID3D_GPU_INTERNAL_H

#include "fluid/fluid3d_internal.h"
#include "core/context_internal.h"
#include "core/gl_state.h"
#include "shader/shader_util.h"

#define G3_MAX_LEVELS 12
#define G3_MAX_SPLATS_PER_PASS 16
#define G3_HALF_LIMIT 65000.0f
#define G3_FLOAT_LIMIT 3.0e38f

typedef struct g3_tex {
    GLuint name;
    GLuint fbo; /* atlas: a framebuffer with this texture attached */
} g3_tex;

typedef struct g3_level {
    int nx, ny, nz;
    int tw, th, td;         /* texels per axis of the padded grid (n + 2)      */
    int cols, aw, ah;       /* atlas: tiles per row, atlas size                */
    g3_tex x[2];            /* pressure / correction ping-pong (x, b, n, fl)   */
    int cur;
    g3_tex r;               /* residual                                        */
    g3_tex flag;            /* (fl, n, 0, 0), uploaded                         */
    GLuint vbo;             /* cells quads, then faces quads                   */
    int cell_verts, face_verts;
    float *host_fl;         /* padded flags (host)                             */
} g3_level;

enum { G3_CELLS = 0, G3_FACES = 1 };

enum {
    G3_P_ADVECT_VEL = 0,
    G3_P_MC_VEL,
    G3_P_ADVECT_SCAL,
    G3_P_MC_SCAL,
    G3_P_VORT,
    G3_P_FORCE,
    G3_P_APPLY,
    G3_P_DIV,
    G3_P_RELAX,
    G3_P_RESID,
    G3_P_RESTRICT,
    G3_P_PROLONG,
    G3_P_GRAD,
    G3_P_SPLAT,
    G3_P_MASS,      /* column sums of the mass-conserving correction (a plane pass) */
    G3_P_SCALE,     /* the correction's scaling of smoke and fuel                  */
    G3_P_DETAIL_AMP, /* render-time detail: the cells' amplitude                   */
    G3_P_DETAIL,     /* render-time detail: four fine slices (a plane pass)        */
    G3_P_COUNT
};

/* A 2D render target of its own size (not a field layout): the column sums
 * of the mass correction, the slices of the detail field. */
typedef struct g3_plane {
    g3_tex tex;
    int w, h;
} g3_plane;

typedef struct g3 {
    dg_context *ctx;
    bool tex3d, half, es3;
    GLint internal;
    GLenum upload_format, upload_type;
    float limit;
    int splats_per_pass;
    g3_level lv[G3_MAX_LEVELS];
    int levels;
    g3_tex vel[3], scal[3];  /* the third of each only for MacCormack */
    int vel_cur, scal_cur, nbuf;
    bool levels_ready;       /* multigrid levels 1.. exist (made at the first multigrid solve) */
    g3_tex solid, vort, force;
    GLuint fbo3d;
    int layers;              /* 3D textures: layers written per draw (MRT), 1..8 */
    dgi_program prog[G3_P_COUNT];
    bool prog_ready[G3_P_COUNT];
    unsigned open_faces;
    dg_fluid3d_params built; /* the boundary the flags and the solid texture's ghosts were made for */
    bool flags_uploaded;
    g3_plane mass;           /* column sums: before (left half), after (right half) */
    float *mass_host;
    GLuint plane_vbo;        /* one quad over a plane target */
    g3_tex detail_amp;       /* render-time detail: amplitude per cell (made at the first use) */
    g3_plane detail;         /* four fine slices */
    GLuint detail_tile;      /* the noise tile, 2D */
    int solid_cells;
    int draws;
    float *host;            /* scratch: one padded RGBA field              */
    uint16_t *host_half;    /* scratch for ES 2 half-float transfers        */
    size_t texture_bytes;
    /* saved state of the caller */
    dgi_gl_state saved; /* the application's GL state during a step */
} g3;

#define G3(f) ((g3 *)(f)->impl)

/* Bind program p of this pass or return its error. */
#define USE(g, p, L, L2)                                                                                               \
    dgi_program *prog = dgi_f3_gpu_use(g, p, L, L2);                                                                              \
    if (!prog) return dg_last_error_code()

/* fluid3d_gpu_storage.c */
void dgi_f3_gpu_save_state(g3 *g);
void dgi_f3_gpu_restore_state(g3 *g);
dg_result dgi_f3_gpu_upload(g3 *g, const g3_level *L, g3_tex *t, const float *padded);
dg_result dgi_f3_gpu_download(g3 *g, const g3_level *L, const g3_tex *t, float *padded);
dg_result dgi_f3_gpu_create_tex(g3 *g, const g3_level *L, g3_tex *t);
void dgi_f3_gpu_delete_tex(g3_tex *t);
dg_result dgi_f3_gpu_level_geometry(g3 *g, g3_level *L);
dg_result dgi_f3_gpu_upload_level_flags(g3 *g, g3_level *L, bool reset_pressure);
dg_result dgi_f3_gpu_ensure_levels(g3 *g);
dg_result dgi_f3_gpu_set_obstacles_impl(dg_fluid3d *f, const uint8_t *solid, const float *velocity);

/* fluid3d_gpu_pass.c */
dgi_program *dgi_f3_gpu_program(g3 *g, int p);
void dgi_f3_gpu_bind_tex(g3 *g, dgi_program *p, const char *name, int unit, const g3_tex *t);
void dgi_f3_gpu_draw(g3 *g, dgi_program *p, const g3_level *L, const g3_tex *dst, int region);
dgi_program *dgi_f3_gpu_use(g3 *g, int p, const g3_level *L, const g3_level *L2);
int dgi_f3_gpu_next_of(const g3 *g, int cur, int avoid);
dg_result dgi_f3_gpu_ensure_tex(g3 *g, const g3_level *L, g3_tex *t);
dg_result dgi_f3_gpu_pass_advect(g3 *g, const dg_fluid3d_params *prm, float dt);
dg_result dgi_f3_gpu_pass_vorticity(g3 *g);
dg_result dgi_f3_gpu_pass_forces(g3 *g, const dg_fluid3d_params *prm, float dt);
dg_result dgi_f3_gpu_pass_divergence(g3 *g, g3_tex *dst, bool cold);
dg_result dgi_f3_gpu_solve_pressure(dg_fluid3d *f);
dg_result dgi_f3_gpu_pass_gradient(g3 *g);

/* fluid3d_gpu_mass.c: plane targets, inflow ghosts, the mass correction */
bool dgi_f3_gpu_is_plane_pass(int p);
dg_result dgi_f3_gpu_plane_ensure(g3 *g, g3_plane *pl, int w, int h);
void dgi_f3_gpu_plane_delete(g3_plane *pl);
void dgi_f3_gpu_plane_draw(g3 *g, const g3_plane *pl, int x, int y, int w, int h);
dg_result dgi_f3_gpu_read_bound(g3 *g, int w, int h, float *out);
void dgi_f3_gpu_ghost_uniforms(g3 *g, dgi_program *prog, const dg_fluid3d_params *prm);
void dgi_f3_gpu_inflow_ghosts(const dg_fluid3d *f, const g3_level *L, float *padded_rgba);
dg_result dgi_f3_gpu_mass_sums(g3 *g, const dg_fluid3d_params *prm, float dt, bool after);
dg_result dgi_f3_gpu_conserve_mass(dg_fluid3d *f, float dt);
void dgi_f3_gpu_mass_destroy(g3 *g);

/* fluid3d_gpu_detail.c */
void dgi_f3_gpu_detail_destroy(g3 *g);

/* fluid3d_gpu.c */
dg_result dgi_f3_gpu_read_level0(g3 *g, const g3_tex *t);

#endif
