// Boundary caps: none for a closed mesh; for open ones, mesh + caps is closed and its winding
// number an integer.
#include "geometry/boundary_caps.h"

#include <algorithm>
#include <random>

#include <gtest/gtest.h>

#include "geometry/winding_number.h"
#include "support/test_meshes.h"

namespace mpm {
namespace {

// mesh + caps as one mesh, the caps' rim vertices mapped back to the mesh's (same position).
TriMesh Joined(const TriMesh& mesh, const TriMesh& caps) {
  TriMesh m = mesh;
  std::vector<int> index;
  for (const Vec3d& v : caps.vertices) {
    const auto it = std::find(mesh.vertices.begin(), mesh.vertices.end(), v);
    index.push_back(it != mesh.vertices.end() ? int(it - mesh.vertices.begin()) : int(m.vertices.size()));
    if (it == mesh.vertices.end()) m.vertices.push_back(v);
  }
  for (const Eigen::Vector3i& t : caps.triangles) m.triangles.emplace_back(index[t(0)], index[t(1)], index[t(2)]);
  return m;
}

// With `manifold`, mesh + caps is also closed by CheckMesh (no edge used by more than two).
void ExpectIntegerWinding(const TriMesh& mesh, const TriMesh& caps, bool manifold) {
  const TriMesh closed = Joined(mesh, caps);
  if (manifold) {
    EXPECT_TRUE(CheckMesh(closed).closed());
  }
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-0.5, 1.5);
  for (int n = 0; n < 200; ++n) {
    const Vec3d p(u(rng), u(rng), u(rng));
    const double w = ExactWindingNumber(closed, p);
    EXPECT_NEAR(w, std::round(w), 1e-9) << p.transpose();
    EXPECT_NEAR(ExactWindingNumber(mesh, p) + ExactWindingNumber(caps, p), w, 1e-9);
  }
}

TEST(BoundaryCapsTest, ClosedMeshHasNone) {
  EXPECT_TRUE(BoundaryCaps(testing::Box()).triangles.empty());
  EXPECT_TRUE(BoundaryCaps(testing::Icosphere(Vec3d::Zero(), 1, 2)).triangles.empty());
}

TEST(BoundaryCapsTest, BoxWithoutAFaceGetsAFan) {
  TriMesh box = testing::Box();
  box.triangles.resize(10);  // no +z face
  const TriMesh caps = BoundaryCaps(box);
  EXPECT_EQ(caps.triangles.size(), 4u);  // one per rim edge, to the rim's centre
  EXPECT_EQ(caps.vertices.size(), 5u);
  EXPECT_TRUE(caps.vertices.back().isApprox(Vec3d(0.5, 0.5, 1)));
  ExpectIntegerWinding(box, caps, true);
}

TEST(BoundaryCapsTest, TwoFacesMissingThenAFlippedTriangle) {
  TriMesh box = testing::Box();
  box.triangles.erase(box.triangles.begin(), box.triangles.begin() + 2);  // no -x face
  box.triangles.resize(box.triangles.size() - 2);                          // no +z face
  ExpectIntegerWinding(box, BoundaryCaps(box), true);
  // A flipped triangle: each of its edges then has net use 2 and gets two cap triangles.
  std::swap(box.triangles[0](1), box.triangles[0](2));
  ExpectIntegerWinding(box, BoundaryCaps(box), false);
}

}  // namespace
}  // namespace mpm
