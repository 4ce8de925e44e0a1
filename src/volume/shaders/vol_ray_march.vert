// Volume ray marching: the full-screen triangle, at depth u_ndc_z (a slab's front on ES 2).
attribute vec2 a_position;
uniform float u_ndc_z;
void main() { gl_Position = vec4(a_position, u_ndc_z, 1.0); }
