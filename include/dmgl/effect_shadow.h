/* DMGL shadow effect (to be written) */
#ifndef DMGL_EFFECT_SHADOW_H
#define DMGL_EFFECT_SHADOW_H
#include "dmgl/render.h"
#endif
