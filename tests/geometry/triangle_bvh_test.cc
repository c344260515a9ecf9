// Nearest-triangle queries: Ericson's closest point in each Voronoi region, and the hierarchy
// against a brute-force search.
#include "geometry/triangle_bvh.h"

#include <random>

#include <gtest/gtest.h>

#include "support/test_meshes.h"

namespace mpm {
namespace {

TEST(TriangleBvhTest, ClosestPointInEachRegion) {
  const Vec3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  EXPECT_TRUE(ClosestPointOnTriangle(Vec3d(0.2, 0.3, 5), a, b, c).isApprox(Vec3d(0.2, 0.3, 0)));  // face
  EXPECT_EQ(ClosestPointOnTriangle(Vec3d(-1, -1, 1), a, b, c), a);                     // corners
  EXPECT_EQ(ClosestPointOnTriangle(Vec3d(2, -1, 0), a, b, c), b);
  EXPECT_EQ(ClosestPointOnTriangle(Vec3d(-1, 3, 0), a, b, c), c);
  EXPECT_EQ(ClosestPointOnTriangle(Vec3d(0.5, -2, 1), a, b, c), Vec3d(0.5, 0, 0));  // edges
  EXPECT_EQ(ClosestPointOnTriangle(Vec3d(-2, 0.25, 0), a, b, c), Vec3d(0, 0.25, 0));
  EXPECT_TRUE(ClosestPointOnTriangle(Vec3d(1, 1, 0), a, b, c).isApprox(Vec3d(0.5, 0.5, 0)));
  // Degenerate: a segment and a point.
  EXPECT_TRUE(ClosestPointOnTriangle(Vec3d(0.5, 1, 0), a, b, b).isApprox(Vec3d(0.5, 0, 0)));
  EXPECT_EQ(ClosestPointOnTriangle(Vec3d(3, 1, 2), a, a, a), a);
}

TEST(TriangleBvhTest, NearestMatchesBruteForce) {
  const TriMesh sphere = testing::Icosphere(Vec3d(0.1, -0.2, 0.3), 0.5, 3);
  const TriangleBvh bvh(sphere);
  ASSERT_EQ(bvh.triangles(), sphere.triangles.size());
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int n = 0; n < 2000; ++n) {
    const Vec3d p(u(rng), u(rng), u(rng));
    double brute = INFINITY;
    for (const Eigen::Vector3i& t : sphere.triangles)
      brute = std::min(brute, (ClosestPointOnTriangle(p, sphere.vertices[t(0)], sphere.vertices[t(1)],
                                                      sphere.vertices[t(2)]) - p).squaredNorm());
    int triangle;
    const double d2 = bvh.NearestDistance2(p, INFINITY, &triangle);
    ASSERT_NEAR(d2, brute, 1e-12) << p.transpose();
    ASSERT_GE(triangle, 0);
    EXPECT_EQ(bvh.TriangleDistance2(p, triangle), d2);
    // A bound at or below the distance finds nothing and returns the bound.
    EXPECT_EQ(bvh.NearestDistance2(p, 0.5 * d2, &triangle), 0.5 * d2);
    EXPECT_EQ(triangle, -1);
  }
}

TEST(TriangleBvhTest, EmptyAndDegenerateMeshes) {
  int triangle = 7;
  EXPECT_EQ(TriangleBvh(TriMesh()).NearestDistance2(Vec3d::Zero(), 4.0, &triangle), 4.0);
  EXPECT_EQ(triangle, -1);
  TriMesh bad = testing::Box();
  bad.triangles = {{0, 0, 1}, {0, 1, 99}};
  EXPECT_EQ(TriangleBvh(bad).triangles(), 0u);
}

}  // namespace
}  // namespace mpm
