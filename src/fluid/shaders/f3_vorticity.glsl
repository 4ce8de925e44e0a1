// Vorticity of the centred velocity (central differences) and its magnitude.
uniform SAMP u_vel;
vec3 cv(vec3 q) { return vel_c(u_vel, clamp(q, vec3(1.0), u_n)); }
void main() {
    vec3 c = cell();
    vec3 xp = cv(c + X), xm = cv(c - X), yp = cv(c + Y), ym = cv(c - Y), zp = cv(c + Z), zm = cv(c - Z);
    float wx = 0.5 * ((yp.z - ym.z) - (zp.y - zm.y));
    float wy = 0.5 * ((zp.x - zm.x) - (xp.z - xm.z));
    float wz = 0.5 * ((xp.y - xm.y) - (yp.x - ym.x));
    gl_FragColor = vec4(wx, wy, wz, sqrt(wx * wx + wy * wy + wz * wz));
}
