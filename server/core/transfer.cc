#include "core/transfer.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include <Eigen/LU>
#include <omp.h>

#include "core/bspline_weights.h"
#include "core/collider_contact.h"
#include "core/constitutive/corotated.h"
#include "core/constitutive/corotated_lanes.h"
#include "core/constitutive/fluid.h"
#include "core/constitutive/neo_hookean.h"
#include "core/constitutive/plasticine.h"
#include "core/constitutive/plasticine_lanes.h"
#include "core/constitutive/sand.h"
#include "core/constitutive/sand_lanes.h"
#include "core/constitutive/snow.h"
#include "core/grid_update.h"
#include "core/hot_kernel.h"
#include "core/layer_queue.h"
#include "core/node_lanes.h"
#include "core/svd3_lanes.h"

namespace mpm {
namespace {

// G2P's particle blocks handed to a thread at a time. Consecutive blocks hold consecutive particles
// (the solver sorts them by block), so larger chunks mean fewer cache lines of particle data
// written by two threads; small enough to keep both threads busy.
constexpr int kBlocksPerChunk = 16;

// A block's particles touch nodes [0, 6) per axis relative to the block's first node.
constexpr int kLocal = kScatterWidth;

// P2G's scatter buffer: (momentum xyz, mass) per node of a particle block's neighbourhood,
// split by the particles' first stencil node along z. rows[k][i][j] holds the sums, over the
// particles whose stencil starts at z node k, for z nodes k .. k + 3 of row (i, j) (node
// k + m in lanes 4 m .. 4 m + 3; node k + 3 is outside every such stencil and stays zero).
// A particle adds its 3 x 3 stencil rows as 9 whole aligned rows of 4 nodes, always at the
// same addresses for the same k, so store-to-load forwarding holds from one particle to the
// next; FlushBlock adds the four shifted copies up, in the order k = 0, 1, 2, 3.
// Also ScatterBlock's per-particle node terms of a batch of kScatterBatch (B, Di, Dj there:
// 4-node rows whose node 3 is never written), zeroed once with the buffer, not per block.
constexpr int kScatterBatch = 16;
struct LocalBuffer {
  alignas(64) Real rows[kBlockWidth][kLocal][kLocal][4 * kBlockWidth];
  alignas(64) Real terms[kScatterBatch][3][4 * kBlockWidth] = {};
};
// G2P's gathered velocities, unpadded, plus one node: a particle's loads are 4-node rows
// from its stencil's first node, and the last row's 4th node is past the array.
struct GatherBuffer {
  Vec4 nodes[kLocal][kLocal][kLocal];
  Vec4 pad;
};

// Offset inside the local buffer of the first stencil node, in [0, kBlockWidth).
inline Vec3i LocalBase(const BSplineStencil& s, const Vec3i& block) {
  return s.base - block * kBlockWidth;
}

// The rows along one axis that the block at offset `shift` (0 or 1) shares with a particle
// block's buffer, clipped to the rows [lo, hi) its particles touch: buffer rows
// [*begin, *begin + count), which are that block's rows from *begin - shift * kBlockWidth.
// The count may be 0 or negative: nothing shared.
inline int SharedRows(int shift, int lo, int hi, int* begin) {
  const int first = shift * kBlockWidth;
  *begin = std::max(first, lo);
  return std::min(first + kBlockWidth, hi) - *begin;
}

// Copies rows of kCount nodes (z fastest) of a grid block, ni x nj of them, into the local
// buffer starting at `dst`; a fixed count keeps the compiler from emitting a slow `rep movs`.
template <int kCount>
inline void CopyRows(const GridNode* src, int ni, int nj, Vec4* dst) {
  for (int i = 0; i < ni; ++i)
    for (int j = 0; j < nj; ++j) {
      const GridNode* row = src + NodeInBlock(i, j, 0);
      Vec4* out = dst + (i * kLocal + j) * kLocal;
      for (int k = 0; k < kCount; ++k) out[k] = Eigen::Map<const Vec4, Eigen::Aligned16>(row[k].v);
    }
}

// A material's constants that the stress needs, derived once per run of particles that share
// it (a block's particles mostly do): the sand cone's slope takes a sine.
struct StressConstants {
  int material = -1;  // index into Model::materials these are for
  Real mu = 0, lambda = 0;  // Lame parameters, Pa
  sand::Cone cone;
  plasticine::Yield yield;
};

inline void DeriveConstants(const Material& mat, int index, StressConstants* k) {
  k->material = index;
  k->mu = mat.Mu();
  k->lambda = mat.Lambda();
  if (mat.type == MaterialType::kSand) k->cone = {k->mu, k->lambda, mat.SandAlpha(), mat.SandTipStrain()};
  if (mat.type == MaterialType::kPlasticine)
    k->yield = {k->mu, k->lambda, mat.yield_stress, mat.plastic_hardening};
}

// P(F) F^T of a particle of the models without a lane path in ScatterBlock (viscous fluid,
// Neo-Hookean), updating the Neo-Hookean F to (I + dt C) F.
inline Mat3 OneParticleStress(const Material& mat, const StressConstants& k, Real dt,
                              const Mat3& c, Mat3* f, Real j) {
  if (mat.type == MaterialType::kFluid) {
    if (mat.viscosity > 0)
      return fluid::KirchhoffStress(mat.bulk_modulus, j) + fluid::ViscousStress(mat.viscosity, c, j);
    return fluid::KirchhoffStress(mat.bulk_modulus, j);
  }
  *f = (Mat3::Identity() + dt * c) * *f;
  return neo_hookean::KirchhoffStress(*f, k.mu, k.lambda);
}

// The positions in grid units (x / dx) of particles order[first + b], b < n, as
// structure of arrays; entries from n to N repeat the last particle's.
template <int N>
inline void GridPositions(const Particles& ps, const std::vector<std::uint32_t>& order,
                          std::uint32_t first, int n, Real inv_dx, Real (&g)[3][N]) {
  for (int b = 0; b < N; ++b) {
    const Vec3& x = ps.x[order[first + std::min(b, n - 1)]];
    for (int a = 0; a < 3; ++a) g[a][b] = x(a) * inv_dx;
  }
}

// Scatters the particles of one block into `local` (zeroed first), in particle order, updating
// F and Jp of solids. Compiled for AVX2 + FMA too, picked at load time where the CPU has them.
MPM_HOT_KERNEL void ScatterBlock(const Model& model, Real dt, const SparseGrid::ParticleBlock& pb,
                                 const std::vector<std::uint32_t>& order, Particles& ps,
                                 LocalBuffer* local_buffer, ParticleFault* fault) {
  const Real dx = model.dx;
  const Real inv_dx = 1 / dx;
  const Real stress_scale = -dt * 4 * inv_dx * inv_dx;
  LocalBuffer& local = *local_buffer;
  // Only the rows the particles touch are zeroed, summed (ParticleToGrid) and read.
  for (int k = 0; k < kBlockWidth; ++k)
    for (int i = pb.lo[0]; i < pb.hi[0]; ++i)
      for (int j = pb.lo[1]; j < pb.hi[1]; ++j) StoreRow(local.rows[k][i][j], NodeRow{});
  StressConstants constants;
  // In batches: F, plasticity and the affine matrices, then the stencils and node lanes,
  // then the scatter; short loops whose iterations the core overlaps (one particle's whole
  // chain is too long for its window).
  constexpr int kBatch = kScatterBatch;
  Mat3 affine[kBatch];
  alignas(64) Real grid_x[3][kBatch];
  alignas(64) StencilBatch<kBatch> st;
  // Lanes of the elastic path: C, F, trial F, R, stress, Lame parameters; of the SVD path
  // (sand, plasticine): U, sigma, V of the trial F.
  alignas(64) corotated::Mat3Lanes<kBatch> lanes_c, lanes_f, lanes_trial, lanes_r, lanes_tau;
  alignas(64) Real lanes_mu[kBatch], lanes_lambda[kBatch];
  alignas(64) corotated::Mat3Lanes<kBatch> lanes_u, lanes_v;
  alignas(64) Real lanes_sigma[3][kBatch];
  // Sand's and plasticine's lanes: constants, Jp, the new F and the stress.
  alignas(64) sand::ConeLanes<kBatch> cone;
  alignas(64) plasticine::YieldLanes<kBatch> yield;
  alignas(64) Real sand_jp[kBatch], clay_jp[kBatch];
  alignas(64) corotated::Mat3Lanes<kBatch> sand_f, sand_tau, clay_f, clay_tau;
  // Per particle B, Di, Dj below: 4-node rows, node 3 always zero.
  auto& terms = local.terms;
  for (std::uint32_t o0 = pb.begin; o0 < pb.end; o0 += kBatch) {
    const int nbatch = static_cast<int>(std::min<std::uint32_t>(kBatch, pb.end - o0));
    // Affine momentum matrix in grid units: (m C + stress term) dx, applied to (i - fx).
    const auto set_affine = [&](int b, std::uint32_t p, const Mat3& tau) {
      const Material& mat = model.materials[ps.material[p]];
      if (mat.type != MaterialType::kFluid && !std::isfinite(ps.f[p].sum() + ps.jp[p]) &&
          p < fault->particle)
        *fault = {p, "non-finite deformation gradient"};
      affine[b] = ((stress_scale * ps.vol0[p]) * tau + ps.mass[p] * ps.c[p]) * dx;
    };
    const auto one_particle = [&](int b, std::uint32_t p) {
      const Material& mat = model.materials[ps.material[p]];
      if (ps.material[p] != constants.material) DeriveConstants(mat, ps.material[p], &constants);
      set_affine(b, p, OneParticleStress(mat, constants, dt, ps.c[p], &ps.f[p], ps.j[p]));
    };
    // Elastic particles and snow (whose stress needs only the polar rotation R while it is
    // inside its elastic band) go through the lanes below; the others one at a time.
    int rotation[kBatch] = {}, svd[kBatch] = {};
    int rotations = 0, svds = 0;
    const auto load_lane = [&](int b, std::uint32_t p) {
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) {
          lanes_c.e[r][c][b] = ps.c[p](r, c);
          lanes_f.e[r][c][b] = ps.f[p](r, c);
        }
    };
    for (int b = 0; b < nbatch; ++b) {
      const std::uint32_t p = order[o0 + b];
      const Material& mat = model.materials[ps.material[p]];
      if (mat.type == MaterialType::kFluid && mat.viscosity <= 0) {
        // Inviscid fluid: tau = K (J - 1) I, so the stress term is a diagonal.
        const Real pressure = stress_scale * ps.vol0[p] * fluid::KirchhoffPressure(mat.bulk_modulus, ps.j[p]);
        affine[b] = (ps.mass[p] * dx) * ps.c[p] + (pressure * dx) * Mat3::Identity();
      } else if (mat.type == MaterialType::kElastic || mat.type == MaterialType::kSnow) {
        if (ps.material[p] != constants.material) DeriveConstants(mat, ps.material[p], &constants);
        // Hardening uses the Jp of the previous step, as the seed does.
        const Real h = mat.type == MaterialType::kSnow ? snow::Hardening(mat.hardening, ps.jp[p]) : Real(1);
        lanes_mu[b] = constants.mu * h;
        lanes_lambda[b] = constants.lambda * h;
        load_lane(b, p);
        rotation[b] = 1;
        ++rotations;
      } else if (mat.type == MaterialType::kSand || mat.type == MaterialType::kPlasticine) {
        lanes_mu[b] = lanes_lambda[b] = 0;  // unused: their constants come per particle below
        load_lane(b, p);
        svd[b] = 1;
        ++svds;
      } else {  // viscous fluid, Neo-Hookean
        one_particle(b, p);
      }
    }
    if (rotations + svds > 0) {
      for (int b = 0; b < kBatch; ++b) {
        if (rotation[b] || svd[b]) continue;
        for (int r = 0; r < 3; ++r)  // lanes without a particle of these paths: C = 0, F = I
          for (int c = 0; c < 3; ++c) {
            lanes_c.e[r][c][b] = 0;
            lanes_f.e[r][c][b] = r == c;
          }
        lanes_mu[b] = lanes_lambda[b] = 0;
      }
      corotated::TrialF(dt, lanes_c, lanes_f, &lanes_trial);
    }
    const auto lane = [](const corotated::Mat3Lanes<kBatch>& m, int b) {
      Mat3 out;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) out(r, c) = m.e[r][c][b];
      return out;
    };
    // Elastic and snow lanes that need the SVD after all (svd[b] = 2): snow outside its band
    // (the clamp changes F and Jp) and F the polar iteration refuses (inverted, degenerate).
    if (rotations > 0) {
      for (int b = 0; b < nbatch; ++b) {
        if (!rotation[b]) continue;
        const Material& mat = model.materials[ps.material[order[o0 + b]]];
        if (mat.type == MaterialType::kSnow && !snow::InsideElasticBand(lane(lanes_trial, b), mat.theta_c, mat.theta_s)) {
          rotation[b] = 0;
          svd[b] = 2;
          ++svds;
        }
      }
      int converged[kBatch];
      corotated::PolarRotations(lanes_trial, &lanes_r, converged);
      corotated::KirchhoffStressesFromRotations(lanes_trial, lanes_r, lanes_mu, lanes_lambda, &lanes_tau);
      for (int b = 0; b < nbatch; ++b) {
        if (!rotation[b]) continue;
        if (!converged[b]) {
          svd[b] = 2;
          ++svds;
          continue;
        }
        const std::uint32_t p = order[o0 + b];
        ps.f[p] = lane(lanes_trial, b);
        set_affine(b, p, lane(lanes_tau, b));
      }
    }
    if (svds > 0) {
      // The SVD of the trial F across lanes; then sand's and plasticine's return mappings
      // across lanes, and per particle snow's clamp or the corotated stress.
      Svd3Lanes(lanes_trial, &lanes_u, lanes_sigma, &lanes_v);
      int kind[kBatch] = {};  // 1: sand, 2: plasticine
      int sands = 0, clays = 0;
      for (int b = 0; b < nbatch; ++b) {
        if (svd[b] != 1) continue;
        const std::uint32_t p = order[o0 + b];
        const Material& mat = model.materials[ps.material[p]];
        if (ps.material[p] != constants.material) DeriveConstants(mat, ps.material[p], &constants);
        if (mat.type == MaterialType::kSand) {
          cone.Set(b, constants.cone);
          sand_jp[b] = ps.jp[p];
          kind[b] = 1;
          ++sands;
        } else {
          yield.Set(b, constants.yield);
          clay_jp[b] = ps.jp[p];
          kind[b] = 2;
          ++clays;
        }
      }
      // Lanes without a particle of the model compute on benign values.
      if (sands > 0) {
        for (int b = 0; b < kBatch; ++b)
          if (kind[b] != 1) cone.Set(b, {1, 0, 0, 0}), sand_jp[b] = 1;
        sand_f = lanes_trial;
        sand::ReturnMappings(cone, lanes_u, lanes_sigma, lanes_v, &sand_f, sand_jp, &sand_tau);
      }
      if (clays > 0) {
        for (int b = 0; b < kBatch; ++b)
          if (kind[b] != 2) yield.Set(b, {1, 0, 0, 0}), clay_jp[b] = 1;
        clay_f = lanes_trial;
        plasticine::ReturnMappings(yield, lanes_u, lanes_sigma, lanes_v, &clay_f, clay_jp, &clay_tau);
      }
      for (int b = 0; b < nbatch; ++b) {
        if (!svd[b]) continue;
        const std::uint32_t p = order[o0 + b];
        const Material& mat = model.materials[ps.material[p]];
        if (kind[b]) {
          const bool is_sand = kind[b] == 1;
          ps.f[p] = lane(is_sand ? sand_f : clay_f, b);
          ps.jp[p] = is_sand ? sand_jp[b] : clay_jp[b];
          set_affine(b, p, lane(is_sand ? sand_tau : clay_tau, b));
          continue;
        }
        // Elastic or snow (Lame parameters already hardened).
        const Mat3 u = lane(lanes_u, b), v = lane(lanes_v, b);
        Vec3 sigma(lanes_sigma[0][b], lanes_sigma[1][b], lanes_sigma[2][b]);
        Mat3 f = lane(lanes_trial, b);
        if (mat.type == MaterialType::kSnow) {
          ps.jp[p] = snow::ProjectPlasticity(&sigma, ps.jp[p], mat.theta_c, mat.theta_s);
          f = u * sigma.asDiagonal() * v.transpose();
        }
        ps.f[p] = f;
        set_affine(b, p, corotated::KirchhoffStress(f, u, sigma, v, lanes_mu[b], lanes_lambda[b]));
      }
    }
    GridPositions(ps, order, o0, nbatch, inv_dx, grid_x);
    QuadraticStencils(grid_x, &st);
    for (int b = 0; b < nbatch; ++b) {
      const std::uint32_t p = order[o0 + b];
      const Real mass = ps.mass[p];
      const BSplineStencil s = st[b];
      const Mat3& a = affine[b];
      const Vec3 mv = mass * ps.v[p] - a * s.fx;
      // Node (i, j, k) of the stencil receives w_i w_j w_k (q + i a0 + j a1 + k a2), the mass
      // in lane 3: w_i w_j (B + i Di + j Dj) in row (i, j), where the lanes of node k hold
      // B = w_k (q + k a2), Di = w_k a0, Dj = w_k a1 (node 3: exactly zero).
      // Written as 4-lane nodes and read back as rows by the next loop, by when the stores
      // have left the store buffer (widened in registers, GCC builds the rows lane by lane).
      const NodeLanes q{mv(0), mv(1), mv(2), mass};
      const NodeLanes a0{a(0, 0), a(1, 0), a(2, 0), 0};
      const NodeLanes a1{a(0, 1), a(1, 1), a(2, 1), 0};
      const NodeLanes a2{a(0, 2), a(1, 2), a(2, 2), 0};
      for (int k = 0; k < 3; ++k) {
        const Real wk = s.w[2][k];
        StoreNode(&terms[b][0][4 * k], wk * (q + Real(k) * a2));
        StoreNode(&terms[b][1][4 * k], wk * a0);
        StoreNode(&terms[b][2][4 * k], wk * a1);
      }
    }
    for (int b = 0; b < nbatch; ++b) {
      const BSplineStencil s = st[b];
      const NodeRow base = LoadRow(terms[b][0]), di = LoadRow(terms[b][1]), dj = LoadRow(terms[b][2]);
      const Vec3i lb = LocalBase(s, pb.coord);
      Real* rows = local.rows[lb(2)][lb(0)][lb(1)];
      for (int i = 0; i < 3; ++i) {
        const NodeRow bi = base + Real(i) * di;
        for (int j = 0; j < 3; ++j) {
          Real* row = rows + (i * kLocal + j) * 4 * kBlockWidth;
          StoreRow(row, LoadRow(row) + (s.w[0][i] * s.w[1][j]) * (bi + Real(j) * dj));
        }
      }
    }
  }
}

// Nodes 0 .. 3 (half = 0) or 4, 5 (half = 1: lanes of nodes 6, 7 zero) of scatter buffer row
// (bi, bj): the four shifted copies summed, k = 0 first.
inline NodeRow SumShiftedRows(const LocalBuffer& local, int bi, int bj, int half) {
  const NodeRow r0 = LoadRow(local.rows[0][bi][bj]), r1 = LoadRow(local.rows[1][bi][bj]);
  const NodeRow r2 = LoadRow(local.rows[2][bi][bj]), r3 = LoadRow(local.rows[3][bi][bj]);
  const NodeRow z{};
  if (half) {  // node 4: r2's node 2 + r3's node 1; node 5: r3's node 2
    const NodeRow s2 = __builtin_shufflevector(r2, z, 8, 9, 10, 11, 16, 16, 16, 16, 16, 16, 16, 16, 16, 16, 16, 16);
    const NodeRow s3 = __builtin_shufflevector(r3, z, 4, 5, 6, 7, 8, 9, 10, 11, 16, 16, 16, 16, 16, 16, 16, 16);
    return s2 + s3;
  }
  const NodeRow s1 = __builtin_shufflevector(z, r1, 0, 0, 0, 0, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27);
  const NodeRow s2 = __builtin_shufflevector(z, r2, 0, 0, 0, 0, 0, 0, 0, 0, 16, 17, 18, 19, 20, 21, 22, 23);
  const NodeRow s3 = __builtin_shufflevector(z, r3, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 16, 17, 18, 19);
  return ((r0 + s1) + s2) + s3;
}

// Adds the scatter buffer of particle block `pb_index` to the grid blocks its particles reach;
// into the blocks it comes first in (SparseGrid::first_source) it writes instead, zeros
// where it holds nothing. Only the buffer rows [lo, hi) hold values. A z row (4 nodes) at a
// time; along z the +1 neighbour gets the buffer's 2-node overhang (a half row).
MPM_HOT_KERNEL void FlushBlock(const SparseGrid::ParticleBlock& pb, int pb_index,
                               const LocalBuffer& local, SparseGrid* grid) {
  for (int n = 0; n < 8; ++n) {
    const int slot = pb.neighbor[n];
    if (slot < 0) continue;
    const int a = n >> 2, b = (n >> 1) & 1, half = n & 1;
    GridNode* nodes = grid->block_nodes(slot);
    auto source_row = [&](int bi, int bj) { return SumShiftedRows(local, bi, bj, half); };
    if (grid->first_source(slot) == pb_index) {
      for (int i = 0; i < kBlockWidth; ++i)
        for (int j = 0; j < kBlockWidth; ++j) {
          const int bi = i + a * kBlockWidth, bj = j + b * kBlockWidth;  // buffer row
          const bool held = bi >= pb.lo[0] && bi < pb.hi[0] && bj >= pb.lo[1] && bj < pb.hi[1];
          StoreRow(nodes[NodeInBlock(i, j, 0)].v, held ? source_row(bi, bj) : NodeRow{});
        }
      continue;
    }
    int i0, j0;
    const int ni = SharedRows(a, pb.lo[0], pb.hi[0], &i0);
    const int nj = SharedRows(b, pb.lo[1], pb.hi[1], &j0);
    for (int i = 0; i < ni; ++i)
      for (int j = 0; j < nj; ++j) {
        Real* row = nodes[NodeInBlock(i0 + i - a * kBlockWidth, j0 + j - b * kBlockWidth, 0)].v;
        StoreRow(row, LoadRow(row) + source_row(i0 + i, j0 + j));
      }
  }
}

// A particle's v = sum w v_n and B = sum w v_n (idx - fx)^T (grid units) over its stencil
// (base lb in `local`). Separable, over 4-node z rows from the stencil's first node (the 4th
// node is outside the stencil: its lanes are dropped before the z weights): per i the sums
// over j, T = sum_j w_j row_j and Tj = sum_j j w_j row_j; then per node k of the row
// V = sum_i w_i T, M0 = sum_i i w_i T, M1 = sum_i w_i Tj; with the z weights v = sum_k w_k V_k
// and the first moments m_a = sum w v_n idx_a are m0 = sum_k w_k M0_k, m1 = sum_k w_k M1_k,
// m2 = sum_k k w_k V_k, and B = [m0 m1 m2] - v fx^T. Writes v and C = scale B (column
// major) to out[0, 3) and out[3, 12), with one 16-lane store (out has 16 Reals).
inline void GatherSums(const Vec4 (&local)[kLocal][kLocal][kLocal], const BSplineStencil& s,
                       const Vec3i& lb, Real scale, Real* out) {
  constexpr int kRowReals = 4 * kLocal;  // Reals from one y row to the next
  NodeRow vr{}, m0r{}, m1r{};
  for (int i = 0; i < 3; ++i) {
    const Real* r0 = local[lb(0) + i][lb(1)][lb(2)].data();
    const NodeRow row0 = LoadRow(r0), row1 = LoadRow(r0 + kRowReals), row2 = LoadRow(r0 + 2 * kRowReals);
    const NodeRow w1r1 = s.w[1][1] * row1, w2r2 = s.w[1][2] * row2;
    const NodeRow t = s.w[1][0] * row0 + w1r1 + w2r2;
    const NodeRow tj = w1r1 + Real(2) * w2r2;
    vr += s.w[0][i] * t;
    m0r += (s.w[0][i] * Real(i)) * t;
    m1r += s.w[0][i] * tj;
  }
  const Real wz0 = s.w[2][0], wz1 = s.w[2][1], wz2 = s.w[2][2];
  const NodeRow wz{wz0, wz0, wz0, wz0, wz1, wz1, wz1, wz1, wz2, wz2, wz2, wz2, 0, 0, 0, 0};
  const NodeRow wzk{0, 0, 0, 0, wz1, wz1, wz1, wz1, 2 * wz2, 2 * wz2, 2 * wz2, 2 * wz2, 0, 0, 0, 0};
  const NodeRow vs = DropFourthNode(vr);
  // Node groups: v, m0, m1, m2; then B's column a (group a + 1) = m_a - v fx_a, times scale.
  const NodeRow sums = SumNodes4(vs * wz, DropFourthNode(m0r) * wz, DropFourthNode(m1r) * wz, vs * wzk);
  const Real f0 = s.fx(0), f1 = s.fx(1), f2 = s.fx(2);
  const NodeRow fx{0, 0, 0, 0, f0, f0, f0, f0, f1, f1, f1, f1, f2, f2, f2, f2};
  constexpr NodeRow kFirstNode{1, 1, 1, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  const NodeRow scales = kFirstNode + scale * (Real(1) - kFirstNode);
  StoreRow(out, PackXyz((sums - FirstNodeEverywhere(sums) * fx) * scales));
}

// G2P for the particles of one block; folds their speed and faults into `result`.
MPM_HOT_KERNEL void GatherBlock(const Model& model, Real dt, const SparseGrid::ParticleBlock& pb,
                                const std::vector<std::uint32_t>& order, const SparseGrid& grid,
                                Particles& ps, const ColliderPoses* colliders,
                                GridToParticleResult* result) {
  const Real dx = model.dx;
  const Real inv_dx = 1 / dx;
  const Real runaway_speed = model.runaway_cells * dx / dt;
  const Vec3 lo = Vec3::Constant(dx);
  const Vec3 hi = (model.resolution.cast<Real>() - Vec3::Ones()) * dx;
  alignas(64) GatherBuffer gathered;
  auto& local = gathered.nodes;
  gathered.pad.setZero();
  // Gather the velocities of the nodes this block's particles read, from each block they
  // reach (lane 3 carries the mass, unused).
  for (int nb = 0; nb < 8; ++nb) {
    if (pb.neighbor[nb] < 0) continue;
    int i0, j0;
    const int ni = SharedRows(nb >> 2, pb.lo[0], pb.hi[0], &i0);
    const int nj = SharedRows((nb >> 1) & 1, pb.lo[1], pb.hi[1], &j0);
    if (ni <= 0 || nj <= 0) continue;
    const GridNode* src =
        grid.block_nodes(pb.neighbor[nb]) +
        NodeInBlock(i0 - (nb >> 2) * kBlockWidth, j0 - ((nb >> 1) & 1) * kBlockWidth, 0);
    if (nb & 1)
      CopyRows<kLocal - kBlockWidth>(src, ni, nj, &local[i0][j0][kBlockWidth]);
    else
      CopyRows<kBlockWidth>(src, ni, nj, &local[i0][j0][0]);
  }

  // Colliders this block's particles may end inside: their stencil bases lie in the block, so
  // they start within [4 c + 0.5, 4 c + 4.5) cells and move at most runaway_cells (a faster
  // one fails the substep).
  std::uint64_t near_colliders = 0;
  if (colliders) {
    const Vec3 lo_block = (pb.coord * kBlockWidth).cast<Real>() * dx;
    const Real margin = (model.runaway_cells + Real(0.5)) * dx;
    const Eigen::AlignedBox<Real, 3> reach(
        lo_block - Vec3::Constant(margin - dx),
        lo_block + Vec3::Constant(Real(kBlockWidth) * dx + margin));
    near_colliders = NearColliders(model.colliders, colliders->end, reach);
  }

  // In batches: the stencils, then the sums, then the updates; short loops whose iterations
  // the core overlaps (one particle's whole chain is too long for its window).
  constexpr int kBatch = 16;
  alignas(64) Real grid_x[3][kBatch];
  alignas(64) StencilBatch<kBatch> stencils;
  alignas(64) Real sums[kBatch][16];  // per particle v, then C (column major): GatherSums
  for (std::uint32_t o0 = pb.begin; o0 < pb.end; o0 += kBatch) {
    const int nbatch = static_cast<int>(std::min<std::uint32_t>(kBatch, pb.end - o0));
    GridPositions(ps, order, o0, nbatch, inv_dx, grid_x);
    QuadraticStencils(grid_x, &stencils);
    for (int q = 0; q < nbatch; ++q) {
      const BSplineStencil s = stencils[q];
      // C = (4 / dx^2) sum w v (x_i - x_p)^T
      GatherSums(local, s, LocalBase(s, pb.coord), 4 * inv_dx, sums[q]);
    }
    for (int q = 0; q < nbatch; ++q) {
      const std::uint32_t p = order[o0 + q];
      const Vec3 vp = Eigen::Map<const Vec3>(sums[q]);
      const Mat3 c = Eigen::Map<const Mat3>(sums[q] + 3);
      ps.v[p] = vp;
      ps.c[p] = c;
      Vec3 x = ps.x[p] + dt * vp;
      if (near_colliders)
        ProjectOutOfColliders(model.colliders, colliders->end, near_colliders, &x, &ps.v[p]);
      ps.x[p] = x.cwiseMax(lo).cwiseMin(hi);
      if (model.materials[ps.material[p]].type == MaterialType::kFluid)
        ps.j[p] = fluid::UpdateJ(ps.j[p], c, dt);

      const Real speed = vp.norm();
      result->max_speed = std::max(result->max_speed, speed);
      if (p < result->fault.particle) {
        if (!std::isfinite(speed + c.sum() + ps.j[p]))
          result->fault = {p, "non-finite velocity"};
        else if (speed > runaway_speed)
          result->fault = {p, "runaway velocity"};
      }
    }
  }
}

// P2G (and the grid update with `update_grid`); with `g2p`, also G2P (which needs the grid
// update): each odd layer's right after its P2G and update, the even layers' last.
ParticleFault Transfers(const Model& model, Real dt, Particles* particles, SparseGrid* grid,
                        bool update_grid, GridToParticleResult* g2p,
                        const ColliderPoses* colliders) {
  if (colliders && colliders->empty()) colliders = nullptr;
  const auto& blocks = grid->particle_blocks();
  const auto& order = grid->order();
  Particles& ps = *particles;
  const int layers = grid->num_layers();
  // Phase 0 takes the even layers of particle blocks, phase 1 the odd ones from -1 (which
  // only updates grid layer 0); the even layers' G2P follows. LayerQueue gives each thread a
  // contiguous run of layers, so the grid layers its neighbouring layers share and its
  // particles stay in its caches from phase to phase. Work: the layer's particles.
  std::vector<int> items[2];
  std::vector<std::uint64_t> work[2];
  for (int x = -1; x < layers; ++x) {
    items[x & 1].push_back(x);
    work[x & 1].push_back(x >= 0 ? grid->layer_particles(x) + 1 : 1);
  }
  LayerQueue queues[3];
  ParticleFault fault;

#pragma omp parallel
  {
    // Each particle block scatters into this thread's buffer (it stays in L1), which is then
    // added to the grid. A layer reaches grid layers x and x + 1 only, so the layers of a
    // phase never share a node, and each layer is one task in index order. Every node thus
    // sums its sources in the same order (even layer, then odd; index order within) for any
    // thread count and any hand-out of layers to threads.
    alignas(64) LocalBuffer local;
    ParticleFault local_fault;
    GridToParticleResult local_g2p;
    auto gather_layer = [&](int x) {
      for (const std::uint32_t b : grid->layer_pblocks(x))
        GatherBlock(model, dt, blocks[b], order, *grid, ps, colliders, &local_g2p);
    };
    const int thread = omp_get_thread_num();
#pragma omp single
    for (int q = 0; q < 3; ++q) queues[q].Reset(items[q & 1], work[q & 1], omp_get_num_threads());
    for (int phase = 0; phase < 2; ++phase) {
      for (int x; (x = queues[phase].Next(thread)) != LayerQueue::kNone;) {
        if (x >= 0)
          for (const std::uint32_t b : grid->layer_pblocks(x)) {
            ScatterBlock(model, dt, blocks[b], order, ps, &local, &local_fault);
            FlushBlock(blocks[b], static_cast<int>(b), local, grid);
          }
        if (phase == 0) continue;
        // After phase 1's layer x, grid layers x and x + 1 have all their sources (layers x - 1
        // and x, and x and x + 1): update them while they are in this core's cache.
        if (update_grid)
          for (int gx = std::max(x, 0); gx <= std::min(x + 1, layers - 1); ++gx)
            for (const std::uint32_t slot : grid->layer_slots(gx))
              UpdateGridBlock(model, dt, grid->block_coord(slot), grid->block_nodes(slot),
                              colliders);
        // Grid layers x and x + 1 are all this layer's G2P reads, and its particles are in
        // cache too.
        if (g2p && x >= 0) gather_layer(x);
      }
#pragma omp barrier
    }
    if (g2p)
      for (int x; (x = queues[2].Next(thread)) != LayerQueue::kNone;) gather_layer(x);
#pragma omp critical(mpm_p2g_fault)
    {
      fault.Merge(local_fault);
      if (g2p) g2p->Merge(local_g2p);
    }
  }
  return fault;
}

}  // namespace

ParticleFault ParticleToGrid(const Model& model, Real dt, Particles* particles, SparseGrid* grid,
                             bool update_grid, const ColliderPoses* colliders) {
  return Transfers(model, dt, particles, grid, update_grid, nullptr, colliders);
}

ParticleFault ParticleToGridToParticle(const Model& model, Real dt, Particles* particles,
                                       SparseGrid* grid, GridToParticleResult* g2p,
                                       const ColliderPoses* colliders) {
  *g2p = GridToParticleResult{};
  return Transfers(model, dt, particles, grid, true, g2p, colliders);
}

GridToParticleResult GridToParticle(const Model& model, Real dt, const SparseGrid& grid,
                                    Particles* particles, const ColliderPoses* colliders) {
  if (colliders && colliders->empty()) colliders = nullptr;
  const auto& blocks = grid.particle_blocks();
  const auto& order = grid.order();
  Particles& ps = *particles;
  const int count = static_cast<int>(blocks.size());
  GridToParticleResult result;

#pragma omp parallel
  {
    GridToParticleResult local_result;
#pragma omp for schedule(dynamic, kBlocksPerChunk)
    for (int bi = 0; bi < count; ++bi) {
      GatherBlock(model, dt, blocks[bi], order, grid, ps, colliders, &local_result);
    }
#pragma omp critical(mpm_g2p_result)
    result.Merge(local_result);
  }
  return result;
}

}  // namespace mpm
