// Particle sampling: exact lattice counts, volumes against analytic ones, determinism, open
// meshes filled through the winding number, blue-noise surface points, and interrupts between slabs.
#include "geometry/sampling.h"

#include <chrono>
#include <cmath>
#include <fstream>
#include <numbers>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <omp.h>

#include "geometry/mesh_loader.h"
#include "support/counting_interrupt.h"
#include "support/test_meshes.h"

namespace mpm {
namespace {

using ::testing::HasSubstr;

constexpr double kPi = std::numbers::pi;

double Volume(std::size_t count, double spacing) {
  return double(count) * spacing * spacing * spacing;
}

// --- lattice ---

TEST(SampleLatticeTest, BoxFillCountIsExact) {
  const Eigen::AlignedBox3d box(Vec3d(0.2, -1, 3), Vec3d(1.2, -0.5, 3.25));
  std::vector<Vec3d> points;
  SampleLattice(box, 0.05, 0, 1, InsideBox(box), &points);
  EXPECT_EQ(points.size(), 20u * 10u * 5u);
  // Cell centres, x slowest and z fastest.
  EXPECT_TRUE(points[0].isApprox(Vec3d(0.225, -0.975, 3.025)));
  EXPECT_TRUE(points[1].isApprox(Vec3d(0.225, -0.975, 3.075)));
  EXPECT_TRUE(points.back().isApprox(Vec3d(1.175, -0.525, 3.225)));
}

TEST(SampleLatticeTest, SphereAndCylinderVolumesWithinTwoPercent) {
  const double h = 0.01, r = 0.3;
  const Vec3d c(0.5, 0.5, 0.5);
  std::vector<Vec3d> points;
  SampleLattice(Eigen::AlignedBox3d(c.array() - r, c.array() + r), h, 0, 1, InsideSphere(c, r),
                &points);
  EXPECT_NEAR(Volume(points.size(), h), 4.0 / 3.0 * kPi * r * r * r,
              0.02 * 4.0 / 3.0 * kPi * r * r * r);

  // A tilted cylinder of radius 0.2 and height 0.5 in a box that holds it.
  const Vec3d base(0, 0, 0), axis = Vec3d(1, 1, 0).normalized();
  SampleLattice(Eigen::AlignedBox3d(Vec3d(-0.5, -0.5, -0.5), Vec3d(1, 1, 0.5)), h, 0, 1,
                InsideCylinder(base, Vec3d(1, 1, 0), 0.2, 0.5), &points);
  const double cylinder = kPi * 0.2 * 0.2 * 0.5;
  EXPECT_NEAR(Volume(points.size(), h), cylinder, 0.02 * cylinder);
  for (const Vec3d& p : points) {
    const double t = p.dot(axis);
    ASSERT_TRUE(t >= 0 && t <= 0.5 && (p - t * axis).norm() <= 0.2);
  }
}

TEST(SampleLatticeTest, JitterStaysInTheCellAndFollowsTheSeed) {
  const Eigen::AlignedBox3d box(Vec3d::Zero(), Vec3d(1, 0.5, 0.25));
  const double h = 0.05, jitter = 0.9;
  std::vector<Vec3d> a, b, c;
  SampleLattice(box, h, jitter, 42, InsideBox(box), &a);
  SampleLattice(box, h, jitter, 42, InsideBox(box), &b);
  SampleLattice(box, h, jitter, 43, InsideBox(box), &c);
  ASSERT_EQ(a.size(), 1000u);  // jitter < 1 keeps every point in its own cell, so in the box
  EXPECT_EQ(a, b);
  ASSERT_EQ(c.size(), a.size());
  EXPECT_NE(a, c);
  double largest = 0;
  std::size_t p = 0;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 10; ++j)
      for (int k = 0; k < 5; ++k, ++p) {
        const Vec3d centre = h * Vec3d(i + 0.5, j + 0.5, k + 0.5);
        const double offset = (a[p] - centre).cwiseAbs().maxCoeff();
        EXPECT_LE(offset, jitter * h / 2 + 1e-12);
        largest = std::max(largest, offset);
      }
  EXPECT_GT(largest, 0.8 * jitter * h / 2);  // the jitter does reach its bound
}

TEST(SampleLatticeTest, SameResultOnAnyThreadCount) {
  const Vec3d c(0, 0, 0);
  std::vector<Vec3d> one, many;
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  SampleLattice(Eigen::AlignedBox3d(Vec3d::Constant(-1), Vec3d::Constant(1)), 0.04, 0.5, 9,
                InsideSphere(c, 1), &one);
  omp_set_num_threads(std::max(2, threads));
  SampleLattice(Eigen::AlignedBox3d(Vec3d::Constant(-1), Vec3d::Constant(1)), 0.04, 0.5, 9,
                InsideSphere(c, 1), &many);
  omp_set_num_threads(threads);
  EXPECT_EQ(one, many);
}

// --- mesh volume ---

TEST(SampleMeshVolumeTest, CubeFillIsTheLattice) {
  std::vector<Vec3d> points;
  std::vector<std::string> warnings;
  ASSERT_TRUE(SampleMeshVolume(testing::Box(), 0.05, 0, 1, &points, &warnings).ok());
  EXPECT_EQ(points.size(), 8000u);
  EXPECT_TRUE(warnings.empty());
}

TEST(SampleMeshVolumeTest, IcosphereVolumeWithinTwoPercent) {
  const double r = 0.3, h = 0.01;
  const TriMesh sphere = testing::Icosphere(Vec3d(0.5, 0.5, 0.5), r, 4);
  std::vector<Vec3d> points;
  ASSERT_TRUE(SampleMeshVolume(sphere, h, 0.5, 3, &points, nullptr).ok());
  const double analytic = 4.0 / 3.0 * kPi * r * r * r;
  EXPECT_NEAR(Volume(points.size(), h), analytic, 0.02 * analytic);
  EXPECT_NEAR(Volume(points.size(), h), CheckMesh(sphere).signed_volume, 0.01 * analytic);
  for (const Vec3d& p : points) ASSERT_LE((p - Vec3d(0.5, 0.5, 0.5)).norm(), r + h);
}

// An open box (the +z face removed) fills its interior: w = 1 - Omega_top / (4 pi) > 1/2 below
// the missing face and Omega_top / (4 pi) < 1/2 above it, so with the hierarchy's error (at
// most 7e-3, winding_number.h) the fill may differ from the closed box's 8,000 lattice points
// only next to the missing face. Tolerance: 1% of the points (80, a fifth of the top layer).
TEST(SampleMeshVolumeTest, OpenBoxFillsItsInterior) {
  TriMesh box = testing::Box();
  box.triangles.resize(10);  // no +z face: 4 of 18 edges are boundary edges
  std::vector<Vec3d> points;
  std::vector<std::string> warnings;
  const Status s = SampleMeshVolume(box, 0.05, 0, 1, &points, &warnings);
  ASSERT_TRUE(s.ok()) << s.ToString();
  std::printf("open unit box at spacing 0.05: %zu points (closed: 8000)\n", points.size());
  EXPECT_NEAR(double(points.size()), 8000, 80);
  for (const Vec3d& p : points)
    ASSERT_TRUE((p.array() > 0).all() && (p.array() < 1).all()) << p.transpose();
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0], "open mesh (4 boundary edges): filled where its winding number exceeds 1/2");
}

// A small hole changes the fill of a sphere by less than 0.5% of the closed sphere's points.
TEST(SampleMeshVolumeTest, SmallHoleFillsLikeTheClosedMesh) {
  const TriMesh closed = testing::Icosphere(Vec3d::Zero(), 1, 4);
  TriMesh holed = closed;
  holed.triangles.erase(holed.triangles.begin() + 100, holed.triangles.begin() + 104);
  std::vector<Vec3d> closed_points, holed_points;
  std::vector<std::string> warnings;
  ASSERT_TRUE(SampleMeshVolume(closed, 0.05, 0.5, 2, &closed_points, nullptr).ok());
  ASSERT_TRUE(SampleMeshVolume(holed, 0.05, 0.5, 2, &holed_points, &warnings).ok());
  EXPECT_NEAR(double(holed_points.size()), double(closed_points.size()),
              0.005 * double(closed_points.size()));
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_THAT(warnings[0], HasSubstr("open mesh ("));
}

// spider.obj of Debian's assimp-testmodels has open boundaries (it was refused before): it
// fills, with the open-mesh warning, once scaled into a unit box.
TEST(SampleMeshVolumeTest, SpiderFillsWithAWarning) {
  const std::string path = "/usr/share/assimp/models/OBJ/spider.obj";
  if (!std::ifstream(path).good())
    GTEST_SKIP() << path << " not found (Debian package assimp-testmodels)";
  TriMesh spider;
  ASSERT_TRUE(LoadMeshFile(path, {}, &spider, nullptr).ok());
  Eigen::AlignedBox3d box;
  for (const Vec3d& v : spider.vertices) box.extend(v);
  const double scale = 1 / box.sizes().maxCoeff();
  for (Vec3d& v : spider.vertices) v = (v - box.min()) * scale;
  std::vector<Vec3d> points;
  std::vector<std::string> warnings;
  const Status s = SampleMeshVolume(spider, 1.0 / 128, 0, 1, &points, &warnings);
  ASSERT_TRUE(s.ok()) << s.ToString();
  std::printf("spider.obj in a unit box at spacing 1/128: %zu points\n", points.size());
  EXPECT_GT(points.size(), 1000u);
  ASSERT_FALSE(warnings.empty());
  EXPECT_THAT(warnings[0], ::testing::MatchesRegex(
                               "open mesh \\([0-9]+ boundary edges\\): filled where its winding "
                               "number exceeds 1/2"));
}

TEST(SampleMeshVolumeTest, SmallHolesAreFilledWithAWarning) {
  TriMesh sphere = testing::Icosphere(Vec3d::Zero(), 1, 4);
  sphere.triangles.erase(sphere.triangles.begin() + 100);  // 3 boundary edges of 7,680
  std::vector<Vec3d> points;
  std::vector<std::string> warnings;
  ASSERT_TRUE(SampleMeshVolume(sphere, 0.05, 0, 1, &points, &warnings).ok());
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_THAT(warnings[0], HasSubstr("3 boundary edges"));
  EXPECT_NEAR(Volume(points.size(), 0.05), 4.0 / 3.0 * kPi, 0.02 * 4.0 / 3.0 * kPi);
}

TEST(SampleMeshVolumeTest, InsideOutMeshFillsWithAWarning) {
  TriMesh cube = testing::Box();
  for (Eigen::Vector3i& t : cube.triangles) std::swap(t(1), t(2));
  std::vector<Vec3d> points;
  std::vector<std::string> warnings;
  ASSERT_TRUE(SampleMeshVolume(cube, 0.1, 0, 1, &points, &warnings).ok());
  EXPECT_EQ(points.size(), 1000u);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_THAT(warnings[0], HasSubstr("inside-out"));
}

TEST(SampleMeshVolumeTest, Errors) {
  std::vector<Vec3d> points;
  // Numbers as base/message_text.h's FormatNumber writes them ("0", "1.5"; not "0.000000").
  const Status no_spacing = SampleMeshVolume(testing::Box(), 0, 0, 1, &points, nullptr);
  EXPECT_EQ(no_spacing.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(no_spacing.message(), "spacing must be > 0, got 0");
  const Status jitter = SampleMeshVolume(testing::Box(), 0.1, 1.5, 1, &points, nullptr);
  EXPECT_EQ(jitter.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(jitter.message(), "jitter must be in [0, 1), got 1.5");
  EXPECT_EQ(SampleMeshVolume(TriMesh(), 0.1, 0, 1, &points, nullptr).code(),
            StatusCode::kInvalidArgument);
  const Status thin = SampleMeshVolume(testing::Box(Vec3d::Zero(), Vec3d(1, 1, 0.001)), 0.1, 0, 1,
                                       &points, nullptr);
  // A 1 mm slab at 10 cm spacing: one layer of cell centres, all at z = 0.05, outside.
  EXPECT_EQ(thin.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(thin.message(), "no particles: the shape is thinner than the spacing");
  const Status huge = SampleMeshVolume(testing::Box(), 1e-4, 0, 1, &points, nullptr);
  EXPECT_EQ(huge.code(), StatusCode::kResourceExhausted);
  EXPECT_THAT(huge.message(), HasSubstr("volume fill at spacing 0.0001 needs "));
  EXPECT_THAT(huge.message(), HasSubstr(" lattice cells, over the limit of "));
}

TEST(SampleMeshVolumeTest, BunnyFillMatchesItsVolume) {
  const std::string dir = testing::SeedMeshDir();
  if (dir.empty())
    GTEST_SKIP() << "seed meshes not found (set MPM_MESH_DIR to the folder with bunny.obj)";
  TriMesh bunny;
  ASSERT_TRUE(LoadMeshFile(dir + "/bunny.obj", {}, &bunny, nullptr).ok());
  for (Vec3d& v : bunny.vertices) v *= 1.5;  // as the seed scene places it
  const double h = 1.0 / 256;
  std::vector<Vec3d> points;
  std::vector<std::string> warnings;
  const auto start = std::chrono::steady_clock::now();
  const Status s = SampleMeshVolume(bunny, h, 0, 1, &points, &warnings);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(s.ok()) << s.ToString();
  const double volume = CheckMesh(bunny).signed_volume;
  std::printf(
      "bunny x1.5 at spacing 1/256: %zu particles in %.3f s on %d threads; volume "
      "%.6g vs mesh %.6g (%+.2f%%)\n",
      points.size(), seconds, omp_get_max_threads(), Volume(points.size(), h), volume,
      100 * (Volume(points.size(), h) / volume - 1));
  EXPECT_NEAR(Volume(points.size(), h), std::abs(volume), 0.02 * std::abs(volume));
  ASSERT_EQ(warnings.size(), 1u);  // its base has holes: 223 boundary edges
  EXPECT_THAT(warnings[0], HasSubstr("223 boundary edges"));
}

// --- mesh surface ---

// Distance from p to the surface of the unit cube, for p in or near it.
double CubeSurfaceDistance(const Vec3d& p) {
  double d = 1e300;
  for (int a = 0; a < 3; ++a) d = std::min({d, std::abs(p(a)), std::abs(p(a) - 1)});
  return d;
}

TEST(SampleMeshSurfaceTest, CubePointsAreOnTheSurfaceSpacedAndCountedByArea) {
  const double h = 0.05;
  std::vector<Vec3d> points;
  SampleMeshSurface(testing::Box(), h, 5, &points);
  const double per_area = 6 / (h * h);  // 2400
  std::printf("cube surface at spacing %.2f: %zu points = %.3f x area / spacing^2\n", h,
              points.size(), points.size() / per_area);
  EXPECT_GT(points.size(), 0.85 * per_area);
  EXPECT_LT(points.size(), 1.15 * per_area);
  double closest = 1e300;
  for (std::size_t i = 0; i < points.size(); ++i) {
    ASSERT_LT(CubeSurfaceDistance(points[i]), 1e-12);
    ASSERT_TRUE((points[i].array() >= -1e-12).all() && (points[i].array() <= 1 + 1e-12).all());
    for (std::size_t j = 0; j < i; ++j) closest = std::min(closest, (points[i] - points[j]).norm());
  }
  EXPECT_GE(closest, kSurfaceRadiusFactor * h);
  EXPECT_GE(closest, 0.7 * h);
}

TEST(SampleMeshSurfaceTest, CoversTheSurfaceWithoutGaps) {
  // Every point of a fine grid on each face is within 1.5 spacings of a sample.
  const double h = 0.1;
  std::vector<Vec3d> points;
  SampleMeshSurface(testing::Box(), h, 11, &points);
  double worst = 0;
  for (int a = 0; a < 3; ++a)
    for (int side = 0; side < 2; ++side)
      for (int i = 0; i <= 20; ++i)
        for (int j = 0; j <= 20; ++j) {
          Vec3d q;
          q(a) = side;
          q((a + 1) % 3) = i / 20.0;
          q((a + 2) % 3) = j / 20.0;
          double nearest = 1e300;
          for (const Vec3d& p : points) nearest = std::min(nearest, (p - q).norm());
          worst = std::max(worst, nearest);
        }
  EXPECT_LT(worst, 1.5 * h);
}

TEST(SampleMeshSurfaceTest, DeterministicForASeed) {
  const TriMesh sphere = testing::Icosphere(Vec3d::Zero(), 1, 3);
  std::vector<Vec3d> a, b, c;
  SampleMeshSurface(sphere, 0.1, 1, &a);
  SampleMeshSurface(sphere, 0.1, 1, &b);
  SampleMeshSurface(sphere, 0.1, 2, &c);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  const double area = CheckMesh(sphere).area;
  EXPECT_NEAR(double(a.size()), area / 0.01, 0.15 * area / 0.01);
  for (const Vec3d& p : a) ASSERT_NEAR(p.norm(), 1.0, 0.01);  // on the 1,280 flat triangles
}

TEST(SampleMeshSurfaceTest, DegenerateMeshGivesNoPoints) {
  TriMesh flat;
  flat.vertices = {Vec3d(0, 0, 0), Vec3d(1, 0, 0), Vec3d(2, 0, 0)};
  flat.triangles = {Eigen::Vector3i(0, 1, 2), Eigen::Vector3i(0, 0, 1)};
  std::vector<Vec3d> points = {Vec3d::Zero()};
  SampleMeshSurface(flat, 0.1, 1, &points);
  EXPECT_TRUE(points.empty());
}

// --- interrupts ---

using Sampler = std::function<Status(const CancelFn& cancelled, std::vector<Vec3d>* points)>;

// Checks that an interrupt never answering true changes nothing and that one answering true
// at its k-th call, for every k, ends `sample` CANCELLED right after that call with no points;
// returns the number of checks of an uninterrupted call.
int ExpectInterruptibleAtEachCheck(const Sampler& sample) {
  std::vector<Vec3d> plain, checked;
  EXPECT_TRUE(sample(nullptr, &plain).ok());
  EXPECT_FALSE(plain.empty());
  test::CountingInterrupt never;
  EXPECT_TRUE(sample(never.Fn(), &checked).ok());
  EXPECT_EQ(checked, plain);
  for (int k = 1; k <= never.calls; ++k) {
    test::CountingInterrupt at(k);
    std::vector<Vec3d> points = plain;  // must come back empty
    EXPECT_EQ(sample(at.Fn(), &points).code(), StatusCode::kCancelled) << "check " << k;
    EXPECT_EQ(at.calls, k);
    EXPECT_TRUE(points.empty()) << "check " << k;
  }
  return never.calls;
}

TEST(SampleLatticeTest, InterruptAtItsKthSlabStopsThereWithNoPoints) {
  // 80^3 cells: rows of 80 cells, kSamplingSlabCells / 80 rows per slab.
  const Eigen::AlignedBox3d box(Vec3d::Constant(-0.8), Vec3d::Constant(0.8));
  const Sampler sample = [&](const CancelFn& cancelled, std::vector<Vec3d>* points) {
    return SampleLattice(box, 0.02, 0.5, 7, InsideSphere(Vec3d::Zero(), 0.8), points, cancelled);
  };
  const long long rows = 80 * 80, per_slab = kSamplingSlabCells / 80;
  const int calls = ExpectInterruptibleAtEachCheck(sample);
  EXPECT_EQ(calls, (rows + per_slab - 1) / per_slab);  // 8
  // The same checks on one thread.
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  test::CountingInterrupt one;
  std::vector<Vec3d> points;
  EXPECT_TRUE(sample(one.Fn(), &points).ok());
  omp_set_num_threads(threads);
  EXPECT_EQ(one.calls, calls);
}

TEST(SampleMeshVolumeTest, InterruptStopsTheFillWithCancelled) {
  // The icosphere's bounds hold 48^3 cells at this spacing: two slabs.
  const TriMesh sphere = testing::Icosphere(Vec3d(0.5, 0.5, 0.5), 0.3, 3);
  const int calls = ExpectInterruptibleAtEachCheck([&](const CancelFn& cancelled, std::vector<Vec3d>* points) {
    return SampleMeshVolume(sphere, 0.0125, 0, 1, points, nullptr, cancelled);
  });
  EXPECT_EQ(calls, 2);
}

TEST(SampleMeshSurfaceTest, InterruptStopsTheDartThrowingWithCancelled) {
  const double h = 0.03;
  const auto candidates = static_cast<std::size_t>(std::ceil(kSurfaceCandidatesPerCell * 6 / (h * h)));
  const int calls = ExpectInterruptibleAtEachCheck([&](const CancelFn& cancelled, std::vector<Vec3d>* points) {
    return SampleMeshSurface(testing::Box(), h, 5, points, cancelled);
  });
  EXPECT_EQ(std::size_t(calls), (candidates + kSamplingSlabCandidates - 1) / kSamplingSlabCandidates);
  EXPECT_EQ(calls, 4);
}

}  // namespace
}  // namespace mpm
