# mpm_core: the physics. Links Eigen, OpenMP and mpm_base only (no protobuf, gRPC or assimp).
add_library(mpm_core
  collider.cc
  collider_contact.cc
  contact.cc
  diagnostics.cc
  distance_grid.cc
  grid_update.cc
  layer_queue.cc
  material.cc
  particles.cc
  solver.cc
  sparse_grid.cc
  transfer.cc
  validation.cc
)
target_include_directories(mpm_core PUBLIC ${PROJECT_SOURCE_DIR}/server)
target_link_libraries(mpm_core PUBLIC mpm_base Eigen3::Eigen OpenMP::OpenMP_CXX PRIVATE mpm_options)
target_compile_definitions(mpm_core PUBLIC $<$<BOOL:${MPM_DOUBLE}>:MPM_DOUBLE>)
# The AVX-512 clones (hot_kernel.h) pass 64-byte rows (node_lanes.h) between inlined helpers;
# GCC's note that such returns change the ABI without AVX-512 does not apply to inlined code.
set_source_files_properties(grid_update.cc sparse_grid.cc collider_contact.cc PROPERTIES COMPILE_OPTIONS -Wno-psabi)
# transfer.cc's lane loops (svd3_lanes.h, lane_math.h) take square roots and selects: without
# errno and floating-point traps (neither changes a value) they vectorise for AVX2 too.
set_source_files_properties(transfer.cc PROPERTIES COMPILE_OPTIONS "-Wno-psabi;-fno-math-errno;-fno-trapping-math")
