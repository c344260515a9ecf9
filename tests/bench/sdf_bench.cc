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
#include "sdf_inputs.h"
#include "support/test_meshes.h"

namespace {

using mpm::DistanceGrid;
using mpm::Real;
using mpm::TriMesh;
using mpm::Vec3;
using mpm::Vec3d;
using mpm::sdf_bench::Median;
using mpm::sdf_bench::NearSurface;
using mpm::sdf_bench::NsPerQuery;
using mpm::sdf_bench::Options;

double SampleNs(const DistanceGrid& grid, const std::vector<Vec3>& points) {
  return NsPerQuery(points, [&](const Vec3& p) {
    Vec3 g;
    return double(grid.Sample(p, &g) + g.x());
  });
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
  if (!mpm::sdf_bench::ParseOptions(argc, argv, "sdf_bench", &opt)) return 1;
  mpm::sdf_bench::PrintCpuModel();
  std::printf("threads available: %d\n", omp_get_max_threads());
  const Real dx = Real(1.0 / 128), band = 3 * dx;
  TriMesh bunny;
  const mpm::Status st = mpm::sdf_bench::LoadSeedBunny(opt.mesh_dir, &bunny);
  if (opt.scenario == "sphere") {
  } else if (!st.ok()) {
    std::printf("bunny: %s (skipped)\n", st.ToString().c_str());
  } else {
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
