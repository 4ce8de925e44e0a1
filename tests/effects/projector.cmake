# Projective texture lighting (slide projector).
dmgl_test(test_projector SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_projector.c PROFILES ${DMGL_ALL_PROFILES} TIMEOUT 60)
