/* Driver quirks: what DMGL does differently on a given driver, all in one
 * table filled once at context creation (dgi_quirks_init, from the GL
 * renderer string). Code that works around a driver reads ctx->quirks and
 * nothing else: no renderer-string tests elsewhere. Each entry says which
 * driver, what goes wrong there and how it was measured. Not installed. */
#ifndef DMGL_QUIRKS_H
#define DMGL_QUIRKS_H

#include <stdbool.h>

/* Primitives per part of a split draw on llvmpipe (split_large_draws). */
#define DGI_DRAW_SPLIT_LLVMPIPE 16384

typedef struct dgi_quirks {
    /* Mesa llvmpipe bins a draw on the calling thread and its worker threads
     * rasterise only at a flush, so one big draw runs binning and
     * rasterising one after the other. Split into parts of split_primitives
     * points/lines/triangles with a glFlush between, the two overlap (same
     * pixels, primitive order kept; dgi_draw_arrays/elements). Measured on
     * 2 cores at 1280x720: 200k small triangles 42-47 ms in one draw, 28-31
     * ms in 8; 100k points 23-25 ms vs 17-18 ms in 4; a 252k-triangle mesh
     * 1.0-1.4x, its fluid2d injection 1.55x; 100k billboards up to 1.7x at
     * 320x240. Fewer than ~30 parts of 16k+ primitives gain, more lose to
     * the flushes. On GPUs a flush mid-frame costs a tile resolve: never. */
    bool split_large_draws;
    int split_primitives; /* primitives per part (16384) when split_large_draws */

    /* llvmpipe rasterises raster_tile x raster_tile pixel tiles (64), each
     * on one of its raster_threads threads (as many as CPUs, or
     * LP_NUM_THREADS, at most 16): a target within one tile runs on one
     * core. 0 on other drivers. */
    int raster_tile, raster_threads;
    /* So the fluid2d GPU engine lays a grid that fits one tile out in bands
     * side by side over several tiles (same texels and numbers bit for bit,
     * test_fluid2d_bands): 1.2-1.8x the steps per second at 64x64 with 20
     * sweeps on 2 cores (dmgl-bench bands_speedup, four runs). */
    bool band_small_fluid_grids;
} dgi_quirks;

/* Fill q for the driver whose GL_RENDERER string is `renderer`. */
void dgi_quirks_init(dgi_quirks *q, const char *renderer);

#endif
