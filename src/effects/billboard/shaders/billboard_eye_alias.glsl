#define v_eye_pos bb_eye_pos
