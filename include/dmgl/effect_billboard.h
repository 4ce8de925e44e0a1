/* DMGL billboard effect (to be written) */
#ifndef DMGL_EFFECT_BILLBOARD_H
#define DMGL_EFFECT_BILLBOARD_H
#include "dmgl/render.h"
#endif
