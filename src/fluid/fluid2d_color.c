/* Colours of the fluid2d views and the draw of the colour texture. */
#include "fluid/fluid2d_color.h"

#include "core/context_internal.h"
#include "dmgl/render.h"

static inline float sat(float x) { return x < 0.0f ? 0.0f : (x > 1.0f ? 1.0f : x); }
static inline uint8_t to8(float x) { return (uint8_t)(sat(x) * 255.0f + 0.5f); }

static inline float dye_max(const dgi_f2_color_in *in, size_t k) {
    float r = in->sc[0][k], g = in->sc[1][k], b = in->sc[2][k];
    float m = r > g ? r : g;
    m = m > b ? m : b;
    return m > 0.0f ? m : 0.0f;
}

void dgi_f2_colorize(const dgi_f2_color_in *in, const dg_fluid2d_render_desc *d, uint8_t *rgba) {
    const int w = in->w, h = in->h;
    for (int j = 0; j < h; ++j) {
        for (int i = 0; i < w; ++i) {
            size_t k = (size_t)j * (size_t)w + (size_t)i;
            float r = 0.0f, g = 0.0f, b = 0.0f, a = 1.0f;
            switch (d->view) {
            case DG_FLUID2D_VIEW_SMOKE: {
                float m = dye_max(in, k);
                a = 1.0f - expf(-d->density_scale * m);
                float inv = m > 1e-6f ? a / m : 0.0f;
                float s = 1.0f;
                if (d->shade) {
                    size_t ka = j + 1 < h ? k + (size_t)w : k, kb = j > 0 ? k - (size_t)w : k;
                    size_t kr = i + 1 < w ? k + 1 : k, kl = i > 0 ? k - 1 : k;
                    s = dgi_f2_shade(dye_max(in, kr), dye_max(in, kl), dye_max(in, ka), dye_max(in, kb),
                                     d->light_direction.x, d->light_direction.y, d->density_scale);
                }
                r = sat(in->sc[0][k]) * inv * s;
                g = sat(in->sc[1][k]) * inv * s;
                b = sat(in->sc[2][k]) * inv * s;
                if (in->fire) {
                    /* emission from the middle of the smoke: the half in
                     * front absorbs, then exposure and the tone curve */
                    dg_vec3 e = dgi_f2_fire_emission(in->sc[3][k], d->fire_temperature);
                    float tr = d->fire_intensity * expf(-0.5f * d->density_scale * m);
                    e = dgi_f2_fire_display(dg_v3(tr * e.x, tr * e.y, tr * e.z));
                    r += e.x;
                    g += e.y;
                    b += e.z;
                }
                break;
            }
            case DG_FLUID2D_VIEW_VELOCITY: {
                float ul = i > 0 ? in->u[k - 1] : ((in->open_edges & DG_FLUID2D_OPEN_LEFT) ? in->u[k] : in->in_left);
                float vb = j > 0 ? in->v[k - (size_t)w]
                                 : ((in->open_edges & DG_FLUID2D_OPEN_BOTTOM) ? in->v[k] : in->in_bottom);
                float vx = 0.5f * (in->u[k] + ul), vy = 0.5f * (in->v[k] + vb);
                r = 0.5f + 0.5f * vx / d->velocity_scale;
                g = 0.5f + 0.5f * vy / d->velocity_scale;
                b = 0.5f;
                break;
            }
            case DG_FLUID2D_VIEW_PRESSURE: {
                float q = in->q_padded[(size_t)(j + 1) * (size_t)in->q_stride + 1 + (size_t)i] / d->pressure_scale;
                r = q;
                b = -q;
                break;
            }
            case DG_FLUID2D_VIEW_TEMPERATURE: {
                dg_vec3 e = dgi_f2_fire_color(in->sc[3][k], d->fire_temperature);
                r = e.x;
                g = e.y;
                b = e.z;
                break;
            }
            case DG_FLUID2D_VIEW_OBSTACLES: {
                float s = in->solid && in->solid[k] ? 1.0f : 0.0f;
                r = g = b = s;
                break;
            }
            }
            uint8_t *px = rgba + 4 * k;
            px[0] = to8(r);
            px[1] = to8(g);
            px[2] = to8(b);
            px[3] = to8(a);
        }
    }
}

dg_result dgi_f2_draw_texture(dg_context *ctx, const dg_texture *tex, const dg_fluid2d_render_desc *d, const int vp[4]) {
    GLint old[4];
    glGetIntegerv(GL_VIEWPORT, old);
    glViewport(vp[0], vp[1], vp[2], vp[3]);
    dg_blend blend = d->view == DG_FLUID2D_VIEW_SMOKE ? DG_BLEND_PREMULTIPLIED : DG_BLEND_NONE;
    dg_result r = dg_draw_texture_rect(ctx, tex, -1.0f, -1.0f, 1.0f, 1.0f, NULL, blend);
    glViewport(old[0], old[1], old[2], old[3]);
    return r;
}
