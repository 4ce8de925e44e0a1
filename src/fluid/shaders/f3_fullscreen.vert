// fluid3d GPU engine: the quads of a pass, with each vertex's origin (a_extra0).
attribute vec2 a_position;
attribute vec3 a_extra0;
varying vec3 v_org;
void main() {
    v_org = a_extra0;
    gl_Position = vec4(a_position, 0.0, 1.0);
}
