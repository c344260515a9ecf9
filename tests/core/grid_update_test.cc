// Tests for the grid update (seed section 2.2): wall behaviours with Coulomb friction, and
// UpdateGrid's momentum-to-velocity conversion, gravity and wall placement on a SparseGrid.
#include "core/grid_update.h"

#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "core/model.h"
#include "core/sparse_grid.h"
#include "core/types.h"

namespace mpm {
namespace {

constexpr double kTol = 1e-6;

Vec3 AfterWall(WallBehavior behavior, Real friction, const Vec3& v) {
  Wall wall;
  wall.behavior = behavior;
  wall.friction = friction;
  Vec3 out = v;
  ApplyWall(wall, /*axis=*/1, /*sign=*/1, out.data());  // the floor: normal +y
  return out;
}

void ExpectVecNear(const Vec3& actual, const Vec3& expected) {
  EXPECT_NEAR((actual - expected).cwiseAbs().maxCoeff(), 0.0, kTol)
      << "actual " << actual.transpose() << ", expected " << expected.transpose();
}

TEST(ApplyWall, StickyZeroesVelocity) {
  ExpectVecNear(AfterWall(WallBehavior::kSticky, 0, Vec3(1, -2, 3)), Vec3::Zero());
  ExpectVecNear(AfterWall(WallBehavior::kSticky, 0, Vec3(1, 2, 3)), Vec3::Zero());
}

TEST(ApplyWall, SlipRemovesNormalComponentOfEitherSign) {
  ExpectVecNear(AfterWall(WallBehavior::kSlip, 0, Vec3(1, -2, 3)), Vec3(1, 0, 3));
  ExpectVecNear(AfterWall(WallBehavior::kSlip, 0, Vec3(1, 2, 3)), Vec3(1, 0, 3));
}

TEST(ApplyWall, SeparateRemovesOnlyVelocityIntoTheWall) {
  ExpectVecNear(AfterWall(WallBehavior::kSeparate, 0, Vec3(1, -2, 3)), Vec3(1, 0, 3));
  // Leaving the wall: untouched, friction included.
  EXPECT_EQ(AfterWall(WallBehavior::kSeparate, 0, Vec3(1, 2, 3)), Vec3(1, 2, 3));
  EXPECT_EQ(AfterWall(WallBehavior::kSeparate, 5, Vec3(1, 2, 3)), Vec3(1, 2, 3));
}

TEST(ApplyWall, CoulombFrictionReducesTangentialSpeed) {
  // vt = (3, 0, 4), |vt| = 5, vn = -2, mu = 0.5: new |vt| = 5 - 1 = 4, same direction.
  for (const WallBehavior b : {WallBehavior::kSeparate, WallBehavior::kSlip}) {
    ExpectVecNear(AfterWall(b, Real(0.5), Vec3(3, -2, 4)), Vec3(3, 0, 4) * Real(0.8));
  }
  // Slip also removes a separating normal speed, and friction acts on it: vn = +2.
  ExpectVecNear(AfterWall(WallBehavior::kSlip, Real(0.5), Vec3(3, 2, 4)),
                Vec3(3, 0, 4) * Real(0.8));
}

TEST(ApplyWall, CoulombFrictionStopsButNeverReversesTangentialMotion) {
  // mu |vn| = 2 * 3 = 6 > |vt| = 5: full stop.
  ExpectVecNear(AfterWall(WallBehavior::kSeparate, 2, Vec3(3, -3, 4)), Vec3::Zero());
  ExpectVecNear(AfterWall(WallBehavior::kSlip, 2, Vec3(3, -3, 4)), Vec3::Zero());
  // No tangential motion: stays finite and zero.
  ExpectVecNear(AfterWall(WallBehavior::kSeparate, 1, Vec3(0, -3, 0)), Vec3::Zero());
}

// A 16^3 domain, dx = 1/16, bound 3: wall nodes have index < 3 or > 13 on an axis.
Model SmallModel() {
  Model model;
  model.resolution = Vec3i(16, 16, 16);
  model.dx = Real(1) / 16;
  model.bound = 3;
  return model;
}

// A grid allocated around one particle at `x_grid` (grid units); nodes zeroed.
SparseGrid GridAround(const Model& model, const Vec3& x_grid) {
  SparseGrid grid;
  grid.Configure(model.resolution);
  grid.Rebuild(std::vector<Vec3>{x_grid * model.dx}, model.dx);
  for (int slot = 0; slot < grid.num_blocks(); ++slot)
    for (int n = 0; n < kBlockNodes; ++n) grid.block_nodes(slot)[n] = GridNode{{0, 0, 0}, 0};
  return grid;
}

GridNode* Node(SparseGrid* grid, const Vec3i& idx) {
  const int slot = grid->FindBlock(idx);
  if (slot < 0) return nullptr;
  const Vec3i local = idx - grid->block_coord(slot) * kBlockWidth;
  return grid->block_nodes(slot) + NodeInBlock(local(0), local(1), local(2));
}

// Sets a node's momentum from a velocity and mass.
void SetNode(SparseGrid* grid, const Vec3i& idx, const Vec3& v, Real m) {
  GridNode* node = Node(grid, idx);
  ASSERT_NE(node, nullptr) << "node " << idx.transpose() << " not allocated";
  node->v[0] = v(0) * m;
  node->v[1] = v(1) * m;
  node->v[2] = v(2) * m;
  node->m = m;
}

Vec3 Velocity(SparseGrid* grid, const Vec3i& idx) {
  const GridNode* node = Node(grid, idx);
  return Vec3(node->v[0], node->v[1], node->v[2]);
}

TEST(UpdateGrid, InteriorNodeGetsMomentumOverMassPlusGravity) {
  const Model model = SmallModel();
  const Real dt = Real(1e-3);
  // Base node (7, 7, 7): blocks 1 and 2 per axis, nodes 4..11 allocated.
  SparseGrid grid = GridAround(model, Vec3(8, 8, 8));
  const Vec3i idx(6, 9, 5);
  GridNode* node = Node(&grid, idx);
  ASSERT_NE(node, nullptr);
  node->v[0] = Real(0.3);
  node->v[1] = Real(-0.6);
  node->v[2] = Real(1.2);
  node->m = Real(0.5);
  UpdateGrid(model, dt, &grid);
  ExpectVecNear(Velocity(&grid, idx), Vec3(0.6, -1.2, 2.4) + dt * model.gravity);
  EXPECT_EQ(node->m, Real(0.5)) << "mass must be left as is";
}

TEST(UpdateGrid, MasslessNodeGetsZeroVelocity) {
  const Model model = SmallModel();
  SparseGrid grid = GridAround(model, Vec3(8, 8, 8));
  GridNode* node = Node(&grid, Vec3i(6, 6, 6));
  ASSERT_NE(node, nullptr);
  node->v[0] = 1;
  node->v[1] = 2;
  node->v[2] = 3;
  node->m = 0;
  UpdateGrid(model, Real(1e-3), &grid);
  EXPECT_EQ(Velocity(&grid, Vec3i(6, 6, 6)), Vec3::Zero());
  // Untouched massless nodes stay zero: no gravity without mass.
  EXPECT_EQ(Velocity(&grid, Vec3i(10, 10, 10)), Vec3::Zero());
}

TEST(UpdateGrid, FloorNodesStopDownwardVelocityUnderDefaultSeparateWall) {
  const Model model = SmallModel();
  ASSERT_EQ(model.walls[kYMin].behavior, WallBehavior::kSeparate);
  const Real dt = Real(1e-3);
  // Base node (7, 0, 7): y blocks 0 and 1, nodes y = 0..7 allocated.
  SparseGrid grid = GridAround(model, Vec3(8, 1, 8));
  const Vec3 down(1, -2, 0.5);
  const Vec3 up(1, 2, 0.5);
  SetNode(&grid, Vec3i(6, 0, 6), down, 1);
  SetNode(&grid, Vec3i(6, 2, 6), down, 1);  // y = bound - 1: last floor node
  SetNode(&grid, Vec3i(6, 3, 6), down, 1);  // y = bound: interior
  SetNode(&grid, Vec3i(8, 1, 8), up, 1);    // separating from the floor
  UpdateGrid(model, dt, &grid);
  ExpectVecNear(Velocity(&grid, Vec3i(6, 0, 6)), Vec3(1, 0, 0.5));
  ExpectVecNear(Velocity(&grid, Vec3i(6, 2, 6)), Vec3(1, 0, 0.5));
  ExpectVecNear(Velocity(&grid, Vec3i(6, 3, 6)), down + dt * model.gravity);
  ExpectVecNear(Velocity(&grid, Vec3i(8, 1, 8)), up + dt * model.gravity);
}

TEST(UpdateGrid, HighSideWallStartsAboveResolutionMinusBound) {
  Model model = SmallModel();
  model.gravity.setZero();
  const Real dt = Real(1e-3);
  // Base node (14, 7, 7): x blocks 3 and 4, nodes x = 12..19 allocated (the domain ends at 16).
  SparseGrid grid = GridAround(model, Vec3(15, 8, 8));
  const Vec3 out(2, 1, -1);  // +x: into the x+ wall
  const Vec3 in(-2, 1, -1);  // -x: away from it
  SetNode(&grid, Vec3i(13, 6, 6), out, 1);  // x = resolution - bound: interior
  SetNode(&grid, Vec3i(14, 6, 6), out, 1);  // first wall node
  SetNode(&grid, Vec3i(16, 6, 6), out, 1);  // last node of the domain
  SetNode(&grid, Vec3i(15, 6, 6), in, 1);
  UpdateGrid(model, dt, &grid);
  ExpectVecNear(Velocity(&grid, Vec3i(13, 6, 6)), out);
  ExpectVecNear(Velocity(&grid, Vec3i(14, 6, 6)), Vec3(0, 1, -1));
  ExpectVecNear(Velocity(&grid, Vec3i(16, 6, 6)), Vec3(0, 1, -1));
  ExpectVecNear(Velocity(&grid, Vec3i(15, 6, 6)), in);
}

TEST(UpdateGrid, UsesEachFacesOwnWall) {
  Model model = SmallModel();
  model.gravity.setZero();
  model.walls[kXMin].behavior = WallBehavior::kSticky;
  model.walls[kYMin].behavior = WallBehavior::kSlip;
  // Base node (2, 2, 7) reaches the +1 block on every axis: nodes x, y = 0..7 allocated.
  SparseGrid grid = GridAround(model, Vec3(3, 3, 8));
  SetNode(&grid, Vec3i(1, 6, 6), Vec3(1, 2, 3), 1);  // x- wall only: sticky
  SetNode(&grid, Vec3i(6, 1, 6), Vec3(1, 2, 3), 1);  // y- wall only: slip, removes +y too
  SetNode(&grid, Vec3i(6, 6, 6), Vec3(1, 2, 3), 1);  // interior
  UpdateGrid(model, Real(1e-3), &grid);
  ExpectVecNear(Velocity(&grid, Vec3i(1, 6, 6)), Vec3::Zero());
  ExpectVecNear(Velocity(&grid, Vec3i(6, 1, 6)), Vec3(1, 0, 3));
  ExpectVecNear(Velocity(&grid, Vec3i(6, 6, 6)), Vec3(1, 2, 3));
}

TEST(UpdateGrid, CornerNodeGetsEveryAdjacentWall) {
  Model model = SmallModel();
  model.gravity.setZero();
  SparseGrid grid = GridAround(model, Vec3(3, 3, 8));
  SetNode(&grid, Vec3i(1, 2, 6), Vec3(-1, -2, 3), 1);
  UpdateGrid(model, Real(1e-3), &grid);
  ExpectVecNear(Velocity(&grid, Vec3i(1, 2, 6)), Vec3(0, 0, 3));
}

// The grid update equals its own momentum-to-velocity step (run with no wall nodes) followed
// by ApplyWall per node and face (x-, x+, y-, y+, z-, z+), bit for bit, for every frictionless
// behaviour on every face (walls with friction take ApplyWall itself, node by node), on random
// nodes of blocks at the domain's corners.
TEST(UpdateGrid, EqualsApplyWallPerNodeForEveryBehaviour) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<Real> u(-2, 2), m(0.5f, 2);
  const WallBehavior kinds[] = {WallBehavior::kSticky, WallBehavior::kSlip, WallBehavior::kSeparate};
  for (int shift = 0; shift < 3; ++shift) {
    Model model = SmallModel();
    for (int f = 0; f < 6; ++f) model.walls[f] = Wall{kinds[(f + shift) % 3], 0};
    Model no_walls = model;
    no_walls.bound = 0;
    // Particles at two opposite corners: blocks touching all six faces' slabs.
    SparseGrid grid, reference;
    for (SparseGrid* g : {&grid, &reference}) {
      g->Configure(model.resolution);
      g->Rebuild({Vec3(1.2f, 1.3f, 1.1f) * model.dx, Vec3(14.6f, 14.7f, 14.8f) * model.dx}, model.dx);
    }
    ASSERT_EQ(grid.num_blocks(), reference.num_blocks());
    for (int slot = 0; slot < grid.num_blocks(); ++slot)
      for (int n = 0; n < kBlockNodes; ++n)
        grid.block_nodes(slot)[n] = reference.block_nodes(slot)[n] =
            GridNode{{u(rng), u(rng), u(rng)}, n % 5 == 0 ? Real(0) : m(rng)};
    const Real dt = 1e-3f;
    UpdateGrid(model, dt, &grid);
    UpdateGrid(no_walls, dt, &reference);
    int walled = 0;
    for (int slot = 0; slot < grid.num_blocks(); ++slot)
      for (int n = 0; n < kBlockNodes; ++n) {
        GridNode expected = reference.block_nodes(slot)[n];
        const Vec3i idx = grid.block_coord(slot) * kBlockWidth +
                          Vec3i(n / (kBlockWidth * kBlockWidth), (n / kBlockWidth) % kBlockWidth, n % kBlockWidth);
        for (int a = 0; a < 3; ++a) {
          if (idx(a) < model.bound) ApplyWall(model.walls[2 * a], a, 1, expected.v), ++walled;
          if (idx(a) > model.resolution(a) - model.bound)
            ApplyWall(model.walls[2 * a + 1], a, -1, expected.v), ++walled;
        }
        const GridNode& got = grid.block_nodes(slot)[n];
        for (int a = 0; a < 3; ++a)
          ASSERT_EQ(got.v[a], expected.v[a]) << "node " << idx.transpose() << " axis " << a;
        ASSERT_EQ(got.m, expected.m);
      }
    EXPECT_GT(walled, 100);
  }
}

}  // namespace
}  // namespace mpm
