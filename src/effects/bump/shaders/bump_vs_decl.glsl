uniform float u_bump_handedness;
varying vec3 v_bump_t;
varying vec3 v_bump_b;
