void main() {
    vec2 ndc = (gl_FragCoord.xy - u_viewport.xy) / u_viewport.zw * 2.0 - 1.0;
    vec4 a = u_inv * vec4(ndc, -1.0, 1.0);
    vec4 b = u_inv * vec4(ndc, 1.0, 1.0);
    vec3 p0 = a.xyz / a.w, p1 = b.xyz / b.w, d = p1 - p0;
    vec3 id = 1.0 / (sign(d) * max(abs(d), vec3(1e-8)));
    vec3 ta = (u_box_min - p0) * id, tb = (u_box_max - p0) * id;
    vec3 tn = min(ta, tb), tx = max(ta, tb);
    float t0 = max(max(max(tn.x, tn.y), tn.z), 0.0);
    float t1 = min(min(min(tx.x, tx.y), tx.z), 1.0);
#ifdef DG_DEPTH_TEX
    float zw = texture2D(u_depth, (gl_FragCoord.xy - u_viewport.xy) / u_viewport.zw).r;
    vec4 s = u_inv * vec4(ndc, zw * 2.0 - 1.0, 1.0);
    t1 = min(t1, dot(s.xyz / s.w - p0, d) / dot(d, d));
#endif
#ifdef DG_SLAB
    float e0 = dot(u_eye_row, vec4(p0, 1.0)), e1 = dot(u_eye_row, vec4(p1, 1.0));
    float sa = (u_slab.x - e0) / (e1 - e0), sb = (u_slab.y - e0) / (e1 - e0);
    t0 = max(t0, min(sa, sb));
    t1 = min(t1, max(sa, sb));
#endif
    if (t1 <= t0) discard;
    float n = clamp(ceil(length(d * u_dims) * (t1 - t0) / u_step), 1.0, float(DG_MAX_STEPS));
    float dt = (t1 - t0) / n;
    float h = length(d * u_extent) * dt;
    vec3 c = vec3(0.0);
    vec3 ce = vec3(0.0);  // emission, apart for the tone curve
    float T = 1.0;
#ifdef DG_JITTER
    // interleaved gradient noise (Jimenez 2014): the step's banding becomes fine noise
    float j = fract(52.9829189 * fract(dot(gl_FragCoord.xy, vec2(0.06711056, 0.00583715))));
#else
    float j = 0.5;
#endif
    for (int i = 0; i < DG_MAX_STEPS; ++i) {
        if (float(i) >= n) break;
        vec3 p = p0 + d * (t0 + (float(i) + j) * dt);
        vec4 m = tf_density(density(p));
        float w = fade(p);
        float sigma = m.a * u_sigma_max * w;
        float alpha = opacity(sigma * h);
        vec3 col = m.rgb;
#ifdef DG_LIGHT
        if (alpha > 0.0) col *= shade(p);
#endif
        vec3 add = alpha * col;
#ifdef DG_EMISSION
        float tn01 = clamp(temperature(p) * u_tnorm.x + u_tnorm.y, 0.0, 1.0);
        vec3 e = texture2D(u_tf, vec2(tn01 * (255.0 / 256.0) + 0.5 / 256.0, 0.75)).rgb * (u_emit_max * w);
        ce += T * (sigma * h > 1e-6 ? alpha / sigma : h) * e;
#endif
        c += T * add;
        T *= 1.0 - alpha;
        if (T <= 1.0 - u_term) break;
    }
#ifdef DG_TONE
    c += tone(ce);  // the medium's colour is a display colour already
#else
    c += ce;
#endif
    gl_FragColor = vec4(c, 1.0 - T);
}
