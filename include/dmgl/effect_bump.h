/* DMGL bump effect (to be written) */
#ifndef DMGL_EFFECT_BUMP_H
#define DMGL_EFFECT_BUMP_H
#include "dmgl/render.h"
#endif
