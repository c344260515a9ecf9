#include "channel/client_channel.h"

#include <algorithm>
#include <fstream>
#include <sstream>

#include <grpcpp/create_channel.h>
#include <grpcpp/support/channel_arguments.h>

#include "channel/metadata.h"

namespace mpm {

Status ReadPemFile(const std::string& path, const std::string& flag, std::string* out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return InvalidArgumentError(flag + ": cannot read " + path);
  std::ostringstream s;
  s << in.rdbuf();
  *out = s.str();
  return Status::Ok();
}

Status ClientCredentials(const ClientTls& tls, const std::string& flags,
                         std::shared_ptr<grpc::ChannelCredentials>* creds) {
  if (tls.cert.empty() != tls.key.empty())
    return InvalidArgumentError(flags + "-cert and " + flags + "-key: give both or neither");
  if (tls.ca.empty() && tls.cert.empty()) {
    *creds = grpc::InsecureChannelCredentials();
    return Status::Ok();
  }
  grpc::SslCredentialsOptions ssl;
  if (!tls.ca.empty())
    if (Status s = ReadPemFile(tls.ca, flags + "-ca", &ssl.pem_root_certs); !s.ok()) return s;
  if (!tls.cert.empty()) {
    if (Status s = ReadPemFile(tls.cert, flags + "-cert", &ssl.pem_cert_chain); !s.ok()) return s;
    if (Status s = ReadPemFile(tls.key, flags + "-key", &ssl.pem_private_key); !s.ok()) return s;
  }
  *creds = grpc::SslCredentials(ssl);
  return Status::Ok();
}

std::shared_ptr<grpc::Channel> OpenClientChannel(const std::string& address,
                                                 const std::shared_ptr<grpc::ChannelCredentials>& creds,
                                                 std::chrono::milliseconds max_reconnect_backoff) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(-1);
  args.SetMaxSendMessageSize(-1);
  if (max_reconnect_backoff.count() > 0) {
    const int ms = static_cast<int>(max_reconnect_backoff.count());
    args.SetInt(GRPC_ARG_INITIAL_RECONNECT_BACKOFF_MS, std::min(ms, 1000));
    args.SetInt(GRPC_ARG_MIN_RECONNECT_BACKOFF_MS, std::min(ms, 1000));
    args.SetInt(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS, ms);
  }
  return grpc::CreateCustomChannel(address, creds, args);
}

bool FitsMetadata(const std::string& value) {
  return std::all_of(value.begin(), value.end(), [](char c) { return c >= 0x20 && c <= 0x7e; });
}

void AddSessionMetadata(grpc::ClientContext* context, const std::string& session_id) {
  if (FitsMetadata(session_id)) context->AddMetadata(kSessionMetadata, session_id);
}

}  // namespace mpm
