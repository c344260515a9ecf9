#include "service/daemon.h"

#include <algorithm>
#include <thread>

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/health_check_service_interface.h>
#include <grpcpp/security/server_credentials.h>
#include <grpcpp/server_builder.h>

#include "base/log.h"
#include "channel/client_channel.h"
#include "session/session_id.h"

namespace mpm {
namespace {

Status Credentials(const DaemonOptions& o, std::shared_ptr<grpc::ServerCredentials>* creds) {
  if (o.tls_cert.empty() != o.tls_key.empty())
    return InvalidArgumentError("--tls-cert and --tls-key: give both or neither");
  if (o.tls_cert.empty()) {
    if (!o.tls_client_ca.empty()) return InvalidArgumentError("--tls-client-ca: needs --tls-cert and --tls-key");
    *creds = grpc::InsecureServerCredentials();
    return Status::Ok();
  }
  grpc::SslServerCredentialsOptions ssl;
  grpc::SslServerCredentialsOptions::PemKeyCertPair pair;
  if (Status s = ReadPemFile(o.tls_key, "--tls-key", &pair.private_key); !s.ok()) return s;
  if (Status s = ReadPemFile(o.tls_cert, "--tls-cert", &pair.cert_chain); !s.ok()) return s;
  ssl.pem_key_cert_pairs.push_back(pair);
  if (!o.tls_client_ca.empty()) {
    if (Status s = ReadPemFile(o.tls_client_ca, "--tls-client-ca", &ssl.pem_root_certs); !s.ok()) return s;
    ssl.client_certificate_request = GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY;
  }
  *creds = grpc::SslServerCredentials(ssl);
  return Status::Ok();
}

// ", peers n2=host:port n3=host:port" for the start-up line; empty without peers.
std::string PeersText(const Peers& peers) {
  std::string out;
  for (const PeerAddress& p : peers.addresses()) out += (out.empty() ? ", peers " : " ") + p.node + "=" + p.address;
  return out;
}

}  // namespace

Status Daemon::Start(const DaemonOptions& options, std::unique_ptr<Daemon>* daemon) {
  std::unique_ptr<Daemon> d(new Daemon());
  d->options_ = options;
  if (d->options_.node_id.empty()) d->options_.node_id = DefaultNodeId();
  if (Status s = CheckNodeId(d->options_.node_id); !s.ok()) return s;
  if (!options.auth_tokens.empty())
    if (Status s = TokenAuth::Load(options.auth_tokens, &d->auth_); !s.ok()) return s;
  std::shared_ptr<grpc::ServerCredentials> creds;
  if (Status s = Credentials(options, &creds); !s.ok()) return s;
  if (Status s = d->peers_.Open(options.peers, d->options_.node_id); !s.ok()) return s;

  if (!options.data_dir.empty())
    if (Status s = d->disk_.Open(options.data_dir); !s.ok()) return s;
  d->store_ = std::make_unique<FrameStore>(options.frame_memory, &d->disk_);
  SessionLimits limits = options.sessions;
  limits.max_session_memory = options.service.scene.max_session_memory;  // one flag: both checks
  d->sessions_ = std::make_unique<SessionManager>(limits, d->store_.get(), &d->disk_,
                                                  options.durability, d->options_.node_id);
  d->service_ = std::make_unique<SimulationService>(options.service, &d->auth_, d->sessions_.get(), &d->peers_);
  SimulationService* service = d->service_.get();
  d->sessions_->Recover([service](const std::string& request, SceneSetup* setup) {
    return service->Rebuild(request, setup);
  });

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  // gRPC sets SO_REUSEPORT by default: a second daemon on a busy port would then start and
  // share (steal) the first one's connections. Refuse a busy port instead.
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  builder.AddListeningPort(options.listen, creds, &d->port_);
  builder.RegisterService(d->service_.get());
  builder.RegisterCallbackGenericService(d->service_->unknown_methods());
  const auto max_receive = std::max(options.service.max_scene_bytes + (1u << 20), std::size_t(4) << 20);
  builder.SetMaxReceiveMessageSize(static_cast<int>(std::min<std::size_t>(max_receive, INT32_MAX)));
  builder.SetMaxSendMessageSize(static_cast<int>(std::min<std::size_t>(options.service.max_message_bytes, INT32_MAX)));
  d->server_ = builder.BuildAndStart();
  if (!d->server_ || d->port_ == 0)
    return {StatusCode::kUnavailable,
            "--listen: cannot listen on " + options.listen + " (address in use or not local" +
                (options.tls_cert.empty() ? "" : ", or --tls-cert / --tls-key rejected") + ")"};
  // "" is the whole server; the service's own name too, for clients that check it.
  d->server_->GetHealthCheckService()->SetServingStatus(true);
  d->server_->GetHealthCheckService()->SetServingStatus(v1::Simulation::service_full_name(), true);
  Log(LogLevel::kInfo, "mpmd listening on " + options.listen + " (port " + std::to_string(d->port_) +
                           ", node " + d->options_.node_id +
                           (options.tls_cert.empty() ? ", plaintext" : ", TLS") +
                           (options.tls_client_ca.empty() ? "" : ", client certificates required") +
                           (d->auth_.enabled() ? ", token auth" : "") + PeersText(d->peers_) + ")");
  *daemon = std::move(d);
  return Status::Ok();
}

void Daemon::Shutdown() {
  std::lock_guard lock(shutdown_mu_);
  if (shut_down_ || !server_) return;  // done, or Start failed before the server ran
  shut_down_ = true;
  Log(LogLevel::kInfo, std::string("mpmd shutting down (") +
                           (options_.on_shutdown == ShutdownMode::kFinish ? "finishing" : "cancelling") +
                           " sessions)");
  server_->GetHealthCheckService()->SetServingStatus(false);
  // Cancelling: open streams end with UNAVAILABLE at once (rather than OK or OUT_OF_RANGE for
  // the frames their cancelled session will never produce). Finishing: they follow their
  // sessions to the end first.
  if (options_.on_shutdown == ShutdownMode::kCancel) service_->StartDraining();
  sessions_->Shutdown(options_.on_shutdown, options_.shutdown_timeout);
  service_->StartDraining();
  // Our calls end within ~0.25 s now (streams drain, unary calls are short): give them up to
  // 2 s, then stop at once. A grpc::Server::Shutdown deadline alone would also wait for every
  // idle client connection to go away, i.e. always the whole deadline while a client is
  // connected.
  const auto grace = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (service_->active_calls() > 0 && std::chrono::steady_clock::now() < grace)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  // A handler that has returned may still be sending its status; a call cancelled at that
  // moment would end with gRPC's own UNAVAILABLE "Cancelling all calls" instead of ours.
  // kStatusFlush lets those finish (with a client connected, Shutdown waits all of it).
  constexpr auto kStatusFlush = std::chrono::milliseconds(250);
  server_->Shutdown(std::chrono::system_clock::now() + kStatusFlush);
  Log(LogLevel::kInfo, "mpmd stopped");
}

void Daemon::Wait() {
  if (server_) server_->Wait();
}

Daemon::~Daemon() {
  Shutdown();
  Wait();
}

int Daemon::active_calls() const { return service_->active_calls(); }

}  // namespace mpm
