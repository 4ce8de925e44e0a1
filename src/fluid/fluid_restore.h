/* dg_context_restore of the simulations and their snapshots (fluid_restore.c). */
#ifndef DMGL_FLUID_RESTORE_H
#define DMGL_FLUID_RESTORE_H

#include "core/context_internal.h"

dg_result dgi_fluid2d_restore(void *fluid, dgi_restore_stage stage);
dg_result dgi_fluid3d_restore(void *fluid, dgi_restore_stage stage);

#endif
