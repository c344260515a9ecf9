# mpmctl: the command-line client (daemon commands over gRPC, plus `run` with the embedded engine).
find_package(CLI11 REQUIRED)
add_library(mpmctl_lib connection.cc frames_command.cc output.cc run_command.cc
            scene_embed.cc session_commands.cc)
target_include_directories(mpmctl_lib PUBLIC ${PROJECT_SOURCE_DIR}/client)
target_link_libraries(mpmctl_lib PUBLIC mpm_run mpm_wire mpm_wire_proto mpm_export mpm_grpc mpm_scene
                                 mpm_core mpm_channel CLI11::CLI11 PRIVATE mpm_options)
add_executable(mpmctl main.cc)
target_link_libraries(mpmctl PRIVATE mpmctl_lib mpm_options)
