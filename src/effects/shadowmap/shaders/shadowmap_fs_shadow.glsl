#ifdef DG_LIT
    if (ndl > 0.0) shadow *= 1.0 - u_shadow_params.w * (1.0 - dg_shadow_lit(l));
#endif
