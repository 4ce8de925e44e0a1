dmgl_test(test_fluid3d_cpu SOURCES test_fluid3d_cpu.c TIMEOUT 120)
