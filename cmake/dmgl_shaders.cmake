# Shaders as files: every GLSL source under src/**/shaders/ (.vert, .frag,
# or .glsl for a piece included by several programs) is embedded into one
# generated C file, with a header dgi_shaders.h declaring, per file,
#   extern const char dgi_shader_<basename>_<ext>[];
# (src/effects/fog/shaders/fog_fs_final.glsl -> dgi_shader_fog_fs_final_glsl).
# One custom command runs cmake/dmgl_embed_shaders.cmake (a -P script: works
# in every build, Emscripten included) and reruns when any shader changes.
# Basenames must be unique across src/: a duplicate stops configure and build.
#
# Sets DMGL_SHADER_FILES, DMGL_SHADER_GEN_DIR (add it to the private include
# path) and DMGL_SHADER_SOURCE (the generated .c, add it to the library).

file(GLOB_RECURSE DMGL_SHADER_FILES CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/src/*.vert ${PROJECT_SOURCE_DIR}/src/*.frag ${PROJECT_SOURCE_DIR}/src/*.glsl)
list(FILTER DMGL_SHADER_FILES INCLUDE REGEX "/shaders/[^/]+$")
list(SORT DMGL_SHADER_FILES)

set(_dmgl_shader_seen "")
foreach(_f IN LISTS DMGL_SHADER_FILES)
  get_filename_component(_name ${_f} NAME)
  list(FIND _dmgl_shader_seen ${_name} _i)
  if(NOT _i EQUAL -1)
    message(FATAL_ERROR "Shader file name ${_name} is used twice under src/ (${_f}); "
                        "shader basenames must be unique (they name dgi_shader_<basename>_<ext>)")
  endif()
  list(APPEND _dmgl_shader_seen ${_name})
endforeach()

set(DMGL_SHADER_GEN_DIR ${PROJECT_BINARY_DIR}/generated)
set(DMGL_SHADER_SOURCE ${DMGL_SHADER_GEN_DIR}/dgi_shaders.c)
set(_dmgl_shader_list ${DMGL_SHADER_GEN_DIR}/dgi_shaders.list)
file(MAKE_DIRECTORY ${DMGL_SHADER_GEN_DIR})
string(REPLACE ";" "\n" _dmgl_shader_lines "${DMGL_SHADER_FILES}")
file(WRITE ${_dmgl_shader_list}.tmp "${_dmgl_shader_lines}\n")
# Rewritten only when the set of files changes, so a reconfigure alone
# does not rebuild the library.
execute_process(COMMAND ${CMAKE_COMMAND} -E copy_if_different ${_dmgl_shader_list}.tmp ${_dmgl_shader_list})

add_custom_command(
  OUTPUT ${DMGL_SHADER_SOURCE} ${DMGL_SHADER_GEN_DIR}/dgi_shaders.h
  COMMAND ${CMAKE_COMMAND} -DLIST=${_dmgl_shader_list} -DOUT_DIR=${DMGL_SHADER_GEN_DIR}
          -P ${PROJECT_SOURCE_DIR}/cmake/dmgl_embed_shaders.cmake
  DEPENDS ${DMGL_SHADER_FILES} ${_dmgl_shader_list} ${PROJECT_SOURCE_DIR}/cmake/dmgl_embed_shaders.cmake
  COMMENT "Embedding the GLSL shaders (src/**/shaders/) into dgi_shaders.c"
  VERBATIM)
add_custom_target(dmgl_shaders DEPENDS ${DMGL_SHADER_SOURCE})
