// fluid2d light stages on the colour image (one texel per cell, premultiplied
// RGBA8), see dg_fluid2d_render: DG_LIGHT_BLUR is one direction of the bloom's
// separable Gaussian (DG_LIGHT_BRIGHT: of the part above the threshold),
// DG_LIGHT_COMPOSE applies the rays and adds the blurred bloom.
uniform sampler2D u_src;
uniform vec2 u_inv; // 1 / image size
#ifdef DG_LIGHT_BLUR
uniform vec2 u_dir;   // (1, 0) or (0, 1)
uniform vec2 u_blur;  // sigma, taps each side (ceil(3 sigma), at most 15)
uniform float u_threshold;
vec3 bright(vec3 c) {
  float m = max(max(c.r, c.g), c.b);
  return m > 0.0 ? c * (max(m - u_threshold, 0.0) / m) : vec3(0.0);
}
void main() {
  vec2 uv = gl_FragCoord.xy * u_inv;
  vec3 sum = vec3(0.0);
  float wsum = 0.0;
  for (int k = -15; k <= 15; ++k) {
    float fk = float(k);
    if (abs(fk) > u_blur.y) continue;
    float wgt = exp(-fk * fk / (2.0 * u_blur.x * u_blur.x));
    vec3 c = texture2D(u_src, uv + fk * u_dir * u_inv).rgb;
#ifdef DG_LIGHT_BRIGHT
    c = bright(c);
#endif
    sum += wgt * c;
    wsum += wgt;
  }
  gl_FragColor = vec4(sum / wsum, 1.0);
}
#endif
#ifdef DG_LIGHT_COMPOSE
uniform sampler2D u_bloom_tex;
uniform vec3 u_light; // bloom, rays, 1 when bloom is on
uniform vec2 u_ray_step; // light direction * rays_length / 16, in texture units
void main() {
  vec2 uv = gl_FragCoord.xy * u_inv;
  vec4 c = texture2D(u_src, uv);
  if (u_light.y > 0.0) {
    float occ = 0.0;
    for (int k = 1; k <= 16; ++k) {
      vec2 p = uv + float(k) * u_ray_step;
      // beyond the grid is clear air
      if (p.x >= 0.0 && p.y >= 0.0 && p.x <= 1.0 && p.y <= 1.0) occ += texture2D(u_src, p).a;
    }
    float r = 1.0 - u_light.y * occ / 16.0;
    c.rgb *= r;
    c.a = 1.0 - (1.0 - c.a) * r;
  }
  if (u_light.z > 0.5) c.rgb += u_light.x * texture2D(u_bloom_tex, uv).rgb;
  gl_FragColor = clamp(c, 0.0, 1.0);
}
#endif
