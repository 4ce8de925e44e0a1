/* fluid2d GPU engine internals shared by its C and GLSL files. */
#ifndef DMGL_FLUID2D_GPU_H
#define DMGL_FLUID2D_GPU_H

#include "fluid/fluid2d_internal.h"

/* The GLSL is in src/fluid/shaders/ (f2_*: dgi_shader_f2_* of
 * dgi_shaders.h): one fragment source for every pass (f2_passes.glsl). */
/* The Jacobi pass running `fused` sweeps (1..DGI_F2_MAX_FUSED) in one
 * draw, appended to f2_passes.glsl; malloc'd, NULL on failure. */
#define DGI_F2_MAX_FUSED 4
#define DGI_F2_FUSED_SWEEPS 2 /* what the engine runs */
char *dgi_f2_jacobi_source(int fused);

/* Tests set this to run the manual bilinear filtering where the texture
 * unit could filter (so that the fallback is exercised on this machine). */
extern bool dgi_f2_gpu_force_manual_filter;
/* Bands of the field layout for simulations created from now on (tests
 * force 1 = plain, or more where the rows divide; 0: the engine's choice,
 * see fluid2d_gpu.c). */
extern int dgi_f2_gpu_bands;
/* Per-pass timing for the bench: while set, every pass of every GPU
 * simulation runs alone between two glFinish and adds its time to its
 * kind (names without the DG_PASS_ prefix: "VEL", "JACOBI", ...). */
#define DGI_F2_PROFILE_KINDS 16
typedef struct dgi_f2_gpu_pass_profile {
    double ms[DGI_F2_PROFILE_KINDS];
    int count[DGI_F2_PROFILE_KINDS];
    const char *name[DGI_F2_PROFILE_KINDS];
} dgi_f2_gpu_pass_profile;
extern dgi_f2_gpu_pass_profile *dgi_f2_gpu_profile;
/* Jacobi sweeps per pass of simulations created from now on (the bench
 * compares 1 with the default). */
extern int dgi_f2_gpu_fused_sweeps;

#endif
