// The mass-conserving correction: smoke and fuel scaled by the factors the
// host worked out from the column sums (u_scale = (sd, 1, sf, 1)).
uniform SAMP u_scal;
uniform vec4 u_scale;
void main() { gl_FragColor = limit(F(u_scal, cell()) * u_scale); }
