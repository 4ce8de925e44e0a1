dmgl_test(test_math SOURCES test_math.c)
dmgl_test(test_lit SOURCES test_lit.c PROFILES ${DMGL_ALL_PROFILES})
