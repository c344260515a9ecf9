# mpmctl: the command-line client.
find_package(CLI11 REQUIRED)
add_executable(mpmctl main.cc run_command.cc)
target_include_directories(mpmctl PRIVATE ${PROJECT_SOURCE_DIR}/client)
target_link_libraries(mpmctl PRIVATE mpm_scene mpm_core CLI11::CLI11 mpm_options)
