/* Environment mapping on the ES 1.1 fixed pipeline: cube-map reflection
 * texgen or per-vertex sphere-map coordinates through the combiner, and the
 * sky background as a textured quad. Built only with the fixed backend. */
#include "effects/envmap/envmap_internal.h"
#include "fixed/fixed_backend.h"

#include <math.h>
#include <string.h>

/* World-space view ray through NDC (x, y): from the unprojected near point
 * to the far point (right for perspective and orthographic cameras). */
static dg_vec3 view_ray(const dg_mat4 *inv, float x, float y) {
    dg_vec4 a = dg_mat4_mul_vec4(*inv, dg_v4(x, y, -1, 1)), b = dg_mat4_mul_vec4(*inv, dg_v4(x, y, 1, 1));
    dg_vec3 pa = dg_v3(a.x / a.w, a.y / a.w, a.z / a.w), pb = dg_v3(b.x / b.w, b.y / b.w, b.z / b.w);
    return dg_vec3_sub(pb, pa);
}

static dg_result sky_fixed(dg_context *ctx, const dg_envmap *env, const dg_mat4 *inv) {
    /* Corner rays interpolated across the screen are exact (the ray is
     * linear in NDC); the cube lookup needs no normalisation. */
    const float pos[12] = {-1, -1, 1, 1, -1, 1, -1, 1, 1, 1, 1, 1};
    float dirs[12];
    for (int i = 0; i < 4; ++i) {
        dg_vec3 d = view_ray(inv, pos[i * 3], pos[i * 3 + 1]);
        dirs[i * 3] = d.x;
        dirs[i * 3 + 1] = d.y;
        dirs[i * 3 + 2] = d.z;
    }
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
    glDisable(GL_LIGHTING);
    glDisable(GL_BLEND);
    glDisable(GL_CULL_FACE);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LEQUAL);
    glDepthMask(GL_FALSE);
    glActiveTexture(GL_TEXTURE0);
    glClientActiveTexture(GL_TEXTURE0);
    glDisable(GL_TEXTURE_2D);
    glEnable(GL_TEXTURE_CUBE_MAP_OES);
    glBindTexture(GL_TEXTURE_CUBE_MAP_OES, env->tex->name);
    glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_REPLACE);
    glColor4f(1, 1, 1, 1);
    dgi_fixed_draw_strip4(3, pos, 3, dirs);
    glDisable(GL_TEXTURE_CUBE_MAP_OES);
    glBindTexture(GL_TEXTURE_CUBE_MAP_OES, 0);
    glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    return dgi_gl_check(ctx, "dg_envmap_draw_background");
}

static PFNGLTEXGENIOESPROC texgeni(void) {
    static PFNGLTEXGENIOESPROC fn;
    if (!fn) fn = (PFNGLTEXGENIOESPROC)eglGetProcAddress("glTexGeniOES");
    return fn;
}

/* Rebuild the fallback sphere map from the lat-long image for the current
 * view rotation: texel (s, t) is the mirror ball's reflection
 * r_e = (2 n_z x, 2 n_z y, 2 n_z^2 - 1) with (x, y) = (2s-1, 2t-1),
 * n_z = sqrt(1 - x^2 - y^2), looked up in world space R^T r_e. */
static dg_result fallback_sphere_update(const dg_envmap *env, const dg_mat3 *rot) {
    envmap_scratch *sc = env->scratch;
    if (sc->sphere_valid && !memcmp(sc->sphere_rot, rot->m, sizeof sc->sphere_rot)) return DG_OK;
    const int n = ENV_FALLBACK_SPHERE_SIZE;
    const dg_image *img = &env->latlong;
    float px[4];
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            float x = 2.0f * ((float)i + 0.5f) / (float)n - 1.0f, y = 2.0f * ((float)j + 0.5f) / (float)n - 1.0f;
            float rr = x * x + y * y;
            if (rr > 1.0f) { /* outside the ball: repeat the rim */
                float k = 1.0f / sqrtf(rr);
                x *= k;
                y *= k;
                rr = 1.0f;
            }
            float nz = sqrtf(fmaxf(0.0f, 1.0f - rr));
            dg_vec3 re = dg_v3(2 * nz * x, 2 * nz * y, 2 * nz * nz - 1);
            /* world = R^T re; R columns are the world axes' images */
            dg_vec3 rw = dg_v3(rot->m[0] * re.x + rot->m[1] * re.y + rot->m[2] * re.z,
                               rot->m[3] * re.x + rot->m[4] * re.y + rot->m[5] * re.z,
                               rot->m[6] * re.x + rot->m[7] * re.y + rot->m[8] * re.z);
            dgi_envmap_latlong_sample_dir(img, rw, px);
            uint8_t *d = sc->sphere_rgba + ((size_t)j * (size_t)n + (size_t)i) * 4; /* GL rows: t = 0 first */
            for (int q = 0; q < 3; ++q) d[q] = (uint8_t)dgi_clampf(px[img->channels == 1 ? 0 : q] + 0.5f, 0, 255);
            d[3] = img->channels == 4 ? (uint8_t)dgi_clampf(px[3] + 0.5f, 0, 255) : 255;
        }
    dg_result r = dg_texture_update(env->tex, 0, sc->sphere_rgba);
    if (r != DG_OK) return r;
    memcpy(sc->sphere_rot, rot->m, sizeof sc->sphere_rot);
    sc->sphere_valid = true;
    return DG_OK;
}

/* Per-vertex eye-space sphere-map coordinates (dgTexGen). */
static dg_result sphere_coords(const dg_envmap *env, const dgi_draw_state *st, const float **out) {
    const dg_mesh_data *md = &st->mesh->data;
    envmap_scratch *sc = env->scratch;
    size_t need = (size_t)md->vertex_count * 2;
    if (need > sc->coords_cap) {
        float *c = dgi_realloc(sc->coords, sc->coords_cap * sizeof *c, need * sizeof *c);
        if (!c) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_draw: envmap coordinates: out of memory");
        sc->coords = c;
        sc->coords_cap = need;
    }
    const dg_mat4 *mv = &st->model_view;
    dg_mat3 nrm = st->normal_matrix;
    dg_mat3 rot = dgi_envmap_view_rotation(&st->view);
    for (uint32_t i = 0; i < md->vertex_count; ++i) {
        const dg_vertex *v = &md->vertices[i];
        dg_vec3 pe = dg_mat4_transform_point(*mv, dg_v3(v->position[0], v->position[1], v->position[2]));
        dg_vec3 nw = dg_mat3_mul_vec3(nrm, dg_v3(v->normal[0], v->normal[1], v->normal[2]));
        dg_vec3 ne = dg_vec3_normalize(dg_mat3_mul_vec3(rot, nw));
        dg_vec3 e = dg_vec3_normalize(pe);
        dg_vec3 r = dg_vec3_sub(e, dg_vec3_scale(ne, 2.0f * dg_vec3_dot(ne, e)));
        dg_envmap_sphere_coords(r, &sc->coords[i * 2], &sc->coords[i * 2 + 1]);
    }
    *out = sc->coords;
    return DG_OK;
}

static dg_result env_fixed_check(dg_context *ctx, const dgi_draw_state *st) {
    dg_result r = dgi_envmap_check(ctx, st);
    if (r != DG_OK) return r;
    const dg_envmap *env = st->desc->envmap;
    if (env->sample == SAMPLE_CUBE && !(ctx->caps.cube_map_texgen && texgeni()))
        return dgi_fail(DG_ERR_UNSUPPORTED, "dg_draw: cube envmaps need GL_OES_texture_cube_map reflection texgen");
    return DG_OK;
}

static dg_result env_fixed_begin(dg_context *ctx, const dgi_draw_state *st, dgi_fixed_pass *fd) {
    const dg_envmap *env = st->desc->envmap;
    int unit = fd->next_unit;
    if (unit >= ctx->caps.max_texture_units)
        return dgi_fail(DG_ERR_UNSUPPORTED, "dg_draw: no texture unit left for the envmap (%d in use)", unit);
    fd->next_unit++;
    GLenum tu = GL_TEXTURE0 + (GLenum)unit;
    if (env->sample == SAMPLE_CUBE) {
        glActiveTexture(tu);
        glDisable(GL_TEXTURE_2D);
        glEnable(GL_TEXTURE_CUBE_MAP_OES);
        glBindTexture(GL_TEXTURE_CUBE_MAP_OES, env->tex->name);
        texgeni()(GL_TEXTURE_GEN_STR_OES, GL_TEXTURE_GEN_MODE_OES, GL_REFLECTION_MAP_OES);
        glEnable(GL_TEXTURE_GEN_STR_OES);
        /* The texgen reflection is in eye space: the inverse view rotation
         * turns it into the world-space direction the map is indexed by. */
        dg_mat4 rot = st->view, inv;
        rot.m[12] = rot.m[13] = rot.m[14] = 0.0f;
        if (!dg_mat4_inverse(rot, &inv)) inv = dg_mat4_identity();
        dgi_fixed_texture_matrix(unit, &inv);
    } else {
        if (env->latlong.pixels) {
            dg_mat3 rot = dgi_envmap_view_rotation(&st->view);
            dg_result r = fallback_sphere_update(env, &rot);
            if (r != DG_OK) return r;
        }
        const float *coords = NULL;
        dg_result r = sphere_coords(env, st, &coords);
        if (r != DG_OK) return r;
        glActiveTexture(tu);
        glDisable(GL_TEXTURE_CUBE_MAP_OES);
        glEnable(GL_TEXTURE_2D);
        glBindTexture(GL_TEXTURE_2D, env->tex->name);
        glClientActiveTexture(tu);
        glEnableClientState(GL_TEXTURE_COORD_ARRAY);
        glBindBuffer(GL_ARRAY_BUFFER, 0);
        glTexCoordPointer(2, GL_FLOAT, 0, coords);
        glBindBuffer(GL_ARRAY_BUFFER, st->mesh->vbo); /* later features read the mesh buffer */
        glClientActiveTexture(GL_TEXTURE0);
    }
    /* c = (1 - s) * previous + s * env: GL_INTERPOLATE with s in the
     * constant colour's alpha (8 bits on most implementations). */
    const float env_color[4] = {0, 0, 0, env->strength};
    glActiveTexture(tu);
    glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_COMBINE);
    glTexEnvi(GL_TEXTURE_ENV, GL_COMBINE_RGB, GL_INTERPOLATE);
    glTexEnvi(GL_TEXTURE_ENV, GL_SRC0_RGB, GL_TEXTURE);
    glTexEnvi(GL_TEXTURE_ENV, GL_OPERAND0_RGB, GL_SRC_COLOR);
    glTexEnvi(GL_TEXTURE_ENV, GL_SRC1_RGB, GL_PREVIOUS);
    glTexEnvi(GL_TEXTURE_ENV, GL_OPERAND1_RGB, GL_SRC_COLOR);
    glTexEnvi(GL_TEXTURE_ENV, GL_SRC2_RGB, GL_CONSTANT);
    glTexEnvi(GL_TEXTURE_ENV, GL_OPERAND2_RGB, GL_SRC_ALPHA);
    glTexEnvi(GL_TEXTURE_ENV, GL_COMBINE_ALPHA, GL_REPLACE);
    glTexEnvi(GL_TEXTURE_ENV, GL_SRC0_ALPHA, GL_PREVIOUS);
    glTexEnvi(GL_TEXTURE_ENV, GL_OPERAND0_ALPHA, GL_SRC_ALPHA);
    glTexEnvfv(GL_TEXTURE_ENV, GL_TEXTURE_ENV_COLOR, env_color);
    glActiveTexture(GL_TEXTURE0);
    return DG_OK;
}

static void env_fixed_end(dg_context *ctx, const dgi_draw_state *st, dgi_fixed_pass *fd) {
    (void)ctx;
    (void)st;
    (void)fd; /* the draw disables every claimed unit (texgen, matrix, env mode) */
}

static int env_fixed_units(dg_context *ctx, const dgi_draw_state *st) {
    (void)ctx;
    (void)st;
    return 1;
}

const dgi_fixed_feature dgi_fixed_feature_envmap = {
    .name = "envmap",
    .enabled = dgi_envmap_enabled,
    .check = env_fixed_check,
    .begin = env_fixed_begin,
    .end = env_fixed_end,
    .units = env_fixed_units,
};

const dgi_envmap_ops dgi_envmap_fixed_ops = {
    .draw_background = sky_fixed,
};
