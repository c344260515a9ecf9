// Daemon: the gRPC server of mpmd (Simulation service, grpc.health.v1, reflection) over a
// FrameStore and a SessionManager. main.cc turns flags into DaemonOptions; tests start one on
// port 0 in-process.
#pragma once

#include <chrono>
#include <memory>
#include <mutex>
#include <string>

#include <grpcpp/server.h>

#include "base/status.h"
#include "service/auth.h"
#include "service/peers.h"
#include "service/simulation_service.h"
#include "session/frame_store.h"
#include "session/session_manager.h"

namespace mpm {

struct DaemonOptions {
  std::string listen = "127.0.0.1:50051";  // host:port; port 0 picks a free one
  std::string node_id;                     // carried by session ids (session_id.h); empty: DefaultNodeId()
  std::string tls_cert, tls_key;           // PEM files; both or neither
  std::string tls_client_ca;               // PEM; set: clients must present a certificate it signed
  std::string auth_tokens;                 // file of "token client-name" lines; empty: no auth
  std::size_t frame_memory = std::size_t(2) << 30;  // bytes of frames held in memory, all sessions
  std::string data_dir;          // frames, metadata, checkpoints on disk; empty: memory only
  DurabilityOptions durability;  // checkpoints and retention (with data_dir)
  SessionLimits sessions;
  ServiceOptions service;
  PeerOptions peers;  // the other daemons whose sessions ListSessions merges (peers.h)
  ShutdownMode on_shutdown = ShutdownMode::kCancel;
  std::chrono::milliseconds shutdown_timeout{10000};  // kFinish: longest wait for sessions
};

class Daemon {
 public:
  // Builds and starts the server. INVALID_ARGUMENT for a bad node id or bad TLS/token files,
  // UNAVAILABLE when the address cannot be bound.
  static Status Start(const DaemonOptions& options, std::unique_ptr<Daemon>* daemon);
  ~Daemon();

  int port() const { return port_; }
  // Health NOT_SERVING, refuse new sessions, finish or cancel sessions per on_shutdown, end
  // open streams with UNAVAILABLE, stop the server. Idempotent and thread-safe (a second
  // caller returns once the first has finished).
  void Shutdown();
  // Blocks until the server has stopped.
  void Wait();

  // The daemon's frame store and sessions (for tests and tools; the RPCs are the interface).
  const FrameStore& frame_store() const { return *store_; }
  const SessionManager& sessions() const { return *sessions_; }
  // Calls of the Simulation service being handled now.
  int active_calls() const;

 private:
  Daemon() = default;
  DaemonOptions options_;
  TokenAuth auth_;
  DataDir disk_;
  std::unique_ptr<FrameStore> store_;
  std::unique_ptr<SessionManager> sessions_;
  Peers peers_;
  std::unique_ptr<SimulationService> service_;
  std::unique_ptr<grpc::Server> server_;
  int port_ = 0;
  std::mutex shutdown_mu_;
  bool shut_down_ = false;
};

}  // namespace mpm
