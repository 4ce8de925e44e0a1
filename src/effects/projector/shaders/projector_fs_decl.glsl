uniform sampler2D u_proj_slide;
uniform vec4 u_proj_clamp;
uniform vec3 u_proj_tint;
uniform vec3 u_proj_att;
varying vec4 v_proj_coord;
