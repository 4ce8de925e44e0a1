# Environment mapping (include/dmgl/effect_envmap.h).
dmgl_test(test_envmap SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_envmap.c PROFILES ${DMGL_ALL_PROFILES})
dmgl_test(test_envmap_dynamic SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_envmap_dynamic.c PROFILES ${DMGL_ALL_PROFILES})
dmgl_test(test_envmap_errors SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_envmap_errors.c PROFILES ${DMGL_ALL_PROFILES})
dmgl_test(test_envmap_cpu SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_envmap_cpu.c)
