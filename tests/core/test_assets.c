/* DMGL's own assets are found from any working directory, through an
 * override, and refused for bad names. */
#include "dgtest.h"

#include <dmgl/dmgl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static int file_exists(const char *p) {
    struct stat st;
    return stat(p, &st) == 0 && S_ISREG(st.st_mode);
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    char path[4096];

    /* From the test's folder and from an unrelated one. */
    DGT_CHECK_OK(dg_asset_path("models/suzanne.obj", path, sizeof path));
    DGT_CHECK_MSG(path[0] == '/' && file_exists(path), "asset path %s", path);
    char here[4096];
    DGT_CHECK(getcwd(here, sizeof here) != NULL);
    DGT_CHECK(chdir("/") == 0);
    DGT_CHECK_OK(dg_asset_path("models/suzanne.obj", path, sizeof path));
    DGT_CHECK_MSG(file_exists(path), "from /: %s", path);
    dg_mesh_data md;
    DGT_CHECK_OK(dg_model_load(path, NULL, &md));
    DGT_CHECK_MSG(md.index_count == 3 * 3872, "Suzanne has %d indices, expected %d", (int)md.index_count, 3 * 3872);
    dg_mesh_data_free(&md);
    DGT_CHECK_OK(dg_asset_path("models/suzanne.glb", path, sizeof path));
    DGT_CHECK(file_exists(path));
    DGT_CHECK(chdir(here) == 0);

    /* Bad names and buffers. */
    DGT_CHECK_ERR(dg_asset_path(NULL, path, sizeof path), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_asset_path("", path, sizeof path), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_asset_path("models/suzanne.obj", NULL, 16), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_asset_path("models/suzanne.obj", path, 0), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_asset_path("models/suzanne.obj", path, 8), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK(strlen(path) < 8);
    DGT_CHECK_ERR(dg_asset_path("/etc/passwd", path, sizeof path), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_asset_path("../README.md", path, sizeof path), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_asset_path("models/../../README.md", path, sizeof path), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_asset_path("models/no_such_model.obj", path, sizeof path), DG_ERR_IO);
    DGT_CHECK_MSG(strstr(dg_last_error(), "no_such_model.obj") != NULL, "message: %s", dg_last_error());

    /* DMGL_ASSET_DIR overrides. */
    char dir[4096], sub[4200], file[4300];
    snprintf(dir, sizeof dir, "%s/assets-override", dgt_out_dir());
    snprintf(sub, sizeof sub, "%s/models", dir);
    mkdir(dir, 0755);
    mkdir(sub, 0755);
    snprintf(file, sizeof file, "%s/only_here.obj", sub);
    FILE *f = fopen(file, "w");
    DGT_CHECK(f != NULL);
    if (f) fclose(f);
    setenv("DMGL_ASSET_DIR", dir, 1);
    DGT_CHECK(!strcmp(dg_asset_dir(), dir));
    DGT_CHECK_OK(dg_asset_path("models/only_here.obj", path, sizeof path));
    DGT_CHECK_ERR(dg_asset_path("models/suzanne.obj", path, sizeof path), DG_ERR_IO);
    unsetenv("DMGL_ASSET_DIR");
    DGT_CHECK_ERR(dg_asset_path("models/only_here.obj", path, sizeof path), DG_ERR_IO);
    DGT_CHECK_OK(dg_asset_path("models/suzanne.obj", path, sizeof path));
    return dgt_end();
}
