uniform SAMP u_x;
void main() {
    vec3 c = cell();
    vec4 s = F(u_x, c);
    float sum = F(u_x, c - X).x + F(u_x, c + X).x + F(u_x, c - Y).x + F(u_x, c + Y).x + F(u_x, c - Z).x +
                F(u_x, c + Z).x;
    gl_FragColor = limit(vec4(s.w * (s.y - (sum - s.z * s.x)), 0.0, 0.0, s.w));
}
