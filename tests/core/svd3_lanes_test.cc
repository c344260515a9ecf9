// Svd3Lanes (core/svd3_lanes.h) against Svd3, lane by lane: the same factors, bit for bit,
// on random, rotated-stretched, repeated, rank-deficient, zero and reflected matrices, mixed
// in one batch (a lane's result does not depend on its neighbours).
#include "core/svd3_lanes.h"

#include <random>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "core/svd3.h"
#include "core/types.h"
#include "support/random_rotation.h"

namespace mpm {
namespace {

constexpr int kN = 16;

using test::RandomRotation;

std::vector<Mat3> Inputs() {
  std::mt19937 rng(3);
  std::uniform_real_distribution<Real> entry(-3, 3), stretch(0.05f, 4);
  std::vector<Mat3> in;
  in.push_back(Mat3::Identity());
  in.push_back(Mat3::Zero());
  Mat3 reflection = Mat3::Identity();
  reflection(1, 1) = -1;
  in.push_back(reflection);
  in.push_back(RandomRotation(&rng) * Vec3(2, 2, 0.5f).asDiagonal() * RandomRotation(&rng));  // repeated
  Mat3 rank1 = Vec3(1, 2, 3) * Vec3(0.5f, -1, 2).transpose();
  in.push_back(rank1);
  in.push_back(Mat3::Identity() * Real(1e-30));
  for (int i = 0; i < 2000; ++i) {
    if (i % 2) {
      in.push_back(RandomRotation(&rng) * Vec3(stretch(rng), stretch(rng), stretch(rng)).asDiagonal() *
                   RandomRotation(&rng));
    } else {
      Mat3 m;
      for (int k = 0; k < 9; ++k) m.data()[k] = entry(rng);
      in.push_back(m);
    }
  }
  return in;
}

TEST(Svd3LanesTest, EachLaneIsSvd3BitForBit) {
  const std::vector<Mat3> in = Inputs();
  for (std::size_t first = 0; first < in.size(); first += kN) {
    corotated::Mat3Lanes<kN> f, u, v;
    Real sigma[3][kN];
    for (int b = 0; b < kN; ++b) {
      const Mat3& m = in[std::min(in.size() - 1, first + b)];
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) f.e[r][c][b] = m(r, c);
    }
    Svd3Lanes(f, &u, sigma, &v);
    for (int b = 0; b < kN; ++b) {
      const Mat3& m = in[std::min(in.size() - 1, first + b)];
      SCOPED_TRACE(::testing::Message() << "matrix " << first + b << "\n" << m);
      Mat3 u1, v1;
      Vec3 s1;
      Svd3(m, &u1, &s1, &v1);
      for (int r = 0; r < 3; ++r) {
        ASSERT_EQ(sigma[r][b], s1(r));
        for (int c = 0; c < 3; ++c) {
          ASSERT_EQ(u.e[r][c][b], u1(r, c));
          ASSERT_EQ(v.e[r][c][b], v1(r, c));
        }
      }
    }
  }
}

}  // namespace
}  // namespace mpm
