// Collider surfaces: exact counts per shape, outward winding (each face's normal agrees with
// its vertices'), vertices on the analytic surface, closed volumes near the solid's, placement
// by the pose, and the polygon where a plane meets the domain box.
#include "surface/collider_surface.h"

#include <cmath>
#include <map>
#include <utility>

#include <gtest/gtest.h>

namespace mpm {
namespace {

// Face normal of triangle t, unnormalised.
Eigen::Vector3f FaceNormal(const SurfaceMesh& m, const std::array<std::uint32_t, 3>& t) {
  return (m.vertices[t[1]] - m.vertices[t[0]]).cross(m.vertices[t[2]] - m.vertices[t[0]]);
}

// Every triangle's face normal points the way of its vertices' normals.
void ExpectOutwardWinding(const SurfaceMesh& m) {
  ASSERT_EQ(m.normals.size(), m.vertices.size());
  for (const auto& t : m.triangles) {
    const Eigen::Vector3f f = FaceNormal(m, t);
    for (int k = 0; k < 3; ++k) {
      ASSERT_LT(t[k], m.vertices.size());
      EXPECT_GT(f.dot(m.normals[t[k]]), 0) << "triangle " << t[0] << " " << t[1] << " " << t[2];
      EXPECT_NEAR(m.normals[t[k]].norm(), 1, 1e-5);
    }
  }
}

// Divergence theorem volume (closed meshes).
double Volume(const SurfaceMesh& m) {
  double v = 0;
  for (const auto& t : m.triangles)
    v += m.vertices[t[0]].cast<double>().dot(m.vertices[t[1]].cast<double>().cross(m.vertices[t[2]].cast<double>())) / 6;
  return v;
}

// Every edge used by exactly two triangles, once in each direction.
bool ClosedByIndex(const SurfaceMesh& m) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
  for (const auto& [edge, n] : directed)
    if (n != 1 || directed.count({edge.second, edge.first}) == 0) return false;
  return true;
}

Collider Shape(ColliderShape shape) {
  Collider c;
  c.shape = shape;
  c.half_size = Vec3(0.1f, 0.2f, 0.3f);
  c.radius = 0.25f;
  c.height = 0.5f;
  return c;
}

TEST(ColliderSurfaceTest, BoxIs24Vertices12TrianglesWithFlatNormals) {
  const SurfaceMesh m = ShapeSurface(Shape(ColliderShape::kBox));
  EXPECT_EQ(m.vertices.size(), 24u);
  EXPECT_EQ(m.triangles.size(), 12u);
  ExpectOutwardWinding(m);
  for (const Eigen::Vector3f& v : m.vertices) EXPECT_EQ(v.cwiseAbs(), Eigen::Vector3f(0.1f, 0.2f, 0.3f));
  EXPECT_NEAR(Volume(m), 0.2 * 0.4 * 0.6, 1e-7);
}

TEST(ColliderSurfaceTest, SphereIsAClosedUvSphereOnItsRadius) {
  const SurfaceMesh m = ShapeSurface(Shape(ColliderShape::kSphere));
  EXPECT_EQ(m.vertices.size(), 2u + kSphereSegments * (kSphereRings - 1));
  EXPECT_EQ(m.triangles.size(), 2u * kSphereSegments * (kSphereRings - 1));
  ExpectOutwardWinding(m);
  EXPECT_TRUE(ClosedByIndex(m));
  for (const Eigen::Vector3f& v : m.vertices) EXPECT_NEAR(v.norm(), 0.25, 1e-6);
  const double exact = 4.0 / 3 * M_PI * std::pow(0.25, 3);
  EXPECT_NEAR(Volume(m), exact, 0.03 * exact);  // inscribed: a little less
  EXPECT_LT(Volume(m), exact);
}

TEST(ColliderSurfaceTest, CylinderIsSideAndCapsAlongY) {
  const SurfaceMesh m = ShapeSurface(Shape(ColliderShape::kCylinder));
  EXPECT_EQ(m.vertices.size(), 2u * kCylinderSegments + 2 * (kCylinderSegments + 1));
  EXPECT_EQ(m.triangles.size(), 4u * kCylinderSegments);
  ExpectOutwardWinding(m);
  for (const Eigen::Vector3f& v : m.vertices) {
    EXPECT_TRUE(v.y() == 0 || v.y() == 0.5f);
    EXPECT_LE(std::hypot(v.x(), v.z()), 0.25 + 1e-6);
  }
  const double exact = M_PI * 0.25 * 0.25 * 0.5;
  EXPECT_NEAR(Volume(m), exact, 0.01 * exact);
}

TEST(ColliderSurfaceTest, PlaneAndMeshHaveNoShapeSurface) {
  EXPECT_TRUE(ShapeSurface(Shape(ColliderShape::kPlane)).triangles.empty());
  EXPECT_TRUE(ShapeSurface(Shape(ColliderShape::kMesh)).triangles.empty());
}

TEST(ColliderSurfaceTest, MeshSurfaceHasAreaWeightedNormals) {
  // A unit tetrahedron, outward.
  const std::vector<Vec3d> v = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const std::vector<Eigen::Vector3i> t = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  const SurfaceMesh m = MeshSurface(v, t);
  ASSERT_EQ(m.vertices.size(), 4u);
  ASSERT_EQ(m.triangles.size(), 4u);
  // Vertex 0: three faces of area 1/2 (-x, -y, -z); vertex 1: -y and -z of 1/2, and the
  // slanted face of area sqrt(3) / 2 along (1, 1, 1) / sqrt(3): the sum is +x.
  EXPECT_TRUE(m.normals[0].isApprox(-Eigen::Vector3f::Ones().normalized(), 1e-6f));
  EXPECT_TRUE(m.normals[1].isApprox(Eigen::Vector3f::UnitX(), 1e-6f));
  EXPECT_NEAR(Volume(m), 1.0 / 6, 1e-7);
}

TEST(ColliderSurfaceTest, PlacedByThePose) {
  // A box turned by 90 degrees about z and moved: x = R y + t, with the box's corners.
  Collider c = Shape(ColliderShape::kBox);
  c.rest_rotation = Eigen::AngleAxis<Real>(Real(M_PI / 2), Vec3::UnitZ()).toRotationMatrix();
  c.rest_origin = Vec3(0.5f, 0.4f, 0.3f);
  c.centre = Vec3d(0.5, 0.4, 0.3);
  c.motion.velocity = Vec3d(1, 0, 0);
  const SurfaceMesh shape = ShapeSurface(c);
  SurfaceMesh placed;
  PlaceSurface(shape, PoseAt(c, 0.25), &placed);
  ASSERT_EQ(placed.vertices.size(), shape.vertices.size());
  EXPECT_EQ(placed.triangles, shape.triangles);
  for (std::size_t i = 0; i < shape.vertices.size(); ++i) {
    const Eigen::Vector3f y = shape.vertices[i];
    EXPECT_TRUE(placed.vertices[i].isApprox(Eigen::Vector3f(0.75f - y.y(), 0.4f + y.x(), 0.3f + y.z()), 1e-5f));
    EXPECT_TRUE(placed.normals[i].isApprox(Eigen::Vector3f(-shape.normals[i].y(), shape.normals[i].x(),
                                                           shape.normals[i].z()), 1e-5f));
  }
  ExpectOutwardWinding(placed);
}

TEST(ColliderSurfaceTest, HorizontalPlaneMeetsTheBoxInItsCrossSection) {
  const SurfaceMesh m = PlaneInBox(Vec3d(0.3, 0.25, 0.3), Vec3d(0, 1, 0), Vec3d(1, 0.5, 2));
  ASSERT_EQ(m.vertices.size(), 4u);
  EXPECT_EQ(m.triangles.size(), 2u);
  ExpectOutwardWinding(m);
  double area = 0;
  for (const auto& t : m.triangles) area += FaceNormal(m, t).norm() / 2;
  EXPECT_NEAR(area, 2, 1e-6);
  for (const Eigen::Vector3f& v : m.vertices) EXPECT_FLOAT_EQ(v.y(), 0.25f);
}

TEST(ColliderSurfaceTest, TiltedPlaneGivesAHexagonThroughTheCentre) {
  // The plane x + y + z = 1.5 cuts the unit cube in a regular hexagon of side sqrt(2) / 2.
  const SurfaceMesh m = PlaneInBox(Vec3d(0.5, 0.5, 0.5), Vec3d(1, 1, 1).normalized(), Vec3d(1, 1, 1));
  ASSERT_EQ(m.vertices.size(), 6u);
  EXPECT_EQ(m.triangles.size(), 4u);
  ExpectOutwardWinding(m);
  double area = 0;
  for (const auto& t : m.triangles) area += FaceNormal(m, t).norm() / 2;
  EXPECT_NEAR(area, 3 * std::sqrt(3.0) / 2 * 0.5, 1e-6);
  for (const Eigen::Vector3f& v : m.vertices) {
    EXPECT_NEAR(v.sum(), 1.5, 1e-6);
    EXPECT_TRUE((v.array() >= 0).all() && (v.array() <= 1).all());
  }
}

TEST(ColliderSurfaceTest, PlaneOnAFaceOrOutsideTheBox) {
  // On the face y = 0: the face itself. Through one corner only, or apart: nothing.
  EXPECT_EQ(PlaneInBox(Vec3d(0, 0, 0), Vec3d(0, -1, 0), Vec3d(1, 1, 1)).vertices.size(), 4u);
  EXPECT_TRUE(PlaneInBox(Vec3d(0, 0, 0), Vec3d(1, 1, 1).normalized(), Vec3d(1, 1, 1)).triangles.empty());
  EXPECT_TRUE(PlaneInBox(Vec3d(0, 2, 0), Vec3d(0, 1, 0), Vec3d(1, 1, 1)).triangles.empty());
}

TEST(ColliderSurfaceTest, MovingPlaneFollowsItsPose) {
  // The plane y = 0.2 with normal +y rising at 0.5 m/s: at t = 0.4 it is at y = 0.4.
  Collider c = Shape(ColliderShape::kPlane);
  c.rest_origin = Vec3(0, 0.2f, 0);
  c.centre = Vec3d(0, 0.2, 0);
  c.motion.velocity = Vec3d(0, 0.5, 0);
  const ColliderSurface surface(c, Vec3d(1, 1, 1));
  SurfaceMesh m;
  surface.At(0.4, &m);
  ASSERT_EQ(m.vertices.size(), 4u);
  for (const Eigen::Vector3f& v : m.vertices) EXPECT_NEAR(v.y(), 0.4, 1e-6);
  ExpectOutwardWinding(m);
  EXPECT_GT(FaceNormal(m, m.triangles[0]).y(), 0);
  surface.At(5, &m);  // above the domain
  EXPECT_TRUE(m.triangles.empty());
}

}  // namespace
}  // namespace mpm
