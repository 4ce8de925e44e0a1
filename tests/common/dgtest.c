#include "dgtest.h"

#include "core/gl.h"

#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

static int g_passed, g_failed;
static const char *g_profile;
static const char *g_name = "test";

void dgt_begin(int argc, char **argv) {
    g_passed = g_failed = 0;
    if (argc > 0 && argv[0]) {
        const char *slash = strrchr(argv[0], '/');
        g_name = slash ? slash + 1 : argv[0];
    }
    for (int i = 1; i < argc; ++i)
        if (!strcmp(argv[i], "--profile") && i + 1 < argc) g_profile = argv[++i];
}

const char *dgt_profile_name(void) { return g_profile; }

void dgt_record(int ok, const char *file, int line, const char *fmt, ...) {
    if (ok) {
        ++g_passed;
        return;
    }
    ++g_failed;
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "%s:%d: FAIL [%s%s%s]: ", file, line, g_name, g_profile ? " " : "",
            g_profile ? g_profile : "");
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
}

int dgt_end(void) {
    printf("%s%s%s: %d passed, %d failed\n", g_name, g_profile ? " " : "", g_profile ? g_profile : "",
           g_passed, g_failed);
    return g_failed ? 1 : (g_passed ? 0 : 1);
}

const char *dgt_out_dir(void) {
    const char *d = getenv("DMGL_TEST_OUT");
    return d && *d ? d : "test-out";
}

const char *dgt_write_text_file(const char *name, const char *text) {
    static char path[4096];
    snprintf(path, sizeof path, "%s/%s", dgt_out_dir(), name);
    FILE *f = fopen(path, "w");
    if (!f) return NULL;
    fputs(text, f);
    fclose(f);
    return path;
}

static const char *join(const char *env, const char *fallback, const char *rel) {
    static char buf[2][4096];
    static int which;
    const char *base = getenv(env);
    which ^= 1;
    snprintf(buf[which], sizeof buf[which], "%s/%s", base && *base ? base : fallback, rel);
    return buf[which];
}

const char *dgt_asset_path(const char *rel) {
    static char buf[2][4096];
    static int which;
    which ^= 1;
    snprintf(buf[which], sizeof buf[which], "%s/%s", dg_asset_dir(), rel);
    return buf[which];
}
const char *dgt_reference_path(const char *rel) { return join("DMGL_REFERENCE_DIR", "tests/reference", rel); }

/* ---- GL helpers ---------------------------------------------------------- */

dg_profile dgt_profile(void) {
    dg_profile p = DG_PROFILE_ES3;
    if (g_profile && !dg_profile_parse(g_profile, &p)) p = DG_PROFILE_ES3;
    return p;
}

dg_context *dgt_context(int w, int h) { return dgt_context_samples(w, h, 1); }

dg_context *dgt_context_samples(int w, int h, int samples) {
    dg_context_desc d;
    memset(&d, 0, sizeof d);
    d.profile = dgt_profile();
    d.width = w;
    d.height = h;
    d.debug_gl = true;
    d.samples = samples;
    dg_context *ctx = NULL;
    dg_result r = dg_context_create(&d, &ctx);
    DGT_CHECK_MSG(r == DG_OK, "no %s context: %s", dg_profile_name(d.profile), dg_last_error());
    if (ctx) dg_context_bind_default(ctx);
    return ctx;
}

dg_image dgt_read(dg_context *ctx) {
    dg_image img;
    memset(&img, 0, sizeof img);
    int vp[4] = {0, 0, 0, 0};
    dg_context_viewport(ctx, vp); /* the bound target's size, in the caller's pixels */
    dg_result r = dg_read_pixels(ctx, 0, 0, vp[2], vp[3], &img);
    DGT_CHECK_MSG(r == DG_OK, "read pixels: %s", dg_last_error());
    return img;
}

void dgt_pixel(const dg_image *img, int x, int y, float rgba[4]) {
    rgba[0] = rgba[1] = rgba[2] = rgba[3] = -1.0f;
    if (!img->pixels || x < 0 || y < 0 || x >= img->width || y >= img->height) return;
    const uint8_t *p = dg_image_at(img, x, y);
    for (int k = 0; k < 4; ++k) rgba[k] = k < img->channels ? p[k] / 255.0f : 1.0f;
}

static void out_path(char *buf, size_t n, const char *name, const char *suffix) {
    snprintf(buf, n, "%s/%s%s%s%s.png", dgt_out_dir(), name, g_profile ? "." : "", g_profile ? g_profile : "", suffix);
}

void dgt_save(const dg_image *img, const char *name) {
    char path[4096];
    out_path(path, sizeof path, name, "");
    dg_image_save_png(img, path);
}

static int compare_and_report(const dg_image *a, const dg_image *b, const char *name, const char *sa, const char *sb,
                              int tol, double max_fraction) {
    dg_image_diff diff;
    dg_image dimg;
    memset(&dimg, 0, sizeof dimg);
    int ok = dg_image_compare(a, b, tol, &diff, &dimg) == DG_OK &&
             (diff.max_abs <= tol || diff.fraction_over <= max_fraction);
    if (!ok) {
        char path[4096];
        out_path(path, sizeof path, name, sa);
        dg_image_save_png(a, path);
        out_path(path, sizeof path, name, sb);
        dg_image_save_png(b, path);
        if (dimg.pixels) {
            out_path(path, sizeof path, name, ".diff");
            dg_image_save_png(&dimg, path);
        }
        fprintf(stderr, "  %s: max diff %d, %.4f%% pixels over %d (allowed %.4f%%), RMSE %.5f\n", name, diff.max_abs,
                diff.fraction_over * 100, tol, max_fraction * 100, diff.rmse);
    }
    dg_image_free(&dimg);
    return ok;
}

void dgt_check_reference(const dg_image *img, const char *name, int max_abs, double max_rmse) {
    char ref[4096];
    snprintf(ref, sizeof ref, "%s", dgt_reference_path(""));
    size_t l = strlen(ref);
    snprintf(ref + l, sizeof ref - l, "%s%s%s.png", name, g_profile ? "." : "", g_profile ? g_profile : "");
    const char *update = getenv("DMGL_UPDATE_REFERENCES");
    if (update && *update == '1') {
        DGT_CHECK_MSG(dg_image_save_png(img, ref) == DG_OK, "cannot write reference %s", ref);
        return;
    }
    dg_image expected;
    if (dg_image_load(ref, img->channels, &expected) != DG_OK) {
        dgt_save(img, name);
        DGT_CHECK_MSG(0, "reference image %s missing (run with DMGL_UPDATE_REFERENCES=1 and review it)", ref);
        return;
    }
    dg_image_diff diff;
    dg_image dimg;
    memset(&dimg, 0, sizeof dimg);
    memset(&diff, 0, sizeof diff);
    dg_result r = dg_image_compare(img, &expected, max_abs, &diff, &dimg);
    /* both bounds hold: no pixel beyond max_abs and the RMSE within max_rmse */
    bool ok = r == DG_OK && diff.max_abs <= max_abs && diff.rmse <= max_rmse;
    printf("  reference %s: max diff %d (bound %d), RMSE %.5f (bound %.5f)\n", name, diff.max_abs, max_abs, diff.rmse,
           max_rmse);
    if (!ok) {
        char path[4096];
        out_path(path, sizeof path, name, ".actual");
        dg_image_save_png(img, path);
        out_path(path, sizeof path, name, ".expected");
        dg_image_save_png(&expected, path);
        if (dimg.pixels) {
            out_path(path, sizeof path, name, ".diff");
            dg_image_save_png(&dimg, path);
        }
    }
    DGT_CHECK_MSG(ok, "image %s differs from its reference: max diff %d (bound %d), RMSE %.5f (bound %.5f)", name,
                  diff.max_abs, max_abs, diff.rmse, max_rmse);
    dg_image_free(&dimg);
    dg_image_free(&expected);
}

void dgt_check_similar(const dg_image *a, const dg_image *b, const char *name, int tol, double max_fraction) {
    DGT_CHECK_MSG(compare_and_report(a, b, name, ".a", ".b", tol, max_fraction), "images %s differ", name);
}
