    {
#if DG_FOG_VARIANT >= 3
        vec3 fp = abs(v_eye_pos);
        float fm = max(max(fp.x, fp.y), max(fp.z, 1e-4));
        float fog_d = fm * length(fp / fm);
#else
        float fog_d = abs(v_eye_pos.z);
#endif
#if DG_FOG_VARIANT == 0 || DG_FOG_VARIANT == 3
        float fog_f = (u_fog_params.y - fog_d) * u_fog_params.z;
#elif DG_FOG_VARIANT == 1 || DG_FOG_VARIANT == 4
        float fog_f = exp(-u_fog_params.x * fog_d);
#else
        float fog_x = u_fog_params.x * fog_d;
        float fog_f = exp(-fog_x * fog_x);
#endif
        color.rgb = mix(u_fog_color, color.rgb, clamp(fog_f, 0.0, 1.0));
    }
