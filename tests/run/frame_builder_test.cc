// FrameBuilder: rows in the scene's particle order, MATERIAL ids indexing the distinct
// materials in object order, and the scene's mesh smoothing applied; the colliders shown in
// frames, each at the frame's time.
#include "run/frame_builder.h"

#include <gtest/gtest.h>

#include "core/solver.h"
#include "scene/scene_builder.h"
#include "support/test_meshes.h"
#include "support/test_scenes.h"
#include "surface/collider_surface.h"

namespace mpm {
namespace {

SceneSetup Build(const test::SceneSpec& spec, int smoothing) {
  v1::Scene scene = test::MakeScene(spec);
  if (smoothing > 0) scene.mutable_output()->set_mesh_smoothing(smoothing);
  SceneSetup setup;
  std::vector<std::string> warnings;
  EXPECT_TRUE(BuildScene(scene, SceneBuildOptions{}, &setup, &warnings).ok());
  return setup;
}

test::SceneSpec ThreeBoxes() {
  test::SceneSpec spec;
  spec.boxes = {test::BoxSpec{"a", "elastic", 0.15, 0.25, 0.5, 0.5},
                test::BoxSpec{"b", "fluid", 0.15, 0.5, 0.5, 0.5},
                test::BoxSpec{"c", "elastic", 0.15, 0.75, 0.5, 0.5}};
  spec.attributes = {v1::Output::MATERIAL, v1::Output::OBJECT};
  spec.meshing = true;
  return spec;
}

TEST(FrameBuilderTest, RowsInSceneOrderAndMaterialIdsIndexDistinctMaterials) {
  SceneSetup scene = Build(ThreeBoxes(), 0);
  const Particles initial = scene.state.particles;  // original order (id == index)
  Workspace ws;
  ASSERT_TRUE(AdvanceFrame(scene.model, &scene.state, &ws).ok());  // re-sorts by block
  FrameBuilder builder(scene);
  Frame frame;
  builder.Build(scene.state, &frame);
  const Particles& p = scene.state.particles;
  ASSERT_EQ(frame.object.size(), p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_EQ(frame.positions[3 * p.id[i] + 1], static_cast<float>(p.x[i].y()));
    EXPECT_EQ(frame.object[p.id[i]], initial.object[p.id[i]]);
    // a, c: "elastic" (0); b: "fluid" (1).
    EXPECT_EQ(frame.material[p.id[i]], p.object[i] == 1 ? 1 : 0);
  }
  EXPECT_EQ(frame.meshes.size(), 3u);
}

TEST(FrameBuilderTest, AppliesTheScenesMeshSmoothing) {
  SceneSetup plain = Build(ThreeBoxes(), 0), smooth = Build(ThreeBoxes(), 10);
  EXPECT_EQ(smooth.output.mesh_smoothing, 10);
  Frame a, b;
  FrameBuilder(plain).Build(plain.state, &a);
  FrameBuilder(smooth).Build(smooth.state, &b);
  ASSERT_EQ(a.meshes[0].vertices.size(), b.meshes[0].vertices.size());  // Taubin moves vertices
  ASSERT_EQ(a.meshes[0].triangles, b.meshes[0].triangles);
  double moved = 0;
  for (std::size_t v = 0; v < a.meshes[0].vertices.size(); ++v)
    moved += (a.meshes[0].vertices[v] - b.meshes[0].vertices[v]).norm();
  EXPECT_GT(moved, 0);
}

// ThreeBoxes without meshing, with a box collider moving at v, a floor plane at y = 0.1 and a
// sphere that is not shown.
SceneSetup WithColliders(const Vec3d& v) {
  test::SceneSpec spec = ThreeBoxes();
  spec.meshing = false;
  v1::Scene scene = test::MakeScene(spec);
  v1::Collider* box = scene.add_colliders();
  box->set_name("pusher");
  box->mutable_box()->mutable_size()->set_x(0.1);
  box->mutable_box()->mutable_size()->set_y(0.1);
  box->mutable_box()->mutable_size()->set_z(0.1);
  box->mutable_transform()->mutable_translation()->set_x(0.85);
  box->mutable_transform()->mutable_translation()->set_y(0.5);
  box->mutable_transform()->mutable_translation()->set_z(0.5);
  box->mutable_motion()->mutable_velocity()->set_x(v.x());
  box->mutable_motion()->mutable_velocity()->set_y(v.y());
  box->mutable_motion()->mutable_velocity()->set_z(v.z());
  v1::Collider* hidden = scene.add_colliders();
  hidden->set_name("hidden");
  hidden->mutable_sphere()->set_radius(0.05);
  hidden->mutable_transform()->mutable_translation()->set_x(0.5);
  hidden->mutable_transform()->mutable_translation()->set_y(0.9);
  hidden->mutable_transform()->mutable_translation()->set_z(0.5);
  hidden->set_output_mesh(false);
  v1::Collider* floor = scene.add_colliders();
  floor->set_name("floor");
  floor->mutable_plane()->mutable_point()->set_y(0.1);
  floor->mutable_plane()->mutable_normal()->set_y(1);
  SceneSetup setup;
  std::vector<std::string> warnings;
  const Status s = BuildScene(scene, SceneBuildOptions{}, &setup, &warnings);
  EXPECT_TRUE(s.ok()) << s.ToString();
  return setup;
}

TEST(FrameBuilderTest, ShownCollidersMoveWithTheirMotionInEveryFrame) {
  const Vec3d v(-0.5, 0.25, 0);
  SceneSetup scene = WithColliders(v);
  FrameBuilder builder(scene);
  Frame first;
  ASSERT_TRUE(builder.Build(scene.state, &first).ok());
  ASSERT_EQ(first.collider_meshes.size(), 2u);  // pusher, floor; not the hidden sphere
  EXPECT_TRUE(first.meshes.empty());           // no meshing: colliders only
  const SurfaceMesh& box0 = first.collider_meshes[0];
  ASSERT_EQ(box0.vertices.size(), 24u);
  ASSERT_EQ(box0.triangles.size(), 12u);
  for (const Eigen::Vector3f& x : box0.vertices)
    EXPECT_TRUE(((x - Eigen::Vector3f(0.85f, 0.5f, 0.5f)).cwiseAbs() - Eigen::Vector3f::Constant(0.05f))
                    .isZero(1e-6f));
  ASSERT_EQ(first.checksums.collider_meshes.size(), 2u);
  const Vec3 extent = scene.model.Extent();
  Workspace ws;
  for (int k = 1; k <= 3; ++k) {
    ASSERT_TRUE(AdvanceFrame(scene.model, &scene.state, &ws).ok());
    Frame frame;
    ASSERT_TRUE(builder.Build(scene.state, &frame).ok());
    ASSERT_EQ(frame.collider_meshes.size(), 2u);
    const SurfaceMesh& box = frame.collider_meshes[0];
    ASSERT_EQ(box.vertices.size(), box0.vertices.size());
    EXPECT_EQ(box.triangles, box0.triangles);
    EXPECT_EQ(box.normals, box0.normals);  // translation only
    const Eigen::Vector3f shift = (v * frame.time).cast<float>();
    for (std::size_t i = 0; i < box.vertices.size(); ++i)
      EXPECT_TRUE(box.vertices[i].isApprox(box0.vertices[i] + shift, 1e-5f)) << "frame " << k << " vertex " << i;
    // The floor: the square y = 0.1 across the whole domain, facing up.
    const SurfaceMesh& floor = frame.collider_meshes[1];
    ASSERT_EQ(floor.vertices.size(), 4u);
    EXPECT_EQ(floor.triangles.size(), 2u);
    for (const Eigen::Vector3f& x : floor.vertices) {
      EXPECT_NEAR(x.y(), 0.1, 1e-6);
      EXPECT_TRUE(x.x() == 0 || x.x() == float(extent.x()));
      EXPECT_TRUE(x.z() == 0 || x.z() == float(extent.z()));
    }
    for (const Eigen::Vector3f& n : floor.normals) EXPECT_EQ(n, Eigen::Vector3f(0, 1, 0));
  }
}

TEST(FrameBuilderTest, MeshColliderIsItsPlacedMeshMovedByItsPose) {
  // A setup by hand (the field plays no part in the surface): a unit-cube mesh at [0.2, 0.4]^3
  // turning about +y through its centre at 1 rad/s.
  SceneSetup scene;
  scene.model.resolution = Vec3i(16, 16, 16);
  scene.model.dx = Real(1.0 / 16);
  Collider c;
  c.shape = ColliderShape::kMesh;
  c.centre = Vec3d::Constant(0.3);
  c.rest_bounds = Eigen::AlignedBox3d(Vec3d::Constant(0.2), Vec3d::Constant(0.4));
  c.motion.angular_velocity = Vec3d(0, 1, 0);
  scene.model.colliders = {c};
  scene.collider_names = {"cube"};
  scene.collider_output = {true};
  scene.collider_meshes = {testing::Box(Vec3d::Constant(0.2), Vec3d::Constant(0.4))};
  FrameBuilder builder(scene);
  const double t = 0.5;
  scene.state.time = t;
  Frame frame;
  ASSERT_TRUE(builder.Build(scene.state, &frame).ok());
  ASSERT_EQ(frame.collider_meshes.size(), 1u);
  const SurfaceMesh& m = frame.collider_meshes[0];
  const TriMesh& rest = scene.collider_meshes[0];
  ASSERT_EQ(m.vertices.size(), rest.vertices.size());
  ASSERT_EQ(m.triangles.size(), rest.triangles.size());
  const Eigen::Matrix3d r = Eigen::AngleAxisd(t, Vec3d::UnitY()).toRotationMatrix();
  const SurfaceMesh rest_surface = MeshSurface(rest.vertices, rest.triangles);
  for (std::size_t i = 0; i < rest.vertices.size(); ++i) {
    const Vec3d want = c.centre + r * (rest.vertices[i] - c.centre);
    EXPECT_TRUE(m.vertices[i].isApprox(want.cast<float>(), 1e-5f)) << "vertex " << i;
    // Normals: the rest surface's (area-weighted, pointing out of the corner), turned.
    const Vec3d n = r * rest_surface.normals[i].cast<double>();
    EXPECT_TRUE(m.normals[i].isApprox(n.cast<float>(), 1e-5f)) << "normal " << i;
    EXPECT_GT(rest_surface.normals[i].cast<double>().dot(rest.vertices[i] - c.centre), 0);
  }
}

}  // namespace
}  // namespace mpm
