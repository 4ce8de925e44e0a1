# Short programs to copy. Each renders a few frames headless and saves a PNG;
# the test suite runs every one (tests/examples).
file(GLOB DMGL_EXAMPLES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
set(DMGL_EXAMPLE_TARGETS "" CACHE INTERNAL "")
foreach(src ${DMGL_EXAMPLES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(example_${name} ${src})
  target_link_libraries(example_${name} PRIVATE dmgl_static m)
  target_compile_options(example_${name} PRIVATE ${DMGL_WARNINGS})
  set(DMGL_EXAMPLE_TARGETS ${DMGL_EXAMPLE_TARGETS} example_${name} CACHE INTERNAL "")
endforeach()
