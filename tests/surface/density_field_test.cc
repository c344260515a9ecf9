// The sparse density splat against a direct evaluation of rho_i = sum_p N(x_p / h - i).
#include "surface/density_field.h"

#include <omp.h>

#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <tuple>

#include <gtest/gtest.h>

#include "surface_test_util.h"

namespace mpm {
namespace {

using testing::BSpline;

// Dense reference in double: every node any particle reaches, keyed by node.
std::map<std::tuple<int, int, int>, double> Reference(const std::vector<Vec3>& x, double h) {
  std::map<std::tuple<int, int, int>, double> rho;
  for (const Vec3& p : x) {
    const Eigen::Vector3d g = p.cast<double>() / h;
    const Eigen::Vector3i base = (g.array() - 0.5).floor().cast<int>();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k) {
          const Eigen::Vector3i n = base + Eigen::Vector3i(i, j, k);
          rho[{n(0), n(1), n(2)}] +=
              BSpline(g(0) - n(0)) * BSpline(g(1) - n(1)) * BSpline(g(2) - n(2));
        }
  }
  return rho;
}

std::vector<Vec3> RandomPositions(int n, double lo, double hi, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(lo, hi);
  std::vector<Vec3> x(n);
  for (Vec3& p : x) p = Vec3(Real(u(rng)), Real(u(rng)), Real(u(rng)));
  return x;
}

TEST(DensityFieldTest, MatchesDirectSumAndIsZeroElsewhere) {
  DensityField field;
  field.Configure(Vec3(1, 0.5, 0.75), 40);  // h = 1/40, 40 x 20 x 30 cells
  EXPECT_NEAR(field.cell_size(), 1.0 / 40, 1e-7);
  const std::vector<Vec3> x = RandomPositions(3000, 0.02, 0.48, 3);
  field.Splat(x);
  const auto ref = Reference(x, field.cell_size());
  double total = 0;
  for (const auto& [n, rho] : ref) {
    EXPECT_NEAR(field.NodeValue({std::get<0>(n), std::get<1>(n), std::get<2>(n)}), rho, 2e-5 * (1 + rho));
    total += rho;
  }
  EXPECT_NEAR(total, 3000, 1e-6 * 3000);  // partition of unity
  // Nodes no particle reaches hold 0, allocated or not.
  for (int i = -3; i < 45; i += 1)
    for (int j : {-2, 0, 1, 19, 20, 21})
      for (int k = -2; k < 33; k += 5)
        if (!ref.count({i, j, k})) {
          EXPECT_EQ(field.NodeValue({i, j, k}), 0.0f);
        }
  // Block maxima bound their values.
  for (int s = 0; s < field.num_blocks(); ++s)
    for (int n = 0; n < kFieldBlockNodes; ++n)
      EXPECT_LE(field.block_values(s)[n], field.block_max(s));
}

TEST(DensityFieldTest, SubsetByIndicesEqualsSplattingTheSubset) {
  DensityField a, b;
  a.Configure(Vec3(1, 1, 1), 32);
  b.Configure(Vec3(1, 1, 1), 32);
  const std::vector<Vec3> x = RandomPositions(2000, 0.1, 0.9, 5);
  std::vector<std::uint32_t> idx;
  std::vector<Vec3> subset;
  for (std::uint32_t i = 0; i < x.size(); i += 3) {
    idx.push_back(i);
    subset.push_back(x[i]);
  }
  a.Splat(x, idx);
  b.Splat(subset);
  ASSERT_EQ(a.num_blocks(), b.num_blocks());
  for (int s = 0; s < a.num_blocks(); ++s) {
    ASSERT_EQ(a.block_coord(s), b.block_coord(s));
    for (int n = 0; n < kFieldBlockNodes; ++n) EXPECT_EQ(a.block_values(s)[n], b.block_values(s)[n]);
  }
}

TEST(DensityFieldTest, BitwiseIdenticalForAnyThreadCountAndReuse) {
  const std::vector<Vec3> x = RandomPositions(20000, 0.05, 0.95, 7);
  const std::vector<Vec3> other = RandomPositions(500, 0.3, 0.6, 8);
  DensityField one, two;
  one.Configure(Vec3(1, 1, 1), 64);
  two.Configure(Vec3(1, 1, 1), 64);
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  one.Splat(x);
  omp_set_num_threads(2);
  two.Splat(other);  // a different field first: reused buffers must not leak into the next
  two.Splat(x);
  omp_set_num_threads(saved);
  ASSERT_EQ(one.num_blocks(), two.num_blocks());
  for (int s = 0; s < one.num_blocks(); ++s) {
    ASSERT_EQ(one.block_coord(s), two.block_coord(s));
    for (int n = 0; n < kFieldBlockNodes; ++n)
      ASSERT_EQ(one.block_values(s)[n], two.block_values(s)[n]);
  }
}

// SplatInOrder (no binning, each block's particles in particle order) gives Splat's blocks in
// Splat's order and, where blocks hold few particles, Splat's values bitwise; where they hold
// many (z-copies), another summation order: the direct sum in double within Splat's own
// accuracy (MatchesDirectSumAndIsZeroElsewhere), not Splat's bits. Both with
// indices, clamped and non-finite positions and a scale, and bitwise the same field for any
// thread count and with reused buffers.
TEST(DensityFieldTest, SplatInOrderIsSplatAndTheSameForAnyThreadCount) {
  const int saved = omp_get_max_threads();
  for (bool dense : {false, true}) {
    // Sparse: about 190 particles per block; dense: about 7,500.
    std::vector<Vec3> x = dense ? RandomPositions(60000, 0.3, 0.7, 14) : RandomPositions(40000, -0.05, 1.05, 11);
    const int resolution = dense ? 16 : 48;
    x[5] = Vec3(std::numeric_limits<Real>::quiet_NaN(), 0.5, 0.5);
    std::vector<std::uint32_t> idx;
    for (std::uint32_t i = 0; i < x.size(); i += 3) idx.push_back(i);
    for (bool subset : {false, true}) {
      DensityField sorted, first, in_order;
      sorted.Configure(Vec3(1, 1, 1), resolution);
      first.Configure(Vec3(1, 1, 1), resolution);
      in_order.Configure(Vec3(1, 1, 1), resolution);
      const std::span<const std::uint32_t> ids = subset ? std::span<const std::uint32_t>(idx) : std::span<const std::uint32_t>();
      omp_set_num_threads(1);
      sorted.Splat(x, ids, nullptr, 0.3f);
      first.SplatInOrder(x, ids, nullptr, 0.3f);
      ASSERT_EQ(sorted.num_blocks(), first.num_blocks());
      double worst = 0;
      for (int s = 0; s < sorted.num_blocks(); ++s) {
        ASSERT_EQ(sorted.block_coord(s), first.block_coord(s));
        for (int n = 0; n < kFieldBlockNodes; ++n) {
          const float a = sorted.block_values(s)[n], b = first.block_values(s)[n];
          if (!dense) {
            ASSERT_EQ(b, a) << "block " << s << " node " << n;
          }
          worst = std::max(worst, std::abs(double(b) - a));
        }
      }
      if (dense) {
        EXPECT_GT(worst, 0) << "the dense field did not go through the z-copies";
        std::vector<Vec3> chosen;
        for (std::size_t i = 0; i < x.size(); ++i)
          if ((!subset || i % 3 == 0) && x[i].allFinite()) chosen.push_back(x[i]);
        for (const auto& [node, rho] : Reference(chosen, first.cell_size()))
          ASSERT_NEAR(first.NodeValue({std::get<0>(node), std::get<1>(node), std::get<2>(node)}), 0.3 * rho,
                      2e-5 * (1 + 0.3 * rho));
      }
      for (int threads : {2, 1, 3}) {
        omp_set_num_threads(threads);
        in_order.SplatInOrder(RandomPositions(700, 0.2, 0.4, 12));  // another field first
        in_order.SplatInOrder(x, ids, nullptr, 0.3f);
        ASSERT_EQ(first.num_blocks(), in_order.num_blocks());
        for (int s = 0; s < first.num_blocks(); ++s) {
          ASSERT_EQ(first.block_coord(s), in_order.block_coord(s));
          ASSERT_EQ(first.block_max(s), in_order.block_max(s));
          ASSERT_EQ(first.block_min(s), in_order.block_min(s));
          for (int n = 0; n < kFieldBlockNodes; ++n)
            ASSERT_EQ(first.block_values(s)[n], in_order.block_values(s)[n]) << threads << " threads";
        }
      }
    }
  }
  omp_set_num_threads(saved);
}

// SplatInOrder's interrupt: one check per run of 2^18 particles and per slab of grid blocks,
// the same number for any thread count; answered true, no field is left.
TEST(DensityFieldTest, SplatInOrderChecksTheSameForAnyThreadCountAndStops) {
  const std::vector<Vec3> x = RandomPositions(600000, 0.1, 0.9, 13);
  const int saved = omp_get_max_threads();
  int calls[2] = {0, 0};
  for (int threads : {1, 2}) {
    omp_set_num_threads(threads);
    DensityField field;
    field.Configure(Vec3(1, 1, 1), 32);
    int& count = calls[threads - 1];
    ASSERT_TRUE(field.SplatInOrder(x, {}, [&] { return ++count < 0; }));
    // Stopped at the second check (the second run of particles): false, empty.
    int seen = 0;
    EXPECT_FALSE(field.SplatInOrder(x, {}, [&] { return ++seen == 2; }));
    EXPECT_EQ(field.num_blocks(), 0);
    EXPECT_EQ(seen, 2);
    // And the field is whole again afterwards: bitwise a fresh field's (nothing of the
    // stopped pass is left in the buffers).
    ASSERT_TRUE(field.SplatInOrder(x));
    DensityField fresh;
    fresh.Configure(Vec3(1, 1, 1), 32);
    ASSERT_TRUE(fresh.SplatInOrder(x));
    ASSERT_GT(field.num_blocks(), 0);
    ASSERT_EQ(field.num_blocks(), fresh.num_blocks());
    for (int s = 0; s < field.num_blocks(); ++s)
      for (int n = 0; n < kFieldBlockNodes; ++n)
        ASSERT_EQ(field.block_values(s)[n], fresh.block_values(s)[n]) << threads << " threads";
  }
  omp_set_num_threads(saved);
  EXPECT_EQ(calls[0], calls[1]);
  EXPECT_GE(calls[0], 3 + 1);  // ceil(600000 / 2^18) runs, then at least one slab
}

TEST(DensityFieldTest, ClampsOutsidePositionsAndSkipsNonFinite) {
  DensityField field;
  field.Configure(Vec3(1, 1, 1), 16);
  const Real nan = std::numeric_limits<Real>::quiet_NaN();
  const Real inf = std::numeric_limits<Real>::infinity();
  const std::vector<Vec3> x = {Vec3(-5, 0.5, 0.5), Vec3(0, 0, 0), Vec3(1, 1, 1), Vec3(2, 3, 1),
                               Vec3(nan, 0.5, 0.5), Vec3(0.5, inf, 0.5)};
  field.Splat(x);
  // (-5, .5, .5) is clamped to (0, .5, .5) and (2, 3, 1) onto the corner (1, 1, 1); the
  // non-finite ones add nothing: total weight 4.
  double total = 0;
  for (int s = 0; s < field.num_blocks(); ++s)
    for (int n = 0; n < kFieldBlockNodes; ++n) total += field.block_values(s)[n];
  EXPECT_NEAR(total, 4.0, 1e-5);
  // A particle at x = 0 reaches node -1 with weight 1/8 per axis.
  EXPECT_FLOAT_EQ(field.NodeValue({-1, -1, -1}), 0.125f * 0.125f * 0.125f);
  EXPECT_FLOAT_EQ(field.NodeValue({17, 17, 17}), 2 * 0.125f * 0.125f * 0.125f);  // two at (1,1,1)
}

}  // namespace
}  // namespace mpm
