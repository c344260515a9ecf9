// mpm.v1.Simulation over the session layer: authentication, request checks, proto mapping,
// frame streaming in <= 1 MiB chunks. Every handler catches exceptions (INTERNAL) and logs
// failed calls with the session id.
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <deque>
#include <functional>
#include <string>
#include <vector>

#include <grpcpp/generic/async_generic_service.h>

#include "mpm/v1/simulation.grpc.pb.h"
#include "scene/scene_builder.h"
#include "scene/scene_limits.h"
#include "service/auth.h"
#include "service/peers.h"
#include "session/session_manager.h"

namespace mpm {

struct ServiceOptions {
  SceneLimits scene;                            // per-scene limits (BuildScene)
  std::size_t max_scene_bytes = 256u << 20;     // serialized CreateSession request
  std::size_t max_message_bytes = 64u << 20;    // largest GetFrame reply
  std::size_t chunk_bytes = 1u << 20;           // FrameChunk.data size, at most 1 MiB
  std::vector<std::string> mesh_path;           // daemon folders for scenes' relative mesh paths
  // How long CreateSession waits for the admission (meshes loaded, cost estimated) to answer a
  // refusal itself; a later refusal ends the session FAILED.
  std::chrono::milliseconds admission_wait{50};
  // Session-scoped calls must carry x-mpm-session (channel/metadata.h); without it a balancer
  // could not route them. When present it must equal the request's session_id either way.
  bool require_session_metadata = false;
};

class SimulationService final : public v1::Simulation::Service {
 public:
  // `peers` (may be null): the daemon's peers, whose sessions ListSessions merges with its own.
  SimulationService(const ServiceOptions& options, const TokenAuth* auth, SessionManager* sessions,
                    const Peers* peers = nullptr);

  // Every method receives its request as bytes and parses it itself (service/request_parse.h):
  // for gRPC its generated handlers are "generic" ones, replaced under the same names. A
  // server with generic methods needs a generic service: this one, registered with
  // RegisterCallbackGenericService, answers unknown methods UNIMPLEMENTED as gRPC would.
  grpc::CallbackGenericService* unknown_methods() { return &unknown_methods_; }

  // The scene of a session recovered from --data-dir, from the request bytes it was created
  // with (SessionManager::Recover's RebuildFn).
  Status Rebuild(const std::string& request_bytes, SceneSetup* setup) const;

  // Makes open streams end with UNAVAILABLE ("daemon shutting down") within ~0.25 s.
  void StartDraining() { draining_ = true; }
  // Calls of this service being handled now (the daemon's shutdown waits for them).
  int active_calls() const { return active_calls_; }

  grpc::Status CreateSession(grpc::ServerContext*, const v1::CreateSessionRequest*, v1::Session*) override;
  grpc::Status GetSession(grpc::ServerContext*, const v1::GetSessionRequest*, v1::Session*) override;
  grpc::Status ListSessions(grpc::ServerContext*, const v1::ListSessionsRequest*,
                            v1::ListSessionsResponse*) override;
  grpc::Status PauseSession(grpc::ServerContext*, const v1::SessionRequest*, v1::Session*) override;
  grpc::Status ResumeSession(grpc::ServerContext*, const v1::SessionRequest*, v1::Session*) override;
  grpc::Status CancelSession(grpc::ServerContext*, const v1::SessionRequest*, v1::Session*) override;
  grpc::Status DeleteSession(grpc::ServerContext*, const v1::SessionRequest*,
                             v1::DeleteSessionResponse*) override;
  grpc::Status WatchSession(grpc::ServerContext*, const v1::WatchSessionRequest*,
                            grpc::ServerWriter<v1::SessionEvent>*) override;
  grpc::Status StreamFrames(grpc::ServerContext*, const v1::StreamFramesRequest*,
                            grpc::ServerWriter<v1::FrameChunk>*) override;
  grpc::Status GetFrame(grpc::ServerContext*, const v1::GetFrameRequest*, v1::GetFrameResponse*) override;

 private:
  // Pause, Resume and Cancel: a session-scoped action of the manager that answers the session.
  using SessionAction = Status (SessionManager::*)(const std::string& owner, const std::string& id,
                                                   SessionInfo* info);
  // Runs `body` as the handler of `method`: counts the call, authenticates, checks the
  // x-mpm-session metadata of a session-scoped call (`session_id`: the request's; null for the
  // calls that name no session), converts exceptions to INTERNAL, logs failures with the
  // session id, maps the Status.
  grpc::Status Handle(const char* method, const std::string* session_id, const grpc::ServerContext& context,
                      const std::function<Status(const std::string& owner)>& body);
  grpc::Status Act(const char* rpc, SessionAction action, grpc::ServerContext* context,
                   const v1::SessionRequest* request, v1::Session* response);
  // Replaces gRPC's handler of `rpc` by one that parses the request bytes (a bad request:
  // INVALID_ARGUMENT, after authentication), then calls `handler`. Out: the response message,
  // or the ServerWriter of a streaming method.
  template <class Request, class Out>
  void OwnParse(const char* rpc, grpc::Status (SimulationService::*handler)(grpc::ServerContext*,
                                                                            const Request*, Out*));
  // Marks gRPC's handler of `rpc` generic; returns the method's path for its replacement.
  const char* TakeOver(const char* rpc, const google::protobuf::Descriptor* request_type);
  Status Create(const std::string& owner, const v1::CreateSessionRequest& request, v1::Session* out);
  Status Watch(grpc::ServerContext* context, const std::string& owner, const std::string& id,
               grpc::ServerWriter<v1::SessionEvent>* writer);
  Status Stream(grpc::ServerContext* context, const std::string& owner,
                const v1::StreamFramesRequest& request, grpc::ServerWriter<v1::FrameChunk>* writer);
  Status CheckMeshPaths(const v1::Scene& scene) const;
  SceneBuildOptions BuildOptions() const;
  Status BuildSetup(const v1::Scene& scene, SceneSetup* setup, std::vector<std::string>* warnings) const;

  const ServiceOptions options_;
  const TokenAuth* const auth_;
  SessionManager* const sessions_;
  const Peers* const peers_;
  const std::size_t chunk_bytes_;  // options.chunk_bytes in [1, 1 MiB] (the protocol's limit)
  std::atomic<bool> draining_{false};
  std::atomic<int> active_calls_{0};
  std::deque<std::string> method_paths_;  // "/mpm.v1.Simulation/CreateSession"...: gRPC keeps pointers
  grpc::CallbackGenericService unknown_methods_;
};

}  // namespace mpm
