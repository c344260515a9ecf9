// Svd3 (svd3.h) of up to N matrices at once, across vector lanes: the same method, the same
// conventions (u, v proper rotations, sigma(0) >= sigma(1) >= |sigma(2)|, sigma(2) with the
// sign of det f), each lane's arithmetic that of Svd3 with its branches turned into selects.
// A lane whose Jacobi sweeps have converged keeps its values while others sweep on, so a
// lane's result does not depend on its neighbours. Structure of arrays: e[r][c][b] is element
// (r, c) of lane b (corotated_lanes.h's Mat3Lanes).
#pragma once

#include <cmath>
#include <limits>

#include "core/constitutive/corotated_lanes.h"
#include "core/svd3.h"
#include "core/types.h"

namespace mpm {
namespace svd3_lanes_internal {

using svd3_internal::Idx;

// Svd3's JacobiRotate for one lane, applied only where `live`; returns whether it rotated.
template <int P, int Q>
inline int JacobiRotate(int live, Real& s_pp, Real& s_qq, Real& s_pq, Real& s_rp, Real& s_rq,
                        Real* v) {
  constexpr Real kEps = std::numeric_limits<Real>::epsilon();
  const Real limit = kEps * (std::abs(s_pp) + std::abs(s_qq));
  const int rotate = live & (std::abs(s_pq) > (limit > kEps * kEps ? limit : kEps * kEps));
  const Real d = s_qq - s_pp;
  const Real e = Real(2) * s_pq;
  const Real w = std::abs(d) + std::sqrt(d * d + e * e);
  const Real z = d >= Real(0) ? e : -e;
  // A lane that does not rotate divides by 1 and keeps everything.
  const Real t = rotate ? z / w : Real(0);
  const Real inv_norm = Real(1) / std::sqrt(rotate ? w * w + z * z : Real(1));
  const Real c = rotate ? w * inv_norm : Real(1);
  const Real s = rotate ? z * inv_norm : Real(0);
  const Real pp = s_pp - t * s_pq, qq = s_qq + t * s_pq;
  s_pp = rotate ? pp : s_pp;
  s_qq = rotate ? qq : s_qq;
  s_pq = rotate ? Real(0) : s_pq;
  const Real rp = s_rp, rq = s_rq;
  s_rp = rotate ? c * rp - s * rq : rp;
  s_rq = rotate ? s * rp + c * rq : rq;
  for (int i = 0; i < 3; ++i) {
    const Real vp = v[Idx(i, P)], vq = v[Idx(i, Q)];
    v[Idx(i, P)] = rotate ? c * vp - s * vq : vp;
    v[Idx(i, Q)] = rotate ? s * vp + c * vq : vq;
  }
  return rotate;
}

// Negates sigma I and sigma 2 with the matching columns of u where `flip`.
template <int I>
inline void FlipWithLast(int flip, Real* u, Real* sigma) {
  const Real sign = flip ? Real(-1) : Real(1);
  sigma[I] *= sign;
  sigma[2] *= sign;
  for (int k = 0; k < 3; ++k) {
    u[Idx(k, I)] *= sign;
    u[Idx(k, 2)] *= sign;
  }
}

// Swaps singular triplets I and J where `swap`, negating the new columns J of u and v.
template <int I, int J>
inline void SwapTriplets(int swap, Real* u, Real* sigma, Real* v) {
  const Real si = sigma[I], sj = sigma[J];
  sigma[I] = swap ? sj : si;
  sigma[J] = swap ? si : sj;
  for (int k = 0; k < 3; ++k) {
    const Real ui = u[Idx(k, I)], uj = u[Idx(k, J)];
    u[Idx(k, I)] = swap ? uj : ui;
    u[Idx(k, J)] = swap ? -ui : uj;
    const Real vi = v[Idx(k, I)], vj = v[Idx(k, J)];
    v[Idx(k, I)] = swap ? vj : vi;
    v[Idx(k, J)] = swap ? -vi : vj;
  }
}

}  // namespace svd3_lanes_internal

// f = u diag(sigma) v^T per lane, sigma[k][b] the k-th singular value of lane b. Each step is
// a loop over the lanes, which the compiler vectorises (square roots need -fno-math-errno).
template <int N>
inline void Svd3Lanes(const corotated::Mat3Lanes<N>& f, corotated::Mat3Lanes<N>* u,
                      Real (&sigma)[3][N], corotated::Mat3Lanes<N>* v) {
  using svd3_internal::Idx;
  namespace in = svd3_lanes_internal;
  Real fd[9][N], scale[N], s[6][N], vd[9][N];  // s: s00, s11, s22, s01, s02, s12
  int live[N];
  for (int b = 0; b < N; ++b) {
    // Scale to unit max-abs entry (Svd3's first step), then the upper triangle of f^T f.
    Real m[9];
    Real max_abs = 0;
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) {
        m[Idx(r, c)] = f.e[r][c][b];
        const Real x = std::abs(m[Idx(r, c)]);
        max_abs = x > max_abs ? x : max_abs;
      }
    scale[b] = max_abs > std::numeric_limits<Real>::min() ? max_abs : std::numeric_limits<Real>::min();
    const Real inv_scale = Real(1) / scale[b];
    for (int i = 0; i < 9; ++i) fd[i][b] = m[i] * inv_scale;
    for (int i = 0; i < 9; ++i) m[i] *= inv_scale;
    s[0][b] = m[0] * m[0] + m[1] * m[1] + m[2] * m[2];
    s[1][b] = m[3] * m[3] + m[4] * m[4] + m[5] * m[5];
    s[2][b] = m[6] * m[6] + m[7] * m[7] + m[8] * m[8];
    s[3][b] = m[0] * m[3] + m[1] * m[4] + m[2] * m[5];
    s[4][b] = m[0] * m[6] + m[1] * m[7] + m[2] * m[8];
    s[5][b] = m[3] * m[6] + m[4] * m[7] + m[5] * m[8];
    for (int i = 0; i < 9; ++i) vd[i][b] = i % 4 == 0;
    live[b] = 1;
  }
  // Svd3 stops after the first sweep without a rotation; a lane stops sweeping then.
  for (int sweep = 0; sweep < svd3_internal::kMaxSweeps; ++sweep) {
    int any = 0;
    for (int b = 0; b < N; ++b) {
      Real s00 = s[0][b], s11 = s[1][b], s22 = s[2][b], s01 = s[3][b], s02 = s[4][b], s12 = s[5][b];
      Real vl[9];
      for (int i = 0; i < 9; ++i) vl[i] = vd[i][b];
      const int r01 = in::JacobiRotate<0, 1>(live[b], s00, s11, s01, s02, s12, vl);
      const int r02 = in::JacobiRotate<0, 2>(live[b], s00, s22, s02, s01, s12, vl);
      const int r12 = in::JacobiRotate<1, 2>(live[b], s11, s22, s12, s01, s02, vl);
      s[0][b] = s00, s[1][b] = s11, s[2][b] = s22, s[3][b] = s01, s[4][b] = s02, s[5][b] = s12;
      for (int i = 0; i < 9; ++i) vd[i][b] = vl[i];
      live[b] = r01 | r02 | r12;
      any |= live[b];
    }
    if (!any) break;
  }
  for (int b = 0; b < N; ++b) {
    Real fl[9], vl[9], bd[9];
    for (int i = 0; i < 9; ++i) {
      fl[i] = fd[i][b];
      vl[i] = vd[i][b];
    }
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i)
        bd[Idx(i, j)] = fl[Idx(i, 0)] * vl[Idx(0, j)] + fl[Idx(i, 1)] * vl[Idx(1, j)] +
                        fl[Idx(i, 2)] * vl[Idx(2, j)];
    Real norm2[3];
    for (int j = 0; j < 3; ++j)
      norm2[j] = bd[Idx(0, j)] * bd[Idx(0, j)] + bd[Idx(1, j)] * bd[Idx(1, j)] + bd[Idx(2, j)] * bd[Idx(2, j)];
    svd3_internal::SortColumns<Real, 0, 1>(bd, vl, norm2);
    svd3_internal::SortColumns<Real, 0, 2>(bd, vl, norm2);
    svd3_internal::SortColumns<Real, 1, 2>(bd, vl, norm2);
    Real ud[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    svd3_internal::GivensQr<Real, 0, 1>(bd, ud);
    svd3_internal::GivensQr<Real, 0, 2>(bd, ud);
    svd3_internal::GivensQr<Real, 1, 2>(bd, ud);
    Real sd[3] = {bd[Idx(0, 0)] * scale[b], bd[Idx(1, 1)] * scale[b], bd[Idx(2, 2)] * scale[b]};
    in::FlipWithLast<0>(sd[0] < 0, ud, sd);
    in::FlipWithLast<1>(sd[1] < 0, ud, sd);
    in::SwapTriplets<0, 1>(sd[0] < sd[1], ud, sd, vl);
    const int fix = sd[1] < std::abs(sd[2]);
    in::SwapTriplets<1, 2>(fix, ud, sd, vl);
    in::FlipWithLast<1>(fix & (sd[1] < 0), ud, sd);
    in::SwapTriplets<0, 1>(fix & (sd[0] < sd[1]), ud, sd, vl);
    for (int c = 0; c < 3; ++c) {
      sigma[c][b] = sd[c];
      for (int r = 0; r < 3; ++r) {
        u->e[r][c][b] = ud[Idx(r, c)];
        v->e[r][c][b] = vl[Idx(r, c)];
      }
    }
  }
}

}  // namespace mpm
