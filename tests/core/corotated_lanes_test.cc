// The lane-parallel corotated path (constitutive/corotated_lanes.h) against the one-particle
// functions: the same polar rotation and stress, the same refusals, and each lane's result
// independent of its neighbours.
#include "core/constitutive/corotated_lanes.h"

#include <random>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "core/constitutive/corotated.h"
#include "core/polar3.h"
#include "core/types.h"
#include "support/random_rotation.h"

namespace mpm::corotated {
namespace {

constexpr int kN = 16;

using mpm::test::RandomRotation;

Mat3 Lane(const Mat3Lanes<kN>& m, int b) {
  Mat3 out;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out(r, c) = m.e[r][c][b];
  return out;
}

void SetLane(const Mat3& m, int b, Mat3Lanes<kN>* lanes) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) lanes->e[r][c][b] = m(r, c);
}

TEST(CorotatedLanesTest, MatchTheOneParticleRotationStressAndTrialF) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<Real> stretch(0.4f, 2.5f), small(-20, 20);
  for (int round = 0; round < 300; ++round) {
    Mat3Lanes<kN> f, c, trial, r, tau;
    Real mu[kN], lambda[kN];
    for (int b = 0; b < kN; ++b) {
      SetLane(RandomRotation(&rng) * Vec3(stretch(rng), stretch(rng), stretch(rng)).asDiagonal() *
                  RandomRotation(&rng),
              b, &f);
      Mat3 cb;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) cb(i, j) = small(rng);
      SetLane(cb, b, &c);
      mu[b] = 1000 + 10 * b;
      lambda[b] = 2000 + 5 * b;
    }
    const Real dt = 1e-3f;
    TrialF(dt, c, f, &trial);
    int ok[kN];
    PolarRotations(trial, &r, ok);
    KirchhoffStressesFromRotations(trial, r, mu, lambda, &tau);
    for (int b = 0; b < kN; ++b) {
      SCOPED_TRACE(::testing::Message() << "round " << round << " lane " << b);
      const Mat3 expected_trial = (Mat3::Identity() + dt * Lane(c, b)) * Lane(f, b);
      ASSERT_LT((Lane(trial, b) - expected_trial).norm(), 1e-5f * expected_trial.norm());
      Mat3 one;
      ASSERT_TRUE(PolarRotation(Lane(trial, b), &one));
      ASSERT_EQ(ok[b], 1);
      ASSERT_LT((Lane(r, b) - one).norm(), 1e-5f);
      const Mat3 expected = KirchhoffStressFromRotation(Lane(trial, b), one, Lane(trial, b).determinant(),
                                                        mu[b], lambda[b]);
      ASSERT_LT((Lane(tau, b) - expected).norm(), 1e-3f * (1 + expected.norm()));
    }
  }
}

TEST(CorotatedLanesTest, RefuseInvertedAndDegenerateLanesOnly) {
  Mat3Lanes<kN> f, r;
  for (int b = 0; b < kN; ++b) SetLane(Mat3::Identity() * Real(1 + 0.01 * b), b, &f);
  Mat3 inverted = Mat3::Identity();
  inverted(2, 2) = -1;
  SetLane(inverted, 3, &f);
  SetLane(Mat3::Zero(), 7, &f);
  Mat3 flat = Mat3::Identity();
  flat(1, 1) = 1e-6f;
  SetLane(flat, 11, &f);
  int ok[kN];
  PolarRotations(f, &r, ok);
  for (int b = 0; b < kN; ++b) {
    SCOPED_TRACE(b);
    Mat3 one;
    const bool expected = PolarRotation(Lane(f, b), &one);
    EXPECT_EQ(ok[b] == 1, expected);
    EXPECT_EQ(ok[b] == 1, b != 3 && b != 7 && b != 11);
    if (ok[b]) EXPECT_LT((Lane(r, b) - Mat3::Identity()).norm(), 1e-6f);
  }
}

TEST(CorotatedLanesTest, ALanesResultDoesNotDependOnItsNeighbours) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<Real> stretch(0.3f, 3.0f);
  Mat3Lanes<kN> a, b_lanes, ra, rb;
  const Mat3 probe = RandomRotation(&rng) * Vec3(0.5f, 1.3f, 2.2f).asDiagonal() * RandomRotation(&rng);
  for (int b = 0; b < kN; ++b) {
    // Neighbours in `a` converge fast (near rotations), in `b_lanes` slowly (strong stretch).
    SetLane(RandomRotation(&rng) * Real(1.0001), b, &a);
    SetLane(RandomRotation(&rng) * Vec3(stretch(rng), 0.05f + stretch(rng), 4 * stretch(rng)).asDiagonal(),
            b, &b_lanes);
  }
  SetLane(probe, 5, &a);
  SetLane(probe, 5, &b_lanes);
  int oka[kN], okb[kN];
  PolarRotations(a, &ra, oka);
  PolarRotations(b_lanes, &rb, okb);
  ASSERT_EQ(oka[5], 1);
  ASSERT_EQ(okb[5], 1);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(ra.e[r][c][5], rb.e[r][c][5]) << r << c;
}

}  // namespace
}  // namespace mpm::corotated
