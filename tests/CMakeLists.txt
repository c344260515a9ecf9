find_package(GTest REQUIRED)
include(GoogleTest)

# mpm_add_test(NAME SOURCE [PREFIXED] LIBS...): one test binary per source file, each test
# discovered; PREFIXED names the ctest entries after the binary ("session_frame_store_test.
# FrameStoreTest.PutGetRange", so `ctest -R session` selects them). Every test sees tests/ on
# its include path (shared helpers: tests/support/). Threads sleep at barriers
# (OMP_WAIT_POLICY=passive) so that tests running side by side on a 2-core machine do not
# starve each other; results do not depend on it.
function(mpm_add_test name source)
  cmake_parse_arguments(PARSE_ARGV 2 ARG "PREFIXED" "" "")
  add_executable(${name} ${source})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(${name} PRIVATE ${ARG_UNPARSED_ARGUMENTS} GTest::gtest GTest::gmock
                                        GTest::gtest_main mpm_options)
  set(prefix "")
  if(ARG_PREFIXED)
    set(prefix "${name}.")
  endif()
  gtest_discover_tests(${name} TEST_PREFIX "${prefix}" DISCOVERY_TIMEOUT 60 TEST_LIST ${name}_TESTS)
  # The environment comes from a file ctest reads after the discovered tests: through
  # gtest_discover_tests' PROPERTIES a list keeps only its first entry (CMake 3.25), which
  # left every test without OMP_WAIT_POLICY.
  set(env "MPM_MESH_DIR=${MPM_MESH_DIR};OMP_WAIT_POLICY=passive")
  set(env_file "${CMAKE_CURRENT_BINARY_DIR}/${name}_env.cmake")
  file(WRITE "${env_file}" "if(${name}_TESTS)\n"
       "  set_tests_properties(\${${name}_TESTS} PROPERTIES ENVIRONMENT \"${env}\")\n"
       "endif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${env_file}")
endfunction()

set(MPM_MESH_DIR "${PROJECT_SOURCE_DIR}/../shared/meshes" CACHE PATH "Seed meshes for tests and benchmarks")

add_subdirectory(base)
add_subdirectory(core)
add_subdirectory(surface)
add_subdirectory(geometry)
add_subdirectory(export)
add_subdirectory(wire)
add_subdirectory(scene)
add_subdirectory(run)
add_subdirectory(session)
add_subdirectory(service)
if(TARGET mpmctl AND TARGET mpmd)  # MPM_BUILD_CLIENT=OFF builds no mpmctl to test
  add_subdirectory(cli)
endif()
add_subdirectory(python)
