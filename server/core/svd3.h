// Fast, robust singular value decomposition of 3x3 matrices (deformation gradients).
//
// Svd3(f, &u, &sigma, &v) factors a 3x3 matrix f = u * diag(sigma) * v^T, where u and v are 3x3
// proper rotations (det = +1) and sigma is a 3-vector with sigma(0) >= sigma(1) >= |sigma(2)| and
// sigma(0), sigma(1) >= 0; sigma(2) carries the sign of det(f). This is the "polar" or
// rotation-variant SVD used by hyperelastic MPM constitutive models. Svd3(f) returns the same
// factors in an Svd3Result. All outputs use the scalar type of f (float or double).
//
// Method after A. McAdams, A. Selle, R. Tamstorf, J. Teran, E. Sifakis, "Computing the Singular
// Value Decomposition of 3x3 matrices with minimal branching and elementary floating point
// operations", Technical Report TR1690, University of Wisconsin-Madison, 2011:
//   1. cyclic Jacobi eigen-decomposition of f^T f, accumulating v;
//   2. b = f v with columns sorted by descending norm (swaps keep det(v) = +1);
//   3. Givens QR of b, accumulating u; sigma = diag(r), signs fixed so u stays a rotation.
// Rotations are exact (sqrt and division, no approximate rsqrt). f is first scaled to unit
// max-abs entry, so any finite input works regardless of magnitude; repeated or zero singular
// values, rank-deficient and zero matrices and reflections yield finite, valid factors.
#pragma once

#include <cmath>
#include <limits>
#include <utility>

#include <Eigen/Core>

namespace mpm {

template <typename T>
struct Svd3Result {
  Eigen::Matrix<T, 3, 3> u;
  Eigen::Matrix<T, 3, 1> sigma;
  Eigen::Matrix<T, 3, 3> v;
};

namespace svd3_internal {

// Maximum number of cyclic Jacobi sweeps.
inline constexpr int kMaxSweeps = 8;

// Column-major index into a 3x3 array.
constexpr int Idx(int row, int col) { return row + 3 * col; }

// Jacobi rotation in the (P, Q) plane zeroing s_pq of a symmetric matrix; r is the third index.
// Returns false without touching anything when s_pq is negligible against the diagonal (or,
// for the unit-scaled input, below eps^2 in absolute terms).
template <typename T, int P, int Q>
inline bool JacobiRotate(T& s_pp, T& s_qq, T& s_pq, T& s_rp, T& s_rq, T* v) {
  constexpr T kEps = std::numeric_limits<T>::epsilon();
  const T limit = kEps * (std::abs(s_pp) + std::abs(s_qq));
  if (!(std::abs(s_pq) > (limit > kEps * kEps ? limit : kEps * kEps))) return false;
  // Classic stable rotation t = sign(theta) / (|theta| + sqrt(theta^2 + 1)),
  // theta = (s_qq - s_pp) / (2 s_pq), written as t = z / w to avoid dividing by s_pq; then
  // c = 1 / sqrt(t^2 + 1) = w / sqrt(w^2 + z^2), s = t c.
  const T d = s_qq - s_pp;
  const T e = T(2) * s_pq;
  const T w = std::abs(d) + std::sqrt(d * d + e * e);
  const T z = d >= T(0) ? e : -e;
  const T t = z / w;
  const T inv_norm = T(1) / std::sqrt(w * w + z * z);
  const T c = w * inv_norm;
  const T s = z * inv_norm;
  // Update the symmetric matrix.
  s_pp -= t * s_pq;
  s_qq += t * s_pq;
  s_pq = T(0);
  const T rp = s_rp;
  const T rq = s_rq;
  s_rp = c * rp - s * rq;
  s_rq = s * rp + c * rq;
  // Accumulate v = v * J.
  for (int i = 0; i < 3; ++i) {
    const T vp = v[Idx(i, P)];
    const T vq = v[Idx(i, Q)];
    v[Idx(i, P)] = c * vp - s * vq;
    v[Idx(i, Q)] = s * vp + c * vq;
  }
  return true;
}

// Branch-free conditional swap of columns I, J of b and v (and their norms), negating the new
// column J so det(v) is preserved.
template <typename T, int I, int J>
inline void SortColumns(T* b, T* v, T* norm2) {
  const bool swap = norm2[I] < norm2[J];
  for (int k = 0; k < 3; ++k) {
    const T bi = b[Idx(k, I)];
    const T bj = b[Idx(k, J)];
    b[Idx(k, I)] = swap ? bj : bi;
    b[Idx(k, J)] = swap ? -bi : bj;
    const T vi = v[Idx(k, I)];
    const T vj = v[Idx(k, J)];
    v[Idx(k, I)] = swap ? vj : vi;
    v[Idx(k, J)] = swap ? -vi : vj;
  }
  const T ni = norm2[I];
  const T nj = norm2[J];
  norm2[I] = swap ? nj : ni;
  norm2[J] = swap ? ni : nj;
}

// Givens rotation on rows P, Q of b zeroing b(Q, P); accumulates u = u * G^T.
template <typename T, int P, int Q>
inline void GivensQr(T* b, T* u) {
  const T a = b[Idx(P, P)];
  const T e = b[Idx(Q, P)];
  const T rho2 = a * a + e * e;
  // Identity rotation when both entries are (numerically) zero.
  const bool zero = !(rho2 >= std::numeric_limits<T>::min());
  const T rho = std::sqrt(rho2);
  const T inv_rho = T(1) / (zero ? T(1) : rho);
  const T c = zero ? T(1) : a * inv_rho;
  const T s = zero ? T(0) : e * inv_rho;
  b[Idx(P, P)] = zero ? a : rho;
  b[Idx(Q, P)] = zero ? e : T(0);
  for (int j = P + 1; j < 3; ++j) {
    const T bp = b[Idx(P, j)];
    const T bq = b[Idx(Q, j)];
    b[Idx(P, j)] = c * bp + s * bq;
    b[Idx(Q, j)] = c * bq - s * bp;
  }
  for (int i = 0; i < 3; ++i) {
    const T up = u[Idx(i, P)];
    const T uq = u[Idx(i, Q)];
    u[Idx(i, P)] = c * up + s * uq;
    u[Idx(i, Q)] = c * uq - s * up;
  }
}

// Negates sigma I and sigma 2 together with the matching columns of u (det(u) unchanged).
template <typename T, int I>
inline void FlipWithLast(T* u, T* sigma) {
  sigma[I] = -sigma[I];
  sigma[2] = -sigma[2];
  for (int k = 0; k < 3; ++k) {
    u[Idx(k, I)] = -u[Idx(k, I)];
    u[Idx(k, 2)] = -u[Idx(k, 2)];
  }
}

// Swaps singular triplets I and J, negating the new columns J of u and v (product and dets kept).
template <typename T, int I, int J>
inline void SwapTriplets(T* u, T* sigma, T* v) {
  std::swap(sigma[I], sigma[J]);
  for (int k = 0; k < 3; ++k) {
    const T ui = u[Idx(k, I)];
    u[Idx(k, I)] = u[Idx(k, J)];
    u[Idx(k, J)] = -ui;
    const T vi = v[Idx(k, I)];
    v[Idx(k, I)] = v[Idx(k, J)];
    v[Idx(k, J)] = -vi;
  }
}

}  // namespace svd3_internal

// f = u * diag(sigma) * v^T; see the file comment for the conventions.
template <typename T>
inline void Svd3(const Eigen::Matrix<T, 3, 3>& f, Eigen::Matrix<T, 3, 3>* u,
                 Eigen::Matrix<T, 3, 1>* sigma, Eigen::Matrix<T, 3, 3>* v) {
  using svd3_internal::Idx;

  // Scale f to unit max-abs entry so squares stay in range for any finite input.
  T max_abs = T(0);
  for (int i = 0; i < 9; ++i) {
    const T x = std::abs(f.data()[i]);
    max_abs = x > max_abs ? x : max_abs;
  }
  const T scale = max_abs > std::numeric_limits<T>::min() ? max_abs : std::numeric_limits<T>::min();
  const T inv_scale = T(1) / scale;
  T fd[9];
  for (int i = 0; i < 9; ++i) fd[i] = f.data()[i] * inv_scale;

  // Upper triangle of S = f^T f.
  T s00 = fd[0] * fd[0] + fd[1] * fd[1] + fd[2] * fd[2];
  T s11 = fd[3] * fd[3] + fd[4] * fd[4] + fd[5] * fd[5];
  T s22 = fd[6] * fd[6] + fd[7] * fd[7] + fd[8] * fd[8];
  T s01 = fd[0] * fd[3] + fd[1] * fd[4] + fd[2] * fd[5];
  T s02 = fd[0] * fd[6] + fd[1] * fd[7] + fd[2] * fd[8];
  T s12 = fd[3] * fd[6] + fd[4] * fd[7] + fd[5] * fd[8];

  // Cyclic Jacobi sweeps until no pair needs a rotation.
  T vd[9] = {T(1), T(0), T(0), T(0), T(1), T(0), T(0), T(0), T(1)};
  for (int sweep = 0; sweep < svd3_internal::kMaxSweeps; ++sweep) {
    const bool r01 = svd3_internal::JacobiRotate<T, 0, 1>(s00, s11, s01, s02, s12, vd);
    const bool r02 = svd3_internal::JacobiRotate<T, 0, 2>(s00, s22, s02, s01, s12, vd);
    const bool r12 = svd3_internal::JacobiRotate<T, 1, 2>(s11, s22, s12, s01, s02, vd);
    if (!(r01 || r02 || r12)) break;
  }

  // b = f v.
  T bd[9];
  for (int j = 0; j < 3; ++j) {
    for (int i = 0; i < 3; ++i) {
      bd[Idx(i, j)] = fd[Idx(i, 0)] * vd[Idx(0, j)] + fd[Idx(i, 1)] * vd[Idx(1, j)] +
                      fd[Idx(i, 2)] * vd[Idx(2, j)];
    }
  }

  // Sort columns of b (and v) by descending squared norm.
  T norm2[3];
  for (int j = 0; j < 3; ++j) {
    norm2[j] = bd[Idx(0, j)] * bd[Idx(0, j)] + bd[Idx(1, j)] * bd[Idx(1, j)] +
               bd[Idx(2, j)] * bd[Idx(2, j)];
  }
  svd3_internal::SortColumns<T, 0, 1>(bd, vd, norm2);
  svd3_internal::SortColumns<T, 0, 2>(bd, vd, norm2);
  svd3_internal::SortColumns<T, 1, 2>(bd, vd, norm2);

  // QR of b by Givens rotations: b = u r.
  T ud[9] = {T(1), T(0), T(0), T(0), T(1), T(0), T(0), T(0), T(1)};
  svd3_internal::GivensQr<T, 0, 1>(bd, ud);
  svd3_internal::GivensQr<T, 0, 2>(bd, ud);
  svd3_internal::GivensQr<T, 1, 2>(bd, ud);
  T sd[3] = {bd[Idx(0, 0)] * scale, bd[Idx(1, 1)] * scale, bd[Idx(2, 2)] * scale};

  // Make sigma(0), sigma(1) non-negative, pushing signs into sigma(2).
  if (sd[0] < T(0)) svd3_internal::FlipWithLast<T, 0>(ud, sd);
  if (sd[1] < T(0)) svd3_internal::FlipWithLast<T, 1>(ud, sd);

  // Enforce sigma(0) >= sigma(1) >= |sigma(2)| against rounding on (near-)repeated values.
  if (sd[0] < sd[1]) svd3_internal::SwapTriplets<T, 0, 1>(ud, sd, vd);
  if (sd[1] < std::abs(sd[2])) {
    svd3_internal::SwapTriplets<T, 1, 2>(ud, sd, vd);
    if (sd[1] < T(0)) svd3_internal::FlipWithLast<T, 1>(ud, sd);
    if (sd[0] < sd[1]) svd3_internal::SwapTriplets<T, 0, 1>(ud, sd, vd);
  }

  *u = Eigen::Map<const Eigen::Matrix<T, 3, 3>>(ud);
  *sigma = Eigen::Map<const Eigen::Matrix<T, 3, 1>>(sd);
  *v = Eigen::Map<const Eigen::Matrix<T, 3, 3>>(vd);
}

// Struct-returning convenience overload of Svd3.
template <typename T>
inline Svd3Result<T> Svd3(const Eigen::Matrix<T, 3, 3>& f) {
  Svd3Result<T> result;
  Svd3(f, &result.u, &result.sigma, &result.v);
  return result;
}

}  // namespace mpm
