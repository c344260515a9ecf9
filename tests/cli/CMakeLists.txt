# mpmctl against a real mpmd process (both binaries as built here).
mpm_add_test(cli_test cli_test.cc ENGINE_THREADS)
target_compile_definitions(cli_test PRIVATE MPMD_PATH="$<TARGET_FILE:mpmd>" MPMCTL_PATH="$<TARGET_FILE:mpmctl>")
add_dependencies(cli_test mpmd mpmctl)
mpm_add_test(durability_test durability_test.cc ENGINE_THREADS)
target_compile_definitions(durability_test PRIVATE MPMD_PATH="$<TARGET_FILE:mpmd>" MPMCTL_PATH="$<TARGET_FILE:mpmctl>")
add_dependencies(durability_test mpmd mpmctl)
# Three mpmd of one service (--node-id, --peers, a data dir each) driven by mpmctl.
mpm_add_test(cluster_test cluster_test.cc ENGINE_THREADS)
target_compile_definitions(cluster_test PRIVATE MPMD_PATH="$<TARGET_FILE:mpmd>" MPMCTL_PATH="$<TARGET_FILE:mpmctl>")
add_dependencies(cluster_test mpmd mpmctl)
