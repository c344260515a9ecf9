// Mesh distance fields: distances against an analytic sphere, signs inside thin and open
// shapes against the winding number, determinism across thread counts, interrupts, and the
// admission estimate.
#include "geometry/mesh_distance.h"

#include <omp.h>

#include <cmath>
#include <cstring>
#include <random>

#include <gtest/gtest.h>

#include "geometry/mesh_loader.h"
#include "geometry/winding_number.h"
#include "support/counting_interrupt.h"
#include "support/test_meshes.h"

namespace mpm {
namespace {

constexpr int kB = DistanceGrid::kBrick;
const Vec3d kCentre(0.5, 0.5, 0.5);
constexpr double kRadius = 0.1;
constexpr Real kH = Real(1.0 / 256), kBand = Real(3.0 / 128);  // the seed's dx / 2 and 3 dx

Vec3d PointOf(const DistanceGrid& g, int i, int j, int k) {
  return g.origin.cast<double>() + double(g.h) * Vec3d(i, j, k);
}

std::int32_t BrickOf(const DistanceGrid& g, int i, int j, int k) {
  return g.brick_index[(std::size_t(i / kB) * g.bricks.y() + j / kB) * g.bricks.z() + k / kB];
}

// The icosphere of radius kRadius at kCentre without the triangles whose centroid is above
// z = centre + 0.5 R: a bowl with a wide opening.
TriMesh Bowl() {
  TriMesh mesh = testing::Icosphere(kCentre, kRadius, 3);
  std::vector<Eigen::Vector3i> kept;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const double z = (mesh.vertices[t(0)].z() + mesh.vertices[t(1)].z() + mesh.vertices[t(2)].z()) / 3;
    if (z < kCentre.z() + 0.5 * kRadius) kept.push_back(t);
  }
  mesh.triangles = kept;
  return mesh;
}

// Every lattice point of stored bricks and the sign point of every other brick carry the sign
// of w > 1/2 (points where |w - 1/2| < margin skipped: the field's caps use the hierarchy).
void ExpectWindingSigns(const TriMesh& mesh, const DistanceGrid& g, int stride, double margin) {
  const WindingNumber w(mesh);
  const Eigen::Vector3i n = g.points();
  int checked = 0, inside = 0;
  for (int i = 0; i < n.x(); i += 1)
    for (int j = 0; j < n.y(); ++j)
      for (int k = 0; k < n.z(); ++k) {
        const std::int32_t brick = BrickOf(g, i, j, k);
        const bool sign_point = i % kB == kB / 2 && j % kB == kB / 2 && k % kB == kB / 2;
        if (brick < 0 ? !sign_point : (i + j + k) % stride != 0) continue;
        const Real phi = g.At(i, j, k);
        if (phi == 0) continue;
        const double wp = w(PointOf(g, i, j, k));
        if (std::abs(wp - 0.5) < margin) continue;
        ++checked;
        inside += wp > 0.5;
        ASSERT_EQ(phi < 0, wp > 0.5) << "point " << i << " " << j << " " << k << " w " << wp
                                     << " phi " << phi;
      }
  EXPECT_GT(checked, 100);
  EXPECT_GT(inside, 10);
}

TEST(MeshDistanceTest, SphereMatchesTheAnalyticDistance) {
  const TriMesh sphere = testing::Icosphere(kCentre, kRadius, 4);
  DistanceGrid g;
  ASSERT_TRUE(BuildMeshDistance(sphere, kH, kBand, nullptr, &g).ok());
  EXPECT_EQ(g.h, kH);
  EXPECT_EQ(g.band, kBand);
  // The lattice covers the bounds plus at least max(band, one brick) on every side.
  const double pad = std::max<double>(kBand, kB * kH);
  for (int a = 0; a < 3; ++a) {
    EXPECT_LE(g.origin(a), kCentre(a) - kRadius - pad + 1e-6);
    EXPECT_GE(g.origin(a) + kH * (g.points()(a) - 1), kCentre(a) + kRadius + pad - 1e-6);
  }
  // Faceting: level 4 lies within 1.2e-4 m of the sphere (inside it).
  const double tolerance = 0.01 * kRadius + 1.2e-4;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  int tested = 0;
  while (tested < 20000) {
    const Vec3d dir = Vec3d(u(rng), u(rng), u(rng));
    if (dir.norm() < 0.1 || dir.norm() > 1) continue;
    // In the band, away from its edge (where the clamp to band bends the interpolant).
    const double exact = (kBand - 2 * kH) * u(rng);
    const Vec3d p = kCentre + (kRadius + exact) * dir.normalized();
    Vec3 gradient;
    const Real phi = g.Sample(p.cast<Real>(), &gradient);
    ASSERT_NEAR(phi, exact, tolerance) << p.transpose();
    ASSERT_GT(gradient.cast<double>().normalized().dot(dir.normalized()), 0.99) << p.transpose();
    ++tested;
  }
  // Far from the surface: sign-only bricks inside and outside, and -band / +band there.
  Vec3 gradient;
  EXPECT_EQ(g.Sample(kCentre.cast<Real>(), &gradient), -kBand);
  EXPECT_EQ(gradient, Vec3::Zero());
  EXPECT_EQ(g.brick_index.front(), DistanceGrid::kOutside);
  EXPECT_EQ(g.brick_index.back(), DistanceGrid::kOutside);
  const Eigen::Vector3i c = ((kCentre - g.origin.cast<double>()) / kH).cast<int>();
  EXPECT_EQ(BrickOf(g, c.x(), c.y(), c.z()), DistanceGrid::kInside);
  EXPECT_EQ(g.Sample(Vec3(0.5, 0.5, 0.5 + 0.1 + 0.05), &gradient), kBand);
  // Stored bricks are exactly those with a point nearer than band.
  const Eigen::Vector3i n = g.points();
  std::vector<char> near(g.brick_index.size());
  for (int i = 0; i < n.x(); ++i)
    for (int j = 0; j < n.y(); ++j)
      for (int k = 0; k < n.z(); ++k)
        if (std::abs(g.At(i, j, k)) < kBand)
          near[(std::size_t(i / kB) * g.bricks.y() + j / kB) * g.bricks.z() + k / kB] = 1;
  for (std::size_t b = 0; b < near.size(); ++b) EXPECT_EQ(near[b] != 0, g.brick_index[b] >= 0) << b;
  EXPECT_EQ(g.values.size(), g.values.capacity());
}

TEST(MeshDistanceTest, ThinClosedBoxIsNegativeInside) {
  // One h thick; band 8.5 h puts the lattice planes half a spacing off the faces, so one
  // layer of points lies inside, h / 2 from both faces.
  const Real band = Real(8.5) * kH;
  const TriMesh box = testing::Box(Vec3d(0.4, 0.4, 0.5), Vec3d(0.6, 0.6, 0.5 + kH));
  DistanceGrid g;
  ASSERT_TRUE(BuildMeshDistance(box, kH, band, nullptr, &g).ok());
  const Eigen::Vector3i n = g.points();
  int inside = 0;
  for (int i = 0; i < n.x(); ++i)
    for (int j = 0; j < n.y(); ++j)
      for (int k = 0; k < n.z(); ++k) {
        const Vec3d p = PointOf(g, i, j, k);
        if (p.x() > 0.41 && p.x() < 0.59 && p.y() > 0.41 && p.y() < 0.59 && p.z() > 0.5 &&
            p.z() < 0.5 + kH) {
          ++inside;
          EXPECT_NEAR(g.At(i, j, k), -kH / 2, 1e-6) << p.transpose();
        }
      }
  EXPECT_GT(inside, 1000);
  Vec3 gradient;
  EXPECT_LT(g.Sample(Vec3(0.5f, 0.5f, 0.5f + kH / 2), &gradient), 0);
  EXPECT_GT(g.Sample(Vec3(0.5f, 0.5f, 0.5f + 2 * kH), &gradient), 0);
}

TEST(MeshDistanceTest, OpenBowlIsInsideWhereTheWindingNumberSays) {
  const TriMesh bowl = Bowl();
  DistanceGrid g;
  ASSERT_TRUE(BuildMeshDistance(bowl, kH, kBand, nullptr, &g).ok());
  ExpectWindingSigns(bowl, g, 3, 0.02);
}

TEST(MeshDistanceTest, BunnyIsInsideWhereTheWindingNumberSays) {
  const std::string dir = testing::SeedMeshDir();
  if (dir.empty()) GTEST_SKIP() << "seed meshes not found (set MPM_MESH_DIR to the folder with bunny.obj)";
  TriMesh bunny;
  ASSERT_TRUE(LoadMeshFile(dir + "/bunny.obj", {}, &bunny, nullptr).ok());
  for (Vec3d& v : bunny.vertices) v = 1.5 * v + Vec3d(0.5, 0.2, 0.5);  // as scenes/seed.json
  ASSERT_FALSE(CheckMesh(bunny).closed());
  DistanceGrid g;
  ASSERT_TRUE(BuildMeshDistance(bunny, Real(1.0 / 128), kBand, nullptr, &g).ok());
  ExpectWindingSigns(bunny, g, 7, 0.05);
  const MeshCheck check = CheckMesh(bunny);
  EXPECT_GE(EstimateMeshDistanceBytes(check.bounds, check.area, Real(1.0 / 128), kBand), g.bytes());
  EXPECT_GE(EstimateMeshDistanceBytes(check.bounds, check.area, kH, kBand), g.bytes());
}

TEST(MeshDistanceTest, SameBitsOnOneAndTwoThreads) {
  std::vector<TriMesh> meshes = {Bowl(), testing::Icosphere(kCentre, kRadius, 3)};
  if (const std::string dir = testing::SeedMeshDir(); !dir.empty()) {
    TriMesh bunny;
    ASSERT_TRUE(LoadMeshFile(dir + "/bunny.obj", {}, &bunny, nullptr).ok());
    meshes.push_back(bunny);
  }
  const int threads = omp_get_max_threads();
  for (const TriMesh& mesh : meshes) {
    DistanceGrid one, two;
    omp_set_num_threads(1);
    ASSERT_TRUE(BuildMeshDistance(mesh, kH, kBand, nullptr, &one).ok());
    omp_set_num_threads(2);
    ASSERT_TRUE(BuildMeshDistance(mesh, kH, kBand, nullptr, &two).ok());
    EXPECT_EQ(one.brick_index, two.brick_index);
    ASSERT_EQ(one.values.size(), two.values.size());
    EXPECT_EQ(std::memcmp(one.values.data(), two.values.data(), one.values.size() * sizeof(float)), 0);
    EXPECT_EQ(one.origin, two.origin);
    EXPECT_EQ(one.bricks, two.bricks);
  }
  omp_set_num_threads(threads);
}

TEST(MeshDistanceTest, CancelledBetweenSlabs) {
  const TriMesh sphere = testing::Icosphere(kCentre, kRadius, 3);
  for (int stop_at : {1, 2, 3}) {
    test::CountingInterrupt interrupt(stop_at);
    DistanceGrid g;
    const Status st = BuildMeshDistance(sphere, kH, kBand, interrupt.Fn(), &g);
    EXPECT_EQ(st.code(), StatusCode::kCancelled) << stop_at;
    EXPECT_TRUE(g.empty());
    EXPECT_EQ(interrupt.calls, stop_at);
  }
  test::CountingInterrupt never;
  DistanceGrid g;
  ASSERT_TRUE(BuildMeshDistance(sphere, kH, kBand, never.Fn(), &g).ok());
  // 381 stored bricks of 729 in slabs of kMeshDistanceSlabBricks: the checks depend on the
  // arguments only.
  EXPECT_GT(never.calls, 3);
}

TEST(MeshDistanceTest, EstimateCoversTheSphere) {
  for (int levels : {3, 5}) {
    const TriMesh sphere = testing::Icosphere(kCentre, kRadius, levels);
    const MeshCheck check = CheckMesh(sphere);
    for (Real h : {kH, 2 * kH}) {
      DistanceGrid g;
      ASSERT_TRUE(BuildMeshDistance(sphere, h, kBand, nullptr, &g).ok());
      EXPECT_GE(EstimateMeshDistanceBytes(check.bounds, check.area, h, kBand), g.bytes());
      EXPECT_EQ(g.brick_index.size(), g.brick_index.capacity());
    }
  }
  EXPECT_EQ(EstimateMeshDistanceBytes(Eigen::AlignedBox3d(), 1, kH, kBand), 0u);
}

TEST(MeshDistanceTest, RefusesBadArguments) {
  const TriMesh box = testing::Box();
  DistanceGrid g;
  EXPECT_EQ(BuildMeshDistance(box, 0, kBand, nullptr, &g).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(BuildMeshDistance(box, kH, kH / 2, nullptr, &g).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(BuildMeshDistance(box, NAN, kBand, nullptr, &g).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(BuildMeshDistance(TriMesh(), kH, kBand, nullptr, &g).code(), StatusCode::kInvalidArgument);
  TriMesh bad = box;
  bad.vertices[0].x() = INFINITY;
  EXPECT_EQ(BuildMeshDistance(bad, kH, kBand, nullptr, &g).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(BuildMeshDistance(box, Real(1e-7), Real(1e-6), nullptr, &g).code(),
            StatusCode::kResourceExhausted);
  EXPECT_TRUE(g.empty());
}

}  // namespace
}  // namespace mpm

namespace mpm {
namespace {

// The block test contact uses (AllOutside) never answers "outside" where the field is <= 0.
TEST(MeshDistanceTest, QuickOutsideTestsNeverMissTheSolid) {
  const TriMesh bowl = Bowl();  // open and thin-walled: the hard case
  DistanceGrid g;
  ASSERT_TRUE(BuildMeshDistance(bowl, kH, kBand, nullptr, &g).ok());
  std::mt19937 rng(5);
  const Vec3 lo = g.origin - Vec3::Constant(4 * kH);
  const Vec3 size = g.points().cast<Real>() * g.h + Vec3::Constant(8 * kH);
  std::uniform_real_distribution<Real> unit(0, 1);
  int boxes_clear = 0;
  Vec3 grad;
  for (int trial = 0; trial < 20000; ++trial) {
    const Vec3 p = lo + Vec3(unit(rng), unit(rng), unit(rng)).cwiseProduct(size);
    const Eigen::AlignedBox<Real, 3> box(p, p + Vec3::Constant(3 * kH));
    if (g.AllOutside(box)) {
      ++boxes_clear;
      for (int c = 0; c < 8; ++c)
        ASSERT_GT(g.Sample(box.corner(Eigen::AlignedBox<Real, 3>::CornerType(c)), &grad), 0);
      ASSERT_GT(g.Sample(box.center(), &grad), 0);
    }
  }
  EXPECT_GT(boxes_clear, 1000);
}

}  // namespace
}  // namespace mpm
