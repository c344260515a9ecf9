# mpmctl against a real mpmd process (both binaries as built here).
mpm_add_test(cli_test cli_test.cc ENGINE_THREADS)
target_compile_definitions(cli_test PRIVATE MPMD_PATH="$<TARGET_FILE:mpmd>" MPMCTL_PATH="$<TARGET_FILE:mpmctl>")
add_dependencies(cli_test mpmd mpmctl)
mpm_add_test(durability_test durability_test.cc ENGINE_THREADS)
target_compile_definitions(durability_test PRIVATE MPMD_PATH="$<TARGET_FILE:mpmd>" MPMCTL_PATH="$<TARGET_FILE:mpmctl>")
add_dependencies(durability_test mpmd mpmctl)
# mpmctl view's gateway against a real mpmd, spoken to as the viewer page does (WebSocket).
find_package(Boost 1.74 REQUIRED)
find_package(nlohmann_json REQUIRED)
mpm_add_test(view_test view_test.cc ENGINE_THREADS)
target_link_libraries(view_test PRIVATE Boost::headers nlohmann_json::nlohmann_json Eigen3::Eigen)
target_compile_definitions(view_test PRIVATE MPMD_PATH="$<TARGET_FILE:mpmd>" MPMCTL_PATH="$<TARGET_FILE:mpmctl>")
add_dependencies(view_test mpmd mpmctl)
mpm_add_test(view_protocol_test view_protocol_test.cc mpmctl_lib)
# Three mpmd of one service (--node-id, --peers, a data dir each) driven by mpmctl.
mpm_add_test(cluster_test cluster_test.cc ENGINE_THREADS)
target_compile_definitions(cluster_test PRIVATE MPMD_PATH="$<TARGET_FILE:mpmd>" MPMCTL_PATH="$<TARGET_FILE:mpmctl>")
add_dependencies(cluster_test mpmd mpmctl)
