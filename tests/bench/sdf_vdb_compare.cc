// sdf_vdb_compare: our narrow-band distance field (geometry/mesh_distance.h) against OpenVDB's
// openvdb::tools::meshToLevelSet, on sdf_bench's inputs (optional: built only where
// libopenvdb-dev is installed; see CMakeLists.txt). Prints the CPU model, then for
//   bunny     bunny.obj placed as scenes/seed.json places it (scale 1.5, translation (0.5, 0.2,
//             0.5) m), an open mesh
//   sphere-L  an icosphere of L subdivisions (L = 4, 5), radius 0.1 m at (0.5, 0.5, 0.5)
// at h = dx / 2 and h = dx (dx = 1/128 m), band 3 dx (OpenVDB: half width 3 dx / h voxels), side
// by side for both builders:
// - build: median and min of --reps builds, per thread count (ours: omp_set_num_threads;
//   OpenVDB: tbb::global_control max_allowed_parallelism). The mesh is converted to OpenVDB's
//   point and triangle lists once, outside the timing.
// - size: ours stored 8^3 bricks and bytes(); OpenVDB active voxels, 8^3 leaf nodes and
//   memUsage().
// - sample: ns a query, one thread, median of 5 passes over 1M points within band of the surface
//   (sdf_bench's NearSurface). Ours DistanceGrid::Sample with the gradient (as sdf_bench) and
//   without; OpenVDB one ValueAccessor + BoxSampler, through GridSampler::wsSample (world to
//   index by the grid's Transform) and by BoxSampler::sample on index coordinates computed by
//   hand (origin, 1 / h), the way our Sample does it. OpenVDB returns no gradient.
// - spheres: max and mean |phi - (|p - c| - R)| over the lattice points and over the sample
//   points with |exact| < band - 2 h (faceting included: the mesh is not the sphere).
// - bunny: the fraction of lattice points within band of the mesh (|phi_ours| < band: ours holds
//   the exact distance clamped to band there) whose sign (inside: phi < 0) disagrees with the
//   generalized winding number (geometry/winding_number.h, inside: w > 1/2), and the same over
//   every lattice point of the box; also | |phi_vdb| - |phi_ours| | over the band points (ours
//   is the exact unsigned distance there) and how many of them OpenVDB leaves at +-background.
// OpenVDB's lattice is placed on ours (transform: scale h, then translate by our origin), so
// voxel (i, j, k) and our point (i, j, k) are the same point and are compared one to one.
// Usage: sdf_vdb_compare [--scenario bunny|sphere|all] [--reps N] [--threads 1,2] [--mesh-dir DIR]
// (default: $MPM_MESH_DIR, else ../shared/meshes). Never asserts; compare figures from one run.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <openvdb/openvdb.h>
#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/MeshToVolume.h>
#include <tbb/global_control.h>

#include "geometry/mesh_distance.h"
#include "geometry/mesh_loader.h"
#include "geometry/winding_number.h"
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

struct Vdb {
  openvdb::FloatGrid::Ptr grid;
  openvdb::math::Transform::Ptr xform;
  std::vector<openvdb::Vec3s> points;
  std::vector<openvdb::Vec3I> triangles;
};

// Both builders on `mesh`: ours first (its origin places OpenVDB's lattice), times per thread count.
void Build(const char* name, const TriMesh& mesh, Real h, Real band, const Options& opt,
           DistanceGrid* ours, Vdb* vdb) {
  for (const Vec3d& v : mesh.vertices) vdb->points.emplace_back(float(v.x()), float(v.y()), float(v.z()));
  for (const Eigen::Vector3i& t : mesh.triangles)
    if (mpm::ValidTriangle(t, mesh.vertices.size())) vdb->triangles.emplace_back(t(0), t(1), t(2));
  const float half_width = float(band / h);
  std::printf("\n== %s: %zu triangles, h %.6f m, band %.6f m (%.1f voxels)\n", name,
              vdb->triangles.size(), double(h), double(band), double(half_width));
  for (int threads : opt.threads) {
    omp_set_num_threads(threads);
    std::vector<double> ms_ours, ms_vdb;
    for (int r = 0; r < opt.reps; ++r) {
      const double t0 = omp_get_wtime();
      const mpm::Status st = mpm::BuildMeshDistance(mesh, h, band, nullptr, ours);
      ms_ours.push_back((omp_get_wtime() - t0) * 1e3);
      if (!st.ok()) {
        std::printf("%s: ours: %s\n", name, st.ToString().c_str());
        return;
      }
    }
    if (vdb->xform == nullptr) {
      vdb->xform = openvdb::math::Transform::createLinearTransform(double(h));
      vdb->xform->postTranslate(openvdb::Vec3d(ours->origin.x(), ours->origin.y(), ours->origin.z()));
    }
    {
      tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
      for (int r = 0; r < opt.reps; ++r) {
        const double t0 = omp_get_wtime();
        vdb->grid = openvdb::tools::meshToLevelSet<openvdb::FloatGrid>(*vdb->xform, vdb->points,
                                                                       vdb->triangles, half_width);
        ms_vdb.push_back((omp_get_wtime() - t0) * 1e3);
      }
    }
    std::printf("  build, %d thread(s):   ours %8.1f ms median (%.1f min)   openvdb %8.1f ms median (%.1f min)\n",
                threads, Median(ms_ours), *std::min_element(ms_ours.begin(), ms_ours.end()),
                Median(ms_vdb), *std::min_element(ms_vdb.begin(), ms_vdb.end()));
  }
  const std::size_t stored = ours->values.size() / (DistanceGrid::kBrick * DistanceGrid::kBrick *
                                                    DistanceGrid::kBrick);
  std::printf("  size: ours %zu stored bricks of %zu (%zu values), %.2f MB   openvdb %llu active voxels, %llu leaves, %.2f MB\n",
              stored, ours->brick_index.size(), ours->values.size(), ours->bytes() / 1e6,
              (unsigned long long)vdb->grid->activeVoxelCount(),
              (unsigned long long)vdb->grid->tree().leafCount(), vdb->grid->memUsage() / 1e6);
}

// Sample cost, one thread.
void SampleCost(const DistanceGrid& ours, const Vdb& vdb, const std::vector<Vec3>& points) {
  const double ours_g = NsPerQuery(points, [&](const Vec3& p) {
    Vec3 g;
    return double(ours.Sample(p, &g) + g.x());
  });
  const double ours_v = NsPerQuery(points, [&](const Vec3& p) { return double(ours.Sample(p, nullptr)); });
  openvdb::FloatGrid::ConstAccessor acc = vdb.grid->getConstAccessor();
  const openvdb::tools::GridSampler<openvdb::FloatGrid::ConstAccessor, openvdb::tools::BoxSampler>
      sampler(acc, vdb.grid->transform());
  const double vdb_ws = NsPerQuery(points, [&](const Vec3& p) {
    return double(sampler.wsSample(openvdb::Vec3d(p.x(), p.y(), p.z())));
  });
  const Vec3 origin = ours.origin;
  const Real inv_h = 1 / ours.h;
  const double vdb_is = NsPerQuery(points, [&](const Vec3& p) {
    const Vec3 q = (p - origin) * inv_h;
    float v = 0;
    openvdb::tools::BoxSampler::sample(acc, openvdb::Vec3R(q.x(), q.y(), q.z()), v);
    return double(v);
  });
  std::printf("  sample (ns/query, 1 thread, %zu points): ours %.1f with gradient, %.1f value only   openvdb %.1f wsSample, %.1f index-space BoxSampler\n",
              points.size(), ours_g, ours_v, vdb_ws, vdb_is);
}

struct ErrorStat {
  double worst = 0, sum = 0, big_at = 0;
  long long count = 0, big = 0;  // big: errors > big_at
  void Add(double e) { worst = std::max(worst, e), sum += e, ++count, big += e > big_at; }
  double mean() const { return sum / double(std::max(count, 1LL)); }
};

void Sphere(int levels, Real h, Real band, const Options& opt) {
  const Vec3d centre(0.5, 0.5, 0.5);
  const double radius = 0.1;
  const TriMesh mesh = mpm::testing::Icosphere(centre, radius, levels);
  const std::string name = "sphere-" + std::to_string(levels);
  DistanceGrid ours;
  Vdb vdb;
  Build(name.c_str(), mesh, h, band, opt, &ours, &vdb);
  if (ours.empty() || vdb.grid == nullptr) return;
  const std::vector<Vec3> points = NearSurface(mesh, band, 1'000'000);
  SampleCost(ours, vdb, points);
  const double limit = double(band) - 2 * double(h);
  openvdb::FloatGrid::ConstAccessor acc = vdb.grid->getConstAccessor();
  ErrorStat lat_ours, lat_vdb, smp_ours, smp_vdb;
  for (ErrorStat* e : {&lat_ours, &lat_vdb, &smp_ours, &smp_vdb}) e->big_at = double(h) / 8;
  const Eigen::Vector3i n = ours.points();
  for (int i = 0; i < n.x(); ++i)
    for (int j = 0; j < n.y(); ++j)
      for (int k = 0; k < n.z(); ++k) {
        const Vec3d p = ours.origin.cast<double>() + double(ours.h) * Vec3d(i, j, k);
        const double exact = (p - centre).norm() - radius;
        if (!(std::abs(exact) < limit)) continue;
        lat_ours.Add(std::abs(ours.At(i, j, k) - exact));
        lat_vdb.Add(std::abs(acc.getValue(openvdb::Coord(i, j, k)) - exact));
      }
  for (const Vec3& p : points) {
    const double exact = (p.cast<double>() - centre).norm() - radius;
    if (!(std::abs(exact) < limit)) continue;
    smp_ours.Add(std::abs(ours.Sample(p, nullptr) - exact));
    const Vec3 q = (p - ours.origin) / ours.h;
    float v = 0;
    openvdb::tools::BoxSampler::sample(acc, openvdb::Vec3R(q.x(), q.y(), q.z()), v);
    smp_vdb.Add(std::abs(v - exact));
  }
  std::printf("  |phi - exact|, %lld lattice points |exact| < band - 2h: ours max %.3g mean %.3g m (%lld > h/8)   openvdb max %.3g mean %.3g m (%lld > h/8)\n",
              lat_ours.count, lat_ours.worst, lat_ours.mean(), lat_ours.big, lat_vdb.worst,
              lat_vdb.mean(), lat_vdb.big);
  std::printf("  |phi - exact|, %lld sample points |exact| < band - 2h: ours max %.3g mean %.3g m (%lld > h/8)   openvdb max %.3g mean %.3g m (%lld > h/8)\n",
              smp_ours.count, smp_ours.worst, smp_ours.mean(), smp_ours.big, smp_vdb.worst,
              smp_vdb.mean(), smp_vdb.big);
}

void Bunny(const TriMesh& bunny, Real h, Real band, const Options& opt,
           const mpm::WindingNumber& winding) {
  DistanceGrid ours;
  Vdb vdb;
  Build("bunny", bunny, h, band, opt, &ours, &vdb);
  if (ours.empty() || vdb.grid == nullptr) return;
  SampleCost(ours, vdb, NearSurface(bunny, band, 1'000'000));
  const Eigen::Vector3i n = ours.points();
  const long long total = (long long)n.x() * n.y() * n.z();
  long long in_band = 0, band_ours = 0, band_vdb = 0, all_ours = 0, all_vdb = 0, vdb_background = 0;
  long long vdb_out_for_in = 0;  // of all_vdb: w says inside, OpenVDB outside (a leak)
  ErrorStat unsigned_diff;
  omp_set_num_threads(*std::max_element(opt.threads.begin(), opt.threads.end()));
#pragma omp parallel reduction(+ : in_band, band_ours, band_vdb, all_ours, all_vdb, vdb_background, vdb_out_for_in)
  {
    openvdb::FloatGrid::ConstAccessor acc = vdb.grid->getConstAccessor();
    ErrorStat local;
#pragma omp for schedule(dynamic, 1)
    for (int i = 0; i < n.x(); ++i)
      for (int j = 0; j < n.y(); ++j)
        for (int k = 0; k < n.z(); ++k) {
          const Vec3d p = ours.origin.cast<double>() + double(ours.h) * Vec3d(i, j, k);
          const bool inside = winding(p) > 0.5;
          const double po = ours.At(i, j, k), pv = acc.getValue(openvdb::Coord(i, j, k));
          const bool wrong_ours = (po < 0) != inside, wrong_vdb = (pv < 0) != inside;
          all_ours += wrong_ours;
          all_vdb += wrong_vdb;
          vdb_out_for_in += wrong_vdb && inside;
          if (!(std::abs(po) < band)) continue;
          ++in_band;
          band_ours += wrong_ours;
          band_vdb += wrong_vdb;
          vdb_background += !(std::abs(pv) < double(vdb.grid->background()));
          local.Add(std::abs(std::abs(pv) - std::abs(po)));
        }
#pragma omp critical
    {
      unsigned_diff.worst = std::max(unsigned_diff.worst, local.worst);
      unsigned_diff.sum += local.sum;
      unsigned_diff.count += local.count;
    }
  }
  std::printf("  sign vs winding number (w > 1/2), %lld lattice points within band: ours %lld wrong (%.4f%%)   openvdb %lld wrong (%.4f%%)\n",
              in_band, band_ours, 100.0 * band_ours / std::max(in_band, 1LL), band_vdb,
              100.0 * band_vdb / std::max(in_band, 1LL));
  std::printf("  sign vs winding number, all %lld lattice points of the box: ours %lld wrong (%.4f%%)   openvdb %lld wrong (%.4f%%; %lld of them inside read as outside)\n",
              total, all_ours, 100.0 * all_ours / std::max(total, 1LL), all_vdb,
              100.0 * all_vdb / std::max(total, 1LL), vdb_out_for_in);
  std::printf("  openvdb | |phi_vdb| - |phi_ours| | over the band points: max %.3g mean %.3g m; %lld of them at +-background\n",
              unsigned_diff.worst, unsigned_diff.mean(), vdb_background);
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  if (!mpm::sdf_bench::ParseOptions(argc, argv, "sdf_vdb_compare", &opt)) return 1;
  openvdb::initialize();
  mpm::sdf_bench::PrintCpuModel();
  std::printf("threads available: %d; OpenVDB %s\n", omp_get_max_threads(),
              openvdb::getLibraryVersionString());
  const Real dx = Real(1.0 / 128), band = 3 * dx;
  if (opt.scenario != "sphere") {
    TriMesh bunny;
    const mpm::Status st = mpm::sdf_bench::LoadSeedBunny(opt.mesh_dir, &bunny);
    if (!st.ok()) {
      std::printf("bunny: %s (skipped)\n", st.ToString().c_str());
    } else {
      const mpm::MeshCheck check = mpm::CheckMesh(bunny);
      std::printf("bunny: %zu boundary edges, %zu non-manifold edges (%s)\n", check.boundary_edges,
                  check.non_manifold_edges, check.closed() ? "closed" : "open");
      const mpm::WindingNumber winding(bunny);
      for (const Real h : {dx / 2, dx}) Bunny(bunny, h, band, opt, winding);
    }
  }
  if (opt.scenario != "bunny")
    for (const int levels : {4, 5})
      for (const Real h : {dx / 2, dx}) Sphere(levels, h, band, opt);
  return 0;
}
