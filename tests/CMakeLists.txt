find_package(GTest REQUIRED)
include(GoogleTest)

# mpm_add_test(NAME SOURCE [PREFIXED] [ENGINE_THREADS] LIBS...): one test binary per source
# file, each test discovered; PREFIXED names the ctest entries after the binary
# ("session_frame_store_test.FrameStoreTest.PutGetRange", so `ctest -R session` selects them);
# ENGINE_THREADS: the engine runs on threads the test starts (session workers, a daemon in the
# test or a real mpmd), which the TSan tree runs differently (below). Every test sees tests/ on
# its include path (shared helpers: tests/support/). Threads sleep at barriers
# (OMP_WAIT_POLICY=passive) so that tests running side by side on a 2-core machine do not
# starve each other; results do not depend on it.
function(mpm_add_test name source)
  cmake_parse_arguments(PARSE_ARGV 2 ARG "PREFIXED;ENGINE_THREADS" "" "")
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
  set(env "MPM_MESH_DIR=${MPM_MESH_DIR};OMP_WAIT_POLICY=passive${MPM_SANITIZER_ENV}")
  if(ARG_ENGINE_THREADS)
    string(APPEND env "${MPM_TSAN_ENGINE_THREADS_ENV}")
  else()
    string(APPEND env "${MPM_TSAN_MAIN_THREAD_ENV}")
  endif()
  set(env_file "${CMAKE_CURRENT_BINARY_DIR}/${name}_env.cmake")
  file(WRITE "${env_file}" "if(${name}_TESTS)\n"
       "  set_tests_properties(\${${name}_TESTS} PROPERTIES ENVIRONMENT \"${env}\")\n"
       "endif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${env_file}")
endfunction()

# Sanitizer trees (MPM_SANITIZE, scripts/test.sh --sanitize): every process a test starts
# (mpmd and mpmctl included, which inherit the environment) writes its reports to
# MPM_SANITIZER_REPORTS/<kind>.<pid> instead of stderr, so a daemon killed at the end of a
# test, or a command whose stderr a test compares, still leaves its report behind; test.sh
# fails when any is there. Suppressions (tests/sanitizers/) name only libraries we do not
# build. MPM_SANITIZER_ENV is empty or starts with ";" (appended to the tests' environment).
set(MPM_SANITIZER_ENV "")
set(MPM_SANITIZER_REPORTS "${PROJECT_BINARY_DIR}/sanitizer-reports")
set(supp "${CMAKE_CURRENT_SOURCE_DIR}/sanitizers")
if(MPM_SANITIZE STREQUAL "address")
  string(APPEND MPM_SANITIZER_ENV
         ";ASAN_OPTIONS=log_path=${MPM_SANITIZER_REPORTS}/asan:detect_leaks=1"
         ":check_initialization_order=1:strict_init_order=1"
         ";LSAN_OPTIONS=suppressions=${supp}/lsan.supp:print_suppressions=0"
         ";UBSAN_OPTIONS=log_path=${MPM_SANITIZER_REPORTS}/ubsan:print_stacktrace=1:halt_on_error=1")
elseif(MPM_SANITIZE STREQUAL "thread")
  string(APPEND MPM_SANITIZER_ENV
         ";TSAN_OPTIONS=log_path=${MPM_SANITIZER_REPORTS}/tsan:suppressions=${supp}/tsan.supp"
         ":second_deadlock_stack=1:print_suppressions=0")
  # OpenMP regions entered from the main thread (core, surface, geometry, scene, run tests,
  # several threads per team) run with Archer, clang's OpenMP tool for TSan, which reports
  # libomp's barriers and locks to TSan. libomp loads it by itself from its own folder; it is
  # named here so that a missing one fails at configure time.
  get_filename_component(omp_dir "${OpenMP_omp_LIBRARY}" DIRECTORY)
  find_library(MPM_ARCHER archer HINTS "${omp_dir}" REQUIRED NO_DEFAULT_PATH)
  set(MPM_TSAN_MAIN_THREAD_ENV ";OMP_TOOL_LIBRARIES=${MPM_ARCHER}")
  # ENGINE_THREADS tests run the engine with one OpenMP thread per team and without Archer:
  # with Archer, LLVM 14's libomp dies in __kmpc_end_critical (a null read) once a second
  # thread of the process enters a parallel region, which it does not without the tool; with
  # teams of one no synchronisation inside libomp is left for TSan to miss, and everything
  # the threads of the session layer and gRPC's handlers share stays checked.
  set(MPM_TSAN_ENGINE_THREADS_ENV ";OMP_TOOL=disabled;OMP_NUM_THREADS=1")
endif()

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
  add_subdirectory(viewer)
endif()
add_subdirectory(python)
add_subdirectory(cluster)
