# Tests of mpm_service against a real daemon on loopback (generated stubs over real channels).
# ctest names start with the binary's (PREFIXED).
find_package(ZLIB REQUIRED)
find_package(gRPC CONFIG REQUIRED)
foreach(name lifecycle building streaming flow errors security daemon bad_values request_parse nodes
             peers session_list)
  mpm_add_test(service_${name}_test ${name}_test.cc PREFIXED ENGINE_THREADS mpm_service mpm_grpc ZLIB::ZLIB)
endforeach()
# The daemon test runs the real mpmd binary and talks to reflection (libgrpc++_reflection).
target_link_libraries(service_daemon_test PRIVATE gRPC::grpc++_reflection)
target_compile_definitions(service_daemon_test PRIVATE MPMD_PATH="$<TARGET_FILE:mpmd>")
add_dependencies(service_daemon_test mpmd)
