#include "cli/frames_command.h"

#include <chrono>
#include <cstdio>
#include <thread>
#include <vector>

#include "cli/output.h"
#include "export/frame_export.h"
#include "wire/frame_proto.h"

namespace mpm::cli {
namespace {

ExportManifest BaseManifest(const v1::Session& s) {
  std::vector<ManifestObject> objects;
  for (const v1::ObjectInfo& o : s.objects()) objects.push_back({o.name(), o.material(), o.material_model()});
  std::vector<ManifestCollider> colliders;
  for (const v1::ColliderInfo& c : s.colliders())
    if (c.output_mesh()) colliders.push_back({c.name(), c.shape()});
  return RunManifest(s.scene_name(), s.frame_duration(), s.progress().frames_total(), std::move(objects),
                     std::move(colliders));
}

bool ShowsColliders(const v1::Session& s) {
  for (const v1::ColliderInfo& c : s.colliders())
    if (c.output_mesh()) return true;
  return false;
}

bool Retryable(grpc::StatusCode code) {
  return code == grpc::StatusCode::UNAVAILABLE || code == grpc::StatusCode::CANCELLED ||
         code == grpc::StatusCode::DEADLINE_EXCEEDED || code == grpc::StatusCode::INTERNAL ||
         code == grpc::StatusCode::UNKNOWN;
}

}  // namespace

int FetchFrames(Connection& connection, const FramesOptions& o) {
  const GlobalOptions& g = connection.options();
  v1::Session session;
  v1::GetSessionRequest get;
  get.set_session_id(o.session_id);
  int attempts = 0;
  for (;;) {  // the daemon may be restarting
    grpc::Status st = connection.sim().GetSession(connection.SessionContext(o.session_id).get(), get, &session);
    if (st.ok()) break;
    if (st.error_code() != grpc::StatusCode::UNAVAILABLE || ++attempts > o.retries)
      return ReportRpcError("frames", st);
    std::this_thread::sleep_for(std::chrono::milliseconds(250 << std::min(attempts, 4)));
  }
  ExportSettings settings;
  settings.dir = o.out_dir;
  settings.particles = o.particles || !o.meshes;
  settings.meshes = o.meshes || (!o.particles && session.meshing());
  // Collider surfaces come with the meshes, and with the default (both) content.
  settings.colliders = (o.meshes || !o.particles) && ShowsColliders(session);
  if (settings.meshes && !session.meshing()) {
    if (!settings.colliders) {
      std::fprintf(stderr, "mpmctl frames: --meshes: session %s builds no meshes (scene output.meshing)\n",
                   o.session_id.c_str());
      return kExitUsage;
    }
    settings.meshes = false;  // the colliders' surfaces only
  }
  if (Status s = ParseMeshFormat(o.format, &settings.mesh_format); !s.ok()) {
    std::fprintf(stderr, "mpmctl frames: --format: %s\n", s.message().c_str());
    return kExitUsage;
  }
  FrameExporter exporter;
  if (Status s = exporter.Open(settings, BaseManifest(session)); !s.ok()) {
    std::fprintf(stderr, "mpmctl frames: %s\n", s.message().c_str());
    return kExitUsage;
  }
  const std::int64_t last = std::min(o.to.value_or(session.progress().frames_total() - 1),
                                     session.progress().frames_total() - 1);
  const std::int64_t stride = std::max<std::int64_t>(1, o.stride);
  std::vector<std::int64_t> missing;
  for (std::int64_t i = o.from; i <= last; i += stride)
    if (!exporter.HasFrame(i)) missing.push_back(i);
  const std::size_t wanted = (last >= o.from) ? static_cast<std::size_t>((last - o.from) / stride + 1) : 0;
  const std::size_t present = wanted - missing.size();

  v1::StreamFramesRequest request;
  request.set_session_id(o.session_id);
  request.set_stride(stride);
  v1::FrameContent* content = request.mutable_content();
  content->set_particles(settings.particles);
  content->set_meshes(settings.meshes);
  content->set_colliders(settings.colliders);
  if (settings.particles)
    for (int a : session.attributes()) content->add_attributes(static_cast<v1::Output::Attribute>(a));
  content->set_position_encoding(v1::FLOAT32);

  std::size_t written = 0, next = 0;  // next: index into missing
  attempts = 0;
  grpc::Status final_status = grpc::Status::OK;
  while (next < missing.size()) {
    request.set_from_frame(missing[next]);
    if (o.to || missing.back() < session.progress().frames_total() - 1) request.set_to_frame(missing.back());
    else request.clear_to_frame();  // follow to the end, which may come early (cancelled)
    auto context = connection.SessionContext(o.session_id, /*unary=*/false);
    auto reader = connection.sim().StreamFrames(context.get(), request);
    FrameAssembler assembler;
    v1::FrameChunk chunk;
    Frame frame;
    bool progressed = false;
    Status local;
    while (local.ok() && reader->Read(&chunk)) {
      bool done = false;
      local = AddChunk(chunk, &assembler, &frame, &done);
      if (!local.ok() || !done) continue;
      while (next < missing.size() && missing[next] < frame.index) ++next;
      if (next < missing.size() && missing[next] == frame.index) {
        local = exporter.Write(frame);
        if (!local.ok()) break;
        ++written;
        ++next;
        progressed = true;
        if (o.verbose && !g.quiet && !g.json) std::printf("frame %lld\n", static_cast<long long>(frame.index));
      }
    }
    if (!local.ok()) {
      context->TryCancel();
      reader->Finish();
      std::fprintf(stderr, "mpmctl frames: %s\n", local.ToString().c_str());
      return local.code() == StatusCode::kDataLoss ? kExitRpc : kExitUsage;
    }
    final_status = reader->Finish();
    if (final_status.ok()) break;  // the session ended (maybe early): nothing more will come
    if (!Retryable(final_status.error_code())) return ReportRpcError("frames", final_status);
    attempts = progressed ? 1 : attempts + 1;
    if (attempts > o.retries) return ReportRpcError("frames", final_status);
    if (!g.quiet)
      std::fprintf(stderr, "mpmctl frames: stream interrupted (%s), reconnecting from frame %lld\n",
                   GrpcCodeName(final_status.error_code()),
                   static_cast<long long>(next < missing.size() ? missing[next] : last));
    std::this_thread::sleep_for(std::chrono::milliseconds(250 << std::min(attempts, 4)));
  }
  const std::size_t absent = missing.size() - next;
  if (g.json) {
    std::printf("{\"session_id\":\"%s\",\"out\":\"%s\",\"written\":%zu,\"already_present\":%zu,\"missing\":%zu}\n",
                o.session_id.c_str(), o.out_dir.c_str(), written, present, absent);
  } else if (!g.quiet) {
    std::printf("wrote %zu frames to %s (%zu already there)%s; manifest %s\n", written, o.out_dir.c_str(),
                present, absent ? ", the session ended before the rest" : "",
                exporter.manifest_path().c_str());
  }
  return kExitOk;
}

}  // namespace mpm::cli
