#include "cli/connection.h"

#include <cstdio>

#include "channel/client_channel.h"
#include "channel/metadata.h"

namespace mpm::cli {

bool Connection::Open(const GlobalOptions& options, std::string* error) {
  options_ = options;
  std::shared_ptr<grpc::ChannelCredentials> creds;
  if (Status s = ClientCredentials({options.tls_ca, options.tls_cert, options.tls_key}, "--tls", &creds);
      !s.ok()) {
    *error = s.message();
    return false;
  }
  channel_ = OpenClientChannel(options.server, creds);
  sim_ = v1::Simulation::NewStub(channel_);
  health_ = grpc::health::v1::Health::NewStub(channel_);
  return true;
}

std::unique_ptr<grpc::ClientContext> Connection::Context(bool unary) const {
  auto context = std::make_unique<grpc::ClientContext>();
  if (!options_.token.empty()) context->AddMetadata(kAuthorizationMetadata, "Bearer " + options_.token);
  if (unary && options_.timeout > 0)
    context->set_deadline(std::chrono::system_clock::now() +
                          std::chrono::milliseconds(static_cast<long long>(options_.timeout * 1000)));
  return context;
}

std::unique_ptr<grpc::ClientContext> Connection::SessionContext(const std::string& session_id,
                                                                bool unary) const {
  auto context = Context(unary);
  AddSessionMetadata(context.get(), session_id);
  return context;
}

const char* GrpcCodeName(grpc::StatusCode code) {
  static const char* kNames[] = {"OK", "CANCELLED", "UNKNOWN", "INVALID_ARGUMENT", "DEADLINE_EXCEEDED",
                                 "NOT_FOUND", "ALREADY_EXISTS", "PERMISSION_DENIED", "RESOURCE_EXHAUSTED",
                                 "FAILED_PRECONDITION", "ABORTED", "OUT_OF_RANGE", "UNIMPLEMENTED",
                                 "INTERNAL", "UNAVAILABLE", "DATA_LOSS", "UNAUTHENTICATED"};
  const int i = static_cast<int>(code);
  return i >= 0 && i <= 16 ? kNames[i] : "UNKNOWN";
}

int ReportRpcError(const char* command, const grpc::Status& status) {
  std::string message = status.error_message();
  for (char& c : message)
    if (c == '\n') c = ';';  // one line
  std::fprintf(stderr, "mpmctl %s: %s: %s\n", command, GrpcCodeName(status.error_code()), message.c_str());
  return kExitRpc;
}

}  // namespace mpm::cli
