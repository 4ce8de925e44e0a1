    {
        float proj_q = v_proj_coord.w;
        vec2 proj_uv = v_proj_coord.xy / max(proj_q, 1e-4);
        vec3 proj_texel = texture2D(u_proj_slide, clamp(proj_uv, u_proj_clamp.xy, u_proj_clamp.zw)).rgb;
        bool proj_in = proj_q > 0.0 && proj_uv.x >= 0.0 && proj_uv.x <= 1.0
                       && proj_uv.y >= 0.0 && proj_uv.y <= 1.0;
        vec3 proj_light = proj_in ? proj_texel * u_proj_tint : vec3(0.0);
#if DG_PROJECTOR_VARIANT >= 2
        float proj_den = u_proj_att.x + proj_q * (u_proj_att.y + proj_q * u_proj_att.z);
        proj_light *= min(1.0, 1.0 / max(proj_den, 1e-6));
#endif
#if DG_PROJECTOR_VARIANT == 1 || DG_PROJECTOR_VARIANT == 3
        color.rgb = min(color.rgb + proj_light, 1.0);
#else
        color.rgb = min(color.rgb * proj_light, 1.0);
#endif
    }
