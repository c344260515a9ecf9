// Rotation of the polar decomposition F = R S of a 3x3 matrix with det F > 0, by Newton's
// iteration X <- (X + X^-T) / 2 (N. J. Higham, "Computing the polar decomposition with
// applications", SIAM J. Sci. Stat. Comput. 7(4), 1986, eq. 3.2). For det F > 0 the polar
// rotation equals U V^T of the SVD, which is all fixed corotated elasticity needs, at a fraction
// of an SVD's cost: no square roots, one division per iteration, 3-5 iterations for the
// stretches MPM sees.
#pragma once

#include <cmath>
#include <limits>

#include <Eigen/Core>

namespace mpm {

// Sets *r to the polar rotation of f and returns true; returns false (r unspecified) when
// det f is not safely positive or the iteration did not converge within `max_iterations`,
// in which case the caller falls back to an SVD.
template <typename T>
inline bool PolarRotation(const Eigen::Matrix<T, 3, 3>& f, Eigen::Matrix<T, 3, 3>* r,
                          int max_iterations = 12) {
  using M = Eigen::Matrix<T, 3, 3>;
  constexpr T kTol = 16 * std::numeric_limits<T>::epsilon();
  M x = f;
  for (int it = 0; it < max_iterations; ++it) {
    // X^-T = cofactor(X) / det(X).
    M cof;
    cof(0, 0) = x(1, 1) * x(2, 2) - x(1, 2) * x(2, 1);
    cof(0, 1) = x(1, 2) * x(2, 0) - x(1, 0) * x(2, 2);
    cof(0, 2) = x(1, 0) * x(2, 1) - x(1, 1) * x(2, 0);
    cof(1, 0) = x(0, 2) * x(2, 1) - x(0, 1) * x(2, 2);
    cof(1, 1) = x(0, 0) * x(2, 2) - x(0, 2) * x(2, 0);
    cof(1, 2) = x(0, 1) * x(2, 0) - x(0, 0) * x(2, 1);
    cof(2, 0) = x(0, 1) * x(1, 2) - x(0, 2) * x(1, 1);
    cof(2, 1) = x(0, 2) * x(1, 0) - x(0, 0) * x(1, 2);
    cof(2, 2) = x(0, 0) * x(1, 1) - x(0, 1) * x(1, 0);
    const T det = x(0, 0) * cof(0, 0) + x(0, 1) * cof(0, 1) + x(0, 2) * cof(0, 2);
    // Relative to the scale of x: nearly singular or inverted matrices go to the SVD.
    const T scale = x.squaredNorm() * x.norm();
    if (!(det > T(1e-3) * scale)) return false;
    const M next = T(0.5) * (x + cof * (T(1) / det));
    const T change = (next - x).squaredNorm();
    x = next;
    if (change <= kTol * kTol * T(3)) {
      *r = x;
      return true;
    }
  }
  return false;
}

}  // namespace mpm
