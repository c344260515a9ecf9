// Sand (core/constitutive/sand.h): Hencky elasticity inside the Drucker-Prager cone, the
// return mapping of Klar et al. 2016 onto it, the tip under tension, cohesion, and the volume
// correction of Tampubolon et al. 2017.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "core/constitutive/hencky.h"
#include "core/constitutive/sand.h"
#include "core/material.h"
#include "core/svd3.h"

namespace mpm {
namespace {

Material SandMaterial(double phi_deg, double nu = 0.3, double cohesion = 0) {
  Material m;
  m.type = MaterialType::kSand;
  m.youngs_modulus = 5000;
  m.poisson_ratio = Real(nu);
  m.friction_angle_deg = Real(phi_deg);
  m.cohesion = Real(cohesion);
  return m;
}

sand::Cone ConeOf(const Material& m) {
  return {m.Mu(), m.Lambda(), m.SandAlpha(), m.SandTipStrain()};
}

// Klar's yield function |dev tau| + alpha tr(tau - tip stress): <= 0 inside the cone.
double Yield(const sand::Cone& cone, const Vec3& eps) {
  const Vec3 tau = hencky::PrincipalStress(eps, cone.mu, cone.lambda);
  const double tip_stress = (2 * cone.mu + 3 * cone.lambda) * cone.tip;
  const Vec3 dev = tau - Vec3::Constant(tau.sum() / 3);
  return dev.norm() + cone.alpha * (tau.sum() - 3 * tip_stress);
}

// ReturnMapping on a trial F; returns tau, updates *f and *jp.
Mat3 Apply(const sand::Cone& cone, Mat3* f, Real* jp) {
  Mat3 u, v;
  Vec3 sigma;
  Svd3(*f, &u, &sigma, &v);
  return sand::ReturnMapping(cone, u, sigma, v, f, jp);
}

Mat3 SomeRotation() {
  return Eigen::AngleAxis<Real>(Real(0.7), Vec3(1, 2, 3).normalized()).toRotationMatrix();
}

TEST(SandMaterial, AlphaIsTheConeInscribedInMohrCoulomb) {
  // sqrt(2/3) 2 sin(phi) / (3 - sin(phi)): 30 degrees gives sqrt(2/3) / 2.5.
  EXPECT_NEAR(SandMaterial(30).SandAlpha(), std::sqrt(2.0 / 3) / 2.5, 1e-6);
  EXPECT_EQ(SandMaterial(30).SandTipStrain(), 0);
}

TEST(Sand, ZeroStressAtRest) {
  const sand::Cone cone = ConeOf(SandMaterial(30));
  Mat3 f = Mat3::Identity();
  Real jp = 1;
  const Mat3 tau = Apply(cone, &f, &jp);
  EXPECT_LT(tau.cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_LT((f - Mat3::Identity()).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_FLOAT_EQ(jp, 1);
}

TEST(Sand, UniaxialCompressionInsideTheConeIsHenckyElastic) {
  // nu = 0.3, phi = 30: uniaxial strain compression stays inside the cone.
  const Material m = SandMaterial(30);
  const sand::Cone cone = ConeOf(m);
  const Real s = Real(0.99), e = std::log(s);
  const Mat3 r = SomeRotation();
  Mat3 f = r * Vec3(s, 1, 1).asDiagonal() * r.transpose();
  Real jp = 1;
  const Mat3 f_trial = f;
  const Mat3 tau = Apply(cone, &f, &jp);
  const Vec3 expected(2 * m.Mu() * e + m.Lambda() * e, m.Lambda() * e, m.Lambda() * e);
  const Mat3 tau_expected = r * expected.asDiagonal() * r.transpose();
  EXPECT_LT((tau - tau_expected).cwiseAbs().maxCoeff(), 1e-3 * expected.cwiseAbs().maxCoeff())
      << tau;
  EXPECT_LT((f - f_trial).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_FLOAT_EQ(jp, 1);
}

TEST(Sand, PureTensionProjectsToTheTip) {
  const sand::Cone cone = ConeOf(SandMaterial(35));
  for (const Vec3 stretch : {Vec3(1.01, 1.01, 1.01), Vec3(1.05, 1, 1), Vec3(1.2, 0.95, 1.1)}) {
    Vec3 eps = hencky::Strain(stretch);
    EXPECT_EQ(sand::Project(cone, &eps), sand::Case::kTip);
    EXPECT_EQ(eps, Vec3::Zero()) << stretch.transpose();
    Mat3 f = SomeRotation() * stretch.asDiagonal();
    Real jp = 1;
    const Mat3 tau = Apply(cone, &f, &jp);
    EXPECT_LT(tau.cwiseAbs().maxCoeff(), 1e-3) << tau;
    // The volume the projection removed is the plastic volume ratio.
    EXPECT_NEAR(jp, stretch.prod(), 1e-5);
  }
}

TEST(Sand, ReturnMappingLandsOnTheConeAndIsIdempotent) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> dev(-0.2, 0.2), vol(-0.1, -0.001);
  for (const double phi : {20.0, 30.0, 40.0})
    for (const double cohesion : {0.0, 50.0}) {
      const sand::Cone cone = ConeOf(SandMaterial(phi, 0.2, cohesion));
      int sheared = 0;
      for (int i = 0; i < 200; ++i) {
        Vec3 eps(Real(dev(rng)), Real(dev(rng)), Real(dev(rng)));
        eps += Vec3::Constant(Real(vol(rng)) - eps.sum() / 3);
        const bool outside = Yield(cone, eps) > 0;
        const Vec3 trial = eps;
        const bool moved = sand::Project(cone, &eps) != sand::Case::kInside;
        EXPECT_EQ(moved, outside);
        if (!moved) {
          EXPECT_EQ(eps, trial);
          continue;
        }
        const double scale = hencky::PrincipalStress(trial, cone.mu, cone.lambda).norm();
        EXPECT_LT(std::abs(Yield(cone, eps)), 1e-5 * scale) << trial.transpose();
        if (eps != Vec3::Constant(cone.tip)) {
          ++sheared;
          // Case III moves along the deviator only: the trace is kept.
          EXPECT_NEAR(eps.sum(), trial.sum(), 1e-6);
        }
        Vec3 again = eps;
        sand::Project(cone, &again);
        EXPECT_LT((again - eps).norm(), 1e-6);
      }
      EXPECT_GT(sheared, 50) << phi;
    }
}

TEST(Sand, CohesionMovesTheTipToCCotPhi) {
  const Material m = SandMaterial(30, 0.2, 100);
  const sand::Cone cone = ConeOf(m);
  Vec3 eps = Vec3::Constant(Real(0.05));  // far in tension
  ASSERT_EQ(sand::Project(cone, &eps), sand::Case::kTip);
  const Vec3 tau = hencky::PrincipalStress(eps, cone.mu, cone.lambda);
  const double c_cot_phi = 100 / std::tan(30 * M_PI / 180);
  for (int d = 0; d < 3; ++d) EXPECT_NEAR(tau(d), c_cot_phi, 1e-3 * c_cot_phi);
  // A small tension below the tip stays elastic with cohesion, not without.
  const Vec3 small = Vec3(Real(1e-3), Real(1e-3), Real(1e-3));
  Vec3 with = small, without = small;
  EXPECT_EQ(sand::Project(cone, &with), sand::Case::kInside);
  EXPECT_EQ(sand::Project(ConeOf(SandMaterial(30)), &without), sand::Case::kTip);
}

TEST(Sand, VolumeCorrectionLetsPulledApartSandCompressBackWithoutStress) {
  const sand::Cone cone = ConeOf(SandMaterial(30));
  Mat3 f = Vec3(1.1, 1.1, 1.1).asDiagonal();
  Real jp = 1;
  Apply(cone, &f, &jp);  // tension: to the tip, the gained volume into Jp
  EXPECT_NEAR(jp, 1.331, 1e-5);
  EXPECT_LT((f - Mat3::Identity()).cwiseAbs().maxCoeff(), 1e-6);
  // Compressed back by the same factor: the stored volume is given back, no stress.
  f = Mat3::Identity() / Real(1.1);
  const Mat3 tau = Apply(cone, &f, &jp);
  EXPECT_LT(tau.cwiseAbs().maxCoeff(), 1e-2) << tau;
  EXPECT_NEAR(jp, 1, 1e-5);
  // Further compression is elastic again: stress from here on.
  f = f / Real(1.01);
  const Mat3 tau2 = Apply(cone, &f, &jp);
  EXPECT_LT(tau2.trace(), -10);
}

}  // namespace
}  // namespace mpm
