# Tests of mpm_io, one binary per source file of server/io.
foreach(name atomic_file checksum export_names manifest mesh_export mesh_header_check mesh_loader
             obj_vertices particle_ply sampling tri_mesh winding_number)
  mpm_add_test(${name}_test ${name}_test.cc mpm_io)
endforeach()
# mesh_export_test reads the files back with assimp and parses GLB JSON itself.
find_package(assimp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(mesh_export_test PRIVATE assimp::assimp nlohmann_json::nlohmann_json)
