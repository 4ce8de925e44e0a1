/* Suite "volume", rendering half: time per frame of each volume renderer on
 * each backend for 32^3, 64^3 and 128^3 procedural smoke that changes every
 * frame (new density and a new view each frame, so classification and
 * uploads are included), at 256x256 and 512x512 output:
 *   cpu  shear_warp_cpu    (one core; its targets at 256x256 are 1 / 5 / 35 ms)
 *   es1  shear_warp_fixed  (ES 1.1 fixed pipeline)
 *   es2  ray_march         (slice atlas)
 *   es3  ray_march         (3D texture)
 * plus the CPU shear-warp's stage times and its RMSE against a converged
 * ray cast (step 0.1 voxel) of the same frame. Plots: frame time against
 * volume size, one PNG per output size. */
#include "bench.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* CPU time of this thread: the work of one core, whatever else the machine
 * runs (wall time is reported as well). */
static double thread_seconds(void) {
#if defined(CLOCK_THREAD_CPUTIME_ID)
    struct timespec ts;
    if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts) == 0) return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
#endif
    return dg_time_seconds();
}

#define NSIZES 3
#define NOUT 2
#define NFRAMES_SRC 3
#define NREND 4

static const int k_sizes[NSIZES] = {32, 64, 128};
static const int k_out[NOUT] = {256, 512};
static const double k_target_ms[NSIZES] = {1.0, 5.0, 35.0};
static const char *const k_rend_label[NREND] = {"cpu shear_warp_cpu", "es1 shear_warp_fixed", "es2 ray_march",
                                                "es3 ray_march"};

/* A camera turning around the volume, a step per frame. */
static dg_volume_view frame_view(int frame, bool perspective) {
    dg_volume_view v;
    v.model = dg_mat4_identity();
    float yaw = 0.35f + 0.11f * (float)frame, pitch = 0.3f + 0.15f * sinf(0.2f * (float)frame);
    dg_vec3 eye = dg_v3(2.6f * cosf(pitch) * sinf(yaw), 2.6f * sinf(pitch), 2.6f * cosf(pitch) * cosf(yaw));
    v.view = dg_mat4_look_at(eye, dg_v3(0, 0, 0), dg_v3(0, 1, 0));
    v.projection = perspective ? dg_mat4_perspective(40.0f * DG_PI / 180.0f, 1.0f, 0.1f, 20.0f)
                               : dg_mat4_ortho(-0.9f, 0.9f, -0.9f, 0.9f, 0.1f, 20.0f);
    return v;
}

typedef struct src_frames {
    int n;
    float *frames[NFRAMES_SRC];
} src_frames;

static bool make_frames(src_frames *s, int n) {
    memset(s, 0, sizeof *s);
    s->n = n;
    dg_volume_desc d = {n, n, n, {0, 0, 0}, false};
    dg_volume *tmp = NULL;
    if (dg_volume_create(&d, &tmp) != DG_OK) return false;
    size_t count = (size_t)n * n * n;
    for (int f = 0; f < NFRAMES_SRC; ++f) {
        dg_volume_fill_smoke(tmp, 0.25f * (float)f);
        s->frames[f] = malloc(count * sizeof(float));
        if (!s->frames[f]) {
            dg_volume_destroy(tmp);
            return false;
        }
        memcpy(s->frames[f], dg_volume_density(tmp), count * sizeof(float));
    }
    dg_volume_destroy(tmp);
    return true;
}

static void free_frames(src_frames *s) {
    for (int f = 0; f < NFRAMES_SRC; ++f) free(s->frames[f]);
}

/* Frames to time: the bench's count, fewer when one frame is slow (the
 * software rasteriser takes seconds for the largest cases). */
static int frames_for(dgb_bench *b, double first_frame_s) {
    int n = dgb_frames(b);
    if (first_frame_s > 0.5 && n > 3) n = 3;
    else if (first_frame_s > 0.1 && n > 8) n = 8;
    return n;
}

static void case_name(char *out, size_t cap, int n, int w, const char *renderer) {
    snprintf(out, cap, "smoke %d^3 %dx%d %s", n, w, w, renderer);
}

/* CPU shear-warp: frame time and stages; returns the median in ms. */
static double bench_cpu(dgb_bench *b, const src_frames *src, dg_volume *vol, const dg_transfer_function *tf, int w) {
    dg_shear_warp *sw = NULL;
    dg_volume_image img;
    if (dg_shear_warp_create(NULL, &sw) != DG_OK || dg_volume_image_alloc(w, w, &img) != DG_OK) {
        dg_shear_warp_destroy(sw);
        return -1.0;
    }
    int total = dgb_warmup(b) + dgb_frames(b);
    double t[256], cpu[256], enc[256], comp[256], warp[256];
    int timed = 0;
    for (int f = 0; f < total && timed < 256; ++f) {
        dg_volume_set_density(vol, src->frames[f % NFRAMES_SRC]); /* not timed: the solver's part */
        dg_volume_view view = frame_view(f, false);
        double c0 = thread_seconds(), t0 = dg_time_seconds();
        dg_result r = dg_shear_warp_render_cpu(sw, vol, tf, &view, &img);
        double t1 = dg_time_seconds(), c1 = thread_seconds();
        if (r != DG_OK) break;
        if (f < dgb_warmup(b)) continue;
        dg_shear_warp_info info;
        dg_shear_warp_get_info(sw, &info);
        t[timed] = (t1 - t0) * 1e3;
        cpu[timed] = (c1 - c0) * 1e3;
        enc[timed] = info.encode_ms;
        comp[timed] = info.composite_ms;
        warp[timed] = info.warp_ms;
        ++timed;
    }
    double med = -1.0;
    char cname[96];
    case_name(cname, sizeof cname, src->n, w, "shear_warp_cpu");
    if (timed > 0) {
        med = dgb_median(t, timed);
        dgb_row(b, "volume", cname, "cpu", "frame_time", med, "ms");
        dgb_row(b, "volume", cname, "cpu", "fps", 1e3 / med, "frames/s");
        dgb_row(b, "volume", cname, "cpu", "thread_cpu_time", dgb_median(cpu, timed), "ms");
        dgb_row(b, "volume", cname, "cpu", "encode_time", dgb_median(enc, timed), "ms");
        dgb_row(b, "volume", cname, "cpu", "composite_time", dgb_median(comp, timed), "ms");
        dgb_row(b, "volume", cname, "cpu", "warp_time", dgb_median(warp, timed), "ms");
    }
    /* accuracy against the converged ray cast of one frame (256x256 only) */
    if (w == 256 && (!dgb_quick(b) || src->n <= 64)) {
        dg_volume_image ref;
        if (dg_volume_image_alloc(w, w, &ref) == DG_OK) {
            dg_volume_view view = frame_view(7, false);
            dg_volume_set_density(vol, src->frames[1]);
            dg_raycast_desc rd = {.step = 0.1f, .termination = 1.0f};
            double rmse = -1.0;
            if (dg_shear_warp_render_cpu(sw, vol, tf, &view, &img) == DG_OK &&
                dg_volume_raycast_cpu(vol, tf, &view, &rd, &ref) == DG_OK && dg_volume_image_rmse(&img, &ref, &rmse) == DG_OK)
                dgb_row(b, "volume", cname, "cpu", "rmse_vs_raycast", rmse, "0..1");
            view = frame_view(7, true);
            if (dg_shear_warp_render_cpu(sw, vol, tf, &view, &img) == DG_OK &&
                dg_volume_raycast_cpu(vol, tf, &view, &rd, &ref) == DG_OK && dg_volume_image_rmse(&img, &ref, &rmse) == DG_OK)
                dgb_row(b, "volume", cname, "cpu", "rmse_vs_raycast_perspective", rmse, "0..1");
            dg_volume_image_free(&ref);
        }
    }
    dg_volume_image_free(&img);
    dg_shear_warp_destroy(sw);
    return med;
}

/* A GL renderer drawing into the context's default framebuffer. */
static double bench_gl(dgb_bench *b, dg_profile prof, const src_frames *src, dg_volume *vol,
                       const dg_transfer_function *tf, int w) {
    dg_context *ctx = dgb_context_sized(b, prof, w, w);
    if (!ctx) return -1.0;
    dg_volume_renderer *r = NULL;
    if (dg_volume_renderer_create(ctx, NULL, &r) != DG_OK) return -1.0;
    const char *rname = dg_volume_method_name(dg_volume_renderer_method(r));
    dg_context_bind_default(ctx);
    double t[256];
    int timed = 0, total = dgb_warmup(b) + dgb_frames(b);
    dg_result res = DG_OK;
    for (int f = 0; f < total && timed < 256 && res == DG_OK; ++f) {
        dg_volume_set_density(vol, src->frames[f % NFRAMES_SRC]);
        dg_volume_view view = frame_view(f, false);
        dg_clear(ctx, 0.1f, 0.1f, 0.12f, 1.0f);
        dg_context_finish_frame(ctx);
        double t0 = dg_time_seconds();
        res = dg_volume_renderer_draw(r, vol, tf, &view, NULL);
        dg_context_finish_frame(ctx);
        double dt = dg_time_seconds() - t0;
        if (f == 0) total = dgb_warmup(b) + frames_for(b, dt);
        if (f >= dgb_warmup(b)) t[timed++] = dt * 1e3;
    }
    double med = -1.0;
    if (res != DG_OK) fprintf(stderr, "  %s %s: %s\n", dg_profile_name(prof), rname, dg_last_error());
    if (timed > 0 && res == DG_OK) {
        char cname[96];
        case_name(cname, sizeof cname, src->n, w, rname);
        med = dgb_median(t, timed);
        dgb_row(b, "volume", cname, dg_profile_name(prof), "frame_time", med, "ms");
        dgb_row(b, "volume", cname, dg_profile_name(prof), "fps", 1e3 / med, "frames/s");
    }
    dg_volume_renderer_destroy(r);
    return med;
}

/* ---- the 3D look's stages: each one's cost as a ratio to the plain render ----
 * One context per profile, 64^3 procedural fire (density and temperature,
 * changing every frame), 256x256, parallel views turning; per frame the
 * stages in turn (so each ratio is measured in the same run, under the same
 * load): plain smoke; self-shadowing (6 light steps: the ray marcher's
 * light march, the ES 1.1 shear-warp's per-voxel march on the CPU); fire
 * (blackbody emission, and the ACES curve where the pipeline has it); edge
 * fade and jittered rays; the scene shadow's deep opacity map update (64x64,
 * 64 steps, CPU; shader profiles, which sample it). Medians; rows
 * <stage>_time (ms) and <stage>_ratio (to plain). */
enum { ST_PLAIN, ST_SHADOW, ST_FIRE, ST_FADE, ST_MAP, ST_COUNT };
static const char *const k_stage_name[ST_COUNT] = {"plain", "self_shadow", "fire_tone", "edge_fade_jitter",
                                                   "scene_shadow_map"};

static dg_result stage_draw(dg_context *ctx, dg_volume_renderer *r, dg_volume *vol, const dg_transfer_function *smoke,
                            const dg_transfer_function *fire, dg_volume_shadow *map, int stage, int f) {
    bool fixed = dg_volume_renderer_method(r) == DG_VOLUME_SHEAR_WARP_FIXED;
    dg_volume_view view = frame_view(f, false);
    dg_volume_draw_desc d;
    memset(&d, 0, sizeof d);
    if (stage == ST_MAP) return dg_volume_shadow_update(map, vol, smoke, NULL, dg_v3(-0.4f, -1.0f, -0.3f));
    if (stage == ST_SHADOW) {
        d.light_dir = dg_v3(-0.4f, -1.0f, -0.3f);
        d.light_steps = 6;
    }
    if (stage == ST_FIRE && !fixed) {
        d.tone = DG_VOLUME_TONE_ACES;
        d.exposure = 2.0f;
    }
    if (stage == ST_FADE) {
        d.edge_fade = 0.12f;
        d.jitter = true;
    }
    (void)ctx;
    return dg_volume_renderer_draw(r, vol, stage == ST_FIRE ? fire : smoke, &view, &d);
}

static void bench_stages(dgb_bench *b, dg_profile prof) {
    const int n = 64, w = 256;
    dg_context *ctx = dgb_context_sized(b, prof, w, w);
    if (!ctx) return;
    dg_volume_desc vd = {n, n, n, {0, 0, 0}, true};
    dg_volume *vol = NULL;
    dg_volume_renderer *r = NULL;
    dg_transfer_function *smoke = NULL, *fire = NULL;
    dg_volume_shadow *map = NULL;
    dg_transfer_function_desc sd = dg_transfer_function_smoke(8.0f), fd = dg_transfer_function_fire(5.0f, 20.0f, 0.0f, 0.8f);
    bool shader = dg_context_backend(ctx) == DG_BACKEND_SHADER;
    dg_result res = dg_volume_create(&vd, &vol);
    if (res == DG_OK) res = dg_transfer_function_create(&sd, &smoke);
    if (res == DG_OK) res = dg_transfer_function_create(&fd, &fire);
    if (res == DG_OK) res = dg_volume_renderer_create(ctx, NULL, &r);
    if (res == DG_OK && shader) res = dg_volume_shadow_create(ctx, NULL, &map);
    dg_context_bind_default(ctx);
    enum { MAXF = 64 };
    double t[ST_COUNT][MAXF];
    int timed = 0, total = dgb_warmup(b) + (dgb_frames(b) < MAXF ? dgb_frames(b) : MAXF);
    for (int f = 0; f < total && res == DG_OK; ++f) {
        res = dg_volume_fill_smoke(vol, 0.1f * (float)f);
        for (int k = 0; k < ST_COUNT && res == DG_OK; ++k) {
            int stage = (k + f) % ST_COUNT; /* a different stage first each frame */
            if (stage == ST_MAP && !shader) continue;
            dg_clear(ctx, 0.1f, 0.1f, 0.12f, 1.0f);
            dg_context_finish_frame(ctx);
            double t0 = dg_time_seconds();
            res = stage_draw(ctx, r, vol, smoke, fire, map, stage, f);
            dg_context_finish_frame(ctx);
            if (f >= dgb_warmup(b)) t[stage][timed] = (dg_time_seconds() - t0) * 1e3;
        }
        if (f >= dgb_warmup(b)) ++timed;
    }
    if (res != DG_OK) fprintf(stderr, "  %s look stages: %s\n", dg_profile_name(prof), dg_last_error());
    if (res == DG_OK && timed > 0) {
        char cname[96];
        snprintf(cname, sizeof cname, "look stages %d^3 %dx%d %s", n, w, w, dg_volume_method_name(dg_volume_renderer_method(r)));
        double plain = dgb_median(t[ST_PLAIN], timed);
        for (int k = 0; k < ST_COUNT; ++k) {
            if (k == ST_MAP && !shader) continue;
            double m = k == ST_PLAIN ? plain : dgb_median(t[k], timed);
            char metric[64];
            snprintf(metric, sizeof metric, "%s_time", k_stage_name[k]);
            dgb_row(b, "volume", cname, dg_profile_name(prof), metric, m, "ms");
            snprintf(metric, sizeof metric, "%s_ratio", k_stage_name[k]);
            dgb_row(b, "volume", cname, dg_profile_name(prof), metric, m / plain, "x plain");
        }
    }
    dg_volume_shadow_destroy(map);
    dg_volume_renderer_destroy(r);
    dg_transfer_function_destroy(smoke);
    dg_transfer_function_destroy(fire);
    dg_volume_destroy(vol);
}

#if defined(DGB_HAVE_VOLPACK)
/* ---- VolPack (Lacroute's shear-warp library) as a peer ------------------------------
 * The same volume (quantised to bytes: VolPack classifies 8-bit scalars
 * through tables), the same transfer function (per-voxel opacity
 * 1 - exp(-sigma(d) * voxel size) and colour from dg_transfer_function_eval,
 * VolPack correcting the opacity for the view as DMGL does), the same
 * parallel views and the same early-termination threshold (0.995, both
 * libraries' default), one thread, 256x256: VolPack classifying every frame
 * (vpClassifyVolume + vpRenderClassifiedVolume, the volume changing), VolPack
 * preclassified (vpClassifyVolume once, vpRenderClassifiedVolume per view),
 * and DMGL's CPU shear-warp on the same frames, in alternating rounds
 * (each frame: the three in turn, medians); RMSE of each to the converged ray
 * cast of the same frame. */
#include <volpack.h>

typedef struct vp_peer {
    vpContext *vpc;
    unsigned char *voxels, *image;
    float opacity[256], color[256 * 3];
    int n, w;
} vp_peer;

/* A voxel: the colour table index (VolPack's lookup shader indexes with a
 * 2-byte field) and the scalar the opacity table classifies, both the
 * density in 8 bits. */
typedef struct vp_voxel {
    unsigned short color;
    unsigned char scalar, pad;
} vp_voxel;

static void vp_quantise(vp_peer *p, const float *density) {
    size_t count = (size_t)p->n * p->n * p->n;
    vp_voxel *v = (vp_voxel *)p->voxels;
    for (size_t i = 0; i < count; ++i) {
        float d = density[i] < 0 ? 0 : density[i] > 1 ? 1 : density[i];
        v[i].scalar = (unsigned char)(d * 255.0f + 0.5f);
        v[i].color = v[i].scalar;
        v[i].pad = 0;
    }
}

static void vp_set_view(vp_peer *p, const dg_volume_view *v, dg_vec3 extent) {
    vpMatrix4 m;
    const dg_mat4 *src[3] = {NULL, &v->view, &v->projection};
    int which[3] = {VP_MODEL, VP_VIEW, VP_PROJECT};
    for (int k = 0; k < 3; ++k) {
        vpCurrentMatrix(p->vpc, which[k]);
        if (k == 0) { /* VolPack's volume spans [-0.5, 0.5] along its longest side; DMGL's its extent */
            memset(m, 0, sizeof m);
            m[0][0] = extent.x, m[1][1] = extent.y, m[2][2] = extent.z, m[3][3] = 1;
        } else
            for (int r = 0; r < 4; ++r)
                for (int c = 0; c < 4; ++c) m[r][c] = src[k]->m[c * 4 + r];
        vpSetMatrix(p->vpc, m);
    }
}

static bool vp_create(vp_peer *p, const dg_transfer_function *tf, const dg_volume *vol) {
    int n = 0, ny, nz;
    dg_volume_dims(vol, &n, &ny, &nz);
    memset(p, 0, sizeof *p);
    p->n = n;
    p->w = 256;
    p->voxels = malloc((size_t)n * n * n * sizeof(vp_voxel));
    p->image = malloc((size_t)p->w * p->w * 4);
    p->vpc = vpCreateContext();
    if (!p->voxels || !p->image || !p->vpc) return false;
    float voxel = dg_volume_spacing(vol).x;
    for (int i = 0; i < 256; ++i) {
        float d = (float)i / 255.0f;
        p->opacity[i] = dg_transfer_function_alpha(tf, d, voxel);
        dg_tf_sample s = dg_transfer_function_eval(tf, d, 0.0f);
        p->color[3 * i] = 255.0f * s.r, p->color[3 * i + 1] = 255.0f * s.g, p->color[3 * i + 2] = 255.0f * s.b;
    }
    vpContext *c = p->vpc;
    const int vs = (int)sizeof(vp_voxel);
    int ok = vpSetVolumeSize(c, n, n, n) == VP_OK && vpSetVoxelSize(c, vs, 2, 1, 1) == VP_OK &&
             vpSetVoxelField(c, 0, 2, 0, 255) == VP_OK && vpSetVoxelField(c, 1, 1, 2, 255) == VP_OK &&
             vpSetRawVoxels(c, p->voxels, n * n * n * vs, vs, n * vs, n * n * vs) == VP_OK &&
             vpSetClassifierTable(c, 0, 1, p->opacity, sizeof p->opacity) == VP_OK &&
             vpSetLookupShader(c, 3, 1, 0, p->color, sizeof p->color, 0, NULL, 0) == VP_OK &&
             vpSetd(c, VP_MIN_VOXEL_OPACITY, 1.0 / 1024.0) == VP_OK && vpSetd(c, VP_MAX_RAY_OPACITY, 0.995) == VP_OK &&
             vpSetImage(c, p->image, p->w, p->w, p->w * 4, VP_RGBA) == VP_OK;
    return ok;
}

static void vp_destroy(vp_peer *p) {
    if (p->vpc) vpDestroyContext(p->vpc);
    free(p->voxels);
    free(p->image);
}

/* VolPack's 8-bit premultiplied RGBA as a float image; flip: rows the other way up. */
static void vp_to_image(const vp_peer *p, bool flip, dg_volume_image *img) {
    for (int y = 0; y < p->w; ++y)
        for (int x = 0; x < p->w; ++x) {
            const unsigned char *s = &p->image[4 * ((size_t)(flip ? p->w - 1 - y : y) * p->w + x)];
            float *d = &img->rgba[4 * ((size_t)y * p->w + x)];
            for (int k = 0; k < 4; ++k) d[k] = s[k] / 255.0f;
        }
}

static void bench_volpack(dgb_bench *b, const src_frames *src, dg_volume *vol, const dg_transfer_function *tf) {
    vp_peer p;
    dg_shear_warp *sw = NULL, *sw_static = NULL;
    dg_volume *vol_static = NULL; /* frame 1, set once: its own renderer keeps its encoding */
    dg_volume_image img = {0, 0, NULL}, ref = {0, 0, NULL};
    const int w = 256, n = src->n;
    dg_volume_desc vsd = {n, n, n, {0, 0, 0}, false};
    if (!vp_create(&p, tf, vol) || dg_shear_warp_create(NULL, &sw) != DG_OK ||
        dg_shear_warp_create(NULL, &sw_static) != DG_OK || dg_volume_create(&vsd, &vol_static) != DG_OK ||
        dg_volume_set_density(vol_static, src->frames[1]) != DG_OK || dg_volume_image_alloc(w, w, &img) != DG_OK ||
        dg_volume_image_alloc(w, w, &ref) != DG_OK) {
        fprintf(stderr, "  volpack %d^3: set-up failed\n", n);
        goto done;
    }
    dg_vec3 extent = dg_volume_extent(vol);
    int total = dgb_warmup(b) + dgb_frames(b), timed = 0;
    double t_every[256], t_pre[256], t_dmgl[256], t_dmgl_static[256], classify_once = -1;
    int static_encodes = 0; /* timed unchanged-volume renders that encoded (principal axis changes) */
    /* preclassified: the volume of frame 1, classified once */
    vp_quantise(&p, src->frames[1]);
    double c0 = thread_seconds();
    bool ok = vpClassifyVolume(p.vpc) == VP_OK;
    classify_once = (thread_seconds() - c0) * 1e3;
    for (int f = 0; ok && f < total && timed < 256; ++f) {
        dg_volume_view view = frame_view(f, false);
        vp_set_view(&p, &view, extent);
        /* VolPack, volume unchanged: render the classified volume from this view */
        double t0 = thread_seconds();
        ok = vpRenderClassifiedVolume(p.vpc) == VP_OK;
        double pre = thread_seconds() - t0;
        /* DMGL, volume unchanged (frame 1, encoded on the first view and on
         * each change of principal axis), this view */
        t0 = thread_seconds();
        ok = ok && dg_shear_warp_render_cpu(sw_static, vol_static, tf, &view, &img) == DG_OK;
        double dm_static = thread_seconds() - t0;
        dg_shear_warp_info si;
        if (ok && f >= dgb_warmup(b) && dg_shear_warp_get_info(sw_static, &si) == DG_OK && si.encoded) ++static_encodes;
        /* both with the volume changing: a new frame's density, classified and rendered */
        const float *dens = src->frames[f % NFRAMES_SRC];
        vp_quantise(&p, dens); /* not timed, as DMGL's dg_volume_set_density */
        t0 = thread_seconds();
        ok = ok && vpClassifyVolume(p.vpc) == VP_OK && vpRenderClassifiedVolume(p.vpc) == VP_OK;
        double every = thread_seconds() - t0;
        dg_volume_set_density(vol, dens);
        t0 = thread_seconds();
        ok = ok && dg_shear_warp_render_cpu(sw, vol, tf, &view, &img) == DG_OK;
        double dm = thread_seconds() - t0;
        /* back to frame 1 classified for the next round's preclassified render */
        vp_quantise(&p, src->frames[1]);
        ok = ok && vpClassifyVolume(p.vpc) == VP_OK;
        if (f < dgb_warmup(b)) continue;
        t_pre[timed] = pre * 1e3, t_dmgl_static[timed] = dm_static * 1e3;
        t_every[timed] = every * 1e3, t_dmgl[timed] = dm * 1e3;
        ++timed;
    }
    if (!ok || timed == 0) {
        fprintf(stderr, "  volpack %d^3: rendering failed (%s)\n", n, vpGetErrorString(vpGetError(p.vpc)));
        goto done;
    }
    char cname[96];
    snprintf(cname, sizeof cname, "smoke %d^3 256x256 vs volpack", n);
    dgb_row(b, "volume", cname, "cpu", "volpack_classify_every_frame_time", dgb_median(t_every, timed), "ms");
    dgb_row(b, "volume", cname, "cpu", "dmgl_volume_changing_time", dgb_median(t_dmgl, timed), "ms");
    dgb_row(b, "volume", cname, "cpu", "volpack_preclassified_time", dgb_median(t_pre, timed), "ms");
    dgb_row(b, "volume", cname, "cpu", "volpack_classify_once_time", classify_once, "ms");
    dgb_row(b, "volume", cname, "cpu", "dmgl_volume_unchanged_time", dgb_median(t_dmgl_static, timed), "ms");
    dgb_row(b, "volume", cname, "cpu", "dmgl_volume_unchanged_encodes", (double)static_encodes, "renders");
    dgb_row(b, "volume", cname, "cpu", "dmgl_volume_unchanged_views", (double)timed, "renders");
    /* accuracy: frame 1 from view 7 against the converged ray cast */
    dg_volume_view view = frame_view(7, false);
    dg_volume_set_density(vol, src->frames[1]);
    vp_quantise(&p, src->frames[1]);
    vp_set_view(&p, &view, extent);
    dg_raycast_desc rd = {.step = 0.1f, .termination = 1.0f};
    double rmse = -1, rmse_flip = -1;
    if (dg_volume_raycast_cpu(vol, tf, &view, &rd, &ref) == DG_OK && vpClassifyVolume(p.vpc) == VP_OK &&
        vpRenderClassifiedVolume(p.vpc) == VP_OK) {
        vp_to_image(&p, false, &img);
        dg_volume_image_rmse(&img, &ref, &rmse);
        vp_to_image(&p, true, &img);
        dg_volume_image_rmse(&img, &ref, &rmse_flip);
        /* VolPack's row order is not documented alongside its matrices: the
         * orientation that matches is reported (a wrong view would match neither) */
        dgb_row(b, "volume", cname, "cpu", "volpack_rmse_vs_raycast", rmse < rmse_flip ? rmse : rmse_flip, "0..1");
        dgb_row(b, "volume", cname, "cpu", "volpack_rows_top_down", rmse_flip < rmse ? 1.0 : 0.0, "bool");
        if (dg_shear_warp_render_cpu(sw, vol, tf, &view, &img) == DG_OK && dg_volume_image_rmse(&img, &ref, &rmse) == DG_OK)
            dgb_row(b, "volume", cname, "cpu", "dmgl_rmse_vs_raycast", rmse, "0..1");
    }
done:
    vp_destroy(&p);
    dg_shear_warp_destroy(sw);
    dg_shear_warp_destroy(sw_static);
    dg_volume_destroy(vol_static);
    dg_volume_image_free(&img);
    dg_volume_image_free(&ref);
}
#endif

void dgb_suite_volume_render(dgb_bench *b) {
    dg_transfer_function_desc td = dg_transfer_function_smoke(8.0f);
    dg_transfer_function *tf = NULL;
    if (dg_transfer_function_create(&td, &tf) != DG_OK) return;
    /* [output][renderer][size] */
    double ms[NOUT][NREND][NSIZES], xs[NSIZES];
    for (int o = 0; o < NOUT; ++o)
        for (int k = 0; k < NREND; ++k)
            for (int s = 0; s < NSIZES; ++s) ms[o][k][s] = 0.0;
    int nsizes = dgb_quick(b) ? 2 : NSIZES;
    for (int s = 0; s < nsizes; ++s) {
        int n = k_sizes[s];
        xs[s] = n;
        src_frames src;
        dg_volume_desc vd = {n, n, n, {0, 0, 0}, false};
        dg_volume *vol = NULL;
        if (!make_frames(&src, n) || dg_volume_create(&vd, &vol) != DG_OK) {
            free_frames(&src);
            continue;
        }
        char grid[24];
        snprintf(grid, sizeof grid, "%d^3", n);
        dgb_case_attrs(b, 1, "float32", grid); /* one thread; the density as floats */
        for (int o = 0; o < NOUT; ++o) {
            int w = k_out[o];
            char family[64];
            snprintf(family, sizeof family, "smoke %d^3 %dx%d", n, w, w);
            if (w == 256) {
                char vcase[64];
                snprintf(vcase, sizeof vcase, "smoke %d^3 256x256 vs volpack", n);
#if defined(DGB_HAVE_VOLPACK)
                if (dgb_wants(b, vcase)) {
                    dgb_progress(b, "volume render %d^3 256x256 VolPack and DMGL side by side", n);
                    bench_volpack(b, &src, vol, tf);
                }
#else
                if (dgb_wants(b, vcase) && s == 0)
                    printf("\nVolPack peer skipped: dmgl-bench was built without VolPack (libvolpack1-dev)\n");
#endif
            }
            if (!dgb_wants_family(b, family)) continue;
            dgb_progress(b, "volume render %d^3 %dx%d cpu shear-warp", n, w, w);
            ms[o][0][s] = bench_cpu(b, &src, vol, tf, w);
            if (w == 256 && ms[o][0][s] > 0) {
                char cname[96];
                case_name(cname, sizeof cname, n, w, "shear_warp_cpu");
                dgb_row(b, "volume", cname, "cpu", "target_frame_time", k_target_ms[s], "ms");
                dgb_row(b, "volume", cname, "cpu", "within_target", ms[o][0][s] <= k_target_ms[s] ? 1.0 : 0.0, "bool");
            }
            for (int p = 0; p < 3; ++p) {
                dg_profile prof = (dg_profile)(DG_PROFILE_ES1 + p);
                dgb_progress(b, "volume render %d^3 %dx%d %s", n, w, w, dg_profile_name(prof));
                ms[o][1 + p][s] = bench_gl(b, prof, &src, vol, tf, w);
            }
        }
        free_frames(&src);
        dg_volume_destroy(vol);
    }
    if (dgb_wants_family(b, "look stages 64^3 256x256")) {
        dgb_case_attrs(b, 1, "float32", "64^3");
        for (int p = 0; p < 3; ++p) {
            dg_profile prof = (dg_profile)(DG_PROFILE_ES1 + p);
            if (!dgb_wants_profile(b, prof)) continue;
            dgb_progress(b, "volume look stages 64^3 256x256 %s", dg_profile_name(prof));
            bench_stages(b, prof);
        }
    }
    for (int o = 0; o < NOUT; ++o) {
        /* series with holes (a renderer that failed) are cut at the hole */
        double ys[NREND][NSIZES];
        dgb_series series[NREND];
        int ns = 0;
        for (int k = 0; k < NREND; ++k) {
            int c = 0;
            while (c < nsizes && ms[o][k][c] > 0) {
                ys[k][c] = ms[o][k][c];
                ++c;
            }
            if (c == 0) continue;
            series[ns].label = k_rend_label[k];
            series[ns].x = xs;
            series[ns].y = ys[k];
            series[ns].count = c;
            ++ns;
        }
        if (ns == 0) continue;
        char title[128], path[4096];
        snprintf(title, sizeof title, "Volume rendering %dx%d, smoke changing every frame", k_out[o], k_out[o]);
        snprintf(path, sizeof path, "%s/volume_render_%dx%d.png", dgb_out_dir(b), k_out[o], k_out[o]);
        dgb_plot_desc d;
        memset(&d, 0, sizeof d);
        d.title = title;
        char xl[160];
        snprintf(xl, sizeof xl, "volume side (voxels); %s, GL: llvmpipe or the machine's driver", dgb_cpu_name());
        d.x_label = xl;
        d.y_label = "frame time (ms, log)";
        d.log_x = true;
        d.log_y = true;
        dgb_plot_png(path, &d, series, ns);
    }
    dg_transfer_function_destroy(tf);
}
