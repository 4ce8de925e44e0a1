/* Planar shadows on the ES 1.1 fixed pipeline: flat colour through
 * glColor, client vertex arrays, glFog. Built only with the fixed backend. */
#include "effects/shadow/shadow_internal.h"
#include "fixed/fixed_backend.h"

static dg_result fixed_begin(flat_pass *fp, const dg_fog *fog) {
    (void)fog; /* glFog goes on per receiver (fixed_receiver_begin) */
    glMatrixMode(GL_PROJECTION);
    glLoadMatrixf(fp->proj.m);
    glDisable(GL_LIGHTING);
    glDisable(GL_FOG);
    glActiveTexture(GL_TEXTURE0);
    glClientActiveTexture(GL_TEXTURE0);
    glDisable(GL_TEXTURE_2D);
    glDisableClientState(GL_NORMAL_ARRAY);
    glDisableClientState(GL_COLOR_ARRAY);
    glDisableClientState(GL_TEXTURE_COORD_ARRAY);
    glEnableClientState(GL_VERTEX_ARRAY);
    return DG_OK;
}

static void fixed_color(flat_pass *fp, float r, float g, float b, float a) {
    (void)fp;
    glColor4f(r, g, b, a);
}

static void fixed_draw_mesh(flat_pass *fp, const dg_mesh *mesh, dg_mat4 world) {
    dg_mat4 mv = dg_mat4_mul(fp->view, world);
    glMatrixMode(GL_MODELVIEW);
    glLoadMatrixf(mv.m);
    glVertexPointer(3, GL_FLOAT, DGI_VERTEX_STRIDE, DGI_OFFSET_POSITION);
    dgi_draw_elements(fp->ctx, GL_TRIANGLES, mesh->index_count, mesh->index_type, 0);
}

static void fixed_draw_rect(flat_pass *fp, const float xyz[12]) {
    glMatrixMode(GL_MODELVIEW);
    glLoadMatrixf(fp->view.m);
    glVertexPointer(3, GL_FLOAT, 0, xyz);
    glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
}

/* glFog uses the eye-space z of each vertex without dividing by its w,
 * so it is only right where the shadow matrix keeps w constant: for
 * directional lights, whose matrix shadow_matrix_from scales to w = 1. */
static void fixed_receiver_begin(flat_pass *fp, const dg_fog *fog, bool directional) {
    (void)fp;
    if (fog && directional) dgi_fixed_fog_apply(fog);
}

static void fixed_receiver_end(flat_pass *fp) {
    (void)fp;
    glDisable(GL_FOG);
}

static void fixed_end(flat_pass *fp) {
    (void)fp;
    glDisableClientState(GL_VERTEX_ARRAY);
    glColor4f(1, 1, 1, 1);
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
}

const dgi_planar_shadow_ops dgi_planar_shadow_fixed_ops = {
    .begin = fixed_begin,
    .color = fixed_color,
    .draw_mesh = fixed_draw_mesh,
    .draw_rect = fixed_draw_rect,
    .receiver_begin = fixed_receiver_begin,
    .receiver_end = fixed_receiver_end,
    .end = fixed_end,
};
