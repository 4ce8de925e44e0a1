/* Scenes shared by dmgl-gallery, dmgl-bench and the viewer.
 *
 * A scene renders one frame into the context's default framebuffer, which
 * the tools size to params->width x params->height and bind before each
 * frame. A scene that renders into its own targets calls
 * dg_context_bind_default(ctx) before drawing its final image. Each
 * area registers its scenes in tools/scenes/<area>.c through
 * dgs_register_<area>() (listed in tools/common/scene_registry.c).
 */
#ifndef DMGL_TOOLS_SCENE_H
#define DMGL_TOOLS_SCENE_H

#include "dmgl/dmgl.h"

#include <string.h>

#define DGS_ES1 (1u << 0)
#define DGS_ES2 (1u << 1)
#define DGS_ES3 (1u << 2)
#define DGS_ALL (DGS_ES1 | DGS_ES2 | DGS_ES3)
#define DGS_SHADER (DGS_ES2 | DGS_ES3)
#define DGS_ARG_BASELINE "baseline"
/* True when the bench asks the scene to render without its effect. */
#define DGS_IS_BASELINE(p) ((p)->arg && !strcmp((p)->arg, DGS_ARG_BASELINE))

/* Live controls from the viewer (zero when run by the gallery or bench).
 * Scenes honour what applies to them; zero fields mean "scene default". */
typedef struct dgs_controls {
    float yaw, pitch;        /* orbit offsets added by dgs_orbit_camera (radians) */
    float zoom;              /* distance factor for dgs_orbit_camera (0 = 1)      */
    bool pointer_down;       /* dragging to push smoke                            */
    float pointer_x, pointer_y;   /* pointer in 0..1, y up                        */
    float pointer_dx, pointer_dy; /* motion since the last frame, same units      */
    bool add_fire;           /* key held: add fire/heat at the pointer            */
    int pressure_iterations; /* fluids                                           */
    int grid_size;           /* fluids: cells along the longer side               */
    int solver;              /* fluids: 0 Jacobi, 1 multigrid                    */
    int storage;             /* 2D fluids: a dg_fluid2d_storage (0 AUTO)          */
    float vorticity;         /* fluids: confinement (cells), 0 scene default, < 0 off */
    int fog_mode;            /* 0 scene default, 1 linear, 2 exp, 3 exp2          */
    float projector_fov;     /* degrees, 0 = scene default                        */
    int generation;          /* increases when any discrete setting changes       */
} dgs_controls;

typedef struct dgs_params {
    int width, height;   /* output size                                   */
    int frame;           /* frame index, 0-based                           */
    int frame_count;     /* frames the caller will render                  */
    float time;          /* seconds of scene time at this frame            */
    float dt;            /* scene seconds per frame (1/30 by default)      */
    const char *asset_dir;  /* folder with models/; NULL: dg_asset_dir()    */
    const char *arg;     /* optional case argument (bench variants), may be NULL;
                            DGS_ARG_BASELINE asks for the same scene with its
                            effect turned off, the reference of the bench ratio */
    const dgs_controls *controls; /* viewer input, NULL in the gallery and bench */
} dgs_params;

typedef struct dgs_scene {
    const char *name;    /* file-name safe id, e.g. "lit_suzanne"          */
    const char *title;   /* caption for the contact sheet                  */
    const char *group;   /* "core", "effects", "fluid2d", "volume"...      */
    unsigned profiles;   /* DGS_* mask of profiles the scene runs on       */
    int gallery_frames;  /* frames the gallery renders (1: a still; animations
                            get at least 60, two seconds at 30 fps)        */
    int gallery_save_every; /* unused by the gallery now (it keeps every frame of
                            an animation); kept for the scenes that set it */
    int gallery_still_frame; /* frame of an animation shown as its still (0: the last) */
    bool animate;        /* gallery also writes an animated PNG of the saved frames */
    bool bench;          /* part of the bench suite named by group         */
    bool has_baseline;   /* honours DGS_ARG_BASELINE (effect off, same scene) */
    bool gallery_pair;   /* honours DGS_ARG_BASELINE for the gallery's with/without
                            pair only (the bench keeps its usual reference) */
    size_t state_size;   /* bytes of zeroed state handed to the callbacks  */
    dg_result (*init)(dg_context *ctx, void *state, const dgs_params *p);
    dg_result (*frame)(dg_context *ctx, void *state, const dgs_params *p);
    void (*destroy)(dg_context *ctx, void *state);
} dgs_scene;

void dgs_register(const dgs_scene *scene);
int dgs_count(void);
const dgs_scene *dgs_get(int index);
const dgs_scene *dgs_find(const char *name);
/* Calls every area's dgs_register_<area>() once. */
void dgs_register_all(void);
unsigned dgs_profile_bit(dg_profile profile);

/* Helpers most scenes need. */
/* Suzanne (models/suzanne.obj in p->asset_dir, or in dg_asset_dir() when
 * that is NULL), centred, unit radius; an error when the model is missing. */
dg_result dgs_load_suzanne(dg_context *ctx, const dgs_params *p, dg_mesh **out);
/* A 128x128 brick wall: heights (1 channel, mortar low) and colours (3
 * channels), for the bump-mapped rooms of the showcases. */
dg_result dgs_brick_images(dg_image *height, dg_image *colour);
/* mkdir -p; 0 on success. */
int dgs_mkdirs(const char *path);
/* Median of n samples (sorts them in place); 0 for n <= 0. */
double dgs_median(double *samples, int n);
/* A standard orbit camera looking at the origin. */
void dgs_orbit_camera(dg_context *ctx, const dgs_params *p, float yaw, float pitch, float distance);

/* The reference scene ("lit_suzanne"), which the effect bench scenes start
 * from so that each ratio measures the effect alone: its camera, its light
 * (set on ctx), Suzanne's material and her turn at p->time. */
void dgs_reference_camera(dg_context *ctx, const dgs_params *p);
dg_result dgs_reference_light(dg_context *ctx);
dg_material dgs_reference_material(void);
dg_mat4 dgs_reference_model(const dgs_params *p);
/* The reference draw of `suzanne` in material *m (which must outlive the
 * draw) at her turn at p->time; effects add their fields to it. */
dg_draw_desc dgs_reference_draw(const dg_mesh *suzanne, const dg_material *m, const dgs_params *p);

#endif
