/* Environment mapping: lat-long, sphere and cube maps (static or rendered
 * from the scene every frame), reflection on both backends and a sky
 * background from the same map. Conventions in include/dmgl/effect_envmap.h. */
#include "effects/envmap/envmap_internal.h"
#include "core/backend_ops.h"

#include <math.h>
#include <string.h>

/* ---- mappings (GL-free) ------------------------------------------------- */

void dg_envmap_latlong_coords(dg_vec3 d, float *u, float *v) {
    float len = dg_vec3_length(d);
    float uu = 0, vv = 0.5f;
    if (len > 0 && dgi_finite(len)) {
        d = dg_vec3_scale(d, 1.0f / len);
        float phi = atan2f(d.z, d.x); /* Blinn-Newell in the map frame (X, Z, Y) */
        float rho = acosf(dgi_clampf(d.y, -1.0f, 1.0f));
        uu = phi / ENV_TWO_PI;
        if (uu < 0) uu += 1.0f;
        if (uu >= 1.0f) uu -= 1.0f;
        vv = rho / DG_PI;
    }
    if (u) *u = uu;
    if (v) *v = vv;
}

dg_vec3 dg_envmap_latlong_direction(float u, float v) {
    float phi = u * ENV_TWO_PI, rho = v * DG_PI;
    return dg_v3(sinf(rho) * cosf(phi), cosf(rho), sinf(rho) * sinf(phi));
}

void dg_envmap_sphere_coords(dg_vec3 r, float *s, float *t) {
    float m = 2.0f * sqrtf(r.x * r.x + r.y * r.y + (r.z + 1.0f) * (r.z + 1.0f));
    if (!(m > 1e-6f)) m = 1e-6f;
    if (s) *s = r.x / m + 0.5f;
    if (t) *t = r.y / m + 0.5f;
}

/* The OpenGL cube-map face selection and face coordinates. */
dg_cube_face dg_envmap_cube_coords(dg_vec3 d, float *s, float *t) {
    float ax = fabsf(d.x), ay = fabsf(d.y), az = fabsf(d.z);
    dg_cube_face f;
    float sc, tc, ma;
    if (ax >= ay && ax >= az) {
        f = d.x >= 0 ? DG_CUBE_POS_X : DG_CUBE_NEG_X;
        ma = ax;
        sc = d.x >= 0 ? -d.z : d.z;
        tc = -d.y;
    } else if (ay >= az) {
        f = d.y >= 0 ? DG_CUBE_POS_Y : DG_CUBE_NEG_Y;
        ma = ay;
        sc = d.x;
        tc = d.y >= 0 ? d.z : -d.z;
    } else {
        f = d.z >= 0 ? DG_CUBE_POS_Z : DG_CUBE_NEG_Z;
        ma = az;
        sc = d.z >= 0 ? d.x : -d.x;
        tc = -d.y;
    }
    if (!(ma > 0)) ma = 1.0f;
    if (s) *s = 0.5f * (sc / ma + 1.0f);
    if (t) *t = 0.5f * (tc / ma + 1.0f);
    return f;
}

/* Inverse of dg_envmap_cube_coords: the (unnormalised) direction of face
 * coordinates s, t in 0..1. */
static dg_vec3 cube_direction(int face, float s, float t) {
    float sc = 2.0f * s - 1.0f, tc = 2.0f * t - 1.0f;
    switch (face) {
    case DG_CUBE_POS_X: return dg_v3(1, -tc, -sc);
    case DG_CUBE_NEG_X: return dg_v3(-1, -tc, sc);
    case DG_CUBE_POS_Y: return dg_v3(sc, 1, tc);
    case DG_CUBE_NEG_Y: return dg_v3(sc, -1, -tc);
    case DG_CUBE_POS_Z: return dg_v3(sc, -tc, 1);
    default: return dg_v3(-sc, -tc, -1);
    }
}

dg_result dg_envmap_face_camera(dg_cube_face face, dg_vec3 c, float znear, float zfar, dg_mat4 *view, dg_mat4 *proj) {
    DGI_CHECK_ARG((unsigned)face <= DG_CUBE_NEG_Z, "dg_envmap_face_camera", "face out of range");
    DGI_CHECK_ARG(view || proj, "dg_envmap_face_camera", "view and proj are NULL");
    DGI_CHECK_ARG(dgi_finite(c.x) && dgi_finite(c.y) && dgi_finite(c.z), "dg_envmap_face_camera",
                  "centre has NaN or Inf");
    DGI_CHECK_ARG(dgi_finite(znear) && dgi_finite(zfar) && znear > 0 && zfar > znear, "dg_envmap_face_camera",
                  "need 0 < znear < zfar");
    /* The GL spec's face orientation: the framebuffer of this camera (rows
     * bottom to top) is the face's texel layout (t grows with row). */
    static const float axis[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    static const float up[6][3] = {{0, -1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}, {0, -1, 0}, {0, -1, 0}};
    dg_vec3 target = dg_v3(c.x + axis[face][0], c.y + axis[face][1], c.z + axis[face][2]);
    if (view) *view = dg_mat4_look_at(c, target, dg_v3(up[face][0], up[face][1], up[face][2]));
    if (proj) *proj = dg_mat4_perspective(0.5f * DG_PI, 1.0f, znear, zfar);
    return DG_OK;
}

static bool image_ok(const dg_image *img) {
    return img && img->pixels && img->width > 0 && img->height > 0 &&
           (img->channels == 1 || img->channels == 3 || img->channels == 4);
}

/* Bilinear sample of a lat-long image at (u, v) (v from the top): u wraps,
 * v clamps; out gets img->channels values 0..255. */
static void latlong_sample(const dg_image *img, float u, float v, float *out) {
    int w = img->width, h = img->height, c = img->channels;
    float x = u * (float)w - 0.5f, y = v * (float)h - 0.5f;
    float fx = floorf(x), fy = floorf(y);
    float ax = x - fx, ay = y - fy;
    int x0 = (int)fx, y0 = (int)fy;
    int xs[2] = {((x0 % w) + w) % w, (((x0 + 1) % w) + w) % w};
    int ys[2] = {y0 < 0 ? 0 : y0 >= h ? h - 1 : y0, y0 + 1 < 0 ? 0 : y0 + 1 >= h ? h - 1 : y0 + 1};
    for (int k = 0; k < c; ++k) {
        float p00 = dg_image_at(img, xs[0], ys[0])[k], p10 = dg_image_at(img, xs[1], ys[0])[k];
        float p01 = dg_image_at(img, xs[0], ys[1])[k], p11 = dg_image_at(img, xs[1], ys[1])[k];
        out[k] = (p00 * (1 - ax) + p10 * ax) * (1 - ay) + (p01 * (1 - ax) + p11 * ax) * ay;
    }
}

/* Bilinear sample of the lat-long image in direction d. */
void dgi_envmap_latlong_sample_dir(const dg_image *img, dg_vec3 d, float *out) {
    float u, v;
    dg_envmap_latlong_coords(d, &u, &v);
    latlong_sample(img, u, v, out);
}

static int next_pot(int v) {
    int p = 1;
    while (p < v && p < (1 << 24)) p <<= 1;
    return p;
}
static bool is_pot(int v) { return v > 0 && (v & (v - 1)) == 0; }

dg_result dg_envmap_cube_from_latlong(const dg_image *src, int size, dg_image faces[6]) {
    DGI_CHECK_ARG(faces, "dg_envmap_cube_from_latlong", "faces is NULL");
    for (int f = 0; f < 6; ++f) memset(&faces[f], 0, sizeof faces[f]);
    DGI_CHECK_ARG(image_ok(src), "dg_envmap_cube_from_latlong", "lat-long image is NULL or empty");
    /* the six faces within the image pixel budget: an absurd size is
     * refused here, not converted for seconds into gigabytes */
    if (size <= 0 || 6 * (uint64_t)size * (uint64_t)size > dg_image_pixel_budget())
        return dgi_fail(DG_ERR_INVALID_ARGUMENT,
                        "dg_envmap_cube_from_latlong: face size %d: six faces of it exceed the image pixel budget of %llu",
                        size, (unsigned long long)dg_image_pixel_budget());
    /* Supersample where one face texel spans several source texels (a face
     * covers 90 degrees, a quarter of the image width). */
    int k = (int)ceilf((float)src->width / 4.0f / (float)size);
    k = k < 1 ? 1 : k > 4 ? 4 : k;
    int c = src->channels;
    for (int f = 0; f < 6; ++f) {
        dg_result r = dg_image_alloc(size, size, c, &faces[f]);
        if (r != DG_OK) {
            for (int g = 0; g < f; ++g) dg_image_free(&faces[g]);
            return r;
        }
        for (int j = 0; j < size; ++j)
            for (int i = 0; i < size; ++i) {
                float acc[4] = {0, 0, 0, 0}, px[4];
                for (int sj = 0; sj < k; ++sj)
                    for (int si = 0; si < k; ++si) {
                        float s = ((float)i + ((float)si + 0.5f) / (float)k) / (float)size;
                        float t = ((float)j + ((float)sj + 0.5f) / (float)k) / (float)size;
                        dgi_envmap_latlong_sample_dir(src, cube_direction(f, s, t), px);
                        for (int q = 0; q < c; ++q) acc[q] += px[q];
                    }
                /* Face images are stored as seen in dg_texture_cube_from_images:
                 * row j is t = (j + 0.5) / size (t grows downwards). */
                uint8_t *dst = dg_image_at(&faces[f], i, j);
                for (int q = 0; q < c; ++q) dst[q] = (uint8_t)dgi_clampf(acc[q] / (float)(k * k) + 0.5f, 0, 255);
            }
    }
    return DG_OK;
}

/* Bilinear resize of a lat-long image (u wraps) to w x h. */
static dg_result latlong_resize(const dg_image *src, int w, int h, dg_image *out) {
    dg_result r = dg_image_alloc(w, h, src->channels, out);
    if (r != DG_OK) return r;
    float px[4];
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            latlong_sample(src, ((float)x + 0.5f) / (float)w, ((float)y + 0.5f) / (float)h, px);
            uint8_t *d = dg_image_at(out, x, y);
            for (int q = 0; q < src->channels; ++q) d[q] = (uint8_t)dgi_clampf(px[q] + 0.5f, 0, 255);
        }
    return DG_OK;
}

/* ---- creation ----------------------------------------------------------- */

static bool mip_ok(const dg_context *ctx, int w, int h) { return ctx->caps.npot || (is_pot(w) && is_pot(h)); }

static dg_result make_cube_from_faces(dg_context *ctx, const dg_image *faces, dg_texture **out) {
    dg_texture_desc td;
    memset(&td, 0, sizeof td);
    td.type = DG_TEXTURE_CUBE;
    td.wrap = DG_WRAP_CLAMP;
    td.mipmaps = mip_ok(ctx, faces[0].width, faces[0].width);
    return dg_texture_cube_from_images(ctx, faces, &td, out);
}

static dg_result check_faces(const dg_image *faces) {
    for (int f = 0; f < 6; ++f) {
        if (!image_ok(&faces[f]))
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_envmap_create: cube face %d is NULL, empty or has %d channels",
                            f, faces[f].channels);
        if (faces[f].width != faces[f].height)
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_envmap_create: cube face %d is not square (%dx%d)", f,
                            faces[f].width, faces[f].height);
        if (faces[f].width != faces[0].width)
            return dgi_fail(DG_ERR_INVALID_ARGUMENT,
                            "dg_envmap_create: cube faces differ in size (face 0 is %d, face %d is %d)", faces[0].width,
                            f, faces[f].width);
    }
    return DG_OK;
}

/* The cube map of a CUBE envmap (85 lines: the shared checks, then one
 * short branch per source: texture, faces, lat-long image, dynamic). */
static dg_result create_cube(dg_context *ctx, const dg_envmap_desc *d, dg_envmap *env) {
    const dg_caps *caps = &ctx->caps;
    bool cube_ok = caps->cube_map && (!dgi_is_fixed(ctx) || caps->cube_map_texgen);
    if (!cube_ok)
        return dgi_fail(DG_ERR_UNSUPPORTED, "dg_envmap_create: cube maps need %s on this context",
                        dgi_is_fixed(ctx) ? "GL_OES_texture_cube_map (with its reflection texgen)" : "cube map textures");
    int sources = (d->faces != NULL) + (d->image != NULL) + (d->texture != NULL) + (d->dynamic ? 1 : 0);
    if (sources != 1)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT,
                        "dg_envmap_create: a cube map needs exactly one of faces, image, texture or dynamic (%d given)",
                        sources);
    env->sample = SAMPLE_CUBE;
    if (d->texture) {
        if (d->texture->ctx != ctx)
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_envmap_create: the texture belongs to another context");
        if (d->texture->type != DG_TEXTURE_CUBE)
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_envmap_create: a CUBE envmap needs a cube texture");
        env->tex = d->texture;
        return DG_OK;
    }
    env->owns_tex = true;
    if (d->faces) {
        dg_result r = check_faces(d->faces);
        if (r != DG_OK) return r;
        return make_cube_from_faces(ctx, d->faces, &env->tex);
    }
    int max = caps->max_cube_map_size;
    if (d->image) {
        if (!image_ok(d->image))
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_envmap_create: lat-long image is NULL, empty or has a bad channel count");
        int size = d->size;
        if (size == 0) { /* the default fits the context and the budget; a size asked for is never clamped */
            size = next_pot(d->image->width / 4 > 1 ? d->image->width / 4 : 1);
            while (size > 1 && (size > max || 6 * (uint64_t)size * (uint64_t)size > dg_image_pixel_budget())) size /= 2;
        }
        if (size < 0 || size > max)
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_envmap_create: cube size %d out of range 1..%d (the context's largest cube map)",
                            d->size, max);
        dg_image faces[6];
        dg_result r = dg_envmap_cube_from_latlong(d->image, size, faces);
        if (r != DG_OK) return r;
        r = make_cube_from_faces(ctx, faces, &env->tex);
        for (int f = 0; f < 6; ++f) dg_image_free(&faces[f]);
        return r;
    }
    /* dynamic */
    if (!d->draw_scene) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_envmap_create: a dynamic cube map needs draw_scene");
    if (!caps->fbo)
        return dgi_fail(DG_ERR_UNSUPPORTED, "dg_envmap_create: dynamic cube maps need framebuffer objects on this context");
    int size = d->size ? d->size : ENV_DEFAULT_DYNAMIC_SIZE;
    int rb_max = caps->max_renderbuffer_size > 0 && caps->max_renderbuffer_size < max ? caps->max_renderbuffer_size : max;
    if (size <= 0 || size > rb_max)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_envmap_create: dynamic cube size %d out of range 1..%d", size, rb_max);
    if (6 * (uint64_t)size * (uint64_t)size > dg_image_pixel_budget())
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_envmap_create: dynamic cube size %d: six faces exceed the image pixel budget of %llu",
                        size, (unsigned long long)dg_image_pixel_budget());
    if (!caps->npot && !is_pot(size))
        return dgi_fail(DG_ERR_UNSUPPORTED, "dg_envmap_create: dynamic cube size %d is not a power of two (no NPOT here)",
                        size);
    float zn = d->znear != 0 ? d->znear : 0.05f, zf = d->zfar != 0 ? d->zfar : 100.0f;
    if (!(dgi_finite(zn) && dgi_finite(zf) && zn > 0 && zf > zn))
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_envmap_create: need 0 < znear < zfar (got %g, %g)", (double)zn,
                        (double)zf);
    if (!(dgi_finite(d->clear_color.x) && dgi_finite(d->clear_color.y) && dgi_finite(d->clear_color.z) &&
          dgi_finite(d->clear_color.w)))
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_envmap_create: clear_color has NaN or Inf");
    env->dynamic = true;
    env->draw_scene = d->draw_scene;
    env->user = d->user;
    env->znear = zn;
    env->zfar = zf;
    env->clear_color = d->clear_color;
    dg_texture_desc td;
    memset(&td, 0, sizeof td);
    td.type = DG_TEXTURE_CUBE;
    td.width = td.height = size;
    td.wrap = DG_WRAP_CLAMP;
    td.render_target = true;
    dg_result r = dg_texture_create(ctx, &td, &env->tex);
    if (r != DG_OK) return r;
    dg_render_target_desc rd;
    memset(&rd, 0, sizeof rd);
    rd.cube = env->tex;
    return dg_render_target_create(ctx, &rd, &env->rt);
}

static dg_result create_2d(dg_context *ctx, const dg_envmap_desc *d, dg_envmap *env) {
    bool latlong = d->kind == DG_ENVMAP_LATLONG;
    if ((d->image != NULL) + (d->texture != NULL) != 1 || d->faces || d->dynamic)
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_envmap_create: a %s map needs exactly one of image or texture",
                        latlong ? "lat-long" : "sphere");
    if (d->texture) {
        if (d->texture->ctx != ctx)
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_envmap_create: the texture belongs to another context");
        if (d->texture->type != DG_TEXTURE_2D)
            return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_envmap_create: a %s map needs a 2D texture",
                            latlong ? "lat-long" : "sphere");
        if (latlong && dgi_is_fixed(ctx))
            return dgi_fail(DG_ERR_UNSUPPORTED,
                            "dg_envmap_create: a lat-long texture needs the shader backend (the fixed backend converts "
                            "lat-long images on the CPU: pass desc.image)");
        env->tex = d->texture;
        env->sample = latlong ? SAMPLE_LATLONG : SAMPLE_SPHERE;
        return DG_OK;
    }
    const dg_image *img = d->image;
    if (!image_ok(img))
        return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_envmap_create: image is NULL, empty or has a bad channel count");
    env->owns_tex = true;
    if (latlong && dgi_is_fixed(ctx)) {
        if (ctx->caps.cube_map && ctx->caps.cube_map_texgen) {
            dg_envmap_desc cd = *d;
            cd.kind = DG_ENVMAP_CUBE;
            return create_cube(ctx, &cd, env);
        }
        /* No cube maps: an eye-space sphere map resampled when the camera turns. */
        dg_result r = dg_image_copy(img, &env->latlong);
        if (r != DG_OK) return r;
        env->sample = SAMPLE_SPHERE;
        env->scratch->sphere_rgba = dgi_malloc((size_t)ENV_FALLBACK_SPHERE_SIZE * ENV_FALLBACK_SPHERE_SIZE * 4);
        if (!env->scratch->sphere_rgba) return dgi_fail(DG_ERR_OUT_OF_MEMORY, "dg_envmap_create: out of memory");
        dg_texture_desc td;
        memset(&td, 0, sizeof td);
        td.width = td.height = ENV_FALLBACK_SPHERE_SIZE;
        td.wrap = DG_WRAP_CLAMP;
        return dg_texture_create(ctx, &td, &env->tex);
    }
    dg_texture_desc td;
    memset(&td, 0, sizeof td);
    if (latlong) {
        env->sample = SAMPLE_LATLONG;
        dg_image pot;
        memset(&pot, 0, sizeof pot);
        const dg_image *use = img;
        if (!ctx->caps.npot && !(is_pot(img->width) && is_pot(img->height))) {
            /* Repeat wrapping in u needs a power of two here: resample. */
            dg_result r = latlong_resize(img, next_pot(img->width), next_pot(img->height), &pot);
            if (r != DG_OK) return r;
            use = &pot;
        }
        td.wrap = DG_WRAP_REPEAT;
        /* Mipmaps only where the shader can pick a seam-free coordinate per
         * quad (derivatives: GLSL ES 3.00). */
        td.mipmaps = ctx->caps.es3;
        dg_result r = dg_texture_from_image(ctx, use, &td, &env->tex);
        dg_image_free(&pot);
        if (r != DG_OK) return r;
        env->clamp_t = true; /* rho clamps at the poles (set by owned_tex_params) */
        return DG_OK;
    }
    env->sample = SAMPLE_SPHERE;
    td.wrap = DG_WRAP_CLAMP;
    td.mipmaps = mip_ok(ctx, img->width, img->height);
    return dg_texture_from_image(ctx, img, &td, &env->tex);
}

/* The owned texture's parameters that its dg_texture_desc cannot say. */
static dg_result owned_tex_params(dg_envmap *env) {
    if (!env->nearest_mip && !env->clamp_t) return DG_OK;
    glBindTexture(env->tex->target, env->tex->name);
    if (env->nearest_mip) glTexParameteri(env->tex->target, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_NEAREST);
    if (env->clamp_t) glTexParameteri(env->tex->target, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glBindTexture(env->tex->target, 0);
    return dgi_gl_check_always(env->ctx, "dg_envmap (texture parameters)");
}

/* dg_context_restore: an envmap holds GL only through its texture and
 * render target, which come back by themselves (a dynamic one is drawn
 * again by its next dg_envmap_update), rebuilt from their descs: the
 * owned texture's other parameters (the mip filter, a lat-long map's
 * clamp in t) are set again here, after the textures' stage. */
static dg_result envmap_restore(void *object, dgi_restore_stage stage) {
    dg_envmap *env = object;
    if (stage != DGI_RESTORE_OBJECTS || !env->owns_tex || !env->tex) return DG_OK;
    return owned_tex_params(env);
}

dg_result dg_envmap_create(dg_context *ctx, const dg_envmap_desc *desc, dg_envmap **out) {
    DGI_CHECK_ARG(out, "dg_envmap_create", "out is NULL");
    *out = NULL;
    DGI_CHECK_CTX(ctx, "dg_envmap_create");
    DGI_CHECK_ARG(desc, "dg_envmap_create", "desc is NULL");
    DGI_CHECK_ARG((unsigned)desc->kind <= DG_ENVMAP_SPHERE, "dg_envmap_create", "unknown kind");
    DGI_CHECK_ARG(dgi_finite(desc->strength) && desc->strength >= 0 && desc->strength <= 1, "dg_envmap_create",
                  "strength must be in 0..1");
    DGI_CHECK_ARG(desc->size >= 0, "dg_envmap_create", "size must be >= 0 (0: default)");
    if (desc->kind != DG_ENVMAP_CUBE && (desc->dynamic || desc->faces))
        return DGI_FAIL(DG_ERR_INVALID_ARGUMENT, "faces and dynamic need kind DG_ENVMAP_CUBE");
    dgi_ensure_current(ctx);
    dg_envmap *env = dgi_calloc(1, sizeof *env);
    envmap_scratch *scratch = dgi_calloc(1, sizeof *scratch);
    if (!env || !scratch) {
        dgi_free(env);
        dgi_free(scratch);
        return DGI_FAIL(DG_ERR_OUT_OF_MEMORY, "out of memory");
    }
    env->ctx = ctx;
    env->ops = dgi_is_fixed(ctx) ? DGI_FIXED_OPS(dgi_envmap_fixed_ops) : &dgi_envmap_shader_ops;
    env->kind = desc->kind;
    env->scratch = scratch;
    env->strength = desc->strength > 0 ? desc->strength : 1.0f;
    dg_result r = desc->kind == DG_ENVMAP_CUBE ? create_cube(ctx, desc, env) : create_2d(ctx, desc, env);
    if (r != DG_OK) {
        if (!env->tex) env->owns_tex = false;
        dg_envmap_destroy(env);
        return r;
    }
    env->nearest_mip = env->owns_tex && env->tex->mipmaps && !desc->trilinear;
    if (env->owns_tex) r = owned_tex_params(env);
    if (r != DG_OK) {
        dg_envmap_destroy(env);
        return r;
    }
    dgi_context_attach(ctx, env); /* detached by its destroy (lifetimes: context_internal.h) */
    dgi_context_on_restore(ctx, env, envmap_restore);
    *out = env;
    return DG_OK;
}

void dg_envmap_destroy(dg_envmap *env) {
    if (!env) return;
    dgi_ensure_current(env->ctx);
    dg_render_target_destroy(env->rt);
    if (env->owns_tex) dg_texture_destroy(env->tex);
    if (env->scratch) {
        dgi_free(env->scratch->coords);
        dgi_free(env->scratch->sphere_rgba);
        dgi_free(env->scratch);
    }
    dg_image_free(&env->latlong);
    dgi_context_detach(env->ctx, env);
    dgi_free(env);
}

dg_result dg_envmap_set_strength(dg_envmap *env, float s) {
    DGI_CHECK_ARG(env, "dg_envmap_set_strength", "envmap is NULL");
    DGI_CHECK_ARG(dgi_finite(s) && s >= 0 && s <= 1, "dg_envmap_set_strength", "strength must be in 0..1");
    env->strength = s;
    return DG_OK;
}

float dg_envmap_get_strength(const dg_envmap *env) { return env ? env->strength : 0.0f; }
dg_envmap_kind dg_envmap_get_kind(const dg_envmap *env) { return env ? env->kind : DG_ENVMAP_CUBE; }
dg_texture *dg_envmap_texture(const dg_envmap *env) { return env ? env->tex : NULL; }

/* ---- dynamic cube maps --------------------------------------------------- */

dg_result dg_envmap_update(dg_envmap *env, dg_vec3 centre) {
    DGI_CHECK_ARG(env, "dg_envmap_update", "envmap is NULL");
    DGI_CHECK_ALIVE(env->ctx, "dg_envmap_update");
    if (!env->dynamic) return DGI_FAIL(DG_ERR_STATE, "the envmap is not dynamic");
    if (env->updating) return DGI_FAIL(DG_ERR_STATE, "called from its own draw_scene");
    DGI_CHECK_ARG(dgi_finite(centre.x) && dgi_finite(centre.y) && dgi_finite(centre.z), "dg_envmap_update",
                  "centre has NaN or Inf");
    dg_context *ctx = env->ctx;
    dgi_ensure_current(ctx);
    dgi_render_state saved = ctx->render;
    dgi_fb_state saved_fb;
    dgi_fb_save(ctx, &saved_fb);
    dg_result r = dg_render_target_bind(env->rt);
    env->updating = true;
    for (int f = 0; f < 6 && r == DG_OK; ++f) {
        dg_mat4 view, proj;
        r = dg_envmap_face_camera((dg_cube_face)f, centre, env->znear, env->zfar, &view, &proj);
        if (r == DG_OK) r = dg_render_target_set_face(env->rt, (dg_cube_face)f);
        if (r == DG_OK) r = dg_set_camera(ctx, view, proj);
        if (r != DG_OK) break;
        dg_clear(ctx, env->clear_color.x, env->clear_color.y, env->clear_color.z, env->clear_color.w);
        env->draw_scene(ctx, &view, &proj, env->user);
    }
    env->updating = false;
    ctx->render = saved; /* camera, light and fog as before */
    dgi_fb_restore(ctx, &saved_fb);
    if (r != DG_OK) return r;
    return dgi_gl_check(ctx, "dg_envmap_update");
}

/* ---- checks shared by the backends' draw features --------------------------- */

bool dgi_envmap_enabled(dg_context *ctx, const dgi_draw_state *st) {
    (void)ctx;
    return st->desc->envmap != NULL;
}

dg_result dgi_envmap_check(dg_context *ctx, const dgi_draw_state *st) {
    const dg_envmap *env = st->desc->envmap;
    if (env->ctx != ctx) return dgi_fail(DG_ERR_INVALID_ARGUMENT, "dg_draw: the envmap belongs to another context");
    if (env->updating)
        return dgi_fail(DG_ERR_STATE, "dg_draw: the envmap is being updated (draw_scene must not draw what reflects it)");
    if (!env->tex) return dgi_fail(DG_ERR_STATE, "dg_draw: the envmap has no texture");
    if (!env->owns_tex && !dgi_context_has(ctx, env->tex))
        return dgi_fail(DG_ERR_STATE, "dg_draw: the envmap's texture was destroyed");
    return DG_OK;
}

dg_mat3 dgi_envmap_view_rotation(const dg_mat4 *v) {
    dg_mat3 m;
    for (int c = 0; c < 3; ++c)
        for (int k = 0; k < 3; ++k) m.m[c * 3 + k] = v->m[c * 4 + k];
    return m;
}

/* ---- sky background -------------------------------------------------------- */

/* inverse(proj * view rotation): unprojects NDC into directions from the
 * eye (translation dropped: the sky is at infinity). */
static bool inverse_rotation_proj(const dg_mat4 *view, const dg_mat4 *proj, dg_mat4 *out) {
    dg_mat4 rot = *view;
    rot.m[12] = rot.m[13] = rot.m[14] = 0.0f;
    return dg_mat4_inverse(dg_mat4_mul(*proj, rot), out);
}

dg_result dg_envmap_draw_background(dg_context *ctx, const dg_envmap *env) {
    DGI_CHECK_CTX(ctx, "dg_envmap_draw_background");
    DGI_CHECK_ARG(env, "dg_envmap_draw_background", "envmap is NULL");
    if (env->ctx != ctx)
        return DGI_FAIL(DG_ERR_INVALID_ARGUMENT, "the envmap belongs to another context");
    if (env->updating)
        return DGI_FAIL(DG_ERR_STATE, "the envmap is being updated");
    if (env->sample == SAMPLE_SPHERE)
        return DGI_FAIL(DG_ERR_UNSUPPORTED, "%s",
                        env->kind == DG_ENVMAP_SPHERE
                            ? "sphere maps cannot make a background (their singular point is the view centre)"
                            : "lat-long backgrounds on the fixed backend need GL_OES_texture_cube_map");
    dgi_ensure_current(ctx);
    dg_mat4 inv;
    if (!inverse_rotation_proj(&ctx->render.view, &ctx->render.proj, &inv))
        return DGI_FAIL(DG_ERR_STATE, "the camera's projection is singular");
    /* Magnified (a pixel at the view centre spans less than a texel): the
     * top level bilinearly, which spares llvmpipe the mip selection. */
    const dg_mat4 *pr = &ctx->render.proj;
    float pixel = ctx->viewport[3] > 0 && pr->m[5] != 0 ? 2.0f / (fabsf(pr->m[5]) * (float)ctx->viewport[3]) : 1.0f;
    float texel = env->sample == SAMPLE_CUBE ? 0.5f * DG_PI / (float)env->tex->width : DG_PI / (float)env->tex->height;
    GLint min_filter = 0;
    bool swap = env->tex->mipmaps && pixel < texel;
    if (swap) {
        glBindTexture(env->tex->target, env->tex->name);
        glGetTexParameteriv(env->tex->target, GL_TEXTURE_MIN_FILTER, &min_filter);
        glTexParameteri(env->tex->target, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
        glBindTexture(env->tex->target, 0);
    }
    dg_result r = env->ops->draw_background(ctx, env, &inv);
    if (swap) {
        glBindTexture(env->tex->target, env->tex->name);
        glTexParameteri(env->tex->target, GL_TEXTURE_MIN_FILTER, min_filter);
        glBindTexture(env->tex->target, 0);
    }
    return r;
}
