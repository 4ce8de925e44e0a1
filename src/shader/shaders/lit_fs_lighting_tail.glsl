#ifdef DG_LIT
    vec3 h = normalize(l + view_dir);
    float spec = ndl > 0.0 ? pow(max(dot(n, h), 0.0), u_shininess) : 0.0;
    vec3 lit = u_ke + att * (u_light_ambient * u_kd.rgb
             + shadow * u_light_color * (u_kd.rgb * max(ndl, 0.0) + u_ks * spec));
    lit = clamp(lit, 0.0, 1.0);
#else
    vec3 lit = clamp(u_kd.rgb + u_ke, 0.0, 1.0);
#endif
    vec4 color = vec4(lit, u_kd.a) * base;
