/* dmgl-gallery: renders every registered scene on every available profile
 * into PNGs (frame sequences and animated PNGs for animated scenes), writes
 * an index.html contact sheet and prints a table of frame times. */
#include "apng.h"
#include "scene.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#define MAX_PROFILES 3

typedef struct result {
    const dgs_scene *scene;
    int profile_index;
    bool ran, failed;
    double median_ms;
    char image[256];
    char error[256];
} result;

static void usage(FILE *f) {
    fprintf(f, "usage: dmgl-gallery [--out DIR] [--profile es1|es2|es3]... [--scene NAME]...\n"
               "                    [--size WxH] [--frames N] [--assets DIR] [--list]\n"
               "Renders every scene on every profile into DIR (default out/gallery) as PNGs,\n"
               "animated PNGs for animated scenes, and index.html; prints frame times.\n"
               "  --profile P   only these profiles (repeatable; default: all available)\n"
               "  --scene NAME  only these scenes (repeatable)\n"
               "  --size WxH    output size (default 480x360)\n"
               "  --frames N    override the number of frames of animated scenes\n"
               "  --assets DIR  folder with models/ (default: DMGL's own, dg_asset_dir())\n"
               "  --list        list the scenes and exit\n");
}

static bool selected(const char *name, char **list, int n) {
    if (n == 0) return true;
    for (int i = 0; i < n; ++i)
        if (!strcmp(list[i], name)) return true;
    return false;
}

static void run_scene(dg_context *ctx, const dgs_scene *s, const char *pname, const char *out, int w, int h,
                      int frames_override, const char *assets, result *res) {
    dgs_params p;
    memset(&p, 0, sizeof p);
    p.width = w;
    p.height = h;
    p.dt = 1.0f / 30.0f;
    p.asset_dir = assets;
    p.frame_count = s->gallery_frames > 0 ? s->gallery_frames : 1;
    if (frames_override > 0 && p.frame_count > 1) p.frame_count = frames_override;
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
    int every = s->gallery_save_every > 1 ? s->gallery_save_every : 1;
    double *times = calloc((size_t)p.frame_count, sizeof *times);
    dg_image *saved = calloc((size_t)p.frame_count, sizeof *saved);
    int nsaved = 0;
    for (int f = 0; f < p.frame_count && r == DG_OK; ++f) {
        p.frame = f;
        p.time = still ? 0.0f : f * p.dt;
        dg_context_bind_default(ctx);
        dg_context_finish_frame(ctx);
        r = s->frame(ctx, state, &p);
        if (times) times[f] = dg_context_finish_frame(ctx) * 1000.0;
        if (r != DG_OK) break;
        bool last = f == p.frame_count - 1;
        if (!still && (f % every == 0 || last) && saved) {
            dg_context_bind_default(ctx);
            if (dg_read_pixels(ctx, 0, 0, w, h, &saved[nsaved]) == DG_OK) {
                char path[4096];
                snprintf(path, sizeof path, "%s/%s.%s.f%03d.png", out, s->name, pname, f);
                dg_image_save_png(&saved[nsaved], path);
                nsaved++;
            }
        }
        if (last) {
            dg_context_bind_default(ctx);
            char path[4096];
            snprintf(path, sizeof path, "%s/%s.%s.png", out, s->name, pname);
            dg_save_framebuffer_png(ctx, path);
            snprintf(res->image, sizeof res->image, "%s.%s.png", s->name, pname);
        }
    }
    if (r != DG_OK) {
        res->failed = true;
        snprintf(res->error, sizeof res->error, "%s", dg_last_error());
    } else if (s->animate && nsaved > 1) {
        char path[4096];
        snprintf(path, sizeof path, "%s/%s.%s.apng", out, s->name, pname);
        if (dgs_write_apng(path, saved, nsaved, (int)(every * p.dt * 1000)) == DG_OK)
            snprintf(res->image, sizeof res->image, "%s.%s.apng", s->name, pname);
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
}

int main(int argc, char **argv) {
    const char *out = "out/gallery", *assets = NULL;
    char *profiles[8], *scenes[64];
    int nprof = 0, nscenes = 0, w = 480, h = 360, frames_override = 0;
    bool list = false;
    for (int i = 1; i < argc; ++i) {
        const char *a = argv[i];
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            usage(stdout);
            return 0;
        } else if (!strcmp(a, "--out") && i + 1 < argc) out = argv[++i];
        else if (!strcmp(a, "--profile") && i + 1 < argc && nprof < 8) profiles[nprof++] = argv[++i];
        else if (!strcmp(a, "--scene") && i + 1 < argc && nscenes < 64) scenes[nscenes++] = argv[++i];
        else if (!strcmp(a, "--assets") && i + 1 < argc) assets = argv[++i];
        else if (!strcmp(a, "--frames") && i + 1 < argc) frames_override = atoi(argv[++i]);
        else if (!strcmp(a, "--size") && i + 1 < argc) {
            if (sscanf(argv[++i], "%dx%d", &w, &h) != 2 || w <= 0 || h <= 0 || w > 8192 || h > 8192) {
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
    dgs_register_all();
    if (list) {
        for (int i = 0; i < dgs_count(); ++i) {
            const dgs_scene *s = dgs_get(i);
            printf("%-28s %-10s %s%s%s  %s\n", s->name, s->group ? s->group : "", s->profiles & DGS_ES1 ? "es1 " : "",
                   s->profiles & DGS_ES2 ? "es2 " : "", s->profiles & DGS_ES3 ? "es3" : "", s->title ? s->title : "");
        }
        return 0;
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
    if (dgs_mkdirs(out) != 0) {
        fprintf(stderr, "dmgl-gallery: cannot create %s\n", out);
        return 1;
    }
    int nres = 0, failures = 0, total = dgs_count() * np;
    result *res = calloc((size_t)(total > 0 ? total : 1), sizeof *res);
    char renderer[MAX_PROFILES][300];
    memset(renderer, 0, sizeof renderer);
    int done = 0, todo = 0;
    for (int i = 0; i < dgs_count(); ++i)
        if (selected(dgs_get(i)->name, scenes, nscenes)) todo += np;
    for (int pi = 0; pi < np; ++pi) {
        const char *pname = dg_profile_name(plist[pi]);
        dg_context_desc cd;
        memset(&cd, 0, sizeof cd);
        cd.profile = plist[pi];
        cd.width = w;
        cd.height = h;
        dg_context *ctx = NULL;
        if (dg_context_create(&cd, &ctx) != DG_OK) {
            fprintf(stderr, "dmgl-gallery: %s unavailable: %s\n", pname, dg_last_error());
            snprintf(renderer[pi], sizeof renderer[pi], "unavailable");
            continue;
        }
        const dg_caps *caps = dg_context_caps(ctx);
        snprintf(renderer[pi], sizeof renderer[pi], "%s | %s", caps->version, caps->renderer);
        for (int i = 0; i < dgs_count(); ++i) {
            const dgs_scene *s = dgs_get(i);
            if (!selected(s->name, scenes, nscenes)) continue;
            result *r = &res[nres++];
            r->scene = s;
            r->profile_index = pi;
            ++done;
            if (!(s->profiles & dgs_profile_bit(plist[pi]))) continue;
            fprintf(stderr, "[%3d/%3d] %s %s ...\n", done, todo, pname, s->name);
            run_scene(ctx, s, pname, out, w, h, frames_override, assets, r);
            if (r->failed) {
                ++failures;
                fprintf(stderr, "          FAILED: %s\n", r->error);
            }
        }
        dg_context_destroy(ctx);
    }

    /* contact sheet */
    char path[4096];
    snprintf(path, sizeof path, "%s/index.html", out);
    FILE *f = fopen(path, "w");
    if (f) {
        fprintf(f, "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>DMGL gallery</title>\n"
                   "<style>body{font-family:sans-serif;background:#222;color:#ddd}td{vertical-align:top;padding:6px}"
                   "img{width:320px;border:1px solid #444}.f{color:#f66}.n{color:#888}</style></head><body>\n"
                   "<h1>DMGL gallery</h1>\n<table>\n<tr><th>scene</th>");
        for (int pi = 0; pi < np; ++pi)
            fprintf(f, "<th>%s<br><small class=\"n\">%s</small></th>", dg_profile_name(plist[pi]), renderer[pi]);
        fprintf(f, "</tr>\n");
        for (int i = 0; i < dgs_count(); ++i) {
            const dgs_scene *s = dgs_get(i);
            if (!selected(s->name, scenes, nscenes)) continue;
            fprintf(f, "<tr><td><b>%s</b><br><small>%s</small></td>", s->title ? s->title : s->name, s->name);
            for (int pi = 0; pi < np; ++pi) {
                const result *r = NULL;
                for (int k = 0; k < nres; ++k)
                    if (res[k].scene == s && res[k].profile_index == pi) r = &res[k];
                if (!r || !r->ran) fprintf(f, "<td class=\"n\">not on this profile</td>");
                else if (r->failed) fprintf(f, "<td class=\"f\">failed: %s</td>", r->error);
                else fprintf(f, "<td><img src=\"%s\"><br><small>%.2f ms/frame</small></td>", r->image, r->median_ms);
            }
            fprintf(f, "</tr>\n");
        }
        fprintf(f, "</table></body></html>\n");
        fclose(f);
    }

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
            const result *r = NULL;
            for (int k = 0; k < nres; ++k)
                if (res[k].scene == s && res[k].profile_index == pi) r = &res[k];
            if (!r || !r->ran) printf(" - |");
            else if (r->failed) printf(" failed |");
            else printf(" %.2f |", r->median_ms);
        }
        printf("\n");
    }
    for (int pi = 0; pi < np; ++pi) printf("%s: %s\n", dg_profile_name(plist[pi]), renderer[pi]);
    printf("wrote %s/index.html (%d images, %d failures)\n", out, nres, failures);
    free(res);
    return failures ? 1 : 0;
}
