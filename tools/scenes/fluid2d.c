/* Scenes of this area register here. */
#include "scene.h"

void dgs_register_fluid2d(void) {}
