// Tests for the constitutive models (seed section 2.1): weakly compressible fluid, fixed
// corotated elasticity, and snow hardening / plasticity; the fluid's viscous stress; plus the
// Lame parameters of Material.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "core/constitutive/corotated.h"
#include "core/constitutive/fluid.h"
#include "core/constitutive/snow.h"
#include "core/material.h"
#include "core/svd3.h"
#include "core/types.h"

namespace mpm {
namespace {

// Max-abs-entry distance between two matrices.
double MaxDiff(const Mat3& a, const Mat3& b) { return double((a - b).cwiseAbs().maxCoeff()); }

// P(F) F^T through Svd3, the way the solver calls it.
Mat3 CorotatedTau(const Mat3& f, Real mu, Real lambda) {
  Mat3 u;
  Vec3 sigma;
  Mat3 v;
  Svd3(f, &u, &sigma, &v);
  return corotated::KirchhoffStress(f, u, sigma, v, mu, lambda);
}

Mat3 SomeRotation() {
  return Eigen::AngleAxis<Real>(Real(0.7), Vec3(1, 2, 3).normalized()).toRotationMatrix();
}

Material SeedElasticMaterial() {
  Material m;
  m.type = MaterialType::kElastic;
  m.youngs_modulus = 5000;
  m.poisson_ratio = Real(0.2);
  return m;
}

TEST(Material, LameParametersFromYoungsModulusAndPoissonRatio) {
  const Material m = SeedElasticMaterial();
  EXPECT_FLOAT_EQ(m.Mu(), Real(5000 / 2.4));
  EXPECT_FLOAT_EQ(m.Lambda(), Real(5000 * 0.2 / (1.2 * 0.6)));
  EXPECT_FLOAT_EQ(m.WaveModulus(), m.Lambda() + 2 * m.Mu());
}

TEST(FluidStress, ZeroAtRestVolume) {
  EXPECT_EQ(fluid::KirchhoffStress(400, 1), Mat3::Zero());
}

TEST(FluidStress, CompressedFluidHasNegativeIsotropicStress) {
  const Mat3 tau = fluid::KirchhoffStress(400, Real(0.9));
  EXPECT_LT(MaxDiff(tau, Real(-40) * Mat3::Identity()), 1e-4) << tau;
  EXPECT_EQ(tau(0, 1), 0);
  EXPECT_EQ(tau(1, 2), 0);
}

TEST(FluidViscousStress, SimpleShearGivesMuTimesShearRate) {
  // u_x = gamma y: C = [[0, gamma, 0], 0, 0], D = sym C, 2 mu dev D has tau_xy = mu gamma.
  Mat3 c = Mat3::Zero();
  c(0, 1) = 3;
  const Mat3 tau = fluid::ViscousStress(Real(0.5), c, 1);
  EXPECT_FLOAT_EQ(tau(0, 1), 1.5f);
  EXPECT_FLOAT_EQ(tau(1, 0), 1.5f);
  EXPECT_EQ(tau.diagonal(), Vec3::Zero());
  // Kirchhoff stress: J times the Cauchy stress.
  EXPECT_FLOAT_EQ(fluid::ViscousStress(Real(0.5), c, Real(0.9))(0, 1), 1.35f);
}

TEST(FluidViscousStress, NoneForRigidRotationOrUniformDilation) {
  Mat3 spin = Mat3::Zero();
  spin(0, 1) = 2;
  spin(1, 0) = -2;
  EXPECT_EQ(fluid::ViscousStress(10, spin, 1), Mat3::Zero());
  EXPECT_LT(fluid::ViscousStress(10, Mat3::Identity() * Real(0.3), 1).cwiseAbs().maxCoeff(), 1e-6);
  // Uniaxial extension: deviatoric only, trace zero.
  const Mat3 tau = fluid::ViscousStress(1, Vec3(3, 0, 0).asDiagonal(), 1);
  EXPECT_NEAR(tau.trace(), 0, 1e-6);
  EXPECT_FLOAT_EQ(tau(0, 0), 4.0f);  // 2 mu (3 - 1)
}

TEST(FluidUpdateJ, ScalesByOnePlusDtTraceC) {
  Mat3 c;
  c << 1, 7, -3,  //
      5, 2, 9,    //
      -4, 6, -0.5;
  // trace 2.5, dt 0.25: J = 0.5 * (1 + 0.625) = 0.8125, all exact in binary; off-diagonal
  // entries of C (shear and rotation) do not change the volume to first order.
  EXPECT_EQ(fluid::UpdateJ(Real(0.5), c, Real(0.25)), Real(0.8125));
  EXPECT_EQ(fluid::UpdateJ(Real(0.5), Mat3::Zero(), Real(0.25)), Real(0.5));
}

TEST(CorotatedStress, ZeroAtIdentity) {
  const Material m = SeedElasticMaterial();
  const Mat3 tau = CorotatedTau(Mat3::Identity(), m.Mu(), m.Lambda());
  EXPECT_LT(MaxDiff(tau, Mat3::Zero()), 1e-6) << tau;
}

TEST(CorotatedStress, ZeroForPureRotation) {
  const Material m = SeedElasticMaterial();
  const Mat3 r = SomeRotation();
  const Mat3 tau = CorotatedTau(r, m.Mu(), m.Lambda());
  // Float SVD of a rotation: relative error ~1e-6 of the moduli.
  EXPECT_LT(MaxDiff(tau, Mat3::Zero()), 1e-5 * (m.Mu() + m.Lambda())) << tau;
}

// Closed form for F = diag(s, 1, 1): R = I, J = s, so
// P F^T = 2 mu (F - I) F^T + lambda (J - 1) J I = diag(2 mu (s-1) s + l, l, l), l = lambda (s-1) s.
Mat3 UniaxialClosedForm(Real s, Real mu, Real lambda) {
  const Real l = lambda * (s - 1) * s;
  return Vec3(2 * mu * (s - 1) * s + l, l, l).asDiagonal();
}

TEST(CorotatedStress, UniaxialStretchMatchesClosedForm) {
  const Material m = SeedElasticMaterial();
  for (const Real s : {Real(1.2), Real(0.8), Real(1.01)}) {
    const Mat3 f = Vec3(s, 1, 1).asDiagonal();
    const Mat3 expected = UniaxialClosedForm(s, m.Mu(), m.Lambda());
    const Mat3 tau = CorotatedTau(f, m.Mu(), m.Lambda());
    EXPECT_LT(MaxDiff(tau, expected), 1e-5 * (m.Mu() + m.Lambda()))
        << "s = " << s << "\ntau =\n" << tau << "\nexpected =\n" << expected;
  }
}

TEST(CorotatedStress, RotatedStretchRotatesTheStress) {
  // F = R S: the polar rotation is R, so P F^T = R (P(S) S^T) R^T.
  const Material m = SeedElasticMaterial();
  const Mat3 r = SomeRotation();
  const Real s = Real(1.2);
  const Mat3 f = r * Vec3(s, 1, 1).asDiagonal();
  const Mat3 expected = r * UniaxialClosedForm(s, m.Mu(), m.Lambda()) * r.transpose();
  const Mat3 tau = CorotatedTau(f, m.Mu(), m.Lambda());
  EXPECT_LT(MaxDiff(tau, expected), 1e-5 * (m.Mu() + m.Lambda()))
      << "tau =\n" << tau << "\nexpected =\n" << expected;
  EXPECT_LT(MaxDiff(tau, tau.transpose()), 1e-5 * (m.Mu() + m.Lambda())) << "not symmetric";
}

TEST(SnowHardening, ExponentialInPlasticCompression) {
  EXPECT_EQ(snow::Hardening(10, 1), Real(1));
  EXPECT_NEAR(snow::Hardening(10, Real(0.9)), std::exp(1.0), 1e-5);
  EXPECT_NEAR(snow::Hardening(10, Real(1.1)), std::exp(-1.0), 1e-6);
  EXPECT_EQ(snow::Hardening(0, Real(0.5)), Real(1));
}

TEST(SnowPlasticity, ClampsSingularValuesAndMovesTheExcessIntoJp) {
  const Real theta_c = Real(2.5e-2);
  const Real theta_s = Real(4.5e-3);
  Vec3 sigma(Real(1.1), Real(1.0), Real(0.9));
  const Real jp = Real(0.95);
  const Real new_jp = snow::ProjectPlasticity(&sigma, jp, theta_c, theta_s);
  EXPECT_FLOAT_EQ(sigma(0), Real(1.0045));
  EXPECT_FLOAT_EQ(sigma(1), Real(1.0));
  EXPECT_FLOAT_EQ(sigma(2), Real(0.975));
  const double expected_jp = 0.95 * (1.1 / 1.0045) * (0.9 / 0.975);
  EXPECT_NEAR(new_jp, expected_jp, 1e-6 * expected_jp);
}

TEST(SnowPlasticity, LeavesValuesInsideTheBandUntouched) {
  const Vec3 inside(Real(1.004), Real(1.0), Real(0.976));
  Vec3 sigma = inside;
  const Real jp = Real(0.8);
  EXPECT_EQ(snow::ProjectPlasticity(&sigma, jp, Real(2.5e-2), Real(4.5e-3)), jp);
  EXPECT_EQ(sigma, inside);
}

TEST(SnowPlasticity, ElasticBandTestAgreesWithTheSvd) {
  const Real theta_c = Real(2.5e-2), theta_s = Real(4.5e-3);
  const Mat3 r = SomeRotation();
  const Mat3 q = Eigen::AngleAxis<Real>(Real(-1.1), Vec3(3, -1, 2).normalized()).toRotationMatrix();
  auto f = [&](Real a, Real b, Real c) { return Mat3(r * Vec3(a, b, c).asDiagonal() * q); };
  EXPECT_TRUE(snow::InsideElasticBand(Mat3::Identity(), theta_c, theta_s));
  EXPECT_TRUE(snow::InsideElasticBand(f(1.003f, 0.99f, 0.98f), theta_c, theta_s));
  EXPECT_FALSE(snow::InsideElasticBand(f(1.006f, 1, 1), theta_c, theta_s));  // above 1 + theta_s
  EXPECT_FALSE(snow::InsideElasticBand(f(1, 1, 0.97f), theta_c, theta_s));   // below 1 - theta_c
  EXPECT_FALSE(snow::InsideElasticBand(f(1, 1, -1), theta_c, theta_s));      // a reflection

  // Random F with singular values around the band: true only where the SVD's values are all
  // inside, and always where they are inside by more than 1e-5.
  std::mt19937 rng(7);
  std::uniform_real_distribution<Real> s(Real(0.96), Real(1.01)), angle(-3, 3), axis(-1, 1);
  int inside = 0, said_inside = 0;
  for (int i = 0; i < 20000; ++i) {
    const Mat3 a = Eigen::AngleAxis<Real>(angle(rng), Vec3(axis(rng), axis(rng), 1).normalized())
                       .toRotationMatrix();
    const Mat3 b = Eigen::AngleAxis<Real>(angle(rng), Vec3(1, axis(rng), axis(rng)).normalized())
                       .toRotationMatrix();
    const Mat3 m = a * Vec3(s(rng), s(rng), s(rng)).asDiagonal() * b;
    const Svd3Result<Real> svd = Svd3(m);
    auto within = [&](Real margin) {
      return svd.sigma.minCoeff() > 1 - theta_c + margin && svd.sigma.maxCoeff() < 1 + theta_s - margin;
    };
    const bool said = snow::InsideElasticBand(m, theta_c, theta_s);
    ASSERT_FALSE(said && !within(0)) << "sigma " << svd.sigma.transpose();
    ASSERT_FALSE(!said && within(Real(1e-5))) << "sigma " << svd.sigma.transpose();
    inside += within(0);
    said_inside += said;
  }
  EXPECT_GT(inside, 1000);
  EXPECT_LE(inside - said_inside, 20);
}

}  // namespace
}  // namespace mpm
