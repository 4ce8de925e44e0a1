// One Jacobi sweep, or one colour of red-black Gauss-Seidel (u_color >= 0:
// cells of the other colour are copied).
uniform SAMP u_x;
uniform float u_color;
void main() {
    vec3 c = cell();
    vec4 s = F(u_x, c);
    float par = c.x + c.y + c.z;
    par -= 2.0 * floor(par * 0.5);
    if (u_color >= 0.0 && par != u_color) { gl_FragColor = s; return; }
    float inv = s.z > 0.0 ? 1.0 / s.z : 0.0;
    float sum = F(u_x, c - X).x + F(u_x, c + X).x + F(u_x, c - Y).x + F(u_x, c + Y).x + F(u_x, c - Z).x +
                F(u_x, c + Z).x;
    gl_FragColor = limit(vec4(inv * (sum - s.y), s.yzw));
}
