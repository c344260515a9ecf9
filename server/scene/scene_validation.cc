#include "scene/scene_validation.h"

#include <cmath>
#include <map>
#include <regex>
#include <set>
#include <string>

#include "base/message_text.h"
#include "base/problems.h"
#include "core/scene_defaults.h"
#include "scene/enum_check.h"
#include "scene/field_checks.h"
#include "scene/collider_validation.h"

namespace mpm {
namespace {

using v1::Scene;

// The elastic moduli every solid model's message has (Elastic, Snow, Sand, Plasticine,
// NeoHookean), at field `f` (e.g. "materials[0].sand").
template <typename Solid>
void CheckElasticParameters(Problems* p, const std::string& f, const Solid& s) {
  if (s.has_youngs_modulus()) Positive(p, f + ".youngs_modulus", s.youngs_modulus());
  if (s.has_poisson_ratio()) InRange(p, f + ".poisson_ratio", s.poisson_ratio(), 0, 0.5, false, true);
}

// Checks the numeric parameters of a material (or of an object's overrides).
void CheckMaterialModel(Problems* p, const std::string& f, const v1::Material& m) {
  switch (m.model_case()) {
    case v1::Material::kFluid:
      if (m.fluid().has_bulk_modulus()) Positive(p, f + ".fluid.bulk_modulus", m.fluid().bulk_modulus());
      if (m.fluid().has_viscosity())
        InRange(p, f + ".fluid.viscosity", m.fluid().viscosity(), 0, 1e6, false, false);
      break;
    case v1::Material::kElastic:
      CheckElasticParameters(p, f + ".elastic", m.elastic());
      break;
    case v1::Material::kSnow: {
      const v1::Snow& s = m.snow();
      CheckElasticParameters(p, f + ".snow", s);
      if (s.has_hardening()) InRange(p, f + ".snow.hardening", s.hardening(), 0, 100, false, false);
      if (s.has_theta_c()) InRange(p, f + ".snow.theta_c", s.theta_c(), 0, 1, false, true);
      if (s.has_theta_s()) InRange(p, f + ".snow.theta_s", s.theta_s(), 0, 10, false, false);
      break;
    }
    case v1::Material::kSand: {
      const v1::Sand& s = m.sand();
      CheckElasticParameters(p, f + ".sand", s);
      if (s.has_friction_angle_deg())
        InRange(p, f + ".sand.friction_angle_deg", s.friction_angle_deg(), 0, 80, true, false);
      if (s.has_cohesion()) NonNegative(p, f + ".sand.cohesion", s.cohesion());
      break;
    }
    case v1::Material::kPlasticine: {
      const v1::Plasticine& s = m.plasticine();
      CheckElasticParameters(p, f + ".plasticine", s);
      if (s.has_yield_stress()) Positive(p, f + ".plasticine.yield_stress", s.yield_stress());
      if (s.has_hardening()) NonNegative(p, f + ".plasticine.hardening", s.hardening());
      break;
    }
    case v1::Material::kNeoHookean:
      CheckElasticParameters(p, f + ".neo_hookean", m.neo_hookean());
      break;
    case v1::Material::MODEL_NOT_SET:
      break;
  }
  if (m.has_density()) Positive(p, f + ".density", m.density());
}

// Every enum field of the scene holds one of its enum's values.
void CheckEnums(Problems* p, const Scene& scene) {
  const v1::Domain& d = scene.domain();
  CheckEnum<v1::WallBehavior>(p, "domain.walls.behavior", d.walls().behavior());
  const v1::WallOverrides& f = d.faces();
  const char* face_names[] = {"x_min", "x_max", "y_min", "y_max", "z_min", "z_max"};
  const v1::Wall* faces[] = {&f.x_min(), &f.x_max(), &f.y_min(), &f.y_max(), &f.z_min(), &f.z_max()};
  for (int i = 0; i < 6; ++i)
    CheckEnum<v1::WallBehavior>(p, std::string("domain.faces.") + face_names[i] + ".behavior",
                                faces[i]->behavior());
  for (int i = 0; i < scene.objects_size(); ++i)
    CheckEnum<v1::Sampling::Mode>(p, "objects[" + std::to_string(i) + "].sampling.mode",
                                  scene.objects(i).sampling().mode());
  CheckColliderEnums(p, scene);
  for (int i = 0; i < scene.output().attributes_size(); ++i)
    CheckEnum<v1::Output::Attribute>(p, "output.attributes[" + std::to_string(i) + "]",
                                     scene.output().attributes(i));
  CheckEnum<v1::Output::Surface::Kernel>(p, "output.surface.kernel", scene.output().surface().kernel());
}

}  // namespace

Status ValidateSceneEnums(const Scene& scene) {
  Problems p;
  CheckEnums(&p, scene);
  return p.ToStatus();
}

Status ValidateScene(const Scene& scene, const SceneLimits& limits) {
  Problems p, over_limit;
  CheckEnums(&p, scene);

  // Domain.
  const v1::Domain& d = scene.domain();
  if (d.has_extent()) {
    InRange(&p, "domain.extent.x", d.extent().x(), 0, 100, true, false);
    InRange(&p, "domain.extent.y", d.extent().y(), 0, 100, true, false);
    InRange(&p, "domain.extent.z", d.extent().z(), 0, 100, true, false);
  }
  if (d.has_resolution()) {
    p.Check(d.resolution() >= 8, "domain.resolution", Num(d.resolution()) + " is below the minimum 8");
    over_limit.Check(d.resolution() <= limits.max_resolution, "domain.resolution",
                     Num(d.resolution()) + " is above the limit " + Num(limits.max_resolution));
  }
  if (d.has_boundary_cells())
    InRange(&p, "domain.boundary_cells", d.boundary_cells(), 1, 16, false, false);
  CheckWall(&p, "domain.walls", d.walls());
  const v1::WallOverrides& f = d.faces();
  const char* face_names[] = {"x_min", "x_max", "y_min", "y_max", "z_min", "z_max"};
  const v1::Wall* faces[] = {&f.x_min(), &f.x_max(), &f.y_min(), &f.y_max(), &f.z_min(), &f.z_max()};
  for (int i = 0; i < 6; ++i) CheckWall(&p, std::string("domain.faces.") + face_names[i], *faces[i]);

  // Time.
  const v1::Time& t = scene.time();
  if (t.has_frame_duration())
    InRange(&p, "time.frame_duration", t.frame_duration(), 0, 10, true, false);
  // dt is bounded by the frame duration, or by the default one when that is invalid.
  const bool frame_ok = t.frame_duration() > 0 && t.frame_duration() <= 10;
  const double frame =
      t.has_frame_duration() && frame_ok ? t.frame_duration() : defaults::kFrameDuration;
  if (t.has_frames()) {
    p.Check(t.frames() >= 1, "time.frames", "must be at least 1");
    over_limit.Check(t.frames() <= limits.max_frames, "time.frames",
                     Num(t.frames()) + " is above the limit " + Num(limits.max_frames));
  }
  if (t.has_fixed() && t.fixed().has_dt())
    InRange(&p, "time.fixed.dt", t.fixed().dt(), 0, frame, true, false);
  if (t.has_cfl()) {
    if (t.cfl().has_cfl()) InRange(&p, "time.cfl.cfl", t.cfl().cfl(), 0, 1, true, false);
    if (t.cfl().has_wave_cfl()) InRange(&p, "time.cfl.wave_cfl", t.cfl().wave_cfl(), 0, 1, true, false);
    if (t.cfl().has_dt_max()) Positive(&p, "time.cfl.dt_max", t.cfl().dt_max());
  }
  if (scene.has_gravity()) CheckVec3Finite(&p, "gravity", scene.gravity());

  // Materials: the built-in ones (core/material.h BuiltinMaterials) always exist; entries add
  // or replace by name.
  std::map<std::string, v1::Material::ModelCase> model_of{
      {"fluid", v1::Material::kFluid},   {"elastic", v1::Material::kElastic},
      {"snow", v1::Material::kSnow},     {"sand", v1::Material::kSand},
      {"plasticine", v1::Material::kPlasticine}, {"neo_hookean", v1::Material::kNeoHookean}};
  std::set<std::string> materials;
  for (const auto& [name, model] : model_of) materials.insert(name);
  std::set<std::string> defined;
  for (int i = 0; i < scene.materials_size(); ++i) {
    const v1::Material& m = scene.materials(i);
    const std::string field = "materials[" + std::to_string(i) + "]";
    p.Check(!m.name().empty(), field + ".name", "is required");
    p.Check(defined.insert(m.name()).second || m.name().empty(), field + ".name",
            Quoted(m.name()) + " is defined twice");
    p.Check(m.model_case() != v1::Material::MODEL_NOT_SET, field,
            "needs one of fluid, elastic, snow, sand, plasticine, neo_hookean");
    CheckMaterialModel(&p, field, m);
    materials.insert(m.name());
    model_of[m.name()] = m.model_case();
  }

  // Objects.
  p.Check(scene.objects_size() > 0, "objects", "a scene needs at least one object");
  over_limit.Check(std::size_t(scene.objects_size()) <= limits.max_objects, "objects",
                   Num(scene.objects_size()) + " objects is above the limit " + Num(limits.max_objects));
  static const std::regex kName("[A-Za-z0-9_.-]{1,64}");
  std::set<std::string> names;  // objects' and colliders'
  std::size_t mesh_bytes = 0;
  for (int i = 0; i < scene.objects_size(); ++i) {
    const v1::Object& o = scene.objects(i);
    const std::string field = "objects[" + std::to_string(i) + "]";
    p.Check(std::regex_match(o.name(), kName), field + ".name",
            Quoted(o.name()) + " must be 1 to 64 of A-Z a-z 0-9 _ . -");
    p.Check(names.insert(o.name()).second || o.name().empty(), field + ".name",
            Quoted(o.name()) + " is used by an earlier object");
    if (o.material().empty())
      p.Check(false, field + ".material", "is required");
    else
      p.Check(materials.count(o.material()) > 0, field + ".material",
              "unknown material " + Quoted(o.material()));

    const bool is_mesh = o.shape_case() == v1::Object::kMesh;
    switch (o.shape_case()) {
      case v1::Object::kMesh:
        CheckMeshShape(&p, field + ".mesh", o.mesh());
        mesh_bytes += o.mesh().data().size();
        break;
      case v1::Object::kBox:
        Positive(&p, field + ".box.size.x", o.box().size().x());
        Positive(&p, field + ".box.size.y", o.box().size().y());
        Positive(&p, field + ".box.size.z", o.box().size().z());
        break;
      case v1::Object::kSphere:
        Positive(&p, field + ".sphere.radius", o.sphere().radius());
        break;
      case v1::Object::kCylinder:
        Positive(&p, field + ".cylinder.radius", o.cylinder().radius());
        Positive(&p, field + ".cylinder.height", o.cylinder().height());
        break;
      case v1::Object::SHAPE_NOT_SET:
        p.Check(false, field, "needs a shape: one of mesh, box, sphere, cylinder");
        break;
    }

    CheckTransform(&p, field + ".transform", o.transform(), is_mesh);
    CheckVec3Finite(&p, field + ".velocity", o.velocity());
    if (o.has_density()) Positive(&p, field + ".density", o.density());

    const v1::Sampling& s = o.sampling();
    p.Check(s.mode() != v1::Sampling::VERTICES || is_mesh, field + ".sampling.mode",
            "VERTICES needs a mesh shape");
    if (s.has_spacing() && s.has_particles_per_cell())
      p.Check(false, field + ".sampling", "give spacing or particles_per_cell, not both");
    if (s.has_spacing()) Positive(&p, field + ".sampling.spacing", s.spacing());
    if (s.has_particles_per_cell())
      InRange(&p, field + ".sampling.particles_per_cell", s.particles_per_cell(), 1, 512, false, false);
    if (s.has_jitter()) InRange(&p, field + ".sampling.jitter", s.jitter(), 0, 1, false, true);

    if (o.has_material_overrides()) {
      const v1::Material& mo = o.material_overrides();
      CheckMaterialModel(&p, field + ".material_overrides", mo);
      const auto it = model_of.find(o.material());
      if (it != model_of.end() && mo.model_case() != v1::Material::MODEL_NOT_SET)
        p.Check(mo.model_case() == it->second, field + ".material_overrides",
                "model differs from material " + Quoted(o.material()));
    }
  }
  CheckColliders(&p, &over_limit, scene, limits, &names, &mesh_bytes);
  over_limit.Check(mesh_bytes <= limits.max_mesh_bytes, "objects[].mesh.data + colliders[].mesh.data",
                   Num(double(mesh_bytes)) + " bytes of embedded meshes is above the limit " +
                       Num(double(limits.max_mesh_bytes)));

  // Output.
  const v1::Output& out = scene.output();
  if (out.has_mesh_resolution())
    InRange(&p, "output.mesh_resolution", out.mesh_resolution(), 16, 1024, false, false);
  if (out.has_iso_level()) InRange(&p, "output.iso_level", out.iso_level(), 0, 1, true, true);
  const v1::Output::Surface& surface = out.surface();
  if (surface.has_radius()) InRange(&p, "output.surface.radius", surface.radius(), 0.5, 4, false, false);
  if (surface.has_iso()) InRange(&p, "output.surface.iso", surface.iso(), 0, 1, true, true);
  if (surface.has_resolution()) {
    InRange(&p, "output.surface.resolution", surface.resolution(), 16, 1024, false, false);
    p.Check(!out.has_mesh_resolution() || out.mesh_resolution() == surface.resolution(),
            "output.surface.resolution",
            "is " + Num(surface.resolution()) + " but output.mesh_resolution is " +
                Num(out.mesh_resolution()) + ": set one of them");
  }
  if (out.has_mesh_smoothing())
    InRange(&p, "output.mesh_smoothing", out.mesh_smoothing(), 0, 100, false, false);

  if (p.empty() && over_limit.empty()) return Status::Ok();
  if (p.empty()) return {StatusCode::kResourceExhausted, over_limit.ToStatus().message()};
  for (const auto& l : over_limit.lines()) p.Add(l);
  return p.ToStatus();
}

}  // namespace mpm
