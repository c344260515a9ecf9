# mpm_channel: how our C++ code talks to an mpmd as a client (mpmctl, and mpmd to its peers):
# TLS credentials from PEM files, a channel without message size limits, and the names of the
# request metadata of the protocol (metadata.h).
find_package(gRPC CONFIG REQUIRED)
add_library(mpm_channel client_channel.cc)
target_link_libraries(mpm_channel PUBLIC mpm_base gRPC::grpc++ PRIVATE mpm_options)
