/* dmgl-gallery: renders every registered scene on every available profile
 * into PNGs (frame sequences and animated PNGs for animated scenes), writes
 * an index.html contact sheet and prints a table of frame times. */
#include "apng.h"
#include "scene.h"
#include "strips.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#define MAX_PROFILES 3

typedef struct shot_stats {
    double mean_luma;          /* 0..255, Rec. 601 weights                 */
    int x0, y0, x1, y1;        /* bounding box of the subject (inclusive); x1 < x0 when empty */
    double coverage;           /* subject pixels / all pixels              */
} shot_stats;

typedef struct result {
    const dgs_scene *scene;
    int profile_index;
    bool ran, failed;
    double median_ms;
    int frames;                /* frames rendered                          */
    char still[256];           /* full-size still (PNG)                    */
    char anim[256];            /* animated PNG, "" for stills              */
    char video[256];           /* MP4 from the frames when ffmpeg is present */
    char without[256];         /* the same frame with the effect off       */
    shot_stats stats, without_stats;
    shot_stats effect_stats;   /* box of the pixels the effect changes (still vs without) */
    char error[256];
} result;

typedef struct gallery_opts {
    const char *out, *assets;
    int width, height, frames_override;
    bool video;                /* encode MP4s with ffmpeg                  */
    bool strips;               /* the comparison strips (strips.c)         */
} gallery_opts;

static void usage(FILE *f) {
    fprintf(f, "usage: dmgl-gallery [--out DIR] [--profile es1|es2|es3]... [--scene NAME]...\n"
               "                    [--size WxH] [--frames N] [--assets DIR] [--no-video] [--list]\n"
               "Renders every scene on every profile into DIR (default out/gallery) as PNGs,\n"
               "animated PNGs (and MP4s when ffmpeg is installed) for animated scenes, the\n"
               "same frame with the effect off beside each effect, index.html and stats.tsv;\n"
               "prints frame times.\n"
               "  --profile P   only these profiles (repeatable; default: all available)\n"
               "  --scene NAME  only these scenes (repeatable)\n"
               "  --size WxH    output size (default 480x360)\n"
               "  --frames N    override the number of frames of animated scenes\n"
               "  --assets DIR  folder with models/ (default: DMGL's own, dg_asset_dir())\n"
               "  --no-video    no MP4s even when ffmpeg is present\n"
               "  --strips      also the comparison strips, on ES 3 (default when no --scene is given\n"
               "                and es3 is among the profiles)\n"
               "  --no-strips   no comparison strips\n"
               "  --list        list the scenes and exit\n");
}

static bool selected(const char *name, char **list, int n) {
    if (n == 0) return true;
    for (int i = 0; i < n; ++i)
        if (!strcmp(list[i], name)) return true;
    return false;
}

/* Frames of an animated scene: at least 60 (two seconds at 30 fps). */
static int scene_frames(const dgs_scene *s, int frames_override) {
    int n = s->gallery_frames > 0 ? s->gallery_frames : 1;
    if (n == 1) return 1;
    if (frames_override > 0) return frames_override;
    return n < 60 ? 60 : n;
}

/* The frame shown as the still: the scene's choice, else the last. */
static int scene_still_frame(const dgs_scene *s, int frames) {
    int f = s->gallery_still_frame > 0 ? s->gallery_still_frame : frames - 1;
    return f < frames ? f : frames - 1;
}

/* Mean luminance and the subject's bounding box: the pixels that differ (by
 * more than 24/255 in some channel) from the background, taken as the most
 * common colour on the frame's border (quantised to 4 bits a channel). */
static shot_stats image_stats(const dg_image *img) {
    shot_stats st;
    memset(&st, 0, sizeof st);
    int w = img->width, h = img->height;
    st.x0 = w;
    st.y0 = h;
    st.x1 = st.y1 = -1;
    static int hist[4096];
    memset(hist, 0, sizeof hist);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            if (x != 0 && y != 0 && x != w - 1 && y != h - 1) continue;
            const uint8_t *px = dg_image_at(img, x, y);
            hist[(px[0] >> 4) << 8 | (px[1] >> 4) << 4 | (px[2] >> 4)]++;
        }
    int mode = 0;
    for (int i = 1; i < 4096; ++i)
        if (hist[i] > hist[mode]) mode = i;
    /* the background: the mean of the border pixels in the modal bin */
    double bg[3] = {0, 0, 0};
    int nbg = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            if (x != 0 && y != 0 && x != w - 1 && y != h - 1) continue;
            const uint8_t *px = dg_image_at(img, x, y);
            if (((px[0] >> 4) << 8 | (px[1] >> 4) << 4 | (px[2] >> 4)) != mode) continue;
            for (int c = 0; c < 3; ++c) bg[c] += px[c];
            nbg++;
        }
    for (int c = 0; c < 3; ++c) bg[c] /= nbg > 0 ? nbg : 1;
    double luma = 0;
    long subject = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const uint8_t *px = dg_image_at(img, x, y);
            luma += 0.299 * px[0] + 0.587 * px[1] + 0.114 * px[2];
            bool differs = false;
            for (int c = 0; c < 3; ++c)
                if (px[c] > bg[c] + 24 || px[c] < bg[c] - 24) differs = true;
            if (!differs) continue;
            subject++;
            if (x < st.x0) st.x0 = x;
            if (x > st.x1) st.x1 = x;
            if (y < st.y0) st.y0 = y;
            if (y > st.y1) st.y1 = y;
        }
    st.mean_luma = luma / ((double)w * h);
    st.coverage = (double)subject / ((double)w * h);
    return st;
}

/* Where the effect shows: the box of the pixels that differ by more than
 * 24/255 in some channel between the still and the frame without the effect. */
static shot_stats diff_stats(const dg_image *a, const dg_image *b) {
    shot_stats st;
    memset(&st, 0, sizeof st);
    int w = a->width, h = a->height;
    st.x0 = w;
    st.y0 = h;
    st.x1 = st.y1 = -1;
    if (b->width != w || b->height != h) return st;
    long n = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const uint8_t *pa = dg_image_at(a, x, y), *pb = dg_image_at(b, x, y);
            bool differs = false;
            for (int c = 0; c < 3; ++c) differs |= abs((int)pa[c] - (int)pb[c]) > 24;
            if (!differs) continue;
            n++;
            if (x < st.x0) st.x0 = x;
            if (x > st.x1) st.x1 = x;
            if (y < st.y0) st.y0 = y;
            if (y > st.y1) st.y1 = y;
        }
    st.coverage = (double)n / ((double)w * h);
    return st;
}

static bool have_ffmpeg(void) { return system("ffmpeg -version >/dev/null 2>&1") == 0; }

/* MP4 (H.264; yuv420p needs even sizes) from the frames, handed to ffmpeg
 * as raw RGBA through a pipe (encoding each frame as a PNG first doubled
 * the time of an animated scene). */
static bool encode_video(const dg_image *frames, int count, const char *mp4) {
    if (count < 1) return false;
    char cmd[8192];
    snprintf(cmd, sizeof cmd,
             "ffmpeg -y -loglevel error -f rawvideo -pix_fmt rgba -s %dx%d -framerate 30 -i - "
             "-vf 'pad=ceil(iw/2)*2:ceil(ih/2)*2' -c:v libx264 -preset veryfast -crf 23 -pix_fmt yuv420p "
             "-movflags +faststart '%s'",
             frames[0].width, frames[0].height, mp4);
    FILE *pipe = popen(cmd, "w");
    if (!pipe) return false;
    bool ok = true;
    for (int i = 0; i < count && ok; ++i) {
        size_t n = (size_t)frames[i].width * (size_t)frames[i].height * 4;
        ok = frames[i].channels == 4 && fwrite(frames[i].pixels, 1, n, pipe) == n;
    }
    return pclose(pipe) == 0 && ok;
}

/* One frame of the scene with its effect off (DGS_ARG_BASELINE), at the
 * still's time: the "without" half of the pair. */
static void run_without(dg_context *ctx, const dgs_scene *s, const char *pname, const gallery_opts *o, int frames,
                        const dg_image *still_img, result *res) {
    dgs_params p;
    memset(&p, 0, sizeof p);
    p.width = o->width;
    p.height = o->height;
    p.dt = 1.0f / 30.0f;
    p.asset_dir = o->assets;
    p.frame_count = frames;
    p.arg = DGS_ARG_BASELINE;
    int still = scene_still_frame(s, frames);
    void *state = s->state_size ? calloc(1, s->state_size) : NULL;
    if (s->state_size && !state) return;
    dg_context_bind_default(ctx);
    dg_result r = s->init ? s->init(ctx, state, &p) : DG_OK;
    if (r == DG_OK) {
        for (int k = 0; k < 2 && r == DG_OK; ++k) { /* twice: dynamic maps settle on the first */
            p.frame = still;
            p.time = frames == 1 ? 0.0f : still * p.dt;
            dg_context_bind_default(ctx);
            r = s->frame(ctx, state, &p);
        }
        dg_image img;
        dg_context_bind_default(ctx);
        if (r == DG_OK && dg_read_pixels(ctx, 0, 0, o->width, o->height, &img) == DG_OK) {
            char path[4096];
            snprintf(path, sizeof path, "%s/%s.%s.without.png", o->out, s->name, pname);
            if (dg_image_save_png(&img, path) == DG_OK) {
                snprintf(res->without, sizeof res->without, "%s.%s.without.png", s->name, pname);
                res->without_stats = image_stats(&img);
                if (still_img->pixels) res->effect_stats = diff_stats(still_img, &img);
            }
            dg_image_free(&img);
        }
    }
    if (r != DG_OK) fprintf(stderr, "          without the effect: %s\n", dg_last_error());
    if (s->destroy) s->destroy(ctx, state);
    free(state);
}

static void run_scene(dg_context *ctx, const dgs_scene *s, const char *pname, const gallery_opts *o, result *res) {
    const int w = o->width, h = o->height;
    dgs_params p;
    memset(&p, 0, sizeof p);
    p.width = w;
    p.height = h;
    p.dt = 1.0f / 30.0f;
    p.asset_dir = o->assets;
    p.frame_count = scene_frames(s, o->frames_override);
    res->frames = p.frame_count;
    void *state = s->state_size ? calloc(1, s->state_size) : NULL;
    if (s->state_size && !state) {
        res->failed = true;
        snprintf(res->error, sizeof res->error, "out of memory");
        return;
    }
    res->ran = true;
    dg_context_bind_default(ctx);
    dg_result r = s->init ? s->init(ctx, state, &p) : DG_OK;
    if (r != DG_OK) {
        res->failed = true;
        snprintf(res->error, sizeof res->error, "%s", dg_last_error());
        if (s->destroy) s->destroy(ctx, state);
        free(state);
        return;
    }
    /* Stills are rendered three times at time 0 so the reported time is not
     * the first frame's shader compilation. */
    bool still = p.frame_count == 1;
    if (still) p.frame_count = 3;
    int still_frame = still ? 2 : scene_still_frame(s, p.frame_count);
    double *times = calloc((size_t)p.frame_count, sizeof *times);
    dg_image *saved = still ? NULL : calloc((size_t)p.frame_count, sizeof *saved);
    int nsaved = 0;
    dg_image still_img; /* kept for the comparison with the frame without the effect */
    memset(&still_img, 0, sizeof still_img);
    for (int f = 0; f < p.frame_count && r == DG_OK; ++f) {
        p.frame = f;
        p.time = still ? 0.0f : f * p.dt;
        dg_context_bind_default(ctx);
        dg_context_finish_frame(ctx);
        r = s->frame(ctx, state, &p);
        if (times) times[f] = dg_context_finish_frame(ctx) * 1000.0;
        if (r != DG_OK) break;
        dg_image img;
        bool want = !still || f == still_frame;
        dg_context_bind_default(ctx);
        if (!want || dg_read_pixels(ctx, 0, 0, w, h, &img) != DG_OK) continue;
        char path[4096];
        if (f == still_frame) {
            snprintf(path, sizeof path, "%s/%s.%s.png", o->out, s->name, pname);
            if (dg_image_save_png(&img, path) == DG_OK) snprintf(res->still, sizeof res->still, "%s.%s.png", s->name, pname);
            res->stats = image_stats(&img);
            if ((s->has_baseline || s->gallery_pair)) {
                dg_image_free(&still_img);
                if (dg_image_alloc(img.width, img.height, img.channels, &still_img) == DG_OK)
                    memcpy(still_img.pixels, img.pixels, (size_t)img.width * img.height * img.channels);
            }
        }
        if (saved) saved[nsaved++] = img;
        else dg_image_free(&img);
    }
    if (r != DG_OK) {
        res->failed = true;
        snprintf(res->error, sizeof res->error, "%s", dg_last_error());
    } else if (nsaved > 1) {
        char path[4096];
        snprintf(path, sizeof path, "%s/%s.%s.apng", o->out, s->name, pname);
        if (dgs_write_apng(path, saved, nsaved, (int)(p.dt * 1000 + 0.5f)) == DG_OK)
            snprintf(res->anim, sizeof res->anim, "%s.%s.apng", s->name, pname);
        if (o->video) {
            char mp4[4096];
            snprintf(mp4, sizeof mp4, "%s/%s.%s.mp4", o->out, s->name, pname);
            if (encode_video(saved, nsaved, mp4)) snprintf(res->video, sizeof res->video, "%s.%s.mp4", s->name, pname);
            else fprintf(stderr, "          ffmpeg could not encode %s\n", mp4);
        }
    }
    for (int i = 0; i < nsaved; ++i) dg_image_free(&saved[i]);
    free(saved);
    if (times && r == DG_OK) {
        /* the first frames include compilation and warm-up: use the median */
        res->median_ms = dgs_median(times, p.frame_count);
    }
    free(times);
    if (s->destroy) s->destroy(ctx, state);
    free(state);
    if (r == DG_OK && (s->has_baseline || s->gallery_pair)) run_without(ctx, s, pname, o, still ? 1 : p.frame_count, &still_img, res);
    dg_image_free(&still_img);
}

/* Text for HTML: & < > " escaped. */
static void html(FILE *f, const char *t) {
    for (; t && *t; ++t) {
        switch (*t) {
        case '&': fputs("&amp;", f); break;
        case '<': fputs("&lt;", f); break;
        case '>': fputs("&gt;", f); break;
        case '"': fputs("&quot;", f); break;
        default: fputc(*t, f);
        }
    }
}

/* What each profile is, in words (the es2 profile runs on whatever newer
 * driver the machine has: say so). */
static void profile_label(dg_profile pr, const char *version, char *buf, size_t n) {
    switch (pr) {
    case DG_PROFILE_ES1: snprintf(buf, n, "OpenGL ES 1.1 (fixed function)"); break;
    case DG_PROFILE_ES2: {
        int major = 0, minor = 0;
        const char *v = version ? strstr(version, "OpenGL ES ") : NULL;
        if (v && sscanf(v + 10, "%d.%d", &major, &minor) == 2 && (major > 2 || minor > 0))
            snprintf(buf, n, "OpenGL ES 2.0 profile (forced, on an ES %d.%d driver)", major, minor);
        else snprintf(buf, n, "OpenGL ES 2.0");
        break;
    }
    case DG_PROFILE_ES3: {
        int major = 3, minor = 0;
        const char *v = version ? strstr(version, "OpenGL ES ") : NULL;
        if (v) sscanf(v + 10, "%d.%d", &major, &minor);
        snprintf(buf, n, "OpenGL ES %d.%d", major, minor);
        break;
    }
    default: snprintf(buf, n, "%s", dg_profile_name(pr));
    }
}

/* The source's commit, when the gallery runs inside a git checkout. */
static void source_commit(char *buf, size_t n) {
    snprintf(buf, n, "unknown");
    FILE *g = popen("git rev-parse --short HEAD 2>/dev/null && git status --porcelain --untracked-files=no 2>/dev/null | head -1", "r");
    if (!g) return;
    char line[256];
    if (fgets(line, sizeof line, g)) {
        line[strcspn(line, "\r\n")] = 0;
        if (line[0]) snprintf(buf, n, "%s", line);
        if (fgets(line, sizeof line, g) && line[0]) strncat(buf, " (with local changes)", n - strlen(buf) - 1);
    }
    pclose(g);
}

static const result *find_result(const result *res, int nres, const dgs_scene *s, int pi) {
    for (int k = 0; k < nres; ++k)
        if (res[k].scene == s && res[k].profile_index == pi) return &res[k];
    return NULL;
}

/* One figure: the still (linked to its full-size PNG), its animation and
 * video, and beside it the same frame without the effect. */
static void write_cell(FILE *f, const dgs_scene *s, const result *r, const char *plabel) {
    if (!r || !r->ran) {
        fprintf(f, "<td class=\"n\">not on this profile</td>");
        return;
    }
    if (r->failed) {
        fprintf(f, "<td class=\"f\">failed: ");
        html(f, r->error);
        fprintf(f, "</td>");
        return;
    }
    const char *title = s->title ? s->title : s->name;
    fprintf(f, "<td><div class=\"pair\"><figure><a href=\"%s\"><img src=\"%s\" alt=\"", r->still, r->anim[0] ? r->anim : r->still);
    html(f, title);
    fprintf(f, " on ");
    html(f, plabel);
    fprintf(f, r->anim[0] ? " (animated)" : "");
    fprintf(f, "\" loading=\"lazy\"></a><figcaption>%s", (s->has_baseline || s->gallery_pair) && r->without[0] ? "with the effect" : "");
    fprintf(f, "</figcaption></figure>");
    if (r->without[0]) {
        fprintf(f, "<figure><a href=\"%s\"><img src=\"%s\" alt=\"", r->without, r->without);
        html(f, title);
        fprintf(f, " on ");
        html(f, plabel);
        fprintf(f, ", the same frame without the effect\" loading=\"lazy\"></a><figcaption>without</figcaption></figure>");
    }
    fprintf(f, "</div><small>%.2f ms/frame &middot; <a href=\"%s\">still (PNG)</a>", r->median_ms, r->still);
    if (r->anim[0]) fprintf(f, " &middot; <a href=\"%s\">animation (APNG, %d frames)</a>", r->anim, r->frames);
    if (r->video[0]) fprintf(f, " &middot; <a href=\"%s\">video (MP4)</a>", r->video);
    fprintf(f, "</small></td>");
}

static void write_index(const char *out, const result *res, int nres, const dg_profile *plist, int np,
                        char renderer[][300], char version[][300], char **scenes, int nscenes, int w, int h,
                        bool strips) {
    char path[4096];
    snprintf(path, sizeof path, "%s/index.html", out);
    FILE *f = fopen(path, "w");
    if (!f) {
        fprintf(stderr, "dmgl-gallery: cannot write %s\n", path);
        return;
    }
    char commit[300], date[64];
    source_commit(commit, sizeof commit);
    time_t now = time(NULL);
    strftime(date, sizeof date, "%Y-%m-%d %H:%M UTC", gmtime(&now));
    char labels[MAX_PROFILES][200];
    for (int pi = 0; pi < np; ++pi) profile_label(plist[pi], version[pi], labels[pi], sizeof labels[pi]);
    fprintf(f, "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
               "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
               "<title>DMGL gallery</title>\n"
               "<style>body{font-family:sans-serif;background:#222;color:#ddd;margin:1em}a{color:#9cf}"
               "table{border-collapse:collapse}td,th{vertical-align:top;padding:6px;text-align:left}"
               "figure{margin:0 4px 0 0}.pair{display:flex}img{width:240px;border:1px solid #444;display:block}"
               "figcaption{font-size:small;color:#aaa}.f{color:#f66}.n{color:#888}.p{color:#aaa;font-size:small}"
               "</style></head><body>\n<h1>DMGL gallery</h1>\n");
    fprintf(f, "<p class=\"p\">commit ");
    html(f, commit);
    fprintf(f, " &middot; rendered %s &middot; %dx%d &middot; animations at 30 frames per second</p>\n<ul>\n", date, w, h);
    for (int pi = 0; pi < np; ++pi) {
        fprintf(f, "<li><b>%s</b> = ", dg_profile_name(plist[pi]));
        html(f, labels[pi]);
        fprintf(f, ": <span class=\"n\">");
        html(f, renderer[pi]);
        fprintf(f, "</span></li>\n");
    }
    fprintf(f, "</ul>\n");
    if (strips)
        fprintf(f, "<p><a href=\"strips.html\">Comparison strips</a>: 2D smoke at 32&sup2;..256&sup2;, Jacobi "
                   "20..80 and multigrid, CPU and GPU engines; 3D smoke at 32&sup3;..128&sup3;</p>\n");
    /* groups in the order their first scene was registered */
    const char *groups[64];
    int ngroups = 0;
    for (int i = 0; i < dgs_count(); ++i) {
        const dgs_scene *s = dgs_get(i);
        if (!selected(s->name, scenes, nscenes)) continue;
        const char *g = s->group ? s->group : "other";
        bool seen = false;
        for (int k = 0; k < ngroups; ++k) seen |= !strcmp(groups[k], g);
        if (!seen && ngroups < 64) groups[ngroups++] = g;
    }
    for (int k = 1; k < ngroups; ++k) /* the showcase, everything together, first */
        if (!strcmp(groups[k], "showcase")) {
            const char *g = groups[k];
            memmove(&groups[1], &groups[0], sizeof groups[0] * (size_t)k);
            groups[0] = g;
        }
    fprintf(f, "<nav><p>");
    for (int k = 0; k < ngroups; ++k) fprintf(f, "%s<a href=\"#group-%s\">%s</a>", k ? " &middot; " : "", groups[k], groups[k]);
    fprintf(f, "</p></nav>\n");
    for (int k = 0; k < ngroups; ++k) {
        fprintf(f, "<h2 id=\"group-%s\">%s</h2>\n<table>\n<tr><th>scene</th>", groups[k], groups[k]);
        for (int pi = 0; pi < np; ++pi) {
            fprintf(f, "<th>");
            html(f, labels[pi]);
            fprintf(f, "</th>");
        }
        fprintf(f, "</tr>\n");
        for (int i = 0; i < dgs_count(); ++i) {
            const dgs_scene *s = dgs_get(i);
            if (!selected(s->name, scenes, nscenes) || strcmp(s->group ? s->group : "other", groups[k])) continue;
            int frames = scene_frames(s, 0);
            for (int pi = 0; pi < np; ++pi) {
                const result *r = find_result(res, nres, s, pi);
                if (r && r->ran) frames = r->frames;
            }
            fprintf(f, "<tr id=\"%s\"><td><b>", s->name);
            html(f, s->title ? s->title : s->name);
            fprintf(f, "</b><br><code>%s</code><br><span class=\"p\">", s->name);
            if (frames > 1)
                fprintf(f, "%d frames (%.1f s at 30 fps), still: frame %d", frames, frames / 30.0,
                        scene_still_frame(s, frames));
            else fprintf(f, "still");
            fprintf(f, "<br>profiles: %s%s%s", s->profiles & DGS_ES1 ? "es1 " : "", s->profiles & DGS_ES2 ? "es2 " : "",
                    s->profiles & DGS_ES3 ? "es3" : "");
            if ((s->has_baseline || s->gallery_pair)) fprintf(f, "<br>beside it: the same frame with the effect off");
            if (s->bench) fprintf(f, "<br>timed in dmgl-bench");
            fprintf(f, "</span></td>");
            for (int pi = 0; pi < np; ++pi) write_cell(f, s, find_result(res, nres, s, pi), labels[pi]);
            fprintf(f, "</tr>\n");
        }
        fprintf(f, "</table>\n");
    }
    fprintf(f, "</body></html>\n");
    fclose(f);
}

/* stats.tsv: what the framing test checks (mean luminance, the subject's box). */
static void write_stats(const char *out, const result *res, int nres, const dg_profile *plist, int w, int h) {
    char path[4096];
    snprintf(path, sizeof path, "%s/stats.tsv", out);
    FILE *f = fopen(path, "w");
    if (!f) return;
    fprintf(f, "scene\tprofile\tvariant\twidth\theight\tmean_luma\tx0\ty0\tx1\ty1\tcoverage\n");
    for (int k = 0; k < nres; ++k) {
        const result *r = &res[k];
        if (!r->ran || r->failed || !r->still[0]) continue;
        static const char *const variants[] = {"still", "without", "effect"};
        for (int v = 0; v < 3; ++v) {
            const shot_stats *st = v == 2 ? &r->effect_stats : v ? &r->without_stats : &r->stats;
            if (v && !r->without[0]) continue;
            fprintf(f, "%s\t%s\t%s\t%d\t%d\t%.2f\t%d\t%d\t%d\t%d\t%.4f\n", r->scene->name,
                    dg_profile_name(plist[r->profile_index]), variants[v], w, h, st->mean_luma, st->x0,
                    st->y0, st->x1, st->y1, st->coverage);
        }
    }
    fclose(f);
}

int main(int argc, char **argv) {
    double started = dg_time_seconds();
    gallery_opts o;
    memset(&o, 0, sizeof o);
    o.out = "out/gallery";
    o.width = 480;
    o.height = 360;
    o.video = true;
    char *profiles[8], *scenes[64];
    int nprof = 0, nscenes = 0;
    bool list = false;
    int strips_flag = -1; /* -1: with the full gallery only */
    for (int i = 1; i < argc; ++i) {
        const char *a = argv[i];
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            usage(stdout);
            return 0;
        } else if (!strcmp(a, "--out") && i + 1 < argc) o.out = argv[++i];
        else if (!strcmp(a, "--profile") && i + 1 < argc && nprof < 8) profiles[nprof++] = argv[++i];
        else if (!strcmp(a, "--scene") && i + 1 < argc && nscenes < 64) scenes[nscenes++] = argv[++i];
        else if (!strcmp(a, "--assets") && i + 1 < argc) o.assets = argv[++i];
        else if (!strcmp(a, "--frames") && i + 1 < argc) o.frames_override = atoi(argv[++i]);
        else if (!strcmp(a, "--no-video")) o.video = false;
        else if (!strcmp(a, "--strips")) strips_flag = 1;
        else if (!strcmp(a, "--no-strips")) strips_flag = 0;
        else if (!strcmp(a, "--size") && i + 1 < argc) {
            if (sscanf(argv[++i], "%dx%d", &o.width, &o.height) != 2 || o.width <= 0 || o.height <= 0 ||
                o.width > 8192 || o.height > 8192) {
                fprintf(stderr, "dmgl-gallery: bad --size %s\n", argv[i]);
                return 2;
            }
        } else if (!strcmp(a, "--list")) list = true;
        else {
            fprintf(stderr, "dmgl-gallery: unknown argument %s\n", a);
            usage(stderr);
            return 2;
        }
    }
    o.strips = strips_flag < 0 ? nscenes == 0 : strips_flag == 1;
    dgs_register_all();
    if (list) {
        for (int i = 0; i < dgs_count(); ++i) {
            const dgs_scene *s = dgs_get(i);
            printf("%-28s %-10s %s%s%s  %s\n", s->name, s->group ? s->group : "", s->profiles & DGS_ES1 ? "es1 " : "",
                   s->profiles & DGS_ES2 ? "es2 " : "", s->profiles & DGS_ES3 ? "es3" : "", s->title ? s->title : "");
        }
        return 0;
    }
    for (int i = 0; i < nscenes; ++i)
        if (!dgs_find(scenes[i])) {
            fprintf(stderr, "dmgl-gallery: no scene %s (--list shows them)\n", scenes[i]);
            return 2;
        }
    dg_profile plist[MAX_PROFILES];
    int np = 0;
    if (nprof == 0) {
        plist[np++] = DG_PROFILE_ES1;
        plist[np++] = DG_PROFILE_ES2;
        plist[np++] = DG_PROFILE_ES3;
    } else {
        for (int i = 0; i < nprof; ++i) {
            dg_profile p;
            if (!dg_profile_parse(profiles[i], &p) || p == DG_PROFILE_DEFAULT) {
                fprintf(stderr, "dmgl-gallery: unknown profile %s (es1, es2 or es3)\n", profiles[i]);
                return 2;
            }
            if (np < MAX_PROFILES) plist[np++] = p;
        }
    }
    if (dgs_mkdirs(o.out) != 0) {
        fprintf(stderr, "dmgl-gallery: cannot create %s\n", o.out);
        return 1;
    }
    if (o.video && !have_ffmpeg()) {
        fprintf(stderr, "dmgl-gallery: ffmpeg not found: animations as APNG only\n");
        o.video = false;
    }
    int nres = 0, failures = 0, total = dgs_count() * np;
    result *res = calloc((size_t)(total > 0 ? total : 1), sizeof *res);
    char renderer[MAX_PROFILES][300], version[MAX_PROFILES][300];
    memset(renderer, 0, sizeof renderer);
    memset(version, 0, sizeof version);
    int done = 0, todo = 0;
    for (int i = 0; i < dgs_count(); ++i)
        if (selected(dgs_get(i)->name, scenes, nscenes)) todo += np;
    for (int pi = 0; pi < np; ++pi) {
        const char *pname = dg_profile_name(plist[pi]);
        dg_context_desc cd;
        memset(&cd, 0, sizeof cd);
        cd.profile = plist[pi];
        cd.width = o.width;
        cd.height = o.height;
        dg_context *ctx = NULL;
        if (dg_context_create(&cd, &ctx) != DG_OK) {
            fprintf(stderr, "dmgl-gallery: %s unavailable: %s\n", pname, dg_last_error());
            snprintf(renderer[pi], sizeof renderer[pi], "unavailable");
            continue;
        }
        const dg_caps *caps = dg_context_caps(ctx);
        snprintf(renderer[pi], sizeof renderer[pi], "%s | %s", caps->version, caps->renderer);
        snprintf(version[pi], sizeof version[pi], "%s", caps->version);
        for (int i = 0; i < dgs_count(); ++i) {
            const dgs_scene *s = dgs_get(i);
            if (!selected(s->name, scenes, nscenes)) continue;
            result *r = &res[nres++];
            r->scene = s;
            r->profile_index = pi;
            ++done;
            if (!(s->profiles & dgs_profile_bit(plist[pi]))) continue;
            fprintf(stderr, "[%3d/%3d] %s %s ...\n", done, todo, pname, s->name);
            run_scene(ctx, s, pname, &o, r);
            if (r->failed) {
                ++failures;
                fprintf(stderr, "          FAILED: %s\n", r->error);
            }
        }
        dg_context_destroy(ctx);
    }
    /* the strips run on an ES 3 context: by default only when es3 is one of the profiles */
    bool with_es3 = false;
    for (int pi = 0; pi < np; ++pi) with_es3 |= plist[pi] == DG_PROFILE_ES3;
    if (strips_flag < 0 && !with_es3) o.strips = false;
    if (o.strips) {
        int sr = dgg_write_strips(o.out, o.frames_override);
        if (sr < 0) o.strips = false; /* no ES 3 here: no strips, no link */
        else if (sr > 0) ++failures;
    }
    write_index(o.out, res, nres, plist, np, renderer, version, scenes, nscenes, o.width, o.height, o.strips);
    write_stats(o.out, res, nres, plist, o.width, o.height);

    /* frame-time table */
    printf("| scene |");
    for (int pi = 0; pi < np; ++pi) printf(" %s ms |", dg_profile_name(plist[pi]));
    printf("\n|---|");
    for (int pi = 0; pi < np; ++pi) printf("---:|");
    printf("\n");
    for (int i = 0; i < dgs_count(); ++i) {
        const dgs_scene *s = dgs_get(i);
        if (!selected(s->name, scenes, nscenes)) continue;
        printf("| %s |", s->name);
        for (int pi = 0; pi < np; ++pi) {
            const result *r = find_result(res, nres, s, pi);
            if (!r || !r->ran) printf(" - |");
            else if (r->failed) printf(" failed |");
            else printf(" %.2f |", r->median_ms);
        }
        printf("\n");
    }
    for (int pi = 0; pi < np; ++pi) printf("%s: %s\n", dg_profile_name(plist[pi]), renderer[pi]);
    /* CPU time beside the wall time: on a shared machine the wall time says
     * more about the neighbours */
    printf("wrote %s/index.html (%d images, %d failures) in %.1f s (%.1f s of CPU)\n", o.out, nres, failures,
           dg_time_seconds() - started, (double)clock() / CLOCKS_PER_SEC);
    free(res);
    return failures ? 1 : 0;
}
