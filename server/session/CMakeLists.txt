# mpm_session: sessions, scheduling, frame store. No gRPC types.
add_library(mpm_session blob.cc checkpoint.cc data_dir.cc frame_file.cc frame_store.cc recovery.cc
            retention.cc scheduler.cc session.cc session_id.cc session_manager.cc waits.cc worker.cc)
find_package(nlohmann_json REQUIRED)
target_link_libraries(mpm_session PRIVATE nlohmann_json::nlohmann_json)
find_package(ZLIB REQUIRED)
target_link_libraries(mpm_session PUBLIC mpm_run mpm_scene mpm_frame mpm_surface mpm_core mpm_base
                                  PRIVATE ZLIB::ZLIB mpm_options)
