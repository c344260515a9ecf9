# mpm_session: sessions, scheduling, frame store. No gRPC types.
add_library(mpm_session blob.cc checkpoint.cc data_dir.cc frame_file.cc frame.cc frame_builder.cc frame_codec.cc frame_store.cc log.cc
            session.cc session_manager.cc)
find_package(nlohmann_json REQUIRED)
target_link_libraries(mpm_session PRIVATE nlohmann_json::nlohmann_json)
find_package(ZLIB REQUIRED)
target_link_libraries(mpm_session PUBLIC mpm_scene mpm_surface mpm_io mpm_core
                                  PRIVATE ZLIB::ZLIB mpm_options)
