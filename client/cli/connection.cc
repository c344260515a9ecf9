#include "cli/connection.h"

#include <cstdio>
#include <fstream>
#include <sstream>

namespace mpm::cli {
namespace {

bool ReadPem(const std::string& path, const char* flag, std::string* out, std::string* error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = std::string(flag) + ": cannot read " + path;
    return false;
  }
  std::ostringstream s;
  s << in.rdbuf();
  *out = s.str();
  return true;
}

}  // namespace

bool Connection::Open(const GlobalOptions& options, std::string* error) {
  options_ = options;
  std::shared_ptr<grpc::ChannelCredentials> creds;
  if (options.tls_ca.empty() && options.tls_cert.empty()) {
    creds = grpc::InsecureChannelCredentials();
  } else {
    grpc::SslCredentialsOptions ssl;
    if (!options.tls_ca.empty() && !ReadPem(options.tls_ca, "--tls-ca", &ssl.pem_root_certs, error)) return false;
    if (options.tls_cert.empty() != options.tls_key.empty()) {
      *error = "--tls-cert and --tls-key: give both or neither";
      return false;
    }
    if (!options.tls_cert.empty() &&
        (!ReadPem(options.tls_cert, "--tls-cert", &ssl.pem_cert_chain, error) ||
         !ReadPem(options.tls_key, "--tls-key", &ssl.pem_private_key, error)))
      return false;
    creds = grpc::SslCredentials(ssl);
  }
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(-1);  // GetFrame replies; streams stay in 1 MiB chunks
  args.SetMaxSendMessageSize(-1);     // scenes with embedded meshes
  channel_ = grpc::CreateCustomChannel(options.server, creds, args);
  sim_ = v1::Simulation::NewStub(channel_);
  health_ = grpc::health::v1::Health::NewStub(channel_);
  return true;
}

std::unique_ptr<grpc::ClientContext> Connection::Context(bool unary) const {
  auto context = std::make_unique<grpc::ClientContext>();
  if (!options_.token.empty()) context->AddMetadata("authorization", "Bearer " + options_.token);
  if (unary && options_.timeout > 0)
    context->set_deadline(std::chrono::system_clock::now() +
                          std::chrono::milliseconds(static_cast<long long>(options_.timeout * 1000)));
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
