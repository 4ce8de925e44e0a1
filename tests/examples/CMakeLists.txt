# Every example builds and runs headless on every profile, and writes a
# non-empty image that is not a single flat colour. An example that needs a
# feature the profile lacks (shadow maps on ES 1.1) exits 0 without an
# image only after printing a line "note: <the feature and why>"
# (run_example.sh).
if(DMGL_BUILD_EXAMPLES)
  add_executable(check_example_image check_example_image.c)
  target_link_libraries(check_example_image PRIVATE dmgl_static m)
  # Run from a folder with nothing in it: examples find their model wherever they start.
  set(cwd ${CMAKE_BINARY_DIR}/test-out/examples-cwd)
  file(MAKE_DIRECTORY ${cwd})
  foreach(tgt ${DMGL_EXAMPLE_TARGETS})
    foreach(p ${DMGL_ALL_PROFILES})
      set(png ${CMAKE_BINARY_DIR}/test-out/${tgt}.${p}.png)
      add_test(NAME ${tgt}.${p}
               COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/run_example.sh $<TARGET_FILE:${tgt}> ${p} ${png}
                       $<TARGET_FILE:check_example_image>
               WORKING_DIRECTORY ${cwd})
      set_tests_properties(${tgt}.${p} PROPERTIES LABELS "${p}" TIMEOUT 120)
    endforeach()
  endforeach()
endif()
