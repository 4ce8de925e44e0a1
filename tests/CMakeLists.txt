# Test suite. Rendering tests run once per profile and carry its label
# (es1, es2, es3); pure CPU tests carry the label cpu.
set(DMGL_TEST_OUT ${CMAKE_BINARY_DIR}/test-out)
file(MAKE_DIRECTORY ${DMGL_TEST_OUT})

add_library(dmgl_testlib STATIC common/dgtest.c)
target_link_libraries(dmgl_testlib PUBLIC dmgl_static)
target_include_directories(dmgl_testlib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common ${PROJECT_SOURCE_DIR}/src)
target_compile_options(dmgl_testlib PRIVATE ${DMGL_WARNINGS})

# dmgl_test(NAME SOURCES a.c b.c [PROFILES es1 es2 es3] [TIMEOUT s])
# Without PROFILES the test is a CPU test (label cpu).
function(dmgl_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;PROFILES" ${ARGN})
  if(DMGL_DEV_SKIP_MISSING)  # development only: tolerate tests still being written
    foreach(src ${T_SOURCES})
      if(NOT IS_ABSOLUTE ${src})
        set(src ${CMAKE_CURRENT_SOURCE_DIR}/${src})
      endif()
      if(NOT EXISTS ${src})
        message(WARNING "skipping ${name}: ${src} missing")
        return()
      endif()
    endforeach()
  endif()
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE dmgl_testlib m)
  target_compile_options(${name} PRIVATE ${DMGL_WARNINGS})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  set(env "DMGL_TEST_OUT=${DMGL_TEST_OUT}"
          "DMGL_REFERENCE_DIR=${PROJECT_SOURCE_DIR}/tests/reference" "DMGL_LOG=off")
  if(T_PROFILES)
    foreach(p ${T_PROFILES})
      add_test(NAME ${name}.${p} COMMAND ${name} --profile ${p})
      set_tests_properties(${name}.${p} PROPERTIES LABELS "${p}" TIMEOUT ${T_TIMEOUT}
        ENVIRONMENT "${env}")
    endforeach()
  else()
    add_test(NAME ${name} COMMAND ${name})
    set_tests_properties(${name} PROPERTIES LABELS "cpu" TIMEOUT ${T_TIMEOUT} ENVIRONMENT "${env}")
  endif()
endfunction()

set(DMGL_ALL_PROFILES es2 es3)
if(DMGL_WITH_FIXED)
  list(PREPEND DMGL_ALL_PROFILES es1)
endif()

# One folder per layer; each owns its CMakeLists.txt.
set(DMGL_TEST_AREAS core effects fluid fluid3d volume tools examples shader CACHE STRING "Test folders to build")
foreach(area ${DMGL_TEST_AREAS})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
