// sdf_bench: mesh distance fields (geometry/mesh_distance.h). Prints the CPU model, then for
//   bunny     bunny.obj placed as scenes/seed.json places it (scale 1.5, translation (0.5, 0.2,
//             0.5) m), the seed's dx = 1/128 m, band 3 dx, at h = dx / 2 and h = dx
//   sphere-L  an icosphere of L subdivisions (L = 4, 5), radius 0.1 m at (0.5, 0.5, 0.5)
// the build time (median and min of --reps builds, per thread count), stored and total bricks,
// bytes() against EstimateMeshDistanceBytes, the cost of DistanceGrid::Sample (ns a query, one
// thread, median of 5 passes over 1M points within band of the surface) and, for the spheres,
// max and mean |phi - (|p - c| - R)| over the lattice points with |phi| < band and the sample
// points with |exact| < band - 2 h (faceting error included: the mesh is not the sphere).
// Usage: sdf_bench [--scenario bunny|sphere|all] [--reps N] [--threads 1,2] [--mesh-dir DIR]   (default: $MPM_MESH_DIR, else
// ../shared/meshes). Never asserts; compare figures from one run on one machine.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "geometry/mesh_distance.h"
#include "geometry/mesh_loader.h"
#include "support/test_meshes.h"

namespace {

using mpm::DistanceGrid;
using mpm::Real;
using mpm::TriMesh;
using mpm::Vec3;
using mpm::Vec3d;

struct Options {
  int reps = 5;
  std::vector<int> threads{1, 2};
  std::string mesh_dir;
  std::string scenario = "all";
};

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

void PrintCpuModel() {
  FILE* f = popen("lscpu 2>/dev/null", "r");
  char line[512];
  while (f != nullptr && std::fgets(line, sizeof line, f) != nullptr)
    if (std::strncmp(line, "Model name:", 11) == 0) std::printf("cpu: %s", line + 11 + std::strspn(line + 11, " "));
  if (f != nullptr) pclose(f);
  std::printf("threads available: %d\n", omp_get_max_threads());
}

// `count` points on random triangles (uniform per triangle, then uniform on it) moved along
// its normal by a uniform offset in [-band, band].
std::vector<Vec3> NearSurface(const TriMesh& mesh, double band, int count) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Vec3> points;
  points.reserve(count);
  while (int(points.size()) < count) {
    const Eigen::Vector3i& t = mesh.triangles[rng() % mesh.triangles.size()];
    if (!mpm::ValidTriangle(t, mesh.vertices.size())) continue;
    const Vec3d a = mesh.vertices[t(0)], b = mesh.vertices[t(1)], c = mesh.vertices[t(2)];
    const Vec3d n = (b - a).cross(c - a);
    if (!(n.norm() > 0)) continue;
    double s = u(rng), r = u(rng);
    if (s + r > 1) s = 1 - s, r = 1 - r;
    points.push_back((a + s * (b - a) + r * (c - a) + band * (2 * u(rng) - 1) * n.normalized())
                         .cast<Real>());
  }
  return points;
}

double SampleNs(const DistanceGrid& grid, const std::vector<Vec3>& points) {
  std::vector<double> ns;
  volatile Real sink = 0;
  for (int pass = 0; pass < 5; ++pass) {
    Real sum = 0;
    Vec3 g;
    const double t0 = omp_get_wtime();
    for (const Vec3& p : points) sum += grid.Sample(p, &g) + g.x();
    ns.push_back((omp_get_wtime() - t0) * 1e9 / double(points.size()));
    sink = sink + sum;
  }
  return Median(ns);
}

// Builds `mesh`'s field reps times per thread count; prints times and sizes, returns the field.
DistanceGrid Build(const char* name, const TriMesh& mesh, Real h, Real band, const Options& opt) {
  const mpm::MeshCheck check = mpm::CheckMesh(mesh);
  DistanceGrid grid;
  for (int threads : opt.threads) {
    omp_set_num_threads(threads);
    std::vector<double> ms;
    for (int r = 0; r < opt.reps; ++r) {
      const double t0 = omp_get_wtime();
      const mpm::Status st = mpm::BuildMeshDistance(mesh, h, band, nullptr, &grid);
      ms.push_back((omp_get_wtime() - t0) * 1e3);
      if (!st.ok()) {
        std::printf("%s: %s\n", name, st.ToString().c_str());
        return grid;
      }
    }
    std::printf("%-10s h %.6f band %.6f  %d thread(s): build %.1f ms median, %.1f min\n", name,
                double(h), double(band), threads, Median(ms), *std::min_element(ms.begin(), ms.end()));
  }
  const std::size_t stored = grid.values.size() / (DistanceGrid::kBrick * DistanceGrid::kBrick *
                                                   DistanceGrid::kBrick);
  std::printf("%-10s %zu triangles, bricks %zu stored of %zu (%d x %d x %d), %.2f MB (estimate %.2f MB)\n",
              name, mesh.triangles.size(), stored, grid.brick_index.size(), grid.bricks.x(),
              grid.bricks.y(), grid.bricks.z(), grid.bytes() / 1e6,
              mpm::EstimateMeshDistanceBytes(check.bounds, check.area, h, band) / 1e6);
  return grid;
}

void Sphere(int levels, Real h, Real band, const Options& opt) {
  const Vec3d centre(0.5, 0.5, 0.5);
  const double radius = 0.1;
  const TriMesh mesh = mpm::testing::Icosphere(centre, radius, levels);
  const std::string name = "sphere-" + std::to_string(levels);
  const DistanceGrid grid = Build(name.c_str(), mesh, h, band, opt);
  if (grid.empty()) return;
  // Lattice points of stored bricks.
  double worst = 0, sum = 0;
  long long count = 0;
  const Eigen::Vector3i n = grid.points();
  for (int i = 0; i < n.x(); ++i)
    for (int j = 0; j < n.y(); ++j)
      for (int k = 0; k < n.z(); ++k) {
        const double phi = grid.At(i, j, k);
        if (!(std::abs(phi) < band)) continue;
        const Vec3d p = grid.origin.cast<double>() + double(grid.h) * Vec3d(i, j, k);
        const double e = std::abs(phi - ((p - centre).norm() - radius));
        worst = std::max(worst, e);
        sum += e;
        ++count;
      }
  std::printf("%-10s lattice points |phi| < band: %lld, |phi - exact| max %.3g m, mean %.3g m (%.3f h)\n",
              name.c_str(), count, worst, sum / std::max(count, 1LL), worst / double(h));
  // Interpolated values at points near the surface.
  const std::vector<Vec3> points = NearSurface(mesh, band, 1'000'000);
  worst = sum = 0;
  count = 0;
  for (const Vec3& p : points) {
    Vec3 g;
    const double phi = grid.Sample(p, &g), exact = (p.cast<double>() - centre).norm() - radius;
    if (!(std::abs(exact) < band - 2 * h)) continue;  // not where the clamp bends the interpolant
    const double e = std::abs(phi - exact);
    worst = std::max(worst, e);
    sum += e;
    ++count;
  }
  std::printf("%-10s sampled points |exact| < band - 2 h: %lld, |phi - exact| max %.3g m, mean %.3g m; Sample %.1f ns\n",
              name.c_str(), count, worst, sum / std::max(count, 1LL), SampleNs(grid, points));
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  if (const char* env = std::getenv("MPM_MESH_DIR"); env != nullptr && *env != '\0') opt.mesh_dir = env;
  else opt.mesh_dir = "../shared/meshes";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--reps" && has_value) {
      opt.reps = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--threads" && has_value) {
      opt.threads.clear();
      std::stringstream list(argv[++i]);
      for (std::string item; std::getline(list, item, ',');) opt.threads.push_back(std::max(1, std::stoi(item)));
    } else if (a == "--mesh-dir" && has_value) {
      opt.mesh_dir = argv[++i];
    } else if (a == "--scenario" && has_value) {
      opt.scenario = argv[++i];
    } else {
      std::fprintf(stderr, "usage: sdf_bench [--scenario bunny|sphere|all] [--reps N] [--threads 1,2] [--mesh-dir DIR]\n");
      return 1;
    }
  }
  PrintCpuModel();
  const Real dx = Real(1.0 / 128), band = 3 * dx;
  TriMesh bunny;
  const mpm::Status st = mpm::LoadMeshFile(opt.mesh_dir + "/bunny.obj", {}, &bunny, nullptr);
  if (opt.scenario == "sphere") {
  } else if (!st.ok()) {
    std::printf("bunny: %s (skipped)\n", st.ToString().c_str());
  } else {
    // scenes/seed.json: "transform": {"translation": {"x": 0.5, "y": 0.2, "z": 0.5}, "scale": 1.5}
    for (Vec3d& v : bunny.vertices) v = 1.5 * v + Vec3d(0.5, 0.2, 0.5);
    for (const Real h : {dx / 2, dx}) {
      const DistanceGrid grid = Build("bunny", bunny, h, band, opt);
      if (!grid.empty())
        std::printf("%-10s Sample %.1f ns a query (1M points within band of the surface)\n",
                    "bunny", SampleNs(grid, NearSurface(bunny, band, 1'000'000)));
    }
  }
  for (const int levels : {4, 5})
    if (opt.scenario != "bunny")
      for (const Real h : {dx / 2, dx}) Sphere(levels, h, band, opt);
  return 0;
}
