# Tests of mpm_session (no gRPC), one binary per source file of server/session; ctest names
# start with the binary's ("session_frame_store_test.FrameStoreTest.PutGetRange").
find_package(ZLIB REQUIRED)
mpm_add_test(session_frame_store_test frame_store_test.cc PREFIXED mpm_session ZLIB::ZLIB)
mpm_add_test(session_session_manager_test session_manager_test.cc PREFIXED ENGINE_THREADS mpm_session ZLIB::ZLIB)
mpm_add_test(session_data_dir_test data_dir_test.cc PREFIXED mpm_session)
mpm_add_test(session_scene_recipe_test scene_recipe_test.cc PREFIXED mpm_session)
mpm_add_test(session_progress_rate_test progress_rate_test.cc PREFIXED mpm_session)
mpm_add_test(session_session_id_test session_id_test.cc PREFIXED mpm_session)
