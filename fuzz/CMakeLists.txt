# Fuzz targets (docs/guide/fuzzing.md). With DMGL_FUZZ=ON (clang only) each
# is a libFuzzer binary, fuzz_<name>, and the whole build is instrumented;
# in ordinary builds each is compiled with regress_main.c instead, and the
# test suite runs its seed corpus and kept findings (fuzz/regressions/)
# through it, so that every compiler and the sanitizer build check them.
set(DMGL_FUZZ_TARGETS image obj fluid_api)
if(DMGL_WITH_MODELS)
  list(APPEND DMGL_FUZZ_TARGETS assimp)
endif()

function(dmgl_fuzz_sources name out)
  set(src ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${name}.c)
  if(name STREQUAL "obj")
    # the built-in reader, compiled in as test_obj_reader does: in builds
    # with assimp the library holds the assimp path instead
    list(APPEND src ${PROJECT_SOURCE_DIR}/src/core/model_obj.c)
  endif()
  set(${out} ${src} PARENT_SCOPE)
endfunction()

function(dmgl_fuzz_configure tgt)
  target_link_libraries(${tgt} PRIVATE dmgl_static m)
  target_include_directories(${tgt} PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/include)
  target_compile_options(${tgt} PRIVATE ${DMGL_WARNINGS})
endfunction()

foreach(name ${DMGL_FUZZ_TARGETS})
  dmgl_fuzz_sources(${name} src)
  if(DMGL_FUZZ)
    add_executable(fuzz_${name} ${src})
    dmgl_fuzz_configure(fuzz_${name})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  elseif(DMGL_BUILD_TESTS)
    add_executable(fuzz_regress_${name} ${src} regress_main.c)
    dmgl_fuzz_configure(fuzz_regress_${name})
    set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
      list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    endif()
    add_test(NAME test_fuzz_regressions.${name} COMMAND fuzz_regress_${name} ${inputs})
    set(labels cpu)
    if(name STREQUAL "fluid_api")
      set(labels "es2;es3")
    endif()
    set_tests_properties(test_fuzz_regressions.${name} PROPERTIES LABELS "${labels}" TIMEOUT 300
      ENVIRONMENT "DMGL_LOG=off")
  endif()
endforeach()
