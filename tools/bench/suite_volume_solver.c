/* Bench suite rows of this area. */
#include "bench.h"

void dgb_suite_volume_solver(dgb_bench *b) { (void)b; }
