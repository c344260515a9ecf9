#include "scene/scene_builder.h"

#include <atomic>
#include <cmath>
#include <map>

#include <Eigen/Geometry>

#include "base/message_text.h"
#include "core/scene_defaults.h"
#include "core/solver.h"
#include "core/validation.h"
#include "geometry/counter_hash.h"
#include "geometry/mesh_loader.h"
#include "geometry/sampling.h"
#include "scene/admission.h"
#include "scene/object_geometry.h"
#include "scene/scene_colliders.h"
#include "scene/scene_validation.h"

namespace mpm {
namespace {

using v1::Scene;

Vec3d ToVec(const v1::Vec3& v) { return Vec3d(v.x(), v.y(), v.z()); }

WallBehavior ToBehavior(v1::WallBehavior b) {
  switch (b) {
    case v1::SLIP: return WallBehavior::kSlip;
    case v1::STICKY: return WallBehavior::kSticky;
    default: return WallBehavior::kSeparate;
  }
}

Wall ToWall(const v1::Wall& w) { return Wall{ToBehavior(w.behavior()), Real(w.friction())}; }

// The elastic moduli every solid model's message has (Elastic, Snow, Sand, Plasticine,
// NeoHookean), those given, into *m with its type.
template <typename Solid>
void SetSolid(const Solid& s, MaterialType type, Material* m) {
  m->type = type;
  if (s.has_youngs_modulus()) m->youngs_modulus = Real(s.youngs_modulus());
  if (s.has_poisson_ratio()) m->poisson_ratio = Real(s.poisson_ratio());
}

// The core material for a scene material: seed defaults, then the fields given.
Material ToMaterial(const std::string& name, const v1::Material& m, Material base) {
  base.name = name;
  switch (m.model_case()) {
    case v1::Material::kFluid:
      base.type = MaterialType::kFluid;
      if (m.fluid().has_bulk_modulus()) base.bulk_modulus = Real(m.fluid().bulk_modulus());
      if (m.fluid().has_viscosity()) base.viscosity = Real(m.fluid().viscosity());
      break;
    case v1::Material::kElastic:
      SetSolid(m.elastic(), MaterialType::kElastic, &base);
      break;
    case v1::Material::kSnow: {
      const v1::Snow& s = m.snow();
      SetSolid(s, MaterialType::kSnow, &base);
      if (s.has_hardening()) base.hardening = Real(s.hardening());
      if (s.has_theta_c()) base.theta_c = Real(s.theta_c());
      if (s.has_theta_s()) base.theta_s = Real(s.theta_s());
      break;
    }
    case v1::Material::kSand: {
      const v1::Sand& s = m.sand();
      SetSolid(s, MaterialType::kSand, &base);
      if (s.has_friction_angle_deg()) base.friction_angle_deg = Real(s.friction_angle_deg());
      if (s.has_cohesion()) base.cohesion = Real(s.cohesion());
      break;
    }
    case v1::Material::kPlasticine: {
      const v1::Plasticine& s = m.plasticine();
      SetSolid(s, MaterialType::kPlasticine, &base);
      if (s.has_yield_stress()) base.yield_stress = Real(s.yield_stress());
      if (s.has_hardening()) base.plastic_hardening = Real(s.hardening());
      break;
    }
    case v1::Material::kNeoHookean:
      SetSolid(m.neo_hookean(), MaterialType::kNeoHookean, &base);
      break;
    case v1::Material::MODEL_NOT_SET:
      break;
  }
  return base;
}

struct NamedMaterial {
  Material material;
  double density = defaults::kDensity;
};

std::atomic<std::int64_t> sampler_runs{0};

// Each object's sampling seed: a hash of the scene seed and the object's index.
std::uint64_t ObjectSeed(std::uint64_t scene_seed, int object) {
  return CounterHash(scene_seed, std::uint64_t(object));
}

// `text` with every occurrence of `from` replaced by `to`.
std::string ReplaceAll(std::string text, const std::string& from, const std::string& to) {
  if (from.empty()) return text;
  for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
    text.replace(at, from.size(), to);
  return text;
}

// Loads the mesh of an object or collider (unplaced) into *mesh; `field` names its owner
// (objects[i], colliders[i]). With options.name_meshes_as_given, messages, warnings and
// *source name the path as the scene gave it (never a daemon's folder).
Status LoadMeshShape(const v1::MeshShape& shape, const std::string& field,
                     const SceneBuildOptions& options, TriMesh* mesh, std::string* source,
                     std::vector<std::string>* warnings) {
  std::vector<std::string> mesh_warnings;
  MeshLoadLimits limits;
  limits.max_triangles = options.limits.max_mesh_triangles;
  Status st;
  if (!shape.path().empty()) {
    const std::string& given = shape.path();
    if (st = ResolveMeshPath(given, options.scene_dir, options.mesh_path, source); !st.ok()) {
      if (options.name_meshes_as_given)
        return {st.code(), field + ".mesh.path: \"" + CapEcho(given) + "\" not found in the mesh folders"};
      return {st.code(), field + ".mesh.path: " + st.message()};
    }
    st = LoadMeshFile(*source, limits, mesh, &mesh_warnings);
    if (options.name_meshes_as_given) {
      st = Status(st.code(), ReplaceAll(st.message(), *source, given));
      for (std::string& w : mesh_warnings) w = ReplaceAll(w, *source, given);
      *source = given;
    }
  } else {
    *source = "embedded " + shape.format() + " data";
    st = LoadMeshBytes(shape.data(), shape.format(), limits, mesh, &mesh_warnings);
  }
  if (!st.ok()) return {st.code(), field + ".mesh: " + st.message()};
  for (const auto& w : mesh_warnings) warnings->push_back(field + ".mesh: " + w);
  return Status::Ok();
}

// Particle positions of one object in world coordinates; `volume` is each particle's V0.
// `mesh` is the object's loaded mesh from `source` (LoadMeshShape), placed here.
Status SampleObject(const v1::Object& o, const std::string& field, const SceneBuildOptions& options,
                    double dx, std::uint64_t seed, TriMesh mesh, const std::string& source,
                    std::vector<Vec3d>* points,
                    double* volume, std::vector<std::string>* warnings) {
  const v1::Sampling& s = o.sampling();
  double spacing = 0;
  if (Status st = ObjectSpacing(o, field, dx, &spacing); !st.ok()) return st;
  const double jitter = s.has_jitter() ? s.jitter() : defaults::kJitter;
  *volume = spacing * spacing * spacing;
  ++sampler_runs;

  if (o.shape_case() == v1::Object::kMesh) {
    Status st;
    const Placement place = ObjectPlacement(o, &mesh);  // before the vertices move
    for (Vec3d& v : mesh.vertices) v = place.Apply(v);
    if (place.linear.determinant() < 0)  // a mirroring scale turns the mesh inside out
      for (auto& t : mesh.triangles) std::swap(t(1), t(2));

    switch (s.mode()) {
      case v1::Sampling::VERTICES:
        *points = mesh.vertices;
        *volume = std::pow(dx * defaults::kSpacingCells, 3);  // the seed's p_vol
        return Status::Ok();
      case v1::Sampling::SURFACE:
        if (st = SampleMeshSurface(mesh, spacing, seed, points, options.cancelled); !st.ok())
          return st;
        break;
      default: {
        std::vector<std::string> fill_warnings;
        st = SampleMeshVolume(mesh, spacing, jitter, seed, points, &fill_warnings,
                              options.cancelled);
        for (const auto& w : fill_warnings) warnings->push_back(field + ".mesh: " + w);
        if (!st.ok()) return {st.code(), field + ".mesh: " + source + ": " + st.message()};
      }
    }
  } else {
    // Primitives: the inside test in the shape's frame, on a lattice over the world bounds.
    const Eigen::AlignedBox3d box = PrimitiveLocalBounds(o);
    InsideFn local;
    switch (o.shape_case()) {
      case v1::Object::kBox: local = InsideBox(box); break;
      case v1::Object::kSphere: local = InsideSphere(Vec3d::Zero(), o.sphere().radius()); break;
      default:
        local = InsideCylinder(Vec3d::Zero(), Vec3d::UnitY(), o.cylinder().radius(),
                               o.cylinder().height());
    }
    const Placement place = ObjectPlacement(o, nullptr);
    const Eigen::Matrix3d inverse = place.linear.inverse();
    const Eigen::AlignedBox3d world = PrimitiveLatticeBounds(o);
    const InsideFn inside = [&](const Vec3d& x) { return local(inverse * (x - place.translation)); };
    if (s.mode() == v1::Sampling::SURFACE)
      return InvalidArgumentError(field + ".sampling.mode: SURFACE needs a mesh shape");
    if (Status st = SampleLattice(world, spacing, jitter, seed, inside, points, options.cancelled);
        !st.ok())
      return st;
  }
  if (points->empty())
    return InvalidArgumentError(field + ": no particles: the shape is thinner than the spacing " +
                                FormatNumber(spacing) + " m");
  return Status::Ok();
}

// Leaves out the points of one object (`field`) that lie inside a collider at time 0, with a
// warning naming the collider and the count; INVALID_ARGUMENT when none is left.
Status DropInsideColliders(const std::vector<Collider>& colliders,
                           const std::vector<std::string>& names, const std::string& field,
                           std::vector<Vec3d>* points, std::vector<std::string>* warnings) {
  for (std::size_t c = 0; c < colliders.size(); ++c) {
    const ColliderPose pose = PoseAt(colliders[c], 0);
    const std::size_t before = points->size();
    std::erase_if(*points, [&](const Vec3d& x) {
      Vec3 n;
      return ColliderDistance(colliders[c], pose, x.cast<Real>(), &n) < 0;
    });
    const std::size_t dropped = before - points->size();
    if (dropped == 0) continue;
    if (points->empty())
      return InvalidArgumentError(field + ": every particle lies inside collider \"" + names[c] +
                                  "\" at time 0");
    warnings->push_back(field + ": " + std::to_string(dropped) + " of " + std::to_string(before) +
                        " particles lie inside collider \"" + names[c] +
                        "\" at time 0 and were left out");
  }
  return Status::Ok();
}

}  // namespace

std::int64_t SamplerRuns() { return sampler_runs.load(); }

SceneBuilder::SceneBuilder(v1::Scene scene, SceneBuildOptions options)
    : scene_(std::move(scene)), options_(std::move(options)) {}

Status SceneBuilder::Plan() {
  if (Status s = ValidateScene(scene_, options_.limits); !s.ok()) return s;
  plan_ = SceneSetup{};
  Model& m = plan_.model;

  // Domain: dx from the longest axis.
  const v1::Domain& d = scene_.domain();
  const SceneGrid grid = SceneGridOf(d);
  m.resolution = grid.cells;
  m.dx = Real(grid.dx);
  m.bound = d.has_boundary_cells() ? int(d.boundary_cells()) : defaults::kBoundaryCells;
  for (int a = 0; a < 3; ++a)
    if (2 * m.bound + 2 >= m.resolution(a))
      return InvalidArgumentError("domain.boundary_cells: " + std::to_string(m.bound) +
                                  " leaves no interior on an axis of " +
                                  std::to_string(m.resolution(a)) + " cells");
  const v1::WallOverrides& f = d.faces();
  const v1::Wall* faces[] = {&f.x_min(), &f.x_max(), &f.y_min(), &f.y_max(), &f.z_min(), &f.z_max()};
  const bool has_face[] = {f.has_x_min(), f.has_x_max(), f.has_y_min(), f.has_y_max(), f.has_z_min(), f.has_z_max()};
  for (int i = 0; i < 6; ++i) m.walls[i] = ToWall(has_face[i] ? *faces[i] : d.walls());
  if (scene_.has_gravity()) m.gravity = ToVec(scene_.gravity()).cast<Real>();

  // Time.
  const v1::Time& t = scene_.time();
  if (t.has_frame_duration()) m.frame_dt = t.frame_duration();
  if (t.has_frames()) plan_.frames = t.frames();
  if (t.has_cfl()) {
    m.time_step.mode = TimeStepMode::kCfl;
    if (t.cfl().has_cfl()) m.time_step.cfl = t.cfl().cfl();
    if (t.cfl().has_wave_cfl()) m.time_step.wave_cfl = t.cfl().wave_cfl();
    if (t.cfl().has_dt_max()) m.time_step.dt_max = t.cfl().dt_max();
  } else if (t.has_fixed() && t.fixed().has_dt()) {
    m.time_step.dt = t.fixed().dt();
  }

  // Output.
  const v1::Output& out = scene_.output();
  for (int a : out.attributes()) {
    plan_.output.velocity |= a == v1::Output::VELOCITY;
    plan_.output.material |= a == v1::Output::MATERIAL;
    plan_.output.object |= a == v1::Output::OBJECT;
  }
  plan_.output.meshing = out.meshing();
  if (out.has_mesh_resolution()) plan_.output.mesh_resolution = int(out.mesh_resolution());
  if (out.surface().has_resolution()) plan_.output.mesh_resolution = int(out.surface().resolution());
  switch (out.surface().kernel()) {
    case v1::Output::Surface::SEED: plan_.output.kernel = OutputSettings::Kernel::kSeed; break;
    case v1::Output::Surface::ANISOTROPIC: plan_.output.kernel = OutputSettings::Kernel::kAnisotropic; break;
    default: plan_.output.kernel = OutputSettings::Kernel::kParticles;
  }
  if (out.surface().has_radius()) plan_.output.surface_radius = out.surface().radius();
  if (out.surface().has_iso()) plan_.output.surface_iso = out.surface().iso();
  if (out.has_iso_level()) plan_.output.iso_level = out.iso_level();
  if (out.has_mesh_smoothing()) plan_.output.mesh_smoothing = int(out.mesh_smoothing());
  // Materials by name: the built-in ones (the seed's three and one per new model), then the
  // scene's.
  std::map<std::string, NamedMaterial> named;
  for (const Material& builtin : BuiltinMaterials()) named[builtin.name] = {builtin, defaults::kDensity};
  for (const v1::Material& sm : scene_.materials())
    named[sm.name()] = {ToMaterial(sm.name(), sm, Material{}),
                        sm.has_density() ? sm.density() : defaults::kDensity};

  // Objects: one material table entry per object (so overrides never leak between objects).
  m.materials.clear();
  densities_.clear();
  for (const v1::Object& o : scene_.objects()) {
    const NamedMaterial& nm = named.at(o.material());
    Material mat = nm.material;
    if (o.has_material_overrides()) mat = ToMaterial(mat.name, o.material_overrides(), mat);
    m.materials.push_back(mat);
    double rho = nm.density;
    if (o.material_overrides().has_density()) rho = o.material_overrides().density();
    if (o.has_density()) rho = o.density();
    densities_.push_back(rho);
    plan_.object_names.push_back(o.name());
    plan_.object_materials.push_back(o.material());
  }

  // Colliders: analytic ones whole; mesh ones get their mesh in Admit, their field in Sample.
  for (const v1::Collider& c : scene_.colliders()) {
    Collider placeholder;  // a mesh collider's, completed by Admit
    placeholder.shape = ColliderShape::kMesh;
    m.colliders.push_back(c.has_mesh() ? placeholder : ToCollider(c, nullptr));
    plan_.collider_names.push_back(c.name());
    plan_.collider_output.push_back(c.has_output_mesh() ? c.output_mesh() : defaults::kColliderOutputMesh);
  }
  step_ = Step::kPlanned;
  return Status::Ok();
}

void SceneBuilder::WarnViscousStep(std::vector<std::string>* warnings) const {
  const Model& m = plan_.model;
  if (m.time_step.mode != TimeStepMode::kFixed) return;  // CFL mode keeps the bound itself
  for (std::size_t i = 0; i < m.materials.size(); ++i) {
    const Material& mat = m.materials[i];
    if (mat.type != MaterialType::kFluid || mat.viscosity <= 0) continue;
    const double bound = densities_[i] * double(m.dx) * m.dx / (kViscousStepFactor * mat.viscosity);
    if (m.time_step.dt > bound)
      warnings->push_back("objects[" + std::to_string(i) + "]: material \"" + mat.name +
                          "\" with viscosity " + FormatNumber(mat.viscosity) +
                          " Pa s needs substeps of at most rho dx^2 / (6 mu) = " +
                          FormatNumber(bound) + " s, time.fixed.dt is " +
                          FormatNumber(m.time_step.dt) + " s: it may blow up (time.cfl keeps the bound)");
  }
}

Status SceneBuilder::Admit(std::vector<std::string>* warnings) {
  if (step_ != Step::kPlanned) return InternalError("SceneBuilder::Admit before Plan");
  // Meshes loaded (cheap), then admission (admission.h) before any sampling.
  meshes_.assign(scene_.objects_size(), TriMesh{});
  sources_.assign(scene_.objects_size(), std::string{});
  for (int i = 0; i < scene_.objects_size(); ++i)
    if (const v1::Object& o = scene_.objects(i); o.has_mesh())
      if (Status s = LoadMeshShape(o.mesh(), "objects[" + std::to_string(i) + "]", options_,
                                   &meshes_[i], &sources_[i], warnings);
          !s.ok())
        return s;
  // Mesh colliders: loaded and placed; their fields are built by Sample.
  collider_meshes_.assign(scene_.colliders_size(), TriMesh{});
  for (int i = 0; i < scene_.colliders_size(); ++i) {
    const v1::Collider& c = scene_.colliders(i);
    if (!c.has_mesh()) continue;
    const std::string field = "colliders[" + std::to_string(i) + "]";
    TriMesh mesh;
    std::string source;
    if (Status s = LoadMeshShape(c.mesh(), field, options_, &mesh, &source, warnings); !s.ok())
      return s;
    if (CheckMesh(mesh).triangles == 0)
      return InvalidArgumentError(field + ".mesh: " + source + " has no triangles");
    collider_meshes_[i] = PlaceColliderMesh(c, std::move(mesh));
    plan_.model.colliders[i] = ToCollider(c, &collider_meshes_[i]);
  }
  if (Status s = AdmitScene(scene_, meshes_, options_.limits, nullptr, &collider_meshes_); !s.ok())
    return s;
  WarnViscousStep(warnings);
  // The loaded meshes are all Sample needs: embedded bytes are freed now.
  for (v1::Object& o : *scene_.mutable_objects())
    if (o.has_mesh()) o.mutable_mesh()->clear_data();
  for (v1::Collider& c : *scene_.mutable_colliders())
    if (c.has_mesh()) c.mutable_mesh()->clear_data();
  step_ = Step::kAdmitted;
  return Status::Ok();
}

Status SceneBuilder::Sample(SceneSetup* setup, std::vector<std::string>* warnings,
                            CancelFn cancelled) {
  if (step_ != Step::kAdmitted) return InternalError("SceneBuilder::Sample before Admit");
  if (cancelled) options_.cancelled = std::move(cancelled);
  step_ = Step::kSampled;
  *setup = std::move(plan_);
  Model& m = setup->model;
  const double dx = m.dx;

  for (std::size_t i = 0; i < collider_meshes_.size(); ++i) {
    if (collider_meshes_[i].triangles.empty()) continue;
    if (Status s = BuildColliderField(collider_meshes_[i], dx, options_.cancelled, &m.colliders[i]);
        !s.ok())
      return {s.code(), "colliders[" + std::to_string(i) + "].mesh: " + s.message()};
  }
  // The meshes frames show; the others are no longer needed.
  setup->collider_meshes.assign(collider_meshes_.size(), TriMesh{});
  for (std::size_t i = 0; i < collider_meshes_.size(); ++i)
    if (setup->collider_output[i]) setup->collider_meshes[i] = std::move(collider_meshes_[i]);
  collider_meshes_.clear();

  std::size_t total = 0;
  for (int i = 0; i < scene_.objects_size(); ++i) {
    const v1::Object& o = scene_.objects(i);
    const std::string field = "objects[" + std::to_string(i) + "]";
    double volume = 0;
    std::vector<Vec3d> points;
    if (Status s = SampleObject(o, field, options_, dx, ObjectSeed(scene_.seed(), i),
                                std::move(meshes_[i]), sources_[i], &points, &volume, warnings);
        !s.ok())
      return s;
    if (Status s = DropInsideColliders(m.colliders, setup->collider_names, field, &points, warnings);
        !s.ok())
      return s;
    total += points.size();
    if (total > options_.limits.max_particles)
      return {StatusCode::kResourceExhausted,
              field + ": the scene reaches " + std::to_string(total) +
                  " particles, above the limit " + std::to_string(options_.limits.max_particles)};
    const double rho = densities_[i];
    const Vec3d lo = Vec3d::Constant(0.5 * dx);
    const Vec3d hi = (m.resolution.cast<double>() - Vec3d::Constant(0.5)) * dx;
    std::size_t outside = 0;
    for (const Vec3d& x : points)
      outside += !((x.array() >= lo.array()).all() && (x.array() < hi.array()).all());
    if (outside > 0) {
      const Vec3d extent = m.resolution.cast<double>() * dx;
      return InvalidArgumentError(field + ": " + std::to_string(outside) + " of " +
                                  std::to_string(points.size()) + " particles lie outside the domain [0, " +
                                  FormatNumbers({extent.data(), 3}) +
                                  "] m (check transform.translation and scale)");
    }
    const Vec3 velocity = ToVec(o.velocity()).cast<Real>();
    for (const Vec3d& x : points)
      setup->state.particles.Add(x.cast<Real>(), velocity, Real(rho * volume), Real(volume),
                                 static_cast<std::uint16_t>(i), static_cast<std::uint16_t>(i));
  }


  if (Status s = ValidateModel(m); !s.ok()) return InternalError("model: " + s.message());
  return ValidateState(m, setup->state);
}

Status BuildScene(const Scene& scene, const SceneBuildOptions& options, SceneSetup* setup,
                  std::vector<std::string>* warnings) {
  SceneBuilder builder(scene, options);
  if (Status s = builder.Plan(); !s.ok()) return s;
  if (Status s = builder.Admit(warnings); !s.ok()) return s;
  return builder.Sample(setup, warnings);
}

}  // namespace mpm
