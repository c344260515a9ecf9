# Tests of mpm_session (no gRPC), one binary per source file of server/session.
#
# mpm_add_test (tests/CMakeLists.txt) with the binary's name as the ctest prefix
# ("session_frame_store_test.FrameStoreTest.PutGetRange"), so that `ctest -R session` selects
# these; keep its environment in step with mpm_add_test's.
function(mpm_add_prefixed_test name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gmock GTest::gtest_main mpm_options)
  gtest_discover_tests(${name} TEST_PREFIX "${name}." DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "MPM_MESH_DIR=${MPM_MESH_DIR};OMP_WAIT_POLICY=passive")
endfunction()

find_package(ZLIB REQUIRED)
foreach(name frame_store frame_codec session_manager)
  mpm_add_prefixed_test(session_${name}_test ${name}_test.cc mpm_session ZLIB::ZLIB)
endforeach()
mpm_add_prefixed_test(session_data_dir_test data_dir_test.cc mpm_session)
mpm_add_prefixed_test(session_frame_builder_test frame_builder_test.cc mpm_session)
