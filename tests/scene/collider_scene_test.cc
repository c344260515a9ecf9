// Colliders from scene to motion, with answers known in advance: a block sliding down a tilted
// plane with Coulomb friction (and one that holds), a ball rolling off a sphere on the side it
// was dropped, a moving box pushing a block, a spinning sticky cylinder dragging material at
// omega r, a 1 dx plate holding back a fluid column; determinism for any thread count and a
// rebuilt scene resuming a checkpoint bit for bit.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "core/solver.h"
#include "geometry/mesh_loader.h"
#include "geometry/triangle_bvh.h"
#include "geometry/winding_number.h"
#include "scene/scene_builder.h"
#include "scene/scene_colliders.h"
#include "scene/scene_json.h"
#include "support/scene_run.h"
#include "support/test_files.h"
#include "support/test_meshes.h"

namespace mpm {
namespace {

using test::Base64;

using test::BuildJson;
using test::MeanPosition;
using test::MeanVelocity;
using test::MeshDir;
using test::Simulate;

// An elastic 0.1 m cube resting on a plane through (0.6, 0.3, 0.5) tilted by theta about z,
// with friction mu; 64^3, 1/120 s frames.
std::string TiltedPlane(double theta_deg, double mu) {
  const double t = theta_deg * M_PI / 180;
  const Vec3d n(-std::sin(t), std::cos(t), 0);
  const Vec3d centre = Vec3d(0.6, 0.3, 0.5) + 0.05 * n;
  char json[2048];
  std::snprintf(json, sizeof json, R"({
    "domain": {"resolution": 64},
    "time": {"frames": 24, "fixed": {"dt": 1e-4}},
    "materials": [{"name": "block", "density": 1000,
                   "elastic": {"youngs_modulus": 2e5, "poisson_ratio": 0.3}}],
    "objects": [{"name": "block", "material": "block", "box": {"size": {"x": 0.1, "y": 0.1, "z": 0.1}},
                 "transform": {"translation": {"x": %.17g, "y": %.17g, "z": 0.5},
                               "rotation_deg": {"z": %.17g}}}],
    "colliders": [{"name": "slope", "plane": {"normal": {"y": 1}},
                   "transform": {"translation": {"x": 0.6, "y": 0.3, "z": 0.5},
                                 "rotation_deg": {"z": %.17g}},
                   "behavior": "SLIP", "friction": %.17g}]
  })", centre.x(), centre.y(), theta_deg, theta_deg, mu);
  return json;
}

TEST(ColliderSceneTest, BlockSlidesDownATiltedPlaneWithCoulombsAcceleration) {
  const double theta = 30 * M_PI / 180, mu = 0.2, g = 9.8;
  SceneSetup s = BuildJson(TiltedPlane(30, mu));
  ASSERT_GT(s.state.particles.size(), 1000u);
  const Vec3d down(-std::cos(theta), -std::sin(theta), 0);  // down the slope
  const Vec3d x0 = MeanPosition(s.state.particles);
  Simulate(&s, 24);  // 0.2 s
  const double travelled = (MeanPosition(s.state.particles) - x0).dot(down);
  const double a = 2 * travelled / (0.2 * 0.2);
  const double expected = g * (std::sin(theta) - mu * std::cos(theta));
  std::printf("tilted plane: a = %.4f m/s^2 over 0.2 s, g (sin - mu cos) = %.4f\n", a, expected);
  EXPECT_NEAR(a, expected, 0.05 * expected) << "travelled " << travelled << " m";
  // It stays on the plane: no particle sinks more than half a cell below it.
  const Vec3d n(-std::sin(theta), std::cos(theta), 0);
  for (const Vec3& x : s.state.particles.x)
    ASSERT_GT((x.cast<double>() - Vec3d(0.6, 0.3, 0.5)).dot(n), -0.5 / 64);
}

TEST(ColliderSceneTest, BlockHoldsOnAPlaneWhenTanThetaIsBelowMu) {
  SceneSetup s = BuildJson(TiltedPlane(30, 0.8));
  const Vec3d x0 = MeanPosition(s.state.particles);
  Simulate(&s, 24);
  // Sliding freely it would travel g sin(theta) t^2 / 2 = 98 mm in 0.2 s.
  std::printf("held: moved %.2e m, speed %.2e m/s\n",
              (MeanPosition(s.state.particles) - x0).norm(), MeanVelocity(s.state.particles).norm());
  EXPECT_LT((MeanPosition(s.state.particles) - x0).norm(), 0.002);
  EXPECT_LT(MeanVelocity(s.state.particles).norm(), 0.02);
}

TEST(ColliderSceneTest, BallDroppedOnASphereRollsOffTheSideItWasDroppedOn) {
  SceneSetup s = BuildJson(R"({
    "domain": {"resolution": 48},
    "time": {"frames": 60, "fixed": {"dt": 2e-4}},
    "materials": [{"name": "ball", "density": 1000,
                   "elastic": {"youngs_modulus": 1e5, "poisson_ratio": 0.3}}],
    "objects": [{"name": "ball", "material": "ball", "sphere": {"radius": 0.06},
                 "transform": {"translation": {"x": 0.52, "y": 0.62, "z": 0.5}}}],
    "colliders": [{"name": "dome", "sphere": {"radius": 0.15},
                   "transform": {"translation": {"x": 0.5, "y": 0.3, "z": 0.5}}}]
  })");
  Simulate(&s, 60);  // 0.5 s
  const Vec3d c = MeanPosition(s.state.particles);
  std::printf("ball: centre at (%.3f %.3f %.3f) after 0.5 s\n", c.x(), c.y(), c.z());
  EXPECT_GT(c.x(), 0.62) << c.transpose();  // off to +x, the side of the 2 cm offset
  EXPECT_LT(std::abs(c.z() - 0.5), 0.01) << c.transpose();
}

TEST(ColliderSceneTest, MovingBoxPushesARestingBlockUpToItsSpeed) {
  SceneSetup s = BuildJson(R"({
    "domain": {"resolution": 48,
               "faces": {"y_min": {"behavior": "SLIP", "friction": 0.3}}},
    "time": {"frames": 60, "fixed": {"dt": 2e-4}},
    "materials": [{"name": "block", "density": 1000,
                   "elastic": {"youngs_modulus": 1e5, "poisson_ratio": 0.3}}],
    "objects": [{"name": "block", "material": "block", "box": {"size": {"x": 0.1, "y": 0.1, "z": 0.1}},
                 "transform": {"translation": {"x": 0.4, "y": 0.1125, "z": 0.5}}}],
    "colliders": [{"name": "pusher", "box": {"size": {"x": 0.05, "y": 0.15, "z": 0.2}},
                   "transform": {"translation": {"x": 0.3, "y": 0.14, "z": 0.5}},
                   "motion": {"velocity": {"x": 0.4}}}]
  })");
  Simulate(&s, 60);  // 0.5 s: the box meets the block at about 0.06 s
  const Vec3d v = MeanVelocity(s.state.particles);
  std::printf("pushed block: v = (%.3f %.3f %.3f) m/s, pusher 0.4\n", v.x(), v.y(), v.z());
  EXPECT_NEAR(v.x(), 0.4, 0.04) << v.transpose();
  EXPECT_GT(MeanPosition(s.state.particles).x(), 0.55);
}

TEST(ColliderSceneTest, SpinningStickyCylinderDragsMaterialAtOmegaR) {
  // A tube of elastic material round a sticky cylinder spinning at 3 rad/s about its axis (y),
  // no gravity: the cylinder's particles are left out of the object, the rest turn with it.
  std::vector<std::string> warnings;
  SceneSetup s = BuildJson(R"({
    "domain": {"resolution": 48},
    "gravity": {},
    "time": {"frames": 48, "fixed": {"dt": 2e-4}},
    "materials": [{"name": "jelly", "density": 1000,
                   "elastic": {"youngs_modulus": 5e4, "poisson_ratio": 0.3}}],
    "objects": [{"name": "tube", "material": "jelly", "cylinder": {"radius": 0.16, "height": 0.1},
                 "transform": {"translation": {"x": 0.5, "y": 0.45, "z": 0.5}}}],
    "colliders": [{"name": "spindle", "cylinder": {"radius": 0.1, "height": 0.3},
                   "transform": {"translation": {"x": 0.5, "y": 0.35, "z": 0.5}},
                   "behavior": "STICKY", "motion": {"angular_velocity": {"y": 3}}}]
  })", &warnings);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("inside collider \"spindle\""), std::string::npos) << warnings[0];
  Simulate(&s, 48);  // 0.4 s
  // Angular velocity of the material: sum (r x v)_y / sum r^2 over its particles.
  double moment = 0, inertia = 0;
  const Particles& ps = s.state.particles;
  for (std::size_t p = 0; p < ps.size(); ++p) {
    const Vec3d r = ps.x[p].cast<double>() - Vec3d(0.5, 0, 0.5);
    const Vec3d rxz(r.x(), 0, r.z());
    moment += rxz.cross(ps.v[p].cast<double>()).y();
    inertia += rxz.squaredNorm();
  }
  std::printf("spun tube: omega = %.3f rad/s, spindle 3\n", moment / inertia);
  EXPECT_NEAR(moment / inertia, 3.0, 0.3);
}

TEST(ColliderSceneTest, PlateOneCellThickHoldsBackAFluidColumn) {
  SceneSetup s = BuildJson(R"({
    "domain": {"resolution": 32},
    "time": {"frames": 36, "fixed": {"dt": 2e-4}},
    "objects": [{"name": "water", "material": "fluid", "box": {"size": {"x": 0.25, "y": 0.6, "z": 0.8}},
                 "transform": {"translation": {"x": 0.22, "y": 0.4, "z": 0.5}}}],
    "colliders": [{"name": "plate", "box": {"size": {"x": 0.03125, "y": 0.9, "z": 1.0}},
                   "transform": {"translation": {"x": 0.375, "y": 0.45, "z": 0.5}}}]
  })");
  Simulate(&s, 36);  // 0.3 s: free, its front would cross the domain in 0.1 s
  Real right = 0;
  for (const Vec3& x : s.state.particles.x) right = std::max(right, x.x());
  std::printf("plate: rightmost particle at x = %.4f, plate face at %.4f\n", right,
              0.375 - 0.03125 / 2);
  EXPECT_LT(right, 0.375f - 0.03125f / 2 + 0.5f / 32) << "a particle passed the plate";
}

// Fluid poured onto the seed bunny as a mesh collider: at every frame, every particle the
// bunny's winding number puts inside lies within 0.5 dx of its surface (exact distances to
// the triangles, independent of the collider's own field).
TEST(ColliderSceneTest, FluidPouredOnTheBunnyNeverSinksHalfACellIntoIt) {
  const std::string bunny_path = MeshDir() + "/bunny.obj";
  if (!std::filesystem::exists(bunny_path)) GTEST_SKIP() << "no " << bunny_path << " (MPM_MESH_DIR)";
  const std::string json = R"({
    "domain": {"resolution": 48},
    "time": {"frames": 48, "cfl": {}},
    "objects": [{"name": "water", "material": "fluid", "box": {"size": {"x": 0.3, "y": 0.15, "z": 0.3}},
                 "transform": {"translation": {"x": 0.5, "y": 0.62, "z": 0.5}}}],
    "colliders": [{"name": "bunny", "mesh": {"path": "bunny.obj"},
                   "transform": {"translation": {"x": 0.5, "y": 0.22, "z": 0.5}, "fit": {"size": 0.4}}}]
  })";
  SceneSetup s = BuildJson(json);
  v1::Scene scene;
  ASSERT_TRUE(ParseSceneJson(json, "test", &scene).ok());
  TriMesh raw;
  std::vector<std::string> warnings;
  ASSERT_TRUE(LoadMeshFile(bunny_path, MeshLoadLimits{}, &raw, &warnings).ok());
  const TriMesh bunny = PlaceColliderMesh(scene.colliders(0), raw);
  const WindingNumber winding(bunny);
  const TriangleBvh nearest(bunny);
  const double dx = s.model.dx;
  Workspace ws;
  double deepest = 0;
  int wet_frames = 0;  // frames with particles within 2 dx of the bunny
  for (int f = 0; f < 48; ++f) {
    Simulate(&s, 1, &ws);
    int near = 0;
    for (const Vec3& x : s.state.particles.x) {
      int t = -1;
      const double d2 = nearest.NearestDistance2(x.cast<double>(), 4 * dx * dx, &t);
      if (t < 0) continue;
      ++near;
      if (winding(x.cast<double>()) > 0.5) deepest = std::max(deepest, std::sqrt(d2));
    }
    wet_frames += near > 0;
    ASSERT_LE(deepest, 0.5 * dx) << "frame " << f + 1;
  }
  std::printf("bunny obstacle: deepest particle %.3f dx inside over 48 frames, %d frames in contact\n",
              deepest / dx, wet_frames);
  EXPECT_GE(wet_frames, 20);  // the fluid did reach it
}

// An OBJ file of the box [lo, hi].
std::string BoxObj(const Vec3d& lo, const Vec3d& hi) {
  const TriMesh box = testing::Box(lo, hi);
  std::string obj;
  char line[128];
  for (const Vec3d& v : box.vertices) {
    std::snprintf(line, sizeof line, "v %.17g %.17g %.17g\n", v.x(), v.y(), v.z());
    obj += line;
  }
  for (const auto& t : box.triangles) {
    std::snprintf(line, sizeof line, "f %d %d %d\n", t(0) + 1, t(1) + 1, t(2) + 1);
    obj += line;
  }
  return obj;
}

TEST(ColliderSceneTest, MeshPlateOneCellThickHoldsBackAFluidColumn) {
  // The plate of the analytic test above as an embedded mesh: its field's band and sign must
  // not leak through 1 dx of solid.
  const double dx = 1.0 / 32;
  const std::string obj = BoxObj(Vec3d(0.375 - dx / 2, 0, 0), Vec3d(0.375 + dx / 2, 0.9, 1.0));
  SceneSetup s = BuildJson(R"({
    "domain": {"resolution": 32},
    "time": {"frames": 36, "fixed": {"dt": 2e-4}},
    "objects": [{"name": "water", "material": "fluid", "box": {"size": {"x": 0.25, "y": 0.6, "z": 0.8}},
                 "transform": {"translation": {"x": 0.22, "y": 0.4, "z": 0.5}}}],
    "colliders": [{"name": "plate", "mesh": {"format": "obj", "data": ")" + Base64(obj) + R"("}}]
  })");
  ASSERT_EQ(s.model.colliders.size(), 1u);
  ASSERT_TRUE(s.model.colliders[0].distance);
  Simulate(&s, 36);
  Real right = 0;
  for (const Vec3& x : s.state.particles.x) right = std::max(right, x.x());
  std::printf("mesh plate: rightmost particle at x = %.4f, plate face at %.4f\n", right,
              0.375 - dx / 2);
  EXPECT_LT(right, 0.375f - 0.03125f / 2 + 0.5f / 32) << "a particle passed the plate";
}

// Two objects, a keyframed box, a plane and a spinning mesh box (embedded OBJ).
std::string MovingScene() {
  return R"({
  "domain": {"resolution": 32},
  "time": {"frames": 12},
  "objects": [{"name": "water", "material": "fluid", "box": {"size": {"x": 0.4, "y": 0.3, "z": 0.4}},
               "transform": {"translation": {"x": 0.5, "y": 0.2, "z": 0.5}}},
              {"name": "snow", "material": "snow", "sphere": {"radius": 0.1},
               "transform": {"translation": {"x": 0.5, "y": 0.6, "z": 0.5}}}],
  "colliders": [{"name": "paddle", "box": {"size": {"x": 0.3, "y": 0.05, "z": 0.05}},
                 "transform": {"translation": {"x": 0.5, "y": 0.25, "z": 0.5}},
                 "behavior": "SLIP", "friction": 0.5,
                 "motion": {"keyframes": [{"time": 0},
                                          {"time": 0.1, "translation": {"y": 0.1}, "rotation_deg": {"y": 90}}]}},
                {"name": "ramp", "plane": {"point": {"y": 0.1}, "normal": {"x": 0.3, "y": 1}}},
                {"name": "stirrer", "mesh": {"format": "obj", "data": ")" +
         Base64(BoxObj(Vec3d(0.62, 0.1, 0.45), Vec3d(0.68, 0.4, 0.55))) + R"("},
                 "behavior": "STICKY", "motion": {"angular_velocity": {"y": 4}}}]
})";
}

TEST(ColliderSceneTest, BitwiseTheSameForOneAndTwoThreads) {
  SceneSetup one, two;
  test::RunOnOneAndTwoThreads(MovingScene(), 12, &one, &two);
  test::ExpectSameParticles(one.state.particles, two.state.particles);
}

TEST(ColliderSceneTest, ARebuiltSceneResumesACheckpointBitForBit) {
  // What recovery does: the model from the scene again, the state from the checkpoint file's
  // bytes (session/checkpoint.h).
  SceneSetup straight, resumed;
  test::RunStraightAndResumed(MovingScene(), 5, 7, &straight, &resumed);
  test::ExpectSameParticles(straight.state.particles, resumed.state.particles);
}

}  // namespace
}  // namespace mpm

namespace mpm {
namespace {

TEST(ColliderSceneTest, AMeshColliderWithoutTrianglesIsRefusedByName) {
  v1::Scene scene;
  ASSERT_TRUE(ParseSceneJson(R"({
    "domain": {"resolution": 16},
    "objects": [{"name": "water", "material": "fluid", "box": {"size": {"x": 0.2, "y": 0.2, "z": 0.2}},
                 "transform": {"translation": {"x": 0.5, "y": 0.5, "z": 0.5}}}],
    "colliders": [{"name": "points", "mesh": {"format": "obj", "data": ")" +
                                 Base64("v 0 0 0\nv 1 0 0\nv 0 1 0\n") + R"("}}]
  })", "test", &scene).ok());
  SceneSetup setup;
  std::vector<std::string> warnings;
  const Status s = BuildScene(scene, SceneBuildOptions{}, &setup, &warnings);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << s.ToString();
  EXPECT_NE(s.message().find("colliders[0].mesh"), std::string::npos) << s.message();
}

}  // namespace
}  // namespace mpm
