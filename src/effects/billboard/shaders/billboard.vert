attribute vec3 a_position;  /* pivot, world */
attribute vec4 a_extra0;    /* width, height, cos, sin */
attribute vec4 a_extra1;    /* u0, v0, u1, v1 */
attribute vec4 a_color;
uniform mat4 u_view;
uniform mat4 u_proj;
uniform vec2 u_pivot;
uniform vec2 u_px_to_ndc;
varying vec4 v_color;
varying vec3 v_eye_pos;
#ifdef DG_BB_POINTS
uniform vec2 u_eye_per_px;  /* eye units per pixel at clip w = 1: 2 / (P00 W), 2 / (P11 H) */
uniform vec2 u_guard;       /* clip xy scale of the guard-band viewport */
#ifndef DG_BB_ONE_RECT
varying vec4 v_rect;
#endif
varying vec4 v_shape;       /* width, height in pixels, cos, sin */
varying vec3 v_point;       /* point size, eye units per pixel (x, y) */
void main() {
    float c = a_extra0.z, s = a_extra0.w;
    vec2 off = -u_pivot * a_extra0.xy;  /* pivot to centre, billboard units */
    vec2 ro = vec2(c * off.x - s * off.y, s * off.x + c * off.y);
    vec4 eye = u_view * vec4(a_position, 1.0);
#ifdef DG_BB_PIXELS
    vec4 clip = u_proj * eye;
    clip.xy += ro * u_px_to_ndc * clip.w;
    vec2 size_px = a_extra0.xy;
#else
    eye.xy += ro;
    vec4 clip = u_proj * eye;
    vec2 size_px = a_extra0.xy / (u_eye_per_px * clip.w);
#endif
    float pt = max(abs(c) * size_px.x + abs(s) * size_px.y, abs(s) * size_px.x + abs(c) * size_px.y);
    gl_PointSize = pt;
#ifndef DG_BB_ONE_RECT
    v_rect = a_extra1;
#endif
    v_shape = vec4(size_px, c, s);
    v_point = vec3(pt, u_eye_per_px * clip.w);
    v_color = a_color;
    v_eye_pos = eye.xyz;
    gl_Position = vec4(clip.xy * u_guard, clip.zw);
}
#else
attribute vec2 a_uv;        /* corner, 0 or 1 */
uniform vec3 u_eye;
uniform vec3 u_axis;
uniform vec3 u_cam_right;   /* unit */
uniform vec3 u_fallback;    /* axial: right when looking along the axis */
varying vec2 v_uv;
void main() {
    vec2 l = (a_uv - 0.5 - u_pivot) * a_extra0.xy;
    vec2 rl = vec2(a_extra0.z * l.x - a_extra0.w * l.y, a_extra0.w * l.x + a_extra0.z * l.y);
    v_uv = mix(a_extra1.xy, a_extra1.zw, a_uv);
    v_color = a_color;
#if DG_BB_MODE == 0
    vec4 eye = u_view * vec4(a_position, 1.0);
#ifdef DG_BB_PIXELS
    vec4 clip = u_proj * eye;
    clip.xy += rl * u_px_to_ndc * clip.w;
    gl_Position = clip;
#else
    eye.xy += rl;
    gl_Position = u_proj * eye;
#endif
    v_eye_pos = eye.xyz;
#else
    vec3 to_eye = u_eye - a_position;
#if DG_BB_MODE == 1
    vec3 n = to_eye * inversesqrt(max(dot(to_eye, to_eye), 1e-30));
    vec3 r = cross(u_axis, n);
    float rr = dot(r, r);
    vec3 alt = u_cam_right - dot(u_cam_right, n) * n;
    r = rr > 1e-8 ? r * inversesqrt(rr) : alt * inversesqrt(max(dot(alt, alt), 1e-30));
    vec3 u = cross(n, r);
#else
    vec3 r = cross(u_axis, to_eye);
    float rr = dot(r, r);
    r = (rr > 1e-8 * dot(to_eye, to_eye) && rr > 0.0) ? r * inversesqrt(max(rr, 1e-30)) : u_fallback;
    vec3 u = u_axis;
#endif
    vec4 eye = u_view * vec4(a_position + r * rl.x + u * rl.y, 1.0);
    v_eye_pos = eye.xyz;
    gl_Position = u_proj * eye;
#endif
}
#endif
