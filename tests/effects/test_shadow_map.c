/* Shadow mapping with PCF (shader backend), checked against the analytic
 * shadow of a sphere, seen by an orthographic camera looking straight
 * down, so each pixel centre is a known point X on the receiver.
 *
 * Directional light d: X is in the sphere's shadow iff the line X + s*d
 * passes within r of the centre c, i.e. q(X) = |(X-c) x d| < r (q is the
 * distance in the light's image plane, the plane the shadow map samples).
 * Point light L: iff the angle between X-L and c-L is below asin(r/|c-L|).
 *
 * The lit fraction f = (pixel - ambient) / direct is read back per pixel.
 * Tolerances (T = world size of a shadow-map texel at the receiver, N the
 * PCF box width in texels, N = 0 for hard edges):
 *   - fully dark (f <= 0.03) where q < r - h and fully lit (f >= 0.97)
 *     where q > r + h, h = (0.71 N + 0.75) T: the box reaches N/2 texels
 *     each way, sqrt(2) times that diagonally, and the caster's edge is
 *     quantised to texels (up to 0.71 texel off);
 *   - the centroid of the darkness (weights 1-f) is the analytic shadow
 *     centre within 0.5 T + 0.5 px (a box filter does not move a centroid);
 *   - the darkness integral is the analytic shadow area within 6 % (a box
 *     filter preserves area; texel staircase and tessellation do not quite);
 *   - PCF edge width: the area where 0.03 < f < 0.97 divided by the shadow
 *     perimeter, in texels. Hard edges: 0 (at most 0.15 for pixels that
 *     sample exactly on a texel edge). Box N: across an edge of direction a
 *     the N x N box projects to the sum of two uniform widths N|cos a| and
 *     N|sin a|; the expected width is the 3 %..97 % quantile distance of
 *     that sum averaged over a (computed below), within +-0.4 texel
 *     (texel staircase of the caster, pixel sampling). */
#include "dgtest.h"

#include <string.h>

#define W 128
#define H 128

static const float kAmbient = 0.2f, kKd = 0.8f, kHalf = 1.6f;
static dg_mat4 g_inv_vp;

static dg_vec3 pixel_world_xz(int x, int y) {
    float nx = (x + 0.5f) / W * 2 - 1, ny = 1 - (y + 0.5f) / H * 2;
    dg_vec4 p = dg_mat4_mul_vec4(g_inv_vp, dg_v4(nx, ny, 0, 1));
    return dg_v3(p.x / p.w, 0, p.z / p.w);
}

/* 3 %..97 % quantile distance of U(0,A) + U(0,B), averaged over edge
 * directions a with A = n|cos a|, B = n|sin a| (see the header comment). */
static double expected_band(int n) {
    double sum = 0;
    const int dirs = 90, steps = 4000;
    for (int k = 0; k < dirs; ++k) {
        double a = (k + 0.5) / dirs * DG_PI / 2;
        double A = n * fabs(cos(a)), B = n * fabs(sin(a)), len = A + B;
        double lo = -1, hi = -1, cdf = 0, ds = len / steps;
        for (int i = 0; i < steps; ++i) {
            double x = (i + 0.5) * ds; /* density of the sum: a trapezoid */
            double dens = (fmin(x, fmin(A, B)) - fmax(0.0, x - fmax(A, B))) ;
            dens = fmax(0.0, fmin(dens, fmin(A, B))) / (A * B > 1e-12 ? A * B : 1e-12);
            if (A * B <= 1e-12) dens = 1.0 / len;
            cdf += dens * ds;
            if (lo < 0 && cdf >= 0.03) lo = x;
            if (hi < 0 && cdf >= 0.97) hi = x;
        }
        sum += hi - lo;
    }
    return sum / dirs;
}

typedef struct scene {
    dg_context *ctx;
    dg_mesh *plane, *sphere, *ball;
} scene;

typedef struct result {
    int dark_bad, lit_bad, dark_n, lit_n;
    double cx, cz, area, band_area;
} result;

/* Light-space distance of X from the sphere's shadow axis, compared in the
 * same units as r (directional), or the equivalent distance at the
 * receiver for a point light (angle difference times the distance). */
static float shadow_q(const dg_light *l, dg_vec3 c, float r, dg_vec3 x, float *edge) {
    if (l->type == DG_LIGHT_DIRECTIONAL) {
        dg_vec3 d = dg_vec3_normalize(l->direction);
        *edge = r;
        return dg_vec3_length(dg_vec3_cross(dg_vec3_sub(x, c), d));
    }
    dg_vec3 a = dg_vec3_sub(x, l->position), b = dg_vec3_sub(c, l->position);
    float ang = acosf(fminf(1.0f, dg_vec3_dot(a, b) / (dg_vec3_length(a) * dg_vec3_length(b))));
    float cone = asinf(r / dg_vec3_length(b));
    float dist = dg_vec3_length(a);
    *edge = cone * dist;
    return ang * dist;
}

static dg_result run(scene *s, dg_shadow_map *map, const dg_light *light, dg_vec3 c, float r, float hw, bool curved,
                     const char *name, result *res) {
    dg_context *ctx = s->ctx;
    memset(res, 0, sizeof *res);
    dg_set_light(ctx, light);
    dg_shadow_caster casters[2] = {{.mesh = s->sphere, .model = dg_mat4_translate(c)},
                                   {.mesh = curved ? s->ball : s->plane}};
    if (curved) casters[1].model = dg_mat4_translate(dg_v3(0, -0.6f, 0));
    dg_shadow_view view;
    memset(&view, 0, sizeof view);
    view.center = dg_v3(0, 0.5f, 0);
    view.radius = 2.4f;
    dg_result rr = dg_shadow_map_render(map, &view, casters, 2);
    if (rr != DG_OK) return rr;
    DGT_CHECK_OK(dg_set_shadow_map(ctx, map));
    DGT_CHECK(dg_get_shadow_map(ctx) == map);
    dg_clear(ctx, 0, 0, 0, 1);
    dg_material mat = dg_material_default();
    mat.diffuse = dg_v4(kKd, kKd, kKd, 1);
    dg_draw_desc d;
    memset(&d, 0, sizeof d);
    d.mesh = casters[1].mesh; /* the receiver; the sphere casts but is not drawn */
    d.model = casters[1].model;
    d.material = &mat;
    DGT_CHECK_OK(dg_draw(ctx, &d));
    dg_image img = dgt_read(ctx);
    dgt_save(&img, name);
    DGT_CHECK_OK(dg_set_shadow_map(ctx, NULL));
    float px_world = 2 * kHalf / W;
    dg_vec3 ball_c = dg_v3(0, -0.6f, 0);
    int bad_report = 0;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            dg_vec3 X = pixel_world_xz(x, y);
            dg_vec3 n = dg_v3(0, 1, 0);
            if (curved) { /* the point of the ball (radius 1) under this pixel */
                float h2 = 1.0f - X.x * X.x - X.z * X.z;
                if (h2 < 0.25f) continue; /* near the ball's silhouette */
                X.y = ball_c.y + sqrtf(h2);
                n = dg_vec3_sub(X, ball_c);
            }
            dg_vec3 to_light = light->type == DG_LIGHT_DIRECTIONAL ? dg_vec3_normalize(dg_vec3_scale(light->direction, -1))
                                                                   : dg_vec3_normalize(dg_vec3_sub(light->position, X));
            float ndl = dg_vec3_dot(n, to_light);
            if (ndl < 0.3f) continue; /* the terminator: little direct light to measure */
            float px[4];
            dgt_pixel(&img, x, y, px);
            float direct = kKd * ndl;
            float base = kAmbient * kKd;
            if (base + direct > 1.0f) direct = 1.0f - base;
            float f = (px[1] - base) / direct;
            float edge, q = shadow_q(light, c, r, X, &edge);
            if (q < edge - hw) {
                ++res->dark_n;
                if (f > 0.03f) {
                    ++res->dark_bad;
                    if (bad_report++ < 4)
                        DGT_CHECK_MSG(0, "%s: pixel %d,%d should be dark: f = %.3f (q %.3f edge %.3f)", name, x, y, f, q, edge);
                }
            } else if (q > edge + hw) {
                ++res->lit_n;
                if (f < 0.97f) {
                    ++res->lit_bad;
                    if (bad_report++ < 4)
                        DGT_CHECK_MSG(0, "%s: pixel %d,%d should be lit: f = %.3f (q %.3f edge %.3f)", name, x, y, f, q, edge);
                }
            }
            if (!curved) {
                float w = 1.0f - (f < 0 ? 0 : f > 1 ? 1 : f);
                res->cx += w * X.x;
                res->cz += w * X.z;
                res->area += w * px_world * px_world;
                if (f > 0.03f && f < 0.97f) res->band_area += px_world * px_world;
            }
        }
    if (res->area > 0) res->cx /= res->area / (px_world * px_world), res->cz /= res->area / (px_world * px_world);
    dg_image_free(&img);
    return DG_OK;
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    dg_context *ctx = dgt_context(W, H);
    if (!ctx) return dgt_end();
    scene s;
    memset(&s, 0, sizeof s);
    s.ctx = ctx;

    dg_shadow_map *map = NULL;
    if (dg_context_backend(ctx) == DG_BACKEND_FIXED) {
        /* ES 1.1: shadow maps are unsupported with a clear message. */
        DGT_CHECK_ERR(dg_shadow_map_create(ctx, NULL, &map), DG_ERR_UNSUPPORTED);
        DGT_CHECK(strstr(dg_last_error(), "planar") != NULL);
        DGT_CHECK(map == NULL);
        DGT_CHECK_OK(dg_set_shadow_map(ctx, NULL));
        DGT_CHECK(dg_get_shadow_map(ctx) == NULL);
        dg_context_destroy(ctx);
        return dgt_end();
    }

    dg_mesh_data md;
    DGT_CHECK_OK(dg_mesh_data_plane(2 * kHalf, 1, 1, &md));
    DGT_CHECK_OK(dg_mesh_create(ctx, &md, &s.plane));
    dg_mesh_data_free(&md);
    DGT_CHECK_OK(dg_mesh_data_sphere(0.5f, 64, 32, &md));
    DGT_CHECK_OK(dg_mesh_create(ctx, &md, &s.sphere));
    dg_mesh_data_free(&md);
    DGT_CHECK_OK(dg_mesh_data_sphere(1.0f, 96, 48, &md));
    DGT_CHECK_OK(dg_mesh_create(ctx, &md, &s.ball));
    dg_mesh_data_free(&md);

    dg_mat4 view = dg_mat4_look_at(dg_v3(0, 5, 0), dg_v3(0, 0, 0), dg_v3(0, 0, -1));
    dg_mat4 proj = dg_mat4_ortho(-kHalf, kHalf, -kHalf, kHalf, 1.0f, 10.0f);
    DGT_CHECK_OK(dg_set_camera(ctx, view, proj));
    DGT_CHECK(dg_mat4_inverse(dg_mat4_mul(proj, view), &g_inv_vp));

    const float r = 0.5f;
    const dg_vec3 c = dg_v3(0, 1.0f, 0);
    const float px_world = 2 * kHalf / W;
    dg_light down, tilted, lamp;
    memset(&down, 0, sizeof down);
    down.type = DG_LIGHT_DIRECTIONAL;
    down.direction = dg_v3(0, -1, 0);
    down.ambient = dg_v3(kAmbient, kAmbient, kAmbient);
    tilted = down;
    tilted.direction = dg_v3(0.5f, -1.0f, 0.3f);
    lamp = down;
    lamp.type = DG_LIGHT_POINT;
    lamp.position = dg_v3(0, 4.0f, 0);

    dg_shadow_map_storage storages[2] = {DG_SHADOW_MAP_DEPTH_TEXTURE, DG_SHADOW_MAP_PACKED_RGBA8};
    for (int si = 0; si < 2; ++si) {
        const int width_list[4] = {0, 2, 3, 5}; /* 0: hard edges; 3 is the default */
        for (int ti = 0; ti < 4; ++ti) {
            int width = width_list[ti];
            dg_shadow_map_desc md2;
            memset(&md2, 0, sizeof md2);
            md2.size = 128;
            md2.storage = storages[si];
            md2.pcf_width = width == 3 ? 0 : width;
            md2.hard_edges = width == 0;
            map = NULL;
            DGT_CHECK_OK(dg_shadow_map_create(ctx, &md2, &map));
            if (!map) continue;
            dg_shadow_map_info info;
            DGT_CHECK_OK(dg_shadow_map_get_info(map, &info));
            DGT_CHECK(info.storage == storages[si] && info.pcf_width == width && info.size == 128 && !info.rendered);
            const float T = 2.0f * 2.4f / 128.0f; /* orthographic: texel = 2 radius / size */
            const float hw = (0.71f * (float)width + 0.75f) * T;
            char name[64];
            for (int li = 0; li < 2; ++li) {
                const dg_light *l = li == 0 ? &down : &tilted;
                snprintf(name, sizeof name, "shadow_map_%s_w%d_%s", si ? "packed" : "depth", width, li ? "tilted" : "down");
                result res;
                DGT_CHECK_OK(run(&s, map, l, c, r, hw, false, name, &res));
                DGT_CHECK_OK(dg_shadow_map_get_info(map, &info));
                DGT_CHECK(info.rendered && !info.perspective);
                DGT_CHECK_NEAR(info.texel_world, T, 1e-6);
                DGT_CHECK_MSG(res.dark_bad == 0 && res.lit_bad == 0 && res.dark_n > 300 && res.lit_n > 5000,
                              "%s: %d/%d dark and %d/%d lit pixels wrong", name, res.dark_bad, res.dark_n, res.lit_bad,
                              res.lit_n);
                /* analytic centre: where the ray through c meets y = 0 */
                dg_vec3 dn = l->direction;
                dg_vec3 centre = dg_vec3_add(c, dg_vec3_scale(dn, -c.y / dn.y));
                float cos_t = -dn.y / dg_vec3_length(dn);
                DGT_CHECK_MSG(fabs(res.cx - centre.x) <= 0.5 * T + 0.5 * px_world &&
                                  fabs(res.cz - centre.z) <= 0.5 * T + 0.5 * px_world,
                              "%s: shadow centre %.4f %.4f, analytic %.4f %.4f", name, res.cx, res.cz, centre.x,
                              centre.z);
                double area = DG_PI * r * r / cos_t; /* an ellipse with semi-axes r and r / cos */
                DGT_CHECK_MSG(fabs(res.area - area) <= 0.06 * area, "%s: shadow area %.4f, analytic %.4f", name, res.area,
                              area);
                double width_t = res.band_area * cos_t / (2 * DG_PI * r) / T;
                double mean = width ? expected_band(width) : 0.0;
                double lo = width ? mean - 0.4 : 0.0, hi = width ? mean + 0.4 : 0.15;
                DGT_CHECK_MSG(width_t >= lo && width_t <= hi, "%s: PCF edge width %.2f texels, expected %.2f..%.2f",
                              name, width_t, lo, hi);
                printf("%s: centre %.4f %.4f (analytic %.4f %.4f), area %.4f (%.4f), edge width %.2f texels (%.2f)\n",
                       name, res.cx, res.cz, centre.x, centre.z, res.area, area, width_t, mean);
            }
            if (width == 3) {
                /* Curved receiver: the sphere over a ball of radius 1, light from above. */
                snprintf(name, sizeof name, "shadow_map_%s_curved", si ? "packed" : "depth");
                result res;
                DGT_CHECK_OK(run(&s, map, &down, c, r, hw, true, name, &res));
                DGT_CHECK_MSG(res.dark_bad == 0 && res.lit_bad == 0 && res.dark_n > 300 && res.lit_n > 1500,
                              "%s: %d/%d dark and %d/%d lit pixels wrong", name, res.dark_bad, res.dark_n, res.lit_bad,
                              res.lit_n);
                /* Point light (perspective light camera) over the plane. */
                snprintf(name, sizeof name, "shadow_map_%s_point", si ? "packed" : "depth");
                dg_shadow_view v0;
                memset(&v0, 0, sizeof v0);
                float Tp = 0;
                {
                    /* the texel at the plane: depth 4 below the light along its axis */
                    float dist = 3.5f, half = asinf(2.4f / dist);
                    Tp = 4.0f * 2.0f * tanf(half) / 128.0f;
                }
                float hwp = (0.71f * 3.0f + 0.75f) * Tp;
                DGT_CHECK_OK(run(&s, map, &lamp, c, r, hwp, false, name, &res));
                DGT_CHECK_OK(dg_shadow_map_get_info(map, &info));
                DGT_CHECK(info.perspective);
                DGT_CHECK_MSG(res.dark_bad == 0 && res.lit_bad == 0 && res.dark_n > 300 && res.lit_n > 5000,
                              "%s: %d/%d dark and %d/%d lit pixels wrong", name, res.dark_bad, res.dark_n, res.lit_bad,
                              res.lit_n);
                DGT_CHECK_MSG(fabs(res.cx) <= 0.5 * Tp + 0.5 * px_world && fabs(res.cz) <= 0.5 * Tp + 0.5 * px_world,
                              "%s: shadow centre %.4f %.4f, analytic 0 0", name, res.cx, res.cz);
                double rho = 4.0 * tan(asin(r / 3.0)); /* the cone tangent to the sphere meets the plane */
                DGT_CHECK_MSG(fabs(res.area - DG_PI * rho * rho) <= 0.06 * DG_PI * rho * rho,
                              "%s: shadow area %.4f, analytic %.4f", name, res.area, DG_PI * rho * rho);
            }
            dg_shadow_map_destroy(map);
        }
    }

    /* Darkness: half the direct light stays in full shadow. */
    {
        dg_shadow_map_desc dd;
        memset(&dd, 0, sizeof dd);
        dd.size = 128;
        dd.darkness = 0.5f;
        map = NULL;
        DGT_CHECK_OK(dg_shadow_map_create(ctx, &dd, &map));
        DGT_CHECK_OK(dg_set_light(ctx, &down));
        dg_shadow_caster cs = {.mesh = s.sphere, .model = dg_mat4_translate(c)};
        dg_shadow_view v;
        memset(&v, 0, sizeof v);
        v.center = dg_v3(0, 0.5f, 0);
        v.radius = 2.4f;
        DGT_CHECK_OK(dg_shadow_map_render(map, &v, &cs, 1)); /* light NULL: the context's */
        DGT_CHECK_OK(dg_set_shadow_map(ctx, map));
        dg_clear(ctx, 0, 0, 0, 1);
        dg_material mat = dg_material_default();
        mat.diffuse = dg_v4(kKd, kKd, kKd, 1);
        dg_draw_desc d;
        memset(&d, 0, sizeof d);
        d.mesh = s.plane;
        d.material = &mat;
        DGT_CHECK_OK(dg_draw(ctx, &d));
        dg_image img = dgt_read(ctx);
        float px[4];
        dgt_pixel(&img, W / 2, H / 2, px);
        DGT_CHECK_NEAR(px[1], kAmbient * kKd + 0.5f * kKd, 2.0 / 255);
        dgt_pixel(&img, 4, 4, px);
        DGT_CHECK_NEAR(px[1], kAmbient * kKd + kKd, 2.0 / 255);
        dg_image_free(&img);
        /* no_shadow_map: this draw ignores the map (the centre is fully lit)
         * while it stays set for the others */
        d.no_shadow_map = true;
        dg_clear(ctx, 0, 0, 0, 1);
        DGT_CHECK_OK(dg_draw(ctx, &d));
        img = dgt_read(ctx);
        dgt_pixel(&img, W / 2, H / 2, px);
        DGT_CHECK_NEAR(px[1], kAmbient * kKd + kKd, 2.0 / 255);
        DGT_CHECK(dg_get_shadow_map(ctx) == map);
        dg_image_free(&img);
        d.no_shadow_map = false;
        /* combines with fog in one draw: linear 0..10 at eye depth 5 halves
         * the shadowed colour towards red */
        dg_fog fog;
        memset(&fog, 0, sizeof fog);
        fog.mode = DG_FOG_LINEAR;
        fog.color = dg_v3(1, 0, 0);
        fog.end = 10.0f;
        DGT_CHECK_OK(dg_set_fog(ctx, &fog));
        dg_clear(ctx, 0, 0, 0, 1);
        DGT_CHECK_OK(dg_draw(ctx, &d));
        DGT_CHECK_OK(dg_set_fog(ctx, NULL));
        img = dgt_read(ctx);
        dgt_pixel(&img, W / 2, H / 2, px);
        DGT_CHECK_NEAR(px[1], 0.5f * (kAmbient * kKd + 0.5f * kKd), 2.0 / 255);
        DGT_CHECK_NEAR(px[0], 0.5f * (kAmbient * kKd + 0.5f * kKd) + 0.5f, 2.0 / 255);
        dg_image_free(&img);
        /* unlit draws ignore the shadow map */
        d.unlit = true;
        dg_clear(ctx, 0, 0, 0, 1);
        DGT_CHECK_OK(dg_draw(ctx, &d));
        img = dgt_read(ctx);
        dgt_pixel(&img, W / 2, H / 2, px);
        DGT_CHECK_NEAR(px[1], kKd, 2.0 / 255);
        dg_image_free(&img);

        /* Bad input. */
        dg_shadow_view bad = v;
        bad.radius = 0;
        DGT_CHECK_ERR(dg_shadow_map_render(map, &bad, &cs, 1), DG_ERR_INVALID_ARGUMENT);
        bad = v;
        bad.center.x = NAN;
        DGT_CHECK_ERR(dg_shadow_map_render(map, &bad, &cs, 1), DG_ERR_INVALID_ARGUMENT);
        DGT_CHECK_ERR(dg_shadow_map_render(map, NULL, &cs, 1), DG_ERR_INVALID_ARGUMENT);
        DGT_CHECK_ERR(dg_shadow_map_render(map, &v, NULL, 1), DG_ERR_INVALID_ARGUMENT);
        DGT_CHECK_ERR(dg_shadow_map_render(map, &v, &cs, 0), DG_ERR_INVALID_ARGUMENT);
        DGT_CHECK_ERR(dg_shadow_map_render(NULL, &v, &cs, 1), DG_ERR_INVALID_ARGUMENT);
        dg_light inside = lamp;
        inside.position = dg_v3(0, 0.5f, 0); /* a point light inside the view sphere */
        bad = v;
        bad.light = &inside;
        DGT_CHECK_ERR(dg_shadow_map_render(map, &bad, &cs, 1), DG_ERR_INVALID_ARGUMENT);
        dg_light nan_light = down;
        nan_light.direction.y = NAN;
        bad.light = &nan_light;
        DGT_CHECK_ERR(dg_shadow_map_render(map, &bad, &cs, 1), DG_ERR_INVALID_ARGUMENT);
        dg_shadow_caster nanc = cs;
        nanc.model.m[5] = NAN;
        DGT_CHECK_ERR(dg_shadow_map_render(map, &v, &nanc, 1), DG_ERR_INVALID_ARGUMENT);
        DGT_CHECK_OK(dg_set_light(ctx, NULL));
        DGT_CHECK_ERR(dg_shadow_map_render(map, &v, &cs, 1), DG_ERR_STATE);
        const dg_shadow_map_desc bad_descs[6] = {
            {.size = 8}, {.size = 1 << 20}, {.pcf_width = 9}, {.darkness = 1.5f}, {.darkness = NAN},
            {.storage = (dg_shadow_map_storage)9}};
        for (int i = 0; i < 6; ++i) {
            dg_shadow_map *m2 = (dg_shadow_map *)&s; /* must be reset to NULL */
            DGT_CHECK_ERR(dg_shadow_map_create(ctx, &bad_descs[i], &m2), DG_ERR_INVALID_ARGUMENT);
            DGT_CHECK(m2 == NULL);
        }
        DGT_CHECK_ERR(dg_shadow_map_create(NULL, NULL, &map), DG_ERR_INVALID_ARGUMENT);
        DGT_CHECK_ERR(dg_set_shadow_map(NULL, NULL), DG_ERR_INVALID_ARGUMENT);
        map = dg_get_shadow_map(ctx);
        DGT_CHECK(map != NULL);
        /* destroying the map unsets it */
        dg_shadow_map_destroy(map);
        DGT_CHECK(dg_get_shadow_map(ctx) == NULL);
        dg_shadow_map_destroy(NULL);
        d.unlit = false;
        DGT_CHECK_OK(dg_set_light(ctx, &down));
        DGT_CHECK_OK(dg_draw(ctx, &d));
    }

    dg_mesh_destroy(s.plane);
    dg_mesh_destroy(s.sphere);
    dg_mesh_destroy(s.ball);
    dg_context_destroy(ctx);
    return dgt_end();
}
