/* fluid2d rendering shared by the engines: the colour of each cell for a
 * view (the CPU engine computes it here, the GPU engine's colour shader
 * spells out the same formulas), and the textured draw of the result. */
#ifndef DMGL_FLUID2D_COLOR_H
#define DMGL_FLUID2D_COLOR_H

#include "fluid/fluid2d_internal.h"
#include "dmgl/texture.h"

typedef struct dgi_f2_color_in {
    int w, h;
    const float *u, *v;       /* faces, w*h                 */
    const float *q_padded;    /* pressure with a 1-cell border, row stride q_stride */
    int q_stride;
    const float *sc[4];       /* dye r, g, b, temperature   */
    const uint8_t *solid;     /* may be NULL                */
    unsigned open_edges;
    float in_left, in_bottom; /* closed left / bottom face velocity (an inflow's speed, else 0) */
    bool fire;                /* emission from temperature  */
} dgi_f2_color_in;

/* Fill rgba (w*h*4 bytes, rows bottom to top) with the view's colours,
 * premultiplied by alpha for the smoke view. */
void dgi_f2_colorize(const dgi_f2_color_in *in, const dg_fluid2d_render_desc *d, uint8_t *rgba);
/* Draw tex over the viewport rectangle vp of the bound framebuffer: the
 * smoke view blended premultiplied, the others opaque. */
dg_result dgi_f2_draw_texture(dg_context *ctx, const dg_texture *tex, const dg_fluid2d_render_desc *d, const int vp[4]);

/* Smoke shading: brightness factor from the density's central difference
 * towards the light (unit direction lx, ly): light from the top is the
 * density just above against just below. */
static inline float dgi_f2_shade(float right, float left, float above, float below, float lx, float ly,
                                 float density_scale) {
    float s = 1.0f - 0.5f * density_scale * (lx * (right - left) + ly * (above - below));
    return s < 0.35f ? 0.35f : (s > 1.0f ? 1.0f : s);
}

/* Light stages (fluid2d_light.c, ES 2 and 3): draw the colour texture tex
 * (w x h, either engine's) over vp, through the rays and bloom of d when
 * they are on; else the plain dgi_f2_draw_texture. */
typedef struct dgi_f2_light dgi_f2_light;
dg_result dgi_f2_light_draw(struct dg_fluid2d *f, const dg_texture *tex, const dg_fluid2d_render_desc *d,
                            const int vp[4]);
void dgi_f2_light_destroy(dgi_f2_light *l);
/* After a context loss: the programs' names are dead (nothing is deleted);
 * the render targets come back with the context. NULL is ignored. */
void dgi_f2_light_forget(dgi_f2_light *l);

#endif
