/* ES 1.1 fixed-function drawing: per-vertex (Gouraud) Blinn-Phong lighting
 * with GL_LIGHT0, base texture modulated on unit 0, effects on further units. */
#include "fixed/fixed_backend.h"

#include <string.h>

extern const dgi_fixed_feature dgi_fixed_feature_bump;
extern const dgi_fixed_feature dgi_fixed_feature_envmap;
extern const dgi_fixed_feature dgi_fixed_feature_projector;
extern const dgi_fixed_feature dgi_fixed_feature_fog;

const dgi_fixed_feature *const dgi_fixed_features[] = {
    &dgi_fixed_feature_bump, &dgi_fixed_feature_envmap, &dgi_fixed_feature_projector, &dgi_fixed_feature_fog,
};
const int dgi_fixed_feature_count = (int)(sizeof dgi_fixed_features / sizeof dgi_fixed_features[0]);

void dgi_fixed_backend_destroy(dg_context *ctx) {
    dgi_free(ctx->fixed);
    ctx->fixed = NULL;
}

void dgi_fixed_unit_disable(int unit) {
    glActiveTexture(GL_TEXTURE0 + (GLenum)unit);
    glClientActiveTexture(GL_TEXTURE0 + (GLenum)unit);
    glDisable(GL_TEXTURE_2D);
    glDisable(GL_TEXTURE_CUBE_MAP_OES);
    glDisable(GL_TEXTURE_GEN_STR_OES);
    glDisableClientState(GL_TEXTURE_COORD_ARRAY);
    glMatrixMode(GL_TEXTURE);
    glLoadIdentity();
    glMatrixMode(GL_MODELVIEW);
    glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
    glActiveTexture(GL_TEXTURE0);
    glClientActiveTexture(GL_TEXTURE0);
}

void dgi_fixed_texture_matrix(int unit, const dg_mat4 *m) {
    glActiveTexture(GL_TEXTURE0 + (GLenum)unit);
    glMatrixMode(GL_TEXTURE);
    glLoadMatrixf(m->m);
    glMatrixMode(GL_MODELVIEW);
    glActiveTexture(GL_TEXTURE0);
}

static void set_light(const dgi_draw_state *st) {
    const dg_light *l = &st->render->light;
    /* The light is specified in world space: load the view matrix so GL
     * stores its position in eye space, as the shader backend sees it. */
    glMatrixMode(GL_MODELVIEW);
    glLoadMatrixf(st->view.m);
    float pos[4];
    if (l->type == DG_LIGHT_POINT) {
        pos[0] = l->position.x; pos[1] = l->position.y; pos[2] = l->position.z; pos[3] = 1.0f;
    } else {
        dg_vec3 d = dgi_light_direction_to_light(l);
        pos[0] = d.x; pos[1] = d.y; pos[2] = d.z; pos[3] = 0.0f;
    }
    const float zero[4] = {0, 0, 0, 1};
    float amb[4] = {l->ambient.x, l->ambient.y, l->ambient.z, 1};
    float col[4] = {l->color.x, l->color.y, l->color.z, 1};
    glLightModelfv(GL_LIGHT_MODEL_AMBIENT, zero);
    glLightfv(GL_LIGHT0, GL_POSITION, pos);
    glLightfv(GL_LIGHT0, GL_AMBIENT, amb);
    glLightfv(GL_LIGHT0, GL_DIFFUSE, col);
    glLightfv(GL_LIGHT0, GL_SPECULAR, col);
    glLightf(GL_LIGHT0, GL_CONSTANT_ATTENUATION, l->type == DG_LIGHT_POINT ? l->constant_attenuation : 1.0f);
    glLightf(GL_LIGHT0, GL_LINEAR_ATTENUATION, l->type == DG_LIGHT_POINT ? l->linear_attenuation : 0.0f);
    glLightf(GL_LIGHT0, GL_QUADRATIC_ATTENUATION, l->type == DG_LIGHT_POINT ? l->quadratic_attenuation : 0.0f);
    glEnable(GL_LIGHT0);
    glEnable(GL_LIGHTING);
}

static void set_material(const dg_material *m, bool lit) {
    if (lit) {
        const float kd[4] = {m->diffuse.x, m->diffuse.y, m->diffuse.z, m->diffuse.w};
        const float ks[4] = {m->specular.x, m->specular.y, m->specular.z, 1};
        const float ke[4] = {m->emission.x, m->emission.y, m->emission.z, 1};
        glMaterialfv(GL_FRONT_AND_BACK, GL_AMBIENT, kd);
        glMaterialfv(GL_FRONT_AND_BACK, GL_DIFFUSE, kd);
        glMaterialfv(GL_FRONT_AND_BACK, GL_SPECULAR, ks);
        glMaterialfv(GL_FRONT_AND_BACK, GL_EMISSION, ke);
        glMaterialf(GL_FRONT_AND_BACK, GL_SHININESS, m->shininess);
    } else {
        float r = m->diffuse.x + m->emission.x, g = m->diffuse.y + m->emission.y, b = m->diffuse.z + m->emission.z;
        glColor4f(r > 1 ? 1 : r, g > 1 ? 1 : g, b > 1 ? 1 : b, m->diffuse.w);
    }
}

int dgi_fixed_units_after(dg_context *ctx, const dgi_draw_state *st, const dgi_fixed_feature *self) {
    int n = 0;
    bool after = false;
    for (int i = 0; i < dgi_fixed_feature_count; ++i) {
        const dgi_fixed_feature *f = dgi_fixed_features[i];
        if (after && f->units && f->enabled && f->enabled(ctx, st)) n += f->units(ctx, st);
        if (f == self) after = true;
    }
    return n;
}

/* The mesh's buffers as client arrays: positions, normals, uvs on unit 0. */
static void bind_mesh_arrays(const dg_mesh *mesh) {
    glBindBuffer(GL_ARRAY_BUFFER, mesh->vbo);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, mesh->ibo);
    glEnableClientState(GL_VERTEX_ARRAY);
    glVertexPointer(3, GL_FLOAT, DGI_VERTEX_STRIDE, DGI_OFFSET_POSITION);
    glEnableClientState(GL_NORMAL_ARRAY);
    glNormalPointer(GL_FLOAT, DGI_VERTEX_STRIDE, DGI_OFFSET_NORMAL);
    glClientActiveTexture(GL_TEXTURE0);
    glEnableClientState(GL_TEXTURE_COORD_ARRAY);
    glTexCoordPointer(2, GL_FLOAT, DGI_VERTEX_STRIDE, DGI_OFFSET_UV);
}

/* The material's base texture modulating the lit colour on unit (or no
 * texture there). */
static void bind_base_texture(const dg_material *m, int unit) {
    glActiveTexture(GL_TEXTURE0 + (GLenum)unit);
    if (m->texture) {
        glEnable(GL_TEXTURE_2D);
        glBindTexture(GL_TEXTURE_2D, m->texture->name);
        glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
    } else {
        glDisable(GL_TEXTURE_2D);
    }
    glActiveTexture(GL_TEXTURE0);
}

dg_result dgi_fixed_draw(dg_context *ctx, const dgi_draw_state *st) {
    const dg_draw_desc *d = st->desc;
    bool enabled[8] = {false};
    for (int i = 0; i < dgi_fixed_feature_count; ++i) {
        const dgi_fixed_feature *f = dgi_fixed_features[i];
        enabled[i] = f->enabled && f->enabled(ctx, st);
        if (enabled[i] && f->check) {
            dg_result r = f->check(ctx, st);
            if (r != DG_OK) return r;
        }
    }
    const dg_mesh *mesh = st->mesh;
    bind_mesh_arrays(mesh);

    glMatrixMode(GL_PROJECTION);
    glLoadMatrixf(st->proj.m);
    dgi_fixed_pass fd;
    memset(&fd, 0, sizeof fd);
    dg_result r = DG_OK;
    for (int i = 0; i < dgi_fixed_feature_count && r == DG_OK; ++i)
        if (enabled[i] && dgi_fixed_features[i]->prepare) r = dgi_fixed_features[i]->prepare(ctx, st, &fd);

    if (r == DG_OK && !fd.lighting_done) {
        if (st->lit) set_light(st);
        else glDisable(GL_LIGHTING);
        set_material(&st->material, st->lit);
    }
    glMatrixMode(GL_MODELVIEW);
    glLoadMatrixf(st->model_view.m);
    glEnable(GL_NORMALIZE); /* models may be scaled */
    if (r == DG_OK && !fd.base_texture_done) bind_base_texture(&st->material, fd.next_unit++);
    for (int i = 0; i < dgi_fixed_feature_count && r == DG_OK; ++i)
        if (enabled[i] && dgi_fixed_features[i]->begin) r = dgi_fixed_features[i]->begin(ctx, st, &fd);

    if (r == DG_OK) {
        if (d->no_depth_test) glDisable(GL_DEPTH_TEST);
        else glEnable(GL_DEPTH_TEST);
        glDepthMask(d->no_depth_write ? GL_FALSE : GL_TRUE);
        if (d->cull_back) glEnable(GL_CULL_FACE);
        else glDisable(GL_CULL_FACE);
        dgi_apply_blend(d->blend);
        dgi_draw_elements(ctx, GL_TRIANGLES, mesh->index_count, mesh->index_type, 0);
    }
    for (int i = dgi_fixed_feature_count - 1; i >= 0; --i)
        if (enabled[i] && dgi_fixed_features[i]->end) dgi_fixed_features[i]->end(ctx, st, &fd);

    int units = fd.next_unit > 0 ? fd.next_unit : 1;
    for (int u = 0; u < units && u < ctx->caps.max_texture_units; ++u) dgi_fixed_unit_disable(u);
    glBindTexture(GL_TEXTURE_2D, 0);
    glDisable(GL_LIGHTING);
    glDisable(GL_BLEND);
    glDisable(GL_CULL_FACE);
    glDepthMask(GL_TRUE);
    glEnable(GL_DEPTH_TEST);
    glDisableClientState(GL_VERTEX_ARRAY);
    glDisableClientState(GL_NORMAL_ARRAY);
    glDisableClientState(GL_COLOR_ARRAY);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);
    if (r != DG_OK) return r;
    return dgi_gl_check(ctx, "dg_draw");
}

dg_result dgi_fixed_draw_texture_rect(dg_context *ctx, const dg_texture *tex, const float rect[4], const float rgba[4],
                                      dg_blend blend) {
    const float v[8] = {rect[0], rect[1], rect[2], rect[1], rect[0], rect[3], rect[2], rect[3]};
    const float uv[8] = {0, 0, 1, 0, 0, 1, 1, 1};
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
    glDisable(GL_LIGHTING);
    glDisable(GL_DEPTH_TEST);
    glDepthMask(GL_FALSE);
    dgi_apply_blend(blend);
    glActiveTexture(GL_TEXTURE0);
    glClientActiveTexture(GL_TEXTURE0);
    glEnable(GL_TEXTURE_2D);
    glBindTexture(GL_TEXTURE_2D, tex->name);
    glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
    glColor4f(rgba[0], rgba[1], rgba[2], rgba[3]);
    dgi_fixed_draw_strip4(2, v, 2, uv);
    glDisable(GL_TEXTURE_2D);
    glBindTexture(GL_TEXTURE_2D, 0);
    glColor4f(1, 1, 1, 1);
    glDisable(GL_BLEND);
    glDepthMask(GL_TRUE);
    glEnable(GL_DEPTH_TEST);
    return dgi_gl_check(ctx, "dg_draw_texture_rect");
}

void dgi_fixed_draw_strip4(int pos_size, const float *pos, int uv_size, const float *uv) {
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    glEnableClientState(GL_VERTEX_ARRAY);
    glEnableClientState(GL_TEXTURE_COORD_ARRAY);
    glVertexPointer(pos_size, GL_FLOAT, 0, pos);
    glTexCoordPointer(uv_size, GL_FLOAT, 0, uv);
    glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
    glDisableClientState(GL_VERTEX_ARRAY);
    glDisableClientState(GL_TEXTURE_COORD_ARRAY);
}

void dgi_fixed_fog_apply(const dg_fog *f) {
    const float col[4] = {f->color.x, f->color.y, f->color.z, 1.0f};
    static const GLint modes[3] = {GL_LINEAR, GL_EXP, GL_EXP2};
    glFogf(GL_FOG_MODE, (GLfloat)modes[f->mode]);
    glFogfv(GL_FOG_COLOR, col);
    glFogf(GL_FOG_START, f->start);
    glFogf(GL_FOG_END, f->end);
    glFogf(GL_FOG_DENSITY, f->density);
    glHint(GL_FOG_HINT, GL_NICEST); /* per-pixel where the implementation can */
    glEnable(GL_FOG);
}
