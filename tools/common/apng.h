/* Animated PNG writer (frames RGBA8, rows top to bottom). */
#ifndef DMGL_TOOLS_APNG_H
#define DMGL_TOOLS_APNG_H

#include "dmgl/image.h"

/* Write frames (all the same size, 4 channels) as an endlessly looping
 * APNG with delay_ms per frame. */
dg_result dgs_write_apng(const char *path, const dg_image *frames, int count, int delay_ms);

#endif
