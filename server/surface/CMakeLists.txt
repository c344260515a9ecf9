# mpm_surface: particle density splat + marching cubes -> SurfaceMesh. Depends on mpm_core only.
add_library(mpm_surface
  anisotropy.cc
  collider_surface.cc
  density_field.cc
  ellipsoid_splat.cc
  field_resample.cc
  in_order_splat.cc
  marching_cubes.cc
  mc_tables.cc
  mesh_measure.cc
  mesher.cc
  taubin.cc
)
target_link_libraries(mpm_surface PUBLIC mpm_core PRIVATE mpm_options)
# in_order_splat.cc's inlined helpers return 32-byte rows; GCC's note that such returns change
# the ABI without AVX does not apply to inlined code.
set_source_files_properties(in_order_splat.cc PROPERTIES COMPILE_OPTIONS -Wno-psabi)
