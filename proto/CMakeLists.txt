# mpm_proto: C++ types generated from proto/ at build time (nothing generated is committed).
find_package(Protobuf REQUIRED)
set(MPM_PROTOS ${CMAKE_CURRENT_SOURCE_DIR}/mpm/v1/scene.proto)
add_library(mpm_proto ${MPM_PROTOS})
protobuf_generate(TARGET mpm_proto LANGUAGE cpp IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
                  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(mpm_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(mpm_proto PUBLIC protobuf::libprotobuf)
