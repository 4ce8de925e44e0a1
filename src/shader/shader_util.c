#include "shader/shader_backend.h"
#include "core/gl_feedback.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const k_attribute_names[] = {"a_position", "a_normal", "a_uv",     "a_tangent",
                                                "a_color",    "a_extra0", "a_extra1", "a_extra2"};

static dg_result compile(GLenum type, const char *name, const char *const *parts, int nparts, GLuint *out) {
    GLuint s = glCreateShader(type);
    if (!s) return dgi_fail(DG_ERR_GL, "%s: glCreateShader failed", name);
    glShaderSource(s, nparts, parts, NULL);
    glCompileShader(s);
    GLint ok = 0;
    glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[2048] = "";
        glGetShaderInfoLog(s, sizeof log, NULL, log);
        glDeleteShader(s);
        return dgi_fail(DG_ERR_GL, "%s: %s shader does not compile: %s", name,
                        type == GL_VERTEX_SHADER ? "vertex" : "fragment", log);
    }
    *out = s;
    return DG_OK;
}

/* The preludes (see the composition rule in shader_util.h). */
static const char k_vs_prelude_300[] =
    "#version 300 es\n#define DG_GLSL3 1\n#define attribute in\n#define varying out\n"
    "#define texture2D texture\n#define textureCube texture\n#define texture2DLod textureLod\n"
    "precision highp float;\nprecision highp int;\n";
static const char k_fs_prelude_300[] =
    "#version 300 es\n#define DG_GLSL3 1\n#define varying in\n#define texture2D texture\n"
    "#define textureCube texture\n#define texture2DLod textureLod\n"
    "precision highp float;\nprecision highp int;\nprecision highp sampler2D;\nprecision highp sampler3D;\n"
    "#define DG_DERIVATIVES 1\n"
    "layout(location = 0) out vec4 dg_frag_color;\n#define gl_FragColor dg_frag_color\n";
static const char k_vs_prelude_100[] = "#version 100\nprecision highp float;\n";

/* ES 1.00 fragment prelude. #extension must precede any other code, so it
 * lives here. Samplers default to lowp: float textures would be fetched at
 * half precision on drivers that honour it (Mesa does), hence highp. */
static void fs_prelude_100(char *buf, size_t n, bool derivatives, bool highp) {
    snprintf(buf, n, "#version 100\n%s%s",
             derivatives ? "#extension GL_OES_standard_derivatives : enable\n#define DG_DERIVATIVES 1\n" : "",
             highp ? "#define DG_HIGHP 1\nprecision highp float;\nprecision highp sampler2D;\n" : "precision mediump float;\n");
}

/* Source strings of one stage: prelude, defines, then "#line 1 k" and piece
 * k for each piece. Returns the count, 0 when there are too many pieces. */
typedef struct stage_source {
    const char *parts[2 + 2 * DGI_MAX_SHADER_PIECES];
    char lines[DGI_MAX_SHADER_PIECES][16];
} stage_source;

static int compose(stage_source *src, const char *prelude, const char *defines, const char *const *pieces) {
    int n = 0;
    src->parts[n++] = prelude;
    src->parts[n++] = defines ? defines : "";
    for (int k = 0; pieces[k]; ++k) {
        if (k == DGI_MAX_SHADER_PIECES) return 0;
        snprintf(src->lines[k], sizeof src->lines[k], "#line 1 %d\n", k);
        src->parts[n++] = src->lines[k];
        src->parts[n++] = pieces[k];
    }
    return n;
}

/* ---- DMGL_SHADER_DUMP ------------------------------------------------------ */

static uint64_t fnv1a(const char *const *parts, int n) {
    uint64_t h = 1469598103934665603ull;
    for (int i = 0; i < n; ++i)
        for (const unsigned char *c = (const unsigned char *)parts[i]; *c; ++c) h = (h ^ *c) * 1099511628211ull;
    return h;
}

/* Write the stage to DIR/<program>.<language>.<built on>.<hash>.<vert|frag>
 * unless a file of that text is there already. `built_on` (es2, es3) names
 * the context that built it: a program whose defines select ES 3-only code
 * is built only on ES 3, so its ES 1.00 text is never compiled anywhere and
 * the validator skips it. */
static void dump_stage(const char *dir, const char *name, const char *built_on, const char *lang, bool vertex,
                       const char *prelude, const char *defines, const char *const *pieces) {
    stage_source src;
    int n = compose(&src, prelude, defines, pieces);
    if (!n) return;
    char clean[64];
    size_t i = 0;
    for (; name[i] && i + 1 < sizeof clean; ++i) {
        char c = name[i];
        clean[i] = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ? c : '_';
    }
    clean[i] = '\0';
    char path[1024];
    snprintf(path, sizeof path, "%s/%s.%s.%s.%016llx.%s", dir, clean, lang, built_on,
             (unsigned long long)fnv1a(src.parts, n), vertex ? "vert" : "frag");
    FILE *f = fopen(path, "rb");
    if (f) { /* once per distinct source */
        fclose(f);
        return;
    }
    f = fopen(path, "wb");
    if (!f) {
        dgi_log(DG_LOG_WARN, "DMGL_SHADER_DUMP: cannot write %s", path);
        return;
    }
    for (int k = 0; k < n; ++k) fputs(src.parts[k], f);
    fclose(f);
}

/* Every language the program can be built in, whatever this context is. */
static void dump_program(const dg_context *ctx, const char *name, const char *const *vs, const char *const *fs,
                         const char *defines) {
    const char *dir = getenv("DMGL_SHADER_DUMP");
    if (!dir || !*dir) return;
    const char *on = ctx->caps.es3 ? "on_es3" : "on_es2";
    dump_stage(dir, name, on, "es100", true, k_vs_prelude_100, defines, vs);
    for (int v = 0; v < 4; ++v) {
        static const char *const langs[4] = {"es100_mediump", "es100_highp", "es100_mediump_deriv", "es100_highp_deriv"};
        char prelude[256];
        fs_prelude_100(prelude, sizeof prelude, v >= 2, v & 1);
        dump_stage(dir, name, on, langs[v], false, prelude, defines, fs);
    }
    dump_stage(dir, name, on, "es300", true, k_vs_prelude_300, defines, vs);
    dump_stage(dir, name, on, "es300", false, k_fs_prelude_300, defines, fs);
}

dg_result dgi_program_build_parts(dg_context *ctx, const char *name, const char *const *vs, const char *const *fs,
                                  const char *defines, dgi_program *out) {
    memset(out, 0, sizeof *out);
    if (!dgi_is_shader(ctx)) return dgi_fail(DG_ERR_UNSUPPORTED, "%s: shaders need the shader backend (ES 2.0+)", name);
    dgi_ensure_current(ctx);
    dump_program(ctx, name, vs, fs, defines);
    char fs_prelude_buf[256];
    const char *vs_prelude = k_vs_prelude_300, *fs_prelude = k_fs_prelude_300;
    if (!ctx->caps.es3) {
        vs_prelude = k_vs_prelude_100;
        fs_prelude_100(fs_prelude_buf, sizeof fs_prelude_buf, ctx->caps.standard_derivatives, ctx->caps.highp_fragment);
        fs_prelude = fs_prelude_buf;
    }
    stage_source *vsrc = dgi_malloc(sizeof *vsrc), *fsrc = dgi_malloc(sizeof *fsrc);
    if (!vsrc || !fsrc) {
        dgi_free(vsrc);
        dgi_free(fsrc);
        return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory", name);
    }
    int nv = compose(vsrc, vs_prelude, defines, vs), nf = compose(fsrc, fs_prelude, defines, fs);
    dg_result r = DG_OK;
    if (!nv || !nf) r = dgi_fail(DG_ERR_UNSUPPORTED, "%s: more than %d shader pieces", name, DGI_MAX_SHADER_PIECES);
    while (glGetError() != GL_NO_ERROR) {
    }
    GLuint v = 0, f = 0;
    if (r == DG_OK) r = compile(GL_VERTEX_SHADER, name, vsrc->parts, nv, &v);
    if (r == DG_OK) {
        r = compile(GL_FRAGMENT_SHADER, name, fsrc->parts, nf, &f);
        if (r != DG_OK) glDeleteShader(v);
    }
    dgi_free(vsrc);
    dgi_free(fsrc);
    if (r != DG_OK) return r;
    GLuint p = glCreateProgram();
    glAttachShader(p, v);
    glAttachShader(p, f);
    for (int i = 0; i < 8; ++i) glBindAttribLocation(p, (GLuint)i, k_attribute_names[i]);
    glLinkProgram(p);
    glDeleteShader(v);
    glDeleteShader(f);
    GLint ok = 0;
    glGetProgramiv(p, GL_LINK_STATUS, &ok);
    if (!ok) {
        char log[2048] = "";
        glGetProgramInfoLog(p, sizeof log, NULL, log);
        glDeleteProgram(p);
        return dgi_fail(DG_ERR_GL, "%s: program does not link: %s", name, log);
    }
    out->program = p;
    dgi_gl_feedback_name(&ctx->glc, p, name);
    return dgi_gl_check_always(ctx, name);
}

dg_result dgi_program_build(dg_context *ctx, const char *name, const char *vs, const char *fs, const char *defines,
                            dgi_program *out) {
    return dgi_program_build_parts(ctx, name, DGI_GLSL(vs), DGI_GLSL(fs), defines, out);
}

void dgi_program_destroy(dgi_program *p) {
    if (p && p->program) glDeleteProgram(p->program);
    if (p) memset(p, 0, sizeof *p);
}

GLint dgi_uniform(dgi_program *p, const char *name) {
    for (int i = 0; i < p->uniform_count; ++i)
        if (p->uniform_names[i] == name) return p->uniform_locations[i];
    for (int i = 0; i < p->uniform_count; ++i)
        if (!strcmp(p->uniform_names[i], name)) return p->uniform_locations[i];
    GLint loc = glGetUniformLocation(p->program, name);
    if (p->uniform_count < DGI_MAX_CACHED_UNIFORMS) {
        p->uniform_names[p->uniform_count] = name;
        p->uniform_locations[p->uniform_count++] = loc;
    }
    return loc;
}

void dgi_program_use(const dgi_program *p) { glUseProgram(p->program); }

void dgi_set_mat4(dgi_program *p, const char *name, const dg_mat4 *m) {
    GLint l = dgi_uniform(p, name);
    if (l >= 0) glUniformMatrix4fv(l, 1, GL_FALSE, m->m);
}
void dgi_set_mat3(dgi_program *p, const char *name, const dg_mat3 *m) {
    GLint l = dgi_uniform(p, name);
    if (l >= 0) glUniformMatrix3fv(l, 1, GL_FALSE, m->m);
}
void dgi_set_vec3(dgi_program *p, const char *name, dg_vec3 v) {
    GLint l = dgi_uniform(p, name);
    if (l >= 0) glUniform3f(l, v.x, v.y, v.z);
}
void dgi_set_vec4(dgi_program *p, const char *name, dg_vec4 v) {
    GLint l = dgi_uniform(p, name);
    if (l >= 0) glUniform4f(l, v.x, v.y, v.z, v.w);
}
void dgi_set_float(dgi_program *p, const char *name, float v) {
    GLint l = dgi_uniform(p, name);
    if (l >= 0) glUniform1f(l, v);
}
void dgi_set_int(dgi_program *p, const char *name, int v) {
    GLint l = dgi_uniform(p, name);
    if (l >= 0) glUniform1i(l, v);
}
void dgi_set_texture(dgi_program *p, const char *name, const dg_texture *tex, int unit) {
    glActiveTexture(GL_TEXTURE0 + (GLenum)unit);
    glBindTexture(tex ? tex->target : GL_TEXTURE_2D, tex ? tex->name : 0);
    GLint l = dgi_uniform(p, name);
    if (l >= 0) glUniform1i(l, unit);
    glActiveTexture(GL_TEXTURE0);
}

void dgi_draw_fullscreen(dg_context *ctx) {
    struct dgi_shader_backend *b = dgi_shader_backend_get(ctx);
    if (!b) return;
    if (!b->fullscreen_vbo) {
        static const float tri[6] = {-1, -1, 3, -1, -1, 3};
        glGenBuffers(1, &b->fullscreen_vbo);
        glBindBuffer(GL_ARRAY_BUFFER, b->fullscreen_vbo);
        glBufferData(GL_ARRAY_BUFFER, sizeof tri, tri, GL_STATIC_DRAW);
    }
    glBindBuffer(GL_ARRAY_BUFFER, b->fullscreen_vbo);
    glEnableVertexAttribArray(DGI_ATTR_POSITION);
    glVertexAttribPointer(DGI_ATTR_POSITION, 2, GL_FLOAT, GL_FALSE, 0, 0);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glDisableVertexAttribArray(DGI_ATTR_POSITION);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
}

void dgi_draw_quad(dg_context *ctx, float x0, float y0, float x1, float y1) {
    struct dgi_shader_backend *b = dgi_shader_backend_get(ctx);
    if (!b) return;
    const float v[16] = {x0, y0, 0, 0, x1, y0, 1, 0, x0, y1, 0, 1, x1, y1, 1, 1};
    if (!b->quad_vbo) glGenBuffers(1, &b->quad_vbo);
    glBindBuffer(GL_ARRAY_BUFFER, b->quad_vbo);
    glBufferData(GL_ARRAY_BUFFER, sizeof v, v, GL_STREAM_DRAW);
    glEnableVertexAttribArray(DGI_ATTR_POSITION);
    glEnableVertexAttribArray(DGI_ATTR_UV);
    glVertexAttribPointer(DGI_ATTR_POSITION, 2, GL_FLOAT, GL_FALSE, 16, 0);
    glVertexAttribPointer(DGI_ATTR_UV, 2, GL_FLOAT, GL_FALSE, 16, (const void *)8);
    glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
    glDisableVertexAttribArray(DGI_ATTR_POSITION);
    glDisableVertexAttribArray(DGI_ATTR_UV);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
}
