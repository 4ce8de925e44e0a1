/* fluid2d GPU engine internals shared by its C and GLSL files. */
#ifndef DMGL_FLUID2D_GPU_H
#define DMGL_FLUID2D_GPU_H

#include "fluid/fluid2d_internal.h"

extern const char *const dgi_f2_vs;
/* The fragment source in parts (C compilers need not accept long literals), NULL-terminated. */
extern const char *const dgi_f2_fs_parts[];
extern const char *const dgi_f2_mesh_vs;
extern const char *const dgi_f2_mesh_fs;

/* Tests set this to run the manual bilinear filtering where the texture
 * unit could filter (so that the fallback is exercised on this machine). */
extern bool dgi_f2_gpu_force_manual_filter;

#endif
