add_executable(mpm_bench mpm_bench.cc)
target_link_libraries(mpm_bench PRIVATE mpm_session mpm_scene mpm_core mpm_options)
target_compile_definitions(mpm_bench PRIVATE MPM_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")

add_executable(surface_bench surface_bench.cc)
target_link_libraries(surface_bench PRIVATE mpm_export mpm_surface mpm_scene mpm_core mpm_options)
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

# Optional: the same inputs through OpenVDB's meshToLevelSet, side by side with
# BuildMeshDistance (the own-builder-or-OpenVDB question). Built only when OpenVDB and TBB are
# installed (Debian: libopenvdb-dev); never a dependency of the service. Found by header and
# library rather than Debian's FindOpenVDB.cmake, whose REQUIRED Boost iostreams lookup would
# fail the whole configure where libboost-iostreams-dev is missing.
find_path(MPM_OPENVDB_INCLUDE_DIR openvdb/tools/MeshToVolume.h)
find_library(MPM_OPENVDB_LIBRARY openvdb)
find_library(MPM_TBB_LIBRARY tbb)
find_path(MPM_IMATH_INCLUDE_DIR half.h PATH_SUFFIXES Imath)  # OpenVDB's half type
find_library(MPM_IMATH_LIBRARY NAMES Imath Imath-3_1)
if(MPM_OPENVDB_INCLUDE_DIR AND MPM_OPENVDB_LIBRARY AND MPM_TBB_LIBRARY AND MPM_IMATH_INCLUDE_DIR
   AND MPM_IMATH_LIBRARY)
  message(STATUS "OpenVDB: ${MPM_OPENVDB_LIBRARY}: building sdf_vdb_compare")
  add_executable(sdf_vdb_compare sdf_vdb_compare.cc)
  target_include_directories(sdf_vdb_compare SYSTEM PRIVATE ${MPM_OPENVDB_INCLUDE_DIR}
                             ${MPM_IMATH_INCLUDE_DIR})
  target_include_directories(sdf_vdb_compare PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(sdf_vdb_compare PRIVATE mpm_geometry mpm_core mpm_options
                        ${MPM_OPENVDB_LIBRARY} ${MPM_TBB_LIBRARY} ${MPM_IMATH_LIBRARY})
else()
  message(STATUS "OpenVDB (libopenvdb-dev) not found: sdf_vdb_compare is not built")
endif()
