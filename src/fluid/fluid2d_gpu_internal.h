/* fluid2d GPU engine internals, shared by its three files:
 * fluid2d_gpu.c (storage choice, layout, the step, creation),
 * fluid2d_gpu_pass.c (textures, programs, uniforms, one pass, GL state) and
 * fluid2d_gpu_io.c (read-back and upload, obstacles, fields, rendering).
 * Not installed. */
#ifndef DMGL_FLUID2D_GPU_INTERNAL_H
#define DMGL_FLUID2D_GPU_INTERNAL_H

#include "fluid/fluid2d_gpu.h"

#include "core/context_internal.h"
#include "core/gl_state.h"
#include "shader/shader_backend.h"

/* Pass kinds; each is a DG_PASS_* define of the one fragment source. */
enum {
    PASS_VEL = 0,
    PASS_PREDICT_VEL,
    PASS_JACOBI,
    PASS_GRADIENT,
    PASS_SCALARS,
    PASS_PREDICT_S,
    PASS_COLOR,
    PASS_COPY_OBS,
    PASS_MG_SMOOTH,
    PASS_MG_RESTRICT,
    PASS_MG_PROLONG,
    PASS_BURN,
    PASS_COUNT
};
_Static_assert(PASS_COUNT <= DGI_F2_PROFILE_KINDS, "the profile has a slot per pass kind");
extern const char *const dgi_f2_gpu_pass_define[PASS_COUNT];

/* Variant bits of a program. */
#define V_OBST (1u << 0)
#define V_MC (1u << 1)
#define V_VORT (1u << 2)
#define V_HALF1 (1u << 3) /* fixed: this draw writes z, w */
#define V_HAT_S (1u << 4) /* fixed: the hat texture holds S ranges */
#define V_SPLAT_SHIFT 5   /* 3 bits: splat loop bound 0, 1, 2, 4, 8, 16 */
#define V_FUSED_SHIFT 8   /* 3 bits: Jacobi sweeps per pass, minus 1 */
#define V_INFLOW (1u << 11) /* inflow edges (DG_INFLOW) */

#define MAX_TEX 48
#define MAX_PROGS 96
#define MAX_LEVELS 16

typedef struct gtex {
    GLuint tex, fbo;
    bool pool;   /* a grid-sized storage texture of the ping-pong pool */
    bool used;
    bool linear; /* current filter */
    size_t bytes;
} gtex;

/* A logical RGBA field: one texture, or (fixed) two halves. */
typedef struct field {
    gtex *h[2];
} field;

typedef struct prog {
    unsigned key;
    dgi_program p;
    unsigned stamp; /* the uniform values were set in this begin_gl ... */
    int sw, sh;     /* ... for this size                              */
} prog;

typedef struct gpu_f2 {
    dg_context *ctx;
    int w, h;
    int bands;                   /* field textures: the grid in `bands` bands of th rows ... */
    int tw, th;                  /* ... side by side: tw = w * bands, th = h / bands */
    bool fixed, hwlin;
    GLint ifmt;
    GLenum fmt, type;
    size_t texel_bytes;          /* bytes per texel of the storage textures */
    gtex tex[MAX_TEX];
    int ntex;
    field vp, s;
    /* Obstacles: static (uploaded) and the mesh layers (two, alternating,
     * so that the last step's stays readable while the next is drawn). */
    gtex *obs_static;
    gtex *obs_dyn[2];
    GLuint dyn_depth[2];
    int dyn_index;
    bool dyn_pending;
    gtex *obs_cur;               /* obstacles of the last (or next) step, NULL = none */
    GLuint mesh_vbo, mesh_ibo;
    /* Multigrid levels 1.. (level 0 is VP): two textures each. */
    int levels;
    int lw[MAX_LEVELS], lh[MAX_LEVELS];
    gtex *lev[MAX_LEVELS][2];
    prog progs[MAX_PROGS];
    int nprog;
    dgi_program mesh_prog;
    bool mesh_ready;
    GLuint vbo;
    dg_render_target *color_rt;
    bool color_nearest;
    /* Fixed-point ranges (lo, span) per channel. */
    float vp_lo[4], vp_span[4], s_lo[4], s_span[4], obs_lo[2], obs_span[2];
    int passes;
    int fused;                   /* Jacobi sweeps per pass */
    unsigned stamp;              /* increases with each begin_gl: uniform values are set once per program */
    const dgi_program *cur_prog;
    int cur_vw, cur_vh;
    /* GL state saved around a step. */
    dgi_gl_state saved; /* the application's GL state, between begin_gl and end_gl */
} gpu_f2;

#define GPU(f) ((gpu_f2 *)(f)->impl)

/* Uniform setters that skip names the variant does not use. */
static inline void set2(dgi_program *p, const char *n, float x, float y) {
    GLint l = dgi_uniform(p, n);
    if (l >= 0) glUniform2f(l, x, y);
}
static inline void set4(dgi_program *p, const char *n, const float v[4]) {
    GLint l = dgi_uniform(p, n);
    if (l >= 0) glUniform4fv(l, 1, v);
}
static inline void set1(dgi_program *p, const char *n, float x) {
    GLint l = dgi_uniform(p, n);
    if (l >= 0) glUniform1f(l, x);
}
static inline void seti(dgi_program *p, const char *n, int x) {
    GLint l = dgi_uniform(p, n);
    if (l >= 0) glUniform1i(l, x);
}

typedef void (*uniform_fn)(gpu_f2 *g, dg_fluid2d *f, dgi_program *p, const void *arg);

/* fluid2d_gpu_pass.c */
gtex *dgi_f2_gpu_tex_new(gpu_f2 *g, int w, int h, bool rgba8, bool linear);
void dgi_f2_gpu_tex_delete(gtex *t);
gtex *dgi_f2_gpu_acquire(gpu_f2 *g);
void dgi_f2_gpu_release(gtex *t);
size_t dgi_f2_gpu_texture_bytes(const gpu_f2 *g);
bool dgi_f2_gpu_linear_pass(int pass);
dgi_program *dgi_f2_gpu_get_prog(gpu_f2 *g, int pass, unsigned variant);
void dgi_f2_gpu_tex_unit(dgi_program *p, const char *n, int unit, const gtex *t);
void dgi_f2_gpu_sampler_unit(dgi_program *p, const char *n, int unit);
void dgi_f2_gpu_common_uniforms(gpu_f2 *g, const dg_fluid2d *f, dgi_program *p, int w, int h, bool field_out,
                            const field *hat, bool bilinear);
void dgi_f2_gpu_draw_pass(gpu_f2 *g, int pass);
dg_result dgi_f2_gpu_run_pass(gpu_f2 *g, dg_fluid2d *f, int pass, unsigned variant, field *dst, int halves,
                          const field *hat, uniform_fn fn, const void *arg, bool dst_is_s, bool release_old);
void dgi_f2_gpu_begin_gl(gpu_f2 *g);
void dgi_f2_gpu_end_gl(gpu_f2 *g);

/* fluid2d_gpu_io.c */
dg_result dgi_f2_gpu_read_field(gpu_f2 *g, const field *fl, const float lo[4], const float span[4], float *out);
dg_result dgi_f2_gpu_obstacles_changed(dg_fluid2d *f);
dg_result dgi_f2_gpu_inject_mesh(dg_fluid2d *f, const dg_mesh_data *mesh, const dg_mat4 *prev, const dg_mat4 *cur,
                                 float dt);
dg_result dgi_f2_gpu_read(dg_fluid2d *f, dg_fluid2d_field field_id, float *out);
dg_result dgi_f2_gpu_write(dg_fluid2d *f, dg_fluid2d_field field_id, const float *data);
dg_result dgi_f2_gpu_clear(dg_fluid2d *f);
dg_result dgi_f2_gpu_read_solid(dg_fluid2d *f, float *out);
dg_result dgi_f2_gpu_measure_divergence(dg_fluid2d *f, dg_fluid2d_divergence *out);
dg_result dgi_f2_gpu_render(dg_fluid2d *f, const dg_fluid2d_render_desc *d, const int vp[4]);

#endif
