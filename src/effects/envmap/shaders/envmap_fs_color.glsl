    {
        vec3 env_r = reflect(-view_dir, n);  /* e - 2(n.e)n, world space */
#if DG_ENVMAP_VARIANT == 0
        vec3 env_c = textureCube(u_env_cube, env_r).rgb;
#elif DG_ENVMAP_VARIANT == 1
        vec3 env_c = dg_env_latlong(u_env_map, env_r);
#else
        vec3 env_c = dg_env_sphere(u_env_map, u_env_view * env_r);
#endif
        color.rgb = mix(color.rgb, env_c, u_env_strength);
    }
