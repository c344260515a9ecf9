// PolarRotation against the SVD: R = U V^T for det F > 0, refusal for inverted F.
#include "core/polar3.h"

#include <random>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "core/constitutive/corotated.h"
#include "core/svd3.h"
#include "core/types.h"
#include "support/random_rotation.h"

namespace mpm {
namespace {

using test::RandomRotation;

TEST(PolarRotationTest, MatchesSvdRotationOnStretchedRotatedMatrices) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<Real> stretch(0.4f, 2.5f);
  for (int i = 0; i < 5000; ++i) {
    const Mat3 f = RandomRotation(&rng) *
                   Vec3(stretch(rng), stretch(rng), stretch(rng)).asDiagonal() *
                   RandomRotation(&rng);
    Mat3 r;
    ASSERT_TRUE(PolarRotation(f, &r)) << f;
    Mat3 u, v;
    Vec3 sigma;
    Svd3(f, &u, &sigma, &v);
    ASSERT_LT((r - u * v.transpose()).norm(), 2e-5f) << f;
    ASSERT_LT((r * r.transpose() - Mat3::Identity()).norm(), 2e-6f);
    ASSERT_NEAR(r.determinant(), Real(1), 2e-6f);
  }
}

TEST(PolarRotationTest, IdentityAndPureRotationAreReturnedAsIs) {
  Mat3 r;
  ASSERT_TRUE(PolarRotation(Mat3(Mat3::Identity()), &r));
  EXPECT_EQ(r, Mat3::Identity());
  std::mt19937 rng(22);
  const Mat3 q = RandomRotation(&rng);
  ASSERT_TRUE(PolarRotation(q, &r));
  EXPECT_LT((r - q).norm(), 1e-6f);
}

TEST(PolarRotationTest, RefusesInvertedAndDegenerateMatrices) {
  Mat3 r;
  EXPECT_FALSE(PolarRotation(Mat3(Vec3(1, 1, -1).asDiagonal()), &r));
  EXPECT_FALSE(PolarRotation(Mat3(Vec3(1, 1, 1e-5f).asDiagonal()), &r));
  EXPECT_FALSE(PolarRotation(Mat3(Mat3::Zero()), &r));
}

TEST(PolarRotationTest, CorotatedStressIsTheSameThroughEitherPath) {
  std::mt19937 rng(23);
  std::uniform_real_distribution<Real> stretch(0.8f, 1.25f);
  const Real mu = 2083.33f, lambda = 1388.89f;
  for (int i = 0; i < 1000; ++i) {
    const Mat3 f = RandomRotation(&rng) *
                   Vec3(stretch(rng), stretch(rng), stretch(rng)).asDiagonal() *
                   RandomRotation(&rng);
    Mat3 r, u, v;
    Vec3 sigma;
    ASSERT_TRUE(PolarRotation(f, &r));
    Svd3(f, &u, &sigma, &v);
    const Mat3 a = corotated::KirchhoffStressFromRotation(f, r, sigma.prod(), mu, lambda);
    const Mat3 b = corotated::KirchhoffStress(f, u, sigma, v, mu, lambda);
    ASSERT_LT((a - b).norm(), 0.05f) << "stress magnitude " << b.norm();
  }
}

}  // namespace
}  // namespace mpm
