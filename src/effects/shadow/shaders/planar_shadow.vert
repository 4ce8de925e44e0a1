attribute vec3 a_position;
uniform mat4 u_model_view;
uniform mat4 u_proj;
#ifdef DG_FLAT_FOG
varying vec4 v_eyeh;
#endif
void main() {
    vec4 eyeh = u_model_view * vec4(a_position, 1.0);
#ifdef DG_FLAT_FOG
    v_eyeh = eyeh;
#endif
    gl_Position = u_proj * eyeh;
}
