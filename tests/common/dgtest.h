/* Minimal test harness: checks that count, a context per profile, image
 * comparison that writes actual/expected/diff PNGs on failure.
 *
 *   int main(int argc, char **argv) {
 *       dgt_begin(argc, argv);          // parses --profile es1|es2|es3
 *       DGT_CHECK(1 + 1 == 2);
 *       return dgt_end();               // prints "N passed, N failed"
 *   }
 */
#ifndef DMGL_DGTEST_H
#define DMGL_DGTEST_H

#include <math.h>
#include <stdio.h>

#include "dmgl/core.h"

#ifdef __cplusplus
extern "C" {
#endif

void dgt_begin(int argc, char **argv);
int dgt_end(void);
/* The profile named on the command line ("es1", "es2", "es3") or NULL. */
const char *dgt_profile_name(void);
void dgt_record(int ok, const char *file, int line, const char *fmt, ...);
/* Directory for test output (DMGL_TEST_OUT, default "test-out"). */
const char *dgt_out_dir(void);
/* Write text to the file name in the output directory; its path in a static
 * buffer, NULL when the file cannot be written. */
const char *dgt_write_text_file(const char *name, const char *text);
/* Path of one of DMGL's assets (dg_asset_dir(), e.g. "models/suzanne.obj"),
 * in a static buffer (two alternate, so two may be used in one call). */
const char *dgt_asset_path(const char *relative);
/* Path of a reference image (DMGL_REFERENCE_DIR), in a static buffer. */
const char *dgt_reference_path(const char *relative);

#define DGT_CHECK(cond) dgt_record(!!(cond), __FILE__, __LINE__, "%s", #cond)
#define DGT_CHECK_MSG(cond, ...) dgt_record(!!(cond), __FILE__, __LINE__, __VA_ARGS__)
#define DGT_CHECK_NEAR(a, b, tol)                                                          \
    do {                                                                                   \
        double dgt_a_ = (double)(a), dgt_b_ = (double)(b), dgt_t_ = (double)(tol);         \
        dgt_record(fabs(dgt_a_ - dgt_b_) <= dgt_t_, __FILE__, __LINE__,                    \
                   "%s = %.6g vs %s = %.6g (tol %.3g)", #a, dgt_a_, #b, dgt_b_, dgt_t_);   \
    } while (0)
#define DGT_CHECK_OK(expr)                                                                 \
    do {                                                                                   \
        dg_result dgt_r_ = (expr);                                                         \
        dgt_record(dgt_r_ == DG_OK, __FILE__, __LINE__, "%s -> %s (%s)", #expr,            \
                   dg_result_string(dgt_r_), dg_last_error());                             \
    } while (0)
#define DGT_CHECK_ERR(expr, code)                                                          \
    do {                                                                                   \
        dg_result dgt_r_ = (expr);                                                         \
        dgt_record(dgt_r_ == (code), __FILE__, __LINE__, "%s -> %s, expected %s", #expr,   \
                   dg_result_string(dgt_r_), dg_result_string(code));                      \
    } while (0)

#ifdef __cplusplus
}
#endif
#endif

#ifndef DMGL_DGTEST_GL_H
#define DMGL_DGTEST_GL_H
#include "dmgl/context.h"
#include "dmgl/image.h"
#include "dmgl/math.h"
#include "dmgl/mesh.h"
#include "dmgl/model.h"
#include "dmgl/render.h"
#include "dmgl/texture.h"
#include "dmgl/effects.h"
/* A headless context of the profile named by --profile (default es3) with a
 * w x h default framebuffer. Fails the test (and returns NULL) if none. */
dg_context *dgt_context(int width, int height);
/* The same with `samples` anti-aliasing samples (dg_context_desc.samples).
 * dgt_context asks for 1: tests compare exact pixels, so the library's
 * default of 4 is never used by a test unless it asks for it here. */
dg_context *dgt_context_samples(int width, int height, int samples);
dg_profile dgt_profile(void);
/* Read the whole bound framebuffer. */
dg_image dgt_read(dg_context *ctx);
/* RGBA of pixel (x, y) of an image, y from the TOP. */
void dgt_pixel(const dg_image *img, int x, int y, float rgba[4]);
/* Compare img with the reviewed reference tests/reference/<name>.png.
 * Passes when both hold: every channel of every pixel within max_abs
 * (0..255) and the RMSE (0..1 scale) within max_rmse. On failure (or with
 * no reference) writes <out>/<name>.actual.png, .expected.png and
 * .diff.png. DMGL_UPDATE_REFERENCES=1 rewrites the reference instead. */
void dgt_check_reference(const dg_image *img, const char *name, int max_abs, double max_rmse);
/* Compare two images (e.g. two backends) with the same rule, writing
 * <name>.a.png / .b.png / .diff.png on failure. */
void dgt_check_similar(const dg_image *a, const dg_image *b, const char *name, int tol, double max_fraction);
/* Save an image into the test output directory as <name>.png. */
void dgt_save(const dg_image *img, const char *name);
#endif
