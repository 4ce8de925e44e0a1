/* DMGL: real-time 3D effects and GPU fluids on OpenGL ES 1.1 / 2.0 / 3.x.
 * Include this one header to get the whole API. */
#ifndef DMGL_DMGL_H
#define DMGL_DMGL_H

#include "dmgl/core.h"
#include "dmgl/hooks.h"
#include "dmgl/math.h"
#include "dmgl/context.h"
#include "dmgl/image.h"
#include "dmgl/texture.h"
#include "dmgl/mesh.h"
#include "dmgl/model.h"
#include "dmgl/render.h"
#include "dmgl/effects.h"
#include "dmgl/fluid2d.h"
#include "dmgl/fluid3d.h"
#include "dmgl/volume.h"

#endif
