// Sand's and plasticine's return mappings across lanes (constitutive/sand_lanes.h,
// plasticine_lanes.h) against the one-particle functions on the same SVDs: every case (sand's
// inside, shear and tip, with and without the volume correction, cohesion, clamped
// stretches; plasticine's elastic and yielding lanes, hardening) within rounding, and each
// lane's result bitwise the same whatever its neighbours.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "core/constitutive/plasticine.h"
#include "core/constitutive/plasticine_lanes.h"
#include "core/constitutive/sand.h"
#include "core/constitutive/sand_lanes.h"
#include "core/material.h"
#include "core/svd3.h"
#include "core/types.h"
#include "support/random_rotation.h"

namespace mpm {
namespace {

constexpr int kN = 16;
using Lanes = hencky::Mat3Lanes<kN>;
using mpm::test::RandomRotation;

Mat3 Lane(const Lanes& m, int b) {
  Mat3 out;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out(r, c) = m.e[r][c][b];
  return out;
}

void SetLane(const Mat3& m, int b, Lanes* lanes) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) lanes->e[r][c][b] = m(r, c);
}

// One batch of trial deformation gradients and their SVDs (Svd3, as the solver's lanes give).
struct Batch {
  Lanes f, u, v;
  Real sigma[3][kN];
  void Set(int b, const Mat3& trial) {
    SetLane(trial, b, &f);
    Mat3 ub, vb;
    Vec3 s;
    Svd3(trial, &ub, &s, &vb);
    SetLane(ub, b, &u);
    SetLane(vb, b, &v);
    for (int a = 0; a < 3; ++a) sigma[a][b] = s(a);
  }
};

// A trial F: a rotated stretch, each principal stretch from `stretch`; now and then one stretch
// below hencky::kMinStretch.
Mat3 TrialF(std::mt19937* rng, std::uniform_real_distribution<Real>& stretch) {
  Vec3 s(stretch(*rng), stretch(*rng), stretch(*rng));
  if (std::uniform_int_distribution<int>(0, 9)(*rng) == 0) s(1) = Real(0.02);
  return RandomRotation(rng) * s.asDiagonal() * RandomRotation(rng);
}

Material Sand(double phi_deg, double cohesion) {
  Material m;
  m.type = MaterialType::kSand;
  m.youngs_modulus = 5000;
  m.poisson_ratio = Real(0.3);
  m.friction_angle_deg = Real(phi_deg);
  m.cohesion = Real(cohesion);
  return m;
}

void ExpectClose(const Mat3& got, const Mat3& want, Real scale, const char* what) {
  EXPECT_LT((got - want).norm(), Real(2e-5) * (want.norm() + scale)) << what << "\n" << got << "\nwant\n" << want;
}

// tau within what a strain error of 1e-6 makes (2 mu + 3 lambda) 1e-6: the strains of the two
// paths may differ by a few ulp of log(sigma) and log(Jp), which cancel into a small strain
// where the volume correction undoes a compression (float: 1e-7 relative).
void ExpectStressClose(const Mat3& got, const Mat3& want, Real mu, Real lambda) {
  EXPECT_LT((got - want).norm(), Real(2e-5) * want.norm() + (2 * mu + 3 * lambda) * Real(1e-6))
      << "tau\n" << got << "\nwant\n" << want;
}

TEST(HenckyLanesTest, SandLanesAreTheOneParticleReturnMapping) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<Real> stretch(Real(0.6), Real(1.4));
  std::uniform_real_distribution<Real> log_jp(Real(-0.2), Real(0.2));
  int cases[3] = {}, corrected = 0, cohesive = 0;
  for (int round = 0; round < 400; ++round) {
    Batch in;
    sand::ConeLanes<kN> cone;
    Real jp[kN];
    sand::Cone one[kN];
    for (int b = 0; b < kN; ++b) {
      const Material m = Sand(20 + b, b % 3 == 0 ? 20.0 : 0.0);
      one[b] = {m.Mu(), m.Lambda(), m.SandAlpha(), m.SandTipStrain()};
      cone.Set(b, one[b]);
      jp[b] = b % 2 ? std::exp(log_jp(rng)) : Real(1);
      in.Set(b, TrialF(&rng, stretch));
    }
    Lanes f = in.f, tau;
    Real jp_out[kN];
    std::copy(jp, jp + kN, jp_out);
    sand::ReturnMappings(cone, in.u, in.sigma, in.v, &f, jp_out, &tau);
    for (int b = 0; b < kN; ++b) {
      SCOPED_TRACE(::testing::Message() << "round " << round << " lane " << b);
      const Vec3 sigma(in.sigma[0][b], in.sigma[1][b], in.sigma[2][b]);
      Mat3 f_one = Lane(in.f, b);
      Real jp_one = jp[b];
      const Mat3 tau_one = sand::ReturnMapping(one[b], Lane(in.u, b), sigma, Lane(in.v, b), &f_one, &jp_one);
      ExpectClose(Lane(f, b), f_one, 1, "F");
      ExpectStressClose(Lane(tau, b), tau_one, one[b].mu, one[b].lambda);
      EXPECT_NEAR(jp_out[b], jp_one, Real(2e-5) * jp_one);
      // Which of Klar's cases the lane went through.
      Vec3 eps = hencky::Strain(sigma);
      if (jp[b] != 1) eps += Vec3::Constant(std::log(jp[b]) / 3);
      ++cases[static_cast<int>(sand::Project(one[b], &eps))];
      corrected += jp[b] != 1;
      cohesive += one[b].tip != 0;
    }
  }
  EXPECT_GT(cases[static_cast<int>(sand::Case::kInside)], 200);
  EXPECT_GT(cases[static_cast<int>(sand::Case::kTip)], 200);
  EXPECT_GT(cases[static_cast<int>(sand::Case::kShear)], 200);
  EXPECT_GT(corrected, 1000);
  EXPECT_GT(cohesive, 1000);
}

TEST(HenckyLanesTest, PlasticineLanesAreTheOneParticleReturnMapping) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<Real> stretch(Real(0.8), Real(1.25)), small_stretch(Real(0.995), Real(1.005));
  std::uniform_real_distribution<Real> strain(0, Real(0.3));
  int yielded = 0, elastic = 0;
  for (int round = 0; round < 400; ++round) {
    Batch in;
    plasticine::YieldLanes<kN> yield;
    Real jp[kN];
    plasticine::Yield one[kN];
    for (int b = 0; b < kN; ++b) {
      Material m;
      m.type = MaterialType::kPlasticine;
      m.youngs_modulus = Real(5000 + 100 * b);
      m.poisson_ratio = Real(0.3);
      one[b] = {m.Mu(), m.Lambda(), Real(50 + 10 * b), Real(b % 2 ? 400 : 0)};
      yield.Set(b, one[b]);
      jp[b] = 1 + strain(rng);
      in.Set(b, TrialF(&rng, b % 2 ? stretch : small_stretch));  // even lanes mostly elastic
    }
    Lanes f = in.f, tau;
    Real jp_out[kN];
    std::copy(jp, jp + kN, jp_out);
    plasticine::ReturnMappings(yield, in.u, in.sigma, in.v, &f, jp_out, &tau);
    for (int b = 0; b < kN; ++b) {
      SCOPED_TRACE(::testing::Message() << "round " << round << " lane " << b);
      const Vec3 sigma(in.sigma[0][b], in.sigma[1][b], in.sigma[2][b]);
      Mat3 f_one = Lane(in.f, b);
      Real jp_one = jp[b];
      const Mat3 tau_one = plasticine::ReturnMapping(one[b], Lane(in.u, b), sigma, Lane(in.v, b), &f_one, &jp_one);
      ExpectClose(Lane(f, b), f_one, 1, "F");
      ExpectStressClose(Lane(tau, b), tau_one, one[b].mu, one[b].lambda);
      EXPECT_NEAR(jp_out[b], jp_one, Real(2e-5) * jp_one);
      Vec3 eps = hencky::Strain(sigma);
      Real a = jp[b] - 1;
      (plasticine::Project(one[b], &eps, &a) ? yielded : elastic)++;
    }
  }
  EXPECT_GT(yielded, 1000);
  EXPECT_GT(elastic, 1000);
}

// A Jp that cannot be (0 or negative, as a corrupted state might hold) gives a non-finite F in
// the lanes as in sand::ReturnMapping (std::log's NaN), so the substep still stops with a fault
// instead of going on with made-up numbers; its neighbours are untouched.
TEST(HenckyLanesTest, SandLanesTurnAnImpossibleJpIntoANonFiniteF) {
  const Material m = Sand(30, 0);
  const sand::Cone one{m.Mu(), m.Lambda(), m.SandAlpha(), m.SandTipStrain()};
  Batch in;
  sand::ConeLanes<kN> cone;
  Real jp[kN];
  for (int b = 0; b < kN; ++b) {
    in.Set(b, Mat3::Identity() * Real(0.98));
    cone.Set(b, one);
    jp[b] = b == 3 ? Real(-1) : b == 4 ? Real(0) : Real(1);
  }
  Lanes f = in.f, tau;
  sand::ReturnMappings(cone, in.u, in.sigma, in.v, &f, jp, &tau);
  for (int b = 0; b < kN; ++b) {
    SCOPED_TRACE(b);
    const bool impossible = b == 3 || b == 4;
    EXPECT_EQ(Lane(f, b).allFinite(), !impossible);
    if (!impossible) continue;
    Mat3 f_one = Lane(in.f, b);
    Real jp_one = b == 3 ? Real(-1) : Real(0);
    const Vec3 sigma(in.sigma[0][b], in.sigma[1][b], in.sigma[2][b]);
    sand::ReturnMapping(one, Lane(in.u, b), sigma, Lane(in.v, b), &f_one, &jp_one);
    EXPECT_FALSE(f_one.allFinite());
  }
}

// A lane's outputs do not depend on the other lanes: lane 5's inputs in every lane of one
// batch, and among unrelated inputs in another, give the same bits.
TEST(HenckyLanesTest, EachLaneIsIndependentOfItsNeighbours) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<Real> stretch(Real(0.5), Real(1.5));
  const Material m = Sand(30, 10);
  sand::ConeLanes<kN> cone;
  plasticine::YieldLanes<kN> yield;
  for (int b = 0; b < kN; ++b) {
    cone.Set(b, {m.Mu(), m.Lambda(), m.SandAlpha(), m.SandTipStrain()});
    yield.Set(b, {m.Mu(), m.Lambda(), 60, 100});
  }
  for (int round = 0; round < 50; ++round) {
    const Mat3 mine = TrialF(&rng, stretch);
    Batch same, mixed;
    Real jp_same[kN], jp_mixed[kN];
    for (int b = 0; b < kN; ++b) {
      same.Set(b, mine);
      mixed.Set(b, b == 5 ? mine : TrialF(&rng, stretch));
      jp_same[b] = Real(1.05);
      jp_mixed[b] = b == 5 ? Real(1.05) : Real(0.9 + 0.01 * b);
    }
    for (int model = 0; model < 2; ++model) {
      Lanes f_same = same.f, f_mixed = mixed.f, tau_same, tau_mixed;
      Real js[kN], jm[kN];
      std::copy(jp_same, jp_same + kN, js);
      std::copy(jp_mixed, jp_mixed + kN, jm);
      if (model == 0) {
        sand::ReturnMappings(cone, same.u, same.sigma, same.v, &f_same, js, &tau_same);
        sand::ReturnMappings(cone, mixed.u, mixed.sigma, mixed.v, &f_mixed, jm, &tau_mixed);
      } else {
        plasticine::ReturnMappings(yield, same.u, same.sigma, same.v, &f_same, js, &tau_same);
        plasticine::ReturnMappings(yield, mixed.u, mixed.sigma, mixed.v, &f_mixed, jm, &tau_mixed);
      }
      for (int b = 0; b < kN; ++b) {
        SCOPED_TRACE(::testing::Message() << "round " << round << " model " << model << " lane " << b);
        ASSERT_EQ(Lane(f_same, b), Lane(f_mixed, 5));
        ASSERT_EQ(Lane(tau_same, b), Lane(tau_mixed, 5));
        ASSERT_EQ(js[b], jm[5]);
      }
    }
  }
}

}  // namespace
}  // namespace mpm
