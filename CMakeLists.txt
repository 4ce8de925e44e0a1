cmake_minimum_required(VERSION 3.16)
project(dmgl VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

option(DMGL_WITH_FIXED "Build the OpenGL ES 1.1 fixed-function backend" ON)
option(DMGL_WITH_MODELS "Model loading (OBJ, glTF) through assimp, if found" ON)
option(DMGL_WITH_GLFW "Window contexts and the viewer through GLFW, if found" ON)
option(DMGL_BUILD_TOOLS "Build dmgl-gallery and dmgl-bench" ON)
option(DMGL_BUILD_TESTS "Build the test suite" ON)
option(DMGL_BUILD_EXAMPLES "Build the examples" ON)
option(DMGL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DMGL_FUZZ "Build the libFuzzer targets in fuzz/ (clang; instruments the whole build)" OFF)
option(DMGL_GL_CHECKS "Check glGetError after each GL operation (default in Debug)" OFF)
# Wrappers around every GL call; counting itself stays off until
# dg_gl_count_enable(true), so the cost when off is one branch per call.
option(DMGL_GL_COUNT "GL call counting by kind (dg_context_gl_stats)" ON)

if(EMSCRIPTEN)
  # The web: WebGL has no fixed-function pipeline; no assimp, GLFW windows,
  # shared libraries or tests (the browser test drives the page instead).
  set(DMGL_WITH_FIXED OFF)
  set(DMGL_WITH_MODELS OFF)
  set(DMGL_WITH_GLFW OFF)
  set(DMGL_BUILD_TESTS OFF)
  set(DMGL_BUILD_EXAMPLES OFF)
  set(DMGL_STB_INCLUDE_DIR /usr/include/stb CACHE PATH "stb headers for the web build")
endif()

if(DMGL_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "DMGL_FUZZ needs clang (libFuzzer): configure with CC=clang")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(DMGL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Warnings as errors for our own code only.
add_compile_definitions(_POSIX_C_SOURCE=200809L)
set(DMGL_WARNINGS -Wall -Wextra -Wpedantic -Werror -Wno-unused-parameter)

find_package(PkgConfig REQUIRED)
if(NOT EMSCRIPTEN)
  pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
  pkg_check_modules(GLESV2 REQUIRED IMPORTED_TARGET glesv2)
  if(DMGL_WITH_FIXED)
    pkg_check_modules(GLESV1 REQUIRED IMPORTED_TARGET glesv1_cm)
  endif()
  pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
  if(DMGL_WITH_MODELS)
    pkg_check_modules(ASSIMP IMPORTED_TARGET assimp)
    if(NOT ASSIMP_FOUND)
      message(STATUS "assimp not found: model loading disabled")
      set(DMGL_WITH_MODELS OFF)
    endif()
  endif()
  if(DMGL_WITH_GLFW)
    pkg_check_modules(GLFW IMPORTED_TARGET glfw3)
    if(NOT GLFW_FOUND)
      message(STATUS "GLFW not found: window contexts and viewer disabled")
      set(DMGL_WITH_GLFW OFF)
    endif()
  endif()
endif()
find_package(Threads REQUIRED)

# Library sources, one folder per layer (see docs/architecture.md).
file(GLOB DMGL_CORE_SOURCES CONFIGURE_DEPENDS src/core/*.c)
file(GLOB DMGL_SHADER_SOURCES CONFIGURE_DEPENDS src/shader/*.c)
file(GLOB DMGL_FIXED_SOURCES CONFIGURE_DEPENDS src/fixed/*.c)
# One folder per effect (src/effects/<effect>/): <effect>.c, <effect>_shader.c, <effect>_fixed.c.
file(GLOB DMGL_EFFECT_SOURCES CONFIGURE_DEPENDS src/effects/*.c src/effects/*/*.c)
file(GLOB DMGL_FLUID_SOURCES CONFIGURE_DEPENDS src/fluid/*.c)
file(GLOB DMGL_VOLUME_SOURCES CONFIGURE_DEPENDS src/volume/*.c)
set(DMGL_SOURCES ${DMGL_CORE_SOURCES} ${DMGL_SHADER_SOURCES} ${DMGL_EFFECT_SOURCES}
    ${DMGL_FLUID_SOURCES} ${DMGL_VOLUME_SOURCES})
if(DMGL_WITH_FIXED)
  list(APPEND DMGL_SOURCES ${DMGL_FIXED_SOURCES})
else()
  # A feature's ES 1.1 half lives in its *_fixed.c, built only with the fixed backend.
  list(FILTER DMGL_SOURCES EXCLUDE REGEX "_fixed\\.c$")
endif()
# Developer aid: leave out sources matching a regex (e.g. a layer in progress).
set(DMGL_DEV_EXCLUDE "" CACHE STRING "Regex of library sources to leave out (development only)")
if(DMGL_DEV_EXCLUDE)
  list(FILTER DMGL_SOURCES EXCLUDE REGEX "${DMGL_DEV_EXCLUDE}")
endif()
# GLSL files under src/**/shaders/ embedded into one generated C file.
include(cmake/dmgl_shaders.cmake)
list(APPEND DMGL_SOURCES ${DMGL_SHADER_SOURCE})
if(DMGL_WITH_MODELS)
  list(APPEND DMGL_SOURCES src/model/model_assimp.c)
endif()
if(DMGL_WITH_GLFW)
  list(APPEND DMGL_SOURCES src/window/window_glfw.c)
endif()

function(dmgl_configure_target tgt)
  target_include_directories(${tgt} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${DMGL_SHADER_GEN_DIR})
  target_compile_options(${tgt} PRIVATE ${DMGL_WARNINGS})
  target_compile_definitions(${tgt} PRIVATE
    $<$<BOOL:${DMGL_WITH_FIXED}>:DMGL_HAVE_FIXED=1>
    $<$<BOOL:${DMGL_WITH_MODELS}>:DMGL_HAVE_MODELS=1>
    $<$<BOOL:${DMGL_WITH_GLFW}>:DMGL_HAVE_GLFW=1>
    $<$<OR:$<CONFIG:Debug>,$<BOOL:${DMGL_GL_CHECKS}>>:DMGL_GL_CHECKS=1>
    $<$<AND:$<BOOL:${DMGL_GL_COUNT}>,$<NOT:$<BOOL:${EMSCRIPTEN}>>>:DMGL_GL_COUNT=1>)
  # Where dg_asset_dir() looks (after $DMGL_ASSET_DIR): the source tree's
  # assets/, then the install tree's; the web page preloads them at /assets.
  if(EMSCRIPTEN)
    target_compile_definitions(${tgt} PRIVATE DMGL_SOURCE_ASSET_DIR="/assets" DMGL_INSTALL_ASSET_DIR="/assets")
  else()
    target_compile_definitions(${tgt} PRIVATE DMGL_SOURCE_ASSET_DIR="${PROJECT_SOURCE_DIR}/assets"
      DMGL_INSTALL_ASSET_DIR="${CMAKE_INSTALL_FULL_DATADIR}/dmgl")
  endif()
  if(EMSCRIPTEN)
    target_include_directories(${tgt} PRIVATE ${DMGL_STB_INCLUDE_DIR})
  else()
    target_link_libraries(${tgt} PRIVATE PkgConfig::EGL PkgConfig::GLESV2 PkgConfig::STB)
    if(DMGL_WITH_FIXED)
      target_link_libraries(${tgt} PRIVATE PkgConfig::GLESV1)
    endif()
    if(DMGL_WITH_MODELS)
      target_link_libraries(${tgt} PRIVATE PkgConfig::ASSIMP)
    endif()
    if(DMGL_WITH_GLFW)
      target_link_libraries(${tgt} PRIVATE PkgConfig::GLFW)
    endif()
  endif()
  target_link_libraries(${tgt} PRIVATE Threads::Threads m ${CMAKE_DL_LIBS})
  set_target_properties(${tgt} PROPERTIES C_VISIBILITY_PRESET hidden OUTPUT_NAME dmgl)
endfunction()

if(NOT EMSCRIPTEN)
  add_library(dmgl SHARED ${DMGL_SOURCES})
  dmgl_configure_target(dmgl)
  target_compile_definitions(dmgl PRIVATE DMGL_SHARED_BUILD=1)
  set_target_properties(dmgl PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
  add_library(dmgl::dmgl ALIAS dmgl)
endif()

add_library(dmgl_static STATIC ${DMGL_SOURCES})
dmgl_configure_target(dmgl_static)
add_library(dmgl::dmgl_static ALIAS dmgl_static)

# Tools, tests and examples link the static library so that they can also
# reach the internal headers (the tests check internals such as shaders).
if(DMGL_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
if(DMGL_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(DMGL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(NOT EMSCRIPTEN AND (DMGL_FUZZ OR DMGL_BUILD_TESTS))
  add_subdirectory(fuzz)
endif()

if(EMSCRIPTEN)
  add_subdirectory(web)
  return()
endif()

# Install: headers, both libraries, CMake package and pkg-config file.
install(TARGETS dmgl dmgl_static EXPORT dmglTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/dmgl DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY assets/ DESTINATION ${CMAKE_INSTALL_DATADIR}/dmgl)
install(EXPORT dmglTargets NAMESPACE dmgl:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/dmgl)
configure_package_config_file(cmake/dmglConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/dmglConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/dmgl)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/dmglConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/dmglConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/dmglConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/dmgl)
set(DMGL_PC_REQUIRES_PRIVATE "egl glesv2 stb")
if(DMGL_WITH_FIXED)
  string(APPEND DMGL_PC_REQUIRES_PRIVATE " glesv1_cm")
endif()
if(DMGL_WITH_MODELS)
  string(APPEND DMGL_PC_REQUIRES_PRIVATE " assimp")
endif()
if(DMGL_WITH_GLFW)
  string(APPEND DMGL_PC_REQUIRES_PRIVATE " glfw3")
endif()
file(RELATIVE_PATH DMGL_PC_PREFIX_REL "/p/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/p")
configure_file(cmake/dmgl.pc.in ${CMAKE_CURRENT_BINARY_DIR}/dmgl.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/dmgl.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# API reference from the header comments: cmake --build build --target docs
find_program(DMGL_DOXYGEN doxygen)
if(DMGL_DOXYGEN)
  set(DMGL_DOCS_OUT ${CMAKE_BINARY_DIR}/docs)
  configure_file(docs/Doxyfile.in ${CMAKE_BINARY_DIR}/Doxyfile @ONLY)
  add_custom_target(docs COMMAND ${CMAKE_COMMAND} -E make_directory ${DMGL_DOCS_OUT}
                    COMMAND ${DMGL_DOXYGEN} ${CMAKE_BINARY_DIR}/Doxyfile
                    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} COMMENT "API reference into ${DMGL_DOCS_OUT}/html")
endif()
