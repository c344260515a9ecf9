// The particle kernel (DensityField::Resample through Mesher, SurfaceKernel::kParticles): the
// sampled field equals the continuous phi it defines, a lattice ball meshes to the exact iso-
// surface of phi at any ratio of mesh cell to particle spacing, a resting layer two particles
// thick is one flat sheet, and every mesh is closed and manifold.
#include <cmath>
#include <map>
#include <random>
#include <tuple>

#include <gtest/gtest.h>

#include "surface/mesh_measure.h"
#include "surface/mesher.h"
#include "surface_test_util.h"

namespace mpm {
namespace {

// phi(x) = sum_i c_i N(x / a - i), c_i = scale * sum_p N(x_p / a - i), in double, for any
// points (c_i cached by node).
class ExactPhi {
 public:
  ExactPhi(std::vector<Vec3> points, double a, double scale) : x_(std::move(points)), a_(a), scale_(scale) {
    for (std::size_t p = 0; p < x_.size(); ++p) {
      const Vec3d g = x_[p].cast<double>() / a_;
      near_[Cell(g)].push_back(p);
    }
  }
  double operator()(const Vec3d& x) const {
    const Vec3d u = x / a_;
    double phi = 0;
    for (int i = int(std::floor(u(0) - 1.5)); i <= int(std::ceil(u(0) + 1.5)); ++i)
      for (int j = int(std::floor(u(1) - 1.5)); j <= int(std::ceil(u(1) + 1.5)); ++j)
        for (int k = int(std::floor(u(2) - 1.5)); k <= int(std::ceil(u(2) + 1.5)); ++k) {
          const double w = testing::BSpline(u(0) - i) * testing::BSpline(u(1) - j) * testing::BSpline(u(2) - k);
          if (w > 0) phi += w * Node(i, j, k);
        }
    return phi;
  }

 private:
  using Key = std::tuple<int, int, int>;
  static Key Cell(const Vec3d& g) { return {int(std::floor(g(0))), int(std::floor(g(1))), int(std::floor(g(2)))}; }
  double Node(int i, int j, int k) const {
    const Key key{i, j, k};
    if (auto it = cache_.find(key); it != cache_.end()) return it->second;
    double c = 0;
    for (int di = -2; di <= 1; ++di)
      for (int dj = -2; dj <= 1; ++dj)
        for (int dk = -2; dk <= 1; ++dk) {
          auto it = near_.find({i + di, j + dj, k + dk});
          if (it == near_.end()) continue;
          for (std::size_t p : it->second) {
            const Vec3d g = x_[p].cast<double>() / a_;
            c += testing::BSpline(g(0) - i) * testing::BSpline(g(1) - j) * testing::BSpline(g(2) - k);
          }
        }
    return cache_[key] = scale_ * c;
  }
  std::vector<Vec3> x_;
  double a_, scale_;
  std::map<Key, std::vector<std::size_t>> near_;
  mutable std::map<Key, double> cache_;
};

MesherOptions ParticleKernel(int resolution, double spacing) {
  MesherOptions opt;
  opt.resolution = resolution;
  opt.particle_spacing = spacing;
  return opt;
}

TEST(FieldResampleTest, SampledNodesArePhiAtThoseNodes) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0.3, 0.7);
  std::vector<Vec3> x(300);
  for (Vec3& p : x) p = Vec3(Real(u(rng)), Real(u(rng)), Real(u(rng)));
  const double s = 0.05;
  const MesherOptions opt = ParticleKernel(37, s);  // h = 1/37: no alignment with a
  Mesher mesher(Vec3(1, 1, 1), opt);
  SurfaceMesh mesh;
  ASSERT_TRUE(mesher.Build(x, &mesh).ok());
  const double a = opt.radius * s;
  const ExactPhi phi(x, a, 1 / (opt.radius * opt.radius * opt.radius));
  const DensityField& f = mesher.field();
  int sampled = 0;
  for (int slot = 0; slot < f.num_blocks(); ++slot) {
    if (f.block_min(slot) == f.block_max(slot)) continue;  // a bound, not samples
    const Vec3i origin = f.block_coord(slot) * kFieldBlockWidth - Vec3i::Constant(f.node_shift());
    for (int n = 0; n < kFieldBlockNodes; n += 7) {
      const Vec3i node = origin + Vec3i(n / 64, (n / 8) % 8, n % 8);
      const double exact = phi(node.cast<double>() * f.cell_size());
      ASSERT_NEAR(f.NodeValue(node), exact, 1e-5 + 1e-5 * exact) << node.transpose();
      ++sampled;
    }
  }
  EXPECT_GT(sampled, 1000);
  EXPECT_TRUE(testing::Analyse(mesh).closed_manifold());
}

TEST(FieldResampleTest, LatticeBallMeshesToPhisIsoSphereAtAnyMeshToSpacingRatio) {
  const Vec3d c(0.5, 0.5, 0.5);
  const double s = 1.0 / 48, radius = 0.25;
  const auto x = testing::LatticeBall(c, radius, s);
  const MesherOptions base;
  const ExactPhi phi(x, base.radius * s, 1 / (base.radius * base.radius * base.radius));
  // The exact iso-surface of phi: radii along 200 directions by bisection.
  double area = 0, volume = 0;
  const auto dirs = testing::SphereDirections(200);
  for (const Vec3d& d : dirs) {
    double lo = radius - 2 * s, hi = radius + 6 * s;
    for (int it = 0; it < 40; ++it) {
      const double mid = 0.5 * (lo + hi);
      (phi(c + mid * d) >= base.iso ? lo : hi) = mid;
    }
    const double r = 0.5 * (lo + hi);
    area += 4 * M_PI * r * r / dirs.size();
    volume += 4 * M_PI / 3 * r * r * r / dirs.size();
  }
  const double particles = double(x.size()) * s * s * s;
  std::printf("iso-surface of phi: volume %.6f = %.4f x the particles' volume\n", volume, volume / particles);
  for (double ratio : {0.5, 1.0, 2.0, 4.0}) {  // mesh cells per particle spacing
    SCOPED_TRACE(ratio);
    Mesher mesher(Vec3(1, 1, 1), ParticleKernel(int(48 * ratio), s));
    SurfaceMesh mesh;
    ASSERT_TRUE(mesher.Build(x, &mesh).ok());
    const testing::Topology t = testing::Analyse(mesh);
    EXPECT_TRUE(t.closed_manifold());
    EXPECT_EQ(t.euler, 2);
    const MeshMeasure m = Measure(mesh);
    std::printf("ratio %.1f: %zu vertices, area %.5f (%.4f), volume %.6f (%.4f)\n", ratio,
                mesh.vertices.size(), m.area, m.area / area, m.volume, m.volume / volume);
    EXPECT_NEAR(m.area / area, 1, 0.02);
    EXPECT_NEAR(m.volume / volume, 1, 0.02);
    for (std::size_t v = 0; v < mesh.vertices.size(); v += 17)
      ASSERT_GT(mesh.normals[v].dot(mesh.vertices[v] - c.cast<float>()), 0);
  }
}

TEST(FieldResampleTest, AtHalfTheRestDensityALatticeBallKeepsItsOwnAreaAndVolume) {
  // radius 1 and iso 0.5: the surface where the particles' volume ends, against the sphere of
  // the particles' volume N s^3, at 1, 2 and 4 mesh cells per spacing. (At 0.5 the mesh cell is
  // 2.8 times this narrow kernel's standard deviation: -2.05% in volume, -2.45% for a radius of
  // 0.3; the default kernel, 1.75 times wider, stays within 1% there: the test above.)
  const Vec3d c(0.5, 0.5, 0.5);
  const double s = 1.0 / 48;
  const auto x = testing::LatticeBall(c, 0.25, s);
  const double volume = double(x.size()) * s * s * s;
  const double r = std::cbrt(3 * volume / (4 * M_PI)), area = 4 * M_PI * r * r;
  for (double ratio : {1.0, 2.0, 4.0}) {
    SCOPED_TRACE(ratio);
    MesherOptions opt = ParticleKernel(int(48 * ratio), s);
    opt.radius = 1;
    opt.iso = 0.5;
    SurfaceMesh mesh;
    ASSERT_TRUE(Mesher(Vec3(1, 1, 1), opt).Build(x, &mesh).ok());
    EXPECT_TRUE(testing::Analyse(mesh).closed_manifold());
    const MeshMeasure m = Measure(mesh);
    std::printf("ratio %.1f: area %.4f, volume %.4f of the particles' sphere\n", ratio, m.area / area,
                m.volume / volume);
    EXPECT_NEAR(m.area / area, 1, 0.02);
    EXPECT_NEAR(m.volume / volume, 1, 0.02);
  }
}

TEST(FieldResampleTest, RestingLayerTwoParticlesThickIsOneFlatSheet) {
  // Two layers of a jittered lattice on the floor of the domain, as a fluid at rest.
  const double s = 1.0 / 64;
  const std::vector<Vec3> x = testing::RestingLayer(s, 2);
  for (double ratio : {1.0, 2.0}) {
    SCOPED_TRACE(ratio);
    Mesher mesher(Vec3(1, 1, 1), ParticleKernel(int(64 * ratio), s));
    SurfaceMesh mesh;
    ASSERT_TRUE(mesher.Build(x, &mesh).ok());
    EXPECT_TRUE(testing::Analyse(mesh).closed_manifold());
    EXPECT_EQ(Measure(mesh).components, 1u);
    // The top away from the edges: its height varies by less than half a spacing.
    const auto [lo, hi] = testing::TopHeightRange(mesh, s);
  ASSERT_LT(lo, hi);
    std::printf("ratio %.1f: top between %.5f and %.5f (%.3f spacings)\n", ratio, lo, hi, (hi - lo) / s);
    EXPECT_LT(hi - lo, 0.5 * s);
  }
}

}  // namespace
}  // namespace mpm
