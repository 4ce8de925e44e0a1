# dmgl.html: the gallery scenes on WebGL 1 (ES 2.0 path) and WebGL 2 (ES 3).
add_executable(dmgl-web web_main.c web_tests.c web_settings.c web_bench.c stb_impl.c)
target_include_directories(dmgl-web PRIVATE ${DMGL_STB_INCLUDE_DIR})
target_link_libraries(dmgl-web PRIVATE dmgl_tools_common)
target_compile_options(dmgl-web PRIVATE -Wall -Wextra -Werror -Wno-unused-parameter)
set_target_properties(dmgl-web PROPERTIES OUTPUT_NAME dmgl SUFFIX .html)
target_link_options(dmgl-web PRIVATE
  -sMIN_WEBGL_VERSION=1 -sMAX_WEBGL_VERSION=2 -sALLOW_MEMORY_GROWTH=1
  -sEXPORTED_FUNCTIONS=_main,_dgw_select_scene,_dgw_set_push_mode,_dgw_set_fire,_dgw_pointer,_dgw_zoom,_dgw_context_lost,_dgw_context_restored,_dgw_setting
  -sEXPORTED_RUNTIME_METHODS=ccall -sMINIFY_HTML=0
  --shell-file ${CMAKE_CURRENT_SOURCE_DIR}/shell.html)
# Suzanne rides along in the page's virtual file system at /assets, where
# dg_asset_dir() looks on the web (read by the OBJ reader).
target_link_options(dmgl-web PRIVATE --preload-file ${PROJECT_SOURCE_DIR}/assets/models/suzanne.obj@/assets/models/suzanne.obj)
