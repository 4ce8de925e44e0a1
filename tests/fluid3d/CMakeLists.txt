dmgl_test(test_fluid3d_cpu SOURCES test_fluid3d_cpu.c TIMEOUT 120)
# es1: the CPU engine on an ES 1.1 context; es2 / es3: GPU engine == CPU engine.
dmgl_test(test_fluid3d_gpu SOURCES test_fluid3d_gpu.c PROFILES ${DMGL_ALL_PROFILES} TIMEOUT 120)
