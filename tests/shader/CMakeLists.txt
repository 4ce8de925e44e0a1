# Shader validation: every program the library builds, in every language
# it targets, through glslangValidator (Debian package glslang-tools).
add_executable(glsl_programs glsl_programs.c)
target_link_libraries(glsl_programs PRIVATE dmgl_testlib m)
target_compile_options(glsl_programs PRIVATE ${DMGL_WARNINGS})
if(TARGET dmgl-gallery)
  add_test(NAME test_glsl_validate
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_glsl_validate.sh $<TARGET_FILE:glsl_programs> $<TARGET_FILE:dmgl-gallery>
      # each scene builds programs no other one does (fluids, volumes, sky, billboards, shadows)
      fluid2d_fire fluid2d_suzanne fluid3d_smoke_gpu volume_smoke_rotating volume_smoke_suzanne_depth
      shadow_map shadow_planar_floor envmap_static_cube_sky envmap_latlong_sphere billboards billboards_forest)
  set_tests_properties(test_glsl_validate PROPERTIES LABELS "es2;es3" TIMEOUT 300
    ENVIRONMENT "DMGL_TEST_OUT=${DMGL_TEST_OUT};DMGL_LOG=off")
endif()
