// The client's connection to mpmd: channel (plaintext or TLS), bearer token, deadlines, and
// how RPC failures are reported (one line naming the gRPC code; exit code 2).
#pragma once

#include <chrono>
#include <memory>
#include <string>

#include <grpcpp/grpcpp.h>

#include "grpc/health/v1/health.grpc.pb.h"
#include "mpm/v1/simulation.grpc.pb.h"

namespace mpm::cli {

// Exit codes of every command.
enum ExitCode { kExitOk = 0, kExitUsage = 1, kExitRpc = 2, kExitSessionFailed = 3 };

struct GlobalOptions {
  std::string server = "localhost:50051";  // --server, $MPM_SERVER
  std::string token;                       // --token, $MPM_TOKEN
  std::string tls_ca;                      // --tls-ca: PEM; enables TLS
  std::string tls_cert, tls_key;           // --tls-cert/--tls-key: client certificate (mTLS)
  double timeout = 30;                     // --timeout: seconds per unary call and to connect
  bool json = false;                       // --json
  bool progress = false;                   // --progress: bars even when not on a terminal
  bool quiet = false;                      // --quiet
};

class Connection {
 public:
  // Reads the TLS files; false (with *error) if one cannot be read.
  bool Open(const GlobalOptions& options, std::string* error);

  v1::Simulation::Stub& sim() { return *sim_; }
  grpc::health::v1::Health::Stub& health() { return *health_; }
  // A context with the token and, for unary calls, the --timeout deadline: for the calls that
  // name no session (CreateSession, ListSessions, health).
  std::unique_ptr<grpc::ClientContext> Context(bool unary = true) const;
  // The same plus the session's id as x-mpm-session metadata (channel/metadata.h), for every
  // session-scoped call, so that a balancer routes it to the session's node.
  std::unique_ptr<grpc::ClientContext> SessionContext(const std::string& session_id,
                                                      bool unary = true) const;
  const GlobalOptions& options() const { return options_; }

 private:
  GlobalOptions options_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::Simulation::Stub> sim_;
  std::unique_ptr<grpc::health::v1::Health::Stub> health_;
};

// "mpmctl <command>: NOT_FOUND: session "s-1" not found" on stderr; returns kExitRpc.
int ReportRpcError(const char* command, const grpc::Status& status);
// The canonical name of a gRPC code, e.g. "UNAVAILABLE".
const char* GrpcCodeName(grpc::StatusCode code);

}  // namespace mpm::cli
