# The installed package works from outside the tree (find_package and pkg-config).
if(NOT EMSCRIPTEN AND NOT DMGL_SANITIZE)
  add_test(NAME test_package
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_package.sh ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_SOURCE_DIR}
                   ${CMAKE_BINARY_DIR}/test-package)
  set_tests_properties(test_package PROPERTIES LABELS "es3" TIMEOUT 300 RUN_SERIAL TRUE)
endif()
