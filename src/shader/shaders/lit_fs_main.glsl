void main() {
    vec3 n = normalize(v_world_normal);
    vec3 view_dir = normalize(u_eye - v_world_pos);
    vec4 base = vec4(1.0);
#ifdef DG_BASE_TEXTURE
    base = texture2D(u_base_texture, v_uv);
#endif
