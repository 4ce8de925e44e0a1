/* DMGL core: result codes, error reporting, logging.
 *
 * Every fallible DMGL call returns a dg_result. On failure the message of the
 * last error (per thread) is available from dg_last_error(), and the optional
 * log callback receives it as well. A failed call leaves the library usable.
 */
#ifndef DMGL_CORE_H
#define DMGL_CORE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#if defined(_WIN32) && defined(DMGL_SHARED_BUILD)
#define DG_API __declspec(dllexport)
#elif defined(__GNUC__)
#define DG_API __attribute__((visibility("default")))
#else
#define DG_API
#endif

#define DG_VERSION_MAJOR 0
#define DG_VERSION_MINOR 1
#define DG_VERSION_PATCH 0

/** Result of every fallible call. DG_OK is zero. */
typedef enum dg_result {
    DG_OK = 0,
    DG_ERR_INVALID_ARGUMENT, /**< NULL pointer, out-of-range value, NaN...   */
    DG_ERR_UNSUPPORTED,      /**< the context lacks a needed feature         */
    DG_ERR_OUT_OF_MEMORY,    /**< host or GL allocation failed               */
    DG_ERR_IO,               /**< file missing or unreadable                 */
    DG_ERR_FORMAT,           /**< corrupt or unknown file contents           */
    DG_ERR_GL,               /**< the GL reported an error                   */
    DG_ERR_NO_CONTEXT,       /**< no context could be created or is current  */
    DG_ERR_STATE,            /**< call not valid in the current state        */
    DG_ERR_CONTEXT_LOST      /**< the GL context was lost (a reset, destroyed behind DMGL,
                                  the surface gone): docs/guide/errors.md */
} dg_result;

typedef enum dg_log_level {
    DG_LOG_DEBUG = 0,
    DG_LOG_INFO,
    DG_LOG_WARN,
    DG_LOG_ERROR
} dg_log_level;

typedef void (*dg_log_fn)(dg_log_level level, const char *message, void *user);

/** Message of the last error raised on this thread ("" if none). */
DG_API const char *dg_last_error(void);
/** Result code of the last error raised on this thread (DG_OK if none). */
DG_API dg_result dg_last_error_code(void);
/** Forget the last error. */
DG_API void dg_clear_error(void);
/** Short constant name of a result code, e.g. "DG_ERR_UNSUPPORTED". */
DG_API const char *dg_result_string(dg_result result);

/** Route warnings and errors (and info/debug at or above min_level) to fn.
 *  fn == NULL restores the default, which prints warnings and errors to
 *  stderr. Set DMGL_LOG=debug|info|warn|error|off to change the default. */
DG_API void dg_set_log_callback(dg_log_fn fn, void *user, dg_log_level min_level);

/** Library version string, e.g. "0.1.0". */
DG_API const char *dg_version(void);

/** Folder of DMGL's own assets (models/suzanne.obj, ...), found whatever the
 *  working directory: $DMGL_ASSET_DIR when set, else share/dmgl beside the
 *  installed library (PREFIX/lib/../share/dmgl, wherever the prefix is),
 *  else the source tree's assets/ (a build-tree library), else the
 *  configured PREFIX/share/dmgl. Never NULL. */
DG_API const char *dg_asset_dir(void);
/** Full path of the asset `relative` (e.g. "models/suzanne.obj") in out.
 *  DG_ERR_IO when the file is not there (the message names the folders
 *  tried), DG_ERR_INVALID_ARGUMENT for NULL, empty, absolute or ".." paths
 *  or a buffer too small. */
DG_API dg_result dg_asset_path(const char *relative, char *out, size_t out_size);

#ifdef __cplusplus
}
#endif
#endif
