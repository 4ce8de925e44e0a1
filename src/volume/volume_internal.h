/* Internals shared by the volume renderers. Not installed. */
#ifndef DMGL_VOLUME_INTERNAL_H
#define DMGL_VOLUME_INTERNAL_H

#include "core/internal.h"
#include "core/util.h"
#include "dmgl/volume.h"

#include <math.h>

struct dg_volume {
    int n[3];
    float spacing[3];
    float *density;
    float *temperature; /* NULL without */
    bool density_set;
    uint64_t version;
};

/* Transfer-function tables: DGI_TF_N entries over the normalised range
 * [0,1], plus one padding entry so linear interpolation may read i+1. */
#define DGI_TF_N 1024

struct dg_transfer_function {
    dg_transfer_function_desc desc;
    uint64_t version;
    /* Exact curves sampled at the table positions (independent of step). */
    float sigma[DGI_TF_N + 1];      /* extinction per object unit */
    float color[DGI_TF_N + 1][3];
    float emission[DGI_TF_N + 1][3]; /* radiance per object unit */
    /* Largest normalised density (table position) below which sigma is zero,
     * and the same for emission over temperature: samples below both are
     * empty, which is what empty-space skipping relies on. */
    int zero_density_entries;       /* table entries 0..k-1 with sigma == 0 */
    int zero_emission_entries;
    bool has_emission;
};

/* Gradient lighting resolved for one volume and view (see dmgl/volume.h). */
typedef struct dgi_grad_light {
    bool on;
    float to_light[3]; /* object space, unit */
    float ambient;
    float wscale;      /* |grad| (per object unit) -> weight */
} dgi_grad_light;
dg_result dgi_grad_light_resolve(const dg_volume_gradient_light *l, const dg_mat4 *model, const dg_volume *vol,
                                 const dg_transfer_function *tf, const char *fn, dgi_grad_light *out);
/* shade of a gradient given in object units */
static inline float dgi_grad_shade(const dgi_grad_light *g, float gx, float gy, float gz) {
    float m2 = gx * gx + gy * gy + gz * gz;
    if (!(m2 > 0.0f)) return 1.0f;
    float m = sqrtf(m2);
    float ndl = -(gx * g->to_light[0] + gy * g->to_light[1] + gz * g->to_light[2]) / m;
    float lam = g->ambient + (1.0f - g->ambient) * (ndl > 0.0f ? ndl : 0.0f);
    float w = m * g->wscale;
    w = w < 1.0f ? w : 1.0f;
    return 1.0f + w * (lam - 1.0f);
}
/* shade of voxel (x, y, z): central differences of the density, clamped at
 * the faces, negative densities read as zero */
float dgi_voxel_shade(const dg_volume *vol, const dgi_grad_light *g, int x, int y, int z);

/* ACES fitted curve (Narkowicz 2015) then the sRGB encoding, of v already
 * scaled by the exposure: the ray marcher's last step on the emission
 * (DG_TONE in vol_ray_march_main.glsl) and the CPU ray cast's. */
static inline float dgi_aces_srgb(float v) {
    v = v > 0.0f ? v : 0.0f;
    float a = (v * (2.51f * v + 0.03f)) / (v * (2.43f * v + 0.59f) + 0.14f);
    a = a < 0.0f ? 0.0f : (a > 1.0f ? 1.0f : a);
    return a <= 0.0031308f ? 12.92f * a : 1.055f * powf(a, 1.0f / 2.4f) - 0.055f;
}

/* Edge fade (dg_volume_draw_desc.edge_fade) at texture-space point p in
 * [0,1]^3: the product over the axes of smoothstep(0, f, distance to the
 * nearer face); 1 with f = 0. Scales a sample's extinction and emission. */
static inline float dgi_edge_fade_1d(float f, double p) {
    double d = p < 1.0 - p ? p : 1.0 - p;
    float q = (float)(d / f);
    q = q < 0.0f ? 0.0f : (q > 1.0f ? 1.0f : q);
    return q * q * (3.0f - 2.0f * q);
}
static inline float dgi_edge_fade(float f, const double p[3]) {
    if (!(f > 0.0f)) return 1.0f;
    return dgi_edge_fade_1d(f, p[0]) * dgi_edge_fade_1d(f, p[1]) * dgi_edge_fade_1d(f, p[2]);
}

/* Self-shadowing without a GPU march: per voxel centre, the transmittance
 * to where the light enters the box, by the ray marcher's light march
 * (steps midpoint samples; to_light in voxel units per object unit); 1
 * for voxels with zero extinction. out: nx*ny*nz floats (raycast_cpu.c). */
/* The field at voxel index coordinates (cell centres at integers),
 * trilinear, clamped to the edge (raycast_cpu.c). */
float dgi_volume_trilinear(const float *f, const int n[3], double x, double y, double z);
/* The way towards a light travelling along light_dir (world), in voxel
 * units per object unit of the volume placed by model (volume.c). */
void dgi_light_to_voxel(const dg_volume *vol, const dg_mat4 *model, dg_vec3 light_dir, double out[3]);
void dgi_light_transmittance_volume(const dg_volume *vol, const dg_transfer_function *tf, const double to_light[3],
                                    int steps, float fade, float *out);

/* Validate a volume for rendering: fields present. */
dg_result dgi_volume_check(const dg_volume *vol, const char *fn);
/* Scan a field for NaN/Inf (GL renderers, which do not encode on the CPU). */
bool dgi_field_finite(const float *f, size_t count);

/* Matrix used by every renderer: voxel coordinates ([0,n] per axis) to clip
 * space, and whether it is usable. Zero matrices are replaced as the view
 * documents (context camera handled by the caller). */
dg_result dgi_volume_mvp(const dg_volume *vol, const dg_volume_view *view, const char *fn,
                         dg_mat4 *voxel_to_clip);
dg_mat4 dgi_volume_voxel_to_object(const dg_volume *vol);
/* Inverse of a column-major 4x4 in double; false when singular. */
bool dgi_inverse4d(const double m[16], double inv[16]);

/* The shear-warp factorisation of a view (Lacroute & Levoy 1994, with the
 * perspective case of Lacroute's thesis). Slice s (0..n_k-1) along the
 * principal axis k lies at w = s + 0.5 in voxel units. Intermediate pixel
 * (p, q) samples slice s at voxel index coordinates (cell centres at
 * integers)  x = x0[s] + p * dx[s],  y = y0[s] + q * dy[s]  along the slice
 * axes i and j. The intermediate image lies on the base plane w = base_w:
 * pixel (p, q) (continuous, centres at +0.5) is the voxel-space point
 * axis_i: u_min + p / scale, axis_j: v_min + q / scale, axis_k: base_w. */
typedef struct dgi_shear_factor {
    int k, i, j;          /* principal axis and the slice axes (i < j)         */
    int n_i, n_j, n_k;
    bool perspective;
    int first_slice, slice_step; /* front to back                                 */
    float scale;          /* intermediate pixels per voxel                      */
    double u_min, v_min, base_w;
    int width, height;    /* intermediate image size                            */
    double eye[3];        /* voxel space (perspective)                          */
    double dir[3];        /* voxel space view direction (parallel)              */
    /* Per ray: path length in object units through one slice. For parallel
     * views it is the same for every ray. */
    double step_parallel;
    double spacing[3];
    dg_mat4 voxel_to_clip;
    double warp[9];       /* intermediate pixel -> NDC xy (homogeneous), col-major */
} dgi_shear_factor;

/* Factor the view. Fails on degenerate views (singular matrices, eye inside
 * the volume for perspective, projection edge-on). */
dg_result dgi_shear_factor_compute(const dg_volume *vol, const dg_mat4 *voxel_to_clip, float scale,
                                   int max_intermediate, const char *fn, dgi_shear_factor *f);
/* Sampling positions of slice s (see above). */
void dgi_shear_slice(const dgi_shear_factor *f, int s, double *x0, double *dx, double *y0, double *dy);
/* Path length (object units) per slice of the ray through intermediate
 * pixel centre (p + 0.5, q + 0.5). */
double dgi_shear_step(const dgi_shear_factor *f, double pc, double qc);
/* Voxel-space point of intermediate continuous coordinate (pc, qc). */
void dgi_shear_intermediate_point(const dgi_shear_factor *f, double pc, double qc, double out[3]);

/* CPU shear-warp encoding (shear_warp_cpu_encode.c). Slice s of an encoded
 * field is a padded (n_i + 1) x (n_j + 1) grid of table positions. */
/* Copy src into slice order, (value - offset) * scale clamped to the table,
 * merging each scanline's range of entries above thr into row_lo/row_hi;
 * false when src holds NaN/Inf. */
bool dgi_sw_encode_field(const dg_volume *vol, const dgi_shear_factor *f, const float *src, float *dst, float offset,
                         float scale, float thr, int32_t *row_lo, int32_t *row_hi);
/* The voxels' gradient-light shade in the same layout. */
void dgi_sw_encode_shade(const dg_volume *vol, const dgi_shear_factor *f, const dgi_grad_light *g, float *dst);
/* Opacity and premultiplied colour per table entry for a sample spacing
 * step (tab: 4 per entry), and the emission weight (wtab, may be NULL). */
void dgi_sw_build_level(const dg_transfer_function *tf, double step, float *tab, float *wtab);

#endif
