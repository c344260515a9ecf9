// A uniformly random proper rotation (a normalised Gaussian quaternion), for the 3x3 matrix
// tests (polar rotation, SVD, corotated stress).
#pragma once

#include <random>

#include <Eigen/Geometry>

#include "core/types.h"

namespace mpm::test {

inline Mat3 RandomRotation(std::mt19937* rng) {
  std::normal_distribution<Real> n;
  Eigen::Quaternion<Real> q(n(*rng), n(*rng), n(*rng), n(*rng));
  return q.normalized().toRotationMatrix();
}

}  // namespace mpm::test
