// What sdf_bench and sdf_vdb_compare share: their options, the CPU line (bench_common.h), the
// seed bunny as scenes/seed.json places it, the 1M sample points near a surface and the
// per-query timing, so that both programs measure the same inputs the same way.
#pragma once

#include <omp.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "base/status.h"
#include "bench_common.h"
#include "geometry/mesh_loader.h"
#include "geometry/tri_mesh.h"

namespace mpm::sdf_bench {

struct Options {
  int reps = 5;
  std::vector<int> threads{1, 2};
  std::string mesh_dir;  // --mesh-dir, else $MPM_MESH_DIR, else ../shared/meshes
  std::string scenario = "all";
};

// Parses [--scenario bunny|sphere|all] [--reps N] [--threads 1,2] [--mesh-dir DIR]; false
// (after printing the usage of `program`) on anything else.
inline bool ParseOptions(int argc, char** argv, const char* program, Options* opt) {
  if (const char* env = std::getenv("MPM_MESH_DIR"); env != nullptr && *env != '\0') opt->mesh_dir = env;
  else opt->mesh_dir = "../shared/meshes";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--reps" && has_value) {
      opt->reps = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--threads" && has_value) {
      opt->threads.clear();
      std::stringstream list(argv[++i]);
      for (std::string item; std::getline(list, item, ',');) opt->threads.push_back(std::max(1, std::stoi(item)));
    } else if (a == "--mesh-dir" && has_value) {
      opt->mesh_dir = argv[++i];
    } else if (a == "--scenario" && has_value) {
      opt->scenario = argv[++i];
    } else {
      std::fprintf(stderr, "usage: %s [--scenario bunny|sphere|all] [--reps N] [--threads 1,2] [--mesh-dir DIR]\n",
                   program);
      return false;
    }
  }
  if (opt->threads.empty()) opt->threads.push_back(1);
  return true;
}

using bench::Median;
using bench::PrintCpuModel;

// bunny.obj from `mesh_dir`, placed as scenes/seed.json places it ("translation": (0.5, 0.2,
// 0.5), "scale": 1.5).
inline Status LoadSeedBunny(const std::string& mesh_dir, TriMesh* bunny) {
  const Status st = LoadMeshFile(mesh_dir + "/bunny.obj", {}, bunny, nullptr);
  if (st.ok())
    for (Vec3d& v : bunny->vertices) v = 1.5 * v + Vec3d(0.5, 0.2, 0.5);
  return st;
}

// `count` points on random triangles (uniform per triangle, then uniform on it) moved along
// its normal by a uniform offset in [-band, band]; a fixed seed, so the same points every run.
inline std::vector<Vec3> NearSurface(const TriMesh& mesh, double band, int count) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Vec3> points;
  points.reserve(count);
  while (int(points.size()) < count) {
    const Eigen::Vector3i& t = mesh.triangles[rng() % mesh.triangles.size()];
    if (!ValidTriangle(t, mesh.vertices.size())) continue;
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

// Nanoseconds per call of f(p) over `points`, median of 5 passes, on the calling thread.
template <typename F>
double NsPerQuery(const std::vector<Vec3>& points, F&& f) {
  std::vector<double> ns;
  volatile double sink = 0;
  for (int pass = 0; pass < 5; ++pass) {
    double sum = 0;
    const double t0 = omp_get_wtime();
    for (const Vec3& p : points) sum += f(p);
    ns.push_back((omp_get_wtime() - t0) * 1e9 / double(points.size()));
    sink = sink + sum;
  }
  return Median(ns);
}

}  // namespace mpm::sdf_bench
