dmgl_test(test_fog SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_fog.c PROFILES ${DMGL_ALL_PROFILES})
dmgl_test(test_fog_precision SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_fog_precision.c)
