// The mesher end to end: a ball of particles against the exact iso-surface of its continuous
// density, groups, particles on and beyond the domain's faces, determinism across threads,
// interrupts.
#include "surface/mesher.h"

#include <omp.h>

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "support/counting_interrupt.h"
#include "surface_test_util.h"

namespace mpm {
namespace {

struct Sphere {
  double area = 0, volume = 0, mean_radius = 0;
};

// The sphere the exact density of a lattice ball crosses iso on: radii along 200 directions by
// bisection of the continuous density, area 4 pi <r^2>, volume 4/3 pi <r^3>.
Sphere IsoSphere(const Vec3d& c, double radius, double spacing, double h, double iso) {
  Sphere s;
  const auto dirs = testing::SphereDirections(200);
  for (const Vec3d& d : dirs) {
    const double r = testing::IsoRadius(c, radius, spacing, h, iso, d);
    s.area += 4 * M_PI * r * r / dirs.size();
    s.volume += 4 * M_PI / 3 * r * r * r / dirs.size();
    s.mean_radius += r / dirs.size();
  }
  return s;
}

void ExpectBallMesh(const SurfaceMesh& m, const Vec3d& c, const Sphere& s, double tolerance) {
  const testing::Topology t = testing::Analyse(m);
  EXPECT_TRUE(t.closed_manifold());
  EXPECT_EQ(t.check.boundary_edges, 0u);
  EXPECT_EQ(t.check.non_manifold_edges, 0u);
  EXPECT_EQ(t.misoriented, 0u);
  EXPECT_EQ(t.euler, 2);
  EXPECT_EQ(t.duplicates, 0u);
  EXPECT_NEAR(t.check.area / s.area, 1, tolerance);
  EXPECT_NEAR(t.check.signed_volume / s.volume, 1, tolerance);
  ASSERT_EQ(m.normals.size(), m.vertices.size());
  for (std::size_t v = 0; v < m.vertices.size(); ++v)
    ASSERT_GT(m.normals[v].dot(m.vertices[v] - c.cast<float>()), 0) << "vertex " << v;
}

TEST(MesherTest, SeedKernelBallIsAClosedSphereAtTheIsoRadius) {
  // Spacing h (rho about 1 inside, as in the benchmark's ball) and h / 2 (rho about 8).
  const Vec3d c(0.5, 0.5, 0.5);
  for (double spacing_cells : {1.0, 0.5}) {
    MesherOptions opt;
    opt.kernel = SurfaceKernel::kSeed;
    opt.resolution = 64;
    Mesher mesher(Vec3(1, 1, 1), opt);
    const double h = mesher.cell_size(), spacing = spacing_cells * h;
    const auto x = testing::LatticeBall(c, 0.2, spacing);
    SurfaceMesh mesh;
    mesher.Build(x, &mesh);
    const Sphere s = IsoSphere(c, 0.2, spacing, h, opt.iso_level);
    SCOPED_TRACE(spacing_cells);
    EXPECT_GT(s.mean_radius, 0.2);
    ExpectBallMesh(mesh, c, s, 0.02);
  }
}

TEST(MesherTest, TwoBallsInTwoGroupsGiveTwoClosedMeshes) {
  MesherOptions opt;
  opt.kernel = SurfaceKernel::kSeed;  // the exact iso-sphere below is the seed kernel's
  opt.resolution = 64;
  Mesher mesher(Vec3(1, 0.5, 0.5), opt);
  const Vec3d ca(0.25, 0.25, 0.25), cb(0.7, 0.25, 0.25);
  const auto a = testing::LatticeBall(ca, 0.12, 1.0 / 64), b = testing::LatticeBall(cb, 0.15, 1.0 / 64);
  // Interleave the two balls; group 2 stays empty and id 7 is ignored.
  std::vector<Vec3> x;
  std::vector<std::uint16_t> g;
  for (std::size_t i = 0; i < std::max(a.size(), b.size()); ++i) {
    if (i < a.size()) x.push_back(a[i]), g.push_back(0);
    if (i < b.size()) x.push_back(b[i]), g.push_back(1);
    if (i % 100 == 0) x.push_back(Vec3(0.5, 0.4, 0.4)), g.push_back(7);
  }
  std::vector<SurfaceMesh> meshes(5);  // shrinks to the group count
  mesher.BuildGroups(x, g, 3, &meshes);
  ASSERT_EQ(meshes.size(), 3u);
  EXPECT_TRUE(meshes[2].vertices.empty() && meshes[2].triangles.empty());
  const double h = mesher.cell_size();
  ExpectBallMesh(meshes[0], ca, IsoSphere(ca, 0.12, h, h, opt.iso_level), 0.02);
  ExpectBallMesh(meshes[1], cb, IsoSphere(cb, 0.15, h, h, opt.iso_level), 0.02);
  // Each group's mesh is the mesh of that group alone.
  SurfaceMesh alone;
  mesher.Build(b, &alone);
  EXPECT_EQ(alone.vertices, meshes[1].vertices);
  EXPECT_EQ(alone.triangles, meshes[1].triangles);
}

TEST(MesherTest, ParticlesOnAndBeyondTheDomainFacesAreClampedAndStillClosed) {
 for (SurfaceKernel kernel : {SurfaceKernel::kSeed, SurfaceKernel::kParticles}) {
  SCOPED_TRACE(int(kernel));
  MesherOptions opt;
  opt.kernel = kernel;
  opt.resolution = 32;
  const Vec3 extent(1, 0.5, 0.75);
  Mesher mesher(extent, opt);
  const Real nan = std::numeric_limits<Real>::quiet_NaN();
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-0.2, 1.2);
  std::vector<Vec3> x = {Vec3(0, 0, 0), Vec3(1, 0.5, 0.75), Vec3(-1, -1, -1), Vec3(9, 9, 9),
                         Vec3(nan, 0, 0), Vec3(0.5, nan, 0.1)};
  for (int i = 0; i < 5000; ++i)
    x.push_back(Vec3(Real(u(rng)), Real(u(rng) * 0.5), Real(u(rng) * 0.75)));
  // A slab of lattice particles lying on the floor y = 0.
  for (int i = 0; i < 64; ++i)
    for (int k = 0; k < 48; ++k) x.push_back(Vec3(Real(i) / 64, 0, Real(k) / 64));
  SurfaceMesh mesh;
  mesher.Build(x, &mesh);
  const testing::Topology t = testing::Analyse(mesh);
  ASSERT_GT(mesh.triangles.size(), 1000u);
  EXPECT_TRUE(t.closed_manifold());
  EXPECT_EQ(t.euler % 2, 0);
  // The seed's kernel reaches 1.5 h beyond a particle, the particle kernel 3.5 a.
  const float h = static_cast<float>(mesher.cell_size());
  const float reach = kernel == SurfaceKernel::kSeed ? 2 * h : 3.5f * float(opt.radius) * h;
  for (const auto& v : mesh.vertices) {
    ASSERT_TRUE(v.allFinite());
    for (int a = 0; a < 3; ++a) {
      EXPECT_GE(v(a), -reach);
      EXPECT_LE(v(a), float(extent(a)) + reach);
    }
  }
 }
}

TEST(MesherTest, NoParticlesGiveAnEmptyMesh) {
  Mesher mesher(Vec3(1, 1, 1), MesherOptions());
  SurfaceMesh mesh;
  mesher.Build(testing::LatticeBall(Vec3d(0.5, 0.5, 0.5), 0.05, 1.0 / 176), &mesh);
  ASSERT_GT(mesh.triangles.size(), 0u);
  mesher.Build({}, &mesh);  // reused: the previous mesh must go
  EXPECT_TRUE(mesh.vertices.empty() && mesh.normals.empty() && mesh.triangles.empty());
  std::vector<SurfaceMesh> meshes;
  mesher.BuildGroups({}, {}, 2, &meshes);
  ASSERT_EQ(meshes.size(), 2u);
  EXPECT_TRUE(meshes[0].triangles.empty() && meshes[1].triangles.empty());
}

TEST(MesherTest, IdenticalForAnyThreadCount) {
  MesherOptions opt;
  opt.resolution = 96;
  opt.group_spacing = {0.0186, 0.0234, 0.0234};  // the clouds' mean spacing: phi about 1
  opt.smoothing_iterations = 3;
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(0.1, 0.9);
  std::vector<Vec3> x(80000);  // every group above the one-thread thresholds
  std::vector<std::uint16_t> g(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    x[i] = Vec3(Real(u(rng)), Real(u(rng)), Real(u(rng)));
    g[i] = static_cast<std::uint16_t>(x[i](0) < 0.5 ? 0 : i % 2 + 1);
  }
  const int saved = omp_get_max_threads();
  std::vector<SurfaceMesh> one, two;
  Mesher m1(Vec3(1, 1, 1), opt), m2(Vec3(1, 1, 1), opt);
  omp_set_num_threads(1);
  m1.BuildGroups(x, g, 3, &one);
  omp_set_num_threads(2);
  m2.BuildGroups(x, g, 3, &two);
  omp_set_num_threads(saved);
  ASSERT_EQ(one.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    ASSERT_GT(one[i].triangles.size(), 1000u);
    EXPECT_EQ(one[i].vertices, two[i].vertices);
    EXPECT_EQ(one[i].normals, two[i].normals);
    EXPECT_EQ(one[i].triangles, two[i].triangles);
  }
}

void ExpectSameMeshes(const std::vector<SurfaceMesh>& a, const std::vector<SurfaceMesh>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].vertices, b[i].vertices) << "mesh " << i;
    EXPECT_EQ(a[i].normals, b[i].normals) << "mesh " << i;
    EXPECT_EQ(a[i].triangles, b[i].triangles) << "mesh " << i;
  }
}

TEST(MesherTest, InterruptAtItsKthCheckStopsThereWithNoMeshes) {
  MesherOptions opt;
  opt.resolution = 256;
  opt.smoothing_iterations = 2;
  // A ball in two halves (two groups), each of more than kInterruptSlabBlocks blocks.
  const auto x = testing::LatticeBall(Vec3d(0.5, 0.5, 0.5), 0.15, 1.0 / 256);
  std::vector<std::uint16_t> g(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) g[i] = x[i](0) < 0.5 ? 0 : 1;
  Mesher mesher(Vec3(1, 1, 1), opt);
  std::vector<SurfaceMesh> plain, checked;
  ASSERT_TRUE(mesher.BuildGroups(x, g, 2, &plain).ok());
  ASSERT_GT(plain[0].triangles.size(), 1000u);

  // An interrupt that never answers true changes nothing.
  test::CountingInterrupt never;
  ASSERT_TRUE(mesher.BuildGroups(x, g, 2, &checked, never.Fn()).ok());
  ExpectSameMeshes(plain, checked);
  // Per group at least one check before it, one per slab of each of the 4 block passes and one
  // per smoothing iteration; some pass has several slabs.
  EXPECT_GT(never.calls, 2 * (1 + 4 + opt.smoothing_iterations));
  // The same checks on any thread count.
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  test::CountingInterrupt one_thread;
  ASSERT_TRUE(mesher.BuildGroups(x, g, 2, &checked, one_thread.Fn()).ok());
  omp_set_num_threads(saved);
  EXPECT_EQ(one_thread.calls, never.calls);

  for (int k = 1; k <= never.calls; ++k) {
    test::CountingInterrupt at(k);
    std::vector<SurfaceMesh> meshes = plain;  // must come back empty
    const Status s = mesher.BuildGroups(x, g, 2, &meshes, at.Fn());
    EXPECT_EQ(s.code(), StatusCode::kCancelled) << "check " << k;
    EXPECT_EQ(at.calls, k);
    EXPECT_TRUE(meshes.empty()) << "check " << k;
  }
  SurfaceMesh one = plain[0];
  test::CountingInterrupt first(1);
  EXPECT_EQ(mesher.Build(x, &one, first.Fn()).code(), StatusCode::kCancelled);
  EXPECT_EQ(first.calls, 1);
  EXPECT_TRUE(one.vertices.empty() && one.normals.empty() && one.triangles.empty());

  // Interrupted builds leave nothing behind in the mesher's buffers.
  std::vector<SurfaceMesh> again;
  ASSERT_TRUE(mesher.BuildGroups(x, g, 2, &again).ok());
  ExpectSameMeshes(plain, again);
}

}  // namespace
}  // namespace mpm
