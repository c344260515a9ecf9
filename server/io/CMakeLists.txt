# mpm_io: meshes in and out (assimp, kept inside the .cc files), particle sampling of shapes,
# and the export folder's files (particle PLY, names, manifest, checksums).
find_package(assimp REQUIRED)
find_package(ZLIB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
add_library(mpm_io
  atomic_file.cc
  checksum.cc
  export_names.cc
  manifest.cc
  mesh_export.cc
  mesh_header_check.cc
  mesh_loader.cc
  obj_vertices.cc
  particle_ply.cc
  sampling.cc
  tri_mesh.cc
  winding_number.cc
)
target_link_libraries(mpm_io PUBLIC mpm_core mpm_surface
                             PRIVATE assimp::assimp ZLIB::ZLIB nlohmann_json::nlohmann_json mpm_options)
