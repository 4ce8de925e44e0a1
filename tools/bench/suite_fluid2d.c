/* Bench suite rows of this area. */
#include "bench.h"

void dgb_suite_fluid2d(dgb_bench *b) { (void)b; }
