// Neo-Hookean elasticity (core/constitutive/neo_hookean.h): zero at rest, closed forms for a
// stretch, stress as the energy's derivative, finite and monotone as J -> 0 and past it.
#include <gtest/gtest.h>

#include <cmath>

#include "core/constitutive/neo_hookean.h"
#include "core/material.h"

namespace mpm {
namespace {

struct Lame {
  Real mu, lambda;
};

Lame SomeLame() {
  Material m;
  m.youngs_modulus = 5000;
  m.poisson_ratio = Real(0.3);
  return {m.Mu(), m.Lambda()};
}

TEST(NeoHookean, ZeroEnergyAndStressAtRest) {
  const Lame l = SomeLame();
  EXPECT_EQ(neo_hookean::Energy(Mat3::Identity(), l.mu, l.lambda), 0);
  EXPECT_LT(neo_hookean::KirchhoffStress(Mat3::Identity(), l.mu, l.lambda).cwiseAbs().maxCoeff(),
            1e-4);
}

TEST(NeoHookean, UniaxialStretchMatchesClosedForm) {
  const Lame l = SomeLame();
  for (const double s : {0.8, 1.05, 1.5}) {
    const Mat3 f = Vec3(Real(s), 1, 1).asDiagonal();
    const Mat3 tau = neo_hookean::KirchhoffStress(f, l.mu, l.lambda);
    const double log_s = std::log(s);
    EXPECT_NEAR(tau(0, 0), l.mu * (s * s - 1) + l.lambda * log_s, 1e-3 * l.mu);
    EXPECT_NEAR(tau(1, 1), l.lambda * log_s, 1e-3 * l.mu);
    EXPECT_NEAR(tau(2, 2), l.lambda * log_s, 1e-3 * l.mu);
    EXPECT_NEAR(tau(0, 1), 0, 1e-6);
    const double psi = l.mu / 2 * (s * s - 1) - l.mu * log_s + l.lambda / 2 * log_s * log_s;
    EXPECT_NEAR(neo_hookean::Energy(f, l.mu, l.lambda), psi, 1e-4 * l.mu);
  }
}

TEST(NeoHookean, StressIsTheEnergysDerivative) {
  const Lame l = SomeLame();
  Mat3 f;
  f << 1.1, 0.2, -0.1, 0.05, 0.9, 0.15, -0.1, 0.1, 1.2;
  const Mat3 p = neo_hookean::PiolaStress(f, l.mu, l.lambda);
  const Real h = Real(1e-3);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      Mat3 fp = f, fm = f;
      fp(i, j) += h;
      fm(i, j) -= h;
      const double dpsi = (neo_hookean::Energy(fp, l.mu, l.lambda) -
                           neo_hookean::Energy(fm, l.mu, l.lambda)) / (2 * h);
      EXPECT_NEAR(p(i, j), dpsi, 2e-3 * p.cwiseAbs().maxCoeff()) << i << j;
    }
  const Mat3 tau = neo_hookean::KirchhoffStress(f, l.mu, l.lambda);
  EXPECT_LT((tau - p * f.transpose()).cwiseAbs().maxCoeff(), 1e-3 * tau.cwiseAbs().maxCoeff());
}

TEST(NeoHookean, FiniteAndMonotoneAsJGoesToZeroAndPast) {
  const Lame l = SomeLame();
  double last_pressure = -1e30;
  for (const double z : {0.5, 0.2, 0.1, 0.05, 1e-3, 0.0, -0.1, -0.5}) {
    const Mat3 f = Vec3(1, 1, Real(z)).asDiagonal();
    const Mat3 tau = neo_hookean::KirchhoffStress(f, l.mu, l.lambda);
    ASSERT_TRUE(tau.allFinite()) << z;
    const double pressure = -tau.trace() / 3;
    EXPECT_GT(pressure, last_pressure) << z;  // compressing further pushes back harder
    last_pressure = pressure;
  }
  for (const double z : {1e-8, 1e-30, -1e3})
    EXPECT_TRUE(neo_hookean::KirchhoffStress(Vec3(1, 1, Real(z)).asDiagonal(), l.mu, l.lambda).allFinite());
  // Continuous at the tangent point.
  const Real j0 = neo_hookean::kTangentJ;
  EXPECT_NEAR(neo_hookean::LogJ(j0 * (1 - 1e-6f)), std::log(j0), 1e-5);
}

}  // namespace
}  // namespace mpm
