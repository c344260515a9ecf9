#include "core/sparse_grid.h"

#include <algorithm>
#include <cmath>

#include <omp.h>

namespace mpm {

void SparseGrid::Configure(const Vec3i& resolution) {
  if (resolution == resolution_) return;
  resolution_ = resolution;
  // Nodes 0..resolution, plus one block of dilation past the last particle block.
  for (int a = 0; a < 3; ++a) blocks_(a) = (resolution(a) >> kBlockBits) + 2;
  slot_of_key_.assign(std::size_t(blocks_.prod()), -1);
  block_coords_.clear();
}

int SparseGrid::AddBlock(const Vec3i& block) {
  std::int32_t& slot = slot_of_key_[Key(block)];
  if (slot < 0) {
    slot = static_cast<std::int32_t>(block_coords_.size());
    block_coords_.push_back(block);
    pblock_of_slot_.push_back(-1);
    sources_.push_back({-1, -1, -1, -1, -1, -1, -1, -1});
  }
  return slot;
}

int SparseGrid::FindBlock(const Vec3i& node) const {
  const Vec3i b(node(0) >> kBlockBits, node(1) >> kBlockBits, node(2) >> kBlockBits);
  for (int a = 0; a < 3; ++a)
    if (node(a) < 0 || b(a) >= blocks_(a)) return -1;
  return slot_of_key_[Key(b)];
}

void SparseGrid::ScanRuns(std::size_t begin, std::size_t end, std::vector<Run>* runs) const {
  // A stencil base b within the block touches buffer nodes [b, b + 3); the +1 neighbour is
  // reached when b + 3 > kBlockWidth.
  constexpr int kMask = kBlockWidth - 1;
  runs->clear();
  for (std::size_t p = begin; p < end;) {
    const std::int64_t key = keys_[p];
    int lo_x = kMask, lo_y = kMask, hi_x = 0, hi_y = 0, hi_z = 0;
    std::size_t q = p;
    for (; q < end && keys_[q] == key; ++q) {
      const int local = local_[q];
      const int bx = local >> (2 * kBlockBits), by = (local >> kBlockBits) & kMask;
      lo_x = std::min(lo_x, bx);
      hi_x = std::max(hi_x, bx);
      lo_y = std::min(lo_y, by);
      hi_y = std::max(hi_y, by);
      hi_z = std::max(hi_z, local & kMask);
    }
    Run r;
    r.begin = static_cast<std::uint32_t>(p);
    r.end = static_cast<std::uint32_t>(q);
    r.pblock = -1;
    r.reach = static_cast<std::uint8_t>((hi_x + 3 > kBlockWidth) << 2 |
                                        (hi_y + 3 > kBlockWidth) << 1 | (hi_z + 3 > kBlockWidth));
    r.lo[0] = static_cast<std::uint8_t>(lo_x);
    r.lo[1] = static_cast<std::uint8_t>(lo_y);
    r.hi[0] = static_cast<std::uint8_t>(hi_x + 3);
    r.hi[1] = static_cast<std::uint8_t>(hi_y + 3);
    runs->push_back(r);
    p = q;
  }
}

void SparseGrid::Rebuild(const std::vector<Vec3>& x, Real dx) {
  // Reset the table entries the previous step used.
  for (const Vec3i& b : block_coords_) slot_of_key_[Key(b)] = -1;
  block_coords_.clear();
  pblock_of_slot_.clear();
  sources_.clear();
  particle_blocks_.clear();

  const std::size_t n = x.size();
  const Real inv_dx = 1 / dx;
  keys_.resize(n);
  local_.resize(n);

  // Each thread takes a contiguous share of the particles: the key of each particle's block
  // (truncation is the floor: x / dx >= 0.5) and its stencil base within the block, then the
  // runs of equal keys in its share (long ones: the solver keeps particles sorted by block).
  // A run cut at a share boundary is two runs of one block, so the result does not depend on
  // the thread count.
#pragma omp parallel
  {
    const int t = omp_get_thread_num(), nt = omp_get_num_threads();
#pragma omp single
    runs_.resize(std::size_t(nt));
    const std::size_t begin = n * std::size_t(t) / std::size_t(nt);
    const std::size_t end = n * std::size_t(t + 1) / std::size_t(nt);
    for (std::size_t p = begin; p < end; ++p) {
      Vec3i block;
      int local = 0;
      for (int a = 0; a < 3; ++a) {
        const int base = static_cast<int>(x[p](a) * inv_dx - Real(0.5));
        block(a) = base >> kBlockBits;
        local = (local << kBlockBits) | (base & (kBlockWidth - 1));
      }
      keys_[p] = Key(block);
      local_[p] = static_cast<std::uint8_t>(local);
    }
    ScanRuns(begin, end, &runs_[std::size_t(t)]);
  }

  // Runs in particle order, each assigned to its block, numbering blocks on first sight.
  for (std::vector<Run>& runs : runs_) {
    for (Run& r : runs) {
      const Vec3i block = Decode(keys_[r.begin]);
      const int slot = AddBlock(block);
      std::int32_t& pb = pblock_of_slot_[slot];
      if (pb < 0) {
        pb = static_cast<std::int32_t>(particle_blocks_.size());
        ParticleBlock fresh{block, 0, 0, {}, 0};
        fresh.lo[0] = fresh.lo[1] = kScatterWidth;
        fresh.hi[0] = fresh.hi[1] = 0;
        particle_blocks_.push_back(fresh);
      }
      ParticleBlock& b = particle_blocks_[pb];
      b.end += r.end - r.begin;  // count for now
      b.reach |= r.reach;
      for (int a = 0; a < 2; ++a) {
        b.lo[a] = std::min(b.lo[a], r.lo[a]);
        b.hi[a] = std::max(b.hi[a], r.hi[a]);
      }
      r.pblock = pb;
    }
  }

  // Counts to ranges, then a stable counting sort of particle indices, one run at a time.
  std::uint32_t offset = 0;
  for (ParticleBlock& pb : particle_blocks_) {
    const std::uint32_t count = pb.end;
    pb.begin = pb.end = offset;
    offset += count;
  }
  order_.resize(n);
  for (const std::vector<Run>& runs : runs_)
    for (const Run& r : runs) {
      std::uint32_t* out = order_.data() + particle_blocks_[r.pblock].end;
      for (std::uint32_t p = r.begin; p < r.end; ++p) *out++ = p;
      particle_blocks_[r.pblock].end += r.end - r.begin;
    }

  // Add the +x, +y, +z neighbours that particles reach, recording who scatters into each.
  for (std::size_t i = 0; i < particle_blocks_.size(); ++i) {
    for (int nb = 0; nb < 8; ++nb) {
      if (nb & ~particle_blocks_[i].reach) {
        particle_blocks_[i].neighbor[nb] = -1;
        continue;
      }
      const Vec3i shift(nb >> 2, (nb >> 1) & 1, nb & 1);
      const int slot = AddBlock(particle_blocks_[i].coord + shift);
      particle_blocks_[i].neighbor[nb] = slot;
      sources_[slot][nb] = static_cast<std::int32_t>(i);
    }
  }

  // Capacity is kept across steps so pages are touched once.
  nodes_.resize(block_coords_.size() * kBlockNodes);
  scatter_.resize(particle_blocks_.size() * kScatterStride);
}

void SparseGrid::SpatialOrder(std::vector<std::uint32_t>* order) const {
  sorted_.clear();
  for (std::size_t b = 0; b < particle_blocks_.size(); ++b)
    sorted_.emplace_back(Key(particle_blocks_[b].coord), static_cast<std::int32_t>(b));
  std::sort(sorted_.begin(), sorted_.end());
  order->clear();
  for (const auto& [key, b] : sorted_) {
    const ParticleBlock& pb = particle_blocks_[b];
    order->insert(order->end(), order_.begin() + pb.begin, order_.begin() + pb.end);
  }
}

}  // namespace mpm
