attribute vec3 a_position;
uniform mat4 u_mvp;
varying vec2 v_zw;
void main() {
    gl_Position = u_mvp * vec4(a_position, 1.0);
    v_zw = gl_Position.zw;
}
