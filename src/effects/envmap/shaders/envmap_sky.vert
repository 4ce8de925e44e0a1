/* The view ray is linear in NDC for perspective and orthographic cameras
 * (w depends on depth only), so it is computed per vertex and
 * interpolated across the full-screen triangle (w = 1: screen-linear). */
attribute vec2 a_position;
uniform mat4 u_inv_rot_proj;
varying vec3 v_dir;
void main() {
    vec4 n = u_inv_rot_proj * vec4(a_position, -1.0, 1.0);
    vec4 f = u_inv_rot_proj * vec4(a_position, 1.0, 1.0);
    v_dir = f.xyz / f.w - n.xyz / n.w;
    gl_Position = vec4(a_position, 1.0, 1.0);  /* the far plane */
}
