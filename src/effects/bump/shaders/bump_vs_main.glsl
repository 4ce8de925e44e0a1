    {
        vec3 bump_vt = (u_model * vec4(a_tangent.xyz, 0.0)).xyz;
        vec3 bump_t = bump_vt - world_normal * dot(world_normal, bump_vt);
        if (dot(bump_t, bump_t) <= 1e-6 * dot(bump_vt, bump_vt))
            bump_t = cross(abs(world_normal.x) < 0.9 ? vec3(1.0, 0.0, 0.0) : vec3(0.0, 1.0, 0.0), world_normal);
        bump_t = normalize(bump_t);
        v_bump_t = bump_t;
        v_bump_b = (a_tangent.w < 0.0 ? -u_bump_handedness : u_bump_handedness) * cross(world_normal, bump_t);
    }
