/* Bump mapping on the ES 1.1 fixed pipeline: the tangent-space light
 * vector is computed per vertex on the CPU, sent as the primary colour, and
 * a chain of texture combiner stages computes DOT3(normal map, colour) and
 * the rest of the diffuse lighting (classic dgCombineImage). Built only with
 * the fixed backend. */
#include "effects/bump/bump_internal.h"
#include "fixed/fixed_backend.h"

#include <math.h>
#include <string.h>


typedef enum bump_op {
    BUMP_DOT3,      /* rgb = N.L from the normal map and the primary colour          */
    BUMP_MUL_CONST, /* rgb = previous * constant                                     */
    BUMP_ADD_CONST, /* rgb = previous + constant                                     */
    BUMP_MUL_ALPHA, /* rgb = previous * previous alpha (attenuation); alpha = Kd.a   */
    BUMP_MUL_TEX,   /* rgba = previous * base texture                                */
    BUMP_MAD        /* rgb = constant * previous + tex * (1 - previous), tex a 1x1
                     * texture of colour t: with constant = D + t that is D * previous + t */
} bump_op;

typedef struct bump_stage {
    bump_op op;
    float c[4];
    uint8_t t[4]; /* BUMP_MAD: the 1x1 texture's colour */
    int scale;    /* GL_RGB_SCALE: 1, or 2 to undo a halving of the stages before */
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

static float attenuation(const dg_light *l, float d) {
    float a = l->constant_attenuation + d * (l->linear_attenuation + d * l->quadratic_attenuation);
    return a <= 1.0f ? 1.0f : 1.0f / a; /* combiner values stop at 1 */
}

static void add_stage(bump_plan *p, bump_op op, float r, float g, float b, float a) {
    bump_stage *s = &p->stage[p->count++];
    s->op = op;
    s->c[0] = dgi_clamp01(r);
    s->c[1] = dgi_clamp01(g);
    s->c[2] = dgi_clamp01(b);
    s->c[3] = dgi_clamp01(a);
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
    float d[3] = {dgi_clamp01(l->color.x * m->diffuse.x), dgi_clamp01(l->color.y * m->diffuse.y),
                  dgi_clamp01(l->color.z * m->diffuse.z)};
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
    /* what is added to Ld*Kd*N.L before the attenuation stage (att_in_alpha)
     * or as the last lighting stage (emission included, attenuated once) */
    float amb[3];
    if (p->att_in_alpha) {
        for (int c = 0; c < 3; ++c) amb[c] = k * a[c];
    } else {
        float att = 1.0f;
        if (point && has_a) { /* one attenuation for the ambient term: at the mesh's centre */
            dg_vec3 c = dg_vec3_scale(dg_vec3_add(st->mesh->bounds_min, st->mesh->bounds_max), 0.5f);
            att = attenuation(l, dg_vec3_length(dg_vec3_sub(l->position, dg_mat4_transform_point(st->model, c))));
        }
        for (int c = 0; c < 3; ++c) amb[c] = dgi_clamp01(e[c] + att * a[c]);
    }
    bool has_amb = amb[0] > 0 || amb[1] > 0 || amb[2] > 0;
    add_stage(p, BUMP_DOT3, 0, 0, 0, m->diffuse.w);
    float mad[3] = {k * d[0] + amb[0], k * d[1] + amb[1], k * d[2] + amb[2]};
    if (grey) { /* the diffuse colour scales the light vector */
        p->vec_scale = k * d[0];
        if (has_amb) add_stage(p, BUMP_ADD_CONST, amb[0], amb[1], amb[2], 0);
    } else if (has_amb && mad[0] <= 1.0f && mad[1] <= 1.0f && mad[2] <= 1.0f) {
        /* D*s + A in one stage: INTERPOLATE(D + A, A, s) = (D + A) s + A (1 - s) */
        p->vec_scale = 1.0f;
        add_stage(p, BUMP_MAD, mad[0], mad[1], mad[2], 0);
        for (int c = 0; c < 3; ++c) p->stage[p->count - 1].t[c] = (uint8_t)(255.0f * amb[c] + 0.5f);
        p->stage[p->count - 1].t[3] = 255;
    } else {
        p->vec_scale = k;
        add_stage(p, BUMP_MUL_CONST, d[0], d[1], d[2], 1);
        if (has_amb) add_stage(p, BUMP_ADD_CONST, amb[0], amb[1], amb[2], 0);
    }
    if (p->att_in_alpha) {
        add_stage(p, BUMP_MUL_ALPHA, 0, 0, 0, m->diffuse.w);
        p->stage[p->count - 1].scale = 2;
        if (has_e) add_stage(p, BUMP_ADD_CONST, e[0], e[1], e[2], 0);
    }
    if (p->base) add_stage(p, BUMP_MUL_TEX, 0, 0, 0, 0);
}

extern const dgi_fixed_feature dgi_fixed_feature_bump;
static int available_units(dg_context *ctx, const dgi_draw_state *st) {
    int units = ctx->caps.max_texture_units;
    if (dgi_bump_unit_limit > 0 && dgi_bump_unit_limit < units) units = dgi_bump_unit_limit;
    return units - dgi_fixed_units_after(ctx, st, &dgi_fixed_feature_bump); /* what the effects after us claim */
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
    dg_result r = dgi_bump_check(ctx, st);
    if (r != DG_OK) return r;
    if (!st->lit) return DG_OK;
    if (!ctx->caps.texture_combine || !ctx->caps.texture_dot3)
        return dgi_fail(DG_ERR_UNSUPPORTED, "dg_draw: bump mapping on ES 1.1 needs the GL_DOT3_RGB texture combiner");
    bump_plan p;
    return plan_fixed(ctx, st, &p);
}

/* v in -1..1 to 0..255, rounded (c = 127.5 + 127.5 v, as DOT3 decodes) */
static uint8_t to_byte(float v) {
    float c = 128.0f + 127.5f * v; /* +0.5 for rounding by truncation */
    return (uint8_t)(c < 0.0f ? 0.0f : c > 255.0f ? 255.0f : c);
}

static float inv_len3(float x, float y, float z) {
    float l2 = x * x + y * y + z * z;
    return l2 > 0.0f ? 1.0f / sqrtf(l2) : 0.0f;
}

/* Per vertex: the world-space tangent frame and the vector to the light in
 * it, encoded as a colour (and the attenuation as alpha where planned).
 * Plain scalar code: this runs for every vertex of every bump-mapped draw. */
static void light_vectors(const dgi_draw_state *st, const bump_plan *p, uint8_t *rgba) {
    const dg_mesh_data *md = &st->mesh->data;
    const dg_light *l = &st->render->light;
    const float *m = st->model.m, *nm = st->normal_matrix.m;
    const bool point = l->type == DG_LIGHT_POINT;
    const dg_vec3 dir = dgi_light_direction_to_light(l);
    const float hand = dgi_bump_handedness(&st->model);
    const float lpx = l->position.x, lpy = l->position.y, lpz = l->position.z;
    for (uint32_t i = 0; i < md->vertex_count; ++i) {
        const dg_vertex *v = &md->vertices[i];
        const float *on = v->normal, *ot = v->tangent, *op = v->position;
        float nx = nm[0] * on[0] + nm[3] * on[1] + nm[6] * on[2];
        float ny = nm[1] * on[0] + nm[4] * on[1] + nm[7] * on[2];
        float nz = nm[2] * on[0] + nm[5] * on[1] + nm[8] * on[2];
        float k = inv_len3(nx, ny, nz);
        nx *= k, ny *= k, nz *= k;
        /* tangents follow the surface: model matrix, then Gram-Schmidt */
        float ux = m[0] * ot[0] + m[4] * ot[1] + m[8] * ot[2];
        float uy = m[1] * ot[0] + m[5] * ot[1] + m[9] * ot[2];
        float uz = m[2] * ot[0] + m[6] * ot[1] + m[10] * ot[2];
        float u2 = ux * ux + uy * uy + uz * uz, nu = nx * ux + ny * uy + nz * uz;
        float tx = ux - nx * nu, ty = uy - ny * nu, tz = uz - nz * nu;
        if (tx * tx + ty * ty + tz * tz <= 1e-6f * u2) { /* cross(axis, n), as compute_tangents */
            if (fabsf(nx) < 0.9f) tx = 0.0f, ty = -nz, tz = ny;
            else tx = nz, ty = 0.0f, tz = -nx;
        }
        k = inv_len3(tx, ty, tz);
        tx *= k, ty *= k, tz *= k;
        float w = ot[3] < 0.0f ? -hand : hand;
        float bx = w * (ny * tz - nz * ty), by = w * (nz * tx - nx * tz), bz = w * (nx * ty - ny * tx);
        float lx = dir.x, ly = dir.y, lz = dir.z, att = 1.0f;
        if (point) {
            lx = lpx - (m[0] * op[0] + m[4] * op[1] + m[8] * op[2] + m[12]);
            ly = lpy - (m[1] * op[0] + m[5] * op[1] + m[9] * op[2] + m[13]);
            lz = lpz - (m[2] * op[0] + m[6] * op[1] + m[10] * op[2] + m[14]);
            float dist = sqrtf(lx * lx + ly * ly + lz * lz);
            if (dist > 1e-12f) {
                lx /= dist, ly /= dist, lz /= dist;
            } else {
                lx = nx, ly = ny, lz = nz;
            }
            att = attenuation(l, dist);
        }
        float s = p->vec_scale * (p->att_in_vector ? att : 1.0f);
        uint8_t *c = rgba + 4 * (size_t)i;
        c[0] = to_byte(s * (tx * lx + ty * ly + tz * lz));
        c[1] = to_byte(s * (bx * lx + by * ly + bz * lz));
        c[2] = to_byte(s * (nx * lx + ny * ly + nz * lz));
        c[3] = p->att_in_alpha ? to_byte(2.0f * att - 1.0f) : 255;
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

/* The cached 1x1 texture of colour rgba (created or rewritten as needed). */
static GLuint mad_texture(dg_bumpmap *b, const uint8_t rgba[4]) {
    for (int i = 0; i < 4; ++i)
        if (b->mad_tex[i] && !memcmp(b->mad_rgba[i], rgba, 4)) return b->mad_tex[i];
    int i = b->mad_next;
    b->mad_next = (b->mad_next + 1) % 4;
    if (!b->mad_tex[i]) {
        glGenTextures(1, &b->mad_tex[i]);
        glBindTexture(GL_TEXTURE_2D, b->mad_tex[i]);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, 1, 1, 0, GL_RGBA, GL_UNSIGNED_BYTE, rgba);
    } else {
        glBindTexture(GL_TEXTURE_2D, b->mad_tex[i]);
        glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, 1, 1, GL_RGBA, GL_UNSIGNED_BYTE, rgba);
    }
    memcpy(b->mad_rgba[i], rgba, 4);
    return b->mad_tex[i];
}

static void setup_stage(const dgi_draw_state *st, const bump_plan *p, int unit, GLuint mad_name) {
    const bump_stage *s = &p->stage[unit];
    const dg_mesh *mesh = st->mesh;
    glActiveTexture(GL_TEXTURE0 + (GLenum)unit);
    glEnable(GL_TEXTURE_2D);
    const dg_bumpmap *bump = st->desc->bump;
    glBindTexture(GL_TEXTURE_2D, s->op == BUMP_MUL_TEX ? p->base->name
                                 : s->op == BUMP_DOT3  ? bump->normal_map->name
                                 : s->op == BUMP_MAD   ? mad_name
                                                       : bump->unit_tex);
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
    case BUMP_MAD:
        env_sources(GL_INTERPOLATE, GL_CONSTANT, GL_SRC_COLOR, GL_TEXTURE, GL_SRC_COLOR, GL_REPLACE, GL_PREVIOUS, GL_PREVIOUS,
                    s->scale);
        glTexEnvi(GL_TEXTURE_ENV, GL_SRC2_RGB, GL_PREVIOUS);
        glTexEnvi(GL_TEXTURE_ENV, GL_OPERAND2_RGB, GL_SRC_COLOR);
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
    /* the context's scratch: no allocation per draw */
    uint8_t *rgba = dgi_context_scratch(ctx, DGI_SLOT_BUMP_FIXED, (size_t)n * 4);
    if (!rgba) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_draw: out of memory for %u bump-map light vectors", n);
    light_vectors(st, &p, rgba);
    glBindBuffer(GL_ARRAY_BUFFER, bump->color_vbo);
    glBufferData(GL_ARRAY_BUFFER, (GLsizeiptr)n * 4, rgba, GL_DYNAMIC_DRAW); /* ES 1.1 has no STREAM_DRAW */
    glEnableClientState(GL_COLOR_ARRAY);
    glColorPointer(4, GL_UNSIGNED_BYTE, 0, (const void *)0);
    glBindBuffer(GL_ARRAY_BUFFER, st->mesh->vbo);
    glDisable(GL_LIGHTING);
    /* first, as updating them binds textures on the active unit; the bump
     * map's texture cache is mutable state of an object the caller created
     * non-const */
    GLuint mad[BUMP_MAX_STAGES] = {0};
    for (int u = 0; u < p.count; ++u)
        if (p.stage[u].op == BUMP_MAD) mad[u] = mad_texture((dg_bumpmap *)bump, p.stage[u].t);
    for (int u = 0; u < p.count; ++u) setup_stage(st, &p, u, mad[u]);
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
        glTexEnvi(GL_TEXTURE_ENV, GL_SRC2_RGB, GL_CONSTANT);
        glTexEnvi(GL_TEXTURE_ENV, GL_OPERAND2_RGB, GL_SRC_ALPHA);
        glTexEnvfv(GL_TEXTURE_ENV, GL_TEXTURE_ENV_COLOR, zero);
        glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
    }
    glActiveTexture(GL_TEXTURE0);
    glDisableClientState(GL_COLOR_ARRAY);
    glColor4f(1, 1, 1, 1);
}

const dgi_fixed_feature dgi_fixed_feature_bump = {
    .name = "bump",
    .enabled = dgi_bump_enabled,
    .check = bump_fixed_check,
    .prepare = bump_prepare,
    .end = bump_end,
};
