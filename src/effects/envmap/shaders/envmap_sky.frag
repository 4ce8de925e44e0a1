#if DG_ENVMAP_VARIANT == 0
uniform samplerCube u_env_cube;
#else
uniform sampler2D u_env_map;
#endif
varying vec3 v_dir;
void main() {
#if DG_ENVMAP_VARIANT == 0
    gl_FragColor = vec4(textureCube(u_env_cube, v_dir).rgb, 1.0);
#else
    gl_FragColor = vec4(dg_env_latlong(u_env_map, v_dir), 1.0);
#endif
}
