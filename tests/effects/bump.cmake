# Bump mapping: normal-map generation on the CPU, rendering on every profile.
dmgl_test(test_bump_gen SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_bump_gen.c)
dmgl_test(test_bump SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_bump.c PROFILES ${DMGL_ALL_PROFILES})
# Texture units shared by the effects of one ES 1.1 draw.
if(DMGL_WITH_FIXED)
  dmgl_test(test_fixed_units SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_fixed_units.c PROFILES es1)
endif()
