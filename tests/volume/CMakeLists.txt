# Volume rendering tests: CPU renderers (cpu) and the GL renderers per profile.
dmgl_test(test_volume_cpu SOURCES test_volume_cpu.c)
