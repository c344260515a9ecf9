// The sparse grid against a dense reference grid, plus its binning invariants.
#include "core/sparse_grid.h"

#include <algorithm>
#include <random>
#include <set>
#include <tuple>

#include <omp.h>

#include <gtest/gtest.h>

#include "core/bspline_weights.h"
#include "core/constitutive/corotated.h"
#include "core/constitutive/fluid.h"
#include "core/grid_update.h"
#include "core/solver.h"
#include "core/svd3.h"
#include "test_particles.h"

namespace mpm {
namespace {

// A plain dense MLS-MPM substep written as directly as the seed's equations, in double:
// P2G over all particles into (n+1)^3 nodes, grid update, G2P. Fluid and elastic only.
void DenseReferenceStep(const Model& model, double dt, Particles* ps) {
  const int n = model.resolution(0) + 1;
  const double dx = model.dx, inv_dx = 1 / dx;
  std::vector<Eigen::Vector4d> grid(std::size_t(n) * n * n, Eigen::Vector4d::Zero());
  auto at = [&](const Vec3i& i) -> Eigen::Vector4d& { return grid[(std::size_t(i(0)) * n + i(1)) * n + i(2)]; };
  for (std::size_t p = 0; p < ps->size(); ++p) {
    const Material& mat = model.materials[ps->material[p]];
    Mat3 tau;
    if (mat.type == MaterialType::kFluid) {
      tau = fluid::KirchhoffStress(mat.bulk_modulus, ps->j[p]);
    } else {
      ps->f[p] = (Mat3::Identity() + Real(dt) * ps->c[p]) * ps->f[p];
      Mat3 u, v;
      Vec3 sigma;
      Svd3(ps->f[p], &u, &sigma, &v);
      tau = corotated::KirchhoffStress(ps->f[p], u, sigma, v, mat.Mu(), mat.Lambda());
    }
    const Eigen::Matrix3d affine = -dt * 4 * inv_dx * inv_dx * ps->vol0[p] * tau.cast<double>() +
                                   double(ps->mass[p]) * ps->c[p].cast<double>();
    const BSplineStencil s = QuadraticStencil(ps->x[p] * Real(inv_dx));
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k) {
          const Vec3i node = s.base + Vec3i(i, j, k);
          const double w = double(s.w[0][i]) * s.w[1][j] * s.w[2][k];
          const Eigen::Vector3d dpos = (node.cast<double>() * dx - ps->x[p].cast<double>());
          const Eigen::Vector3d mom = double(ps->mass[p]) * ps->v[p].cast<double>() + affine * dpos;
          at(node) += w * Eigen::Vector4d(mom(0), mom(1), mom(2), ps->mass[p]);
        }
  }
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        Eigen::Vector4d& g = at(Vec3i(i, j, k));
        if (g(3) <= 0) continue;
        Vec3 v = (g.head<3>() / g(3) + dt * model.gravity.cast<double>()).cast<Real>();
        const Vec3i idx(i, j, k);
        for (int a = 0; a < 3; ++a) {
          if (idx(a) < model.bound) ApplyWall(model.walls[2 * a], a, 1, v.data());
          if (idx(a) > model.resolution(a) - model.bound)
            ApplyWall(model.walls[2 * a + 1], a, -1, v.data());
        }
        g.head<3>() = v.cast<double>();
      }
  for (std::size_t p = 0; p < ps->size(); ++p) {
    const BSplineStencil s = QuadraticStencil(ps->x[p] * Real(inv_dx));
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k) {
          const Vec3i node = s.base + Vec3i(i, j, k);
          const double w = double(s.w[0][i]) * s.w[1][j] * s.w[2][k];
          const Eigen::Vector3d vi = at(node).head<3>();
          const Eigen::Vector3d dpos = node.cast<double>() * dx - ps->x[p].cast<double>();
          v += w * vi;
          c += 4 * inv_dx * inv_dx * w * vi * dpos.transpose();
        }
    ps->v[p] = v.cast<Real>();
    ps->c[p] = c.cast<Real>();
    if (model.materials[ps->material[p]].type == MaterialType::kFluid)
      ps->j[p] = fluid::UpdateJ(ps->j[p], ps->c[p], Real(dt));
    ps->x[p] += Real(dt) * ps->v[p];
  }
}

Particles MixedParticles(unsigned seed, int n) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(0.15, 0.85), vel(-0.5, 0.5);
  Particles ps;
  const Real vol = std::pow(Real(1) / 64, Real(3));
  for (int i = 0; i < n; ++i)
    ps.Add(Vec3(Real(pos(rng)), Real(pos(rng)), Real(pos(rng))),
           Vec3(Real(vel(rng)), Real(vel(rng)), Real(vel(rng))), vol, vol,
           static_cast<std::uint16_t>(i % 2), 0);
  return ps;
}

TEST(SparseGridTest, MatchesDenseReferenceGrid) {
  Model model;
  model.resolution = Vec3i::Constant(32);
  model.dx = Real(1) / 32;
  Particles sparse = MixedParticles(11, 3000);
  // Particles near the walls too, so the boundary rows are compared.
  for (int i = 0; i < 50; ++i) sparse.x[i](1) = Real(0.07 + 0.001 * i);
  Particles dense = sparse;
  State state;
  state.particles = sparse;
  Workspace ws;
  const double dt = 2e-4;
  for (int step = 0; step < 10; ++step) {
    ASSERT_TRUE(Step(model, dt, &state, &ws).ok());
    DenseReferenceStep(model, dt, &dense);
  }
  double max_dv = 0, max_dx = 0, max_dc = 0;
  for (std::size_t p = 0; p < dense.size(); ++p) {
    max_dv = std::max(max_dv, double((state.particles.v[p] - dense.v[p]).norm()));
    max_dx = std::max(max_dx, double((state.particles.x[p] - dense.x[p]).norm()));
    max_dc = std::max(max_dc, double((state.particles.c[p] - dense.c[p]).norm()));
  }
  std::printf("max |dv| %.3g m/s, |dx| %.3g m, |dC| %.3g 1/s\n", max_dv, max_dx, max_dc);
  // Velocities are O(1 m/s); the sparse grid differs only in summation order and precision.
  EXPECT_LT(max_dv, 1e-4);
  EXPECT_LT(max_dx, 5e-7);  // a few float ulps at |x| ~ 0.85
  EXPECT_LT(max_dc, 1e-2);  // C carries the 4 / dx amplification
}

TEST(SparseGridTest, BinsEveryParticleOnceInIndexOrder) {
  Particles ps = MixedParticles(12, 5000);
  SparseGrid grid;
  grid.Configure(Vec3i::Constant(64));
  grid.Rebuild(ps.x, Real(1) / 64);
  std::vector<int> seen(ps.size(), 0);
  for (const auto& pb : grid.particle_blocks()) {
    for (std::uint32_t i = pb.begin; i < pb.end; ++i) {
      const std::uint32_t p = grid.order()[i];
      ++seen[p];
      if (i > pb.begin) {
        EXPECT_LT(grid.order()[i - 1], p);  // stable within a block
      }
      for (int a = 0; a < 3; ++a)
        EXPECT_EQ(int(std::floor(ps.x[p](a) * 64 - 0.5f)) >> kBlockBits, pb.coord(a));
    }
    // The blocks it scatters into are allocated at the expected coordinates, and every stencil
    // node of every particle lies in an allocated block.
    for (int n = 0; n < 8; ++n) {
      if (pb.neighbor[n] >= 0) {
        EXPECT_EQ(grid.block_coord(pb.neighbor[n]), pb.coord + Vec3i(n >> 2, (n >> 1) & 1, n & 1));
      }
    }
    EXPECT_GE(pb.neighbor[0], 0);
    for (std::uint32_t i = pb.begin; i < pb.end; ++i) {
      const BSplineStencil s = QuadraticStencil(ps.x[grid.order()[i]] * 64.0f);
      for (int n = 0; n < 8; ++n) {
        const Vec3i node = s.base + 2 * Vec3i(n >> 2, (n >> 1) & 1, n & 1);
        const int slot = grid.FindBlock(node);
        ASSERT_GE(slot, 0) << "stencil node " << node.transpose() << " has no block";
        const Vec3i d = grid.block_coord(slot) - pb.coord;
        EXPECT_EQ(pb.neighbor[d(0) * 4 + d(1) * 2 + d(2)], slot);
      }
    }
  }
  for (int s : seen) ASSERT_EQ(s, 1);
}

TEST(SparseGridTest, SourcesAreExactlyTheBlocksThatScatterIntoEachBlock) {
  Particles ps = MixedParticles(13, 5000);
  SparseGrid grid;
  grid.Configure(Vec3i::Constant(64));
  grid.Rebuild(ps.x, Real(1) / 64);
  std::size_t pairs = 0;
  for (int slot = 0; slot < grid.num_blocks(); ++slot)
    for (int n = 0; n < 8; ++n) {
      const int src = grid.sources(slot)[n];
      if (src < 0) continue;
      ++pairs;
      EXPECT_EQ(grid.particle_blocks()[src].neighbor[n], slot);
    }
  std::size_t reached = 0;
  for (const auto& pb : grid.particle_blocks())
    for (int n = 0; n < 8; ++n) reached += pb.neighbor[n] >= 0;
  EXPECT_EQ(pairs, reached);
  EXPECT_LT(reached, 8 * grid.particle_blocks().size());  // not every neighbour is reached
}

// P2G's schedule: layers list each block once, in index order; blocks of different layers of
// one parity reach disjoint grid blocks; the first source of a grid block is its lowest source
// in an even layer, else in the odd one.
TEST(SparseGridTest, LayersAndFirstSourcesFollowTheP2GSchedule) {
  Particles ps = MixedParticles(19, 5000);
  SparseGrid grid;
  grid.Configure(Vec3i::Constant(64));
  grid.Rebuild(ps.x, Real(1) / 64);
  const auto& blocks = grid.particle_blocks();
  std::vector<int> pblock_seen(blocks.size(), 0), slot_seen(grid.num_blocks(), 0);
  std::vector<int> slot_layer_writer(grid.num_blocks(), -1);  // layer whose blocks reach it, per parity
  for (int parity = 0; parity < 2; ++parity) {
    std::fill(slot_layer_writer.begin(), slot_layer_writer.end(), -1);
    for (int x = parity; x < grid.num_layers(); x += 2)
      for (const std::uint32_t b : grid.layer_pblocks(x))
        for (int n = 0; n < 8; ++n) {
          const int slot = blocks[b].neighbor[n];
          if (slot < 0) continue;
          ASSERT_TRUE(slot_layer_writer[slot] < 0 || slot_layer_writer[slot] == x) << "slot " << slot;
          slot_layer_writer[slot] = x;
        }
  }
  for (int x = 0; x < grid.num_layers(); ++x) {
    std::uint32_t particles = 0;
    const auto layer = grid.layer_pblocks(x);
    for (std::size_t i = 0; i < layer.size(); ++i) {
      EXPECT_EQ(blocks[layer[i]].coord(0), x);
      if (i > 0) {
        EXPECT_LT(layer[i - 1], layer[i]);
      }
      ++pblock_seen[layer[i]];
      particles += blocks[layer[i]].end - blocks[layer[i]].begin;
    }
    EXPECT_EQ(grid.layer_particles(x), particles);
    for (const std::uint32_t slot : grid.layer_slots(x)) {
      EXPECT_EQ(grid.block_coord(slot)(0), x);
      ++slot_seen[slot];
    }
  }
  for (int seen : pblock_seen) ASSERT_EQ(seen, 1);
  for (int seen : slot_seen) ASSERT_EQ(seen, 1);
  int written_by_odd = 0;
  for (int slot = 0; slot < grid.num_blocks(); ++slot) {
    int lowest[2] = {-1, -1};
    for (int n = 0; n < 8; ++n) {
      const int src = grid.sources(slot)[n];
      if (src < 0) continue;
      int& l = lowest[blocks[src].coord(0) & 1];
      if (l < 0 || src < l) l = src;
    }
    EXPECT_EQ(grid.first_source(slot), lowest[0] >= 0 ? lowest[0] : lowest[1]);
    written_by_odd += lowest[0] < 0;
  }
  EXPECT_GT(written_by_odd, 0);  // both cases occur
}

TEST(SparseGridTest, AllocatesTheSameBlocksWhateverTheDomainSize) {
  Particles ps = MixedParticles(14, 2000);
  for (auto& x : ps.x) x *= 0.5f;  // keep inside both domains at dx = 1/128
  SparseGrid small, large;
  small.Configure(Vec3i::Constant(128));
  large.Configure(Vec3i::Constant(512));
  small.Rebuild(ps.x, Real(1) / 128);
  large.Rebuild(ps.x, Real(1) / 128);
  EXPECT_EQ(small.num_blocks(), large.num_blocks());
  EXPECT_EQ(small.particle_blocks().size(), large.particle_blocks().size());
  EXPECT_LT(small.num_blocks(), 128 * 128 * 128 / kBlockNodes / 4);
}

TEST(SparseGridTest, RebuildResetsBlocksThatEmptied) {
  SparseGrid grid;
  grid.Configure(Vec3i::Constant(32));
  grid.Rebuild({Vec3(0.2f, 0.2f, 0.2f)}, Real(1) / 32);
  EXPECT_GE(grid.FindBlock(Vec3i(6, 6, 6)), 0);
  grid.Rebuild({Vec3(0.8f, 0.8f, 0.8f)}, Real(1) / 32);
  EXPECT_EQ(grid.FindBlock(Vec3i(6, 6, 6)), -1);
  // Base node 25 = 6 * 4 + 1: the stencil (25..27) stays in block 6 on every axis.
  EXPECT_EQ(grid.num_blocks(), 1);
  grid.Rebuild({Vec3(0.83f, 0.83f, 0.83f)}, Real(1) / 32);  // base 26: reaches block 7 too
  EXPECT_EQ(grid.num_blocks(), 8);
}

TEST(SparseGridTest, RowRangesAreExactlyTheRowsParticlesTouch) {
  Particles ps = MixedParticles(15, 3000);
  SparseGrid grid;
  grid.Configure(Vec3i::Constant(64));
  grid.Rebuild(ps.x, Real(1) / 64);
  for (const auto& pb : grid.particle_blocks()) {
    int lo[3] = {kScatterWidth, kScatterWidth, kScatterWidth}, hi[3] = {0, 0, 0};
    for (std::uint32_t i = pb.begin; i < pb.end; ++i) {
      const BSplineStencil s = QuadraticStencil(ps.x[grid.order()[i]] * 64.0f);
      for (int a = 0; a < 3; ++a) {
        const int local = s.base(a) - pb.coord(a) * kBlockWidth;  // stencil: local .. local + 2
        lo[a] = std::min(lo[a], local);
        hi[a] = std::max(hi[a], local + 3);
      }
    }
    EXPECT_EQ(pb.lo[0], lo[0]);
    EXPECT_EQ(pb.hi[0], hi[0]);
    EXPECT_EQ(pb.lo[1], lo[1]);
    EXPECT_EQ(pb.hi[1], hi[1]);
    for (int a = 0; a < 3; ++a) EXPECT_EQ((pb.reach >> (2 - a)) & 1, hi[a] > kBlockWidth) << a;
  }
}

TEST(SparseGridTest, RebuildIsTheSameForAnyThreadCount) {
  // Unsorted particles: many short runs, some cut where the threads' shares meet.
  Particles ps = MixedParticles(16, 4001);
  SparseGrid one, many;
  one.Configure(Vec3i::Constant(64));
  many.Configure(Vec3i::Constant(64));
  const int threads = omp_get_max_threads();
  // Twice, the second time after a move, so the visit in the previous order is covered too.
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1)
      for (auto& x : ps.x)
        x = (x + Vec3(0.011f, -0.007f, 0.003f)).cwiseMax(Real(0.05)).cwiseMin(Real(0.95));
    omp_set_num_threads(1);
    one.Rebuild(ps.x, Real(1) / 64);
    omp_set_num_threads(3);
    many.Rebuild(ps.x, Real(1) / 64);
  }
  omp_set_num_threads(threads);
  ASSERT_EQ(one.num_blocks(), many.num_blocks());
  ASSERT_EQ(one.particle_blocks().size(), many.particle_blocks().size());
  EXPECT_EQ(one.order(), many.order());
  for (std::size_t b = 0; b < one.particle_blocks().size(); ++b) {
    const auto &x = one.particle_blocks()[b], &y = many.particle_blocks()[b];
    EXPECT_EQ(x.coord, y.coord);
    EXPECT_EQ(x.begin, y.begin);
    EXPECT_EQ(x.end, y.end);
    EXPECT_EQ(x.neighbor, y.neighbor);
    EXPECT_EQ(x.reach, y.reach);
    EXPECT_TRUE(x.lo[0] == y.lo[0] && x.lo[1] == y.lo[1] && x.hi[0] == y.hi[0] && x.hi[1] == y.hi[1]);
  }
  // Every grid slot, the neighbour-only ones too (numbered in block, neighbour order).
  for (int slot = 0; slot < one.num_blocks(); ++slot) {
    EXPECT_EQ(one.block_coord(slot), many.block_coord(slot)) << slot;
    EXPECT_EQ(one.sources(slot), many.sources(slot)) << slot;
    EXPECT_EQ(one.first_source(slot), many.first_source(slot)) << slot;
  }
}

// A second Rebuild visits the particles in the first one's order: blocks are numbered by first
// appearance in it and keep its order within; ResetOrder brings back index order.
TEST(SparseGridTest, RebuildVisitsParticlesInThePreviousOrder) {
  Particles ps = MixedParticles(18, 3000);
  SparseGrid grid;
  grid.Configure(Vec3i::Constant(64));
  grid.Rebuild(ps.x, Real(1) / 64);
  const std::vector<std::uint32_t> previous = grid.order();
  for (std::size_t p = 0; p < ps.size(); ++p)  // some particles change block
    ps.x[p](p % 3) =
        std::clamp(ps.x[p](p % 3) + Real(p % 5 == 0 ? 0.03 : 0.001), Real(0.05), Real(0.95));
  grid.Rebuild(ps.x, Real(1) / 64);
  std::vector<int> rank(ps.size());
  for (std::size_t i = 0; i < previous.size(); ++i) rank[previous[i]] = int(i);
  std::vector<int> seen(ps.size(), 0);
  int first_of_last_block = -1;
  for (const auto& pb : grid.particle_blocks()) {
    ASSERT_LT(pb.begin, pb.end);
    // Blocks in order of their first particle in the previous order.
    EXPECT_LT(first_of_last_block, rank[grid.order()[pb.begin]]);
    first_of_last_block = rank[grid.order()[pb.begin]];
    for (std::uint32_t i = pb.begin; i < pb.end; ++i) {
      const std::uint32_t p = grid.order()[i];
      ++seen[p];
      if (i > pb.begin) {
        EXPECT_LT(rank[grid.order()[i - 1]], rank[p]);
      }
      for (int a = 0; a < 3; ++a)
        EXPECT_EQ(int(std::floor(ps.x[p](a) * 64 - 0.5f)) >> kBlockBits, pb.coord(a));
    }
  }
  for (int s : seen) ASSERT_EQ(s, 1);

  SparseGrid fresh;
  fresh.Configure(Vec3i::Constant(64));
  fresh.Rebuild(ps.x, Real(1) / 64);
  EXPECT_NE(grid.order(), fresh.order());
  grid.ResetOrder();
  grid.Rebuild(ps.x, Real(1) / 64);
  EXPECT_EQ(grid.order(), fresh.order());
}

TEST(SparseGridTest, SpatialOrderSortsBlocksByCoordinateKeepingIndexOrderWithin) {
  Particles ps = MixedParticles(17, 3000);
  SparseGrid grid;
  grid.Configure(Vec3i::Constant(64));
  grid.Rebuild(ps.x, Real(1) / 64);
  std::vector<std::uint32_t> order;
  grid.SpatialOrder(&order);
  ASSERT_EQ(order.size(), ps.size());
  std::vector<std::uint32_t> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t i = 0; i < sorted.size(); ++i) ASSERT_EQ(sorted[i], i);  // a permutation
  auto block_of = [&](std::uint32_t p) {
    const Vec3i b = (ps.x[p] * 64.0f - Vec3::Constant(0.5f)).array().floor().cast<int>() / kBlockWidth;
    return std::make_tuple(b(0), b(1), b(2));
  };
  for (std::size_t i = 1; i < order.size(); ++i) {
    const auto a = block_of(order[i - 1]), b = block_of(order[i]);
    ASSERT_LE(a, b) << "at " << i;
    if (a == b) {
      EXPECT_LT(order[i - 1], order[i]);
    }
  }
  // Re-binning the sorted particles numbers the blocks in that order.
  Particles scratch;
  ps.Permute(order, &scratch);
  grid.ResetOrder();  // indices changed meaning
  grid.Rebuild(ps.x, Real(1) / 64);
  const auto& blocks = grid.particle_blocks();
  for (std::size_t b = 1; b < blocks.size(); ++b) {
    const Vec3i &p = blocks[b - 1].coord, &q = blocks[b].coord;
    EXPECT_LT(std::make_tuple(p(0), p(1), p(2)), std::make_tuple(q(0), q(1), q(2)));
  }
}

}  // namespace
}  // namespace mpm
