/* Fog shared by its two backends (fog_shader.c, fog_fixed.c). */
#ifndef DMGL_FOG_INTERNAL_H
#define DMGL_FOG_INTERNAL_H

#include "core/draw_internal.h"

/* Fog applies to this draw (both backends' features). */
bool dgi_fog_enabled(dg_context *ctx, const dgi_draw_state *st);

#endif
