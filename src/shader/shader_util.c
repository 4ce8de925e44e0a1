#include "shader/shader_backend.h"

#include <stdio.h>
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

dg_result dgi_program_build(dg_context *ctx, const char *name, const char *vs, const char *fs, const char *defines,
                            dgi_program *out) {
    memset(out, 0, sizeof *out);
    if (!dgi_is_shader(ctx)) return dgi_fail(DG_ERR_UNSUPPORTED, "%s: shaders need the shader backend (ES 2.0+)", name);
    dgi_ensure_current(ctx);
    const char *vs_prelude, *fs_prelude;
    char fs_prelude_buf[256];
    if (ctx->caps.es3) {
        vs_prelude = "#version 300 es\n#define DG_GLSL3 1\n#define attribute in\n#define varying out\n"
                     "#define texture2D texture\n#define textureCube texture\n#define texture2DLod textureLod\n"
                     "precision highp float;\nprecision highp int;\n";
        fs_prelude = "#version 300 es\n#define DG_GLSL3 1\n#define varying in\n#define texture2D texture\n"
                     "#define textureCube texture\n#define texture2DLod textureLod\n"
                     "precision highp float;\nprecision highp int;\nprecision highp sampler2D;\nprecision highp sampler3D;\n"
                     "#define DG_DERIVATIVES 1\n"
                     "layout(location = 0) out vec4 dg_frag_color;\n#define gl_FragColor dg_frag_color\n";
    } else {
        vs_prelude = "#version 100\nprecision highp float;\n";
        /* #extension must precede any other code, so it lives in the prelude.
         * Samplers default to lowp: float textures would be fetched at half
         * precision on drivers that honour it (Mesa does), hence highp. */
        snprintf(fs_prelude_buf, sizeof fs_prelude_buf, "#version 100\n%s%s",
                 ctx->caps.standard_derivatives ? "#extension GL_OES_standard_derivatives : enable\n#define DG_DERIVATIVES 1\n" : "",
                 ctx->caps.highp_fragment ? "#define DG_HIGHP 1\nprecision highp float;\nprecision highp sampler2D;\n"
                                           : "precision mediump float;\n");
        fs_prelude = fs_prelude_buf;
    }
    const char *d = defines ? defines : "";
    const char *vparts[] = {vs_prelude, d, "#line 1\n", vs};
    const char *fparts[] = {fs_prelude, d, "#line 1\n", fs};
    while (glGetError() != GL_NO_ERROR) {
    }
    GLuint v = 0, f = 0;
    dg_result r = compile(GL_VERTEX_SHADER, name, vparts, 4, &v);
    if (r != DG_OK) return r;
    r = compile(GL_FRAGMENT_SHADER, name, fparts, 4, &f);
    if (r != DG_OK) {
        glDeleteShader(v);
        return r;
    }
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
    return dgi_gl_check_always(ctx, name);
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
