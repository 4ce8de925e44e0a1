uniform mat4 u_proj_tex;
varying vec4 v_proj_coord;
