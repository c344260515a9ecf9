# mpm_service: gRPC handlers over the session layer, auth, the daemon's server. The one place
# where our Status becomes grpc::Status.
find_package(gRPC CONFIG REQUIRED)
add_library(mpm_service auth.cc daemon.cc grpc_status.cc peers.cc proto_convert.cc request_parse.cc
            session_list.cc simulation_service.cc)
target_link_libraries(mpm_service PUBLIC mpm_session mpm_wire_proto mpm_grpc mpm_channel gRPC::grpc++ PRIVATE gRPC::grpc++_reflection mpm_options)

find_package(CLI11 REQUIRED)
add_executable(mpmd ../main.cc)
target_link_libraries(mpmd PRIVATE mpm_service CLI11::CLI11 mpm_options)
