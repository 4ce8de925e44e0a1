uniform sampler2D u_bump_map;
varying vec3 v_bump_t;
varying vec3 v_bump_b;
