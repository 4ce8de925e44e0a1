uniform vec3 u_fog_color;
uniform vec3 u_fog_params; /* linear: start, end, 1/(end-start); exp: density */
