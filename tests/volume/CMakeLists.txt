# Volume rendering tests: CPU renderers (cpu) and the GL renderers per profile.
dmgl_test(test_volume_cpu SOURCES test_volume_cpu.c)
dmgl_test(test_volume_gl SOURCES test_volume_gl.c PROFILES ${DMGL_ALL_PROFILES})
