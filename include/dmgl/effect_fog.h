/* DMGL fog: linear, exp and exp2, the same call on both backends.
 *
 * Distance: the fixed backend (glFog) uses the eye-space depth |z_eye| that
 * ES 1.1 implementations use; the shader backend uses the same |z_eye| by
 * default so the pipelines agree, or true eye distance with
 * DG_FOG_DISTANCE_RADIAL (shader backend only; fixed returns unsupported).
 * The shader computes the fog factor per pixel in highp where available;
 * it never squares large mediump distances (the classic exp2 overflow). */
#ifndef DMGL_EFFECT_FOG_H
#define DMGL_EFFECT_FOG_H

#include "dmgl/render.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum dg_fog_mode {
    DG_FOG_LINEAR = 0,  /**< f = (end - d) / (end - start)  */
    DG_FOG_EXP,         /**< f = exp(-density * d)          */
    DG_FOG_EXP2         /**< f = exp(-(density * d)^2)      */
} dg_fog_mode;

typedef enum dg_fog_distance {
    DG_FOG_DISTANCE_DEPTH = 0, /**< d = |z_eye| (default; what glFog uses)  */
    DG_FOG_DISTANCE_RADIAL     /**< d = |p_eye| (shader backend)            */
} dg_fog_distance;

typedef struct dg_fog {
    dg_fog_mode mode;
    dg_vec3 color;
    float start, end;  /**< linear; end > start >= 0                         */
    float density;     /**< exp, exp2; > 0                                   */
    dg_fog_distance distance;
} dg_fog;

/** Fog for subsequent draws (final colour = f*c + (1-f)*fog colour, f
 *  clamped to 0..1). NULL turns fog off. */
DG_API dg_result dg_set_fog(dg_context *ctx, const dg_fog *fog);
/** The fog factor f for distance d as both backends compute it. */
DG_API float dg_fog_factor(const dg_fog *fog, float distance);

#ifdef __cplusplus
}
#endif
#endif
