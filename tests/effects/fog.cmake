dmgl_test(test_fog SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_fog.c PROFILES ${DMGL_ALL_PROFILES})
dmgl_test(test_fog_precision SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_fog_precision.c)
# test_fog_precision reads the shipped fog shader code from the source tree.
target_compile_definitions(test_fog_precision PRIVATE DMGL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
