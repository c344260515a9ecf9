#include "session/data_dir.h"

#include <cstdio>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "base/atomic_file.h"
#include "session/checkpoint.h"
#include "session/frame_file.h"

namespace mpm {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

Status ReadBytes(const fs::path& path, std::string* bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {StatusCode::kNotFound, path.string() + ": not found"};
  std::ostringstream s;
  s << in.rdbuf();
  *bytes = s.str();
  return Status::Ok();
}

std::int64_t Nanos(Clock::time_point t) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
}
Clock::time_point FromNanos(std::int64_t ns) {
  return Clock::time_point(std::chrono::duration_cast<Clock::duration>(std::chrono::nanoseconds(ns)));
}

}  // namespace

Status DataDir::Open(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir / "sessions", ec);
  if (ec) return {StatusCode::kFailedPrecondition, "--data-dir: cannot create " + (dir / "sessions").string() + ": " + ec.message()};
  root_ = dir;
  return Status::Ok();
}

fs::path DataDir::FramePath(const std::string& id, std::int64_t index) const {
  char name[32];
  std::snprintf(name, sizeof(name), "%06lld.mpmf", static_cast<long long>(index));
  return SessionDir(id) / "frames" / name;
}

Status DataDir::WriteInfo(const SessionInfo& i) {
  json objects = json::array();
  for (const SceneObject& o : i.objects)
    objects.push_back({{"name", o.name}, {"material", o.material}, {"material_model", o.material_model},
                       {"particles", o.particles}});
  const json j = {
      {"id", i.id}, {"owner", i.owner}, {"scene_name", i.scene_name}, {"labels", i.labels},
      {"state", SessionStateName(i.state)}, {"error", i.error},
      {"create_time_ns", Nanos(i.create_time)}, {"start_time_ns", Nanos(i.start_time)},
      {"end_time_ns", Nanos(i.end_time)}, {"particle_count", i.particle_count}, {"objects", objects},
      {"warnings", i.warnings},
      {"domain_extent", {i.domain_extent.x(), i.domain_extent.y(), i.domain_extent.z()}},
      {"frame_duration", i.frame_duration}, {"meshing", i.meshing}, {"velocity", i.velocity},
      {"material", i.material}, {"object", i.object}, {"sequence", i.sequence},
      {"frames_total", i.progress.frames_total}, {"frames_done", i.progress.frames_done},
      {"sim_time", i.progress.sim_time}, {"substeps", i.progress.substeps}};
  std::error_code ec;
  fs::create_directories(SessionDir(i.id) / "frames", ec);
  return WriteFileAtomic(SessionDir(i.id) / "session.json", j.dump(2) + "\n");
}

Status DataDir::ReadInfo(const std::string& id, SessionInfo* info) const {
  const fs::path path = SessionDir(id) / "session.json";
  std::string text;
  if (Status s = ReadBytes(path, &text); !s.ok()) return s;
  try {
    const json j = json::parse(text);
    SessionInfo i;
    i.id = j.at("id").get<std::string>();
    i.owner = j.at("owner").get<std::string>();
    i.scene_name = j.at("scene_name").get<std::string>();
    i.labels = j.at("labels").get<std::map<std::string, std::string>>();
    const std::string state = j.at("state").get<std::string>();
    bool known = false;
    for (int s = 1; s <= 7; ++s)
      if (state == SessionStateName(static_cast<SessionState>(s))) i.state = static_cast<SessionState>(s), known = true;
    if (!known) return {StatusCode::kDataLoss, path.string() + ": state: unknown \"" + state + "\""};
    i.error = j.at("error").get<std::string>();
    i.create_time = FromNanos(j.at("create_time_ns").get<std::int64_t>());
    i.start_time = FromNanos(j.at("start_time_ns").get<std::int64_t>());
    i.end_time = FromNanos(j.at("end_time_ns").get<std::int64_t>());
    i.particle_count = j.at("particle_count").get<std::int64_t>();
    i.warnings = j.value("warnings", std::vector<std::string>{});  // absent in older files
    for (const json& o : j.at("objects"))
      i.objects.push_back({o.at("name").get<std::string>(), o.at("material").get<std::string>(),
                           o.at("material_model").get<std::string>(), o.at("particles").get<std::int64_t>()});
    const auto& e = j.at("domain_extent");
    i.domain_extent = {e.at(0).get<double>(), e.at(1).get<double>(), e.at(2).get<double>()};
    i.frame_duration = j.at("frame_duration").get<double>();
    i.meshing = j.at("meshing").get<bool>();
    i.velocity = j.at("velocity").get<bool>();
    i.material = j.at("material").get<bool>();
    i.object = j.at("object").get<bool>();
    i.sequence = j.at("sequence").get<std::uint64_t>();
    i.progress.frames_total = j.at("frames_total").get<std::int64_t>();
    i.progress.frames_done = j.at("frames_done").get<std::int64_t>();
    i.progress.sim_time = j.at("sim_time").get<double>();
    i.progress.substeps = j.at("substeps").get<std::int64_t>();
    *info = std::move(i);
  } catch (const std::exception& e) {
    return {StatusCode::kDataLoss, path.string() + ": " + e.what()};
  }
  return Status::Ok();
}

Status DataDir::WriteRequest(const std::string& id, const std::string& bytes) {
  std::error_code ec;
  fs::create_directories(SessionDir(id) / "frames", ec);
  return WriteFileAtomic(SessionDir(id) / "request.bin", bytes);
}

Status DataDir::ReadRequest(const std::string& id, std::string* bytes) const {
  return ReadBytes(SessionDir(id) / "request.bin", bytes);
}

Status DataDir::WriteFrame(const std::string& id, const Frame& frame) {
  return WriteFileAtomic(FramePath(id, frame.index), EncodeFrameFile(frame));
}

Status DataDir::ReadFrame(const std::string& id, std::int64_t index, Frame* frame) const {
  const fs::path path = FramePath(id, index);
  std::string bytes;
  if (Status s = ReadBytes(path, &bytes); !s.ok()) return s;
  if (Status s = DecodeFrameFile(std::move(bytes), path.string(), frame); !s.ok()) return s;
  if (frame->index != index)
    return {StatusCode::kDataLoss, path.string() + ": holds frame " + std::to_string(frame->index)};
  return Status::Ok();
}

bool DataDir::HasFrame(const std::string& id, std::int64_t index) const {
  std::error_code ec;
  return fs::is_regular_file(FramePath(id, index), ec);
}

Status DataDir::WriteCheckpoint(const std::string& id, const State& state) {
  return WriteFileAtomic(SessionDir(id) / "checkpoint.mpms", EncodeCheckpoint(state));
}

Status DataDir::ReadCheckpoint(const std::string& id, State* state) const {
  const fs::path path = SessionDir(id) / "checkpoint.mpms";
  std::string bytes;
  if (Status s = ReadBytes(path, &bytes); !s.ok()) return s;
  return DecodeCheckpoint(std::move(bytes), path.string(), state);
}

std::vector<std::string> DataDir::ListSessions() const {
  std::vector<std::string> ids;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(root_ / "sessions", ec))
    if (fs::is_regular_file(e.path() / "session.json")) ids.push_back(e.path().filename().string());
  return ids;
}

void DataDir::RemoveSession(const std::string& id) {
  std::error_code ec;
  fs::remove_all(SessionDir(id), ec);
}

std::uint64_t DataDir::SessionBytes(const std::string& id) const {
  std::uint64_t bytes = 0;
  std::error_code ec;
  for (const auto& e : fs::recursive_directory_iterator(SessionDir(id), ec))
    if (e.is_regular_file(ec)) bytes += e.file_size(ec);
  return bytes;
}

}  // namespace mpm
