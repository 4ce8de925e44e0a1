/* The CPU shear-warp's state and the steps of one render, shared by
 * shear_warp_cpu.c (API, the render's order), shear_warp_cpu_encode.c
 * (step 1, the classification tables), shear_warp_cpu_composite.c (step 2)
 * and shear_warp_cpu_warp.c (step 3). */
#ifndef DMGL_SHEAR_WARP_CPU_INTERNAL_H
#define DMGL_SHEAR_WARP_CPU_INTERNAL_H

#include "volume/volume_internal.h"

#define DGI_SW_MAX_LEVELS 32
#define DGI_SW_MAX_INTERMEDIATE 8192
/* Relative spacing between two perspective step levels: a sample's step is
 * off by at most half of this (0.5% of its optical depth). */
#define LEVEL_RATIO 0.01

struct dg_shear_warp {
    dg_shear_warp_desc desc;
    /* Encoded volume (slice order, one padding row and column per slice). */
    float *enc_d, *enc_t, *enc_s; /* density, temperature, shade */
    size_t enc_cap, enc_t_cap, enc_s_cap;
    int32_t *row_lo, *row_hi; /* per (slice, scanline); lo > hi: empty */
    size_t lo_cap, hi_cap;
    /* Intermediate image with a one-pixel zero border; stride width + 2. */
    float *inter;
    size_t inter_cap;
    int32_t *next; /* skip links, (width + 1) per scanline */
    size_t next_cap;
    uint8_t *level;
    size_t level_cap;
    /* Classification tables per step level: (DGI_TF_N + 1) x {a*r, a*g, a*b, a}
     * (premultiplied, in pixel order), the emission weight
     * (1 - exp(-sigma d)) / sigma, and the emission as {r, g, b, 0}. */
    float *tab, *wtab;
    size_t tab_cap, wtab_cap;
    float etab[(DGI_TF_N + 1) * 4];
    int levels;
    bool valid;
    /* What the encoded fields hold: an unchanged volume is not encoded again
     * (versions are unique across objects, so pointer + version names one
     * state of one volume or transfer function). */
    struct {
        bool valid;
        const dg_volume *vol;
        const dg_transfer_function *tf;
        uint64_t vol_version, tf_version;
        int k;
        bool emit;
        float thr_d, thr_t;
        dgi_grad_light light;
    } enc_key;
    uint64_t encode_count;
    /* Runs of non-empty voxels per (slice, scanline pair j, j + 1), start
     * offsets (rows + 1) into L, R pairs: the finer skipping of the paper's
     * run-length encoding, built when an encoding is first reused (a volume
     * changing every frame never pays for it). */
    int32_t *run_start, *runs;
    size_t run_start_cap, runs_cap;
    bool runs_valid;
    dgi_shear_factor f;
    dg_shear_warp_info info;
};

/* What the steps of one render share. */
typedef struct sw_frame {
    const dg_volume *vol;
    const dg_transfer_function *tf;
    const char *fn;
    bool emit;                /* emission from the temperature */
    dgi_grad_light light;
    float thr_d, thr_t;       /* table positions at or below which a sample is empty */
} sw_frame;

/* A buffer of at least count elements of size bytes (contents not kept);
 * on failure the old buffer stays and *ok turns false. */
void *dgi_sw_reserve(void *buf, size_t *cap, size_t count, size_t size, bool *ok);
#define RESERVE(ptr, cap, count, ok) ((ptr) = dgi_sw_reserve((ptr), &(cap), (count), sizeof *(ptr), &(ok)))

/* Whether the encoded fields already hold this volume, transfer function,
 * principal axis and shading. */
bool dgi_sw_encoding_current(const dg_shear_warp *sw, const sw_frame *fr);
/* 1. Encode the volume in slice order as table positions, with each
 * scanline's non-empty range. */
dg_result dgi_sw_encode_volume(dg_shear_warp *sw, const sw_frame *fr);
/* The runs of the encoded fields (see runs_valid); false when out of
 * memory (the scanline ranges still serve). */
bool dgi_sw_build_runs(dg_shear_warp *sw, const sw_frame *fr);
/* The classification tables of every step level (and the emission table). */
dg_result dgi_sw_build_tables(dg_shear_warp *sw, const sw_frame *fr);
/* 2. Composite the slices front to back. */
void dgi_sw_composite(dg_shear_warp *sw, const sw_frame *fr, double *samples, double *possible);
/* 3. Warp: output pixel -> intermediate pixel through the inverse of
 * viewport * warp. g receives viewport * warp. */
dg_result dgi_sw_warp_to_output(dg_shear_warp *sw, dg_volume_image *out, const char *fn, double g[9]);

#endif
