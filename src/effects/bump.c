/* Bump mapping on both backends (see include/dmgl/effect_bump.h):
 *  - shader: the lit shader's normal is replaced per pixel by the normal
 *    map's normal taken through the interpolated TBN frame (fs_normal hook);
 *  - ES 1.1: the tangent-space light vector is computed per vertex on the
 *    CPU, sent as the primary colour, and a chain of texture combiner
 *    stages computes DOT3(normal map, colour) and the rest of the diffuse
 *    lighting (classic dgCombineImage). */
#include "shader/shader_backend.h"
#if defined(DMGL_HAVE_FIXED)
#include "fixed/fixed_backend.h"
#endif
#include "dmgl/effect_bump.h"

#include <math.h>
#include <string.h>

struct dg_bumpmap {
    dg_context *ctx;
    const dg_texture *normal_map;
    dg_texture *owned; /* generated from a height map */
    bool no_base_texture;
    GLuint color_vbo;  /* ES 1.1: per-vertex light vectors, refilled per draw */
};

dg_result dg_bumpmap_create(dg_context *ctx, const dg_bumpmap_desc *desc, dg_bumpmap **out) {
    static const char *fn = "dg_bumpmap_create";
    DGI_CHECK_ARG(out, fn, "out is NULL");
    *out = NULL;
    DGI_CHECK_CTX(ctx, fn);
    DGI_CHECK_ARG(desc, fn, "desc is NULL");
    DGI_CHECK_ARG(desc->normal_map || desc->height_map, fn, "desc needs a normal_map or a height_map");
    DGI_CHECK_ARG(!(desc->normal_map && desc->height_map), fn, "desc has both a normal_map and a height_map: give one");
    const dg_texture *nm = desc->normal_map;
    if (nm) {
        DGI_CHECK_ARG(nm->ctx == ctx, fn, "the normal map belongs to another context");
        DGI_CHECK_ARG(nm->type == DG_TEXTURE_2D, fn, "the normal map must be a 2D texture");
        DGI_CHECK_ARG(nm->format == DG_FORMAT_RGB8 || nm->format == DG_FORMAT_RGBA8, fn,
                      "the normal map must be RGB8 or RGBA8 (encoded normals)");
    }
    dgi_ensure_current(ctx);
    dg_bumpmap *b = calloc(1, sizeof *b);
    if (!b) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "%s: out of memory", fn);
    b->ctx = ctx;
    b->no_base_texture = desc->no_base_texture;
    if (!nm) {
        dg_result r = dg_bump_normal_texture(ctx, desc->height_map, &desc->gen, &b->owned);
        if (r != DG_OK) {
            free(b);
            return r;
        }
        nm = b->owned;
    }
    b->normal_map = nm;
    if (dgi_is_fixed(ctx)) {
        glGenBuffers(1, &b->color_vbo);
        dg_result r = dgi_gl_check_always(ctx, fn);
        if (r != DG_OK || !b->color_vbo) {
            dg_bumpmap_destroy(b);
            return r != DG_OK ? r : dgi_fail(DG_ERR_GL, "%s: no buffer object", fn);
        }
    }
    *out = b;
    return DG_OK;
}

void dg_bumpmap_destroy(dg_bumpmap *b) {
    if (!b) return;
    dgi_ensure_current(b->ctx);
    if (b->color_vbo) glDeleteBuffers(1, &b->color_vbo);
    dg_texture_destroy(b->owned);
    free(b);
}

const dg_texture *dg_bumpmap_normal_map(const dg_bumpmap *b) { return b ? b->normal_map : NULL; }

static bool bump_enabled(dg_context *ctx, const dgi_draw_state *st) {
    (void)ctx;
    return st->desc->bump != NULL;
}

static dg_result bump_check(dg_context *ctx, const dgi_draw_state *st) {
    const dg_bumpmap *b = st->desc->bump;
    if (b->ctx != ctx) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_draw: the bump map belongs to another context");
    return DG_OK;
}

/* Sign of the model's handedness: mirroring flips the bitangent. */
static float handedness(const dg_mat4 *m) { return dg_mat4_determinant(*m) < 0.0f ? -1.0f : 1.0f; }

/* Test hook: pretend the context has at most this many texture units (0: off). */
static int g_unit_limit;
void dgi_bump_set_unit_limit(int units);
void dgi_bump_set_unit_limit(int units) { g_unit_limit = units < 0 ? 0 : units; }

/* ---- shader backend ---------------------------------------------------- */

static unsigned bump_variant(dg_context *ctx, const dgi_draw_state *st) {
    (void)ctx;
    return st->desc->bump->no_base_texture ? 1u : 0u;
}

static void bump_bind(dg_context *ctx, dgi_program *p, const dgi_draw_state *st, int *unit) {
    (void)ctx;
    dgi_set_texture(p, "u_bump_map", st->desc->bump->normal_map, (*unit)++);
    dgi_set_float(p, "u_bump_handedness", handedness(&st->model));
}

/* The tangent goes to world space through the model matrix (tangents follow
 * the surface, unlike normals) and is re-orthogonalised per pixel against
 * the interpolated normal. A zero or normal-parallel tangent gets the
 * perpendicular dg_mesh_data_compute_tangents would choose. The texel is
 * decoded as (c - 128) / 127, so a flat texel leaves n unchanged. */
const dgi_shader_feature dgi_shader_feature_bump = {
    .name = "bump",
    .vs_decl = "varying vec4 v_bump_tangent;\n",
    .vs_main = "    v_bump_tangent = vec4((u_model * vec4(a_tangent.xyz, 0.0)).xyz, a_tangent.w);\n",
    .fs_decl = "uniform sampler2D u_bump_map;\n"
               "uniform float u_bump_handedness;\n"
               "varying vec4 v_bump_tangent;\n",
    .fs_normal =
        "    {\n"
        "        vec3 bump_vt = v_bump_tangent.xyz;\n"
        "        vec3 bump_t = bump_vt - n * dot(n, bump_vt);\n"
        "        if (dot(bump_t, bump_t) <= 1e-6 * dot(bump_vt, bump_vt))\n"
        "            bump_t = cross(abs(n.x) < 0.9 ? vec3(1.0, 0.0, 0.0) : vec3(0.0, 1.0, 0.0), n);\n"
        "        bump_t = normalize(bump_t);\n"
        "        vec3 bump_b = (v_bump_tangent.w < 0.0 ? -u_bump_handedness : u_bump_handedness) * cross(n, bump_t);\n"
        "        vec3 bump_c = texture2D(u_bump_map, v_uv).rgb * (255.0 / 127.0) - (128.0 / 127.0);\n"
        "        vec3 bump_n = bump_c.x * bump_t + bump_c.y * bump_b + bump_c.z * n;\n"
        "        float bump_len = length(bump_n);\n"
        "        if (bump_len > 1e-4) n = bump_n / bump_len;\n"
        "#if DG_BUMP_VARIANT == 1\n"
        "        base = vec4(1.0);\n"
        "#endif\n"
        "    }\n",
    .enabled = bump_enabled,
    .variant = bump_variant,
    .check = bump_check,
    .bind = bump_bind,
};

/* ---- fixed backend (ES 1.1) -------------------------------------------- */
#if defined(DMGL_HAVE_FIXED)

typedef enum bump_op {
    BUMP_DOT3,      /* rgb = N.L from the normal map and the primary colour          */
    BUMP_MUL_CONST, /* rgb = previous * constant                                     */
    BUMP_ADD_CONST, /* rgb = previous + constant                                     */
    BUMP_MUL_ALPHA, /* rgb = previous * previous alpha (attenuation); alpha = Kd.a   */
    BUMP_MUL_TEX    /* rgba = previous * base texture                                */
} bump_op;

typedef struct bump_stage {
    bump_op op;
    float c[4];
    int scale; /* GL_RGB_SCALE: 1, or 2 to undo a halving of the stages before */
} bump_stage;

#define BUMP_MAX_STAGES 6

typedef struct bump_plan {
    bump_stage stage[BUMP_MAX_STAGES];
    int count;
    float vec_scale;    /* grey diffuse colour folded into the light vector's length */
    bool att_in_vector; /* point light: attenuation scales the light vector            */
    bool att_in_alpha;  /* point light: attenuation in the primary alpha               */
    const dg_texture *base;
} bump_plan;

static float clamp01(float x) { return x < 0.0f ? 0.0f : x > 1.0f ? 1.0f : x; }

static float attenuation(const dg_light *l, float d) {
    float a = l->constant_attenuation + d * (l->linear_attenuation + d * l->quadratic_attenuation);
    return a <= 1.0f ? 1.0f : 1.0f / a; /* combiner values stop at 1 */
}

static void add_stage(bump_plan *p, bump_op op, float r, float g, float b, float a) {
    bump_stage *s = &p->stage[p->count++];
    s->op = op;
    s->c[0] = clamp01(r);
    s->c[1] = clamp01(g);
    s->c[2] = clamp01(b);
    s->c[3] = clamp01(a);
    s->scale = 1;
}

/* The combiner chain for this draw: clamp(Ke + att*(La*Kd + Ld*Kd*N.L)),
 * times the base texture. Stages whose constant is neutral are left out;
 * a grey Ld*Kd is folded into the light vector instead of a stage. */
static void plan_chain(const dgi_draw_state *st, bool fold_attenuation, bump_plan *p) {
    const dg_light *l = &st->render->light;
    const dg_material *m = &st->material;
    const dg_bumpmap *bump = st->desc->bump;
    memset(p, 0, sizeof *p);
    p->base = bump->no_base_texture ? NULL : m->texture;
    float d[3] = {clamp01(l->color.x * m->diffuse.x), clamp01(l->color.y * m->diffuse.y),
                  clamp01(l->color.z * m->diffuse.z)};
    float a[3] = {l->ambient.x * m->diffuse.x, l->ambient.y * m->diffuse.y, l->ambient.z * m->diffuse.z};
    float e[3] = {m->emission.x, m->emission.y, m->emission.z};
    bool point = l->type == DG_LIGHT_POINT;
    bool has_a = a[0] > 0 || a[1] > 0 || a[2] > 0, has_e = e[0] > 0 || e[1] > 0 || e[2] > 0;
    bool grey = d[0] == d[1] && d[1] == d[2];
    p->att_in_alpha = point && has_a && !fold_attenuation;
    p->att_in_vector = point && !p->att_in_alpha;
    /* With the attenuation applied after the ambient sum, La*Kd + Ld*Kd*N.L
     * may pass 1 before it is attenuated: the stages before carry half the
     * value and the attenuation stage doubles it (GL_RGB_SCALE 2), so the
     * chain clamps only where fixed-function lighting does. */
    float k = p->att_in_alpha ? 0.5f : 1.0f;
    p->vec_scale = grey ? k * d[0] : k;
    add_stage(p, BUMP_DOT3, 0, 0, 0, m->diffuse.w);
    if (!grey) add_stage(p, BUMP_MUL_CONST, d[0], d[1], d[2], 1);
    if (p->att_in_alpha) {
        add_stage(p, BUMP_ADD_CONST, k * a[0], k * a[1], k * a[2], 0);
        add_stage(p, BUMP_MUL_ALPHA, 0, 0, 0, m->diffuse.w);
        p->stage[p->count - 1].scale = 2;
        if (has_e) add_stage(p, BUMP_ADD_CONST, e[0], e[1], e[2], 0);
    } else {
        float att = 1.0f;
        if (point && has_a) { /* one attenuation for the ambient term: at the mesh's centre */
            dg_vec3 c = dg_vec3_scale(dg_vec3_add(st->mesh->bounds_min, st->mesh->bounds_max), 0.5f);
            att = attenuation(l, dg_vec3_length(dg_vec3_sub(l->position, dg_mat4_transform_point(st->model, c))));
        }
        float s[3] = {e[0] + att * a[0], e[1] + att * a[1], e[2] + att * a[2]};
        if (s[0] > 0 || s[1] > 0 || s[2] > 0) add_stage(p, BUMP_ADD_CONST, s[0], s[1], s[2], 0);
    }
    if (p->base) add_stage(p, BUMP_MUL_TEX, 0, 0, 0, 0);
}

static int available_units(dg_context *ctx, const dgi_draw_state *st) {
    int units = ctx->caps.max_texture_units;
    if (g_unit_limit > 0 && g_unit_limit < units) units = g_unit_limit;
    /* keep a unit for each effect that claims one after us */
    if (st->desc->projector) units--;
    if (st->desc->envmap) units--;
    return units;
}

static dg_result plan_fixed(dg_context *ctx, const dgi_draw_state *st, bump_plan *p) {
    int units = available_units(ctx, st);
    plan_chain(st, false, p);
    if (p->count > units && p->att_in_alpha) plan_chain(st, true, p);
    if (p->count > units)
        return dgi_fail(DG_ERR_UNSUPPORTED,
                        "dg_draw: bump mapping this material under this light needs %d texture units, the context has "
                        "%d free",
                        p->count, units < 0 ? 0 : units);
    return DG_OK;
}

static dg_result bump_fixed_check(dg_context *ctx, const dgi_draw_state *st) {
    dg_result r = bump_check(ctx, st);
    if (r != DG_OK) return r;
    if (!st->lit) return DG_OK;
    if (!ctx->caps.texture_combine || !ctx->caps.texture_dot3)
        return dgi_fail(DG_ERR_UNSUPPORTED, "dg_draw: bump mapping on ES 1.1 needs the GL_DOT3_RGB texture combiner");
    bump_plan p;
    return plan_fixed(ctx, st, &p);
}

static uint8_t to_byte(float v) {
    float c = roundf(127.5f + 127.5f * v);
    return (uint8_t)(c < 0.0f ? 0.0f : c > 255.0f ? 255.0f : c);
}

/* Per vertex: the world-space tangent frame and the vector to the light in
 * it, encoded as a colour (and the attenuation as alpha where planned). */
static void light_vectors(const dgi_draw_state *st, const bump_plan *p, uint8_t *rgba) {
    const dg_mesh_data *md = &st->mesh->data;
    const dg_light *l = &st->render->light;
    const dg_mat4 *m = &st->model;
    const dg_mat3 *nm = &st->normal_matrix;
    bool point = l->type == DG_LIGHT_POINT;
    dg_vec3 dir = dgi_light_direction_to_light(l);
    float hand = handedness(m);
    for (uint32_t i = 0; i < md->vertex_count; ++i) {
        const dg_vertex *v = &md->vertices[i];
        dg_vec3 n = dg_vec3_normalize(dg_mat3_mul_vec3(*nm, dg_v3(v->normal[0], v->normal[1], v->normal[2])));
        dg_vec3 t0 = dg_mat4_transform_dir(*m, dg_v3(v->tangent[0], v->tangent[1], v->tangent[2]));
        dg_vec3 t = dg_vec3_sub(t0, dg_vec3_scale(n, dg_vec3_dot(n, t0)));
        if (dg_vec3_dot(t, t) <= 1e-6f * dg_vec3_dot(t0, t0))
            t = dg_vec3_cross(fabsf(n.x) < 0.9f ? dg_v3(1, 0, 0) : dg_v3(0, 1, 0), n);
        t = dg_vec3_normalize(t);
        dg_vec3 b = dg_vec3_scale(dg_vec3_cross(n, t), v->tangent[3] < 0.0f ? -hand : hand);
        dg_vec3 lv = dir;
        float att = 1.0f;
        if (point) {
            dg_vec3 to = dg_vec3_sub(l->position, dg_mat4_transform_point(*m, dg_v3(v->position[0], v->position[1],
                                                                                     v->position[2])));
            float dist = dg_vec3_length(to);
            lv = dist > 1e-12f ? dg_vec3_scale(to, 1.0f / dist) : n;
            att = attenuation(l, dist);
        }
        float s = p->vec_scale * (p->att_in_vector ? att : 1.0f);
        uint8_t *c = rgba + 4 * (size_t)i;
        c[0] = to_byte(s * dg_vec3_dot(t, lv));
        c[1] = to_byte(s * dg_vec3_dot(b, lv));
        c[2] = to_byte(s * dg_vec3_dot(n, lv));
        c[3] = (uint8_t)roundf(255.0f * (p->att_in_alpha ? att : 1.0f));
    }
}

static void env_sources(GLenum combine_rgb, GLenum s0, GLenum o0, GLenum s1, GLenum o1, GLenum combine_alpha, GLenum a0,
                        GLenum a1, int rgb_scale) {
    glTexEnvi(GL_TEXTURE_ENV, GL_COMBINE_RGB, (GLint)combine_rgb);
    glTexEnvi(GL_TEXTURE_ENV, GL_SRC0_RGB, (GLint)s0);
    glTexEnvi(GL_TEXTURE_ENV, GL_OPERAND0_RGB, (GLint)o0);
    glTexEnvi(GL_TEXTURE_ENV, GL_SRC1_RGB, (GLint)s1);
    glTexEnvi(GL_TEXTURE_ENV, GL_OPERAND1_RGB, (GLint)o1);
    glTexEnvi(GL_TEXTURE_ENV, GL_COMBINE_ALPHA, (GLint)combine_alpha);
    glTexEnvi(GL_TEXTURE_ENV, GL_SRC0_ALPHA, (GLint)a0);
    glTexEnvi(GL_TEXTURE_ENV, GL_OPERAND0_ALPHA, GL_SRC_ALPHA);
    glTexEnvi(GL_TEXTURE_ENV, GL_SRC1_ALPHA, (GLint)a1);
    glTexEnvi(GL_TEXTURE_ENV, GL_OPERAND1_ALPHA, GL_SRC_ALPHA);
    glTexEnvi(GL_TEXTURE_ENV, GL_RGB_SCALE, rgb_scale);
    glTexEnvi(GL_TEXTURE_ENV, GL_ALPHA_SCALE, 1);
}

static void setup_stage(const dgi_draw_state *st, const bump_plan *p, int unit) {
    const bump_stage *s = &p->stage[unit];
    const dg_mesh *mesh = st->mesh;
    glActiveTexture(GL_TEXTURE0 + (GLenum)unit);
    glEnable(GL_TEXTURE_2D);
    /* a stage only runs with a complete texture bound; constant-only stages
     * bind the normal map and ignore it */
    glBindTexture(GL_TEXTURE_2D, s->op == BUMP_MUL_TEX ? p->base->name : st->desc->bump->normal_map->name);
    glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_COMBINE);
    glTexEnvfv(GL_TEXTURE_ENV, GL_TEXTURE_ENV_COLOR, s->c);
    switch (s->op) {
    case BUMP_DOT3:
        env_sources(GL_DOT3_RGB, GL_TEXTURE, GL_SRC_COLOR, GL_PRIMARY_COLOR, GL_SRC_COLOR, GL_REPLACE,
                    p->att_in_alpha ? GL_PRIMARY_COLOR : GL_CONSTANT, GL_PREVIOUS, s->scale);
        break;
    case BUMP_MUL_CONST:
        env_sources(GL_MODULATE, GL_PREVIOUS, GL_SRC_COLOR, GL_CONSTANT, GL_SRC_COLOR, GL_REPLACE, GL_PREVIOUS, GL_PREVIOUS, s->scale);
        break;
    case BUMP_ADD_CONST:
        env_sources(GL_ADD, GL_PREVIOUS, GL_SRC_COLOR, GL_CONSTANT, GL_SRC_COLOR, GL_REPLACE, GL_PREVIOUS, GL_PREVIOUS, s->scale);
        break;
    case BUMP_MUL_ALPHA:
        env_sources(GL_MODULATE, GL_PREVIOUS, GL_SRC_COLOR, GL_PREVIOUS, GL_SRC_ALPHA, GL_REPLACE, GL_CONSTANT, GL_PREVIOUS, s->scale);
        break;
    case BUMP_MUL_TEX:
        env_sources(GL_MODULATE, GL_PREVIOUS, GL_SRC_COLOR, GL_TEXTURE, GL_SRC_COLOR, GL_MODULATE, GL_PREVIOUS, GL_TEXTURE, s->scale);
        break;
    }
    if (unit > 0 && s->op == BUMP_MUL_TEX) { /* unit 0 already reads the mesh uvs */
        glClientActiveTexture(GL_TEXTURE0 + (GLenum)unit);
        glBindBuffer(GL_ARRAY_BUFFER, mesh->vbo);
        glEnableClientState(GL_TEXTURE_COORD_ARRAY);
        glTexCoordPointer(2, GL_FLOAT, DGI_VERTEX_STRIDE, DGI_OFFSET_UV);
        glClientActiveTexture(GL_TEXTURE0);
    }
    glActiveTexture(GL_TEXTURE0);
}

static dg_result bump_prepare(dg_context *ctx, const dgi_draw_state *st, dgi_fixed_pass *fd) {
    if (!st->lit) return DG_OK; /* nothing to replace: plain unlit drawing */
    bump_plan p;
    dg_result r = plan_fixed(ctx, st, &p);
    if (r != DG_OK) return r;
    const dg_bumpmap *bump = st->desc->bump;
    uint32_t n = st->mesh->data.vertex_count;
    uint8_t *rgba = dgi_calloc(n, 4);
    if (!rgba) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_draw: out of memory for %u bump-map light vectors", n);
    light_vectors(st, &p, rgba);
    glBindBuffer(GL_ARRAY_BUFFER, bump->color_vbo);
    glBufferData(GL_ARRAY_BUFFER, (GLsizeiptr)n * 4, rgba, GL_DYNAMIC_DRAW); /* ES 1.1 has no STREAM_DRAW */
    free(rgba);
    glEnableClientState(GL_COLOR_ARRAY);
    glColorPointer(4, GL_UNSIGNED_BYTE, 0, (const void *)0);
    glBindBuffer(GL_ARRAY_BUFFER, st->mesh->vbo);
    glDisable(GL_LIGHTING);
    for (int u = 0; u < p.count; ++u) setup_stage(st, &p, u);
    fd->next_unit = p.count;
    fd->lighting_done = true;
    fd->base_texture_done = true;
    return DG_OK;
}

static void bump_end(dg_context *ctx, const dgi_draw_state *st, dgi_fixed_pass *fd) {
    (void)ctx;
    if (!fd->lighting_done || !st->lit) return;
    /* back to the GL defaults for the units the chain used */
    static const float zero[4] = {0, 0, 0, 0};
    bump_plan p;
    if (plan_fixed(ctx, st, &p) != DG_OK) return;
    for (int u = 0; u < p.count; ++u) {
        glActiveTexture(GL_TEXTURE0 + (GLenum)u);
        env_sources(GL_MODULATE, GL_TEXTURE, GL_SRC_COLOR, GL_PREVIOUS, GL_SRC_COLOR, GL_MODULATE, GL_TEXTURE, GL_PREVIOUS, 1);
        glTexEnvfv(GL_TEXTURE_ENV, GL_TEXTURE_ENV_COLOR, zero);
        glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
    }
    glActiveTexture(GL_TEXTURE0);
    glDisableClientState(GL_COLOR_ARRAY);
    glColor4f(1, 1, 1, 1);
}

const dgi_fixed_feature dgi_fixed_feature_bump = {
    .name = "bump",
    .enabled = bump_enabled,
    .check = bump_fixed_check,
    .prepare = bump_prepare,
    .end = bump_end,
};
#endif
