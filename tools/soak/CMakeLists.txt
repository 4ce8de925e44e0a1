# dmgl-soak: long runs of every fluid engine, storage and profile
# (scripts/soak.sh; not installed).
add_executable(dmgl-soak soak.c)
target_link_libraries(dmgl-soak PRIVATE dmgl_static m)
target_compile_options(dmgl-soak PRIVATE ${DMGL_WARNINGS})
