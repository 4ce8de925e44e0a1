// Fine x += trilinear coarse correction over the coarse fluid cells (the
// coarse level is read through F2).
uniform SAMP u_x, u_xc;
vec2 tap(vec3 I, vec3 w) {
    vec4 x = F2(u_xc, I);
    float fw = w.x * w.y * w.z * x.w;
    return vec2(fw * x.x, fw);
}
void main() {
    vec3 c = cell();
    vec4 s = F(u_x, c);
    if (s.w == 0.0) { gl_FragColor = s; return; }
    vec3 I0 = floor((c + 1.0) * 0.5);
    vec3 odd = c - 2.0 * floor(c * 0.5);
    vec3 I1 = I0 + (1.0 - 2.0 * odd);
    vec2 a = vec2(0.0);
    a += tap(vec3(I0.x, I0.y, I0.z), vec3(0.75, 0.75, 0.75));
    a += tap(vec3(I1.x, I0.y, I0.z), vec3(0.25, 0.75, 0.75));
    a += tap(vec3(I0.x, I1.y, I0.z), vec3(0.75, 0.25, 0.75));
    a += tap(vec3(I1.x, I1.y, I0.z), vec3(0.25, 0.25, 0.75));
    a += tap(vec3(I0.x, I0.y, I1.z), vec3(0.75, 0.75, 0.25));
    a += tap(vec3(I1.x, I0.y, I1.z), vec3(0.25, 0.75, 0.25));
    a += tap(vec3(I0.x, I1.y, I1.z), vec3(0.75, 0.25, 0.25));
    a += tap(vec3(I1.x, I1.y, I1.z), vec3(0.25, 0.25, 0.25));
    if (a.y > 0.0) s.x += a.x / a.y;
    gl_FragColor = limit(s);
}
