# Tests of mpm_session (no gRPC), one binary per source file of server/session; ctest names
# start with the binary's ("session_frame_store_test.FrameStoreTest.PutGetRange").
find_package(ZLIB REQUIRED)
foreach(name frame_store session_manager)
  mpm_add_test(session_${name}_test ${name}_test.cc PREFIXED mpm_session ZLIB::ZLIB)
endforeach()
mpm_add_test(session_data_dir_test data_dir_test.cc PREFIXED mpm_session)
mpm_add_test(session_scene_recipe_test scene_recipe_test.cc PREFIXED mpm_session)
mpm_add_test(session_progress_rate_test progress_rate_test.cc PREFIXED mpm_session)
