/* The lit shader of the shader backend: per-pixel Blinn-Phong with the
 * effect features spliced in at fixed hooks, one cached program per
 * combination of enabled features and their variants. */
#include "shader/shader_backend.h"
#include "dgi_shaders.h"

#include <stdio.h>
#include <string.h>

/* Features in hook order. Each effect defines its feature in src/effects/. */
extern const dgi_shader_feature dgi_shader_feature_bump;
extern const dgi_shader_feature dgi_shader_feature_shadowmap;
extern const dgi_shader_feature dgi_shader_feature_envmap;
extern const dgi_shader_feature dgi_shader_feature_projector;
extern const dgi_shader_feature dgi_shader_feature_fog;
extern const dgi_shader_feature dgi_shader_feature_volume_shadow;

const dgi_shader_feature *const dgi_shader_features[] = {
    &dgi_shader_feature_bump, &dgi_shader_feature_shadowmap, &dgi_shader_feature_envmap,
    &dgi_shader_feature_projector, &dgi_shader_feature_fog, &dgi_shader_feature_volume_shadow,
};
const int dgi_shader_feature_count = (int)(sizeof dgi_shader_features / sizeof dgi_shader_features[0]);







/* A program's pieces in order, NULL-terminated (shader_util.h). */
typedef struct piece_list {
    const char *p[DGI_MAX_SHADER_PIECES + 2]; /* one over the limit is reported, then NULL */
    int n;
} piece_list;

static void add(piece_list *l, const char *const *pieces) {
    for (; pieces && *pieces; ++pieces)
        if (l->n < DGI_MAX_SHADER_PIECES + 1) l->p[l->n++] = *pieces;
}

/* The pieces of every enabled feature at one hook, in hook order. */
#define ADD_HOOK(list, key, hook)                                                        \
    for (int i_ = 0; i_ < dgi_shader_feature_count; ++i_)                               \
        if ((key) & (1ull << i_)) add((list), dgi_shader_features[i_]->hook)

static void upper_name(char *dst, size_t n, const char *name) {
    size_t i = 0;
    for (; name[i] && i + 1 < n; ++i) dst[i] = (char)((name[i] >= 'a' && name[i] <= 'z') ? name[i] - 32 : name[i]);
    dst[i] = '\0';
}

dg_result dgi_lit_program_build(dg_context *ctx, uint64_t key, dgi_program *out) {
    const bool base_texture = key & (1ull << 8), lit = key & (1ull << 9);
    char defines[2048];
    size_t dl = 0;
    defines[0] = '\0';
    dl += (size_t)snprintf(defines + dl, sizeof defines - dl, "%s%s", base_texture ? "#define DG_BASE_TEXTURE 1\n" : "",
                           lit ? "#define DG_LIT 1\n" : "");
    for (int i = 0; i < dgi_shader_feature_count; ++i) {
        if (!(key & (1ull << i))) continue;
        char up[64];
        upper_name(up, sizeof up, dgi_shader_features[i]->name);
        unsigned variant = (unsigned)((key >> (16 + 6 * i)) & 63u);
        dl += (size_t)snprintf(defines + dl, sizeof defines - dl, "#define DG_FEATURE_%s 1\n#define DG_%s_VARIANT %u\n", up,
                               up, variant);
    }
    piece_list vs = {{0}, 0}, fs = {{0}, 0};
    add(&vs, DGI_GLSL(dgi_shader_lit_vs_head_glsl));
    ADD_HOOK(&vs, key, vs_decl);
    add(&vs, DGI_GLSL(dgi_shader_lit_vs_main_glsl));
    ADD_HOOK(&vs, key, vs_main);
    add(&vs, DGI_GLSL(dgi_shader_lit_vs_end_glsl));

    add(&fs, DGI_GLSL(dgi_shader_lit_fs_head_glsl));
    ADD_HOOK(&fs, key, fs_decl);
    add(&fs, DGI_GLSL(dgi_shader_lit_fs_main_glsl));
    ADD_HOOK(&fs, key, fs_normal);
    add(&fs, DGI_GLSL(dgi_shader_lit_fs_lighting_glsl));
    ADD_HOOK(&fs, key, fs_shadow);
    add(&fs, DGI_GLSL(dgi_shader_lit_fs_lighting_tail_glsl));
    ADD_HOOK(&fs, key, fs_color);
    ADD_HOOK(&fs, key, fs_final);
    add(&fs, DGI_GLSL(dgi_shader_lit_fs_end_glsl));
    if (vs.n > DGI_MAX_SHADER_PIECES || fs.n > DGI_MAX_SHADER_PIECES)
        return dgi_fail(DG_ERR_UNSUPPORTED, "lit shader: more than %d pieces", DGI_MAX_SHADER_PIECES);
    vs.p[vs.n] = fs.p[fs.n] = NULL;
    return dgi_program_build_parts(ctx, "lit shader", vs.p, fs.p, defines, out);
}

struct dgi_shader_backend *dgi_shader_backend_get(dg_context *ctx) {
    if (!ctx || !dgi_is_shader(ctx)) return NULL;
    if (!ctx->shader) ctx->shader = dgi_calloc(1, sizeof *ctx->shader);
    return ctx->shader;
}

void dgi_shader_backend_destroy(dg_context *ctx) {
    struct dgi_shader_backend *b = ctx->shader;
    if (!b) return;
    for (int i = 0; i < b->lit_count; ++i) dgi_program_destroy(&b->lit[i].prog);
    dgi_program_destroy(&b->textured_quad);
    if (b->fullscreen_vbo) glDeleteBuffers(1, &b->fullscreen_vbo);
    if (b->quad_vbo) glDeleteBuffers(1, &b->quad_vbo);
    dgi_free(b);
    ctx->shader = NULL;
}

void dgi_shader_bind_mesh_attributes(const dg_mesh *m) {
    glBindBuffer(GL_ARRAY_BUFFER, m->vbo);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, m->ibo);
    glEnableVertexAttribArray(DGI_ATTR_POSITION);
    glEnableVertexAttribArray(DGI_ATTR_NORMAL);
    glEnableVertexAttribArray(DGI_ATTR_UV);
    glEnableVertexAttribArray(DGI_ATTR_TANGENT);
    glVertexAttribPointer(DGI_ATTR_POSITION, 3, GL_FLOAT, GL_FALSE, DGI_VERTEX_STRIDE, DGI_OFFSET_POSITION);
    glVertexAttribPointer(DGI_ATTR_NORMAL, 3, GL_FLOAT, GL_FALSE, DGI_VERTEX_STRIDE, DGI_OFFSET_NORMAL);
    glVertexAttribPointer(DGI_ATTR_UV, 2, GL_FLOAT, GL_FALSE, DGI_VERTEX_STRIDE, DGI_OFFSET_UV);
    glVertexAttribPointer(DGI_ATTR_TANGENT, 4, GL_FLOAT, GL_FALSE, DGI_VERTEX_STRIDE, DGI_OFFSET_TANGENT);
}

void dgi_shader_unbind_mesh_attributes(void) {
    glDisableVertexAttribArray(DGI_ATTR_POSITION);
    glDisableVertexAttribArray(DGI_ATTR_NORMAL);
    glDisableVertexAttribArray(DGI_ATTR_UV);
    glDisableVertexAttribArray(DGI_ATTR_TANGENT);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);
}

/* The backend's lit program for a feature key, built (evicting the oldest
 * when the cache is full) the first time the key is drawn. */
static dg_result lit_program(dg_context *ctx, struct dgi_shader_backend *b, uint64_t key, dgi_program **out) {
    for (int i = 0; i < b->lit_count; ++i)
        if (b->lit[i].key == key) *out = &b->lit[i].prog;
    if (*out) return DG_OK;
    if (b->lit_count == DGI_MAX_LIT_PROGRAMS) { /* evict the oldest */
        dgi_program_destroy(&b->lit[0].prog);
        memmove(&b->lit[0], &b->lit[1], sizeof b->lit[0] * (DGI_MAX_LIT_PROGRAMS - 1));
        b->lit_count--;
    }
    dgi_lit_program *slot = &b->lit[b->lit_count];
    dg_result r = dgi_lit_program_build(ctx, key, &slot->prog);
    if (r != DG_OK) return r;
    slot->key = key;
    *out = &slot->prog;
    b->lit_count++;
    return DG_OK;
}

dg_result dgi_shader_draw(dg_context *ctx, const dgi_draw_state *st) {
    struct dgi_shader_backend *b = dgi_shader_backend_get(ctx);
    if (!b) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_draw: out of memory");
    bool base_texture = st->material.texture != NULL;
    uint64_t key = 0;
    for (int i = 0; i < dgi_shader_feature_count; ++i) {
        const dgi_shader_feature *f = dgi_shader_features[i];
        if (!f->enabled || !f->enabled(ctx, st)) continue;
        if (f->check) {
            dg_result r = f->check(ctx, st);
            if (r != DG_OK) return r;
        }
        unsigned variant = f->variant ? f->variant(ctx, st) & 63u : 0u;
        key |= (1ull << i) | ((uint64_t)variant << (16 + 6 * i));
    }
    key |= (base_texture ? 1ull << 8 : 0) | (st->lit ? 1ull << 9 : 0);
    dgi_program *prog = NULL;
    dg_result built = lit_program(ctx, b, key, &prog);
    if (built != DG_OK) return built;
    dgi_program_use(prog);
    dgi_set_mat4(prog, "u_model", &st->model);
    dgi_set_mat4(prog, "u_view", &st->view);
    dgi_set_mat4(prog, "u_proj", &st->proj);
    dgi_set_mat3(prog, "u_normal_matrix", &st->normal_matrix);
    const dg_material *m = &st->material;
    dgi_set_vec4(prog, "u_kd", m->diffuse);
    dgi_set_vec3(prog, "u_ks", m->specular);
    dgi_set_vec3(prog, "u_ke", m->emission);
    dgi_set_float(prog, "u_shininess", m->shininess);
    dgi_set_vec3(prog, "u_eye", st->render->eye);
    if (st->lit) {
        const dg_light *l = &st->render->light;
        bool point = l->type == DG_LIGHT_POINT;
        dgi_set_vec3(prog, "u_light_color", l->color);
        dgi_set_vec3(prog, "u_light_ambient", l->ambient);
        dgi_set_vec3(prog, "u_light_vector", point ? l->position : dgi_light_direction_to_light(l));
        dgi_set_vec3(prog, "u_light_attenuation",
                     dg_v3(l->constant_attenuation, l->linear_attenuation, l->quadratic_attenuation));
        dgi_set_float(prog, "u_light_is_point", point ? 1.0f : 0.0f);
    }
    int unit = 0;
    if (base_texture) dgi_set_texture(prog, "u_base_texture", m->texture, unit++);
    for (int i = 0; i < dgi_shader_feature_count; ++i)
        if ((key & (1ull << i)) && dgi_shader_features[i]->bind) dgi_shader_features[i]->bind(ctx, prog, st, &unit);

    const dg_draw_desc *d = st->desc;
    if (d->no_depth_test) glDisable(GL_DEPTH_TEST);
    else glEnable(GL_DEPTH_TEST);
    glDepthMask(d->no_depth_write ? GL_FALSE : GL_TRUE);
    if (d->cull_back) glEnable(GL_CULL_FACE);
    else glDisable(GL_CULL_FACE);
    dgi_apply_blend(d->blend);
    dgi_shader_bind_mesh_attributes(st->mesh);
    dgi_draw_elements(ctx, GL_TRIANGLES, st->mesh->index_count, st->mesh->index_type, 0);
    dgi_shader_unbind_mesh_attributes();
    for (int u = unit - 1; u >= 0; --u) {
        glActiveTexture(GL_TEXTURE0 + (GLenum)u);
        glBindTexture(GL_TEXTURE_2D, 0);
        glBindTexture(GL_TEXTURE_CUBE_MAP, 0);
    }
    glActiveTexture(GL_TEXTURE0);
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
    glDisable(GL_CULL_FACE);
    glEnable(GL_DEPTH_TEST);
    glUseProgram(0);
    return dgi_gl_check(ctx, "dg_draw");
}


dg_result dgi_shader_draw_texture_rect(dg_context *ctx, const dg_texture *tex, const float rect[4], const float rgba[4],
                                       dg_blend blend) {
    struct dgi_shader_backend *b = dgi_shader_backend_get(ctx);
    if (!b) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_draw_texture_rect: out of memory");
    if (!b->textured_quad_ready) {
        dg_result r = dgi_program_build(ctx, "textured quad", dgi_shader_textured_quad_vert, dgi_shader_textured_quad_frag, NULL, &b->textured_quad);
        if (r != DG_OK) return r;
        b->textured_quad_ready = true;
    }
    dgi_program *p = &b->textured_quad;
    dgi_program_use(p);
    dgi_set_texture(p, "u_texture", tex, 0);
    dgi_set_vec4(p, "u_tint", dg_v4(rgba[0], rgba[1], rgba[2], rgba[3]));
    glDisable(GL_DEPTH_TEST);
    glDepthMask(GL_FALSE);
    dgi_apply_blend(blend);
    dgi_draw_quad(ctx, rect[0], rect[1], rect[2], rect[3]);
    glDisable(GL_BLEND);
    glDepthMask(GL_TRUE);
    glEnable(GL_DEPTH_TEST);
    glBindTexture(GL_TEXTURE_2D, 0);
    glUseProgram(0);
    return dgi_gl_check(ctx, "dg_draw_texture_rect");
}
