uniform float u_env_strength;
#if DG_ENVMAP_VARIANT == 0
uniform samplerCube u_env_cube;
#else
uniform sampler2D u_env_map;
uniform mat3 u_env_view;
#endif
