void main() {
#ifdef DG_BB_POINTS
    vec2 q = vec2(gl_PointCoord.x - 0.5, 0.5 - gl_PointCoord.y); /* point units, y up */
#ifdef DG_BB_SQUARE
    vec2 l = q; /* square and unrotated: the point is the billboard */
#else
    vec2 qp = q * v_point.x; /* pixels */
    vec2 l = vec2(v_shape.z * qp.x + v_shape.w * qp.y, v_shape.z * qp.y - v_shape.w * qp.x) / v_shape.xy;
    if (abs(l.x) > 0.5 || abs(l.y) > 0.5) discard;
#endif
    vec2 v_uv = mix(v_rect.xy, v_rect.zw, l + 0.5);
#if defined(DG_FOG_VARIANT) && DG_FOG_VARIANT >= 3
    vec3 bb_eye_pos = v_eye_pos + vec3(q * v_point.x * v_point.yz, 0.0); /* radial fog: per fragment */
#else
    vec3 bb_eye_pos = v_eye_pos; /* depth is constant across a screen-aligned billboard */
#endif
#else
    vec3 bb_eye_pos = v_eye_pos;
#endif
    vec4 color = v_color;
#ifdef DG_BB_TEXTURE
    color *= texture2D(u_texture, v_uv);
#endif
#ifdef DG_BB_ALPHA_TEST
    if (color.a < u_alpha_ref) discard;
#endif
#ifdef DG_BB_PREMULTIPLIED
    float bb_alpha = color.a;
    color.rgb /= max(bb_alpha, 1e-4); /* fog the straight colour, then premultiply again */
#endif
