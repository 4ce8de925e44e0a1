/* DMGL envmap effect (to be written) */
#ifndef DMGL_EFFECT_ENVMAP_H
#define DMGL_EFFECT_ENVMAP_H
#include "dmgl/render.h"
#endif
