/* DMGL projector effect (to be written) */
#ifndef DMGL_EFFECT_PROJECTOR_H
#define DMGL_EFFECT_PROJECTOR_H
#include "dmgl/render.h"
#endif
