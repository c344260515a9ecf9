// DensityField::SplatEllipsoids: the anisotropic kernels of anisotropy.h on this field's grid.
// Particles are listed under every block their support's bounding box overlaps (serially, in
// input order); each block then evaluates its own nodes from its list, so no two threads write
// one node and the sum order is the input order.
#include <omp.h>

#include <algorithm>
#include <cmath>

#include "surface/anisotropy.h"
#include "surface/density_field.h"
#include "surface/slabs.h"

namespace mpm {
namespace {

constexpr int kW = kFieldBlockWidth;
constexpr double kPoly6 = 315.0 / (64.0 * M_PI);  // K(0) of the unit-support kernel

}  // namespace

bool DensityField::SplatEllipsoids(std::span<const Vec3> positions, std::span<const std::uint32_t> indices,
                                   std::span<const Ellipsoid> kernels, float volume,
                                   const CancelFn& cancelled) {
  for (const Vec3i& b : coords_) slot_of_key_[Key(b)] = -1;
  coords_.clear();
  sources_.clear();
  const bool all = indices.empty();
  const std::size_t n = std::min(all ? positions.size() : indices.size(), kernels.size());
  auto position = [&](std::size_t i) {
    const Vec3& x = positions[all ? i : indices[i]];
    return Vec3(std::clamp(x(0), Real(0), extent_(0)), std::clamp(x(1), Real(0), extent_(1)),
                std::clamp(x(2), Real(0), extent_(2)));
  };
  // Node range of particle i along each axis (world nodes), and its block range.
  auto node_range = [&](std::size_t i, Vec3i* lo, Vec3i* hi) {
    const Vec3 x = position(i);
    for (int a = 0; a < 3; ++a) {
      (*lo)(a) = static_cast<int>(std::ceil((double(x(a)) - kernels[i].reach[a]) / h_));
      (*hi)(a) = static_cast<int>(std::floor((double(x(a)) + kernels[i].reach[a]) / h_));
    }
  };
  auto block_range = [&](const Vec3i& lo, const Vec3i& hi, Vec3i* blo, Vec3i* bhi) {
    for (int a = 0; a < 3; ++a) {
      (*blo)(a) = std::clamp((lo(a) + node_shift_) >> kFieldBlockBits, 0, blocks_(a) - 1);
      (*bhi)(a) = std::clamp((hi(a) + node_shift_) >> kFieldBlockBits, 0, blocks_(a) - 1);
    }
  };
  // fn(i, block) for every finite particle i and block its support's bounding box overlaps.
  auto for_each_pair = [&](auto&& fn) {
    for (std::size_t i = 0; i < n; ++i) {
      if (!positions[all ? i : indices[i]].allFinite()) continue;
      Vec3i lo, hi, blo, bhi;
      node_range(i, &lo, &hi);
      block_range(lo, hi, &blo, &bhi);
      for (int bi = blo(0); bi <= bhi(0); ++bi)
        for (int bj = blo(1); bj <= bhi(1); ++bj)
          for (int bk = blo(2); bk <= bhi(2); ++bk) fn(i, Vec3i(bi, bj, bk));
    }
  };
  // Pass 1: blocks in first-seen order and their pair counts; then numbered by key.
  std::vector<std::uint32_t> count;
  for_each_pair([&](std::size_t, const Vec3i& b) {
    std::int32_t& slot = slot_of_key_[Key(b)];
    if (slot < 0) {
      slot = static_cast<std::int32_t>(coords_.size());
      coords_.push_back(b);
      count.push_back(0);
    }
    ++count[slot];
  });
  const int num = static_cast<int>(coords_.size());
  std::vector<std::int32_t> order(num);
  for (int s = 0; s < num; ++s) order[s] = s;
  std::sort(order.begin(), order.end(), [&](int a, int b) { return Key(coords_[a]) < Key(coords_[b]); });
  std::vector<Vec3i> sorted(num);
  pair_begin_.assign(num + 1, 0);
  for (int s = 0; s < num; ++s) {
    sorted[s] = coords_[order[s]];
    slot_of_key_[Key(sorted[s])] = s;
    pair_begin_[s + 1] = pair_begin_[s] + count[order[s]];
  }
  coords_ = std::move(sorted);
  // Pass 2: each block's particles in input order.
  pairs_.resize(pair_begin_[num]);
  {
    std::vector<std::uint32_t> next(pair_begin_.begin(), pair_begin_.end() - 1);
    for_each_pair([&](std::size_t i, const Vec3i& b) {
      pairs_[next[slot_of_key_[Key(b)]]++] = static_cast<std::uint32_t>(i);
    });
  }
  values_.resize(std::size_t(num) * kFieldBlockNodes);
  block_max_.resize(num);
  block_min_.resize(num);

  bool stopped = false;
#pragma omp parallel if (num >= 64)
  SlabbedFor(num, 2, cancelled, &stopped, [&](int slot) {
    float* out = values_.data() + std::size_t(slot) * kFieldBlockNodes;
    std::fill(out, out + kFieldBlockNodes, 0.f);
    const Vec3i origin = coords_[slot] * kW - Vec3i::Constant(node_shift_);  // world node
    for (std::uint32_t q = pair_begin_[slot]; q < pair_begin_[slot + 1]; ++q) {
      const std::uint32_t i = pairs_[q];
      const Ellipsoid& e = kernels[i];
      const Vec3 x = position(i);
      Vec3i lo, hi;
      node_range(i, &lo, &hi);
      for (int a = 0; a < 3; ++a) {
        lo(a) = std::max(lo(a), origin(a));
        hi(a) = std::min(hi(a), origin(a) + kW - 1);
      }
      const float coef = static_cast<float>(kPoly6 * volume) * e.det;
      const auto& g = e.g;
      for (int ni = lo(0); ni <= hi(0); ++ni) {
        const float dx = static_cast<float>(double(ni) * h_ - double(x(0)));
        for (int nj = lo(1); nj <= hi(1); ++nj) {
          const float dy = static_cast<float>(double(nj) * h_ - double(x(1)));
          float* row = out + FieldNodeInBlock(ni - origin(0), nj - origin(1), 0);
          for (int nk = lo(2); nk <= hi(2); ++nk) {
            const float dz = static_cast<float>(double(nk) * h_ - double(x(2)));
            const float ux = g[0] * dx + g[1] * dy + g[2] * dz;
            const float uy = g[1] * dx + g[3] * dy + g[4] * dz;
            const float uz = g[2] * dx + g[4] * dy + g[5] * dz;
            const float q2 = ux * ux + uy * uy + uz * uz;
            if (q2 < 1) {
              const float t = 1 - q2;
              row[nk - origin(2)] += coef * t * t * t;
            }
          }
        }
      }
    }
    float mn = out[0], mx = out[0];
    for (int k = 0; k < kFieldBlockNodes; ++k) {
      mn = std::min(mn, out[k]);
      mx = std::max(mx, out[k]);
    }
    block_min_[slot] = mn;
    block_max_[slot] = mx;
  });
  if (!stopped) return true;
  for (const Vec3i& b : coords_) slot_of_key_[Key(b)] = -1;
  coords_.clear();
  return false;
}

}  // namespace mpm
