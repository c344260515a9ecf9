// Tests for mpm::Svd3: factor validity, conventions and agreement with Eigen::JacobiSVD on random,
// reflected, near-rotation, repeated, near-singular and extreme-scale inputs, in float and double.
#include "core/svd3.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

#include "core/types.h"

namespace mpm {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

// Per-scalar tolerances: orthogonality, relative reconstruction / singular values, and the
// relative |det F| / ||F||^3 above which sign(sigma(2)) must match sign(det F).
template <typename T>
struct Tolerance;
template <>
struct Tolerance<float> {
  static constexpr double kOrtho = 1e-5;
  static constexpr double kRel = 1e-5;
  static constexpr double kDet = 1e-4;
};
template <>
struct Tolerance<double> {
  static constexpr double kOrtho = 1e-12;
  static constexpr double kRel = 1e-12;
  static constexpr double kDet = 1e-10;
};

// Uniformly distributed rotation from a normalized Gaussian quaternion.
Matrix3d RandomRotation(std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::Quaterniond q(normal(rng), normal(rng), normal(rng), normal(rng));
  q.normalize();
  return q.toRotationMatrix();
}

Matrix3d RandomUniform(std::mt19937& rng, double lo, double hi) {
  std::uniform_real_distribution<double> dist(lo, hi);
  Matrix3d m;
  for (int i = 0; i < 9; ++i) m(i) = dist(rng);
  return m;
}

// Checks every property of Svd3 on f rounded to T, against JacobiSVD in double.
template <typename T>
::testing::AssertionResult CheckSvd(const Matrix3d& f_in) {
  using Mat = Eigen::Matrix<T, 3, 3>;
  using Vec = Eigen::Matrix<T, 3, 1>;
  const Mat f = f_in.cast<T>();
  const Matrix3d fd = f.template cast<double>();
  Mat u;
  Vec sigma;
  Mat v;
  Svd3(f, &u, &sigma, &v);

  auto fail = [&]() {
    return ::testing::AssertionFailure()
           << "\nF =\n" << fd << "\nU =\n" << u << "\nsigma = " << sigma.transpose() << "\nV =\n"
           << v << "\n";
  };
  if (!u.allFinite() || !sigma.allFinite() || !v.allFinite()) return fail() << "non-finite output";

  const Matrix3d ud = u.template cast<double>();
  const Vector3d sd = sigma.template cast<double>();
  const Matrix3d vd = v.template cast<double>();
  const Matrix3d eye = Matrix3d::Identity();
  const double ortho_tol = Tolerance<T>::kOrtho;
  const double rel_tol = Tolerance<T>::kRel;

  // Orthogonality and proper rotations.
  if ((ud * ud.transpose() - eye).norm() > ortho_tol) return fail() << "U not orthogonal";
  if ((vd * vd.transpose() - eye).norm() > ortho_tol) return fail() << "V not orthogonal";
  if (std::abs(ud.determinant() - 1.0) > ortho_tol) return fail() << "det U != 1";
  if (std::abs(vd.determinant() - 1.0) > ortho_tol) return fail() << "det V != 1";

  // Ordering and signs.
  if (!(sigma(0) >= sigma(1) && sigma(1) >= std::abs(sigma(2)))) return fail() << "not sorted";
  if (!(sigma(0) >= T(0) && sigma(1) >= T(0))) return fail() << "negative sigma(0) or sigma(1)";
  const double f_norm = fd.norm();
  const double det_f = fd.determinant();
  if (std::abs(det_f) > Tolerance<T>::kDet * f_norm * f_norm * f_norm &&
      (det_f > 0.0) != (sigma(2) > T(0))) {
    return fail() << "sign(sigma(2)) != sign(det F) = " << det_f;
  }

  // Reconstruction.
  const double recon = (ud * sd.asDiagonal() * vd.transpose() - fd).norm();
  if (recon > rel_tol * f_norm) return fail() << "reconstruction error " << recon;

  // Singular values against Eigen's JacobiSVD in double.
  const Vector3d ref = Eigen::JacobiSVD<Matrix3d>(fd).singularValues();
  const Vector3d mine(sd(0), sd(1), std::abs(sd(2)));
  const double sv_err = (mine - ref).cwiseAbs().maxCoeff();
  if (sv_err > rel_tol * f_norm) {
    return fail() << "singular values differ from JacobiSVD " << ref.transpose() << " by "
                  << sv_err;
  }
  return ::testing::AssertionSuccess();
}

template <typename T>
class Svd3Test : public ::testing::Test {};

struct ScalarName {
  template <typename T>
  static std::string GetName(int) {
    return std::is_same_v<T, float> ? "float" : "double";
  }
};

using ScalarTypes = ::testing::Types<float, double>;
TYPED_TEST_SUITE(Svd3Test, ScalarTypes, ScalarName);

TYPED_TEST(Svd3Test, RandomMatrices) {
  std::mt19937 rng(12345);
  for (int i = 0; i < 10000; ++i) {
    ASSERT_TRUE(CheckSvd<TypeParam>(RandomUniform(rng, -2.0, 2.0))) << "case " << i;
  }
}

TYPED_TEST(Svd3Test, RandomReflections) {
  std::mt19937 rng(23456);
  std::uniform_real_distribution<double> diag(0.1, 3.0);
  std::uniform_int_distribution<int> pick(0, 2);
  for (int i = 0; i < 1000; ++i) {
    Vector3d d(diag(rng), diag(rng), diag(rng));
    d(pick(rng)) *= -1.0;
    const Matrix3d f = RandomRotation(rng) * d.asDiagonal() * RandomRotation(rng);
    ASSERT_LT(f.determinant(), 0.0);
    ASSERT_TRUE(CheckSvd<TypeParam>(f)) << "case " << i;
  }
}

TYPED_TEST(Svd3Test, ExplicitReflections) {
  std::mt19937 rng(34567);
  const Matrix3d r = RandomRotation(rng);
  const std::vector<Matrix3d> cases = {
      Vector3d(1, 1, -1).asDiagonal().toDenseMatrix(),
      Vector3d(-1, 1, 1).asDiagonal().toDenseMatrix(),
      Vector3d(1, -1, 1).asDiagonal().toDenseMatrix(),
      -Matrix3d::Identity(),
      r * Vector3d(1, -1, 1).asDiagonal(),
      Vector3d(1, -1, 1).asDiagonal() * r,
      r * Vector3d(3, 2, -1).asDiagonal() * r.transpose(),
      (Matrix3d() << 0, 1, 0, 1, 0, 0, 0, 0, 1).finished(),
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    EXPECT_TRUE(CheckSvd<TypeParam>(cases[i])) << "case " << i;
  }
}

// The typical MPM input: a deformation gradient close to a rotation (or the identity).
TYPED_TEST(Svd3Test, NearRotations) {
  std::mt19937 rng(45678);
  const Matrix3d flip = Vector3d(1, 1, -1).asDiagonal();
  for (int i = 0; i < 1000; ++i) {
    const Matrix3d noisy = Matrix3d::Identity() + 1e-3 * RandomUniform(rng, -1.0, 1.0);
    ASSERT_TRUE(CheckSvd<TypeParam>(noisy)) << "identity case " << i;
    ASSERT_TRUE(CheckSvd<TypeParam>(RandomRotation(rng) * noisy)) << "rotation case " << i;
    ASSERT_TRUE(CheckSvd<TypeParam>(RandomRotation(rng) * flip * noisy)) << "reflected case " << i;
  }
}

TYPED_TEST(Svd3Test, RepeatedSingularValues) {
  const std::vector<Matrix3d> exact = {
      Matrix3d::Identity(),
      3.0 * Matrix3d::Identity(),
      Vector3d(2, 2, 1).asDiagonal().toDenseMatrix(),
      Vector3d(1, 2, 2).asDiagonal().toDenseMatrix(),
      Vector3d(2, 1, 2).asDiagonal().toDenseMatrix(),
      (Matrix3d() << 0, 0, 1, 1, 0, 0, 0, 1, 0).finished(),
      (Matrix3d() << 0, 1, 0, 0, 0, 1, 1, 0, 0).finished(),
  };
  for (size_t i = 0; i < exact.size(); ++i) {
    EXPECT_TRUE(CheckSvd<TypeParam>(exact[i])) << "exact case " << i;
  }
  std::mt19937 rng(56789);
  std::uniform_real_distribution<double> value(0.1, 3.0);
  for (int i = 0; i < 300; ++i) {
    const double a = value(rng);
    const double b = value(rng);
    const Matrix3d r1 = RandomRotation(rng);
    const Matrix3d r2 = RandomRotation(rng);
    ASSERT_TRUE(CheckSvd<TypeParam>(r1 * Vector3d(a, a, b).asDiagonal() * r2)) << "aab " << i;
    ASSERT_TRUE(CheckSvd<TypeParam>(r1 * Vector3d(a, b, b).asDiagonal() * r2)) << "abb " << i;
    ASSERT_TRUE(CheckSvd<TypeParam>(r1 * Vector3d(a, a, a).asDiagonal() * r2)) << "aaa " << i;
    ASSERT_TRUE(CheckSvd<TypeParam>(r1 * Vector3d(a, a, -a).asDiagonal() * r2)) << "aa-a " << i;
  }
}

TYPED_TEST(Svd3Test, NearZeroSingularValues) {
  const std::vector<Matrix3d> exact = {
      Matrix3d::Zero(),
      Vector3d(1, 1, 1e-7).asDiagonal().toDenseMatrix(),
      Vector3d(1, 1, 0).asDiagonal().toDenseMatrix(),
      Vector3d(1, 0, 0).asDiagonal().toDenseMatrix(),
      Vector3d(0, 0, 1).asDiagonal().toDenseMatrix(),
      Vector3d(0, 1, 0).asDiagonal().toDenseMatrix(),
      Vector3d(0, -1, 1).asDiagonal().toDenseMatrix(),
      Matrix3d::Ones(),
      (Matrix3d() << 0, 1, 0, 0, 0, 0, 0, 0, 0).finished(),
      (Matrix3d() << 0, 0, 0, 0, 0, 0, 1, 0, 0).finished(),
      (Matrix3d() << 1, 2, 0, 3, 4, 0, 5, 6, 0).finished(),
      (Matrix3d() << 0, 0, 0, 1, 2, 3, 0, 0, 0).finished(),
  };
  for (size_t i = 0; i < exact.size(); ++i) {
    EXPECT_TRUE(CheckSvd<TypeParam>(exact[i])) << "exact case " << i;
  }
  std::mt19937 rng(67890);
  std::uniform_real_distribution<double> value(0.1, 3.0);
  for (int i = 0; i < 300; ++i) {
    const Matrix3d r1 = RandomRotation(rng);
    const Matrix3d r2 = RandomRotation(rng);
    const double a = value(rng);
    const double b = value(rng);
    ASSERT_TRUE(CheckSvd<TypeParam>(r1 * Vector3d(a, b, 1e-7).asDiagonal() * r2)) << "1e-7 " << i;
    ASSERT_TRUE(CheckSvd<TypeParam>(r1 * Vector3d(a, b, 0).asDiagonal() * r2)) << "rank 2 " << i;
    ASSERT_TRUE(CheckSvd<TypeParam>(r1 * Vector3d(a, 0, 0).asDiagonal() * r2)) << "rank 1 " << i;
    const Vector3d x = RandomUniform(rng, -2.0, 2.0).col(0);
    const Vector3d y = RandomUniform(rng, -2.0, 2.0).col(0);
    ASSERT_TRUE(CheckSvd<TypeParam>(x * y.transpose())) << "outer product " << i;
  }
}

TYPED_TEST(Svd3Test, ExtremeScales) {
  // Beyond 1e+-6, scales whose squares leave the scalar's range.
  const std::vector<double> scales =
      std::is_same_v<TypeParam, float> ? std::vector<double>{1e6, 1e-6, 1e30, 1e-30}
                                       : std::vector<double>{1e6, 1e-6, 1e100, 1e-100};
  std::mt19937 rng(78901);
  for (int i = 0; i < 100; ++i) {
    const Matrix3d r = RandomRotation(rng);
    const Matrix3d m = RandomUniform(rng, -2.0, 2.0);
    const Matrix3d near_r = r * (Matrix3d::Identity() + 1e-3 * RandomUniform(rng, -1.0, 1.0));
    for (double scale : scales) {
      ASSERT_TRUE(CheckSvd<TypeParam>(scale * r)) << "rotation, scale " << scale << " case " << i;
      ASSERT_TRUE(CheckSvd<TypeParam>(scale * m)) << "random, scale " << scale << " case " << i;
      ASSERT_TRUE(CheckSvd<TypeParam>(scale * near_r)) << "near, scale " << scale << " case " << i;
    }
  }
}

// Entries whose squares are subnormal: pivots take the identity-Givens path (a negative one must
// be flipped) and Jacobi must not rotate on subnormal off-diagonals.
TYPED_TEST(Svd3Test, UnderflowingSquares) {
  const double tiny = std::is_same_v<TypeParam, float> ? 1e-22 : 1e-160;
  const std::vector<Matrix3d> cases = {
      Vector3d(1, -tiny, 0).asDiagonal().toDenseMatrix(),
      Vector3d(1, -tiny, tiny).asDiagonal().toDenseMatrix(),
      Vector3d(-1, -tiny, -tiny).asDiagonal().toDenseMatrix(),
      (Matrix3d() << 1, 0, 0, 0, -tiny, tiny, 0, 0, -tiny).finished(),
      (Matrix3d() << 1, 0, 0, 0, tiny, tiny, 0, 0, 0).finished(),
      (Matrix3d() << 1, 0, 0, 0, tiny, -tiny, 0, tiny, tiny).finished(),
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    EXPECT_TRUE(CheckSvd<TypeParam>(cases[i])) << "case " << i;
  }
}

// Subnormal inputs: no NaN, valid rotations and ordering (accuracy is limited by subnormals).
TYPED_TEST(Svd3Test, SubnormalInputsStayFinite) {
  using Mat = Eigen::Matrix<TypeParam, 3, 3>;
  const TypeParam denorm = std::numeric_limits<TypeParam>::denorm_min();
  std::mt19937 rng(90123);
  std::uniform_int_distribution<int> count(-3, 3);
  for (int i = 0; i < 100; ++i) {
    Mat f;
    for (int k = 0; k < 9; ++k) f(k) = TypeParam(count(rng)) * denorm;
    Mat u;
    Eigen::Matrix<TypeParam, 3, 1> sigma;
    Mat v;
    Svd3(f, &u, &sigma, &v);
    ASSERT_TRUE(u.allFinite() && sigma.allFinite() && v.allFinite()) << "case " << i;
    const Matrix3d ud = u.template cast<double>();
    const Matrix3d vd = v.template cast<double>();
    EXPECT_LE((ud * ud.transpose() - Matrix3d::Identity()).norm(), Tolerance<TypeParam>::kOrtho);
    EXPECT_LE((vd * vd.transpose() - Matrix3d::Identity()).norm(), Tolerance<TypeParam>::kOrtho);
    EXPECT_NEAR(ud.determinant(), 1.0, Tolerance<TypeParam>::kOrtho);
    EXPECT_NEAR(vd.determinant(), 1.0, Tolerance<TypeParam>::kOrtho);
    EXPECT_TRUE(sigma(0) >= sigma(1) && sigma(1) >= std::abs(sigma(2)) && sigma(1) >= 0)
        << sigma.transpose();
  }
}

TYPED_TEST(Svd3Test, StructOverloadMatchesPointerVersion) {
  std::mt19937 rng(89012);
  const Eigen::Matrix<TypeParam, 3, 3> f = RandomUniform(rng, -2.0, 2.0).cast<TypeParam>();
  Eigen::Matrix<TypeParam, 3, 3> u;
  Eigen::Matrix<TypeParam, 3, 1> sigma;
  Eigen::Matrix<TypeParam, 3, 3> v;
  Svd3(f, &u, &sigma, &v);
  const Svd3Result<TypeParam> result = Svd3(f);
  EXPECT_EQ(result.u, u);
  EXPECT_EQ(result.sigma, sigma);
  EXPECT_EQ(result.v, v);
}

TEST(Svd3RealTest, WorksWithEngineTypes) {
  const Mat3 f = Mat3::Identity() + Real(0.01) * Mat3::Ones();
  Mat3 u;
  Vec3 sigma;
  Mat3 v;
  Svd3(f, &u, &sigma, &v);
  EXPECT_TRUE((u * sigma.asDiagonal() * v.transpose()).isApprox(f, Real(1e-5)));
  EXPECT_TRUE(CheckSvd<Real>(f.cast<double>()));
}

}  // namespace
}  // namespace mpm
