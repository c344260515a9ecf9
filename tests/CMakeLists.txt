find_package(GTest REQUIRED)
include(GoogleTest)

# mpm_add_test(NAME SOURCE LIBS...): one test binary per source file, each test discovered.
# Threads sleep at barriers (OMP_WAIT_POLICY=passive) so that tests running side by side on a
# 2-core machine do not starve each other; results do not depend on it.
function(mpm_add_test name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gmock GTest::gtest_main mpm_options)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "MPM_MESH_DIR=${MPM_MESH_DIR};OMP_WAIT_POLICY=passive")
endfunction()

set(MPM_MESH_DIR "${PROJECT_SOURCE_DIR}/../shared/meshes" CACHE PATH "Seed meshes for tests and benchmarks")

add_subdirectory(core)
add_subdirectory(scene)
add_subdirectory(io)
add_subdirectory(surface)
if(TARGET mpmctl AND TARGET mpmd)  # MPM_BUILD_CLIENT=OFF builds no mpmctl to test
  add_subdirectory(cli)
endif()
add_subdirectory(session)
add_subdirectory(service)
add_subdirectory(python)
