# mpm_proto: C++ messages generated from proto/ at build time (nothing generated is committed).
# mpm_grpc: the Simulation service stubs and grpc.health.v1 (from Debian's grpc-proto).
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
set(MPM_PROTOS ${CMAKE_CURRENT_SOURCE_DIR}/mpm/v1/scene.proto
               ${CMAKE_CURRENT_SOURCE_DIR}/mpm/v1/simulation.proto)
add_library(mpm_proto ${MPM_PROTOS})
protobuf_generate(TARGET mpm_proto LANGUAGE cpp IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
                  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(mpm_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(mpm_proto PUBLIC protobuf::libprotobuf)

set(MPM_GRPC_PROTO_DIR /usr/share/grpc-proto CACHE PATH "grpc-proto's folder (grpc/health/v1/health.proto)")
set(MPM_HEALTH_PROTO ${MPM_GRPC_PROTO_DIR}/grpc/health/v1/health.proto)
if(NOT EXISTS ${MPM_HEALTH_PROTO})
  message(FATAL_ERROR "${MPM_HEALTH_PROTO} not found: install Debian's grpc-proto (scripts/deps.sh)")
endif()
# health.proto lies outside this folder, where protobuf_generate cannot place its outputs.
set(MPM_HEALTH_OUT ${CMAKE_CURRENT_BINARY_DIR}/grpc/health/v1)
add_custom_command(
  OUTPUT ${MPM_HEALTH_OUT}/health.pb.cc ${MPM_HEALTH_OUT}/health.pb.h
         ${MPM_HEALTH_OUT}/health.grpc.pb.cc ${MPM_HEALTH_OUT}/health.grpc.pb.h
  COMMAND protobuf::protoc -I ${MPM_GRPC_PROTO_DIR} --cpp_out ${CMAKE_CURRENT_BINARY_DIR}
          --grpc_out ${CMAKE_CURRENT_BINARY_DIR}
          --plugin=protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin> ${MPM_HEALTH_PROTO}
  DEPENDS ${MPM_HEALTH_PROTO} protobuf::protoc gRPC::grpc_cpp_plugin
  COMMENT "Generating grpc.health.v1 C++ stubs")
add_library(mpm_grpc ${MPM_HEALTH_OUT}/health.pb.cc ${MPM_HEALTH_OUT}/health.grpc.pb.cc)
protobuf_generate(TARGET mpm_grpc LANGUAGE grpc GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
                  PLUGIN protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>
                  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
                  PROTOS ${CMAKE_CURRENT_SOURCE_DIR}/mpm/v1/simulation.proto
                  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(mpm_grpc PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(mpm_grpc PUBLIC mpm_proto gRPC::grpc++)
