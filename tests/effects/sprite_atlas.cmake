# Sprite atlases: no neighbour's colour at any scale or angle; bad input.
dmgl_test(test_sprite_atlas SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_sprite_atlas.c PROFILES ${DMGL_ALL_PROFILES})
