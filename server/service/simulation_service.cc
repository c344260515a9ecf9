#include "service/simulation_service.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <exception>
#include <functional>
#include <memory>

#include "base/checksum.h"
#include "base/log.h"
#include "base/message_text.h"
#include "channel/client_channel.h"
#include "channel/metadata.h"
#include "scene/mesh_resolver.h"
#include "scene/scene_builder.h"
#include "service/grpc_status.h"
#include "service/proto_convert.h"
#include "service/request_parse.h"
#include "service/session_list.h"
#include "session/cancel_reason.h"
#include "wire/frame_proto.h"

namespace mpm {
namespace {

using SteadyClock = std::chrono::steady_clock;
constexpr auto kPollInterval = std::chrono::milliseconds(250);  // cancellation / drain checks

// The status of calls refused or ended while draining: the text of a shutdown cancel.
const Status kDraining{StatusCode::kUnavailable, CancelReasonText(CancelReason::kShutdown)};

// Frame headers name the session's objects and their materials, and the colliders whose
// surfaces they carry (PlanFrame leaves them empty): `frame`'s, when `spec` asks for them.
void NameObjects(const SessionInfo& info, const FrameContentSpec& spec, const Frame& frame,
                 FrameHeader* header) {
  for (const SceneObject& o : info.objects) {
    header->object_names.push_back(o.name);
    header->object_materials.push_back(o.material);
  }
  if (!spec.colliders) return;
  header->collider_names = ShownColliderNames(info.colliders);
  header->collider_names.resize(std::min(header->collider_names.size(), frame.collider_meshes.size()));
}

// x-mpm-session of a session-scoped call for session `id` (channel/metadata.h): when present,
// every value must be `id` (a balancer routed the call by it); `required`
// (--require-session-metadata): it must be present, unless `id` cannot be a metadata value.
Status CheckSessionMetadata(const grpc::ServerContext& context, const std::string& id, bool required) {
  const auto [begin, end] = context.client_metadata().equal_range(kSessionMetadata);
  if (begin == end && required && FitsMetadata(id))
    return InvalidArgumentError(std::string("missing \"") + kSessionMetadata +
                                ": <session id>\" metadata: this daemon (--require-session-metadata) "
                                "needs every session-scoped call to name its session there");
  for (auto it = begin; it != end; ++it) {
    const std::string_view value(it->second.data(), it->second.size());
    if (value != id)
      return InvalidArgumentError(std::string(kSessionMetadata) + " metadata \"" + CapEcho(value) +
                                  "\" is not the request's session_id \"" + CapEcho(id) + "\"");
  }
  return Status::Ok();
}

Status CheckLabels(const google::protobuf::Map<std::string, std::string>& labels, const char* field) {
  constexpr std::size_t kMaxLabels = 64;
  if (labels.size() > kMaxLabels)
    return InvalidArgumentError(std::string(field) + ": more than 64 labels");
  for (const auto& [k, v] : labels) {
    if (k.empty() || k.size() > 63)
      return InvalidArgumentError(std::string(field) + ": key \"" + CapEcho(k) + "\" must be 1 to 63 bytes");
    if (v.size() > 255)
      return InvalidArgumentError(std::string(field) + "[\"" + k + "\"]: value longer than 255 bytes");
  }
  return Status::Ok();
}

// gRPC's sync handler of a method whose handler receives the request bytes: unary (Out: the
// response) or server streaming (Out: its writer).
template <class Out>
struct RawRequestHandler {
  using type = grpc::internal::RpcMethodHandler<SimulationService, grpc::ByteBuffer, Out>;
  static constexpr auto kRpcType = grpc::internal::RpcMethod::NORMAL_RPC;
};
template <class Response>
struct RawRequestHandler<grpc::ServerWriter<Response>> {
  using type = grpc::internal::ServerStreamingHandler<SimulationService, grpc::ByteBuffer, Response>;
  static constexpr auto kRpcType = grpc::internal::RpcMethod::SERVER_STREAMING;
};

}  // namespace

grpc::Status SimulationService::Handle(const char* method, const std::string* session_id,
                                       const grpc::ServerContext& context,
                                       const std::function<Status(const std::string& owner)>& body) {
  struct Count {
    std::atomic<int>* n;
    ~Count() { --*n; }
  } count{&active_calls_};
  ++active_calls_;
  Status status;
  std::string owner;
  try {
    status = auth_->Authenticate(context, &owner);
    if (status.ok() && session_id)
      status = CheckSessionMetadata(context, *session_id, options_.require_session_metadata);
    if (status.ok()) status = body(owner);
  } catch (const std::exception& e) {
    status = InternalError(std::string("unexpected error: ") + e.what());
  } catch (...) {
    status = InternalError("unexpected error");
  }
  if (!status.ok()) {
    const LogLevel level = status.code() == StatusCode::kInternal ? LogLevel::kError : LogLevel::kWarning;
    Log(level, std::string(method) + (session_id && !session_id->empty() ? " session " + *session_id : "") +
                   (owner.empty() ? "" : " client " + owner) + " failed: " + status.ToString());
  }
  return ToGrpcStatus(status);
}

SimulationService::SimulationService(const ServiceOptions& options, const TokenAuth* auth,
                                     SessionManager* sessions, const Peers* peers)
    : options_(options),
      auth_(auth),
      sessions_(sessions),
      peers_(peers),
      chunk_bytes_(std::clamp<std::size_t>(options.chunk_bytes, 1, std::size_t(1) << 20)) {
  OwnParse("CreateSession", &SimulationService::CreateSession);
  OwnParse("GetSession", &SimulationService::GetSession);
  OwnParse("ListSessions", &SimulationService::ListSessions);
  OwnParse("PauseSession", &SimulationService::PauseSession);
  OwnParse("ResumeSession", &SimulationService::ResumeSession);
  OwnParse("CancelSession", &SimulationService::CancelSession);
  OwnParse("DeleteSession", &SimulationService::DeleteSession);
  OwnParse("WatchSession", &SimulationService::WatchSession);
  OwnParse("StreamFrames", &SimulationService::StreamFrames);
  OwnParse("GetFrame", &SimulationService::GetFrame);
}

const char* SimulationService::TakeOver(const char* rpc, const google::protobuf::Descriptor* request_type) {
  const google::protobuf::ServiceDescriptor* service =
      google::protobuf::DescriptorPool::generated_pool()->FindServiceByName(v1::Simulation::service_full_name());
  const google::protobuf::MethodDescriptor* method = service->FindMethodByName(rpc);
  if (!method || method->input_type() != request_type) {  // the table above is wrong
    Log(LogLevel::kError, std::string("mpm.v1.Simulation has no method ") + rpc + " taking " +
                              request_type->full_name());
    std::abort();
  }
  MarkMethodGeneric(method->index());  // generated handlers are added in the .proto's order
  method_paths_.push_back("/" + service->full_name() + "/" + rpc);
  return method_paths_.back().c_str();
}

template <class Request, class Out>
void SimulationService::OwnParse(const char* rpc, grpc::Status (SimulationService::*handler)(
                                                      grpc::ServerContext*, const Request*, Out*)) {
  const char* path = TakeOver(rpc, Request::descriptor());
  const auto call = [rpc, handler](SimulationService* self, grpc::ServerContext* context,
                                   const grpc::ByteBuffer* bytes, Out* out) {
    Request request;
    if (Status parsed = ParseRequest(*bytes, &request); !parsed.ok())
      return self->Handle(rpc, nullptr, *context, [&](const std::string&) { return parsed; });
    return (self->*handler)(context, &request, out);
  };
  AddMethod(new grpc::internal::RpcServiceMethod(path, RawRequestHandler<Out>::kRpcType,
                                                 new typename RawRequestHandler<Out>::type(call, this)));
}

Status SimulationService::CheckMeshPaths(const v1::Scene& scene) const {
  for (int i = 0; i < scene.objects_size(); ++i) {
    const v1::Object& o = scene.objects(i);
    if (!o.has_mesh() || o.mesh().path().empty()) continue;
    if (Status s = CheckDaemonMeshPath(o.mesh().path(), options_.mesh_path); !s.ok())
      return {s.code(), "objects[" + std::to_string(i) + "].mesh.path: " + s.message()};
  }
  return Status::Ok();
}

namespace {

// A mesh file that is not there is a bad scene: NOT_FOUND means "unknown session" here.
Status BadSceneIfNotFound(Status s) {
  return s.code() == StatusCode::kNotFound ? InvalidArgumentError(s.message()) : s;
}

}  // namespace

SceneBuildOptions SimulationService::BuildOptions() const {
  SceneBuildOptions build;
  build.limits = options_.scene;
  build.name_meshes_as_given = true;
  DaemonMeshSearch(options_.mesh_path, &build.scene_dir, &build.mesh_path);
  return build;
}

Status SimulationService::BuildSetup(const v1::Scene& scene, SceneSetup* setup,
                                     std::vector<std::string>* warnings) const {
  return BadSceneIfNotFound(BuildScene(scene, BuildOptions(), setup, warnings));
}

Status SimulationService::Rebuild(const std::string& request_bytes, SceneSetup* setup) const {
  v1::CreateSessionRequest request;
  if (!request.ParseFromString(request_bytes))
    return InvalidArgumentError("request.bin: not a CreateSessionRequest");
  std::vector<std::string> warnings;
  return BuildSetup(request.scene(), setup, &warnings);
}

Status SimulationService::Create(const std::string& owner, const v1::CreateSessionRequest& request,
                                 v1::Session* out) {
  if (draining_) return kDraining;
  if (!request.has_scene()) return InvalidArgumentError("scene: required");
  if (request.ByteSizeLong() > options_.max_scene_bytes)
    return {StatusCode::kResourceExhausted,
            "scene: " + std::to_string(request.ByteSizeLong()) + " bytes, more than the daemon's " +
                std::to_string(options_.max_scene_bytes) + " (--max-scene-bytes)"};
  if (Status s = CheckLabels(request.labels(), "labels"); !s.ok()) return s;
  if (Status s = CheckMeshPaths(request.scene()); !s.ok()) return s;
  if (Status s = sessions_->CheckQuota(owner); !s.ok()) return s;

  // Validation here; meshes, admission and sampling in the session (session_manager.h).
  auto builder = std::make_shared<SceneBuilder>(request.scene(), BuildOptions());
  if (Status s = builder->Plan(); !s.ok()) return s;
  SceneRecipe recipe;
  recipe.plan = builder->plan();
  recipe.admit = [builder](std::vector<std::string>* warnings) {
    return BadSceneIfNotFound(builder->Admit(warnings));
  };
  recipe.build = [builder](const CancelFn& cancelled, SceneSetup* setup, std::vector<std::string>* warnings) {
    return builder->Sample(setup, warnings, cancelled);
  };
  std::map<std::string, std::string> labels(request.labels().begin(), request.labels().end());
  SessionInfo info;
  if (Status s = sessions_->Create(owner, labels, request.scene().name(), std::move(recipe),
                                   request.start_paused(), options_.admission_wait, &info,
                                   request.SerializeAsString());
      !s.ok())
    return s;
  ToProto(info, out);
  return Status::Ok();
}

grpc::Status SimulationService::CreateSession(grpc::ServerContext* context,
                                              const v1::CreateSessionRequest* request,
                                              v1::Session* response) {
  return Handle("CreateSession", nullptr, *context,
                [&](const std::string& owner) { return Create(owner, *request, response); });
}

grpc::Status SimulationService::GetSession(grpc::ServerContext* context,
                                           const v1::GetSessionRequest* request,
                                           v1::Session* response) {
  return Handle("GetSession", &request->session_id(), *context, [&](const std::string& owner) {
    SessionInfo info;
    Status s = sessions_->Get(owner, request->session_id(), &info);
    if (s.ok()) ToProto(info, response);
    return s;
  });
}

grpc::Status SimulationService::ListSessions(grpc::ServerContext* context,
                                             const v1::ListSessionsRequest* request,
                                             v1::ListSessionsResponse* response) {
  return Handle("ListSessions", nullptr, *context, [&](const std::string& owner) {
    ListQuery query;
    if (Status s = ListQuery::Parse(*request, &query); !s.ok()) return s;
    const auto local = context->client_metadata().find(kLocalMetadata);
    const bool local_only = local != context->client_metadata().end() && local->second == "1";
    if (!peers_ || peers_->empty() || local_only) return LocalPage(query, sessions_->List(owner), response);
    // The caller's sessions on every node: ours and the peers' (asked meanwhile), merged.
    std::vector<v1::Session> all;
    for (const SessionInfo& info : sessions_->List(owner))
      if (query.Matches(info)) ToProto(info, &all.emplace_back());
    PeerListing peers = peers_->List(*context, *request);
    std::move(peers.sessions.begin(), peers.sessions.end(), std::back_inserter(all));
    for (const std::string& node : peers.unreachable_nodes) response->add_unreachable_nodes(node);
    return MergedPage(query, std::move(all), response);
  });
}

grpc::Status SimulationService::Act(const char* rpc, SessionAction action,
                                    grpc::ServerContext* context, const v1::SessionRequest* request,
                                    v1::Session* response) {
  return Handle(rpc, &request->session_id(), *context, [&](const std::string& owner) {
    SessionInfo info;
    Status s = (sessions_->*action)(owner, request->session_id(), &info);
    if (s.ok()) ToProto(info, response);
    return s;
  });
}

grpc::Status SimulationService::PauseSession(grpc::ServerContext* context,
                                             const v1::SessionRequest* request, v1::Session* response) {
  return Act("PauseSession", &SessionManager::Pause, context, request, response);
}

grpc::Status SimulationService::ResumeSession(grpc::ServerContext* context,
                                              const v1::SessionRequest* request, v1::Session* response) {
  return Act("ResumeSession", &SessionManager::Resume, context, request, response);
}

grpc::Status SimulationService::CancelSession(grpc::ServerContext* context,
                                              const v1::SessionRequest* request, v1::Session* response) {
  return Act("CancelSession", &SessionManager::Cancel, context, request, response);
}

grpc::Status SimulationService::DeleteSession(grpc::ServerContext* context,
                                              const v1::SessionRequest* request,
                                              v1::DeleteSessionResponse* response) {
  return Handle("DeleteSession", &request->session_id(), *context, [&](const std::string& owner) {
    Status s = sessions_->Delete(owner, request->session_id());
    if (s.ok()) response->set_session_id(request->session_id());
    return s;
  });
}

Status SimulationService::Watch(grpc::ServerContext* context, const std::string& owner,
                                const std::string& id, grpc::ServerWriter<v1::SessionEvent>* writer) {
  SessionInfo info;
  if (Status s = sessions_->Get(owner, id, &info); !s.ok()) return s;
  v1::SessionEvent event;
  const auto send = [&](v1::SessionEvent::Kind kind) {
    event.set_kind(kind);
    ToProto(info, event.mutable_session());
    const auto now = std::chrono::system_clock::now().time_since_epoch();
    event.mutable_time()->set_seconds(std::chrono::duration_cast<std::chrono::seconds>(now).count());
    event.mutable_time()->set_nanos(static_cast<int>(
        std::chrono::duration_cast<std::chrono::nanoseconds>(now).count() % 1000000000));
    return writer->Write(event);
  };
  if (!send(v1::SessionEvent::SNAPSHOT)) return CancelledError("client went away");
  while (!IsFinished(info.state)) {
    if (context->IsCancelled()) return CancelledError("client went away");
    if (draining_) return kDraining;
    SessionInfo next;
    if (Status s = sessions_->WaitForChange(owner, id, info.version, SteadyClock::now() + kPollInterval, &next);
        !s.ok())
      return s;
    if (next.version == info.version) continue;
    // A frame and a state change can arrive in one update (the last frame comes with
    // COMPLETED, a frame just before PAUSED): its PROGRESS goes first, then STATE_CHANGED, both
    // with the session as it is now.
    const bool progressed = next.progress.frames_done != info.progress.frames_done;
    const bool state_changed = next.state != info.state;
    info = std::move(next);
    if (progressed && !send(v1::SessionEvent::PROGRESS)) return CancelledError("client went away");
    if (state_changed && !send(v1::SessionEvent::STATE_CHANGED)) return CancelledError("client went away");
  }
  return Status::Ok();
}

grpc::Status SimulationService::WatchSession(grpc::ServerContext* context,
                                             const v1::WatchSessionRequest* request,
                                             grpc::ServerWriter<v1::SessionEvent>* writer) {
  return Handle("WatchSession", &request->session_id(), *context, [&](const std::string& owner) {
    return Watch(context, owner, request->session_id(), writer);
  });
}

Status SimulationService::Stream(grpc::ServerContext* context, const std::string& owner,
                                 const v1::StreamFramesRequest& request,
                                 grpc::ServerWriter<v1::FrameChunk>* writer) {
  const std::string& id = request.session_id();
  SessionInfo info;
  if (Status s = sessions_->Get(owner, id, &info); !s.ok()) return s;
  FrameContentSpec spec;
  if (Status s = FromProto(request.content(), request.has_content(), &spec); !s.ok()) return s;
  if (request.from_frame() < 0) return InvalidArgumentError("from_frame: must be >= 0");
  if (request.stride() < 0) return InvalidArgumentError("stride: must be >= 1 (0 = 1)");
  const std::int64_t stride = request.stride() == 0 ? 1 : request.stride();
  const std::int64_t last_frame = info.progress.frames_total - 1;
  if (request.from_frame() > last_frame)
    return {StatusCode::kOutOfRange, "from_frame: " + std::to_string(request.from_frame()) +
                                         " is past the session's last frame " + std::to_string(last_frame)};
  std::int64_t to = last_frame;
  if (request.has_to_frame()) {
    if (request.to_frame() < request.from_frame())
      return InvalidArgumentError("to_frame: must be >= from_frame");
    to = std::min(to, request.to_frame());
  }

  // Each frame goes out straight from the stored frame's arrays, chunk by chunk into one
  // reused data message (no copy of the whole frame); its CRC-32 combines the checksums the
  // frame was built with (computed on the way only for quantised positions). The stream holds
  // that one frame meanwhile, as the FrameStore's budget allows for.
  EncodedFrame layout;
  FramePieces pieces;
  v1::FrameChunk header, data, end;
  std::string* bytes = data.mutable_data();
  for (std::int64_t index = request.from_frame(); index <= to; index += stride) {
    bool ready = false;
    while (!ready) {
      if (context->IsCancelled()) return CancelledError("client went away");
      if (draining_) return kDraining;
      Status s = sessions_->WaitForFrame(owner, id, index, SteadyClock::now() + kPollInterval, &ready);
      if (s.code() == StatusCode::kOutOfRange) {
        // The session ended early. Cancelled by the shutdown: say so (clients retry on
        // UNAVAILABLE); otherwise an open-ended stream ends normally.
        if (draining_) return kDraining;
        if (!request.has_to_frame()) return Status::Ok();
      }
      if (!s.ok()) return s;
    }
    std::shared_ptr<const Frame> frame;
    if (Status s = sessions_->GetFrame(owner, id, index, &frame); !s.ok()) return s;
    if (Status s = PlanFrame(*frame, spec, info.domain_extent, &layout, &pieces); !s.ok()) return s;
    NameObjects(info, spec, *frame, &layout.header);
    ToProto(layout.header, header.mutable_header());
    if (!writer->Write(header)) return CancelledError("client went away");
    const std::uint64_t total = layout.header.total_bytes;
    std::uint32_t crc = layout.crc32;  // known unless positions are quantised
    for (std::uint64_t offset = 0; offset < total; offset += chunk_bytes_) {
      const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(chunk_bytes_, total - offset));
      bytes->resize(n);  // mostly a no-op (same size as the last chunk): no zero fill
      CopyFrameBytes(pieces, offset, n, bytes->data());
      if (!layout.crc32_known) crc = Crc32(crc, *bytes);
      if (!writer->Write(data)) return CancelledError("client went away");
    }
    frame.reset();
    ToProto(FrameEnd{index, crc, total}, end.mutable_end());
    if (!writer->Write(end)) return CancelledError("client went away");
  }
  return Status::Ok();
}

grpc::Status SimulationService::StreamFrames(grpc::ServerContext* context,
                                             const v1::StreamFramesRequest* request,
                                             grpc::ServerWriter<v1::FrameChunk>* writer) {
  return Handle("StreamFrames", &request->session_id(), *context,
                [&](const std::string& owner) { return Stream(context, owner, *request, writer); });
}

grpc::Status SimulationService::GetFrame(grpc::ServerContext* context,
                                         const v1::GetFrameRequest* request,
                                         v1::GetFrameResponse* response) {
  return Handle("GetFrame", &request->session_id(), *context, [&](const std::string& owner) {
    SessionInfo info;
    if (Status s = sessions_->Get(owner, request->session_id(), &info); !s.ok()) return s;
    FrameContentSpec spec;
    if (Status s = FromProto(request->content(), request->has_content(), &spec); !s.ok()) return s;
    std::shared_ptr<const Frame> frame;
    if (Status s = sessions_->GetFrame(owner, request->session_id(), request->frame(), &frame); !s.ok())
      return s;
    EncodedFrame layout;
    FramePieces pieces;
    if (Status s = PlanFrame(*frame, spec, info.domain_extent, &layout, &pieces); !s.ok()) return s;
    constexpr std::size_t kHeaderAllowance = 64 << 10;
    const std::uint64_t total = layout.header.total_bytes;
    if (total + kHeaderAllowance > options_.max_message_bytes)
      return Status(StatusCode::kResourceExhausted,
                    "frame " + std::to_string(request->frame()) + " is " + std::to_string(total) +
                        " bytes, too large for one message (--max-message-bytes " +
                        std::to_string(options_.max_message_bytes) + "); use StreamFrames");
    NameObjects(info, spec, *frame, &layout.header);
    ToProto(layout.header, response->mutable_header());
    std::string* bytes = response->mutable_data();
    bytes->resize(total);
    CopyFrameBytes(pieces, 0, bytes->size(), bytes->data());
    response->set_crc32(layout.crc32_known ? layout.crc32 : Crc32(0, *bytes));
    return Status::Ok();
  });
}

}  // namespace mpm
