/* The "showcase" scene (tools/scenes/showcase_room.c): every effect and the
 * fire in one room. Its parts can be turned off through dgs_params.arg, a
 * list of words "no_<part>" (DGS_ARG_BASELINE turns every part off):
 *   bump, envmap, projector, shadows (planar), shadow_map (ES 2+),
 *   billboards (embers), fog, fire (the Stable Fluids fire and smoke).
 * Tests toggle one part at a time and look where the frame changes. */
#ifndef DMGL_TOOLS_SHOWCASE_H
#define DMGL_TOOLS_SHOWCASE_H

#include "scene.h"

#define DGS_SHOWCASE_PART_COUNT 8
/* The parts' names, in the order above. */
extern const char *const dgs_showcase_parts[DGS_SHOWCASE_PART_COUNT];

/* Where a part shows in the frame p describes (its camera at p->time): the
 * pixel rectangle x0, y0, x1, y1 (rows from the top) of its world-space
 * bounds; false for an unknown part. */
bool dgs_showcase_region(const char *part, const dgs_params *p, int rect[4]);

#endif
