// The fragment shader, in parts (ISO C caps string literals at 4095).
uniform mat4 u_inv;  // clip -> texture space [0,1]^3
uniform vec3 u_box_min;  // the occupied part of it
uniform vec3 u_box_max;
uniform vec4 u_viewport;
uniform vec3 u_dims;
uniform vec3 u_extent;  // object size of the box
uniform float u_step;  // voxels
uniform float u_term;
uniform float u_dscale;  // texel -> normalised density
uniform float u_sigma_max;
uniform sampler2D u_tf;
#ifdef DG_EMISSION
uniform float u_emit_max;
uniform vec2 u_tnorm;  // texel -> normalised temperature: t * x + y
#endif
#ifdef DG_ATLAS
uniform sampler2D u_vol;
uniform sampler2D u_temp;
uniform vec2 u_tiles;
float field(sampler2D s, vec3 p) {
    float zc = clamp(p.z * u_dims.z - 0.5, 0.0, u_dims.z - 1.0);
    float z0 = floor(zc);
    float z1 = min(z0 + 1.0, u_dims.z - 1.0);
    vec2 xy = clamp(p.xy, 0.5 / u_dims.xy, 1.0 - 0.5 / u_dims.xy);
    float r0 = floor((z0 + 0.5) / u_tiles.x), r1 = floor((z1 + 0.5) / u_tiles.x);
    vec2 a = (vec2(z0 - r0 * u_tiles.x, r0) + xy) / u_tiles;
    vec2 b = (vec2(z1 - r1 * u_tiles.x, r1) + xy) / u_tiles;
    return mix(texture2D(s, a).r, texture2D(s, b).r, zc - z0);
}
float density(vec3 p) { return field(u_vol, p); }
float temperature(vec3 p) { return field(u_temp, p); }
#else
uniform highp sampler3D u_vol;
uniform highp sampler3D u_temp;
float density(vec3 p) { return texture(u_vol, p).r; }
float temperature(vec3 p) { return texture(u_temp, p).r; }
#endif
#ifdef DG_DEPTH_TEX
uniform sampler2D u_depth;
#endif
#ifdef DG_SLAB
uniform vec4 u_eye_row;  // eye depth of a texture-space point
uniform vec2 u_slab;
#endif
vec4 tf_density(float d) {
    float x = clamp(d * u_dscale, 0.0, 1.0);
    return texture2D(u_tf, vec2(x * (255.0 / 256.0) + 0.5 / 256.0, 0.25));
}
float opacity(float tau) { return tau < 1e-3 ? tau * (1.0 - 0.5 * tau) : 1.0 - exp(-tau); }
#ifdef DG_FADE
uniform float u_fade;  // edge fade, fraction of the box (dgi_edge_fade)
float fade(vec3 p) {
    vec3 q = clamp(min(p, 1.0 - p) / u_fade, 0.0, 1.0);
    q = q * q * (3.0 - 2.0 * q);
    return q.x * q.y * q.z;
}
#else
float fade(vec3 p) { return 1.0; }
#endif
#ifdef DG_TONE
uniform float u_exposure;
// ACES fit (Narkowicz 2015), then sRGB (dgi_aces_srgb)
vec3 tone(vec3 v) {
    v = max(v * u_exposure, 0.0);
    vec3 a = clamp((v * (2.51 * v + 0.03)) / (v * (2.43 * v + 0.59) + 0.14), 0.0, 1.0);
    return mix(12.92 * a, 1.055 * pow(a, vec3(1.0 / 2.4)) - 0.055, step(0.0031308, a));
}
#endif
#ifdef DG_LIGHT
uniform vec3 u_light_tex;  // towards the light, texture space per object unit
uniform vec3 u_light_color;
uniform vec3 u_ambient;
uniform float u_light_steps;
vec3 shade(vec3 p) {
    vec3 l = u_light_tex;
    vec3 il = 1.0 / (sign(l) * max(abs(l), vec3(1e-8)));
    vec3 tb = max((vec3(0.0) - p) * il, (vec3(1.0) - p) * il);
    float texit = min(min(tb.x, tb.y), tb.z);  // object units to leave the box
    float dl = texit / u_light_steps;
    float tau = 0.0;
    for (int k = 0; k < 64; ++k) {
        if (float(k) >= u_light_steps) break;
        vec3 q = p + l * ((float(k) + 0.5) * dl);
        tau += tf_density(density(q)).a * fade(q);
    }
    return u_ambient + u_light_color * exp(-tau * u_sigma_max * dl);
}
#endif
