# fluid2d tests: CPU numerics (label cpu), GPU engine == CPU engine on the
# shader profiles, rendering on every profile.
dmgl_test(test_fluid2d_cpu SOURCES test_fluid2d_cpu.c)
dmgl_test(test_fluid2d_gpu SOURCES test_fluid2d_gpu.c PROFILES es2 es3)
dmgl_test(test_fluid2d_bands SOURCES test_fluid2d_bands.c PROFILES es2 es3)
dmgl_test(test_fluid2d_render SOURCES test_fluid2d_render.c PROFILES ${DMGL_ALL_PROFILES})
# Known solutions (test-computed divergence, known-field projection, blob
# advection, dissipation law, Taylor-Green convergence, buoyancy): the same
# source on the CPU engine (cpu) and the GPU engine (es2, es3).
dmgl_test(test_fluid2d_oracle SOURCES test_fluid2d_oracle.c)
dmgl_test(test_fluid2d_oracle_gpu SOURCES test_fluid2d_oracle.c PROFILES es2 es3)
# Hardening: the documented input ranges, refused beyond, finite and equal
# on the CPU and GPU engines at the limits.
dmgl_test(test_hardening_fluid SOURCES test_hardening_fluid.c PROFILES es2 es3)
# Findings of fuzz_fluid_api (fuzz/regressions/fluid_api), one focused case each.
dmgl_test(test_fuzz_findings SOURCES test_fuzz_findings.c PROFILES es2 es3)
# Open edges: mass balance (emitted = inside + measured outflow) and no
# accumulation layer under an open top, CPU (cpu) and GPU (es2, es3).
dmgl_test(test_boundary_open_2d SOURCES test_boundary_open_2d.c)
dmgl_test(test_boundary_open_2d_gpu SOURCES test_boundary_open_2d.c PROFILES es2 es3)
# Inflow edges: an inflow fills the box at U * L * rho, air drawn in through
# an open edge is clean, the GPU engine agrees with the CPU engine, refusals.
dmgl_test(test_boundary_inflow_2d SOURCES test_boundary_inflow_2d.c)
dmgl_test(test_boundary_inflow_2d_gpu SOURCES test_boundary_inflow_2d.c PROFILES es2 es3)
# The blackbody colour against the CIE 1931 Planckian locus (cpu).
dmgl_test(test_look_blackbody SOURCES test_look_blackbody.c)
# The 2D flame without a two-step pulse on its axis (issue 15 onion rings).
dmgl_test(test_look_fire SOURCES test_look_fire.c)
dmgl_test(test_look_fire_gpu SOURCES test_look_fire.c PROFILES es2 es3)
# Light on the smoke view: shading along a light direction against the
# formula (every profile), bloom against its Gaussian and rays behind a
# block (es2, es3), on both engines.
dmgl_test(test_fluid2d_light SOURCES test_fluid2d_light.c PROFILES ${DMGL_ALL_PROFILES})
