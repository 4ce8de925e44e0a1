/* Bump mapping rendered on every profile.
 *
 * What each backend is compared with:
 *  - shader (es2, es3): per-pixel Blinn-Phong with the bumped normal,
 *    specular included, so a flat normal map must reproduce the plain lit
 *    draw, and a height ramp must give the analytic lighting of its tilted
 *    normal (diffuse and specular);
 *  - fixed (es1): DOT3 gives N.L without specular, so the reference is the
 *    same scene drawn without the bump map and without specular (Ks = 0,
 *    Gouraud), and the ramp is checked against the analytic diffuse term.
 */
#include "dgtest.h"

#include <string.h>

#define W 96
#define H 96

/* Test hook in src/effects/bump.c: cap the texture units the ES 1.1 chain sees. */
void dgi_bump_set_unit_limit(int units);

static const dg_vec3 kEye = {0, 0, 3};
static const float kFov = 30.0f; /* the 2x2 plane at distance 3 covers the view */

static bool g_fixed;

static dg_mesh *make_mesh(dg_context *ctx, dg_mesh_data *md) {
    dg_mesh *m = NULL;
    DGT_CHECK_OK(dg_mesh_create(ctx, md, &m));
    dg_mesh_data_free(md);
    return m;
}

static dg_image render(dg_context *ctx, const dg_draw_desc *d) {
    dg_clear(ctx, 0, 0, 0, 1);
    DGT_CHECK_OK(dg_draw(ctx, d));
    return dgt_read(ctx);
}

/* World point on the z = 0 plane seen through pixel (px, py), py from the top. */
static dg_vec3 plane_point(int px, int py) {
    float t = tanf(kFov * 0.5f * DG_PI / 180.0f);
    float x = ((px + 0.5f) / W * 2 - 1) * t, y = (1 - (py + 0.5f) / H * 2) * t;
    dg_vec3 d = dg_v3(x, y, -1);
    float s = kEye.z; /* eye (0,0,3) + s d hits z = 0 */
    return dg_vec3_add(kEye, dg_vec3_scale(d, s));
}

/* Blinn-Phong of render.h for a directional light. */
static dg_vec3 shade(dg_vec3 n, dg_vec3 l, dg_vec3 v, const dg_light *light, const dg_material *m, bool specular) {
    float ndl = dg_vec3_dot(n, l);
    dg_vec3 h = dg_vec3_normalize(dg_vec3_add(l, v));
    float spec = specular && ndl > 0 ? powf(fmaxf(dg_vec3_dot(n, h), 0), m->shininess) : 0;
    float d = fmaxf(ndl, 0);
    const float kd[3] = {m->diffuse.x, m->diffuse.y, m->diffuse.z}, ks[3] = {m->specular.x, m->specular.y, m->specular.z};
    const float la[3] = {light->ambient.x, light->ambient.y, light->ambient.z};
    const float ld[3] = {light->color.x, light->color.y, light->color.z};
    float c[3];
    for (int k = 0; k < 3; ++k) c[k] = fminf(la[k] * kd[k] + ld[k] * (kd[k] * d + ks[k] * spec), 1.0f);
    return dg_v3(c[0], c[1], c[2]);
}

/* Largest channel difference of two images, and the fraction of pixels
 * over tol. */
static int max_diff(const dg_image *a, const dg_image *b, int tol, double *frac) {
    dg_image_diff df;
    memset(&df, 0, sizeof df);
    dg_result r = dg_image_compare(a, b, tol, &df, NULL);
    DGT_CHECK_OK(r);
    if (frac) *frac = df.fraction_over;
    return df.max_abs;
}

/* The roof height map: rising 4/255 per texel to the ridge at the middle
 * column and falling after it, and rising 2/255 per texel towards the top. */
static dg_image roof_heights(void) {
    dg_image img;
    DGT_CHECK_OK(dg_image_alloc(64, 64, 1, &img));
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) img.pixels[y * 64 + x] = (uint8_t)(4 * (x < 32 ? x : 63 - x) + 2 * (63 - y));
    return img;
}

/* Check the ramp render: pixels whose uv is away from the ridge and the
 * borders must equal the analytic shading of the tangent-space normal
 * n = normalize(-s dh/dx, s dh/dy, 1) of its half, taken to world space by
 * the model's tangent frame (T, B, N). uv_of maps a world point to uv. */
typedef struct ramp_case {
    const char *name;
    dg_mat4 model;
    dg_vec3 t, b, n; /* world tangent frame of the plane */
} ramp_case;

static void check_ramp(const dg_image *img, const ramp_case *rc, const dg_light *light, const dg_material *m,
                       float strength, float tol) {
    dg_mat4 inv;
    DGT_CHECK(dg_mat4_inverse(rc->model, &inv));
    dg_vec3 l = dg_vec3_normalize(dg_vec3_scale(light->direction, -1));
    float gx = strength * 4.0f / 255.0f, gy = strength * -2.0f / 255.0f;
    int checked = 0, bad = 0, half_n[2] = {0, 0};
    float worst = 0, half_sum[2] = {0, 0};
    for (int py = 4; py < H; py += 6)
        for (int px = 4; px < W; px += 6) {
            dg_vec3 p = plane_point(px, py);
            dg_vec3 o = dg_mat4_transform_point(inv, p); /* object space: plane y = 0 after the x rotation */
            float u = (o.x + 1) * 0.5f, v = (-o.z + 1) * 0.5f;
            /* texels 30..33 around the ridge and the border texels are mixed */
            if (u < 0.06f || u > 0.94f || v < 0.06f || v > 0.94f || fabsf(u - 0.5f) < 0.06f) continue;
            float sx = u < 0.5f ? gx : -gx;
            dg_vec3 nt = dg_vec3_normalize(dg_v3(-sx, gy, 1));
            dg_vec3 nw = dg_vec3_normalize(dg_vec3_add(dg_vec3_add(dg_vec3_scale(rc->t, nt.x), dg_vec3_scale(rc->b, nt.y)),
                                                       dg_vec3_scale(rc->n, nt.z)));
            dg_vec3 view = dg_vec3_normalize(dg_vec3_sub(kEye, p));
            dg_vec3 c = shade(nw, l, view, light, m, !g_fixed);
            float rgba[4];
            dgt_pixel(img, px, py, rgba);
            half_sum[u < 0.5f] += rgba[0];
            half_n[u < 0.5f]++;
            float e = fmaxf(fabsf(rgba[0] - c.x), fmaxf(fabsf(rgba[1] - c.y), fabsf(rgba[2] - c.z)));
            if (e > worst) worst = e;
            if (e > tol) {
                if (bad < 4)
                    DGT_CHECK_MSG(0, "%s: pixel %d,%d (uv %.2f %.2f): %.4f %.4f %.4f, expected %.4f %.4f %.4f", rc->name,
                                  px, py, u, v, rgba[0], rgba[1], rgba[2], c.x, c.y, c.z);
                ++bad;
            }
            ++checked;
        }
    DGT_CHECK_MSG(bad == 0, "%s: %d of %d pixels off by more than %.1f/255 (worst %.1f/255)", rc->name, bad, checked,
                  tol * 255, worst * 255);
    DGT_CHECK_MSG(checked > 100, "%s: only %d pixels checked", rc->name, checked);
    /* the two roof halves must look different (the light comes from the
     * right): guards against a map that is ignored */
    if (half_n[0] && half_n[1]) {
        float l0 = half_sum[0] / half_n[0], l1 = half_sum[1] / half_n[1];
        DGT_CHECK_MSG(fabsf(l0 - l1) > 0.1f, "%s: roof halves %.3f and %.3f look alike", rc->name, l0, l1);
    }
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);
    dg_context *ctx = dgt_context(W, H);
    if (!ctx) return dgt_end();
    g_fixed = dg_context_backend(ctx) == DG_BACKEND_FIXED;
    DGT_CHECK_OK(dg_set_camera_look_at(ctx, kEye, dg_v3(0, 0, 0), dg_v3(0, 1, 0), kFov, 1.0f, 0.5f, 10.0f));

    /* A 2x2 plane facing +Z: u along +X, v along +Y (tangent +X, bitangent +Y). */
    const dg_mat4 face_camera = dg_mat4_rotate(dg_v3(1, 0, 0), DG_PI * 0.5f);
    dg_mesh_data md;
    DGT_CHECK_OK(dg_mesh_data_plane(2.0f, 16, 1.0f, &md));
    dg_mesh *plane = make_mesh(ctx, &md);
    DGT_CHECK_OK(dg_mesh_data_sphere(0.8f, 48, 32, &md));
    dg_mesh *sphere = make_mesh(ctx, &md);

    uint8_t white[4] = {255, 255, 255, 255}, tan_[4] = {200, 160, 120, 255};
    dg_image checker;
    DGT_CHECK_OK(dg_image_checker(64, 64, 4, white, tan_, &checker));
    dg_texture *base = NULL;
    DGT_CHECK_OK(dg_texture_from_image(ctx, &checker, NULL, &base));
    dg_image_free(&checker);

    /* Flat and roof bump maps, both generated through dg_bumpmap_create. */
    dg_image flat_h;
    DGT_CHECK_OK(dg_image_alloc(32, 32, 1, &flat_h));
    memset(flat_h.pixels, 90, 32 * 32);
    dg_bumpmap_desc bd;
    memset(&bd, 0, sizeof bd);
    bd.height_map = &flat_h;
    bd.gen.strength = 30.0f;
    dg_bumpmap *flat = NULL;
    DGT_CHECK_OK(dg_bumpmap_create(ctx, &bd, &flat));
    DGT_CHECK(dg_bumpmap_normal_map(flat) != NULL);
    dg_image roof_h = roof_heights();
    const float kStrength = 40.0f;
    bd.height_map = &roof_h;
    bd.gen.strength = kStrength;
    bd.gen.edge = DG_BUMP_EDGE_CLAMP;
    dg_bumpmap *roof = NULL;
    DGT_CHECK_OK(dg_bumpmap_create(ctx, &bd, &roof));

    dg_light dir;
    memset(&dir, 0, sizeof dir);
    dir.type = DG_LIGHT_DIRECTIONAL;
    dir.direction = dg_v3(-0.3f, -0.4f, -1.0f);
    dir.color = dg_v3(1, 1, 1);
    dir.ambient = dg_v3(0.15f, 0.1f, 0.1f);
    dg_light pt;
    memset(&pt, 0, sizeof pt);
    pt.type = DG_LIGHT_POINT;
    pt.position = dg_v3(0.4f, 0.3f, 1.2f);
    pt.constant_attenuation = 1.0f;
    pt.linear_attenuation = 0.4f;
    pt.color = dg_v3(1, 1, 1);
    pt.ambient = dg_v3(0.2f, 0.2f, 0.25f);

    dg_material mat = dg_material_default();
    mat.diffuse = dg_v4(0.9f, 0.6f, 0.35f, 1.0f);
    mat.specular = dg_v3(0.4f, 0.4f, 0.4f);
    mat.shininess = 24.0f;
    /* fixed reference: the same material without specular (DOT3 has none) */
    dg_material mat_ref = mat;
    if (g_fixed) mat_ref.specular = dg_v3(0, 0, 0);

    dg_draw_desc d;
    memset(&d, 0, sizeof d);
    dg_draw_desc ref;

    /* 1. A constant height map gives the same image as no bump map.
     * Tolerances: shader 1/255 (the flat texel decodes to exactly (0,0,1);
     * only float rounding differs). Fixed: the plane is flat, so DOT3 of the
     * interpolated light vector equals Gouraud's interpolated N.L up to the
     * 8-bit encoding of the vector and the normal map: 3/255; on the sphere
     * the clamp at the terminator differs (DOT3 clamps the interpolated
     * value, Gouraud each vertex), so 99% of pixels within 3/255 and none
     * over 12/255. The point light exercises attenuation (per vertex on both
     * pipelines; products of interpolants differ slightly on es1). */
    /* A grey, emissive material: on es1 its diffuse colour is folded into
     * the light vector and the emission added by its own stage. A darker
     * coloured one fits the one-stage multiply-add. */
    dg_material grey_em = dg_material_default();
    grey_em.diffuse = dg_v4(0.7f, 0.7f, 0.7f, 1.0f);
    grey_em.emission = dg_v3(0.1f, 0.05f, 0.0f);
    grey_em.specular = dg_v3(0.3f, 0.3f, 0.3f);
    dg_material dark = mat;
    dark.diffuse = dg_v4(0.6f, 0.5f, 0.3f, 1.0f);
    const struct {
        const char *name;
        dg_mesh *mesh;
        dg_mat4 model;
        const dg_light *light;
        bool textured;
        const dg_material *mat;
    } flat_cases[] = {
        {"plane_directional", plane, face_camera, &dir, false, &mat},
        {"plane_point_textured", plane, face_camera, &pt, true, &mat},
        {"plane_point_grey_emissive", plane, face_camera, &pt, false, &grey_em},
        {"plane_directional_grey_emissive", plane, face_camera, &dir, true, &grey_em},
        {"plane_directional_dark", plane, face_camera, &dir, true, &dark},
        {"sphere_directional_textured", sphere, dg_mat4_rotate(dg_v3(0, 1, 0), 0.7f), &dir, true, &mat},
        {"sphere_point", sphere, dg_mat4_identity(), &pt, false, &mat},
    };
    for (size_t i = 0; i < sizeof flat_cases / sizeof flat_cases[0]; ++i) {
        DGT_CHECK_OK(dg_set_light(ctx, flat_cases[i].light));
        dg_material m = *flat_cases[i].mat, mr = m;
        if (g_fixed) mr.specular = dg_v3(0, 0, 0);
        m.texture = mr.texture = flat_cases[i].textured ? base : NULL;
        memset(&d, 0, sizeof d);
        d.mesh = flat_cases[i].mesh;
        d.model = flat_cases[i].model;
        d.material = &m;
        d.bump = flat;
        ref = d;
        ref.bump = NULL;
        ref.material = &mr;
        dg_image a = render(ctx, &d), b = render(ctx, &ref);
        double frac = 0;
        bool is_sphere = flat_cases[i].mesh == sphere;
        int md_ = max_diff(&a, &b, 3, &frac);
        char name[128];
        snprintf(name, sizeof name, "bump_flat_%s", flat_cases[i].name);
        dgt_save(&a, name);
        strcat(name, "_ref");
        dgt_save(&b, name);
        if (!g_fixed) {
            DGT_CHECK_MSG(md_ <= 1, "%s: flat bump map vs none differ by %d/255 (tol 1)", flat_cases[i].name, md_);
        } else if (!is_sphere) {
            DGT_CHECK_MSG(md_ <= 3, "%s: flat DOT3 vs Gouraud diffuse differ by %d/255 (tol 3)", flat_cases[i].name, md_);
        } else {
            DGT_CHECK_MSG(frac <= 0.01 && md_ <= 12, "%s: flat DOT3 vs Gouraud diffuse: %.2f%% over 3/255, max %d/255",
                          flat_cases[i].name, frac * 100, md_);
        }
        dg_image_free(&a);
        dg_image_free(&b);
    }

    /* 2. The roof ramp: analytic lighting of the tilted normal, in several
     * tangent frames: the plane as is, turned 90 degrees about its normal
     * (the tangent follows the model matrix), and mirrored in x (the
     * bitangent sign follows the model's handedness).
     * Tolerance: the normal map stores each component to 1/254 and is
     * bilinearly filtered (exact inside a constant region); the shader
     * evaluates the formula in fp32: 2/255 (llvmpipe: within 1/255). The
     * fixed backend also rounds the light vector to 8 bits and the DOT3 unit
     * computes 4 (a - 0.5)(b - 0.5) with a half-step bias: 4/255
     * (llvmpipe: within 2/255). */
    DGT_CHECK_OK(dg_set_light(ctx, &dir));
    dg_material rm = dg_material_default();
    rm.diffuse = dg_v4(0.8f, 0.75f, 0.7f, 1.0f);
    rm.specular = dg_v3(0.35f, 0.35f, 0.35f); /* shader: checked; es1: ignored by DOT3 */
    rm.shininess = 12.0f;
    ramp_case cases[3] = {
        {"ramp", face_camera, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}},
        {"ramp_turned", dg_mat4_mul(dg_mat4_rotate(dg_v3(0, 0, 1), DG_PI * 0.5f), face_camera), {0, 1, 0}, {-1, 0, 0},
         {0, 0, 1}},
        {"ramp_mirrored", dg_mat4_mul(dg_mat4_scale(dg_v3(-1, 1, 1)), face_camera), {-1, 0, 0}, {0, 1, 0}, {0, 0, 1}},
    };
    for (int i = 0; i < 3; ++i) {
        memset(&d, 0, sizeof d);
        d.mesh = plane;
        d.model = cases[i].model;
        d.material = &rm;
        d.bump = roof;
        dg_image img = render(ctx, &d);
        char name[64];
        snprintf(name, sizeof name, "bump_%s", cases[i].name);
        dgt_save(&img, name);
        check_ramp(&img, &cases[i], &dir, &rm, kStrength, (g_fixed ? 4.0f : 2.0f) / 255.0f);
        dg_image_free(&img);
    }

    /* 3. The bump map combines with fog (one draw): a flat map under fog
     * equals the fogged draw without it (same tolerances as 1). And the
     * material's base texture can be left out. */
    {
        dg_fog fog;
        memset(&fog, 0, sizeof fog);
        fog.mode = DG_FOG_LINEAR;
        fog.color = dg_v3(0.3f, 0.5f, 0.7f);
        fog.start = 2.0f;
        fog.end = 4.5f;
        DGT_CHECK_OK(dg_set_fog(ctx, &fog));
        dg_material m = mat, mr = mat_ref;
        m.texture = mr.texture = base;
        memset(&d, 0, sizeof d);
        d.mesh = plane;
        d.model = face_camera;
        d.material = &m;
        d.bump = flat;
        ref = d;
        ref.bump = NULL;
        ref.material = &mr;
        dg_image a = render(ctx, &d), b = render(ctx, &ref);
        int e = max_diff(&a, &b, 3, NULL);
        DGT_CHECK_MSG(e <= (g_fixed ? 3 : 1), "bump + fog vs fog: %d/255", e);
        float c[4];
        dgt_pixel(&a, W / 2, H / 2, c);
        DGT_CHECK_MSG(fabsf(c[2] - c[0]) > 0.05f, "fog did not apply to the bump-mapped draw");
        dg_image_free(&a);
        dg_image_free(&b);
        DGT_CHECK_OK(dg_set_fog(ctx, NULL));

        /* no_base_texture: same as the untextured material */
        dg_bumpmap_desc nb;
        memset(&nb, 0, sizeof nb);
        nb.normal_map = dg_bumpmap_normal_map(flat);
        nb.no_base_texture = true;
        dg_bumpmap *flat_nb = NULL;
        DGT_CHECK_OK(dg_bumpmap_create(ctx, &nb, &flat_nb));
        d.bump = flat_nb;
        mr.texture = NULL;
        a = render(ctx, &d);
        b = render(ctx, &ref);
        e = max_diff(&a, &b, 3, NULL);
        DGT_CHECK_MSG(e <= (g_fixed ? 3 : 1), "no_base_texture vs untextured: %d/255", e);
        dg_image_free(&a);
        dg_image_free(&b);
        dg_bumpmap_destroy(flat_nb);
    }

    /* 3b. All shading effects on one draw: bump map + projector (modulate)
     * + environment map (half strength) + fog. A flat map changes nothing
     * (tolerances as in 1: shader 1/255; es1 3/255 against the same
     * combination without bump map and without specular). On the shader
     * backend the roof map must also change the reflection, not only the
     * diffuse term: with the light off (Kd = 0, no specular) the image
     * still differs between the roof halves through the envmap alone. */
    {
        dg_image faces[6];
        static const uint8_t face_rgb[6][3] = {{230, 40, 40}, {40, 200, 40}, {40, 40, 230},
                                               {220, 220, 40}, {40, 210, 210}, {210, 40, 210}};
        for (int f = 0; f < 6; ++f) {
            DGT_CHECK_OK(dg_image_alloc(16, 16, 3, &faces[f]));
            for (int i = 0; i < 16 * 16; ++i) memcpy(faces[f].pixels + 3 * i, face_rgb[f], 3);
        }
        dg_envmap_desc ed;
        memset(&ed, 0, sizeof ed);
        ed.kind = DG_ENVMAP_CUBE;
        ed.faces = faces;
        ed.strength = 0.5f;
        dg_envmap *env = NULL;
        DGT_CHECK_OK(dg_envmap_create(ctx, &ed, &env));
        for (int f = 0; f < 6; ++f) dg_image_free(&faces[f]);
        dg_image slide;
        uint8_t sa[4] = {255, 255, 255, 255}, sb[4] = {120, 200, 255, 255};
        DGT_CHECK_OK(dg_image_checker(32, 32, 4, sa, sb, &slide));
        dg_texture *slide_tex = NULL;
        DGT_CHECK_OK(dg_texture_from_image(ctx, &slide, NULL, &slide_tex));
        dg_image_free(&slide);
        dg_projector_desc pd;
        memset(&pd, 0, sizeof pd);
        pd.position = dg_v3(0.5f, 0.5f, 3.0f);
        pd.target = dg_v3(0, 0, 0);
        pd.fovy_deg = 25.0f;
        pd.aspect = 1.0f;
        pd.slide = slide_tex;
        dg_projector *proj = NULL;
        DGT_CHECK_OK(dg_projector_create(ctx, &pd, &proj));
        dg_fog fog;
        memset(&fog, 0, sizeof fog);
        fog.mode = DG_FOG_LINEAR;
        fog.color = dg_v3(0.3f, 0.5f, 0.7f);
        fog.start = 2.0f;
        fog.end = 5.0f;
        DGT_CHECK_OK(dg_set_fog(ctx, &fog));
        DGT_CHECK_OK(dg_set_light(ctx, &dir));
        dg_material m = mat, mr = mat;
        m.texture = mr.texture = base;
        if (g_fixed) mr.specular = dg_v3(0, 0, 0);
        memset(&d, 0, sizeof d);
        d.mesh = sphere;
        d.material = &m;
        d.bump = flat;
        d.projector = proj;
        d.envmap = env;
        ref = d;
        ref.bump = NULL;
        ref.material = &mr;
        dg_image a = render(ctx, &d), b = render(ctx, &ref);
        dgt_save(&a, "bump_combined_flat");
        int e = max_diff(&a, &b, 3, NULL);
        DGT_CHECK_MSG(e <= (g_fixed ? 3 : 1), "bump + projector + envmap + fog, flat map vs none: %d/255", e);
        dg_image_free(&a);
        dg_image_free(&b);
        if (!g_fixed) {
            dg_material black = dg_material_default();
            black.diffuse = dg_v4(0, 0, 0, 1);
            DGT_CHECK_OK(dg_set_fog(ctx, NULL));
            memset(&d, 0, sizeof d);
            d.mesh = plane;
            d.model = face_camera;
            d.material = &black;
            d.envmap = env;
            ref = d;
            d.bump = roof;
            a = render(ctx, &d);
            b = render(ctx, &ref);
            dgt_save(&a, "bump_envmap_roof");
            float l[4], r[4], f[4];
            dgt_pixel(&a, W / 4, H / 2, l);
            dgt_pixel(&a, 3 * W / 4, H / 2, r);
            dgt_pixel(&b, W / 4, H / 2, f);
            DGT_CHECK_MSG(fabsf(l[0] - r[0]) + fabsf(l[1] - r[1]) + fabsf(l[2] - r[2]) > 0.1f,
                          "roof halves reflect alike: %.3f %.3f %.3f vs %.3f %.3f %.3f", l[0], l[1], l[2], r[0], r[1],
                          r[2]);
            DGT_CHECK_MSG(fabsf(l[0] - f[0]) + fabsf(l[1] - f[1]) + fabsf(l[2] - f[2]) > 0.1f,
                          "the bump map does not change the reflection");
            dg_image_free(&a);
            dg_image_free(&b);
        }
        DGT_CHECK_OK(dg_set_fog(ctx, NULL));
        dg_projector_destroy(proj);
        dg_texture_destroy(slide_tex);
        dg_envmap_destroy(env);
    }

    /* 4. Meshes without tangents or uvs draw without error: a zero tangent
     * gets a perpendicular of the normal, so a flat map still matches the
     * plain draw (tolerances as in 1); without uvs every pixel samples the
     * same texel. */
    {
        DGT_CHECK_OK(dg_mesh_data_plane(2.0f, 16, 1.0f, &md));
        for (uint32_t i = 0; i < md.vertex_count; ++i) {
            memset(md.vertices[i].tangent, 0, sizeof md.vertices[i].tangent);
            md.vertices[i].uv[0] = md.vertices[i].uv[1] = 0.0f;
        }
        dg_mesh *bare = make_mesh(ctx, &md);
        memset(&d, 0, sizeof d);
        d.mesh = bare;
        d.model = face_camera;
        d.material = &mat;
        d.bump = flat;
        ref = d;
        ref.bump = NULL;
        ref.material = &mat_ref;
        dg_image a = render(ctx, &d), b = render(ctx, &ref);
        int e = max_diff(&a, &b, 3, NULL);
        DGT_CHECK_MSG(e <= (g_fixed ? 3 : 1), "mesh without tangents/uvs, flat map: %d/255", e);
        dg_image_free(&a);
        dg_image_free(&b);
        d.bump = roof; /* uv (0,0) samples one corner texel: a uniform colour */
        dg_material diffuse_only = mat;
        diffuse_only.specular = dg_v3(0, 0, 0); /* the highlight would vary across the plane */
        d.material = &diffuse_only;
        a = render(ctx, &d);
        float c0[4], c1[4];
        dgt_pixel(&a, 10, 10, c0);
        dgt_pixel(&a, W - 10, H - 10, c1);
        DGT_CHECK_NEAR(c0[0], c1[0], 3.0 / 255);
        dg_image_free(&a);
        dg_mesh_destroy(bare);
    }

    /* 5. ES 1.1 with few texture units: a point light with ambient, a
     * coloured diffuse colour and a base texture need DOT3, multiply-add
     * (Ld*Kd N.L + La*Kd), x attenuation, x texture = 4 stages. With 3
     * units the attenuation is folded into the light vector and the ambient
     * attenuated once at the mesh centre (an approximation: within 6/255 of
     * the exact chain here, where the attenuation varies by 20% over the
     * plane and La*Kd is up to 0.15); with 2 units the draw fails with
     * DG_ERR_UNSUPPORTED and the library stays usable. */
    if (g_fixed) {
        DGT_CHECK_OK(dg_set_light(ctx, &pt));
        dg_material m = dark;
        m.texture = base;
        memset(&d, 0, sizeof d);
        d.mesh = plane;
        d.model = face_camera;
        d.material = &m;
        d.bump = flat;
        dg_image exact = render(ctx, &d);
        dgi_bump_set_unit_limit(3);
        dg_image folded = render(ctx, &d);
        double frac = 0;
        int e = max_diff(&exact, &folded, 1, &frac);
        DGT_CHECK_MSG(e <= 6 && frac > 0.1, "3-unit fallback vs exact chain: %d/255 (tol 6), %.0f%% differ", e,
                      frac * 100);
        dgi_bump_set_unit_limit(2);
        dg_clear(ctx, 0, 0, 0, 1);
        DGT_CHECK_ERR(dg_draw(ctx, &d), DG_ERR_UNSUPPORTED);
        /* an untextured grey material under a directional light without
         * ambient fits in one unit: DOT3 alone */
        dgi_bump_set_unit_limit(1);
        dg_light bare_l = dir;
        bare_l.ambient = dg_v3(0, 0, 0);
        DGT_CHECK_OK(dg_set_light(ctx, &bare_l));
        dg_material grey = dg_material_default();
        d.material = &grey;
        DGT_CHECK_OK(dg_draw(ctx, &d));
        dgi_bump_set_unit_limit(0);
        d.bump = NULL;
        DGT_CHECK_OK(dg_draw(ctx, &d));
        dg_image_free(&exact);
        dg_image_free(&folded);
    }

    /* 6. Errors. */
    {
        dg_bumpmap *b = (dg_bumpmap *)ctx; /* must be cleared on failure */
        dg_bumpmap_desc e;
        memset(&e, 0, sizeof e);
        DGT_CHECK_ERR(dg_bumpmap_create(ctx, &e, NULL), DG_ERR_INVALID_ARGUMENT);
        DGT_CHECK_ERR(dg_bumpmap_create(NULL, &bd, &b), DG_ERR_INVALID_ARGUMENT);
        DGT_CHECK(b == NULL);
        DGT_CHECK_ERR(dg_bumpmap_create(ctx, NULL, &b), DG_ERR_INVALID_ARGUMENT);
        DGT_CHECK_ERR(dg_bumpmap_create(ctx, &e, &b), DG_ERR_INVALID_ARGUMENT); /* neither map */
        e.height_map = &roof_h;
        e.normal_map = dg_bumpmap_normal_map(roof);
        DGT_CHECK_ERR(dg_bumpmap_create(ctx, &e, &b), DG_ERR_INVALID_ARGUMENT); /* both */
        e.normal_map = NULL;
        e.gen.strength = NAN;
        DGT_CHECK_ERR(dg_bumpmap_create(ctx, &e, &b), DG_ERR_INVALID_ARGUMENT);
        e.gen.strength = 1.0f;
        dg_image empty = roof_h;
        empty.width = 0;
        e.height_map = &empty;
        DGT_CHECK_ERR(dg_bumpmap_create(ctx, &e, &b), DG_ERR_INVALID_ARGUMENT);
        empty = roof_h;
        empty.pixels = NULL;
        DGT_CHECK_ERR(dg_bumpmap_create(ctx, &e, &b), DG_ERR_INVALID_ARGUMENT);
        /* a single-channel texture is not a normal map */
        dg_texture_desc td;
        memset(&td, 0, sizeof td);
        td.width = td.height = 4;
        td.format = DG_FORMAT_R8;
        dg_texture *r8 = NULL;
        DGT_CHECK_OK(dg_texture_create(ctx, &td, &r8));
        memset(&e, 0, sizeof e);
        e.normal_map = r8;
        DGT_CHECK_ERR(dg_bumpmap_create(ctx, &e, &b), DG_ERR_INVALID_ARGUMENT);
        dg_texture_destroy(r8);
        if (dg_context_caps(ctx)->cube_map) {
            td.type = DG_TEXTURE_CUBE;
            td.format = DG_FORMAT_RGBA8;
            dg_texture *cube = NULL;
            DGT_CHECK_OK(dg_texture_create(ctx, &td, &cube));
            e.normal_map = cube;
            DGT_CHECK_ERR(dg_bumpmap_create(ctx, &e, &b), DG_ERR_INVALID_ARGUMENT);
            dg_texture_destroy(cube);
        }
        DGT_CHECK(b == NULL);
        dg_bumpmap_destroy(NULL);
        DGT_CHECK(dg_bumpmap_normal_map(NULL) == NULL);

        /* objects of another context */
        dg_context_desc cd;
        memset(&cd, 0, sizeof cd);
        cd.profile = dgt_profile();
        cd.width = cd.height = 16;
        dg_context *other = NULL;
        DGT_CHECK_OK(dg_context_create(&cd, &other));
        if (other) {
            dg_bumpmap *foreign = NULL;
            memset(&e, 0, sizeof e);
            e.height_map = &flat_h;
            DGT_CHECK_OK(dg_bumpmap_create(other, &e, &foreign));
            dg_bumpmap_desc x;
            memset(&x, 0, sizeof x);
            x.normal_map = dg_bumpmap_normal_map(foreign);
            DGT_CHECK_ERR(dg_bumpmap_create(ctx, &x, &b), DG_ERR_INVALID_ARGUMENT);
            DGT_CHECK_OK(dg_context_make_current(ctx));
            DGT_CHECK_OK(dg_set_light(ctx, &dir));
            memset(&d, 0, sizeof d);
            d.mesh = plane;
            d.model = face_camera;
            d.bump = foreign;
            DGT_CHECK_ERR(dg_draw(ctx, &d), DG_ERR_INVALID_ARGUMENT);
            dg_bumpmap_destroy(foreign);
            dg_context_destroy(other);
            DGT_CHECK_OK(dg_context_make_current(ctx));
        }
        /* still usable */
        memset(&d, 0, sizeof d);
        d.mesh = plane;
        d.model = face_camera;
        d.bump = roof;
        DGT_CHECK_OK(dg_draw(ctx, &d));
    }

    dg_image_free(&flat_h);
    dg_image_free(&roof_h);
    dg_bumpmap_destroy(flat);
    dg_bumpmap_destroy(roof);
    dg_texture_destroy(base);
    dg_mesh_destroy(plane);
    dg_mesh_destroy(sphere);
    dg_context_destroy(ctx);
    return dgt_end();
}
