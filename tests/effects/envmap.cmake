# Environment mapping (include/dmgl/effect_envmap.h).
dmgl_test(test_envmap SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_envmap.c PROFILES ${DMGL_ALL_PROFILES})
