# Shadows: the shadow matrix (CPU), planar shadows (every profile), shadow
# maps (shader backend).
dmgl_test(test_shadow_matrix SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_shadow_matrix.c)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test_shadow_planar.c)
  dmgl_test(test_shadow_planar SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_shadow_planar.c PROFILES ${DMGL_ALL_PROFILES})
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test_shadow_map.c)
  dmgl_test(test_shadow_map SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_shadow_map.c PROFILES ${DMGL_ALL_PROFILES})
endif()
