// fluid2d GPU engine, pressure: the opening of the fused Jacobi pass.
// dgi_f2_jacobi_source (fluid2d_gpu_jacobi.c) writes the rest: the sweeps
// are unrolled over the diamond of cells they depend on, whose size is the
// number of fused sweeps, so that body is generated.
#ifdef DG_PASS_JACOBI
void main() {
  vec2 c = frag_cell();
