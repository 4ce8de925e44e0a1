/* Shader backend internals: program cache for the lit shader and the
 * feature hooks through which the effects add code to it. */
#ifndef DMGL_SHADER_BACKEND_H
#define DMGL_SHADER_BACKEND_H

#include "core/draw_internal.h"
#include "shader/shader_util.h"

/* An effect that adds code to the lit shader. The snippets are spliced in
 * at fixed hooks of src/shader/lit_shader.c (see the variables there):
 *   vs_decl / fs_decl   declarations (uniforms, varyings, functions)
 *   vs_main             end of the vertex main (obj_pos, world_pos, eye_pos,
 *                       world_normal, a_uv, a_tangent in scope)
 *   fs_normal           may change `n` (world normal) before lighting
 *   fs_shadow           may scale `shadow` (direct light 0..1)
 *   fs_color            may change `color` after lighting (env, projector)
 *   fs_final            may change `color` last (fog)
 * The lit program is composed of the pieces of src/shader/shaders/ and of
 * the enabled features' pieces at these hooks, by the rule of
 * shader_util.h. The feature's variant (0..63) selects a compile-time variant; it becomes
 * "#define DG_<UPPER NAME>_VARIANT n" and part of the cache key. */
typedef struct dgi_shader_feature {
    const char *name;   /* also "#define DG_FEATURE_<NAME> 1" when enabled */
    /* each a DGI_GLSL(...) list of pieces (src/effects/<effect>/shaders/), or NULL */
    const char *const *vs_decl, *const *vs_main, *const *fs_decl, *const *fs_normal, *const *fs_shadow,
        *const *fs_color, *const *fs_final;
    unsigned variant_count; /* variant() returns 0..variant_count-1 (0: no variants); test_glsl_validate builds them all */
    bool (*enabled)(dg_context *ctx, const dgi_draw_state *st);
    unsigned (*variant)(dg_context *ctx, const dgi_draw_state *st);              /* optional */
    dg_result (*check)(dg_context *ctx, const dgi_draw_state *st);               /* optional */
    /* Set uniforms, bind textures from *next_unit upward (advance it). */
    void (*bind)(dg_context *ctx, dgi_program *prog, const dgi_draw_state *st, int *next_unit);
} dgi_shader_feature;

/* Build the lit program of `key` (bit i: feature i enabled, its variant in
 * bits 16 + 6i..; bit 8 base texture, bit 9 lit), as dgi_shader_draw does.
 * Exposed for test_glsl_validate, which builds every variant. */
dg_result dgi_lit_program_build(dg_context *ctx, uint64_t key, dgi_program *out);
/* The registered features in hook order (src/shader/lit_shader.c). */
extern const dgi_shader_feature *const dgi_shader_features[];
extern const int dgi_shader_feature_count;

#define DGI_MAX_LIT_PROGRAMS 64

typedef struct dgi_lit_program {
    uint64_t key;
    dgi_program prog;
} dgi_lit_program;

struct dgi_shader_backend {
    dgi_lit_program lit[DGI_MAX_LIT_PROGRAMS];
    int lit_count;
    dgi_program textured_quad;
    bool textured_quad_ready;
    GLuint fullscreen_vbo, quad_vbo;
};

/* The backend state of ctx, created on first use. */
struct dgi_shader_backend *dgi_shader_backend_get(dg_context *ctx);
/* Set the standard vertex attributes of a mesh (position, normal, uv, tangent). */
void dgi_shader_bind_mesh_attributes(const dg_mesh *mesh);
void dgi_shader_unbind_mesh_attributes(void);
/* Set a mat4 / mat3 uniform by name. */
void dgi_set_mat4(dgi_program *p, const char *name, const dg_mat4 *m);
void dgi_set_mat3(dgi_program *p, const char *name, const dg_mat3 *m);
void dgi_set_vec3(dgi_program *p, const char *name, dg_vec3 v);
void dgi_set_vec4(dgi_program *p, const char *name, dg_vec4 v);
void dgi_set_float(dgi_program *p, const char *name, float v);
void dgi_set_int(dgi_program *p, const char *name, int v);
/* Bind tex to texture unit `unit` and point sampler `name` at it. */
void dgi_set_texture(dgi_program *p, const char *name, const dg_texture *tex, int unit);

#endif
