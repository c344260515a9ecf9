#include "cli/view_protocol.h"

#include <cstring>

#include <nlohmann/json.hpp>

namespace mpm::cli::view {
namespace {

using Json = nlohmann::json;

Json Listing(const v1::Session& s) {
  Json labels = Json::object();
  for (const auto& [k, v] : s.labels()) labels[k] = v;
  const bool running = s.state() == v1::RUNNING;
  return {{"id", s.id()},
          {"scene_name", s.scene_name()},
          {"state", v1::SessionState_Name(s.state())},
          {"frames_done", s.progress().frames_done()},
          {"frames_total", s.progress().frames_total()},
          {"eta_s", running ? Json(s.progress().eta_seconds()) : Json(nullptr)},
          {"substeps_per_s", s.progress().substeps_per_second()},
          {"labels", labels}};
}

void AlignTo4(std::string* out) { out->resize((out->size() + 3) & ~std::size_t(3), '\0'); }

}  // namespace

bool SectionsFit(const FrameHeader& header, std::size_t data_size) {
  for (const SectionLayout& s : header.sections)
    if (s.offset > data_size || s.length > data_size - s.offset ||
        s.length != s.count * s.components * DTypeSize(s.dtype))
      return false;
  return true;
}

std::string EncodeFrameMessage(const FrameHeader& header, const std::string& data,
                               const v1::Session& session, bool live) {
  // Where each section will sit: after the JSON header, each at a multiple of 4. The JSON holds
  // these offsets, so lay the arrays out first relative to the body, then shift by the header.
  std::vector<std::size_t> body_offset(header.sections.size());
  std::size_t body = 0;
  for (std::size_t i = 0; i < header.sections.size(); ++i) {
    body_offset[i] = body;
    body = (body + header.sections[i].length + 3) & ~std::size_t(3);
  }
  auto build = [&](std::size_t base) {
    Json j = {{"session", session.id()}, {"frame", header.index}, {"time", header.time},
              {"live", live}, {"particles", header.particle_count}, {"meshes", Json::array()}};
    for (std::size_t i = 0; i < header.sections.size(); ++i) {
      const SectionLayout& s = header.sections[i];
      const std::size_t at = base + body_offset[i];
      const std::uint64_t values = s.count * s.components;
      switch (s.kind) {
        case SectionKind::kPositions:
          if (header.encoding == PositionEncoding::kUint16)
            j["positions"] = {{"offset", at}, {"encoding", "uint16"},
                              {"extent", {header.quantization_scale.x() * 65535,
                                          header.quantization_scale.y() * 65535,
                                          header.quantization_scale.z() * 65535}}};
          else
            j["positions"] = {{"offset", at}, {"encoding", "float32"}};
          break;
        case SectionKind::kObject: j["object"] = {{"offset", at}}; break;
        case SectionKind::kMeshVertices: case SectionKind::kMeshNormals:
        case SectionKind::kMeshTriangles: case SectionKind::kColliderVertices:
        case SectionKind::kColliderNormals: case SectionKind::kColliderTriangles: {
          const bool collider = s.kind >= SectionKind::kColliderVertices;
          const std::vector<std::string>& names = collider ? header.collider_names : header.object_names;
          const int k = int(s.kind) - (collider ? int(SectionKind::kColliderVertices)
                                                : int(SectionKind::kMeshVertices));
          const char* field = k == 0 ? "vertices" : k == 1 ? "normals" : "indices";
          Json* mesh = nullptr;
          for (Json& m : j["meshes"])
            if (m["index"] == s.object && m["kind"] == (collider ? "collider" : "object")) mesh = &m;
          if (!mesh) {
            const std::string name =
                s.object >= 0 && std::size_t(s.object) < names.size() ? names[s.object] : "";
            j["meshes"].push_back({{"name", name}, {"kind", collider ? "collider" : "object"},
                                   {"index", s.object}});
            mesh = &j["meshes"].back();
          }
          (*mesh)[field] = {{"offset", at}, {"count", values}};
          break;
        }
        default: break;  // velocities, material: the page does not use them
      }
    }
    std::string text = j.dump();
    text.resize(((8 + text.size() + 3) & ~std::size_t(3)) - 8, ' ');
    return text;
  };
  // The header's length depends on the offsets it prints, which depend on its length: grow
  // the base until the padded header fits in front of it.
  std::size_t base = 8;
  std::string json = build(base);
  while (8 + json.size() != base) {
    base = 8 + json.size();
    json = build(base);
  }
  std::string out;
  out.reserve(base + body);
  out.append("MPMF", 4);
  const std::uint32_t length = static_cast<std::uint32_t>(json.size());
  out.append(reinterpret_cast<const char*>(&length), 4);  // little-endian hosts only (x86-64)
  out += json;
  for (std::size_t i = 0; i < header.sections.size(); ++i) {
    const SectionLayout& s = header.sections[i];
    out.append(data, s.offset, s.length);
    AlignTo4(&out);
  }
  return out;
}

std::string SessionsMessage(const v1::ListSessionsResponse& list) {
  Json sessions = Json::array();
  for (const v1::Session& s : list.sessions()) sessions.push_back(Listing(s));
  Json unreachable = Json::array();
  for (const std::string& node : list.unreachable_nodes()) unreachable.push_back(node);
  return Json{{"type", "sessions"}, {"sessions", sessions}, {"unreachable_nodes", unreachable}}.dump();
}

std::string SessionMessage(const v1::Session& s) {
  Json j = Listing(s);
  Json objects = Json::array();
  for (const v1::ObjectInfo& o : s.objects())
    objects.push_back({{"name", o.name()}, {"material", o.material()},
                       {"material_model", o.material_model()}, {"particles", o.particles()}});
  Json colliders = Json::array();
  for (const v1::ColliderInfo& c : s.colliders())
    if (c.output_mesh()) colliders.push_back(c.name());
  j["objects"] = objects;
  j["colliders"] = colliders;
  j["domain_extent"] = {s.domain_extent().x(), s.domain_extent().y(), s.domain_extent().z()};
  j["frame_duration"] = s.frame_duration();
  j["oldest_frame"] = s.oldest_frame();
  j["newest_frame"] = s.newest_frame();
  j["meshing"] = s.meshing();
  j["error"] = s.error();
  return Json{{"type", "session"}, {"session", j}}.dump();
}

std::string ErrorMessage(const std::string& scope, const std::string& code, const std::string& message) {
  return Json{{"type", "error"}, {"scope", scope}, {"code", code}, {"message", message}}.dump();
}

std::string ControlMessage(const std::string& action, const v1::Session& session) {
  return Json{{"type", "control"}, {"action", action}, {"ok", true},
              {"state", v1::SessionState_Name(session.state())}}.dump();
}

std::string GatewayMessage(bool following, bool awaiting_ack, std::int64_t last_sent, std::int64_t seek) {
  return Json{{"type", "gateway"}, {"following", following}, {"awaiting_ack", awaiting_ack},
              {"last_sent", last_sent}, {"seek", seek}}.dump();
}

}  // namespace mpm::cli::view
