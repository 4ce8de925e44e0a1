vec3 dg_env_latlong(sampler2D map, vec3 d) {
    d = normalize(d);
    float u = atan(d.z, d.x) * 0.1591549431;  /* phi / 2pi: jumps at phi = +-pi */
    float v = acos(clamp(d.y, -1.0, 1.0)) * 0.3183098862;
    vec2 uv = vec2(u, 1.0 - v);
#ifdef DG_GLSL3
    /* Gradients from the direction's derivatives, which have no jump:
     * d atan2(z, x) = (x dz - z dx) / (x^2 + z^2), times sin(rho) so the
     * mip level follows the angle a pixel spans (rows shrink towards the
     * poles; the plain gradient would blur rho there). */
    vec3 ddx = dFdx(d), ddy = dFdy(d);
    float q = 0.1591549431 / max(sqrt(d.x * d.x + d.z * d.z), 1e-4);
    vec2 gx = vec2((d.x * ddx.z - d.z * ddx.x) * q, -dFdx(v));
    vec2 gy = vec2((d.x * ddy.z - d.z * ddy.x) * q, -dFdy(v));
    return textureGrad(map, uv, gx, gy).rgb;
#else
    return texture2D(map, uv).rgb;
#endif
}
vec3 dg_env_sphere(sampler2D map, vec3 re) {
    float m = 2.0 * sqrt(re.x * re.x + re.y * re.y + (re.z + 1.0) * (re.z + 1.0));
    return texture2D(map, re.xy / max(m, 1e-4) + 0.5).rgb;
}
