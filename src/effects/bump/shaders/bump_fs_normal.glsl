    {
        vec3 bump_c = texture2D(u_bump_map, v_uv).rgb * (255.0 / 127.0) - (128.0 / 127.0);
        vec3 bump_n = bump_c.x * v_bump_t + bump_c.y * v_bump_b + bump_c.z * n;
        float bump_l2 = dot(bump_n, bump_n);
        if (bump_l2 > 1e-8) n = bump_n * inversesqrt(bump_l2);
/* as on ES 1.1, where unlit draws ignore bump maps */
#if DG_BUMP_VARIANT == 1 && defined(DG_LIT)
        base = vec4(1.0);
#endif
    }
