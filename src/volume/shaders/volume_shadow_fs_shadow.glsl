#ifdef DG_LIT
    shadow *= dg_volume_transmittance(v_world_pos);
#endif
