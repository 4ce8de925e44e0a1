#include "dgtest.h"
#include "dmgl/math.h"

static int mat_near(dg_mat4 a, dg_mat4 b, float tol) {
    for (int i = 0; i < 16; ++i)
        if (fabsf(a.m[i] - b.m[i]) > tol) return 0;
    return 1;
}

int main(int argc, char **argv) {
    dgt_begin(argc, argv);

    dg_vec3 x = dg_v3(1, 0, 0), y = dg_v3(0, 1, 0);
    dg_vec3 z = dg_vec3_cross(x, y);
    DGT_CHECK_NEAR(z.z, 1.0, 1e-6);
    DGT_CHECK_NEAR(dg_vec3_length(dg_vec3_normalize(dg_v3(3, 4, 12))), 1.0, 1e-6);
    DGT_CHECK(dg_vec3_length(dg_vec3_normalize(dg_v3(0, 0, 0))) == 0.0f);
    dg_vec3 r = dg_vec3_reflect(dg_v3(1, -1, 0), dg_v3(0, 1, 0));
    DGT_CHECK_NEAR(r.x, 1, 1e-6);
    DGT_CHECK_NEAR(r.y, 1, 1e-6);

    /* rotation of +x by 90 deg about +z is +y (counter-clockwise) */
    dg_vec3 p = dg_mat4_transform_point(dg_mat4_rotate(dg_v3(0, 0, 1), DG_PI / 2), x);
    DGT_CHECK_NEAR(p.x, 0, 1e-6);
    DGT_CHECK_NEAR(p.y, 1, 1e-6);

    /* the inverse of a composed transform undoes it */
    dg_mat4 m = dg_mat4_mul(dg_mat4_translate(dg_v3(1, 2, 3)),
                            dg_mat4_mul(dg_mat4_rotate(dg_v3(1, 1, 0), 0.7f), dg_mat4_scale(dg_v3(2, 3, 4))));
    dg_mat4 inv;
    DGT_CHECK(dg_mat4_inverse(m, &inv));
    DGT_CHECK(mat_near(dg_mat4_mul(m, inv), dg_mat4_identity(), 1e-5f));
    DGT_CHECK_NEAR(dg_mat4_determinant(m), 24.0, 1e-3);
    dg_mat4 singular = dg_mat4_scale(dg_v3(1, 0, 1));
    DGT_CHECK(!dg_mat4_inverse(singular, &inv));
    DGT_CHECK(mat_near(inv, dg_mat4_identity(), 0));

    /* perspective: a point on the near plane at the top edge maps to y = 1, z = -1 */
    dg_mat4 proj = dg_mat4_perspective(DG_PI / 2, 2.0f, 1.0f, 10.0f);
    dg_vec3 c = dg_mat4_transform_point(proj, dg_v3(0, 1, -1));
    DGT_CHECK_NEAR(c.y, 1, 1e-6);
    DGT_CHECK_NEAR(c.z, -1, 1e-6);
    c = dg_mat4_transform_point(proj, dg_v3(20, 0, -10));
    DGT_CHECK_NEAR(c.x, 1, 1e-5);
    DGT_CHECK_NEAR(c.z, 1, 1e-5);
    dg_mat4 orth = dg_mat4_ortho(-2, 2, -1, 1, 0, 10);
    c = dg_mat4_transform_point(orth, dg_v3(2, -1, -10));
    DGT_CHECK_NEAR(c.x, 1, 1e-6);
    DGT_CHECK_NEAR(c.y, -1, 1e-6);
    DGT_CHECK_NEAR(c.z, 1, 1e-6);

    /* look-at puts the target on -z in front of the eye */
    dg_mat4 view = dg_mat4_look_at(dg_v3(0, 0, 5), dg_v3(0, 0, 0), dg_v3(0, 1, 0));
    c = dg_mat4_transform_point(view, dg_v3(0, 0, 0));
    DGT_CHECK_NEAR(c.z, -5, 1e-6);
    view = dg_mat4_look_at(dg_v3(3, 0, 0), dg_v3(0, 0, 0), dg_v3(0, 1, 0));
    c = dg_mat4_transform_point(view, dg_v3(0, 1, 0));
    DGT_CHECK_NEAR(c.y, 1, 1e-6);
    DGT_CHECK_NEAR(c.z, -3, 1e-6);

    /* normal matrix keeps normals perpendicular under non-uniform scale */
    dg_mat4 s = dg_mat4_scale(dg_v3(1, 4, 1));
    dg_vec3 n = dg_vec3_normalize(dg_v3(1, 1, 0)); /* normal of plane x + y = c */
    dg_vec3 t = dg_v3(1, -1, 0);                   /* tangent in that plane */
    dg_vec3 n2 = dg_mat3_mul_vec3(dg_mat3_normal_matrix(s), n);
    dg_vec3 t2 = dg_mat4_transform_dir(s, t);
    DGT_CHECK_NEAR(dg_vec3_dot(n2, t2), 0, 1e-6);

    /* quaternions agree with matrices and slerp interpolates the angle */
    dg_quat q = dg_quat_from_axis_angle(dg_v3(0, 1, 0), 0.8f);
    dg_vec3 v1 = dg_quat_rotate(q, dg_v3(1, 2, 3));
    dg_vec3 v2 = dg_mat4_transform_point(dg_mat4_rotate(dg_v3(0, 1, 0), 0.8f), dg_v3(1, 2, 3));
    DGT_CHECK_NEAR(v1.x, v2.x, 1e-5);
    DGT_CHECK_NEAR(v1.z, v2.z, 1e-5);
    DGT_CHECK(mat_near(dg_quat_to_mat4(q), dg_mat4_rotate(dg_v3(0, 1, 0), 0.8f), 1e-5f));
    dg_quat h = dg_quat_slerp(dg_quat_identity(), q, 0.5f);
    dg_quat q2 = dg_quat_from_axis_angle(dg_v3(0, 1, 0), 0.4f);
    DGT_CHECK_NEAR(h.w, q2.w, 1e-5);
    DGT_CHECK_NEAR(h.y, q2.y, 1e-5);
    dg_quat qq = dg_quat_mul(q2, q2);
    DGT_CHECK_NEAR(qq.w, q.w, 1e-5);

    dg_mat4 bad = dg_mat4_identity();
    bad.m[5] = NAN;
    DGT_CHECK(!dg_mat4_is_finite(&bad));
    DGT_CHECK(dg_mat4_is_finite(&m));
    DGT_CHECK(!dg_mat4_is_finite(NULL));
    return dgt_end();
}
