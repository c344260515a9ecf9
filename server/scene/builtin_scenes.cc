#include "scene/builtin_scenes.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace mpm {

Status ReadObjVertices(const std::string& path, std::vector<Vec3>* vertices) {
  std::ifstream in(path);
  if (!in) return {StatusCode::kNotFound, path + ": cannot open mesh file"};
  vertices->clear();
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.size() < 2 || line[0] != 'v' || line[1] != ' ') continue;
    std::istringstream s(line.substr(2));
    double x, y, z;
    if (!(s >> x >> y >> z))
      return InvalidArgumentError(path + ":" + std::to_string(line_no) + ": malformed vertex");
    vertices->emplace_back(Real(x), Real(y), Real(z));
  }
  if (vertices->empty()) return InvalidArgumentError(path + ": no vertices");
  return Status::Ok();
}

std::string SeedMeshDir(const std::string& flag) {
  if (!flag.empty()) return flag;
  if (const char* env = std::getenv("MPM_MESH_DIR"); env && *env) return env;
  return "../shared/meshes";
}

Status SeedScene(const std::string& mesh_dir, SceneSetup* scene, int resolution) {
  struct Placed {
    const char* file;
    Real scale;
    Vec3 offset;
    std::uint16_t material;  // index into the seed material table
  };
  const Placed objects[] = {{"bunny", 1.5f, {0.5f, 0.2f, 0.5f}, 0},
                            {"spot", 0.1f, {0.3f, 0.5f, 0.5f}, 1},
                            {"armadillo", 0.2f, {0.7f, 0.5f, 0.5f}, 2}};
  *scene = SceneSetup{};
  Model& m = scene->model;
  m.resolution = Vec3i::Constant(resolution);
  m.dx = Real(1) / 128;
  const Real p_vol = std::pow(m.dx / 2, Real(3));
  std::vector<Vec3> vertices;
  for (std::uint16_t o = 0; o < 3; ++o) {
    const std::string path = mesh_dir + "/" + objects[o].file + ".obj";
    if (Status s = ReadObjVertices(path, &vertices); !s.ok())
      return {s.code(), s.message() + " (seed meshes: set --mesh-dir or MPM_MESH_DIR)"};
    for (const Vec3& v : vertices)
      scene->state.particles.Add(v * objects[o].scale + objects[o].offset, Vec3::Zero(), p_vol,
                                 p_vol, objects[o].material, o);
    scene->object_names.push_back(objects[o].file);
  }
  return Status::Ok();
}

void FillBox(const Vec3& lo, const Vec3& hi, Real h, Real rho, std::uint16_t material,
             std::uint16_t object, Particles* particles) {
  Vec3i n;
  for (int a = 0; a < 3; ++a) n(a) = static_cast<int>(std::floor((hi(a) - lo(a)) / h + Real(1e-4)));
  const Real vol = h * h * h;
  for (int i = 0; i < n(0); ++i)
    for (int j = 0; j < n(1); ++j)
      for (int k = 0; k < n(2); ++k)
        particles->Add(lo + (Vec3(Real(i), Real(j), Real(k)) + Vec3::Constant(Real(0.5))) * h,
                       Vec3::Zero(), rho * vol, vol, material, object);
}

void FillSphere(const Vec3& centre, Real radius, Real h, Real rho, std::uint16_t material,
                std::uint16_t object, Particles* particles) {
  const int n = static_cast<int>(std::ceil(radius / h));
  const Real vol = h * h * h;
  for (int i = -n; i < n; ++i)
    for (int j = -n; j < n; ++j)
      for (int k = -n; k < n; ++k) {
        const Vec3 d = (Vec3(Real(i), Real(j), Real(k)) + Vec3::Constant(Real(0.5))) * h;
        if (d.squaredNorm() <= radius * radius)
          particles->Add(centre + d, Vec3::Zero(), rho * vol, vol, material, object);
      }
}

SceneSetup DefaultScene() {
  SceneSetup scene;
  Model& m = scene.model;
  m.resolution = Vec3i::Constant(64);
  m.dx = Real(1) / 64;
  m.time_step.mode = TimeStepMode::kCfl;
  const Real h = m.dx / 2;
  Particles* ps = &scene.state.particles;
  FillBox({0.06f, 0.06f, 0.4f}, {0.22f, 0.38f, 0.56f}, h, 1, 0, 0, ps);
  FillSphere({0.55f, 0.35f, 0.5f}, 0.08f, h, 1, 1, 1, ps);
  FillBox({0.6f, 0.65f, 0.42f}, {0.72f, 0.75f, 0.54f}, h, 1, 2, 2, ps);
  scene.object_names = {"fluid_column", "elastic_ball", "snow_block"};
  return scene;
}

SceneSetup DamBreak(const Vec3i& counts, int resolution) {
  SceneSetup scene;
  Model& m = scene.model;
  m.resolution = Vec3i::Constant(resolution);
  m.dx = Real(1) / Real(resolution);
  const Real h = m.dx / 2;
  const Vec3 lo = Vec3::Constant(Real(m.bound + 0.5) * m.dx);
  FillBox(lo, lo + counts.cast<Real>() * h, h, 1, 0, 0, &scene.state.particles);
  scene.object_names = {"water"};
  return scene;
}

}  // namespace mpm
