// Taubin smoothing keeps a meshed ball closed and its volume, and makes it smoother.
#include "surface/taubin.h"

#include <cmath>

#include <gtest/gtest.h>

#include "surface/mesher.h"
#include "surface_test_util.h"

namespace mpm {
namespace {

// Standard deviation of the vertices' distance to c, relative to its mean.
double RadialRoughness(const SurfaceMesh& m, const Eigen::Vector3f& c) {
  double sum = 0, sum2 = 0;
  for (const auto& v : m.vertices) {
    const double r = (v - c).norm();
    sum += r;
    sum2 += r * r;
  }
  const double n = double(m.vertices.size()), mean = sum / n;
  return std::sqrt(std::max(0.0, sum2 / n - mean * mean)) / mean;
}

TEST(TaubinTest, KeepsABallClosedAndItsVolumeAndReducesRoughness) {
  const Eigen::Vector3f c(0.5f, 0.5f, 0.5f);
  const auto x = testing::LatticeBall(Vec3d(0.5, 0.5, 0.5), 0.2, 1.0 / 64);
  MesherOptions opt;
  opt.kernel = SurfaceKernel::kSeed;  // a bumpy mesh to smooth (the particle kernel's is smooth)
  opt.resolution = 64;
  SurfaceMesh raw, smooth;
  Mesher(Vec3(1, 1, 1), opt).Build(x, &raw);
  opt.smoothing_iterations = 10;
  Mesher(Vec3(1, 1, 1), opt).Build(x, &smooth);
  ASSERT_EQ(raw.triangles, smooth.triangles);  // connectivity unchanged
  const testing::Topology a = testing::Analyse(raw), b = testing::Analyse(smooth);
  EXPECT_TRUE(b.closed_manifold());
  EXPECT_EQ(b.euler, 2);
  EXPECT_NEAR(b.check.signed_volume / a.check.signed_volume, 1, 0.03);
  EXPECT_LT(RadialRoughness(smooth, c), 0.7 * RadialRoughness(raw, c));
  EXPECT_LT(b.check.area, a.check.area);  // the bumps are gone
  for (std::size_t v = 0; v < smooth.vertices.size(); ++v) {
    ASSERT_NEAR(smooth.normals[v].norm(), 1.0f, 1e-5f);
    ASSERT_GT(smooth.normals[v].dot(smooth.vertices[v] - c), 0);
  }
}

TEST(TaubinTest, ZeroIterationsLeaveTheMeshAndAreaWeightedNormals) {
  // A square pyramid without its base: apex normal is the area-weighted mean of its faces.
  SurfaceMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5f, 0.5f, 1}};
  m.triangles = {{0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}};
  const SurfaceMesh before = m;
  TaubinSmoother s;
  s.Smooth(0, 0.5f, -0.53f, &m);
  EXPECT_EQ(m.vertices, before.vertices);
  s.ComputeNormals(&m);
  ASSERT_EQ(m.normals.size(), 5u);
  EXPECT_NEAR((m.normals[4] - Eigen::Vector3f(0, 0, 1)).norm(), 0, 1e-6);
  // Vertex 0 touches the faces with normals (0, -1, 0.5) and (-1, 0, 0.5) (same area).
  EXPECT_NEAR((m.normals[0] - Eigen::Vector3f(-1, -1, 1).normalized()).norm(), 0, 1e-6);
}

}  // namespace
}  // namespace mpm
