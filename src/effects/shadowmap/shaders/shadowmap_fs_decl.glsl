#if DG_SHADOWMAP_VARIANT >= 16
#define DG_SM_PERSPECTIVE 1
#define DG_SM_V1 (DG_SHADOWMAP_VARIANT - 16)
#else
#define DG_SM_V1 DG_SHADOWMAP_VARIANT
#endif
#if DG_SM_V1 >= 8
#define DG_SM_PACKED 1
#define DG_SM_WIDTH (DG_SM_V1 - 8)
#else
#define DG_SM_WIDTH DG_SM_V1
#endif
#if defined(DG_GLSL3) || defined(DG_HIGHP)
uniform highp sampler2D u_shadow_map;
#else
uniform mediump sampler2D u_shadow_map;
#endif
uniform mat4 u_shadow_view;   /* world -> light view */
uniform mat4 u_shadow_proj;   /* light view -> shadow texture (xy in 0..1 after /w) */
uniform vec4 u_shadow_params; /* near, far, size, darkness */
uniform vec4 u_shadow_bias;   /* texel world size: const, per unit depth; slope, constant factor */
float dg_shadow_linear(vec2 uv) {
#ifdef DG_SM_PACKED
    float z = dot(texture2D(u_shadow_map, uv).rgb, vec3(1.0, 1.0 / 255.0, 1.0 / 65025.0));
#else
    float z = texture2D(u_shadow_map, uv).r;
#endif
    float zn = u_shadow_params.x, zf = u_shadow_params.y;
#ifdef DG_SM_PERSPECTIVE
    return 2.0 * zn * zf / (zf + zn - (2.0 * z - 1.0) * (zf - zn));
#else
    return zn + z * (zf - zn);
#endif
}
float dg_shadow_lit(vec3 to_light) {
    vec4 lv = u_shadow_view * vec4(v_world_pos, 1.0);
    float ref = -lv.z;
    vec4 sc = u_shadow_proj * lv;
    if (sc.w <= 0.0 || ref > u_shadow_params.y) return 1.0;
    vec2 uv = sc.xy / sc.w;
    if (uv.x < 0.0 || uv.x > 1.0 || uv.y < 0.0 || uv.y > 1.0) return 1.0;
    float c = clamp(dot(normalize(v_world_normal), to_light), 0.05, 1.0);
    float tan_t = min(sqrt(1.0 - c * c) / c, 10.0);
    float texel = u_shadow_bias.x + u_shadow_bias.y * ref;
    float test = ref - texel * (u_shadow_bias.w + u_shadow_bias.z * tan_t);
#if DG_SM_WIDTH == 0
    return test <= dg_shadow_linear(uv) ? 1.0 : 0.0;
#else
    /* texel i covers [i - 0.5, i + 0.5] in tc; the box [tc - w/2, tc + w/2] */
    vec2 start = uv * u_shadow_params.z - 0.5 * float(DG_SM_WIDTH);
    vec2 first = floor(start);
    vec2 fr = start - first;
    float lit = 0.0;
    for (int j = 0; j <= DG_SM_WIDTH; ++j) {
        float wy = j == 0 ? 1.0 - fr.y : (j == DG_SM_WIDTH ? fr.y : 1.0);
        for (int i = 0; i <= DG_SM_WIDTH; ++i) {
            float wx = i == 0 ? 1.0 - fr.x : (i == DG_SM_WIDTH ? fr.x : 1.0);
            vec2 t = (first + vec2(float(i), float(j)) + 0.5) / u_shadow_params.z;
            lit += test <= dg_shadow_linear(t) ? wx * wy : 0.0;
        }
    }
    return lit / float(DG_SM_WIDTH * DG_SM_WIDTH);
#endif
}
