dmgl_test(test_fluid3d_cpu SOURCES test_fluid3d_cpu.c TIMEOUT 120)
# es1: the CPU engine on an ES 1.1 context; es2 / es3: GPU engine == CPU engine.
dmgl_test(test_fluid3d_gpu SOURCES test_fluid3d_gpu.c PROFILES ${DMGL_ALL_PROFILES} TIMEOUT 120)
# Known solutions (test-computed divergence, known-field projection,
# dissipation law in dt): CPU engine (cpu), GPU engine (es2, es3).
dmgl_test(test_fluid3d_oracle SOURCES test_fluid3d_oracle.c)
dmgl_test(test_fluid3d_oracle_gpu SOURCES test_fluid3d_oracle.c PROFILES es2 es3)
# Open ceiling: mass balance (emitted = inside + measured outflow) and no
# accumulation layer under it, CPU (cpu) and GPU (es2, es3).
dmgl_test(test_boundary_open_3d SOURCES test_boundary_open_3d.c)
dmgl_test(test_boundary_open_3d_gpu SOURCES test_boundary_open_3d.c PROFILES es2 es3)
# Inflow faces: the smoke inside grows at speed * area * density, an open
# face lets in clean air, bad inflows are refused; CPU (cpu) and GPU (es2,
# es3, also against the CPU engine).
dmgl_test(test_boundary_inflow_3d SOURCES test_boundary_inflow_3d.c)
dmgl_test(test_boundary_inflow_3d_gpu SOURCES test_boundary_inflow_3d.c PROFILES es2 es3)
# Render-time detail: a still field is only upsampled, the detail's block
# means match the simulated field, its energy above the grid's Nyquist
# rises; CPU (cpu) and GPU (es2, es3, also against the CPU engine).
dmgl_test(test_fluid3d_detail SOURCES test_fluid3d_detail.c)
dmgl_test(test_fluid3d_detail_gpu SOURCES test_fluid3d_detail.c PROFILES es2 es3)
# A moving mesh pushes the smoke: the flow behind it points along its
# motion, its wake draws the smoke after it (a still mesh does not); CPU
# (cpu) and GPU (es2, es3, also against the CPU engine).
dmgl_test(test_fluid3d_wake SOURCES test_fluid3d_wake.c)
dmgl_test(test_fluid3d_wake_gpu SOURCES test_fluid3d_wake.c PROFILES es2 es3)
