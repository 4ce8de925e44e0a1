    v_proj_coord = u_proj_tex * obj_pos;
