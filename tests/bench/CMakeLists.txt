add_executable(mpm_bench mpm_bench.cc)
target_link_libraries(mpm_bench PRIVATE mpm_scene mpm_core mpm_options)
target_compile_definitions(mpm_bench PRIVATE MPM_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
