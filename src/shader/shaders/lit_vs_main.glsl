void main() {
    vec4 obj_pos = vec4(a_position, 1.0);
    vec4 world_pos = u_model * obj_pos;
    vec4 eye_pos = u_view * world_pos;
    vec3 world_normal = normalize(u_normal_matrix * a_normal);
    v_world_pos = world_pos.xyz;
    v_world_normal = world_normal;
    v_eye_pos = eye_pos.xyz;
    v_uv = a_uv;
    gl_Position = u_proj * eye_pos;
