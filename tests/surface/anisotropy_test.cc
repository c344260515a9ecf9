// Anisotropic kernels (anisotropy.h, SurfaceKernel::kAnisotropic): the ellipsoids follow the
// neighbours' spread (a line, a plane, a full lattice), a one-particle-wide jet meshes into one
// closed component where the isotropic kernels lose it, a resting layer two particles thick is
// one flat sheet, and the meshes are identical for any thread count.
#include "surface/anisotropy.h"

#include <omp.h>

#include <cmath>
#include <random>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "surface/mesh_measure.h"
#include "surface/mesher.h"
#include "surface_test_util.h"

namespace mpm {
namespace {

constexpr double kS = 1.0 / 64;  // particle spacing

// Radii of an ellipsoid: R * k / geomean(k), from G's eigenvalues (1 / radius).
Eigen::Vector3d Radii(const Ellipsoid& e) {
  Eigen::Matrix3d g;
  g << e.g[0], e.g[1], e.g[2], e.g[1], e.g[3], e.g[4], e.g[2], e.g[4], e.g[5];
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(g);
  return eig.eigenvalues().cwiseInverse();  // descending radii
}

MesherOptions Anisotropic(int resolution) {
  MesherOptions opt;
  opt.kernel = SurfaceKernel::kAnisotropic;
  opt.resolution = resolution;
  opt.particle_spacing = kS;
  return opt;
}

std::vector<Vec3> Jet() {  // a one-particle-wide jet, bending in y and z
  std::vector<Vec3> x;
  for (int i = 0; i < 40; ++i) {
    const double t = i * kS;
    x.push_back(Vec3(Real(0.2 + t), Real(0.5 + 0.3 * t * t), Real(0.5 + 0.1 * t)));
  }
  return x;
}

TEST(AnisotropyTest, EllipsoidsFollowALineAPlaneAndALattice) {
  std::vector<Vec3> x;
  for (int i = 0; i < 9; ++i) x.push_back(Vec3(Real(0.3 + i * kS), 0.5, 0.5));  // line: 0..8
  for (int i = 0; i < 9; ++i)
    for (int k = 0; k < 9; ++k) x.push_back(Vec3(Real(0.3 + i * kS), 0.2, Real(0.3 + k * kS)));  // plane
  for (int i = 0; i < 9; ++i)
    for (int j = 0; j < 9; ++j)
      for (int k = 0; k < 9; ++k)
        x.push_back(Vec3(Real(0.6 + i * kS), Real(0.6 + j * kS), Real(0.6 + k * kS)));  // lattice
  x.push_back(Vec3(0.1, 0.9, 0.1));  // alone
  const double support = 1.75 * kS;
  AnisotropyEstimator estimator;
  std::vector<Ellipsoid> e;
  estimator.Estimate(x, {}, support, &e);
  ASSERT_EQ(e.size(), x.size());
  const double stretch = AnisotropyEstimator::kMaxStretch, geo = std::cbrt(stretch);
  // Line (particle 4): stretched kMaxStretch along x, the two others equal; same volume.
  const Eigen::Vector3d line = Radii(e[4]);
  EXPECT_NEAR(line(0) / support, stretch / geo, 1e-4);
  EXPECT_NEAR(line(1) / support, 1 / geo, 1e-4);
  EXPECT_NEAR(line(2) / support, 1 / geo, 1e-4);
  EXPECT_NEAR(e[4].reach[0] / support, stretch / geo, 1e-4);
  EXPECT_NEAR(e[4].det * std::pow(support, 3), 1, 1e-4);
  // Plane (its centre, 9 + 4 * 9 + 4): squeezed along y only.
  const Ellipsoid& p = e[9 + 4 * 9 + 4];
  EXPECT_LT(p.reach[1], 0.75 * p.reach[0]);
  EXPECT_NEAR(p.reach[0], p.reach[2], 1e-6 * support);
  EXPECT_NEAR(p.det * std::pow(support, 3), 1, 1e-4);
  // Lattice centre: isotropic.
  const Eigen::Vector3d full = Radii(e[90 + (4 * 9 + 4) * 9 + 4]);
  EXPECT_NEAR(full(0) / support, 1, 1e-3);
  EXPECT_NEAR(full(2) / support, 1, 1e-3);
  // Alone: the isotropic kernel.
  EXPECT_NEAR(e.back().reach[0], support, 1e-6 * support);
  EXPECT_NEAR(e.back().g[0] * support, 1, 1e-6);
}

TEST(AnisotropyTest, AOneParticleWideJetMeshesIntoOneComponent) {
  // Mesh cells of half a spacing or finer: the jet's surface is about one spacing across, which
  // a grid of one-spacing cells aliases into pieces.
  const auto x = Jet();
  for (int ratio : {2, 4}) {
    SCOPED_TRACE(ratio);
    Mesher mesher(Vec3(1, 1, 1), Anisotropic(64 * ratio));
    SurfaceMesh mesh;
    ASSERT_TRUE(mesher.Build(x, &mesh).ok());
    const testing::Topology t = testing::Analyse(mesh);
    EXPECT_TRUE(t.closed_manifold());
    EXPECT_EQ(t.euler, 2);
    const MeshMeasure m = Measure(mesh);
    EXPECT_EQ(m.components, 1u);
    // It spans the jet, end to end.
    float lo = 1, hi = 0;
    for (const auto& v : mesh.vertices) lo = std::min(lo, v.x()), hi = std::max(hi, v.x());
    EXPECT_LT(lo, 0.2f);
    EXPECT_GT(hi, float(0.2 + 39 * kS));
    std::printf("ratio %d: %zu vertices, volume %.3g = %.2f x the particles'\n", ratio,
                mesh.vertices.size(), m.volume, m.volume / (x.size() * kS * kS * kS));
  }
  // The isotropic particle kernel, as wide as it must be to merge a splash, loses the jet.
  MesherOptions iso;
  iso.resolution = 64;
  iso.particle_spacing = kS;
  SurfaceMesh lost;
  ASSERT_TRUE(Mesher(Vec3(1, 1, 1), iso).Build(x, &lost).ok());
  EXPECT_TRUE(lost.triangles.empty());
}

TEST(AnisotropyTest, RestingLayerTwoParticlesThickIsOneFlatSheet) {
  const std::vector<Vec3> x = testing::RestingLayer(kS, 2);
  Mesher mesher(Vec3(1, 1, 1), Anisotropic(128));
  SurfaceMesh mesh;
  ASSERT_TRUE(mesher.Build(x, &mesh).ok());
  EXPECT_TRUE(testing::Analyse(mesh).closed_manifold());
  EXPECT_EQ(Measure(mesh).components, 1u);
  const auto [lo, hi] = testing::TopHeightRange(mesh, kS);
  ASSERT_LT(lo, hi);
  std::printf("top between %.5f and %.5f (%.3f spacings)\n", lo, hi, (hi - lo) / kS);
  EXPECT_LT(hi - lo, 0.5 * kS);
}

TEST(AnisotropyTest, LatticeBallIsClosedAndIdenticalForAnyThreadCount) {
  const Vec3d c(0.5, 0.5, 0.5);
  const auto ball = testing::LatticeBall(c, 0.2, kS);
  std::vector<Vec3> x = ball;
  for (const Vec3& p : Jet()) x.push_back(p);
  const int saved = omp_get_max_threads();
  SurfaceMesh one, two;
  omp_set_num_threads(1);
  ASSERT_TRUE(Mesher(Vec3(1, 1, 1), Anisotropic(96)).Build(x, &one).ok());
  omp_set_num_threads(2);
  ASSERT_TRUE(Mesher(Vec3(1, 1, 1), Anisotropic(96)).Build(x, &two).ok());
  omp_set_num_threads(saved);
  EXPECT_EQ(one.vertices, two.vertices);
  EXPECT_EQ(one.normals, two.normals);
  EXPECT_EQ(one.triangles, two.triangles);
  EXPECT_TRUE(testing::Analyse(one).closed_manifold());
  SurfaceMesh alone;
  ASSERT_TRUE(Mesher(Vec3(1, 1, 1), Anisotropic(96)).Build(ball, &alone).ok());
  const MeshMeasure m = Measure(alone);
  const double particles = ball.size() * kS * kS * kS;
  std::printf("ball: volume %.5f = %.3f x the particles'\n", m.volume, m.volume / particles);
  EXPECT_EQ(m.components, 1u);
}

}  // namespace
}  // namespace mpm
