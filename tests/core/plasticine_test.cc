// Plasticine (core/constitutive/plasticine.h): Hencky elasticity inside the von Mises
// cylinder, the radial return onto it (with linear hardening), isochoric flow.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "core/constitutive/hencky.h"
#include "core/constitutive/plasticine.h"
#include "core/material.h"
#include "core/svd3.h"

namespace mpm {
namespace {

plasticine::Yield YieldOf(double sigma_y, double hardening = 0) {
  Material m;
  m.type = MaterialType::kPlasticine;
  m.youngs_modulus = 5000;
  m.poisson_ratio = Real(0.3);
  return {m.Mu(), m.Lambda(), Real(sigma_y), Real(hardening)};
}

double DevNorm(const plasticine::Yield& y, const Vec3& eps) {
  const Vec3 tau = hencky::PrincipalStress(eps, y.mu, y.lambda);
  return (tau - Vec3::Constant(tau.sum() / 3)).norm();
}

Mat3 Apply(const plasticine::Yield& y, Mat3* f, Real* jp) {
  Mat3 u, v;
  Vec3 sigma;
  Svd3(*f, &u, &sigma, &v);
  return plasticine::ReturnMapping(y, u, sigma, v, f, jp);
}

TEST(Plasticine, ZeroStressAtRest) {
  Mat3 f = Mat3::Identity();
  Real jp = 1;
  const Mat3 tau = Apply(YieldOf(100), &f, &jp);
  EXPECT_LT(tau.cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_EQ(jp, 1);
}

TEST(Plasticine, UniaxialStretchInsideTheYieldSurfaceIsHenckyElastic) {
  const plasticine::Yield y = YieldOf(100);
  const Real s = Real(1.002), e = std::log(s);
  const Mat3 r = Eigen::AngleAxis<Real>(Real(0.4), Vec3(1, -1, 2).normalized()).toRotationMatrix();
  Mat3 f = r * Vec3(s, 1, 1).asDiagonal() * r.transpose();
  const Mat3 f_trial = f;
  Real jp = 1;
  const Mat3 tau = Apply(y, &f, &jp);
  const Vec3 expected(2 * y.mu * e + y.lambda * e, y.lambda * e, y.lambda * e);
  const Mat3 tau_expected = r * expected.asDiagonal() * r.transpose();
  EXPECT_LT((tau - tau_expected).cwiseAbs().maxCoeff(), 1e-3 * expected.cwiseAbs().maxCoeff());
  EXPECT_EQ(f, f_trial);
  EXPECT_EQ(jp, 1);
}

TEST(Plasticine, UniaxialStressAtTheYieldStressIsOnTheSurface) {
  // tau = diag(sigma_y, 0, 0) from its Hencky strain lies exactly on the cylinder.
  const plasticine::Yield y = YieldOf(100);
  const double k = y.lambda / (2 * y.mu + 3 * y.lambda);
  for (const double factor : {0.99, 1.01}) {
    const double sy = 100 * factor;
    Vec3 eps = Vec3(Real((sy - k * sy) / (2 * y.mu)), Real(-k * sy / (2 * y.mu)),
                    Real(-k * sy / (2 * y.mu)));
    Real a = 0;
    EXPECT_EQ(plasticine::Project(y, &eps, &a), factor > 1) << factor;
  }
}

TEST(Plasticine, ReturnMappingLandsOnTheCylinderKeepsVolumeAndIsIdempotent) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  for (const double hardening : {0.0, 2000.0}) {
    const plasticine::Yield y = YieldOf(100, hardening);
    int yielded = 0;
    for (int i = 0; i < 200; ++i) {
      Vec3 eps(Real(u(rng)), Real(u(rng)), Real(u(rng)));
      const Vec3 trial = eps;
      const Real a0 = Real(0.1 * (i % 3));
      Real a = a0;
      const bool outside = DevNorm(y, eps) > plasticine::Radius(y, a0);
      EXPECT_EQ(plasticine::Project(y, &eps, &a), outside);
      if (!outside) continue;
      ++yielded;
      EXPECT_NEAR(DevNorm(y, eps), plasticine::Radius(y, a), 1e-4 * plasticine::Radius(y, a));
      EXPECT_NEAR(eps.sum(), trial.sum(), 1e-5);  // isochoric
      EXPECT_GT(a, a0);
      // The deviator only shrinks: same direction.
      const Vec3 d0 = trial - Vec3::Constant(trial.sum() / 3), d1 = eps - Vec3::Constant(eps.sum() / 3);
      EXPECT_NEAR(d0.normalized().dot(d1.normalized()), 1, 1e-5);
      Vec3 again = eps;
      Real a_again = a;
      plasticine::Project(y, &again, &a_again);
      EXPECT_LT((again - eps).norm(), 1e-6);
      EXPECT_NEAR(a_again, a, 1e-6);
    }
    EXPECT_GT(yielded, 100);
  }
}

TEST(Plasticine, HardeningGrowsTheYieldStress) {
  // Under the same large strain, hardening leaves a larger deviatoric stress.
  const Vec3 eps0(Real(0.2), Real(-0.1), Real(-0.1));
  Vec3 soft = eps0, hard = eps0;
  Real a_soft = 0, a_hard = 0;
  plasticine::Project(YieldOf(100), &soft, &a_soft);
  plasticine::Project(YieldOf(100, 2000), &hard, &a_hard);
  EXPECT_GT(DevNorm(YieldOf(100), hard), DevNorm(YieldOf(100), soft) * 1.1);
  EXPECT_GT(a_soft, a_hard);  // a softer material flows further
}

TEST(Plasticine, ReturnMappingStoresOnePlusThePlasticStrainInJp) {
  Mat3 f = Vec3(1.3, 1 / std::sqrt(1.3), 1 / std::sqrt(1.3)).asDiagonal();
  Real jp = 1;
  Apply(YieldOf(100), &f, &jp);
  EXPECT_GT(jp, 1.1);
  EXPECT_NEAR(f.determinant(), 1, 1e-5);
  Mat3 u, v;
  Vec3 sigma;
  Svd3(f, &u, &sigma, &v);
  const Vec3 eps = hencky::Strain(sigma);
  EXPECT_NEAR(DevNorm(YieldOf(100), eps), plasticine::Radius(YieldOf(100), 0), 1e-2);
}

}  // namespace
}  // namespace mpm
