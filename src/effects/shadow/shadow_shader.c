/* Planar shadows on the shader backend: the flat programs (plain and
 * fogged, one per context each) and the pass's shader ops. */
#include "effects/shadow/shadow_internal.h"
#include "shader/shader_backend.h"
#include "dgi_shaders.h"

/* Fog: the shadow colour is fogged like the receiver under it (the
 * flattened point lies on the receiver, so it has the receiver's fog
 * distance); blending c_fogged over fog(receiver) with alpha a gives
 * exactly fog(receiver*(1-a) + c*a). The eye position stays homogeneous
 * (the shadow matrix makes w != 1) and is divided per fragment. */
/* DG_FLAT_FOG: the fogged variant; without it no varying is interpolated
 * (the shadow of a detailed caster is mostly triangle setup). */

typedef struct flat_slot {
    dgi_program prog[2]; /* plain, fogged */
    bool ready[2];
} flat_slot;

static void flat_slot_destroy(dg_context *ctx, void *data) {
    (void)ctx;
    flat_slot *fs = data;
    for (int i = 0; i < 2; ++i)
        if (fs->ready[i]) dgi_program_destroy(&fs->prog[i]);
}

/* The flat programs, one per context each, made on first use. */
static dg_result flat_program(dg_context *ctx, bool fog, dgi_program **out) {
    flat_slot *fs = dgi_context_slot(ctx, DGI_SLOT_PLANAR_SHADOW, sizeof *fs, flat_slot_destroy);
    if (!fs) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_draw_planar_shadows: out of memory");
    const int k = fog ? 1 : 0;
    if (!fs->ready[k]) {
        dg_result r = dgi_program_build(ctx, "planar shadow", dgi_shader_planar_shadow_vert, dgi_shader_planar_shadow_frag, fog ? "#define DG_FLAT_FOG 1\n" : NULL,
                                        &fs->prog[k]);
        if (r != DG_OK) return r;
        fs->ready[k] = true;
    }
    *out = &fs->prog[k];
    return DG_OK;
}

static dg_result shader_begin(flat_pass *fp, const dg_fog *fog) {
    dg_context *ctx = fp->ctx;
    dg_result r = flat_program(ctx, fog != NULL, &fp->prog);
    if (r != DG_OK) return r;
    if (dgi_es3(ctx)) glBindVertexArray(0); /* client-side arrays for rectangles need the default VAO */
    dgi_program_use(fp->prog);
    dgi_set_mat4(fp->prog, "u_proj", &fp->proj);
    if (fog) {
        dgi_set_vec3(fp->prog, "u_fog_color", fog->color);
        float a = fog->mode == DG_FOG_LINEAR ? fog->start : fog->density;
        float b = fog->mode == DG_FOG_LINEAR ? fog->end : 0.0f;
        dgi_set_vec4(fp->prog, "u_fog", dg_v4((float)fog->mode, a, b, fog->distance == DG_FOG_DISTANCE_RADIAL ? 1.0f : 0.0f));
    }
    glEnableVertexAttribArray(DGI_ATTR_POSITION);
    return DG_OK;
}

static void shader_color(flat_pass *fp, float r, float g, float b, float a) {
    dgi_set_vec4(fp->prog, "u_color", dg_v4(r, g, b, a));
}

static void shader_draw_mesh(flat_pass *fp, const dg_mesh *mesh, dg_mat4 world) {
    dg_mat4 mv = dg_mat4_mul(fp->view, world);
    dgi_set_mat4(fp->prog, "u_model_view", &mv);
    glVertexAttribPointer(DGI_ATTR_POSITION, 3, GL_FLOAT, GL_FALSE, DGI_VERTEX_STRIDE, DGI_OFFSET_POSITION);
    dgi_draw_elements(fp->ctx, GL_TRIANGLES, mesh->index_count, mesh->index_type, 0);
}

static void shader_draw_rect(flat_pass *fp, const float xyz[12]) {
    dgi_set_mat4(fp->prog, "u_model_view", &fp->view);
    glVertexAttribPointer(DGI_ATTR_POSITION, 3, GL_FLOAT, GL_FALSE, 0, xyz);
    glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
}

/* The fogged program fogs every shadow per fragment: nothing per receiver. */
static void shader_receiver_begin(flat_pass *fp, const dg_fog *fog, bool directional) {
    (void)fp;
    (void)fog;
    (void)directional;
}

static void shader_receiver_end(flat_pass *fp) { (void)fp; }

static void shader_end(flat_pass *fp) {
    (void)fp;
    glDisableVertexAttribArray(DGI_ATTR_POSITION);
    glUseProgram(0);
}

const dgi_planar_shadow_ops dgi_planar_shadow_shader_ops = {
    .begin = shader_begin,
    .color = shader_color,
    .draw_mesh = shader_draw_mesh,
    .draw_rect = shader_draw_rect,
    .receiver_begin = shader_receiver_begin,
    .receiver_end = shader_receiver_end,
    .end = shader_end,
};
