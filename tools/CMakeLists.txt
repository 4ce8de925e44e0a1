# Tools: dmgl-gallery, dmgl-bench (and the viewer when GLFW is present).
file(GLOB DMGL_SCENE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scenes/*.c)
add_library(dmgl_tools_common STATIC
  common/scene.c common/scene_registry.c common/apng.c common/plot.c ${DMGL_SCENE_SOURCES})
target_include_directories(dmgl_tools_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(dmgl_tools_common PUBLIC dmgl_static m)
if(EMSCRIPTEN)
  target_include_directories(dmgl_tools_common PRIVATE ${DMGL_STB_INCLUDE_DIR})
else()
  target_link_libraries(dmgl_tools_common PUBLIC PkgConfig::STB)
endif()
target_compile_options(dmgl_tools_common PRIVATE ${DMGL_WARNINGS})
if(EMSCRIPTEN)
  return()  # the web page (web/) uses the scenes; the command-line tools are native
endif()

file(GLOB DMGL_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.c)
add_executable(dmgl-gallery gallery/gallery.c)
target_link_libraries(dmgl-gallery PRIVATE dmgl_tools_common)
target_compile_options(dmgl-gallery PRIVATE ${DMGL_WARNINGS})
add_executable(dmgl-bench ${DMGL_BENCH_SOURCES})
target_link_libraries(dmgl-bench PRIVATE dmgl_tools_common)
target_compile_options(dmgl-bench PRIVATE ${DMGL_WARNINGS})
install(TARGETS dmgl-gallery dmgl-bench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/viewer/CMakeLists.txt)
  add_subdirectory(viewer)
endif()
