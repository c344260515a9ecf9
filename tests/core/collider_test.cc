// Tests of core/collider.h and core/contact.h: exact distances and normals of the analytic
// shapes in a placed, moving frame; constant and keyframed motion; the contact rule on a
// tilted normal; the particle projection; the collider pass of the grid update.
#include "core/collider.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/collider_contact.h"
#include "core/contact.h"
#include "core/grid_update.h"

namespace mpm {
namespace {

constexpr double kTol = 1e-5;

Collider Sphere(Real r, const Vec3& centre) {
  Collider c;
  c.shape = ColliderShape::kSphere;
  c.radius = r;
  c.rest_origin = centre;
  c.centre = centre.cast<double>();
  c.rest_bounds = Eigen::AlignedBox3d((centre.array() - r).cast<double>().matrix(),
                                      (centre.array() + r).cast<double>().matrix());
  return c;
}

Real Distance(const Collider& c, double t, const Vec3& x, Vec3* n) {
  return ColliderDistance(c, PoseAt(c, t), x, n);
}

TEST(ColliderDistance, SphereIsExactWithRadialNormal) {
  const Collider c = Sphere(0.2f, Vec3(0.5f, 0.5f, 0.5f));
  Vec3 n;
  EXPECT_NEAR(Distance(c, 0, Vec3(0.5f, 0.9f, 0.5f), &n), 0.2, kTol);
  EXPECT_NEAR((n - Vec3(0, 1, 0)).norm(), 0, kTol);
  EXPECT_NEAR(Distance(c, 0, Vec3(0.4f, 0.5f, 0.5f), &n), -0.1, kTol);
  EXPECT_NEAR((n - Vec3(-1, 0, 0)).norm(), 0, kTol);
}

TEST(ColliderDistance, BoxOutsideEdgeCornerAndInside) {
  Collider c;
  c.shape = ColliderShape::kBox;
  c.half_size = Vec3(0.1f, 0.2f, 0.3f);
  Vec3 n;
  EXPECT_NEAR(Distance(c, 0, Vec3(0.3f, 0, 0), &n), 0.2, kTol);  // face
  EXPECT_NEAR((n - Vec3(1, 0, 0)).norm(), 0, kTol);
  EXPECT_NEAR(Distance(c, 0, Vec3(0.4f, 0.6f, 0), &n), 0.5, kTol);  // edge: (0.3, 0.4)
  EXPECT_NEAR((n - Vec3(0.6f, 0.8f, 0)).norm(), 0, kTol);
  EXPECT_NEAR(Distance(c, 0, Vec3(0, -0.15f, 0), &n), -0.05, kTol);  // inside, nearest -y
  EXPECT_NEAR((n - Vec3(0, -1, 0)).norm(), 0, kTol);
}

TEST(ColliderDistance, CylinderSideCapAndRim) {
  Collider c;
  c.shape = ColliderShape::kCylinder;
  c.radius = 0.1f;
  c.height = 0.4f;
  Vec3 n;
  EXPECT_NEAR(Distance(c, 0, Vec3(0, 0.2f, 0.3f), &n), 0.2, kTol);
  EXPECT_NEAR((n - Vec3(0, 0, 1)).norm(), 0, kTol);
  EXPECT_NEAR(Distance(c, 0, Vec3(0, 0.5f, 0), &n), 0.1, kTol);
  EXPECT_NEAR((n - Vec3(0, 1, 0)).norm(), 0, kTol);
  EXPECT_NEAR(Distance(c, 0, Vec3(0.4f, -0.4f, 0), &n), 0.5, kTol);  // rim: (0.3, 0.4)
  EXPECT_NEAR(Distance(c, 0, Vec3(0, 0.05f, 0), &n), -0.05, kTol);    // near the base
  EXPECT_NEAR((n - Vec3(0, -1, 0)).norm(), 0, kTol);
}

TEST(ColliderDistance, PlaneRotatedByItsRestFrame) {
  Collider c;
  c.shape = ColliderShape::kPlane;
  c.normal = Vec3(0, 1, 0);
  // Tilted 30 degrees about z, through (0.5, 0.2, 0).
  c.rest_rotation = Eigen::AngleAxis<Real>(Real(M_PI / 6), Vec3::UnitZ()).toRotationMatrix();
  c.rest_origin = Vec3(0.5f, 0.2f, 0);
  c.centre = c.rest_origin.cast<double>();
  Vec3 n;
  const Vec3 world_n(-std::sin(Real(M_PI / 6)), std::cos(Real(M_PI / 6)), 0);
  EXPECT_NEAR(Distance(c, 0, c.rest_origin + Real(0.3) * world_n, &n), 0.3, kTol);
  EXPECT_NEAR((n - world_n).norm(), 0, kTol);
  EXPECT_NEAR(Distance(c, 0, c.rest_origin - Real(0.1) * world_n, &n), -0.1, kTol);
}

TEST(ColliderMotion, ConstantVelocityAndSpinMoveTheShapeAndGiveRigidVelocities) {
  Collider c = Sphere(0.1f, Vec3(0.5f, 0.5f, 0.5f));
  c.motion.velocity = Vec3d(0.2, 0, 0);
  Vec3 n;
  // At t = 1 s the centre is at x = 0.7.
  EXPECT_NEAR(Distance(c, 1, Vec3(0.7f, 0.5f, 0.5f), &n), -0.1, kTol);
  const ColliderPose pose = PoseAt(c, 1);
  EXPECT_NEAR((pose.VelocityAt(Vec3(1, 1, 1)) - Vec3(0.2f, 0, 0)).norm(), 0, kTol);
  EXPECT_NEAR(pose.bounds.min().x(), 0.6, kTol);

  // A box spinning about y at 2 rad/s: after pi/4 s it has turned 90 degrees; a point 0.3 m
  // from the centre along x moves at 0.6 m/s along -z (omega x r = 2 e_y x 0.3 e_x).
  Collider box;
  box.shape = ColliderShape::kBox;
  box.half_size = Vec3(0.2f, 0.05f, 0.05f);
  box.rest_origin = Vec3(0.5f, 0.5f, 0.5f);
  box.centre = Vec3d(0.5, 0.5, 0.5);
  box.rest_bounds = Eigen::AlignedBox3d(Vec3d(0.3, 0.45, 0.45), Vec3d(0.7, 0.55, 0.55));
  box.motion.angular_velocity = Vec3d(0, 2, 0);
  EXPECT_LT(Distance(box, 0, Vec3(0.65f, 0.5f, 0.5f), &n), 0);
  EXPECT_GT(Distance(box, M_PI / 4, Vec3(0.65f, 0.5f, 0.5f), &n), 0);
  EXPECT_LT(Distance(box, M_PI / 4, Vec3(0.5f, 0.5f, 0.35f), &n), 0);
  EXPECT_NEAR((PoseAt(box, 0).VelocityAt(Vec3(0.8f, 0.5f, 0.5f)) - Vec3(0, 0, -0.6f)).norm(), 0,
              kTol);
}

TEST(ColliderMotion, KeyframesInterpolateHoldAndGiveTheSegmentsVelocity) {
  Collider c = Sphere(0.1f, Vec3(0.5f, 0.5f, 0.5f));
  ColliderKey a, b;
  a.time = 1;
  b.time = 3;
  b.translation = Vec3d(0, 0.4, 0);
  b.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Vec3d::UnitZ()));
  c.motion.keys = {a, b};
  EXPECT_TRUE(PoseAt(c, 0.5).velocity.isZero());  // held before the first key
  const ColliderPose mid = PoseAt(c, 2);
  EXPECT_NEAR((mid.centre - Vec3(0.5f, 0.7f, 0.5f)).norm(), 0, kTol);
  EXPECT_NEAR((mid.velocity - Vec3(0, 0.2f, 0)).norm(), 0, kTol);
  EXPECT_NEAR((mid.angular_velocity - Vec3(0, 0, Real(M_PI / 4))).norm(), 0, kTol);
  const ColliderPose after = PoseAt(c, 10);  // held after the last
  EXPECT_NEAR((after.centre - Vec3(0.5f, 0.9f, 0.5f)).norm(), 0, kTol);
  EXPECT_TRUE(after.velocity.isZero());
  EXPECT_TRUE(after.angular_velocity.isZero());
}

TEST(ApplyContact, CoulombFrictionOnATiltedNormal) {
  const Vec3 n = Vec3(1, 1, 0).normalized();
  Wall wall;
  wall.behavior = WallBehavior::kSeparate;
  wall.friction = 0.5f;
  // Into the wall at speed 1 along -n, tangential speed 2: tangential becomes 2 - 0.5 = 1.5.
  const Vec3 t = Vec3(1, -1, 0).normalized();
  Vec3 v = -n + 2 * t;
  ApplyContact(wall, n, &v);
  EXPECT_NEAR((v - Real(1.5) * t).norm(), 0, kTol);
  // Moving away: untouched by SEPARATE, normal part removed by SLIP.
  v = n + 2 * t;
  ApplyContact(wall, n, &v);
  EXPECT_NEAR((v - (n + 2 * t)).norm(), 0, kTol);
  wall.behavior = WallBehavior::kSlip;
  ApplyContact(wall, n, &v);
  EXPECT_NEAR((v - Real(1.5) * t).norm(), 0, kTol);
  // Friction never reverses the tangential velocity.
  wall.friction = 10;
  v = -n + t;
  ApplyContact(wall, n, &v);
  EXPECT_NEAR(v.norm(), 0, kTol);
}

TEST(ProjectOutOfColliders, MovesAParticleOntoTheSurfaceAndStopsItsInwardVelocity) {
  const std::vector<Collider> colliders{Sphere(0.2f, Vec3(0.5f, 0.5f, 0.5f))};
  const std::vector<ColliderPose> poses{PoseAt(colliders[0], 0)};
  Vec3 x(0.5f, 0.65f, 0.5f), v(1, -2, 0);
  ProjectOutOfColliders(colliders, poses, ~std::uint64_t(0), &x, &v);
  EXPECT_NEAR((x - Vec3(0.5f, 0.7f, 0.5f)).norm(), 0, kTol);
  EXPECT_NEAR((v - Vec3(1, 0, 0)).norm(), 0, kTol);
  Vec3 outside(0.5f, 0.75f, 0.5f), w(0, -1, 0);
  ProjectOutOfColliders(colliders, poses, ~std::uint64_t(0), &outside, &w);
  EXPECT_EQ(outside, Vec3(0.5f, 0.75f, 0.5f));
  EXPECT_EQ(w, Vec3(0, -1, 0));
}

TEST(UpdateGrid, StickyMovingColliderGivesItsNodesItsVelocity) {
  Model model;
  model.resolution = Vec3i::Constant(16);
  model.dx = Real(1) / 16;
  model.gravity.setZero();
  Collider box;
  box.shape = ColliderShape::kBox;
  box.half_size = Vec3(0.1f, 0.1f, 0.1f);
  box.rest_origin = Vec3(0.5f, 0.5f, 0.5f);
  box.centre = Vec3d(0.5, 0.5, 0.5);
  box.rest_bounds = Eigen::AlignedBox3d(Vec3d::Constant(0.4), Vec3d::Constant(0.6));
  box.contact.behavior = WallBehavior::kSticky;
  box.motion.velocity = Vec3d(0.3, 0, 0);
  model.colliders = {box};
  SparseGrid grid;
  grid.Configure(model.resolution);
  std::vector<Vec3> x{Vec3(0.5f, 0.5f, 0.5f), Vec3(0.2f, 0.2f, 0.2f)};
  grid.Rebuild(x, model.dx);
  for (int s = 0; s < grid.num_blocks(); ++s)
    for (int i = 0; i < kBlockNodes; ++i) {
      GridNode& node = grid.block_nodes(s)[i];
      node.m = 2;
      node.v[0] = node.v[1] = node.v[2] = 0;
    }
  ColliderPoses poses;
  PosesAt(model.colliders, 0, 1e-3, &poses);
  UpdateGrid(model, Real(1e-3), &grid, &poses);
  int inside = 0;
  for (int s = 0; s < grid.num_blocks(); ++s)
    for (int i = 0; i < kBlockWidth; ++i)
      for (int j = 0; j < kBlockWidth; ++j)
        for (int k = 0; k < kBlockWidth; ++k) {
          const Vec3i node = grid.block_coord(s) * kBlockWidth + Vec3i(i, j, k);
          const Vec3 pos = node.cast<Real>() * model.dx;
          const GridNode& g = grid.block_nodes(s)[NodeInBlock(i, j, k)];
          const bool in = ((pos.array() - 0.5f).abs() <= 0.1f + 1e-6f).all();
          inside += in;
          EXPECT_NEAR(g.v[0], in ? 0.3 : 0.0, kTol) << pos.transpose();
        }
  EXPECT_GT(inside, 0);
}

}  // namespace
}  // namespace mpm
