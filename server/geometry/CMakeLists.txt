# mpm_geometry: triangle meshes in (assimp, kept inside the .cc files; header checks, the OBJ
# vertex scan), winding numbers, nearest-triangle queries, mesh distance fields, and particle
# sampling of shapes.
find_package(assimp REQUIRED)
add_library(mpm_geometry
  boundary_caps.cc
  mesh_header_check.cc
  mesh_distance.cc
  mesh_loader.cc
  obj_vertices.cc
  off_reading.cc
  sampling.cc
  tri_mesh.cc
  triangle_bvh.cc
  winding_number.cc
)
target_link_libraries(mpm_geometry PUBLIC mpm_core mpm_base PRIVATE assimp::assimp mpm_options)
