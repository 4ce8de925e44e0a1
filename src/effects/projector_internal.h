/* Moved to src/effects/projector/; kept for the tests that include it here. */
#include "effects/projector/projector_internal.h"
