// fluid2d GPU engine, mesh injection: the velocity of the mesh where it covers a cell.
varying vec2 v_vel;
#ifdef DG_FIXED
uniform vec2 u_obs_lo, u_obs_span;
#endif
void main() {
#ifdef DG_FIXED
  vec2 k = floor(clamp((v_vel - u_obs_lo) / u_obs_span, 0.0, 1.0) * 65534.0 + 0.5) + 1.0;
  vec2 hi = floor(k / 256.0);
  gl_FragColor = vec4(hi.x, k.x - hi.x * 256.0, hi.y, k.y - hi.y * 256.0) / 255.0;
#else
  gl_FragColor = vec4(v_vel, 1.0, 0.0);
#endif
}
