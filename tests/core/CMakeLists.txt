dmgl_test(test_math SOURCES test_math.c)
