add_executable(mpm_bench mpm_bench.cc)
target_link_libraries(mpm_bench PRIVATE mpm_session mpm_scene mpm_core mpm_options)
target_compile_definitions(mpm_bench PRIVATE MPM_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")

add_executable(surface_bench surface_bench.cc)
target_link_libraries(surface_bench PRIVATE mpm_surface mpm_scene mpm_core mpm_options)
target_compile_definitions(surface_bench PRIVATE MPM_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
if(TARGET mpm_service)
  add_executable(service_bench service_bench.cc)
  target_link_libraries(service_bench PRIVATE mpm_service mpm_wire mpm_grpc mpm_options)
  target_compile_definitions(service_bench PRIVATE MPM_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
  # The hostile scenes (issue 17): reply time and peak RSS growth of an in-process daemon.
  add_executable(admission_bench admission_bench.cc)
  target_link_libraries(admission_bench PRIVATE mpm_service mpm_grpc mpm_options)
  target_include_directories(admission_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
endif()

# Mesh distance fields: build time, size, Sample cost and accuracy (bunny, icospheres).
add_executable(sdf_bench sdf_bench.cc)
target_link_libraries(sdf_bench PRIVATE mpm_geometry mpm_core mpm_options)
target_include_directories(sdf_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
