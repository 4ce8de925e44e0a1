/* GL-free parts of environment mapping: the documented lat-long, sphere
 * and cube mappings, the lat-long to cube conversion, and the face
 * cameras (a face camera's framebuffer must be the face's texel layout). */
#include "dgtest.h"
#include "dmgl/effect_envmap.h"

#include <stdlib.h>
#include <string.h>

static dg_vec3 random_dir(unsigned *seed) {
    for (;;) {
        float v[3];
        for (int k = 0; k < 3; ++k) {
            *seed = *seed * 1664525u + 1013904223u;
            v[k] = (float)(*seed >> 8) / (float)(1u << 24) * 2 - 1;
        }
        float l = sqrtf(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        if (l > 0.1f && l <= 1) return dg_v3(v[0] / l, v[1] / l, v[2] / l);
    }
}

static void test_latlong_mapping(void) {
    /* Pole +Y; phi from +X towards +Z; u = phi / 2pi, v = rho / pi (exact
     * up to float rounding: 1e-6). */
    struct { dg_vec3 d; float u, v; } cases[] = {
        {{1, 0, 0}, 0.0f, 0.5f},   {{0, 0, 1}, 0.25f, 0.5f}, {{-1, 0, 0}, 0.5f, 0.5f},
        {{0, 0, -1}, 0.75f, 0.5f}, {{0, 1, 0}, 0.0f, 0.0f},  {{0, -1, 0}, 0.0f, 1.0f},
        {{1, 1, 0}, 0.0f, 0.25f},  {{0, -1, -1}, 0.75f, 0.75f},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
        float u, v;
        dg_envmap_latlong_coords(cases[i].d, &u, &v);
        DGT_CHECK_NEAR(u, cases[i].u, 1e-6);
        DGT_CHECK_NEAR(v, cases[i].v, 1e-6);
    }
    unsigned seed = 7;
    for (int i = 0; i < 1000; ++i) {
        dg_vec3 d = random_dir(&seed);
        float u, v;
        dg_envmap_latlong_coords(dg_vec3_scale(d, 3.0f), &u, &v); /* length does not matter */
        DGT_CHECK(u >= 0 && u < 1 && v >= 0 && v <= 1);
        /* rho = acos(r.Y), phi = atan2(r.Z, r.X) */
        DGT_CHECK_NEAR(v * DG_PI, acosf(d.y), 1e-5);
        float phi = atan2f(d.z, d.x);
        DGT_CHECK_NEAR(cosf(u * 2 * DG_PI), cosf(phi), 1e-5);
        DGT_CHECK_NEAR(sinf(u * 2 * DG_PI), sinf(phi), 1e-5);
        dg_vec3 back = dg_envmap_latlong_direction(u, v);
        DGT_CHECK(dg_vec3_length(dg_vec3_sub(back, d)) < 1e-5f);
    }
}

static void test_sphere_mapping(void) {
    float s, t;
    dg_envmap_sphere_coords(dg_v3(0, 0, 1), &s, &t); /* straight back: the centre */
    DGT_CHECK_NEAR(s, 0.5, 1e-6);
    DGT_CHECK_NEAR(t, 0.5, 1e-6);
    dg_envmap_sphere_coords(dg_v3(1, 0, 0), &s, &t); /* m = 2 sqrt(2) */
    DGT_CHECK_NEAR(s, 0.5 + 1 / (2 * sqrt(2.0)), 1e-6);
    DGT_CHECK_NEAR(t, 0.5, 1e-6);
    dg_envmap_sphere_coords(dg_v3(0, 0.6f, -0.8f), &s, &t); /* m = 2 sqrt(0.36 + 0.04) */
    DGT_CHECK_NEAR(t, 0.5 + 0.6 / (2 * sqrt(0.4)), 1e-6);
}

/* Face and coordinates from the table in the OpenGL ES specification
 * (section "Cube Map Texture Selection"), written out independently. */
static int spec_face(dg_vec3 r, float *s, float *t) {
    float ax = fabsf(r.x), ay = fabsf(r.y), az = fabsf(r.z), sc, tc, ma;
    int f;
    if (ax >= ay && ax >= az) {
        if (r.x >= 0) f = 0, sc = -r.z, tc = -r.y;
        else f = 1, sc = r.z, tc = -r.y;
        ma = ax;
    } else if (ay >= az) {
        if (r.y >= 0) f = 2, sc = r.x, tc = r.z;
        else f = 3, sc = r.x, tc = -r.z;
        ma = ay;
    } else {
        if (r.z >= 0) f = 4, sc = r.x, tc = -r.y;
        else f = 5, sc = -r.x, tc = -r.y;
        ma = az;
    }
    *s = (sc / ma + 1) / 2;
    *t = (tc / ma + 1) / 2;
    return f;
}

static void test_cube_mapping_and_cameras(void) {
    unsigned seed = 11;
    for (int i = 0; i < 2000; ++i) {
        dg_vec3 d = random_dir(&seed);
        float s, t, es, et;
        dg_cube_face f = dg_envmap_cube_coords(d, &s, &t);
        int ef = spec_face(d, &es, &et);
        DGT_CHECK((int)f == ef);
        DGT_CHECK_NEAR(s, es, 1e-6);
        DGT_CHECK_NEAR(t, et, 1e-6);
        /* The face camera draws direction d at NDC (2s-1, 2t-1): GL rows grow
         * upwards like t, so the framebuffer is the face texel layout. */
        dg_vec3 c = dg_v3(0.5f, -1.0f, 2.0f);
        dg_mat4 view, proj;
        DGT_CHECK_OK(dg_envmap_face_camera(f, c, 0.1f, 10.0f, &view, &proj));
        dg_vec3 ndc = dg_mat4_transform_point(dg_mat4_mul(proj, view), dg_vec3_add(c, d));
        DGT_CHECK_NEAR(ndc.x, 2 * s - 1, 1e-4);
        DGT_CHECK_NEAR(ndc.y, 2 * t - 1, 1e-4);
        DGT_CHECK(ndc.z > -1 && ndc.z < 1);
    }
}

/* The converted faces hold, at each texel centre, the lat-long colour of
 * the texel's direction: with a map encoding phi and rho (R, G = cos, sin
 * phi; B = rho / pi) the decoded angles match the direction within 1.5
 * degrees (bilinear resampling of 8-bit colours, 2x2 supersampling). */
static void test_cube_from_latlong(void) {
    dg_image ll;
    DGT_CHECK_OK(dg_image_alloc(256, 128, 3, &ll));
    for (int y = 0; y < 128; ++y)
        for (int x = 0; x < 256; ++x) {
            float phi = 2 * DG_PI * (x + 0.5f) / 256, v = (y + 0.5f) / 128;
            uint8_t *p = dg_image_at(&ll, x, y);
            p[0] = (uint8_t)lrintf((0.5f + 0.5f * cosf(phi)) * 255);
            p[1] = (uint8_t)lrintf((0.5f + 0.5f * sinf(phi)) * 255);
            p[2] = (uint8_t)lrintf(v * 255);
        }
    dg_image faces[6];
    const int n = 32;
    DGT_CHECK_OK(dg_envmap_cube_from_latlong(&ll, n, faces));
    float max_phi = 0, max_rho = 0;
    for (int f = 0; f < 6; ++f) {
        DGT_CHECK(faces[f].width == n && faces[f].height == n && faces[f].channels == 3);
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                /* invert the spec table: texel (i, j) -> direction */
                float sc = 2 * (i + 0.5f) / n - 1, tc = 2 * (j + 0.5f) / n - 1;
                dg_vec3 d;
                switch (f) {
                case 0: d = dg_v3(1, -tc, -sc); break;
                case 1: d = dg_v3(-1, -tc, sc); break;
                case 2: d = dg_v3(sc, 1, tc); break;
                case 3: d = dg_v3(sc, -1, -tc); break;
                case 4: d = dg_v3(sc, -tc, 1); break;
                default: d = dg_v3(-sc, -tc, -1); break;
                }
                d = dg_vec3_normalize(d);
                const uint8_t *p = dg_image_at(&faces[f], i, j);
                float rho = acosf(d.y), got_rho = p[2] / 255.0f * DG_PI;
                float drho = fabsf(rho - got_rho);
                DGT_CHECK_MSG(drho < 1.5f * DG_PI / 180, "face %d texel %d,%d rho %.2f want %.2f", f, i, j,
                              got_rho * 180 / DG_PI, rho * 180 / DG_PI);
                if (drho > max_rho) max_rho = drho;
                if (sinf(rho) > 0.2f) {
                    float phi = atan2f(d.z, d.x), got = atan2f(p[1] / 127.5f - 1, p[0] / 127.5f - 1);
                    float dphi = fmodf(fabsf(phi - got), 2 * DG_PI);
                    if (dphi > DG_PI) dphi = 2 * DG_PI - dphi;
                    DGT_CHECK_MSG(dphi < 1.5f * DG_PI / 180, "face %d texel %d,%d phi %.2f want %.2f", f, i, j,
                                  got * 180 / DG_PI, phi * 180 / DG_PI);
                    if (dphi > max_phi) max_phi = dphi;
                }
            }
        dg_image_free(&faces[f]);
    }
    printf("cube from lat-long: max error phi %.2f rho %.2f deg\n", max_phi * 180 / DG_PI, max_rho * 180 / DG_PI);

    /* Channels follow the input; bad input is refused. */
    dg_image grey;
    DGT_CHECK_OK(dg_image_alloc(64, 32, 1, &grey));
    DGT_CHECK_OK(dg_envmap_cube_from_latlong(&grey, 8, faces));
    DGT_CHECK(faces[3].channels == 1);
    for (int f = 0; f < 6; ++f) dg_image_free(&faces[f]);
    DGT_CHECK_ERR(dg_envmap_cube_from_latlong(&grey, 0, faces), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_envmap_cube_from_latlong(&grey, -4, faces), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_envmap_cube_from_latlong(NULL, 8, faces), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_envmap_cube_from_latlong(&grey, 8, NULL), DG_ERR_INVALID_ARGUMENT);
    dg_image empty;
    memset(&empty, 0, sizeof empty);
    DGT_CHECK_ERR(dg_envmap_cube_from_latlong(&empty, 8, faces), DG_ERR_INVALID_ARGUMENT);
    dg_image_free(&grey);
    dg_image_free(&ll);

    dg_mat4 v, p;
    DGT_CHECK_ERR(dg_envmap_face_camera((dg_cube_face)6, dg_v3(0, 0, 0), 0.1f, 1, &v, &p), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_envmap_face_camera(DG_CUBE_POS_X, dg_v3(0, 0, 0), 0, 1, &v, &p), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_envmap_face_camera(DG_CUBE_POS_X, dg_v3(0, 0, 0), 2, 1, &v, &p), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_envmap_face_camera(DG_CUBE_POS_X, dg_v3(NAN, 0, 0), 0.1f, 1, &v, &p), DG_ERR_INVALID_ARGUMENT);
    DGT_CHECK_ERR(dg_envmap_face_camera(DG_CUBE_POS_X, dg_v3(0, 0, 0), 0.1f, 1, NULL, NULL), DG_ERR_INVALID_ARGUMENT);
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    test_latlong_mapping();
    test_sphere_mapping();
    test_cube_mapping_and_cameras();
    test_cube_from_latlong();
    return dgt_end();
}
