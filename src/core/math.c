#include "dmgl/math.h"

#include <math.h>
#include <string.h>

dg_vec3 dg_vec3_add(dg_vec3 a, dg_vec3 b) { return dg_v3(a.x + b.x, a.y + b.y, a.z + b.z); }
dg_vec3 dg_vec3_sub(dg_vec3 a, dg_vec3 b) { return dg_v3(a.x - b.x, a.y - b.y, a.z - b.z); }
dg_vec3 dg_vec3_scale(dg_vec3 a, float s) { return dg_v3(a.x * s, a.y * s, a.z * s); }
float dg_vec3_dot(dg_vec3 a, dg_vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
dg_vec3 dg_vec3_cross(dg_vec3 a, dg_vec3 b) {
    return dg_v3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
float dg_vec3_length(dg_vec3 a) { return sqrtf(dg_vec3_dot(a, a)); }
dg_vec3 dg_vec3_normalize(dg_vec3 a) {
    float l = dg_vec3_length(a);
    return l > 0.0f ? dg_vec3_scale(a, 1.0f / l) : a;
}
dg_vec3 dg_vec3_lerp(dg_vec3 a, dg_vec3 b, float t) {
    return dg_v3(a.x + (b.x - a.x) * t, a.y + (b.y - a.y) * t, a.z + (b.z - a.z) * t);
}
dg_vec3 dg_vec3_reflect(dg_vec3 i, dg_vec3 n) {
    return dg_vec3_sub(i, dg_vec3_scale(n, 2.0f * dg_vec3_dot(n, i)));
}

dg_mat4 dg_mat4_identity(void) {
    dg_mat4 r;
    memset(&r, 0, sizeof r);
    r.m[0] = r.m[5] = r.m[10] = r.m[15] = 1.0f;
    return r;
}

dg_mat4 dg_mat4_mul(dg_mat4 a, dg_mat4 b) {
    dg_mat4 r;
    for (int c = 0; c < 4; ++c)
        for (int row = 0; row < 4; ++row) {
            float s = 0.0f;
            for (int k = 0; k < 4; ++k) s += a.m[k * 4 + row] * b.m[c * 4 + k];
            r.m[c * 4 + row] = s;
        }
    return r;
}

dg_vec4 dg_mat4_mul_vec4(dg_mat4 m, dg_vec4 v) {
    dg_vec4 r;
    r.x = m.m[0] * v.x + m.m[4] * v.y + m.m[8] * v.z + m.m[12] * v.w;
    r.y = m.m[1] * v.x + m.m[5] * v.y + m.m[9] * v.z + m.m[13] * v.w;
    r.z = m.m[2] * v.x + m.m[6] * v.y + m.m[10] * v.z + m.m[14] * v.w;
    r.w = m.m[3] * v.x + m.m[7] * v.y + m.m[11] * v.z + m.m[15] * v.w;
    return r;
}

dg_vec3 dg_mat4_transform_point(dg_mat4 m, dg_vec3 p) {
    dg_vec4 r = dg_mat4_mul_vec4(m, dg_v4(p.x, p.y, p.z, 1.0f));
    if (r.w != 0.0f && r.w != 1.0f) return dg_v3(r.x / r.w, r.y / r.w, r.z / r.w);
    return dg_v3(r.x, r.y, r.z);
}

dg_vec3 dg_mat4_transform_dir(dg_mat4 m, dg_vec3 d) {
    dg_vec4 r = dg_mat4_mul_vec4(m, dg_v4(d.x, d.y, d.z, 0.0f));
    return dg_v3(r.x, r.y, r.z);
}

dg_mat4 dg_mat4_transpose(dg_mat4 m) {
    dg_mat4 r;
    for (int c = 0; c < 4; ++c)
        for (int row = 0; row < 4; ++row) r.m[c * 4 + row] = m.m[row * 4 + c];
    return r;
}

/* Cofactor expansion (as in MESA gluInvertMatrix); double accumulation keeps
 * precision for projection matrices with large far/near ratios. */
static void cofactors(const float *m, double *inv) {
    inv[0] = (double)m[5] * m[10] * m[15] - (double)m[5] * m[11] * m[14] - (double)m[9] * m[6] * m[15] +
             (double)m[9] * m[7] * m[14] + (double)m[13] * m[6] * m[11] - (double)m[13] * m[7] * m[10];
    inv[4] = -(double)m[4] * m[10] * m[15] + (double)m[4] * m[11] * m[14] + (double)m[8] * m[6] * m[15] -
             (double)m[8] * m[7] * m[14] - (double)m[12] * m[6] * m[11] + (double)m[12] * m[7] * m[10];
    inv[8] = (double)m[4] * m[9] * m[15] - (double)m[4] * m[11] * m[13] - (double)m[8] * m[5] * m[15] +
             (double)m[8] * m[7] * m[13] + (double)m[12] * m[5] * m[11] - (double)m[12] * m[7] * m[9];
    inv[12] = -(double)m[4] * m[9] * m[14] + (double)m[4] * m[10] * m[13] + (double)m[8] * m[5] * m[14] -
              (double)m[8] * m[6] * m[13] - (double)m[12] * m[5] * m[10] + (double)m[12] * m[6] * m[9];
    inv[1] = -(double)m[1] * m[10] * m[15] + (double)m[1] * m[11] * m[14] + (double)m[9] * m[2] * m[15] -
             (double)m[9] * m[3] * m[14] - (double)m[13] * m[2] * m[11] + (double)m[13] * m[3] * m[10];
    inv[5] = (double)m[0] * m[10] * m[15] - (double)m[0] * m[11] * m[14] - (double)m[8] * m[2] * m[15] +
             (double)m[8] * m[3] * m[14] + (double)m[12] * m[2] * m[11] - (double)m[12] * m[3] * m[10];
    inv[9] = -(double)m[0] * m[9] * m[15] + (double)m[0] * m[11] * m[13] + (double)m[8] * m[1] * m[15] -
             (double)m[8] * m[3] * m[13] - (double)m[12] * m[1] * m[11] + (double)m[12] * m[3] * m[9];
    inv[13] = (double)m[0] * m[9] * m[14] - (double)m[0] * m[10] * m[13] - (double)m[8] * m[1] * m[14] +
              (double)m[8] * m[2] * m[13] + (double)m[12] * m[1] * m[10] - (double)m[12] * m[2] * m[9];
    inv[2] = (double)m[1] * m[6] * m[15] - (double)m[1] * m[7] * m[14] - (double)m[5] * m[2] * m[15] +
             (double)m[5] * m[3] * m[14] + (double)m[13] * m[2] * m[7] - (double)m[13] * m[3] * m[6];
    inv[6] = -(double)m[0] * m[6] * m[15] + (double)m[0] * m[7] * m[14] + (double)m[4] * m[2] * m[15] -
             (double)m[4] * m[3] * m[14] - (double)m[12] * m[2] * m[7] + (double)m[12] * m[3] * m[6];
    inv[10] = (double)m[0] * m[5] * m[15] - (double)m[0] * m[7] * m[13] - (double)m[4] * m[1] * m[15] +
              (double)m[4] * m[3] * m[13] + (double)m[12] * m[1] * m[7] - (double)m[12] * m[3] * m[5];
    inv[14] = -(double)m[0] * m[5] * m[14] + (double)m[0] * m[6] * m[13] + (double)m[4] * m[1] * m[14] -
              (double)m[4] * m[2] * m[13] - (double)m[12] * m[1] * m[6] + (double)m[12] * m[2] * m[5];
    inv[3] = -(double)m[1] * m[6] * m[11] + (double)m[1] * m[7] * m[10] + (double)m[5] * m[2] * m[11] -
             (double)m[5] * m[3] * m[10] - (double)m[9] * m[2] * m[7] + (double)m[9] * m[3] * m[6];
    inv[7] = (double)m[0] * m[6] * m[11] - (double)m[0] * m[7] * m[10] - (double)m[4] * m[2] * m[11] +
             (double)m[4] * m[3] * m[10] + (double)m[8] * m[2] * m[7] - (double)m[8] * m[3] * m[6];
    inv[11] = -(double)m[0] * m[5] * m[11] + (double)m[0] * m[7] * m[9] + (double)m[4] * m[1] * m[11] -
              (double)m[4] * m[3] * m[9] - (double)m[8] * m[1] * m[7] + (double)m[8] * m[3] * m[5];
    inv[15] = (double)m[0] * m[5] * m[10] - (double)m[0] * m[6] * m[9] - (double)m[4] * m[1] * m[10] +
              (double)m[4] * m[2] * m[9] + (double)m[8] * m[1] * m[6] - (double)m[8] * m[2] * m[5];
}

float dg_mat4_determinant(dg_mat4 m) {
    double inv[16];
    cofactors(m.m, inv);
    return (float)(m.m[0] * inv[0] + m.m[1] * inv[4] + m.m[2] * inv[8] + m.m[3] * inv[12]);
}

bool dg_mat4_inverse(dg_mat4 m, dg_mat4 *out) {
    double inv[16];
    cofactors(m.m, inv);
    double det = m.m[0] * inv[0] + m.m[1] * inv[4] + m.m[2] * inv[8] + m.m[3] * inv[12];
    if (!(fabs(det) > 1e-30) || !isfinite(det)) {
        if (out) *out = dg_mat4_identity();
        return false;
    }
    if (out)
        for (int i = 0; i < 16; ++i) out->m[i] = (float)(inv[i] / det);
    return true;
}

bool dg_mat4_is_finite(const dg_mat4 *m) {
    if (!m) return false;
    for (int i = 0; i < 16; ++i)
        if (!isfinite(m->m[i])) return false;
    return true;
}

dg_mat4 dg_mat4_translate(dg_vec3 t) {
    dg_mat4 r = dg_mat4_identity();
    r.m[12] = t.x;
    r.m[13] = t.y;
    r.m[14] = t.z;
    return r;
}

dg_mat4 dg_mat4_scale(dg_vec3 s) {
    dg_mat4 r = dg_mat4_identity();
    r.m[0] = s.x;
    r.m[5] = s.y;
    r.m[10] = s.z;
    return r;
}

dg_mat4 dg_mat4_rotate(dg_vec3 axis, float angle) {
    dg_vec3 a = dg_vec3_normalize(axis);
    float c = cosf(angle), s = sinf(angle), t = 1.0f - c;
    dg_mat4 r = dg_mat4_identity();
    r.m[0] = t * a.x * a.x + c;
    r.m[1] = t * a.x * a.y + s * a.z;
    r.m[2] = t * a.x * a.z - s * a.y;
    r.m[4] = t * a.x * a.y - s * a.z;
    r.m[5] = t * a.y * a.y + c;
    r.m[6] = t * a.y * a.z + s * a.x;
    r.m[8] = t * a.x * a.z + s * a.y;
    r.m[9] = t * a.y * a.z - s * a.x;
    r.m[10] = t * a.z * a.z + c;
    return r;
}

dg_mat4 dg_mat4_frustum(float l, float r, float b, float t, float n, float f) {
    dg_mat4 m;
    memset(&m, 0, sizeof m);
    m.m[0] = 2.0f * n / (r - l);
    m.m[5] = 2.0f * n / (t - b);
    m.m[8] = (r + l) / (r - l);
    m.m[9] = (t + b) / (t - b);
    m.m[10] = -(f + n) / (f - n);
    m.m[11] = -1.0f;
    m.m[14] = -2.0f * f * n / (f - n);
    return m;
}

dg_mat4 dg_mat4_perspective(float fovy, float aspect, float n, float f) {
    float top = n * tanf(fovy * 0.5f);
    float right = top * aspect;
    return dg_mat4_frustum(-right, right, -top, top, n, f);
}

dg_mat4 dg_mat4_ortho(float l, float r, float b, float t, float n, float f) {
    dg_mat4 m = dg_mat4_identity();
    m.m[0] = 2.0f / (r - l);
    m.m[5] = 2.0f / (t - b);
    m.m[10] = -2.0f / (f - n);
    m.m[12] = -(r + l) / (r - l);
    m.m[13] = -(t + b) / (t - b);
    m.m[14] = -(f + n) / (f - n);
    return m;
}

dg_mat4 dg_mat4_look_at(dg_vec3 eye, dg_vec3 target, dg_vec3 up) {
    dg_vec3 f = dg_vec3_normalize(dg_vec3_sub(target, eye));
    dg_vec3 s = dg_vec3_normalize(dg_vec3_cross(f, up));
    dg_vec3 u = dg_vec3_cross(s, f);
    dg_mat4 m = dg_mat4_identity();
    m.m[0] = s.x; m.m[4] = s.y; m.m[8] = s.z;
    m.m[1] = u.x; m.m[5] = u.y; m.m[9] = u.z;
    m.m[2] = -f.x; m.m[6] = -f.y; m.m[10] = -f.z;
    m.m[12] = -dg_vec3_dot(s, eye);
    m.m[13] = -dg_vec3_dot(u, eye);
    m.m[14] = dg_vec3_dot(f, eye);
    return m;
}

dg_mat3 dg_mat3_normal_matrix(dg_mat4 m) {
    dg_mat4 inv;
    dg_mat3 r;
    if (!dg_mat4_inverse(m, &inv)) inv = dg_mat4_identity();
    /* normal matrix = transpose(inverse(upper3x3)); column c row k */
    for (int c = 0; c < 3; ++c)
        for (int k = 0; k < 3; ++k) r.m[c * 3 + k] = inv.m[k * 4 + c];
    return r;
}

dg_vec3 dg_mat3_mul_vec3(dg_mat3 m, dg_vec3 v) {
    return dg_v3(m.m[0] * v.x + m.m[3] * v.y + m.m[6] * v.z,
                 m.m[1] * v.x + m.m[4] * v.y + m.m[7] * v.z,
                 m.m[2] * v.x + m.m[5] * v.y + m.m[8] * v.z);
}

dg_quat dg_quat_identity(void) { dg_quat q = {0, 0, 0, 1}; return q; }

dg_quat dg_quat_from_axis_angle(dg_vec3 axis, float angle) {
    dg_vec3 a = dg_vec3_normalize(axis);
    float s = sinf(angle * 0.5f);
    dg_quat q = {a.x * s, a.y * s, a.z * s, cosf(angle * 0.5f)};
    return q;
}

dg_quat dg_quat_mul(dg_quat a, dg_quat b) {
    dg_quat r;
    r.w = a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z;
    r.x = a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y;
    r.y = a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x;
    r.z = a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w;
    return r;
}

dg_quat dg_quat_normalize(dg_quat q) {
    float l = sqrtf(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
    if (l <= 0.0f) return dg_quat_identity();
    dg_quat r = {q.x / l, q.y / l, q.z / l, q.w / l};
    return r;
}

dg_vec3 dg_quat_rotate(dg_quat q, dg_vec3 v) {
    dg_vec3 u = dg_v3(q.x, q.y, q.z);
    dg_vec3 t = dg_vec3_scale(dg_vec3_cross(u, v), 2.0f);
    return dg_vec3_add(dg_vec3_add(v, dg_vec3_scale(t, q.w)), dg_vec3_cross(u, t));
}

dg_mat4 dg_quat_to_mat4(dg_quat q) {
    q = dg_quat_normalize(q);
    float x = q.x, y = q.y, z = q.z, w = q.w;
    dg_mat4 m = dg_mat4_identity();
    m.m[0] = 1 - 2 * (y * y + z * z);
    m.m[1] = 2 * (x * y + z * w);
    m.m[2] = 2 * (x * z - y * w);
    m.m[4] = 2 * (x * y - z * w);
    m.m[5] = 1 - 2 * (x * x + z * z);
    m.m[6] = 2 * (y * z + x * w);
    m.m[8] = 2 * (x * z + y * w);
    m.m[9] = 2 * (y * z - x * w);
    m.m[10] = 1 - 2 * (x * x + y * y);
    return m;
}

dg_quat dg_quat_slerp(dg_quat a, dg_quat b, float t) {
    float d = a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w;
    if (d < 0.0f) { /* take the short way round */
        b.x = -b.x; b.y = -b.y; b.z = -b.z; b.w = -b.w;
        d = -d;
    }
    float wa, wb;
    if (d > 0.9995f) {
        wa = 1.0f - t;
        wb = t;
    } else {
        float th = acosf(d), s = sinf(th);
        wa = sinf((1.0f - t) * th) / s;
        wb = sinf(t * th) / s;
    }
    dg_quat r = {wa * a.x + wb * b.x, wa * a.y + wb * b.y, wa * a.z + wb * b.z, wa * a.w + wb * b.w};
    return dg_quat_normalize(r);
}
