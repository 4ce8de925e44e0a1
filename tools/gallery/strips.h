/* dmgl-gallery's comparison strips (strips.c). */
#ifndef DGG_STRIPS_H
#define DGG_STRIPS_H

#include "scene.h"

/* Render the strips into out (strip_*.png, strips.html) on an ES 3 context
 * of their own; prints a table of the panels' times. 0 on success, -1
 * when there is no ES 3 (nothing written), 1 on another failure. */
/* frames_override > 0 (the gallery's --frames) caps the steps per panel. */
int dgg_write_strips(const char *out, int frames_override);

#endif
