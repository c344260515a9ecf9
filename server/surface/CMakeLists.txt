# mpm_surface: particle density splat + marching cubes -> SurfaceMesh. Depends on mpm_core only.
add_library(mpm_surface
  anisotropy.cc
  collider_surface.cc
  density_field.cc
  ellipsoid_splat.cc
  field_resample.cc
  marching_cubes.cc
  mc_tables.cc
  mesh_measure.cc
  mesher.cc
  taubin.cc
)
target_link_libraries(mpm_surface PUBLIC mpm_core PRIVATE mpm_options)
