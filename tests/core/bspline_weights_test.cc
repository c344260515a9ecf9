// Tests for mpm::QuadraticStencil: stencil placement, partition of unity, zero first moment and
// exact weights at known positions (seed section 2.1, quadratic B-spline kernel); and for
// QuadraticStencils, the same stencils for a batch of positions at once.
#include "core/bspline_weights.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/types.h"

namespace mpm {
namespace {

constexpr double kTol = 1e-6;

TEST(QuadraticStencil, RandomPositionsSatisfyKernelIdentities) {
  std::mt19937 rng(20240517);
  std::uniform_real_distribution<Real> dist(Real(0.5), Real(127.5));
  for (int n = 0; n < 10000; ++n) {
    const Vec3 x(dist(rng), dist(rng), dist(rng));
    const BSplineStencil s = QuadraticStencil(x);
    for (int a = 0; a < 3; ++a) {
      SCOPED_TRACE(::testing::Message() << "sample " << n << " axis " << a << " x " << x(a));
      EXPECT_EQ(s.base(a), static_cast<int>(std::floor(x(a) - Real(0.5))));
      EXPECT_GE(s.fx(a), Real(0.5));
      EXPECT_LT(s.fx(a), Real(1.5));
      EXPECT_NEAR(s.fx(a), x(a) - Real(s.base(a)), kTol);
      double sum = 0;
      double moment = 0;
      for (int k = 0; k < 3; ++k) {
        EXPECT_GE(s.w[a][k], Real(0));
        sum += s.w[a][k];
        moment += s.w[a][k] * (k - double(s.fx(a)));
      }
      EXPECT_NEAR(sum, 1.0, kTol);
      EXPECT_NEAR(moment, 0.0, kTol);
    }
    double total = 0;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k) total += double(s.w[0][i]) * s.w[1][j] * s.w[2][k];
    ASSERT_NEAR(total, 1.0, 3 * kTol) << "sample " << n;
  }
}

TEST(QuadraticStencil, NodeCentredPositionHasSymmetricWeights) {
  // A particle on node 10 (x / dx = 10): stencil 9, 10, 11 with weights 1/8, 3/4, 1/8.
  const BSplineStencil s = QuadraticStencil(Vec3(10, 10, 10));
  for (int a = 0; a < 3; ++a) {
    EXPECT_EQ(s.base(a), 9);
    EXPECT_EQ(s.fx(a), Real(1));
    EXPECT_EQ(s.w[a][0], Real(0.125));
    EXPECT_EQ(s.w[a][1], Real(0.75));
    EXPECT_EQ(s.w[a][2], Real(0.125));
  }
  double total = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) total += double(s.w[0][i]) * s.w[1][j] * s.w[2][k];
  EXPECT_EQ(total, 1.0);
  // The centre node gets (3/4)^3, a corner (1/8)^3.
  EXPECT_EQ(s.w[0][1] * s.w[1][1] * s.w[2][1], Real(0.421875));
  EXPECT_EQ(s.w[0][0] * s.w[1][2] * s.w[2][0], Real(1.0 / 512));
}

TEST(QuadraticStencil, CellCentredPositionSplitsBetweenTwoNodes) {
  // x / dx = 10.5 sits midway between nodes 10 and 11: base 10, fx 0.5, weights 1/2, 1/2, 0.
  const BSplineStencil s = QuadraticStencil(Vec3(10.5, 3.5, 0.5));
  EXPECT_EQ(s.base, Vec3i(10, 3, 0));
  for (int a = 0; a < 3; ++a) {
    EXPECT_EQ(s.fx(a), Real(0.5));
    EXPECT_EQ(s.w[a][0], Real(0.5));
    EXPECT_EQ(s.w[a][1], Real(0.5));
    EXPECT_EQ(s.w[a][2], Real(0));
  }
}

TEST(QuadraticStencil, AxesAreIndependent) {
  const BSplineStencil s = QuadraticStencil(Vec3(10, 20.25, 5.75));
  EXPECT_EQ(s.base, Vec3i(9, 19, 5));
  EXPECT_EQ(s.fx, Vec3(1, 1.25, 0.75));
  // fx = 1.25: 0.5 * 0.25^2, 0.75 - 0.25^2, 0.5 * 0.75^2.
  EXPECT_EQ(s.w[1][0], Real(0.03125));
  EXPECT_EQ(s.w[1][1], Real(0.6875));
  EXPECT_EQ(s.w[1][2], Real(0.28125));
  // fx = 0.75 mirrors fx = 1.25.
  EXPECT_EQ(s.w[2][0], Real(0.28125));
  EXPECT_EQ(s.w[2][1], Real(0.6875));
  EXPECT_EQ(s.w[2][2], Real(0.03125));
}

TEST(QuadraticStencils, BatchGivesEachPositionsStencilBitwise) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<Real> dist(Real(0.5), Real(511.5));
  constexpr int kN = 16;
  for (int round = 0; round < 200; ++round) {
    Real g[3][kN];
    for (int b = 0; b < kN; ++b)
      for (int a = 0; a < 3; ++a) g[a][b] = dist(rng);
    g[0][3] = Real(0.5);  // a node-aligned edge case: base 0, fx 0.5
    g[1][5] = Real(2);    // on a node: base 1, fx 1
    StencilBatch<kN> batch;
    QuadraticStencils(g, &batch);
    for (int b = 0; b < kN; ++b) {
      const BSplineStencil one = QuadraticStencil(Vec3(g[0][b], g[1][b], g[2][b]));
      const BSplineStencil from_batch = batch[b];
      for (int a = 0; a < 3; ++a) {
        SCOPED_TRACE(::testing::Message() << "round " << round << " position " << b << " axis " << a);
        EXPECT_EQ(from_batch.base(a), one.base(a));
        EXPECT_EQ(from_batch.fx(a), one.fx(a));
        for (int k = 0; k < 3; ++k) EXPECT_EQ(from_batch.w[a][k], one.w[a][k]);
      }
    }
  }
}

}  // namespace
}  // namespace mpm
