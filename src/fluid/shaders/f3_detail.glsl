// Render-time detail (dg_fluid3d_read_detail): four consecutive fine z
// slices per fragment of a (factor width) x (factor height) plane, the CPU
// engine's dgi_f3_cpu_read_detail: the fine cell's centre in padded index
// coordinates p, the trilinear amplitude a there, the noise n of the
// periodic tile (u_tile: tile_n x tile_n^2 texels, z slices stacked in y),
// the trilinear sample of the field at p - a n.
uniform SAMP u_scal, u_amp;
uniform sampler2D u_tile;
uniform float u_factor, u_tile_n, u_k0, u_fz, u_channel;
uniform vec2 u_inv_tile;
vec3 tile_at(vec3 fc) {
    vec3 t = fc - u_tile_n * floor(fc / u_tile_n);
    vec2 xy = vec2(t.x, t.y + u_tile_n * t.z);
#ifdef DG_GLSL3
    return texelFetch(u_tile, ivec2(xy), 0).xyz;
#else
    return texture2D(u_tile, (xy + 0.5) * u_inv_tile).xyz;
#endif
}
float detail(vec3 fc) {
    if (fc.z >= u_fz) return 0.0;
    vec3 p = (fc + 0.5) / u_factor + 0.5;
    vec3 f;
    vec3 b = trace(p, vec3(0.0), 0.0, u_n, f);
    float a = tri(u_amp, b, f).x;
    b = trace(p - a * tile_at(fc), vec3(0.0), 0.0, u_n, f);
    return pick(tri(u_scal, b, f), u_channel);
}
void main() {
    vec2 px = floor(gl_FragCoord.xy);
    gl_FragColor = vec4(detail(vec3(px, u_k0)), detail(vec3(px, u_k0 + 1.0)), detail(vec3(px, u_k0 + 2.0)),
                        detail(vec3(px, u_k0 + 3.0)));
}
