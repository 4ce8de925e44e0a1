/* The driver quirks table (see quirks.h for what each entry works around). */
#include "core/quirks.h"

#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define DGI_LLVMPIPE_TILE 64

/* llvmpipe's rasteriser threads: LP_NUM_THREADS, else one per online CPU
 * (Mesa caps them at 16 in its default). */
static int llvmpipe_threads(void) {
    const char *env = getenv("LP_NUM_THREADS");
    long n = env && *env ? strtol(env, NULL, 10) : 0;
#if defined(_SC_NPROCESSORS_ONLN)
    if (!env || !*env) n = sysconf(_SC_NPROCESSORS_ONLN);
#endif
    if (n < 1) n = 1;
    return n > 16 ? 16 : (int)n;
}

void dgi_quirks_init(dgi_quirks *q, const char *renderer) {
    memset(q, 0, sizeof *q);
    bool llvmpipe = renderer && strstr(renderer, "llvmpipe") != NULL;
    if (!llvmpipe) return;
    q->split_large_draws = true;
    q->split_primitives = DGI_DRAW_SPLIT_LLVMPIPE;
    q->raster_tile = DGI_LLVMPIPE_TILE;
    q->raster_threads = llvmpipe_threads();
    q->band_small_fluid_grids = true;
}
