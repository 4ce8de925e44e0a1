dmgl_test(test_math SOURCES test_math.c)
dmgl_test(test_assets SOURCES test_assets.c)
dmgl_test(test_context SOURCES test_context.c PROFILES ${DMGL_ALL_PROFILES})
dmgl_test(test_lit SOURCES test_lit.c PROFILES ${DMGL_ALL_PROFILES})
dmgl_test(test_resources SOURCES test_resources.c PROFILES ${DMGL_ALL_PROFILES})
dmgl_test(test_errors SOURCES test_errors.c PROFILES ${DMGL_ALL_PROFILES})
dmgl_test(test_depth_target SOURCES test_depth_target.c PROFILES ${DMGL_ALL_PROFILES})
dmgl_test(test_draw_split SOURCES test_draw_split.c PROFILES ${DMGL_ALL_PROFILES})
dmgl_test(test_antialias SOURCES test_antialias.c PROFILES ${DMGL_ALL_PROFILES})
if(DMGL_WITH_FIXED)
  dmgl_test(test_cross_backend SOURCES test_cross_backend.c PROFILES es2 es3)
endif()
if(TARGET dmgl_tools_common)
  dmgl_test(test_reference SOURCES test_reference.c PROFILES ${DMGL_ALL_PROFILES})
  target_link_libraries(test_reference PRIVATE dmgl_tools_common)
  # Effects with anti-aliasing on against off, away from edges.
  dmgl_test(test_antialias_scenes SOURCES test_antialias_scenes.c PROFILES ${DMGL_ALL_PROFILES})
  target_link_libraries(test_antialias_scenes PRIVATE dmgl_tools_common)
endif()

# DMGL's own OBJ reader (builds without assimp), compiled into the test, in
# the C locale and under a decimal-comma locale made by the script.
if(NOT EMSCRIPTEN)
  add_executable(test_obj_reader test_obj_reader.c ${PROJECT_SOURCE_DIR}/src/core/model_obj.c)
  target_link_libraries(test_obj_reader PRIVATE dmgl_testlib m)
  target_compile_options(test_obj_reader PRIVATE ${DMGL_WARNINGS})
  target_include_directories(test_obj_reader PRIVATE ${PROJECT_SOURCE_DIR}/src)
  add_test(NAME test_obj_reader COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_obj_reader.sh $<TARGET_FILE:test_obj_reader>
                                        ${DMGL_TEST_OUT}/obj_reader)
  set_tests_properties(test_obj_reader PROPERTIES LABELS "cpu" TIMEOUT 120
    ENVIRONMENT "DMGL_TEST_OUT=${DMGL_TEST_OUT};DMGL_LOG=off")
endif()

# Hardening: hostile rectangles, sizes, image files and a re-entrant log
# callback (stb_image_write makes the PNG and JPEG inputs).
dmgl_test(test_hardening_input SOURCES test_hardening_input.c PROFILES ${DMGL_ALL_PROFILES})
target_link_libraries(test_hardening_input PRIVATE PkgConfig::STB)
# The built-in OBJ reader against hostile face indices, compiled into the
# test as test_obj_reader does.
# Objects that outlive their context: detached, NO_CONTEXT, no use-after-free.
dmgl_test(test_hardening_lifetime SOURCES test_hardening_lifetime.c PROFILES ${DMGL_ALL_PROFILES})
# An adopted context destroyed behind DMGL's back: DG_ERR_CONTEXT_LOST everywhere.
dmgl_test(test_hardening_context_loss SOURCES test_hardening_context_loss.c PROFILES ${DMGL_ALL_PROFILES})
if(NOT EMSCRIPTEN)
  dmgl_test(test_hardening_obj SOURCES test_hardening_obj.c ${PROJECT_SOURCE_DIR}/src/core/model_obj.c)
endif()
dmgl_test(test_allocator SOURCES test_allocator.c PROFILES ${DMGL_ALL_PROFILES})
# No plain malloc/calloc/realloc/free/strdup in src/ outside the script's
# allow-list: every allocation goes through the dg_set_allocator hook.
add_test(NAME test_alloc_calls COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_alloc_calls.sh ${PROJECT_SOURCE_DIR}/src)
set_tests_properties(test_alloc_calls PROPERTIES LABELS "cpu" TIMEOUT 120)
dmgl_test(test_gl_cache SOURCES test_gl_cache.c PROFILES ${DMGL_ALL_PROFILES})
