#include "scene.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#define DGS_MAX_SCENES 256
static const dgs_scene *g_scenes[DGS_MAX_SCENES];
static int g_count;

void dgs_register(const dgs_scene *s) {
    if (!s || !s->name || g_count == DGS_MAX_SCENES) return;
    for (int i = 0; i < g_count; ++i)
        if (!strcmp(g_scenes[i]->name, s->name)) return;
    g_scenes[g_count++] = s;
}

int dgs_count(void) { return g_count; }
const dgs_scene *dgs_get(int i) { return i >= 0 && i < g_count ? g_scenes[i] : NULL; }

const dgs_scene *dgs_find(const char *name) {
    for (int i = 0; i < g_count; ++i)
        if (!strcmp(g_scenes[i]->name, name)) return g_scenes[i];
    return NULL;
}

unsigned dgs_profile_bit(dg_profile p) {
    switch (p) {
    case DG_PROFILE_ES1: return DGS_ES1;
    case DG_PROFILE_ES2: return DGS_ES2;
    case DG_PROFILE_ES3: return DGS_ES3;
    default: return 0;
    }
}

dg_result dgs_load_suzanne(dg_context *ctx, const dgs_params *p, dg_mesh **out) {
    char path[4096];
    dg_result r;
    if (p && p->asset_dir) {
        snprintf(path, sizeof path, "%s/models/suzanne.obj", p->asset_dir);
    } else if ((r = dg_asset_path("models/suzanne.obj", path, sizeof path)) != DG_OK) {
        return r;
    }
    dg_model_load_desc d;
    memset(&d, 0, sizeof d);
    d.center_and_scale = true;
    dg_mesh_data md;
    r = dg_model_load(path, &d, &md);
    if (r != DG_OK) return r; /* a scene without its subject is a failure, not a sphere */
    /* The model looks 45 degrees down: turn her to face +Z, up +Y. */
    r = dg_mesh_data_transform(&md, dg_mat4_rotate(dg_v3(1, 0, 0), -DG_PI / 4));
    if (r == DG_OK) r = dg_mesh_create(ctx, &md, out);
    dg_mesh_data_free(&md);
    return r;
}

void dgs_orbit_camera(dg_context *ctx, const dgs_params *p, float yaw, float pitch, float distance) {
    if (p->controls) {
        yaw += p->controls->yaw;
        pitch += p->controls->pitch;
        if (p->controls->zoom > 0) distance *= p->controls->zoom;
        if (pitch > 1.5f) pitch = 1.5f;
        if (pitch < -1.5f) pitch = -1.5f;
    }
    dg_vec3 eye = dg_v3(distance * cosf(pitch) * sinf(yaw), distance * sinf(pitch), distance * cosf(pitch) * cosf(yaw));
    float aspect = p->height > 0 ? (float)p->width / (float)p->height : 1.0f;
    dg_set_camera_look_at(ctx, eye, dg_v3(0, 0, 0), dg_v3(0, 1, 0), 45.0f, aspect, 0.1f, 100.0f);
}

void dgs_reference_camera(dg_context *ctx, const dgs_params *p) { dgs_orbit_camera(ctx, p, 0.0f, 0.15f, 3.2f); }

dg_result dgs_reference_light(dg_context *ctx) {
    dg_light light;
    memset(&light, 0, sizeof light);
    light.direction = dg_v3(-0.5f, -0.6f, -0.7f);
    light.ambient = dg_v3(0.15f, 0.15f, 0.18f);
    return dg_set_light(ctx, &light);
}

dg_material dgs_reference_material(void) {
    dg_material m = dg_material_default();
    m.diffuse = dg_v4(0.85f, 0.55f, 0.3f, 1.0f);
    m.specular = dg_v3(0.5f, 0.5f, 0.5f);
    m.shininess = 40.0f;
    return m;
}

dg_mat4 dgs_reference_model(const dgs_params *p) { return dg_mat4_rotate(dg_v3(0, 1, 0), 0.6f * p->time - 0.35f); }

dg_draw_desc dgs_reference_draw(const dg_mesh *suzanne, const dg_material *m, const dgs_params *p) {
    dg_draw_desc d;
    memset(&d, 0, sizeof d);
    d.mesh = suzanne;
    d.material = m;
    d.model = dgs_reference_model(p);
    return d;
}

int dgs_mkdirs(const char *path) {
    char tmp[4096];
    snprintf(tmp, sizeof tmp, "%s", path);
    for (char *p = tmp + 1; *p; ++p)
        if (*p == '/') {
            *p = '\0';
            mkdir(tmp, 0755);
            *p = '/';
        }
    return mkdir(tmp, 0755) == 0 || errno == EEXIST ? 0 : -1;
}

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

double dgs_median(double *s, int n) {
    if (n <= 0) return 0;
    qsort(s, (size_t)n, sizeof *s, cmp_double);
    return n % 2 ? s[n / 2] : 0.5 * (s[n / 2 - 1] + s[n / 2]);
}

dg_result dgs_brick_images(dg_image *height, dg_image *colour) {
    const int n = 128;
    dg_result r = dg_image_alloc(n, n, 1, height);
    if (r == DG_OK) r = dg_image_alloc(n, n, 3, colour);
    if (r != DG_OK) return r;
    dg_image noise;
    r = dg_image_noise(n, n, 3, 11u, &noise);
    if (r != DG_OK) return r;
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            int row = y / 16, shift = (row & 1) ? 16 : 0;
            bool mortar = (y % 16) < 2 || ((x + shift) % 32) < 2;
            uint8_t nz = noise.pixels[y * n + x];
            height->pixels[y * n + x] = mortar ? 20 : (uint8_t)(170 + nz / 6);
            uint8_t *c = dg_image_at(colour, x, y);
            if (mortar) c[0] = c[1] = c[2] = 150;
            else {
                c[0] = (uint8_t)(150 + nz / 5);
                c[1] = (uint8_t)(70 + nz / 8);
                c[2] = (uint8_t)(50 + nz / 10);
            }
        }
    dg_image_free(&noise);
    return DG_OK;
}
