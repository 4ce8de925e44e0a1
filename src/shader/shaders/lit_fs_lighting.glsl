    float shadow = 1.0;
#ifdef DG_LIT
    vec3 to_light = u_light_vector - v_world_pos * u_light_is_point;
    float dist = length(to_light);
    vec3 l = to_light / max(dist, 1e-6);
    float att = 1.0;
    if (u_light_is_point > 0.5)
        att = 1.0 / max(u_light_attenuation.x + dist * (u_light_attenuation.y + dist * u_light_attenuation.z), 1e-6);
    float ndl = dot(n, l);
#endif
