#include "core/sparse_grid.h"

#include <algorithm>
#include <cmath>

#include <omp.h>

#include "core/hot_kernel.h"

namespace mpm {
namespace {

// For the particles visit[begin, end): the packed coordinate (SparseGrid::PackCoord) of the
// block holding each one's stencil base node (truncation is the floor: x / dx >= 0.5), and a
// bit 4 a + b for base b within the block along axis a. Compiled for AVX2 and AVX-512 too,
// where the loop vectorizes (gathered positions).
MPM_HOT_KERNEL void BinParticles(const Vec3* __restrict x, const std::uint32_t* __restrict visit,
                                 std::size_t begin, std::size_t end, Real inv_dx,
                                 std::uint64_t* __restrict keys,
                                 std::uint16_t* __restrict bases) {
  static_assert(kBlockWidth == 4, "4 bits of stencil base per axis");
  static_assert(sizeof(Vec3) == 3 * sizeof(Real), "positions are packed");
  const Real* xs = x->data();  // 3 Reals per particle
  for (std::size_t i = begin; i < end; ++i) {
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
         CapacityBytes(first_by_parity_) + CapacityBytes(layer_fill_) + CapacityBytes(keys_) +
         CapacityBytes(bases_) + CapacityBytes(sorted_);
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

void SparseGrid::ScanRuns(std::size_t begin, std::size_t end, std::vector<Run>* runs) const {
  runs->clear();
  for (std::size_t i = begin; i < end;) {
    const std::uint64_t key = keys_[i];
    unsigned bases = 0;
    std::size_t q = i;
    for (; q < end && keys_[q] == key; ++q) bases |= bases_[q];
    // Stencil bases b within the block touch buffer nodes [b, b + 3); the +1 neighbour is
    // reached when b + 3 > kBlockWidth, i.e. b >= 2.
    const unsigned bx = bases & 15, by = (bases >> 4) & 15, bz = bases >> 8;
    Run& r = runs->emplace_back();
    r.begin = static_cast<std::uint32_t>(i);
    r.end = static_cast<std::uint32_t>(q);
    r.pblock = -1;
    r.coord = UnpackCoord(key);
    r.reach = static_cast<std::uint8_t>((bx > 3) << 2 | (by > 3) << 1 | (bz > 3));
    r.lo[0] = static_cast<std::uint8_t>(__builtin_ctz(bx));
    r.lo[1] = static_cast<std::uint8_t>(__builtin_ctz(by));
    r.hi[0] = static_cast<std::uint8_t>(32 - __builtin_clz(bx) + 2);
    r.hi[1] = static_cast<std::uint8_t>(32 - __builtin_clz(by) + 2);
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
  keys_.resize(n);
  bases_.resize(n);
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
  // runs of one block, so the result does not depend on the thread count.
#pragma omp parallel
  {
    const int t = omp_get_thread_num(), nt = omp_get_num_threads();
#pragma omp single
    runs_.resize(std::size_t(nt));
    const std::size_t begin = n * std::size_t(t) / std::size_t(nt);
    const std::size_t end = n * std::size_t(t + 1) / std::size_t(nt);
    BinParticles(x.data(), visit_.data(), begin, end, inv_dx, keys_.data(), bases_.data());
    ScanRuns(begin, end, &runs_[std::size_t(t)]);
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
  order_.resize(n);
  for (const std::vector<Run>& runs : runs_)
    for (const Run& r : runs) {
      const std::uint32_t begin = r.begin, end = r.end;
      std::uint32_t& fill = particle_blocks_[r.pblock].end;
      std::copy(visit_.data() + begin, visit_.data() + end, order_.data() + fill);
      fill += end - begin;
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
