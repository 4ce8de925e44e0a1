# The benchmark's plots draw bars and lines where their values put them.
if(TARGET dmgl_tools_common)
  dmgl_test(test_plot SOURCES test_plot.c)
  target_link_libraries(test_plot PRIVATE dmgl_tools_common)
endif()

# The showcase renders on every profile and each of its parts shows where it should.
if(TARGET dmgl_tools_common)
  dmgl_test(test_showcase SOURCES test_showcase.c PROFILES ${DMGL_ALL_PROFILES})
  target_link_libraries(test_showcase PRIVATE dmgl_tools_common)
endif()

# No draw samples a texture attached to its own framebuffer (WebGL refuses
# such draws): scenes run with DMGL_CHECK_FEEDBACK=1, any loop fails.
if(TARGET dmgl_tools_common)
  dmgl_test(test_feedback_loops SOURCES test_feedback_loops.c PROFILES es2 es3)
  target_link_libraries(test_feedback_loops PRIVATE dmgl_tools_common)
endif()

# The gallery's contact sheet and stills: index.html well formed with every
# link and image present, stills lit and framed, with/without pairs differ.
find_program(DMGL_PYTHON3 python3)
if(TARGET dmgl-gallery AND DMGL_PYTHON3 AND NOT DMGL_SANITIZE)
  foreach(profile es1 es3)
    add_test(NAME test_gallery_${profile}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_gallery.sh $<TARGET_FILE:dmgl-gallery>
                     ${CMAKE_BINARY_DIR}/test-out/gallery-${profile} ${profile} ${CMAKE_CURRENT_SOURCE_DIR}/check_gallery.py)
    set_tests_properties(test_gallery_${profile} PROPERTIES LABELS "${profile}" TIMEOUT 600)
  endforeach()
endif()

# The benchmark runs every suite and writes its rows, tables and plots.
if(TARGET dmgl-bench)
  add_test(NAME test_bench COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_bench.sh $<TARGET_FILE:dmgl-bench>
                                   ${CMAKE_BINARY_DIR}/test-bench)
  set_tests_properties(test_bench PROPERTIES LABELS "es1;es2;es3" TIMEOUT 600 RUN_SERIAL TRUE)
endif()

# The installed package works from outside the tree (find_package and pkg-config).
if(NOT EMSCRIPTEN AND NOT DMGL_SANITIZE)
  add_test(NAME test_package
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_package.sh ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_SOURCE_DIR}
                   ${CMAKE_BINARY_DIR}/test-package)
  set_tests_properties(test_package PROPERTIES LABELS "es3" TIMEOUT 300 RUN_SERIAL TRUE)
endif()

# The viewer in a real window under Xvfb, driven by X input events.
if(TARGET dmgl-viewer AND NOT DMGL_SANITIZE)
  add_executable(check_viewer_shots check_viewer_shots.c)
  target_link_libraries(check_viewer_shots PRIVATE dmgl_static m)
  add_test(NAME test_viewer
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_viewer.sh $<TARGET_FILE:dmgl-viewer>
                   ${CMAKE_BINARY_DIR}/test-out/viewer $<TARGET_FILE:check_viewer_shots>)
  set_tests_properties(test_viewer PROPERTIES LABELS "es3" TIMEOUT 120 RUN_SERIAL TRUE)
endif()

# The web build (Emscripten) in headless Chromium, WebGL 1 and WebGL 2.
find_program(DMGL_EMCMAKE emcmake)
find_program(DMGL_CHROMIUM chromium)
if(NOT DMGL_EMCMAKE OR NOT DMGL_CHROMIUM)
  message(STATUS "emscripten or chromium missing: the web test is not registered (scripts/deps.sh installs them)")
elseif(NOT DMGL_SANITIZE)
  add_test(NAME test_web COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_web.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-web)
  set_tests_properties(test_web PROPERTIES LABELS "es2;es3" TIMEOUT 1500 RUN_SERIAL TRUE)
endif()

# The API reference is generated from the headers without warnings.
if(DMGL_DOXYGEN)
  add_test(NAME test_docs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_docs.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(test_docs PROPERTIES LABELS "cpu" TIMEOUT 300)
endif()

# GL call counting: exact counts of known sequences, and every bench scene
# within its budget of GL calls per frame (tests/tools/gl_call_budgets.txt).
if(DMGL_GL_COUNT AND NOT EMSCRIPTEN)
  dmgl_test(test_gl_count SOURCES test_gl_count.c PROFILES ${DMGL_ALL_PROFILES})
  add_test(NAME test_gl_count_coverage
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_gl_count_coverage.sh ${PROJECT_SOURCE_DIR})
  set_tests_properties(test_gl_count_coverage PROPERTIES LABELS "cpu" TIMEOUT 60)
endif()
if(DMGL_GL_COUNT AND NOT EMSCRIPTEN AND TARGET dmgl_tools_common)
  dmgl_test(test_gl_budget SOURCES test_gl_budget.c PROFILES ${DMGL_ALL_PROFILES})
  target_link_libraries(test_gl_budget PRIVATE dmgl_tools_common)
  foreach(p ${DMGL_ALL_PROFILES})
    set_property(TEST test_gl_budget.${p} APPEND PROPERTY ENVIRONMENT
                 "DMGL_GL_BUDGETS=${CMAKE_CURRENT_SOURCE_DIR}/gl_call_budgets.txt")
  endforeach()
endif()
