/* Where DMGL's own assets (the demo models) are: an override, the install
 * tree beside the library binary, the source tree, the configured install
 * prefix. None depends on the working directory. */
#if !defined(_WIN32) && !defined(__EMSCRIPTEN__)
#define _GNU_SOURCE 1 /* dladdr */
#include <dlfcn.h>
#endif
#include "core/internal.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#ifndef DMGL_SOURCE_ASSET_DIR
#define DMGL_SOURCE_ASSET_DIR ""
#endif
#ifndef DMGL_INSTALL_ASSET_DIR
#define DMGL_INSTALL_ASSET_DIR ""
#endif

static bool is_dir(const char *path) {
    struct stat st;
    return path && path[0] && stat(path, &st) == 0 && S_ISDIR(st.st_mode);
}

static bool is_file(const char *path) {
    struct stat st;
    return stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

/* <dir of the binary holding this code>/../share/dmgl: the installed
 * layout, wherever the prefix was moved ("" when not found). */
static const char *beside_binary(void) {
    static char path[4096];
    static int done;
    if (done) return path;
    done = 1;
#if !defined(_WIN32) && !defined(__EMSCRIPTEN__)
    Dl_info info;
    if (dladdr(path, &info) /* any address inside this binary */ && info.dli_fname && info.dli_fname[0] == '/') {
        /* lib/ or a multiarch lib/<triplet>/ */
        const char *slash = strrchr(info.dli_fname, '/');
        for (int up = 1; up <= 2 && !path[0]; ++up) {
            int n = snprintf(path, sizeof path, "%.*s/%s../share/dmgl", (int)(slash - info.dli_fname), info.dli_fname,
                             up == 2 ? "../" : "");
            if (n < 0 || (size_t)n >= sizeof path || !is_dir(path)) path[0] = '\0';
        }
    }
#endif
    return path;
}

const char *dg_asset_dir(void) {
    const char *env = getenv("DMGL_ASSET_DIR");
    if (env && env[0]) return env;
    const char *installed = beside_binary();
    if (installed[0]) return installed;
    if (is_dir(DMGL_SOURCE_ASSET_DIR)) return DMGL_SOURCE_ASSET_DIR;
    return DMGL_INSTALL_ASSET_DIR[0] ? DMGL_INSTALL_ASSET_DIR : "assets";
}

dg_result dg_asset_path(const char *relative, char *out, size_t out_size) {
    if (!relative || !relative[0] || !out || out_size == 0)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_asset_path: NULL or empty argument");
    out[0] = '\0';
    /* Assets are named inside the asset folder; never let a name climb out. */
    if (relative[0] == '/' || strstr(relative, ".."))
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_asset_path: \"%s\" must be relative, without \"..\"", relative);
    const char *dir = dg_asset_dir();
    int n = snprintf(out, out_size, "%s/%s", dir, relative);
    if (n < 0 || (size_t)n >= out_size) {
        out[0] = '\0';
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_asset_path: buffer of %zu bytes too small for \"%s/%s\"", out_size,
                        dir, relative);
    }
    if (!is_file(out))
        return dgi_fail(DG_ERR_IO, "dg_asset_path: \"%s\" not found in %s (set DMGL_ASSET_DIR to the folder with models/)",
                        relative, dir);
    return DG_OK;
}
