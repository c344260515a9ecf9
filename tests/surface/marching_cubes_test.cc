// Marching cubes on splatted fields: exact counts for tiny inputs, closure and manifoldness on
// random fields full of ambiguous faces and exact-iso nodes, determinism across threads.
#include "surface/marching_cubes.h"

#include <omp.h>

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "surface_test_util.h"

namespace mpm {
namespace {

constexpr float kIso = 0.125f;

struct Result {
  SurfaceMesh mesh;
  testing::Topology topo;
};

Result Mesh(const std::vector<Vec3>& x, int resolution, float iso = kIso) {
  DensityField field;
  field.Configure(Vec3(1, 1, 1), resolution);
  field.Splat(x);
  MarchingCubes mc;
  Result r;
  mc.Extract(field, iso, &r.mesh);
  r.topo = testing::Analyse(r.mesh);
  return r;
}

void ExpectClosedSphere(const Result& r) {
  EXPECT_TRUE(r.topo.closed_manifold());
  EXPECT_EQ(r.topo.check.boundary_edges, 0u);
  EXPECT_EQ(r.topo.check.non_manifold_edges, 0u);
  EXPECT_EQ(r.topo.misoriented, 0u);
  EXPECT_EQ(r.topo.euler, 2);
  EXPECT_EQ(r.topo.duplicates, 0u);
  EXPECT_EQ(r.topo.unused, 0u);
  EXPECT_GT(r.topo.check.signed_volume, 0);
  ASSERT_EQ(r.mesh.normals.size(), r.mesh.vertices.size());
  for (const auto& n : r.mesh.normals) EXPECT_NEAR(n.norm(), 1.0f, 1e-5f);
}

// Smallest distance from a vertex to a grid node, in cells.
double MinNodeDistance(const SurfaceMesh& m, double h) {
  double d = 1;
  for (const auto& v : m.vertices) {
    const Eigen::Vector3d g = v.cast<double>() / h;
    d = std::min(d, (g - g.array().round().matrix()).norm());
  }
  return d;
}

TEST(MarchingCubesTest, SingleParticleOnANodeGivesAnOctahedron) {
  // At node (8, 8, 8) of a 16^3 grid: rho = 0.75^3 = 0.42 there, 0.75^2 * 0.125 = 0.07 at its
  // six neighbours and less elsewhere, so one node is inside: its 6 edges are crossed (6
  // vertices) and each of the 8 cells around it has one inside corner (one triangle each).
  const Result r = Mesh({Vec3(0.5, 0.5, 0.5)}, 16);
  EXPECT_EQ(r.mesh.vertices.size(), 6u);
  EXPECT_EQ(r.mesh.triangles.size(), 8u);
  ExpectClosedSphere(r);
  for (const auto& v : r.mesh.vertices) {
    const Eigen::Vector3f d = v - Eigen::Vector3f::Constant(0.5f);
    // Where rho^(1/3) interpolated linearly from the node (0.75) to the neighbour (0.0703^(1/3))
    // reaches 0.125^(1/3) = 0.5.
    EXPECT_NEAR(d.norm(), (0.75 - 0.5) / (0.75 - std::cbrt(0.0703125)) / 16, 1e-6);
  }
}

TEST(MarchingCubesTest, ParticleAtACellCentreHasEightNodesExactlyAtIso) {
  // At a cell centre the weights are (0.5, 0.5, 0) per axis: the cell's 8 corners get exactly
  // 0.125 = iso, which counts as inside. A 2x2x2 block of inside nodes: 8 x 3 = 24 crossed
  // edges (vertices); cells: 6 face neighbours with 4 inside corners (2 triangles each), 12
  // edge neighbours with 2 (2 each), 8 corner neighbours with 1 (1 each): 12 + 24 + 8 = 44.
  // The vertices would all sit on the nodes (t = 1): the margin keeps them apart.
  const Result r = Mesh({Vec3(8.5f / 16, 8.5f / 16, 8.5f / 16)}, 16);
  EXPECT_EQ(r.mesh.vertices.size(), 24u);
  EXPECT_EQ(r.mesh.triangles.size(), 44u);
  ExpectClosedSphere(r);
  EXPECT_GE(MinNodeDistance(r.mesh, 1.0 / 16), 0.5 * MarchingCubes::kEdgeMargin);
  EXPECT_LE(MinNodeDistance(r.mesh, 1.0 / 16), 2.0 * MarchingCubes::kEdgeMargin);
}

TEST(MarchingCubesTest, TinyBoxOfParticlesHasExactCounts) {
  // Particles on the 3x3x3 nodes (10..12)^3 of a 32^3 grid. Inside: the 27 nodes (>= 0.42)
  // and the 6 nodes in front of the face centres, e.g. (9, 11, 11): only the x = 10 layer
  // reaches it, with weight 0.125 x (sum over 3 nodes of the full 1D stencil = 1) x 1 =
  // 0.125 exactly = iso. The other outside nodes stay below: (9, 10, 11) gets 0.125 x 0.875
  // x 1 = 0.109. Crossed edges: 6 x 9 = 54 around the cube, each bump replaces one by its
  // other 5: 54 + 6 x 4 = 78 vertices. The surface is one sphere: F = 2 V - 4 = 152.
  std::vector<Vec3> x;
  for (int i = 10; i <= 12; ++i)
    for (int j = 10; j <= 12; ++j)
      for (int k = 10; k <= 12; ++k) x.push_back(Vec3(Real(i), Real(j), Real(k)) / Real(32));
  const Result r = Mesh(x, 32);
  EXPECT_EQ(r.mesh.vertices.size(), 78u);
  EXPECT_EQ(r.mesh.triangles.size(), 152u);
  ExpectClosedSphere(r);
}

// Faces of cells with inside corners on one diagonal only, over the nodes [lo, hi)^3.
int CountAmbiguousFaces(const DensityField& f, float iso, int lo, int hi) {
  int count = 0;
  auto in = [&](int i, int j, int k) { return f.NodeValue({i, j, k}) >= iso; };
  for (int i = lo; i < hi; ++i)
    for (int j = lo; j < hi; ++j)
      for (int k = lo; k < hi; ++k) {
        const bool c = in(i, j, k);
        count += c == in(i + 1, j + 1, k) && c != in(i + 1, j, k) && c != in(i, j + 1, k);
        count += c == in(i + 1, j, k + 1) && c != in(i + 1, j, k) && c != in(i, j, k + 1);
        count += c == in(i, j + 1, k + 1) && c != in(i, j + 1, k) && c != in(i, j, k + 1);
      }
  return count;
}

TEST(MarchingCubesTest, RandomFieldsWithAmbiguousFacesStayClosed) {
  int ambiguous = 0;
  for (unsigned seed = 1; seed <= 6; ++seed) {
    std::mt19937 rng(seed);
    std::vector<Vec3> x;
    if (seed % 2) {
      // Sparse uniform particles: rho near iso everywhere, many saddles.
      std::uniform_real_distribution<double> u(0.2, 0.8);
      for (int p = 0; p < 3000; ++p) x.push_back(Vec3(Real(u(rng)), Real(u(rng)), Real(u(rng))));
    } else {
      // Particles at random cell centres of a 48^3 grid: node values are multiples of 0.125,
      // so many equal iso exactly, and checkerboard patterns are frequent.
      std::uniform_int_distribution<int> cell(12, 35);
      for (int p = 0; p < 2500; ++p)
        x.push_back(Vec3(Real(cell(rng) + 0.5), Real(cell(rng) + 0.5), Real(cell(rng) + 0.5)) / Real(48));
    }
    for (float iso : {0.125f, 0.2f, 0.3f}) {
      DensityField field;
      field.Configure(Vec3(1, 1, 1), 48);
      field.Splat(x);
      SurfaceMesh mesh;
      MarchingCubes mc;
      mc.Extract(field, iso, &mesh);
      ambiguous += CountAmbiguousFaces(field, iso, 6, 42);
      const testing::Topology t = testing::Analyse(mesh);
      ASSERT_GT(mesh.triangles.size(), 100u);
      EXPECT_TRUE(t.closed_manifold()) << "seed " << seed << " iso " << iso;
      EXPECT_EQ(t.check.boundary_edges, 0u);
      EXPECT_EQ(t.check.non_manifold_edges, 0u);
      EXPECT_EQ(t.check.degenerate_triangles, 0u);
      EXPECT_EQ(t.misoriented, 0u);
      EXPECT_EQ(t.euler % 2, 0) << "seed " << seed << " iso " << iso;
      EXPECT_EQ(t.duplicates, 0u);
      EXPECT_EQ(t.unused, 0u);
      EXPECT_GT(t.check.signed_volume, 0);
      for (const auto& n : mesh.normals) ASSERT_NEAR(n.norm(), 1.0f, 1e-5f);
    }
  }
  EXPECT_GT(ambiguous, 1000);  // the rule for ambiguous faces was exercised
}

TEST(MarchingCubesTest, IdenticalForAnyThreadCountAndReuse) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.1, 0.9);
  std::vector<Vec3> x(40000);
  for (Vec3& p : x) p = Vec3(Real(u(rng)), Real(u(rng)), Real(u(rng)));
  DensityField field;
  field.Configure(Vec3(1, 1, 1), 80);
  field.Splat(x);
  const int saved = omp_get_max_threads();
  SurfaceMesh one, two;
  MarchingCubes mc1, mc2;
  omp_set_num_threads(1);
  mc1.Extract(field, 0.3f, &one);
  omp_set_num_threads(2);
  mc2.Extract(field, 0.9f, &two);  // different surface first: stale buffers must not matter
  mc2.Extract(field, 0.3f, &two);
  omp_set_num_threads(saved);
  ASSERT_GT(one.triangles.size(), 1000u);
  EXPECT_EQ(one.vertices, two.vertices);
  EXPECT_EQ(one.normals, two.normals);
  EXPECT_EQ(one.triangles, two.triangles);
}

}  // namespace
}  // namespace mpm
