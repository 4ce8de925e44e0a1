varying vec4 v_color;
varying vec3 v_eye_pos;
#ifdef DG_BB_POINTS
#ifdef DG_BB_ONE_RECT
uniform vec4 u_rect;  /* the batch's one texture rectangle: no varying to set up per point */
#define v_rect u_rect
#else
varying vec4 v_rect;
#endif
varying vec4 v_shape;
varying vec3 v_point;
#else
varying vec2 v_uv;
#endif
#ifdef DG_BB_TEXTURE
uniform sampler2D u_texture;
#endif
#ifdef DG_BB_ALPHA_TEST
uniform float u_alpha_ref;
#endif
