/* GLSL program helpers for the shader backend and every GPU module.
 *
 * Shader composition, the one rule (dgi_program_build_parts):
 *
 *   source = prelude + defines + for each piece k: "#line 1 k\n" + piece
 *
 * - Pieces are GLSL files under src/<area>/shaders/, embedded at build time as
 *   dgi_shader_<basename>_<ext> (generated header dgi_shaders.h): a .vert or
 *   .frag is a whole stage, a .glsl a piece that several programs share
 *   (the lit shader's feature hooks, billboard head/main/tail). A program
 *   lists its pieces in order (DGI_GLSL(a, b, ...)); nothing else is
 *   concatenated anywhere.
 * - Pieces are written once in GLSL ES 1.00 style (attribute, varying,
 *   texture2D, textureCube, gl_FragColor). The prelude makes them valid for
 *   the context: on ES 2 "#version 100" with the best float precision the
 *   fragment stage has (highp if it has it, else mediump) and
 *   GL_OES_standard_derivatives when present (DG_DERIVATIVES); on ES 3
 *   "#version 300 es" with macros mapping the 1.00 names to 3.00 (in/out,
 *   texture, an output variable) and DG_GLSL3 for ES 3-only code.
 * - `defines` ("#define DG_FOG 1\n" lines, may be NULL) select the
 *   compile-time variant; they follow the prelude.
 * - "#line 1 k" makes compiler messages read "k:line": line `line` of the
 *   k-th piece (0-based).
 * Standard attribute locations are bound before linking (DGI_ATTR_*), so
 * vertex setup never queries them.
 *
 * DMGL_SHADER_DUMP=DIR writes every composed source to DIR, once per
 * distinct text, in every language the library can target whatever the
 * context: ES 1.00 (vertex; fragment with mediump and highp, with and
 * without derivatives) and ES 3.00; test_glsl_validate compiles them all
 * with glslangValidator. */
#ifndef DMGL_SHADER_UTIL_H
#define DMGL_SHADER_UTIL_H

#include "core/context_internal.h"

enum {
    DGI_ATTR_POSITION = 0, /* a_position */
    DGI_ATTR_NORMAL = 1,   /* a_normal   */
    DGI_ATTR_UV = 2,       /* a_uv       */
    DGI_ATTR_TANGENT = 3,  /* a_tangent  */
    DGI_ATTR_COLOR = 4,    /* a_color    */
    DGI_ATTR_EXTRA0 = 5,   /* a_extra0   */
    DGI_ATTR_EXTRA1 = 6,   /* a_extra1   */
    DGI_ATTR_EXTRA2 = 7    /* a_extra2   */
};

#define DGI_MAX_CACHED_UNIFORMS 48

typedef struct dgi_program {
    GLuint program;
    int uniform_count;
    const char *uniform_names[DGI_MAX_CACHED_UNIFORMS];
    GLint uniform_locations[DGI_MAX_CACHED_UNIFORMS];
} dgi_program;

/* A NULL-terminated list of shader pieces, in order: DGI_GLSL(a, b). */
#define DGI_GLSL(...) ((const char *const[]){__VA_ARGS__, NULL})
#define DGI_MAX_SHADER_PIECES 48

/* Compile and link the program composed of the vertex pieces `vs` and the
 * fragment pieces `fs` (NULL-terminated lists) by the rule above. Errors
 * carry the compiler log and `name`. */
dg_result dgi_program_build_parts(dg_context *ctx, const char *name, const char *const *vs, const char *const *fs,
                                  const char *defines, dgi_program *out);
/* The same with one piece per stage. */
dg_result dgi_program_build(dg_context *ctx, const char *name, const char *vs, const char *fs, const char *defines,
                            dgi_program *out);
void dgi_program_destroy(dgi_program *p);
/* Uniform location, cached per program (names should be string literals). */
GLint dgi_uniform(dgi_program *p, const char *name);
/* Use the program (glUseProgram). */
void dgi_program_use(const dgi_program *p);

/* Draw one triangle covering the viewport with attribute a_position (vec2,
 * location 0) in clip space -1..3 and nothing else bound. */
void dgi_draw_fullscreen(dg_context *ctx);
/* Draw the quad [x0,x1]x[y0,y1] (clip space) with a_position (vec2) and
 * a_uv (vec2, 0..1). */
void dgi_draw_quad(dg_context *ctx, float x0, float y0, float x1, float y1);

#endif
