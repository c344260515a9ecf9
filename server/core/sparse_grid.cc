#include "core/sparse_grid.h"

#include <algorithm>
#include <cmath>

#include <omp.h>

#include "core/hot_kernel.h"

namespace mpm {
namespace {

// For the particles visit[0, count): the packed coordinate (SparseGrid::PackCoord) of the
// block holding each one's stencil base node (truncation is the floor: x / dx >= 0.5), and a
// bit 4 a + b for base b within the block along axis a. Compiled for AVX2 and AVX-512 too,
// where the loop vectorizes (gathered positions).
MPM_HOT_KERNEL void BinParticles(const Vec3* __restrict x, const std::uint32_t* __restrict visit,
                                 std::size_t count, Real inv_dx, std::uint64_t* __restrict keys,
                                 std::uint16_t* __restrict bases) {
  static_assert(kBlockWidth == 4, "4 bits of stencil base per axis");
  static_assert(sizeof(Vec3) == 3 * sizeof(Real), "positions are packed");
  const Real* xs = x->data();  // 3 Reals per particle
  for (std::size_t i = 0; i < count; ++i) {
    const std::uint32_t at = 3 * visit[i];
    const int b0 = static_cast<int>(xs[at] * inv_dx - Real(0.5));
    const int b1 = static_cast<int>(xs[at + 1] * inv_dx - Real(0.5));
    const int b2 = static_cast<int>(xs[at + 2] * inv_dx - Real(0.5));
    keys[i] = SparseGrid::PackCoord(Vec3i(b0 >> kBlockBits, b1 >> kBlockBits, b2 >> kBlockBits));
    bases[i] = static_cast<std::uint16_t>(1u << (b0 & 3) | 1u << (4 + (b1 & 3)) |
                                          1u << (8 + (b2 & 3)));
  }
}

}  // namespace

void SparseGrid::Configure(const Vec3i& resolution) {
  if (resolution == resolution_) return;
  resolution_ = resolution;
  // Nodes 0..resolution, plus one block of dilation past the last particle block.
  for (int a = 0; a < 3; ++a) blocks_(a) = (resolution(a) >> kBlockBits) + 2;
  slot_of_key_.assign(std::size_t(blocks_.prod()), -1);
  block_coords_.clear();
  reuse_order_ = false;
}

std::size_t SparseGrid::bytes() const {
  std::size_t runs = CapacityBytes(runs_);
  for (const auto& r : runs_) runs += CapacityBytes(r);
  return runs + CapacityBytes(slot_of_key_) + CapacityBytes(pblock_of_slot_) +
         CapacityBytes(block_coords_) + CapacityBytes(nodes_) + CapacityBytes(particle_blocks_) +
         CapacityBytes(order_) + CapacityBytes(visit_) + CapacityBytes(sources_) +
         CapacityBytes(layer_pblocks_) + CapacityBytes(layer_pblock_start_) +
         CapacityBytes(layer_particles_) + CapacityBytes(layer_slots_) +
         CapacityBytes(layer_slot_start_) + CapacityBytes(first_source_) +
         CapacityBytes(first_by_parity_) + CapacityBytes(layer_fill_) + CapacityBytes(sorted_);
}

int SparseGrid::AddBlock(const Vec3i& block) {
  std::int32_t& slot = slot_of_key_[Key(block)];
  if (slot < 0) {
    slot = static_cast<std::int32_t>(block_coords_.size());
    block_coords_.push_back(block);
    pblock_of_slot_.push_back(-1);
    sources_.push_back({-1, -1, -1, -1, -1, -1, -1, -1});
    first_by_parity_.push_back({-1, -1});
  }
  return slot;
}

int SparseGrid::FindBlock(const Vec3i& node) const {
  const Vec3i b(node(0) >> kBlockBits, node(1) >> kBlockBits, node(2) >> kBlockBits);
  for (int a = 0; a < 3; ++a)
    if (node(a) < 0 || b(a) >= blocks_(a)) return -1;
  return slot_of_key_[Key(b)];
}

void SparseGrid::ResetOrder() { reuse_order_ = false; }

template <typename LayerOf>
void SparseGrid::GroupByLayer(std::size_t count, LayerOf layer_of,
                              std::vector<std::uint32_t>* start,
                              std::vector<std::uint32_t>* items) {
  const std::size_t layers = std::size_t(blocks_(0));
  start->assign(layers + 1, 0);
  for (std::size_t i = 0; i < count; ++i) ++(*start)[std::size_t(layer_of(i)) + 1];
  for (std::size_t l = 0; l < layers; ++l) (*start)[l + 1] += (*start)[l];
  layer_fill_.assign(start->begin(), start->end() - 1);
  items->resize(count);
  for (std::size_t i = 0; i < count; ++i)
    (*items)[layer_fill_[std::size_t(layer_of(i))]++] = static_cast<std::uint32_t>(i);
}

void SparseGrid::ScanRuns(const std::uint64_t* keys, const std::uint16_t* bases, std::size_t count,
                          std::size_t first, std::vector<Run>* runs) {
  for (std::size_t i = 0; i < count;) {
    const std::uint64_t key = keys[i];
    unsigned bits = 0;
    std::size_t q = i;
    for (; q < count && keys[q] == key; ++q) bits |= bases[q];
    // Stencil bases b within the block touch buffer nodes [b, b + 3); the +1 neighbour is
    // reached when b + 3 > kBlockWidth, i.e. b >= 2.
    const unsigned bx = bits & 15, by = (bits >> 4) & 15, bz = bits >> 8;
    const auto reach = static_cast<std::uint8_t>((bx > 3) << 2 | (by > 3) << 1 | (bz > 3));
    const std::uint8_t lo[2] = {static_cast<std::uint8_t>(__builtin_ctz(bx)),
                                static_cast<std::uint8_t>(__builtin_ctz(by))};
    const std::uint8_t hi[2] = {static_cast<std::uint8_t>(32 - __builtin_clz(bx) + 2),
                                static_cast<std::uint8_t>(32 - __builtin_clz(by) + 2)};
    const auto begin = static_cast<std::uint32_t>(first + i), end = static_cast<std::uint32_t>(first + q);
    if (!runs->empty() && runs->back().end == begin && runs->back().key == key) {
      // The run goes on from the previous chunk: the union of both.
      Run& r = runs->back();
      r.end = end;
      r.reach |= reach;
      for (int a = 0; a < 2; ++a) {
        r.lo[a] = std::min(r.lo[a], lo[a]);
        r.hi[a] = std::max(r.hi[a], hi[a]);
      }
    } else {
      Run& r = runs->emplace_back();
      r.begin = begin;
      r.end = end;
      r.pblock = -1;
      r.key = key;
      r.coord = UnpackCoord(key);
      r.reach = reach;
      for (int a = 0; a < 2; ++a) {
        r.lo[a] = lo[a];
        r.hi[a] = hi[a];
      }
    }
    i = q;
  }
}

void SparseGrid::Rebuild(const std::vector<Vec3>& x, Real dx) {
  // Reset the table entries the previous step used.
  for (const Vec3i& b : block_coords_) slot_of_key_[Key(b)] = -1;
  block_coords_.clear();
  pblock_of_slot_.clear();
  sources_.clear();
  first_by_parity_.clear();
  particle_blocks_.clear();

  const std::size_t n = x.size();
  const Real inv_dx = 1 / dx;
  // Visit the particles in the previous binning's order: grouped by block, so runs of one
  // block are long (only particles that changed block break them). Index order at first.
  if (reuse_order_ && order_.size() == n) {
    visit_.swap(order_);
  } else {
    visit_.resize(n);
    for (std::size_t i = 0; i < n; ++i) visit_[i] = static_cast<std::uint32_t>(i);
  }
  reuse_order_ = true;

  // Each thread takes a contiguous share of the visit order: the key of each particle's block
  // (truncation is the floor: x / dx >= 0.5) and a bit for its stencil base within the block
  // per axis, then the runs of equal keys in its share. A run cut at a share boundary is two
  // runs of one block, so the result does not depend on the thread count. Keys and bits go
  // through a small buffer, a chunk of particles at a time, so they never reach memory.
#pragma omp parallel
  {
    const int t = omp_get_thread_num(), nt = omp_get_num_threads();
#pragma omp single
    runs_.resize(std::size_t(nt));
    const std::size_t begin = n * std::size_t(t) / std::size_t(nt);
    const std::size_t end = n * std::size_t(t + 1) / std::size_t(nt);
    constexpr std::size_t kChunk = 512;
    std::uint64_t keys[kChunk];
    std::uint16_t bases[kChunk];
    std::vector<Run>& runs = runs_[std::size_t(t)];
    runs.clear();
    for (std::size_t c = begin; c < end; c += kChunk) {
      const std::size_t count = std::min(kChunk, end - c);
      BinParticles(x.data(), visit_.data() + c, count, inv_dx, keys, bases);
      ScanRuns(keys, bases, count, c, &runs);
    }
  }

  // Runs in visit order, each assigned to its block, numbering blocks on first sight.
  for (std::vector<Run>& runs : runs_) {
    for (Run& r : runs) {
      const int slot = AddBlock(r.coord);
      std::int32_t& pb = pblock_of_slot_[slot];
      if (pb < 0) {
        pb = static_cast<std::int32_t>(particle_blocks_.size());
        // Fields set in place: a whole struct built on the stack and copied stalls on
        // store-to-load forwarding.
        ParticleBlock& fresh = particle_blocks_.emplace_back();
        fresh.coord = r.coord;
        fresh.lo[0] = fresh.lo[1] = kScatterWidth;
        fresh.hi[0] = fresh.hi[1] = 0;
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

  // Counts to ranges, then a stable counting sort of the visit order, one run at a time.
  std::uint32_t offset = 0;
  for (ParticleBlock& pb : particle_blocks_) {
    const std::uint32_t count = pb.end;
    pb.begin = pb.end = offset;
    offset += count;
  }
  // Each run's destination first (serial: runs of one block fill it in visit order), then
  // the copies, which write disjoint ranges, in parallel.
  order_.resize(n);
  for (std::vector<Run>& runs : runs_)
    for (Run& r : runs) {
      std::uint32_t& fill = particle_blocks_[r.pblock].end;
      const std::uint32_t count = r.end - r.begin;
      r.dest = fill;
      fill += count;
    }
#pragma omp parallel
  {
    const int t = omp_get_thread_num();
    // A thread copies the runs it scanned: its share of the visit order, in cache.
    for (const Run& r : runs_[std::size_t(t)])
      std::copy(visit_.data() + r.begin, visit_.data() + r.end, order_.data() + r.dest);
  }

  // Add the +x, +y, +z neighbours that particles reach, recording who scatters into each and,
  // per parity of the source's layer, the first (lowest-index) source: blocks come in index
  // order, so the first one recorded. Sources in the even layer come first in P2G.
  for (std::size_t i = 0; i < particle_blocks_.size(); ++i) {
    ParticleBlock& pb = particle_blocks_[i];
    const int parity = pb.coord(0) & 1;
    for (int nb = 0; nb < 8; ++nb) {
      if (nb & ~pb.reach) {
        pb.neighbor[nb] = -1;
        continue;
      }
      const Vec3i shift(nb >> 2, (nb >> 1) & 1, nb & 1);
      const int slot = AddBlock(pb.coord + shift);
      pb.neighbor[nb] = slot;
      sources_[slot][nb] = static_cast<std::int32_t>(i);
      std::int32_t& first = first_by_parity_[slot][parity];
      if (first < 0) first = static_cast<std::int32_t>(i);
    }
  }
  first_source_.resize(block_coords_.size());
  for (std::size_t slot = 0; slot < block_coords_.size(); ++slot) {
    const auto& first = first_by_parity_[slot];
    first_source_[slot] = first[0] >= 0 ? first[0] : first[1];
  }

  // Particle blocks and grid slots grouped by layer.
  layer_particles_.assign(std::size_t(blocks_(0)), 0);
  for (const ParticleBlock& pb : particle_blocks_)
    layer_particles_[pb.coord(0)] += pb.end - pb.begin;
  GroupByLayer(particle_blocks_.size(), [&](std::size_t b) { return particle_blocks_[b].coord(0); },
               &layer_pblock_start_, &layer_pblocks_);
  GroupByLayer(block_coords_.size(), [&](std::size_t slot) { return block_coords_[slot](0); },
               &layer_slot_start_, &layer_slots_);

  // Capacity is kept across steps so pages are touched once.
  nodes_.resize(block_coords_.size() * kBlockNodes);
}

void SparseGrid::SpatialOrder(std::vector<std::uint32_t>* order) const {
  sorted_.clear();
  for (std::size_t b = 0; b < particle_blocks_.size(); ++b)
    sorted_.emplace_back(PackCoord(particle_blocks_[b].coord), static_cast<std::int32_t>(b));
  std::sort(sorted_.begin(), sorted_.end());
  order->clear();
  for (const auto& [key, b] : sorted_) {
    const ParticleBlock& pb = particle_blocks_[b];
    order->insert(order->end(), order_.begin() + pb.begin, order_.begin() + pb.end);
  }
}

}  // namespace mpm
