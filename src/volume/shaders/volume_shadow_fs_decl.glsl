uniform sampler2D u_volume_shadow;  // four transmittance layers (RGBA), deep opacity map
uniform mat4 u_volume_shadow_map;   // world -> (s, t, depth / D)
float dg_volume_transmittance(vec3 world) {
    vec4 q = u_volume_shadow_map * vec4(world, 1.0);
    if (q.x < 0.0 || q.x > 1.0 || q.y < 0.0 || q.y > 1.0 || q.z <= 0.0) return 1.0;
    vec4 m = texture2D(u_volume_shadow, q.xy);
    // 1 at depth 0, then linear between the layers at depth (k + 1) / 4, the last beyond
    float x = q.z * 4.0;
    float t = mix(1.0, m.r, clamp(x, 0.0, 1.0));
    t = mix(t, m.g, clamp(x - 1.0, 0.0, 1.0));
    t = mix(t, m.b, clamp(x - 2.0, 0.0, 1.0));
    return mix(t, m.a, clamp(x - 3.0, 0.0, 1.0));
}
