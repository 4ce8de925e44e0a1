// Mesh injection: clip position now and dt ago, the velocity in grid
// cells per second as a perspective-correct varying.
attribute vec3 a_position;
uniform mat4 u_prev, u_cur;
uniform vec2 u_size;
uniform float u_inv_dt;
varying vec2 v_vel;
void main() {
  vec4 c = u_cur * vec4(a_position, 1.0);
  vec4 p = u_prev * vec4(a_position, 1.0);
  vec2 gc = (c.xy / c.w * 0.5 + 0.5) * u_size;
  vec2 gp = (p.xy / p.w * 0.5 + 0.5) * u_size;
  v_vel = (gc - gp) * u_inv_dt;
  gl_Position = c;
}
