/* DMGL math: small, GL-free vector/matrix/quaternion module.
 *
 * Matrices are column-major (m[col*4 + row]), as OpenGL expects, and act on
 * column vectors: v' = M * v. Angles are in radians unless a name says deg.
 */
#ifndef DMGL_MATH_H
#define DMGL_MATH_H

#include "dmgl/core.h"

#ifdef __cplusplus
extern "C" {
#endif

#define DG_PI 3.14159265358979323846f

typedef struct dg_vec2 { float x, y; } dg_vec2;
typedef struct dg_vec3 { float x, y, z; } dg_vec3;
typedef struct dg_vec4 { float x, y, z, w; } dg_vec4;
typedef struct dg_mat3 { float m[9]; } dg_mat3;   /* column-major */
typedef struct dg_mat4 { float m[16]; } dg_mat4;  /* column-major */
typedef struct dg_quat { float x, y, z, w; } dg_quat;

static inline dg_vec3 dg_v3(float x, float y, float z) { dg_vec3 v = {x, y, z}; return v; }
static inline dg_vec4 dg_v4(float x, float y, float z, float w) { dg_vec4 v = {x, y, z, w}; return v; }

DG_API dg_vec3 dg_vec3_add(dg_vec3 a, dg_vec3 b);
DG_API dg_vec3 dg_vec3_sub(dg_vec3 a, dg_vec3 b);
DG_API dg_vec3 dg_vec3_scale(dg_vec3 a, float s);
DG_API float dg_vec3_dot(dg_vec3 a, dg_vec3 b);
DG_API dg_vec3 dg_vec3_cross(dg_vec3 a, dg_vec3 b);
DG_API float dg_vec3_length(dg_vec3 a);
/** Unit vector; the zero vector stays zero. */
DG_API dg_vec3 dg_vec3_normalize(dg_vec3 a);
DG_API dg_vec3 dg_vec3_lerp(dg_vec3 a, dg_vec3 b, float t);
/** Mirror reflection of incident direction i about unit normal n: i - 2(n.i)n. */
DG_API dg_vec3 dg_vec3_reflect(dg_vec3 i, dg_vec3 n);

DG_API dg_mat4 dg_mat4_identity(void);
DG_API dg_mat4 dg_mat4_mul(dg_mat4 a, dg_mat4 b); /* a * b */
DG_API dg_vec4 dg_mat4_mul_vec4(dg_mat4 m, dg_vec4 v);
/** m * (p, 1) with the perspective divide when w != 1. */
DG_API dg_vec3 dg_mat4_transform_point(dg_mat4 m, dg_vec3 p);
/** Upper 3x3 of m applied to d (no translation). */
DG_API dg_vec3 dg_mat4_transform_dir(dg_mat4 m, dg_vec3 d);
DG_API dg_mat4 dg_mat4_transpose(dg_mat4 m);
/** Inverse of m. Returns false (and the identity) when m is singular. */
DG_API bool dg_mat4_inverse(dg_mat4 m, dg_mat4 *out);
DG_API float dg_mat4_determinant(dg_mat4 m);
/** True when all 16 entries are finite. */
DG_API bool dg_mat4_is_finite(const dg_mat4 *m);

DG_API dg_mat4 dg_mat4_translate(dg_vec3 t);
DG_API dg_mat4 dg_mat4_scale(dg_vec3 s);
/** Rotation by angle (radians, counter-clockwise) about axis (any length). */
DG_API dg_mat4 dg_mat4_rotate(dg_vec3 axis, float angle);
/** gluPerspective: vertical field of view in radians. */
DG_API dg_mat4 dg_mat4_perspective(float fovy, float aspect, float znear, float zfar);
DG_API dg_mat4 dg_mat4_frustum(float l, float r, float b, float t, float n, float f);
DG_API dg_mat4 dg_mat4_ortho(float l, float r, float b, float t, float n, float f);
/** gluLookAt: camera at eye looking at target with up. */
DG_API dg_mat4 dg_mat4_look_at(dg_vec3 eye, dg_vec3 target, dg_vec3 up);
/** Inverse transpose of the upper 3x3, for transforming normals. */
DG_API dg_mat3 dg_mat3_normal_matrix(dg_mat4 m);
DG_API dg_vec3 dg_mat3_mul_vec3(dg_mat3 m, dg_vec3 v);

DG_API dg_quat dg_quat_identity(void);
DG_API dg_quat dg_quat_from_axis_angle(dg_vec3 axis, float angle);
DG_API dg_quat dg_quat_mul(dg_quat a, dg_quat b);
DG_API dg_quat dg_quat_normalize(dg_quat q);
DG_API dg_vec3 dg_quat_rotate(dg_quat q, dg_vec3 v);
DG_API dg_mat4 dg_quat_to_mat4(dg_quat q);
DG_API dg_quat dg_quat_slerp(dg_quat a, dg_quat b, float t);

#ifdef __cplusplus
}
#endif
#endif
