// DensityField::Resample: samples phi(x) = sum_i c_i N(x / a - i) of a coarse field on this
// field's grid (density_field.h). Per fine block: the coarse nodes whose B-spline reaches the
// block and a 2-node margin around it (the box) bound phi there (phi is a convex combination of
// them), which decides whether the block needs its samples. Cheapest first: the bounds of the
// coarse blocks overlapping the box, then those of their 2 x 2 x 2 node cells overlapping it;
// if the block needs samples, three separable passes of 3 taps each in rows of 8 lanes: z
// (reading the coarse blocks' rows in place), then y, then x.
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>

#include "surface/density_field.h"
#include "surface/hot_kernel.h"
#include "surface/slabs.h"

namespace mpm {
namespace {

constexpr int kW = kFieldBlockWidth;
constexpr int kMargin = 2;  // nodes around a block whose side of iso matters to marching cubes
constexpr int kMinParallelBlocks = 64;
constexpr int kSub = kW / 2;  // 2 x 2 x 2 node cells per coarse block edge

// Coarse stencil of one fine node along one axis: base coarse node (world index) and the
// three quadratic B-spline weights of nodes base, base + 1, base + 2.
struct Tap {
  int base;
  float w[3];
};

inline Tap TapAt(long long node, double ratio) {  // ratio = h / a
  const double u = double(node) * ratio;
  Tap t;
  t.base = static_cast<int>(std::floor(u - 0.5));
  const float f = static_cast<float>(u - t.base);  // in [0.5, 1.5)
  t.w[0] = 0.5f * (1.5f - f) * (1.5f - f);
  t.w[1] = 0.75f - (f - 1) * (f - 1);
  t.w[2] = 0.5f * (f - 0.5f) * (f - 0.5f);
  return t;
}

// The taps of the kW nodes of one block coordinate along one axis, the coarse range [lo,
// lo + dim) that covers them and the margin, and [slo, slo + sdim) that covers them.
struct AxisTaps {
  Tap taps[kW];
  int lo, dim, slo, sdim;
  // The taps as a dense sdim x kW matrix (row k: the weights of coarse node slo + k for the kW
  // fine nodes, mostly 0), for the z pass.
  std::vector<float> dense;
};

AxisTaps AxisTapsAt(long long first_node, double ratio) {
  AxisTaps t;
  for (int m = 0; m < kW; ++m) t.taps[m] = TapAt(first_node + m, ratio);
  t.lo = TapAt(first_node - kMargin, ratio).base;
  t.dim = TapAt(first_node + kW - 1 + kMargin, ratio).base + 3 - t.lo;
  t.slo = t.taps[0].base;
  t.sdim = t.taps[kW - 1].base + 3 - t.slo;
  t.dense.assign(std::size_t(t.sdim) * kW, 0.f);
  for (int m = 0; m < kW; ++m)
    for (int c = 0; c < 3; ++c) t.dense[std::size_t(t.taps[m].base - t.slo + c) * kW + m] = t.taps[m].w[c];
  return t;
}

using Float8 = float __attribute__((vector_size(kW * sizeof(float))));

// Row loads and stores (by pointer: a vector passed by value changes the ABI without AVX).
inline void Load8(const float* p, Float8* v) { std::memcpy(v, p, sizeof *v); }
inline void Store8(float* p, const Float8& v) { std::memcpy(p, &v, sizeof v); }

// The coarse blocks a fine block's box overlaps: slots (-1: none) of blocks lo .. lo + n - 1
// (internal block coordinates), z fastest.
struct CoarseBlocks {
  const DensityField* field;
  Vec3i lo, n;
  const int* slots;
  const float* Values(int bi, int bj, int bk) const {
    const int s = slots[((bi - lo(0)) * n(1) + (bj - lo(1))) * n(2) + (bk - lo(2))];
    return s < 0 ? nullptr : field->block_values(s);
  }
};

// phi at a block's nodes from the coarse nodes they read, [slo, slo + sdim) per axis
// (world coarse nodes; internal ones are shifted by `cshift`): z, then y, then x, in rows of
// kW lanes. The z pass reads the coarse blocks' rows in place and multiplies them by the dense
// tap matrix (a weight of 0 adds nothing: each node sums its 3 taps in order; a missing coarse
// block adds nothing).
MPM_SURFACE_KERNEL void SampleBlock(const CoarseBlocks& coarse, int cshift, const Vec3i& slo,
                                    const Vec3i& sdim, const AxisTaps* const taps[3], float* pass_z,
                                    float* pass_y, float* out) {
  const float* dense = taps[2]->dense.data();
  Float8 w, a, b, c;
  const int k0 = slo(2) + cshift;  // internal coarse z node of row element 0
  for (int i = 0; i < sdim(0); ++i)
    for (int j = 0; j < sdim(1); ++j) {
      const int ci = slo(0) + i + cshift, cj = slo(1) + j + cshift;
      Float8 o = {};
      for (int k = 0; k < sdim(2);) {
        const int bk = (k0 + k) >> kFieldBlockBits;
        const int end = std::min(sdim(2), (bk + 1) * kW - k0);
        if (const float* v = coarse.Values(ci >> kFieldBlockBits, cj >> kFieldBlockBits, bk)) {
          const float* row = v + FieldNodeInBlock(ci & (kW - 1), cj & (kW - 1), 0) - bk * kW + k0;
          for (; k < end; ++k) {
            Load8(dense + std::size_t(k) * kW, &w);
            o += row[k] * w;
          }
        }
        k = end;
      }
      Store8(pass_z + (std::size_t(i) * sdim(1) + j) * kW, o);
    }
  for (int i = 0; i < sdim(0); ++i)
    for (int mj = 0; mj < kW; ++mj) {
      const Tap t = taps[1]->taps[mj];
      const float* r = pass_z + (std::size_t(i) * sdim(1) + (t.base - taps[1]->slo)) * kW;
      Load8(r, &a), Load8(r + kW, &b), Load8(r + 2 * kW, &c);
      Store8(pass_y + (std::size_t(i) * kW + mj) * kW, t.w[0] * a + t.w[1] * b + t.w[2] * c);
    }
  for (int mi = 0; mi < kW; ++mi) {
    const Tap t = taps[0]->taps[mi];
    const float* r = pass_y + std::size_t(t.base - taps[0]->slo) * kW * kW;
    float* o = out + FieldNodeInBlock(mi, 0, 0);
    for (int q = 0; q < kW * kW; q += kW) {
      Load8(r + q, &a), Load8(r + kW * kW + q, &b), Load8(r + 2 * kW * kW + q, &c);
      Store8(o + q, t.w[0] * a + t.w[1] * b + t.w[2] * c);
    }
  }
}

}  // namespace

bool DensityField::Resample(const DensityField& coarse, float iso, const CancelFn& cancelled) {
  for (const Vec3i& b : coords_) slot_of_key_[Key(b)] = -1;
  coords_.clear();
  sources_.clear();
  const double ratio = double(h_) / double(coarse.cell_size());
  const double inv_ratio = 1 / ratio;
  const int shift = node_shift_;
  const int cshift = coarse.node_shift();

  // Candidate blocks: every fine block some nonzero coarse block's B-splines reach. Each thread
  // lists the blocks it marks first (a static share of the coarse blocks), sorts them by key,
  // and the sorted lists are merged: the slots (key order) are independent of the threads.
  const int num_coarse = coarse.num_blocks();
  std::vector<std::vector<Vec3i>> lists(omp_get_max_threads());
  const auto by_key = [&](const Vec3i& a, const Vec3i& b) { return Key(a) < Key(b); };
  int num = 0;
  sub_bounds_.resize(std::size_t(num_coarse) * kSub * kSub * kSub);
#pragma omp parallel if (num_coarse >= kMinParallelBlocks)
  {
    const int t = omp_get_thread_num(), nt = omp_get_num_threads();
    std::vector<Vec3i>& list = lists[t];
#pragma omp for schedule(static) nowait
    for (int cs = 0; cs < num_coarse; ++cs) {
      if (coarse.block_max(cs) <= 0) continue;
      const Vec3i lo_node = coarse.block_coord(cs) * kW - Vec3i::Constant(cshift);  // world
      Vec3i lo, hi;
      for (int a = 0; a < 3; ++a) {
        const double u_lo = lo_node(a) - 1.5, u_hi = lo_node(a) + kW - 1 + 1.5;
        const long long n_lo = static_cast<long long>(std::floor(u_lo * inv_ratio)) - 1;
        const long long n_hi = static_cast<long long>(std::ceil(u_hi * inv_ratio)) + 1;
        lo(a) = static_cast<int>(std::clamp<long long>((n_lo + shift) >> kFieldBlockBits, 0, blocks_(a) - 1));
        hi(a) = static_cast<int>(std::clamp<long long>((n_hi + shift) >> kFieldBlockBits, 0, blocks_(a) - 1));
      }
      for (int i = lo(0); i <= hi(0); ++i)
        for (int j = lo(1); j <= hi(1); ++j)
          for (int k = lo(2); k <= hi(2); ++k) {
            std::atomic_ref<std::int32_t> mark(slot_of_key_[Key(Vec3i(i, j, k))]);
            std::int32_t expected = -1;
            if (mark.load(std::memory_order_relaxed) == -1 &&
                mark.compare_exchange_strong(expected, -2, std::memory_order_relaxed))
              list.push_back(Vec3i(i, j, k));
          }
    }
    std::sort(list.begin(), list.end(), by_key);
    // Bounds of each coarse block's 2 x 2 x 2 node cells (kSub^3 per block, z fastest).
#pragma omp for schedule(static)
    for (int cs = 0; cs < num_coarse; ++cs) {
      const float* v = coarse.block_values(cs);
      std::array<float, 2>* out = sub_bounds_.data() + std::size_t(cs) * kSub * kSub * kSub;
      for (int q = 0; q < kSub * kSub * kSub; ++q) {
        const int si = 2 * (q / (kSub * kSub)), sj = 2 * ((q / kSub) % kSub), sk = 2 * (q % kSub);
        float lo_v = v[FieldNodeInBlock(si, sj, sk)], hi_v = lo_v;
        for (int d = 1; d < 8; ++d) {
          const float x = v[FieldNodeInBlock(si + (d >> 2), sj + ((d >> 1) & 1), sk + (d & 1))];
          lo_v = std::min(lo_v, x);
          hi_v = std::max(hi_v, x);
        }
        out[q] = {lo_v, hi_v};
      }
    }
#pragma omp single
    {
      coords_.swap(lists[0]);
      std::vector<Vec3i> merged;
      for (int s = 1; s < nt; ++s) {
        merged.resize(coords_.size() + lists[s].size());
        std::merge(coords_.begin(), coords_.end(), lists[s].begin(), lists[s].end(), merged.begin(), by_key);
        coords_.swap(merged);
      }
      num = static_cast<int>(coords_.size());
      values_.resize(std::size_t(num) * kFieldBlockNodes);
      block_max_.resize(num);
      block_min_.resize(num);
    }
#pragma omp for schedule(static)
    for (int s = 0; s < num; ++s) slot_of_key_[Key(coords_[s])] = s;
  }

  // Taps per block coordinate and axis (they depend on that coordinate only).
  std::vector<AxisTaps> axis_taps[3];
  for (int a = 0; a < 3; ++a) {
    axis_taps[a].resize(blocks_(a));
    for (int b = 0; b < blocks_(a); ++b) axis_taps[a][b] = AxisTapsAt(std::int64_t(b) * kW - shift, ratio);
  }

  bool stopped = false;
#pragma omp parallel if (num >= kMinParallelBlocks)
  {
    std::vector<float> pass_z, pass_y;  // per thread, kept for the call
    std::vector<int> cslots;                 // coarse blocks overlapping the box, z fastest
    // Runs of 32 blocks per grab: with 4, threads wrote neighbouring slots' bounds and classes
    // (the same cache lines) all the time.
    SlabbedFor(num, 32, cancelled, &stopped, [&](int slot) {
      float* out = values_.data() + std::size_t(slot) * kFieldBlockNodes;
      // Taps of the block's nodes, and the coarse box that covers the block and its margin.
      const AxisTaps* const taps[3] = {&axis_taps[0][coords_[slot](0)], &axis_taps[1][coords_[slot](1)],
                                       &axis_taps[2][coords_[slot](2)]};
      const Vec3i lo(taps[0]->lo, taps[1]->lo, taps[2]->lo), dim(taps[0]->dim, taps[1]->dim, taps[2]->dim);
      const Vec3i sdim(taps[0]->sdim, taps[1]->sdim, taps[2]->sdim);
      // Bounds from the coarse blocks' own bounds first: most blocks end here.
      float mn = std::numeric_limits<float>::max(), mx = 0;
      Vec3i blo, bhi;
      for (int a = 0; a < 3; ++a) {
        blo(a) = (lo(a) + cshift) >> kFieldBlockBits;
        bhi(a) = (lo(a) + dim(a) - 1 + cshift) >> kFieldBlockBits;
      }
      cslots.clear();
      for (int i = blo(0); i <= bhi(0); ++i)
        for (int j = blo(1); j <= bhi(1); ++j)
          for (int k = blo(2); k <= bhi(2); ++k) {
            const int cs = coarse.FindBlock(Vec3i(i, j, k));
            cslots.push_back(cs);
            mn = std::min(mn, cs < 0 ? 0.f : coarse.block_min(cs));
            mx = std::max(mx, cs < 0 ? 0.f : coarse.block_max(cs));
          }
      std::uint8_t cls = mx < iso ? 0 : mn >= iso ? 2 : 1;
      if (cls == 1) {
        // Then from the bounds of the coarse 2 x 2 x 2 cells overlapping the box.
        mn = std::numeric_limits<float>::max(), mx = 0;
        const int* cs = cslots.data();
        for (int bi = blo(0); bi <= bhi(0); ++bi)
          for (int bj = blo(1); bj <= bhi(1); ++bj)
            for (int bk = blo(2); bk <= bhi(2); ++bk, ++cs) {
              if (*cs < 0) {
                mn = 0;
                continue;
              }
              Vec3i q0, q1;  // cell range of this coarse block the box overlaps
              const Vec3i b(bi, bj, bk);
              for (int a = 0; a < 3; ++a) {
                q0(a) = std::max(0, lo(a) + cshift - b(a) * kW) >> 1;
                q1(a) = std::min(kW - 1, lo(a) + dim(a) - 1 + cshift - b(a) * kW) >> 1;
              }
              const std::array<float, 2>* sub = sub_bounds_.data() + std::size_t(*cs) * kSub * kSub * kSub;
              for (int i = q0(0); i <= q1(0); ++i)
                for (int j = q0(1); j <= q1(1); ++j) {
                  for (int k = q0(2); k <= q1(2); ++k) {
                    const std::array<float, 2>& bound = sub[(i * kSub + j) * kSub + k];
                    mn = std::min(mn, bound[0]);
                    mx = std::max(mx, bound[1]);
                  }
                  // The bounds straddle iso: the block needs samples whatever the rest holds.
                  if (mn < iso && mx >= iso) goto classified;
                }
            }
      classified:
        cls = mx < iso ? 0 : mn >= iso ? 2 : 1;
      }
      if (cls != 1) {
        const float fill = cls == 2 ? mn : 0.f;
        std::fill(out, out + kFieldBlockNodes, fill);
        block_min_[slot] = block_max_[slot] = fill;
        return;
      }
      pass_z.resize(std::size_t(sdim(0)) * sdim(1) * kW);
      pass_y.resize(std::size_t(sdim(0)) * kW * kW);
      const CoarseBlocks blocks{&coarse, blo, bhi - blo + Vec3i::Ones(), cslots.data()};
      const Vec3i slo(taps[0]->slo, taps[1]->slo, taps[2]->slo);
      SampleBlock(blocks, cshift, slo, sdim, taps, pass_z.data(), pass_y.data(), out);
      const Eigen::Map<const Eigen::Array<float, kFieldBlockNodes, 1>> samples(out);
      block_min_[slot] = samples.minCoeff();
      block_max_[slot] = std::max(samples.maxCoeff(), 0.f);
    });
  }
  if (!stopped) return true;
  for (const Vec3i& b : coords_) slot_of_key_[Key(b)] = -1;
  coords_.clear();
  return false;
}

}  // namespace mpm
