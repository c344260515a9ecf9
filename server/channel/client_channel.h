// A client channel to an mpmd: plaintext, TLS, or mutual TLS from PEM files. mpmctl's
// connection and the daemon's channels to its peers (--peers) both open theirs here.
#pragma once

#include <chrono>
#include <memory>
#include <string>

#include <grpcpp/channel.h>
#include <grpcpp/client_context.h>
#include <grpcpp/security/credentials.h>

#include "base/status.h"

namespace mpm {

// PEM file paths; all empty: plaintext.
struct ClientTls {
  std::string ca;         // CA bundle that verifies the daemon (TLS)
  std::string cert, key;  // client certificate and key (mutual TLS): both or neither
};

// Reads a PEM (or any) file whole; INVALID_ARGUMENT "<flag>: cannot read <path>".
Status ReadPemFile(const std::string& path, const std::string& flag, std::string* out);

// Credentials for `tls`. Errors name the flags `flags` + "-ca", "-cert", "-key" (`flags`: e.g.
// "--tls" or "--peer-tls"): INVALID_ARGUMENT for a file that cannot be read or a certificate
// without its key.
Status ClientCredentials(const ClientTls& tls, const std::string& flags,
                         std::shared_ptr<grpc::ChannelCredentials>* creds);

// A channel to `address` (host:port) without message size limits (GetFrame replies, scenes
// with embedded meshes; streams stay in 1 MiB chunks). `max_reconnect_backoff` (zero: gRPC's
// default, up to 120 s) bounds the wait between reconnection attempts to a daemon that went
// away.
std::shared_ptr<grpc::Channel> OpenClientChannel(const std::string& address,
                                                 const std::shared_ptr<grpc::ChannelCredentials>& creds,
                                                 std::chrono::milliseconds max_reconnect_backoff = {});

// Whether `value` can be the value of a (text) metadata entry: printable ASCII only.
bool FitsMetadata(const std::string& value);

// Adds x-mpm-session: `session_id` (metadata.h) to a session-scoped call. An id that does not
// fit metadata (gRPC would refuse the call) gets none, and the daemon, which requires none for
// it, answers NOT_FOUND as for any unknown id.
void AddSessionMetadata(grpc::ClientContext* context, const std::string& session_id);

}  // namespace mpm
