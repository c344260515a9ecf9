// mpmd: the simulation daemon. Flags -> DaemonOptions -> Daemon; SIGINT/SIGTERM shut it down
// gracefully (health NOT_SERVING, sessions finished or cancelled per --on-shutdown, streams
// ended with UNAVAILABLE).
#include <signal.h>

#include <cstdio>
#include <memory>
#include <string>
#include <thread>

#include <CLI/CLI.hpp>
#include <grpc/support/log.h>

#include "base/log.h"
#include "mpm_version.h"
#include "service/daemon.h"
#include "session/session_id.h"

namespace {

// gRPC's own log lines (errors by default: a busy port, a failed TLS handshake) in our format
// and under --log-level, as warnings.
void GrpcLog(gpr_log_func_args* args) {
  const mpm::LogLevel level =
      args->severity == GPR_LOG_SEVERITY_ERROR ? mpm::LogLevel::kWarning : mpm::LogLevel::kDebug;
  mpm::Log(level, std::string("grpc: ") + args->message);
}

}  // namespace

int main(int argc, char** argv) {
  mpm::DaemonOptions o;
  o.node_id = mpm::DefaultNodeId();
  std::string log_level = "info", on_shutdown = "cancel";
  double shutdown_timeout = 10;
  CLI::App app{"mpmd: MLS-MPM simulation daemon (gRPC service mpm.v1.Simulation)"};
  app.set_version_flag("--version", mpm::kVersion);
  // Flag errors in one line, like the errors Daemon::Start returns.
  app.failure_message([](const CLI::App*, const CLI::Error& e) {
    return std::string("mpmd: ") + e.what() + " (see mpmd --help)\n";
  });
  app.add_option("--listen", o.listen, "Address to listen on, host:port (port 0: any free port)")
      ->capture_default_str();
  app.add_option("--node-id", o.node_id,
                 "This daemon's name in its session ids (s-<node>-<hex>): 1 to 32 of a-z, 0-9, '-' "
                 "(default: the host name's first label, made so)")
      ->capture_default_str();
  app.add_option("--tls-cert", o.tls_cert, "Server certificate chain (PEM); enables TLS with --tls-key")
      ->check(CLI::ExistingFile);
  app.add_option("--tls-key", o.tls_key, "Server private key (PEM)")->check(CLI::ExistingFile);
  app.add_option("--tls-client-ca", o.tls_client_ca,
                 "CA bundle (PEM): require client certificates signed by it (mutual TLS)")
      ->check(CLI::ExistingFile);
  app.add_option("--auth-tokens", o.auth_tokens,
                 "File of 'token client-name' lines; calls need 'authorization: Bearer <token>'")
      ->check(CLI::ExistingFile);
  app.add_option("--max-running", o.sessions.max_running, "Sessions running at once")
      ->capture_default_str()->check(CLI::Range(1, 1024));
  app.add_option("--max-sessions", o.sessions.max_sessions, "Sessions held at once (finished ones count)")
      ->capture_default_str()->check(CLI::Range(1, 1000000));
  app.add_option("--max-sessions-per-client", o.sessions.max_sessions_per_client,
                 "Sessions held at once per client")
      ->capture_default_str()->check(CLI::Range(1, 1000000));
  app.add_option("--threads", o.sessions.threads, "Threads per running session (0: all cores)")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  app.add_option("--max-particles", o.service.scene.max_particles, "Particles per session")
      ->capture_default_str();
  app.add_option("--max-resolution", o.service.scene.max_resolution,
                 "Grid cells along a scene's longest axis")
      ->capture_default_str();
  app.add_option("--max-frames", o.service.scene.max_frames, "Frames per session")->capture_default_str();
  app.add_option("--max-objects", o.service.scene.max_objects, "Objects per scene")->capture_default_str();
  app.add_option("--max-colliders", o.service.scene.max_colliders, "Colliders per scene")->capture_default_str();
  app.add_option("--max-scene-bytes", o.service.max_scene_bytes,
                 "Bytes of a CreateSession request (embedded meshes included), e.g. 256MiB")
      ->capture_default_str()->transform(CLI::AsSizeValue(false));
  app.add_option("--max-mesh-bytes", o.service.scene.max_mesh_bytes, "Bytes of a scene's embedded meshes")
      ->capture_default_str()->transform(CLI::AsSizeValue(false));
  app.add_option("--max-session-memory", o.service.scene.max_session_memory,
                 "Estimated bytes of one session (engine, grid, a frame, mesher), e.g. 16GiB; "
                 "default half of physical memory")
      ->capture_default_str()->transform(CLI::AsSizeValue(false));
  app.add_option("--max-message-bytes", o.service.max_message_bytes,
                 "Largest reply message (GetFrame), e.g. 64MiB")
      ->capture_default_str()->transform(CLI::AsSizeValue(false));
  app.add_option("--frame-memory", o.frame_memory, "Bytes of frames kept in memory, all sessions, e.g. 2GiB")
      ->capture_default_str()->transform(CLI::AsSizeValue(false));
  int admission_wait_ms = static_cast<int>(o.service.admission_wait.count());
  app.add_option("--admission-wait-ms", admission_wait_ms,
                 "How long CreateSession waits for a scene's admission (meshes loaded, cost "
                 "estimated) to answer a refusal itself; a later refusal ends the session FAILED")
      ->capture_default_str()->check(CLI::Range(0, 60000));
  app.add_option("--peers", o.peers.peers,
                 "The other daemons of this service, node=host:port,...: ListSessions answers the "
                 "caller's sessions on all of them (this node's own entry is skipped)");
  app.add_option("--peer-tls-ca", o.peers.tls.ca, "CA bundle (PEM) that verifies the peers: TLS to them")
      ->check(CLI::ExistingFile);
  app.add_option("--peer-tls-cert", o.peers.tls.cert, "Client certificate (PEM) for peers that require one")
      ->check(CLI::ExistingFile);
  app.add_option("--peer-tls-key", o.peers.tls.key, "Its private key (PEM)")->check(CLI::ExistingFile);
  int peer_timeout_ms = static_cast<int>(o.peers.timeout.count());
  app.add_option("--peer-timeout-ms", peer_timeout_ms,
                 "How long ListSessions waits for a peer's answer before naming it unreachable")
      ->capture_default_str()->check(CLI::Range(1, 60000));
  app.add_flag("--require-session-metadata", o.service.require_session_metadata,
               "Refuse session-scoped calls without 'x-mpm-session: <id>' metadata (INVALID_ARGUMENT); "
               "behind a balancer that routes on it, a call without it would land on any node");
  app.add_option("--data-dir", o.data_dir,
                 "Keep every frame, session and checkpoint on disk here; recover them on start");
  app.add_option("--checkpoint-every", o.durability.checkpoint_every,
                 "Frames between engine checkpoints (with --data-dir)")
      ->capture_default_str()->check(CLI::Range(1, 1000000));
  app.add_option("--retain-age", o.durability.retain_seconds,
                 "Delete finished sessions older than this many seconds (0: keep)")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  app.add_option("--retain-bytes", o.durability.retain_bytes,
                 "Delete the oldest finished sessions while the data dir holds more, e.g. 50GiB (0: no cap)")
      ->capture_default_str()->transform(CLI::AsSizeValue(false));
  app.add_option("--mesh-path", o.service.mesh_path,
                 "Folder for scenes' relative mesh paths (repeatable); without it scenes must embed meshes");
  app.add_option("--on-shutdown", on_shutdown, "On SIGTERM/SIGINT: cancel or finish running sessions")
      ->capture_default_str()->check(CLI::IsMember({"cancel", "finish"}));
  app.add_option("--shutdown-timeout", shutdown_timeout, "Seconds --on-shutdown finish waits before cancelling")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  app.add_option("--log-level", log_level, "debug, info, warning, error or off")
      ->capture_default_str()->check(CLI::IsMember({"debug", "info", "warning", "error", "off"}));
  CLI11_PARSE(app, argc, argv);

  mpm::LogLevel level;
  mpm::ParseLogLevel(log_level, &level);
  mpm::SetLogLevel(level);
  gpr_set_log_function(GrpcLog);
  o.on_shutdown = on_shutdown == "finish" ? mpm::ShutdownMode::kFinish : mpm::ShutdownMode::kCancel;
  o.shutdown_timeout = std::chrono::milliseconds(static_cast<long long>(shutdown_timeout * 1000));
  o.service.admission_wait = std::chrono::milliseconds(admission_wait_ms);
  o.peers.timeout = std::chrono::milliseconds(peer_timeout_ms);

  // Signals go to the waiter thread only (blocked everywhere before any thread starts).
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  std::unique_ptr<mpm::Daemon> daemon;
  if (mpm::Status s = mpm::Daemon::Start(o, &daemon); !s.ok()) {
    std::fprintf(stderr, "mpmd: %s\n", s.message().c_str());
    return 1;
  }
  std::thread waiter([&] {
    int signal = 0;
    sigwait(&signals, &signal);
    mpm::Log(mpm::LogLevel::kInfo, std::string("mpmd: received ") + (signal == SIGINT ? "SIGINT" : "SIGTERM"));
    daemon->Shutdown();
  });
  daemon->Wait();
  waiter.join();
  return 0;
}
