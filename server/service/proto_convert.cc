#include "service/proto_convert.h"

#include <google/protobuf/util/time_util.h>

#include "base/problems.h"
#include "scene/enum_check.h"

namespace mpm {
namespace {

void SetTime(Clock::time_point t, google::protobuf::Timestamp* out) {
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
  *out = google::protobuf::util::TimeUtil::NanosecondsToTimestamp(ns);
}

void SetVec3(const Eigen::Vector3d& v, v1::Vec3* out) {
  out->set_x(v.x());
  out->set_y(v.y());
  out->set_z(v.z());
}

}  // namespace

v1::SessionState ToProto(SessionState state) { return static_cast<v1::SessionState>(state); }

Status FromProto(const google::protobuf::RepeatedField<int>& states, std::vector<SessionState>* out) {
  Problems p;
  out->clear();
  for (int i = 0; i < states.size(); ++i) {
    const std::string field = "states[" + std::to_string(i) + "]";
    CheckEnum<v1::SessionState>(&p, field, states[i]);
    p.Check(states[i] != v1::SESSION_STATE_UNSPECIFIED, field, "SESSION_STATE_UNSPECIFIED is no state");
    if (v1::SessionState_IsValid(states[i]) && states[i] != v1::SESSION_STATE_UNSPECIFIED)
      out->push_back(static_cast<SessionState>(states[i]));
  }
  return p.ToStatus();
}

void ToProto(const SessionInfo& info, v1::Session* out) {
  out->Clear();
  out->set_id(info.id);
  out->set_state(ToProto(info.state));
  out->set_owner(info.owner);
  for (const auto& [k, v] : info.labels) (*out->mutable_labels())[k] = v;
  out->set_scene_name(info.scene_name);
  v1::Progress* p = out->mutable_progress();
  p->set_frames_done(info.progress.frames_done);
  p->set_frames_total(info.progress.frames_total);
  p->set_sim_time(info.progress.sim_time);
  p->set_substeps(info.progress.substeps);
  p->set_substeps_per_second(info.progress.substeps_per_second);
  p->set_eta_seconds(info.progress.eta_seconds);
  out->set_error(info.error);
  SetTime(info.create_time, out->mutable_create_time());
  if (info.start_time != Clock::time_point{}) SetTime(info.start_time, out->mutable_start_time());
  if (info.end_time != Clock::time_point{}) SetTime(info.end_time, out->mutable_end_time());
  out->set_particle_count(info.particle_count);
  for (const SceneObject& o : info.objects) {
    v1::ObjectInfo* obj = out->add_objects();
    obj->set_name(o.name);
    obj->set_material(o.material);
    obj->set_material_model(o.material_model);
    obj->set_particles(o.particles);
  }
  out->set_oldest_frame(info.oldest_frame);
  out->set_newest_frame(info.newest_frame);
  SetVec3(info.domain_extent, out->mutable_domain_extent());
  out->set_frame_duration(info.frame_duration);
  out->set_meshing(info.meshing);
  if (info.velocity) out->add_attributes(v1::Output::VELOCITY);
  if (info.material) out->add_attributes(v1::Output::MATERIAL);
  if (info.object) out->add_attributes(v1::Output::OBJECT);
  for (const std::string& w : info.warnings) out->add_warnings(w);
  for (const SceneCollider& c : info.colliders) {
    v1::ColliderInfo* col = out->add_colliders();
    col->set_name(c.name);
    col->set_shape(c.shape);
    col->set_output_mesh(c.output_mesh);
  }
}

Status FromProto(const v1::FrameContent& content, bool content_set, FrameContentSpec* spec) {
  *spec = FrameContentSpec{};
  if (!content_set) return Status::Ok();
  spec->particles = content.particles();
  spec->meshes = content.meshes();
  spec->colliders = content.colliders();
  Problems p;
  for (int i = 0; i < content.attributes_size(); ++i) {
    const std::string field = "content.attributes[" + std::to_string(i) + "]";
    CheckEnum<v1::Output::Attribute>(&p, field, content.attributes(i));
    p.Check(content.attributes(i) != v1::Output::ATTRIBUTE_UNSPECIFIED, field,
            "ATTRIBUTE_UNSPECIFIED is no attribute");
    spec->velocity |= content.attributes(i) == v1::Output::VELOCITY;
    spec->material |= content.attributes(i) == v1::Output::MATERIAL;
    spec->object |= content.attributes(i) == v1::Output::OBJECT;
  }
  CheckEnum<v1::PositionEncoding>(&p, "content.position_encoding", content.position_encoding());
  spec->encoding =
      content.position_encoding() == v1::UINT16 ? PositionEncoding::kUint16 : PositionEncoding::kFloat32;
  p.Check(spec->particles || spec->meshes || spec->colliders, "content",
          "asks for neither particles nor meshes");
  return p.ToStatus();
}

}  // namespace mpm
