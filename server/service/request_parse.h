// The daemon parses its requests itself. gRPC 1.51's generated sync handlers parse a request
// before any handler code runs and answer bytes that do not parse (invalid UTF-8 in a string
// field, a cut message, a flipped byte, groups nested past protobuf's depth limit) with
// INTERNAL and an empty message; SimulationService receives the raw bytes instead
// (simulation_service.cc, OwnParse) and answers INVALID_ARGUMENT with what and where.
#pragma once

#include <google/protobuf/message.h>
#include <grpcpp/support/byte_buffer.h>

#include "base/status.h"

namespace mpm {

// Parses `bytes` into `request`. When they do not parse: INVALID_ARGUMENT "request: cannot
// parse mpm.v1.CreateSessionRequest (N bytes): <the first problem>", the problem with its
// field path where it lies in a field, e.g. "scene.objects[0].name: invalid UTF-8 in a string
// field", "scene: 40 bytes long but 12 left (cut short?)", "byte 0: invalid field tag".
Status ParseRequest(const grpc::ByteBuffer& bytes, google::protobuf::Message* request);

}  // namespace mpm
