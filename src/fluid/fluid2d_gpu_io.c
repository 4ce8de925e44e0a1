/* fluid2d GPU engine: fields between the textures and the host (with the
 * fixed-point encoding and the banded layout), obstacles (static upload and
 * mesh injection), the public field operations and rendering. */
#include "fluid/fluid2d_gpu_internal.h"

#include "dgi_shaders.h"
#include "fluid/fluid2d_color.h"
#include "core/texture_internal.h"

#include <float.h>
#include <stdlib.h>
#include <stdio.h>
#include <string.h>

/* ---- Read-back and upload --------------------------------------------------------------- */

static void enc16(float v, float lo, float span, uint8_t *hi, uint8_t *lo8) {
    float x = (v - lo) / span;
    x = x < 0.0f ? 0.0f : (x > 1.0f ? 1.0f : x);
    unsigned k = (unsigned)floorf(x * 65534.0f + 0.5f);
    *hi = (uint8_t)(k >> 8);
    *lo8 = (uint8_t)(k & 255u);
}

static float dec16(uint8_t hi, uint8_t lo8, float lo, float span) {
    return lo + span * ((float)(hi * 256u + lo8) / 65534.0f);
}

/* Read one texture as RGBA floats (w*h*4) or bytes. */
static dg_result read_tex(gpu_f2 *g, const gtex *t, int w, int h, float *out_f, uint8_t *out_b) {
    glBindFramebuffer(GL_FRAMEBUFFER, t->fbo);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    if (out_b) {
        glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, out_b);
        return dgi_gl_check_always(g->ctx, "dg_fluid2d_read");
    }
    GLint fmt = GL_RGBA, type = GL_FLOAT;
    if (!dgi_es3(g->ctx)) {
        glGetIntegerv(GL_IMPLEMENTATION_COLOR_READ_FORMAT, &fmt);
        glGetIntegerv(GL_IMPLEMENTATION_COLOR_READ_TYPE, &type);
    }
    size_t n = (size_t)w * (size_t)h * 4;
    if (fmt == GL_RGBA && type == GL_FLOAT) {
        glReadPixels(0, 0, w, h, GL_RGBA, GL_FLOAT, out_f);
    } else if (fmt == GL_RGBA && (type == GL_HALF_FLOAT_OES || type == GL_HALF_FLOAT)) {
        uint16_t *tmp = dgi_malloc(n * sizeof(uint16_t));
        if (!tmp) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_read: out of memory");
        glReadPixels(0, 0, w, h, GL_RGBA, (GLenum)type, tmp);
        for (size_t k = 0; k < n; ++k) out_f[k] = dgi_half_to_float(tmp[k]);
        dgi_free(tmp);
    } else {
        return dgi_fail(DG_ERR_UNSUPPORTED,
                        "dg_fluid2d_read: the context cannot read float render targets back (read format 0x%x "
                        "type 0x%x)",
                        (unsigned)fmt, (unsigned)type);
    }
    return dgi_gl_check_always(g->ctx, "dg_fluid2d_read");
}

/* Between the banded layout of a field texture (tw x th texels of `size`
 * bytes) and grid order (w x h): band b's rows are grid rows b th ... */
static void unband(const gpu_f2 *g, const void *banded, void *grid, size_t size) {
    const size_t row = (size_t)g->w * size;
    for (int j = 0; j < g->h; ++j) {
        int b = j / g->th, r = j - b * g->th;
        memcpy((char *)grid + (size_t)j * row, (const char *)banded + ((size_t)r * (size_t)g->tw + (size_t)b * (size_t)g->w) * size, row);
    }
}
static void band(const gpu_f2 *g, const void *grid, void *banded, size_t size) {
    const size_t row = (size_t)g->w * size;
    for (int j = 0; j < g->h; ++j) {
        int b = j / g->th, r = j - b * g->th;
        memcpy((char *)banded + ((size_t)r * (size_t)g->tw + (size_t)b * (size_t)g->w) * size, (const char *)grid + (size_t)j * row, row);
    }
}

/* Read a field texture in grid order: w*h RGBA floats or bytes. */
static dg_result read_field_tex(gpu_f2 *g, const gtex *t, float *out_f, uint8_t *out_b) {
    if (g->bands == 1) return read_tex(g, t, g->w, g->h, out_f, out_b);
    const size_t size = out_b ? 4 : 4 * sizeof(float);
    void *tmp = dgi_malloc((size_t)g->w * (size_t)g->h * size);
    if (!tmp) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_read: out of memory");
    dg_result r = read_tex(g, t, g->tw, g->th, out_b ? NULL : tmp, out_b ? tmp : NULL);
    if (r == DG_OK) unband(g, tmp, out_b ? (void *)out_b : (void *)out_f, size);
    dgi_free(tmp);
    return r;
}

/* Read a logical field as w*h*4 floats (decoded on the fixed path). */
dg_result dgi_f2_gpu_read_field(gpu_f2 *g, const field *fl, const float lo[4], const float span[4], float *out) {
    const size_t n = (size_t)g->w * (size_t)g->h;
    if (!g->fixed) return read_field_tex(g, fl->h[0], out, NULL);
    uint8_t *b = dgi_malloc(4 * n);
    if (!b) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_read: out of memory");
    for (int half = 0; half < 2; ++half) {
        dg_result r = read_field_tex(g, fl->h[half], NULL, b);
        if (r != DG_OK) {
            dgi_free(b);
            return r;
        }
        for (size_t k = 0; k < n; ++k) {
            out[4 * k + 2 * (size_t)half] = dec16(b[4 * k], b[4 * k + 1], lo[2 * half], span[2 * half]);
            out[4 * k + 2 * (size_t)half + 1] = dec16(b[4 * k + 2], b[4 * k + 3], lo[2 * half + 1], span[2 * half + 1]);
        }
    }
    dgi_free(b);
    return DG_OK;
}

/* Upload w x h RGBA texels (floats or bytes) in the texture's own order. */
static dg_result upload_tex(gpu_f2 *g, const gtex *t, int w, int h, const float *rgba, const uint8_t *bytes) {
    const size_t n = (size_t)w * (size_t)h * 4;
    glBindTexture(GL_TEXTURE_2D, t->tex);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    if (bytes) {
        glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, bytes);
    } else if (g->type == GL_FLOAT) {
        glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, w, h, GL_RGBA, GL_FLOAT, rgba);
    } else {
        uint16_t *tmp = dgi_malloc(n * sizeof(uint16_t));
        if (!tmp) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_write: out of memory");
        /* saturated at the half-float limit, as the passes' outputs are
         * (dgi_float_to_half gives Inf beyond it) */
        for (size_t k = 0; k < n; ++k) tmp[k] = dgi_float_to_half(fminf(fmaxf(rgba[k], -65504.0f), 65504.0f));
        glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, w, h, GL_RGBA, g->type, tmp);
        dgi_free(tmp);
    }
    glBindTexture(GL_TEXTURE_2D, 0);
    return dgi_gl_check_always(g->ctx, "dg_fluid2d_write");
}

/* Upload a field texture from grid order (w*h RGBA floats or bytes). */
static dg_result upload_field_tex(gpu_f2 *g, const gtex *t, const float *rgba, const uint8_t *bytes) {
    if (g->bands == 1) return upload_tex(g, t, g->w, g->h, rgba, bytes);
    const size_t size = bytes ? 4 : 4 * sizeof(float);
    void *tmp = dgi_malloc((size_t)g->w * (size_t)g->h * size);
    if (!tmp) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_write: out of memory");
    band(g, bytes ? (const void *)bytes : (const void *)rgba, tmp, size);
    dg_result r = upload_tex(g, t, g->tw, g->th, bytes ? NULL : tmp, bytes ? tmp : NULL);
    dgi_free(tmp);
    return r;
}

static dg_result write_field(gpu_f2 *g, const field *fl, const float lo[4], const float span[4], const float *in) {
    if (!g->fixed) return upload_field_tex(g, fl->h[0], in, NULL);
    const size_t n = (size_t)g->w * (size_t)g->h;
    uint8_t *b = dgi_malloc(4 * n);
    if (!b) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_write: out of memory");
    dg_result r = DG_OK;
    for (int half = 0; half < 2 && r == DG_OK; ++half) {
        for (size_t k = 0; k < n; ++k) {
            enc16(in[4 * k + 2 * (size_t)half], lo[2 * half], span[2 * half], &b[4 * k], &b[4 * k + 1]);
            enc16(in[4 * k + 2 * (size_t)half + 1], lo[2 * half + 1], span[2 * half + 1], &b[4 * k + 2], &b[4 * k + 3]);
        }
        r = upload_field_tex(g, fl->h[half], NULL, b);
    }
    dgi_free(b);
    return r;
}

/* ---- Obstacles --------------------------------------------------------------------- */

static dg_result upload_obstacles(gpu_f2 *g, gtex *t, const uint8_t *solid, const float *vel) {
    const size_t n = (size_t)g->w * (size_t)g->h;
    if (g->fixed) {
        uint8_t *b = dgi_calloc(4 * n, 1);
        if (!b) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_set_obstacles: out of memory");
        for (size_t k = 0; k < n; ++k) {
            if (!solid[k]) continue;
            float vx = vel ? vel[2 * k] : 0.0f, vy = vel ? vel[2 * k + 1] : 0.0f;
            /* codes 1..65535: solid with that velocity */
            for (int c = 0; c < 2; ++c) {
                float x = ((c ? vy : vx) - g->obs_lo[c]) / g->obs_span[c];
                x = x < 0.0f ? 0.0f : (x > 1.0f ? 1.0f : x);
                unsigned code = (unsigned)floorf(x * 65534.0f + 0.5f) + 1u;
                b[4 * k + 2 * (size_t)c] = (uint8_t)(code >> 8);
                b[4 * k + 2 * (size_t)c + 1] = (uint8_t)(code & 255u);
            }
        }
        dg_result r = upload_tex(g, t, g->w, g->h, NULL, b);
        dgi_free(b);
        return r;
    }
    float *p = dgi_calloc(4 * n, sizeof(float));
    if (!p) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_set_obstacles: out of memory");
    for (size_t k = 0; k < n; ++k)
        if (solid[k]) {
            p[4 * k] = vel ? vel[2 * k] : 0.0f;
            p[4 * k + 1] = vel ? vel[2 * k + 1] : 0.0f;
            p[4 * k + 2] = 1.0f;
        }
    dg_result r = upload_tex(g, t, g->w, g->h, p, NULL);
    dgi_free(p);
    return r;
}

/* set_obstacles between an inject_mesh and its step: the pending mesh layer
 * holds the old static obstacles, copied when it began. The cells no mesh
 * covered (depth still the clear value 1.0; glDepthRangef(1, 1) puts the
 * copy there, GL_LEQUAL passes only those) take the new ones from src, as
 * the CPU engine combines static obstacles and meshes at the step. */
static dg_result restatic_mesh_layer(gpu_f2 *g, gtex *src) {
    dgi_f2_gpu_begin_gl(g);
    dgi_program *p = dgi_f2_gpu_get_prog(g, PASS_COPY_OBS, 0);
    if (!p) {
        dgi_f2_gpu_end_gl(g);
        return dg_last_error_code();
    }
    glBindFramebuffer(GL_FRAMEBUFFER, g->obs_dyn[g->dyn_index]->fbo);
    glViewport(0, 0, g->w, g->h);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LEQUAL);
    glDepthMask(GL_FALSE);
    glDepthRangef(1.0f, 1.0f);
    dgi_program_use(p);
    set2(p, "u_inv", 1.0f / (float)g->w, 1.0f / (float)g->h);
    set2(p, "u_size", (float)g->w, (float)g->h);
    dgi_f2_gpu_sampler_unit(p, "u_src", 0);
    dgi_f2_gpu_tex_unit(p, "u_src", 0, src);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glDepthRangef(0.0f, 1.0f);
    glDepthMask(GL_TRUE);
    glDisable(GL_DEPTH_TEST);
    dg_result r = dgi_gl_check_always(g->ctx, "dg_fluid2d_set_obstacles");
    dgi_f2_gpu_end_gl(g);
    return r;
}

dg_result dgi_f2_gpu_obstacles_changed(dg_fluid2d *f) {
    gpu_f2 *g = GPU(f);
    dgi_ensure_current(g->ctx);
    if (!f->static_solid) {
        if (g->dyn_pending && g->obs_static) {
            /* the pending mesh layer's static cells become fluid again */
            const size_t n = (size_t)g->w * (size_t)g->h;
            uint8_t *none = dgi_calloc(n, 1);
            if (!none) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_set_obstacles: out of memory");
            dg_result r = upload_obstacles(g, g->obs_static, none, NULL);
            dgi_free(none);
            if (r == DG_OK) r = restatic_mesh_layer(g, g->obs_static);
            if (r != DG_OK) return r;
        }
        dgi_f2_gpu_tex_delete(g->obs_static);
        g->obs_static = NULL;
        g->obs_cur = NULL;
        return DG_OK;
    }
    if (!g->obs_static) {
        /* the new texture's framebuffer is bound to attach it: the caller's
         * binding comes back (a destroyed fluid would leave framebuffer 0) */
        GLint fbo = 0;
        glGetIntegerv(GL_FRAMEBUFFER_BINDING, &fbo);
        g->obs_static = dgi_f2_gpu_tex_new(g, g->w, g->h, g->fixed, false);
        glBindFramebuffer(GL_FRAMEBUFFER, (GLuint)fbo);
        if (!g->obs_static) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_set_obstacles: no texture");
    }
    g->obs_cur = g->obs_static;
    dg_result r = upload_obstacles(g, g->obs_static, f->static_solid, f->static_vel);
    if (r == DG_OK && g->dyn_pending) r = restatic_mesh_layer(g, g->obs_static);
    return r;
}

/* The mesh program and buffers, made at the first injection. */
static dg_result ensure_mesh_program(gpu_f2 *g) {
    if (g->mesh_ready) return DG_OK;
    char defines[64];
    snprintf(defines, sizeof defines, "%s", g->fixed ? "#define DG_FIXED 1\n" : "");
    dg_result r = dgi_program_build(g->ctx, "fluid2d mesh injection", dgi_shader_f2_mesh_vert, dgi_shader_f2_mesh_frag,
                                    defines, &g->mesh_prog);
    if (r != DG_OK) return r;
    g->mesh_ready = true;
    glGenBuffers(1, &g->mesh_vbo);
    glGenBuffers(1, &g->mesh_ibo);
    return DG_OK;
}

/* The first injection of a step starts the other mesh layer (the last
 * step's stays readable): cleared, with the static obstacles copied in. */
static dg_result begin_mesh_layer(gpu_f2 *g) {
    int idx = g->dyn_index ^ 1;
    if (!g->obs_dyn[idx]) {
        g->obs_dyn[idx] = dgi_f2_gpu_tex_new(g, g->w, g->h, g->fixed, false);
        if (!g->obs_dyn[idx]) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_inject_mesh: no texture");
        glGenRenderbuffers(1, &g->dyn_depth[idx]);
        glBindRenderbuffer(GL_RENDERBUFFER, g->dyn_depth[idx]);
        glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT16, g->w, g->h);
        glBindFramebuffer(GL_FRAMEBUFFER, g->obs_dyn[idx]->fbo);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, g->dyn_depth[idx]);
        g->obs_dyn[idx]->bytes += (size_t)g->w * (size_t)g->h * 2;
    }
    gtex *t = g->obs_dyn[idx];
    glBindFramebuffer(GL_FRAMEBUFFER, t->fbo);
    glViewport(0, 0, g->w, g->h);
    glClearColor(0.0f, 0.0f, 0.0f, 0.0f);
    glClearDepthf(1.0f);
    glDepthMask(GL_TRUE);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    if (g->obs_static) {
        dgi_program *p = dgi_f2_gpu_get_prog(g, PASS_COPY_OBS, 0);
        if (!p) return dg_last_error_code();
        dgi_program_use(p);
        set2(p, "u_inv", 1.0f / (float)g->w, 1.0f / (float)g->h);
        set2(p, "u_size", (float)g->w, (float)g->h);
        dgi_f2_gpu_sampler_unit(p, "u_src", 0);
        dgi_f2_gpu_tex_unit(p, "u_src", 0, g->obs_static);
        glDrawArrays(GL_TRIANGLES, 0, 3);
    }
    g->dyn_index = idx;
    g->dyn_pending = true;
    return DG_OK;
}

/* Upload the mesh's positions and indices (16-bit where the context has no
 * 32-bit indices) and draw it. */
static dg_result draw_mesh(gpu_f2 *g, const dg_mesh_data *mesh) {
    float *pos = dgi_malloc((size_t)mesh->vertex_count * 3 * sizeof(float));
    if (!pos) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_inject_mesh: out of memory");
    for (uint32_t k = 0; k < mesh->vertex_count; ++k) memcpy(pos + 3 * k, mesh->vertices[k].position, 12);
    glBindBuffer(GL_ARRAY_BUFFER, g->mesh_vbo);
    glBufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(mesh->vertex_count * 3 * sizeof(float)), pos, GL_STREAM_DRAW);
    dgi_free(pos);
    glVertexAttribPointer(DGI_ATTR_POSITION, 3, GL_FLOAT, GL_FALSE, 0, 0);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g->mesh_ibo);
    if (g->ctx->caps.uint_index) {
        glBufferData(GL_ELEMENT_ARRAY_BUFFER, (GLsizeiptr)(mesh->index_count * sizeof(uint32_t)), mesh->indices,
                     GL_STREAM_DRAW);
        dgi_draw_elements(g->ctx, GL_TRIANGLES, (GLsizei)mesh->index_count, GL_UNSIGNED_INT, 0);
    } else {
        uint16_t *i16 = dgi_malloc(mesh->index_count * sizeof(uint16_t));
        if (!i16) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_inject_mesh: out of memory");
        for (uint32_t k = 0; k < mesh->index_count; ++k) i16[k] = (uint16_t)mesh->indices[k];
        glBufferData(GL_ELEMENT_ARRAY_BUFFER, (GLsizeiptr)(mesh->index_count * sizeof(uint16_t)), i16, GL_STREAM_DRAW);
        dgi_free(i16);
        dgi_draw_elements(g->ctx, GL_TRIANGLES, (GLsizei)mesh->index_count, GL_UNSIGNED_SHORT, 0);
    }
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);
    return DG_OK;
}

dg_result dgi_f2_gpu_inject_mesh(dg_fluid2d *f, const dg_mesh_data *mesh, const dg_mat4 *prev, const dg_mat4 *cur,
                                 float dt) {
    gpu_f2 *g = GPU(f);
    if (!g->ctx->caps.uint_index && mesh->vertex_count > 65535)
        return dgi_fail(DG_ERR_UNSUPPORTED, "dg_fluid2d_inject_mesh: more than 65535 vertices need 32-bit indices");
    dgi_f2_gpu_begin_gl(g);
    dg_result r = ensure_mesh_program(g);
    if (r == DG_OK && !g->dyn_pending) r = begin_mesh_layer(g);
    if (r != DG_OK) {
        dgi_f2_gpu_end_gl(g);
        return r;
    }
    glBindFramebuffer(GL_FRAMEBUFFER, g->obs_dyn[g->dyn_index]->fbo);
    glViewport(0, 0, g->w, g->h);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    dgi_program_use(&g->mesh_prog);
    dgi_set_mat4(&g->mesh_prog, "u_prev", prev);
    dgi_set_mat4(&g->mesh_prog, "u_cur", cur);
    set2(&g->mesh_prog, "u_size", (float)g->w, (float)g->h);
    set1(&g->mesh_prog, "u_inv_dt", 1.0f / dt);
    if (g->fixed) {
        set2(&g->mesh_prog, "u_obs_lo", g->obs_lo[0], g->obs_lo[1]);
        set2(&g->mesh_prog, "u_obs_span", g->obs_span[0], g->obs_span[1]);
    }
    r = draw_mesh(g, mesh);
    if (r == DG_OK) {
        glDisable(GL_DEPTH_TEST);
        r = dgi_gl_check_always(g->ctx, "dg_fluid2d_inject_mesh");
    }
    dgi_f2_gpu_end_gl(g);
    return r;
}

/* ---- Fields ------------------------------------------------------------------------------ */

dg_result dgi_f2_gpu_read(dg_fluid2d *f, dg_fluid2d_field field_id, float *out) {
    gpu_f2 *g = GPU(f);
    const size_t n = (size_t)g->w * (size_t)g->h;
    bool from_s = field_id == DG_FLUID2D_DYE || field_id == DG_FLUID2D_TEMPERATURE;
    float *tmp = dgi_malloc(4 * n * sizeof(float));
    if (!tmp) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_read: out of memory");
    dgi_ensure_current(g->ctx);
    GLint fbo;
    glGetIntegerv(GL_FRAMEBUFFER_BINDING, &fbo);
    dg_result r = from_s ? dgi_f2_gpu_read_field(g, &g->s, g->s_lo, g->s_span, tmp) : dgi_f2_gpu_read_field(g, &g->vp, g->vp_lo, g->vp_span, tmp);
    glBindFramebuffer(GL_FRAMEBUFFER, (GLuint)fbo);
    if (r == DG_OK) {
        for (size_t k = 0; k < n; ++k) {
            const float *t = tmp + 4 * k;
            switch (field_id) {
            case DG_FLUID2D_VELOCITY_FACES:
                out[2 * k] = t[0];
                out[2 * k + 1] = t[1];
                break;
            case DG_FLUID2D_PRESSURE: out[k] = t[2]; break;
            case DG_FLUID2D_FUEL: out[k] = t[3]; break;
            case DG_FLUID2D_DYE:
                out[3 * k] = t[0];
                out[3 * k + 1] = t[1];
                out[3 * k + 2] = t[2];
                break;
            case DG_FLUID2D_TEMPERATURE: out[k] = t[3]; break;
            default: break;
            }
        }
    }
    dgi_free(tmp);
    return r;
}

dg_result dgi_f2_gpu_write(dg_fluid2d *f, dg_fluid2d_field field_id, const float *data) {
    gpu_f2 *g = GPU(f);
    const size_t n = (size_t)g->w * (size_t)g->h;
    bool to_s = field_id == DG_FLUID2D_DYE || field_id == DG_FLUID2D_TEMPERATURE;
    float *tmp = dgi_malloc(4 * n * sizeof(float));
    if (!tmp) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_write: out of memory");
    dgi_ensure_current(g->ctx);
    GLint fbo;
    glGetIntegerv(GL_FRAMEBUFFER_BINDING, &fbo);
    field *fl = to_s ? &g->s : &g->vp;
    const float *lo = to_s ? g->s_lo : g->vp_lo, *span = to_s ? g->s_span : g->vp_span;
    dg_result r = dgi_f2_gpu_read_field(g, fl, lo, span, tmp);
    if (r == DG_OK) {
        for (size_t k = 0; k < n; ++k) {
            float *t = tmp + 4 * k;
            switch (field_id) {
            case DG_FLUID2D_VELOCITY_FACES:
                t[0] = data[2 * k];
                t[1] = data[2 * k + 1];
                break;
            case DG_FLUID2D_PRESSURE: t[2] = data[k]; break;
            case DG_FLUID2D_FUEL: t[3] = data[k]; break;
            case DG_FLUID2D_DYE:
                t[0] = data[3 * k];
                t[1] = data[3 * k + 1];
                t[2] = data[3 * k + 2];
                break;
            case DG_FLUID2D_TEMPERATURE: t[3] = data[k]; break;
            default: break;
            }
        }
        r = write_field(g, fl, lo, span, tmp);
    }
    glBindFramebuffer(GL_FRAMEBUFFER, (GLuint)fbo);
    dgi_free(tmp);
    return r;
}

dg_result dgi_f2_gpu_clear(dg_fluid2d *f) {
    gpu_f2 *g = GPU(f);
    const size_t n = (size_t)g->w * (size_t)g->h;
    float *z = dgi_calloc(4 * n, sizeof(float));
    if (!z) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_clear: out of memory");
    dgi_ensure_current(g->ctx);
    dg_result r = write_field(g, &g->vp, g->vp_lo, g->vp_span, z);
    if (r == DG_OK) r = write_field(g, &g->s, g->s_lo, g->s_span, z);
    dgi_free(z);
    return r;
}

dg_result dgi_f2_gpu_read_solid(dg_fluid2d *f, float *out) {
    gpu_f2 *g = GPU(f);
    const size_t n = (size_t)g->w * (size_t)g->h;
    if (!g->obs_cur) {
        memset(out, 0, n * sizeof(float));
        return DG_OK;
    }
    dgi_ensure_current(g->ctx);
    GLint fbo;
    glGetIntegerv(GL_FRAMEBUFFER_BINDING, &fbo);
    dg_result r;
    if (g->fixed) {
        uint8_t *b = dgi_malloc(4 * n);
        if (!b) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_read: out of memory");
        r = read_tex(g, g->obs_cur, g->w, g->h, NULL, b);
        for (size_t k = 0; r == DG_OK && k < n; ++k) out[k] = (b[4 * k] | b[4 * k + 1]) ? 1.0f : 0.0f;
        dgi_free(b);
    } else {
        float *t = dgi_malloc(4 * n * sizeof(float));
        if (!t) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_read: out of memory");
        r = read_tex(g, g->obs_cur, g->w, g->h, t, NULL);
        for (size_t k = 0; r == DG_OK && k < n; ++k) out[k] = t[4 * k + 2] > 0.5f ? 1.0f : 0.0f;
        dgi_free(t);
    }
    glBindFramebuffer(GL_FRAMEBUFFER, (GLuint)fbo);
    return r;
}

dg_result dgi_f2_gpu_measure_divergence(dg_fluid2d *f, dg_fluid2d_divergence *out) {
    const size_t n = (size_t)f->w * (size_t)f->h;
    float *d = dgi_malloc(n * sizeof(float)), *solid = dgi_malloc(n * sizeof(float));
    if (!d || !solid) {
        dgi_free(d);
        dgi_free(solid);
        return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_measure_divergence: out of memory");
    }
    dg_result r = dg_fluid2d_read(f, DG_FLUID2D_DIVERGENCE, d, n);
    if (r == DG_OK) r = dgi_f2_gpu_read_solid(f, solid);
    double sum = 0.0;
    float mx = 0.0f;
    long cells = 0;
    if (r == DG_OK) {
        uint8_t *m = dgi_malloc(n);
        if (!m) r = dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_fluid2d_measure_divergence: out of memory");
        for (size_t k = 0; m && k < n; ++k) m[k] = solid[k] != 0.0f;
        for (int j = 0; m && j < f->h; ++j)
            for (int i = 0; i < f->w; ++i) {
                if (dgi_f2_kind(m, f->w, f->h, f->params.open_edges, i, j) != DGI_F2_FLUID) continue;
                float v = d[(size_t)j * (size_t)f->w + (size_t)i];
                sum += (double)v * (double)v;
                mx = fmaxf(mx, fabsf(v));
                cells++;
            }
        dgi_free(m);
    }
    out->rms = cells ? (float)sqrt(sum / (double)cells) : 0.0f;
    out->max_abs = mx;
    dgi_free(d);
    dgi_free(solid);
    return r;
}

/* ---- Rendering: a colour pass at grid resolution, then the textured draw ----------------- */

static void color_uniforms(gpu_f2 *g, dg_fluid2d *f, dgi_program *p, const dg_fluid2d_render_desc *d) {
    (void)g;
    seti(p, "u_view", (int)d->view);
    const float rp[4] = {d->density_scale, d->fire_intensity, d->fire_temperature, d->shade ? 1.0f : 0.0f};
    set4(p, "u_rp", rp);
    set2(p, "u_rs", d->velocity_scale, d->pressure_scale);
    set2(p, "u_ldir", d->light_direction.x, d->light_direction.y);
    set1(p, "u_fire", f->params.burn_rate > 0.0f ? 1.0f : 0.0f);
    GLint l = dgi_uniform(p, "u_ramp");
    if (l >= 0) glUniform3fv(l, DGI_F2_FIRE_RAMP, &dgi_f2_fire_ramp()[0][0]);
}

dg_result dgi_f2_gpu_render(dg_fluid2d *f, const dg_fluid2d_render_desc *d, const int vp[4]) {
    gpu_f2 *g = GPU(f);
    if (g->color_rt && g->color_nearest != d->nearest) {
        dg_render_target_destroy(g->color_rt);
        g->color_rt = NULL;
    }
    if (!g->color_rt) {
        dg_render_target_desc rd;
        memset(&rd, 0, sizeof rd);
        rd.width = g->w;
        rd.height = g->h;
        rd.color_format = DG_FORMAT_RGBA8;
        rd.no_depth = true;
        rd.filter = d->nearest ? DG_FILTER_NEAREST : DG_FILTER_LINEAR;
        rd.wrap = DG_WRAP_CLAMP;
        GLint fbo; /* the GL binding: the engine binds its own targets behind the context's record */
        glGetIntegerv(GL_FRAMEBUFFER_BINDING, &fbo);
        dg_result r = dg_render_target_create(g->ctx, &rd, &g->color_rt); /* restores the context's record */
        glBindFramebuffer(GL_FRAMEBUFFER, (GLuint)fbo);
        if (r != DG_OK) return r;
        g->color_nearest = d->nearest;
    }
    dgi_f2_gpu_begin_gl(g);
    const unsigned var = (g->obs_cur ? V_OBST : 0u) | (dgi_f2_any_inflow(&f->params) ? V_INFLOW : 0u);
    dgi_program *p = dgi_f2_gpu_get_prog(g, PASS_COLOR, var);
    dg_result r = p ? DG_OK : dg_last_error_code();
    if (p) {
        dgi_f2_gpu_common_uniforms(g, f, p, g->w, g->h, false, NULL, false);
        color_uniforms(g, f, p, d);
        glBindFramebuffer(GL_FRAMEBUFFER, g->color_rt->fbo);
        glDrawArrays(GL_TRIANGLES, 0, 3);
    }
    dgi_f2_gpu_end_gl(g);
    if (r != DG_OK) return r;
    return dgi_f2_light_draw(f, dg_render_target_texture(g->color_rt), d, vp);
}
