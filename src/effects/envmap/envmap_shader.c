/* Environment mapping on the shader backend: the lit shader's envmap
 * feature and the sky background program. */
#include "effects/envmap/envmap_internal.h"
#include "shader/shader_backend.h"
#include "dgi_shaders.h"

static unsigned env_variant(dg_context *ctx, const dgi_draw_state *st) {
    (void)ctx;
    return (unsigned)st->desc->envmap->sample;
}

static void env_bind(dg_context *ctx, dgi_program *p, const dgi_draw_state *st, int *unit) {
    (void)ctx;
    const dg_envmap *env = st->desc->envmap;
    dgi_set_float(p, "u_env_strength", env->strength);
    if (env->sample == SAMPLE_CUBE) {
        dgi_set_texture(p, "u_env_cube", env->tex, (*unit)++);
    } else {
        dg_mat3 rot = dgi_envmap_view_rotation(&st->view);
        dgi_set_texture(p, "u_env_map", env->tex, (*unit)++);
        dgi_set_mat3(p, "u_env_view", &rot);
    }
}

const dgi_shader_feature dgi_shader_feature_envmap = {
    .name = "envmap",
    .variant_count = 3u,
    /* the lookups are shared with the sky program */
    .fs_decl = DGI_GLSL(dgi_shader_envmap_fs_decl_glsl, dgi_shader_envmap_lookup_glsl),
    .fs_color = DGI_GLSL(dgi_shader_envmap_fs_color_glsl),
    .enabled = dgi_envmap_enabled,
    .variant = env_variant,
    .check = dgi_envmap_check,
    .bind = env_bind,
};

/* The background programs (cube, lat-long), one per context. */
typedef struct sky_slot {
    dgi_program prog[2];
    bool ready[2];
} sky_slot;

static void sky_slot_destroy(dg_context *ctx, void *data) {
    (void)ctx;
    sky_slot *s = data;
    for (int i = 0; i < 2; ++i)
        if (s->ready[i]) dgi_program_destroy(&s->prog[i]);
}

static dg_result sky_shader(dg_context *ctx, const dg_envmap *env, const dg_mat4 *inv) {
    sky_slot *slot = dgi_context_slot(ctx, DGI_SLOT_SKY, sizeof *slot, sky_slot_destroy);
    if (!slot) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_envmap_draw_background: out of memory");
    const int v = env->sample == SAMPLE_CUBE ? 0 : 1;
    if (!slot->ready[v]) {
        const char *defines = v == 0 ? "#define DG_ENVMAP_VARIANT 0\n" : "#define DG_ENVMAP_VARIANT 1\n";
        dg_result r = dgi_program_build_parts(ctx, "envmap background", DGI_GLSL(dgi_shader_envmap_sky_vert),
                                              DGI_GLSL(dgi_shader_envmap_lookup_glsl, dgi_shader_envmap_sky_frag), defines,
                                              &slot->prog[v]);
        if (r != DG_OK) return r;
        slot->ready[v] = true;
    }
    dgi_program *p = &slot->prog[v];
    dgi_program_use(p);
    dgi_set_mat4(p, "u_inv_rot_proj", inv);
    dgi_set_texture(p, env->sample == SAMPLE_CUBE ? "u_env_cube" : "u_env_map", env->tex, 0);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LEQUAL);
    glDepthMask(GL_FALSE);
    glDisable(GL_BLEND);
    glDisable(GL_CULL_FACE);
    dgi_draw_fullscreen(ctx);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(env->sample == SAMPLE_CUBE ? GL_TEXTURE_CUBE_MAP : GL_TEXTURE_2D, 0);
    glUseProgram(0);
    return dgi_gl_check(ctx, "dg_envmap_draw_background");
}

const dgi_envmap_ops dgi_envmap_shader_ops = {
    .draw_background = sky_shader,
};
