/* DMGL effects: each one API over both backends. */
#ifndef DMGL_EFFECTS_H
#define DMGL_EFFECTS_H

#include "dmgl/effect_projector.h"
#include "dmgl/effect_shadow.h"
#include "dmgl/effect_billboard.h"
#include "dmgl/effect_envmap.h"
#include "dmgl/effect_bump.h"
#include "dmgl/effect_fog.h"

#endif
