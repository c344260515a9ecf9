# mpm_io: meshes in (assimp, kept inside the .cc files) and particle sampling of shapes.
find_package(assimp REQUIRED)
add_library(mpm_io
  mesh_header_check.cc
  mesh_loader.cc
  obj_vertices.cc
  sampling.cc
  tri_mesh.cc
  winding_number.cc
)
target_link_libraries(mpm_io PUBLIC mpm_core PRIVATE assimp::assimp mpm_options)
