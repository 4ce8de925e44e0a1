# Billboards: geometry, fog and blending; batches, sorting, atlases, errors.
dmgl_test(test_billboard SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_billboard.c PROFILES ${DMGL_ALL_PROFILES})
dmgl_test(test_billboard_batch SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_billboard_batch.c PROFILES ${DMGL_ALL_PROFILES})
