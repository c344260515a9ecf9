// DensityField::Resample: samples phi(x) = sum_i c_i N(x / a - i) of a coarse field on this
// field's grid (density_field.h). Per fine block: the coarse nodes whose B-spline reaches the
// block and a 2-node margin around it are gathered into a small dense box; their smallest and
// largest values bound phi there (phi is a convex combination of them), which decides whether
// the block needs its samples; if so, three separable passes (z, y, x) of 3 taps each.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "surface/density_field.h"
#include "surface/slabs.h"

namespace mpm {
namespace {

constexpr int kW = kFieldBlockWidth;
constexpr int kMargin = 2;  // nodes around a block whose side of iso matters to marching cubes
constexpr int kMinParallelBlocks = 64;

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

}  // namespace

bool DensityField::Resample(const DensityField& coarse, float iso, const CancelFn& cancelled) {
  for (const Vec3i& b : coords_) slot_of_key_[Key(b)] = -1;
  coords_.clear();
  sources_.clear();
  const double ratio = double(h_) / double(coarse.cell_size());
  const double inv_ratio = 1 / ratio;
  const int shift = node_shift_;
  const int cshift = coarse.node_shift();

  // Candidate blocks: every fine block some nonzero coarse block's B-splines reach.
  for (int cs = 0; cs < coarse.num_blocks(); ++cs) {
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
          std::int32_t& slot = slot_of_key_[Key(Vec3i(i, j, k))];
          if (slot != -1) continue;
          slot = -2;
          coords_.push_back(Vec3i(i, j, k));
        }
  }
  std::sort(coords_.begin(), coords_.end(), [&](const Vec3i& a, const Vec3i& b) { return Key(a) < Key(b); });
  const int num = static_cast<int>(coords_.size());
  for (int s = 0; s < num; ++s) slot_of_key_[Key(coords_[s])] = s;
  values_.resize(std::size_t(num) * kFieldBlockNodes);
  block_max_.resize(num);
  block_min_.resize(num);
  class_.resize(num);

  bool stopped = false;
#pragma omp parallel if (num >= kMinParallelBlocks)
  {
    std::vector<float> box, pass_z, pass_y;  // per thread, kept for the call
    SlabbedFor(num, 4, cancelled, &stopped, [&](int slot) {
      float* out = values_.data() + std::size_t(slot) * kFieldBlockNodes;
      const Vec3i n0 = coords_[slot] * kW - Vec3i::Constant(shift);  // world node of the corner
      // Taps of the block's nodes, and the coarse box that covers the block and its margin.
      Tap taps[3][kW];
      Vec3i lo, dim;
      for (int a = 0; a < 3; ++a) {
        for (int m = 0; m < kW; ++m) taps[a][m] = TapAt(n0(a) + m, ratio);
        lo(a) = TapAt(n0(a) - kMargin, ratio).base;
        dim(a) = TapAt(n0(a) + kW - 1 + kMargin, ratio).base + 3 - lo(a);
      }
      // Bounds from the coarse blocks' own bounds first: most blocks end here.
      float mn = std::numeric_limits<float>::max(), mx = 0;
      Vec3i blo, bhi;
      for (int a = 0; a < 3; ++a) {
        blo(a) = (lo(a) + cshift) >> kFieldBlockBits;
        bhi(a) = (lo(a) + dim(a) - 1 + cshift) >> kFieldBlockBits;
      }
      for (int i = blo(0); i <= bhi(0); ++i)
        for (int j = blo(1); j <= bhi(1); ++j)
          for (int k = blo(2); k <= bhi(2); ++k) {
            const int cs = coarse.FindBlock(Vec3i(i, j, k));
            mn = std::min(mn, cs < 0 ? 0.f : coarse.block_min(cs));
            mx = std::max(mx, cs < 0 ? 0.f : coarse.block_max(cs));
          }
      std::uint8_t cls = mx < iso ? 0 : mn >= iso ? 2 : 1;
      if (cls == 1) {
        // Gather the coarse box, row by row along z, one block lookup per run.
        box.resize(std::size_t(dim.prod()));
        for (int i = 0; i < dim(0); ++i)
          for (int j = 0; j < dim(1); ++j) {
            float* row = box.data() + (std::size_t(i) * dim(1) + j) * dim(2);
            const int ci = lo(0) + i + cshift, cj = lo(1) + j + cshift;
            for (int k = 0; k < dim(2);) {
              const int ck = lo(2) + k + cshift;
              const int run = std::min(dim(2) - k, kW - (ck & (kW - 1)));
              const int cs = coarse.FindBlock(Vec3i(ci >> kFieldBlockBits, cj >> kFieldBlockBits,
                                                    ck >> kFieldBlockBits));
              if (cs < 0) {
                std::fill(row + k, row + k + run, 0.f);
              } else {
                const float* src = coarse.block_values(cs) +
                                   FieldNodeInBlock(ci & (kW - 1), cj & (kW - 1), ck & (kW - 1));
                std::memcpy(row + k, src, sizeof(float) * run);
              }
              k += run;
            }
          }
        mn = *std::min_element(box.begin(), box.end());
        mx = *std::max_element(box.begin(), box.end());
        cls = mx < iso ? 0 : mn >= iso ? 2 : 1;
      }
      class_[slot] = cls;
      if (cls != 1) {
        const float fill = cls == 2 ? mn : 0.f;
        std::fill(out, out + kFieldBlockNodes, fill);
        block_min_[slot] = block_max_[slot] = fill;
        return;
      }
      // phi at the block's nodes: z, then y, then x, 3 taps each.
      pass_z.resize(std::size_t(dim(0)) * dim(1) * kW);
      for (int i = 0; i < dim(0); ++i)
        for (int j = 0; j < dim(1); ++j) {
          const float* row = box.data() + (std::size_t(i) * dim(1) + j) * dim(2);
          float* o = pass_z.data() + (std::size_t(i) * dim(1) + j) * kW;
          for (int m = 0; m < kW; ++m) {
            const Tap& t = taps[2][m];
            const float* r = row + (t.base - lo(2));
            o[m] = t.w[0] * r[0] + t.w[1] * r[1] + t.w[2] * r[2];
          }
        }
      pass_y.resize(std::size_t(dim(0)) * kW * kW);
      for (int i = 0; i < dim(0); ++i)
        for (int mj = 0; mj < kW; ++mj) {
          const Tap& t = taps[1][mj];
          const float* r = pass_z.data() + (std::size_t(i) * dim(1) + (t.base - lo(1))) * kW;
          float* o = pass_y.data() + (std::size_t(i) * kW + mj) * kW;
          for (int m = 0; m < kW; ++m) o[m] = t.w[0] * r[m] + t.w[1] * r[kW + m] + t.w[2] * r[2 * kW + m];
        }
      float bmin = std::numeric_limits<float>::max(), bmax = 0;
      for (int mi = 0; mi < kW; ++mi) {
        const Tap& t = taps[0][mi];
        const float* r = pass_y.data() + std::size_t(t.base - lo(0)) * kW * kW;
        float* o = out + FieldNodeInBlock(mi, 0, 0);
        for (int q = 0; q < kW * kW; ++q) {
          o[q] = t.w[0] * r[q] + t.w[1] * r[kW * kW + q] + t.w[2] * r[2 * kW * kW + q];
          bmin = std::min(bmin, o[q]);
          bmax = std::max(bmax, o[q]);
        }
      }
      block_min_[slot] = bmin;
      block_max_[slot] = bmax;
    });
  }
  if (!stopped) return true;
  for (const Vec3i& b : coords_) slot_of_key_[Key(b)] = -1;
  coords_.clear();
  return false;
}

}  // namespace mpm
