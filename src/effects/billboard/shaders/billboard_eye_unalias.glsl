#undef v_eye_pos
