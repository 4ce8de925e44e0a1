uniform vec4 u_kd;
uniform vec3 u_ks;
uniform vec3 u_ke;
uniform float u_shininess;
uniform vec3 u_eye;
uniform vec3 u_light_color;
uniform vec3 u_light_ambient;
uniform vec3 u_light_vector;  /* to the light (directional) or its position (point) */
uniform vec3 u_light_attenuation;
uniform float u_light_is_point;
#ifdef DG_BASE_TEXTURE
uniform sampler2D u_base_texture;
#endif
varying vec3 v_world_pos;
varying vec3 v_world_normal;
varying vec3 v_eye_pos;
varying vec2 v_uv;
