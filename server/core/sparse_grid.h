// A sparse background grid of 4x4x4-node blocks allocated only where particles are.
//
// Each substep the solver bins the particles by the block that holds their stencil's base
// node (see bspline_weights.h). A particle in block b touches nodes of b and, when its base is
// in b's last two nodes along an axis, of the +1 neighbour along that axis; the grid holds the
// particle blocks and exactly the neighbours their particles reach. Work is proportional to
// the occupied blocks; the block index is a dense table over the domain's blocks (4 bytes per
// 64 nodes) whose used entries are reset each step, so a larger domain costs memory for the
// table only, not time.
//
// Rebuild visits the particles in the order of the previous Rebuild (index order after
// Configure or ResetOrder): particle blocks are numbered in order of first appearance in that
// visit order, and particles within a block keep their visit order, so binning is
// deterministic. Particles rarely change block between substeps, so the previous order keeps
// each block's particles together and binning costs a pass over long runs.
//
// P2G (transfer.h) runs without atomics in two phases over the block layers along x: a
// particle block reaches grid blocks of its own layer and the next, so the layers of one
// parity never share a node. Each layer is one task, its blocks in index order, and each node
// sums its sources in the same order for any thread count. The grid keeps, per layer, its
// particle blocks and grid blocks, and per grid block the source that writes it first.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "core/cache_aligned.h"
#include "core/types.h"

namespace mpm {

inline constexpr int kBlockBits = 2;
inline constexpr int kBlockWidth = 1 << kBlockBits;  // nodes per block edge
inline constexpr int kBlockNodes = kBlockWidth * kBlockWidth * kBlockWidth;
// Nodes per edge of a particle block's scatter buffer (P2G's, one per thread): the block plus
// the 2-node overhang of the quadratic stencil.
inline constexpr int kScatterWidth = kBlockWidth + 2;

// One grid node: momentum (kg m/s) after P2G, velocity (m/s) after the grid update; mass (kg).
struct alignas(4 * sizeof(Real)) GridNode {
  Real v[3];
  Real m;
};

// Index of node (i, j, k), each in [0, kBlockWidth), inside a block; z runs fastest.
inline int NodeInBlock(int i, int j, int k) {
  return (i * kBlockWidth + j) * kBlockWidth + k;
}

class SparseGrid {
 public:
  struct ParticleBlock {
    Vec3i coord;                    // block coordinate (node index >> kBlockBits)
    std::uint32_t begin = 0;        // range in order() of this block's particles
    std::uint32_t end = 0;
    // Grid block slots of coord + (a, b, c), a, b, c in {0, 1}, entry a * 4 + b * 2 + c; -1
    // where none of this block's particles reaches that neighbour (a particle reaches the +1
    // block along an axis when its stencil base is in the block's last two nodes).
    std::array<std::int32_t, 8> neighbor{};
    std::uint8_t reach = 0;  // bit 2: +x, bit 1: +y, bit 0: +z reached by some particle
    // The x and y node ranges [lo, hi) of the scatter buffer that this block's particles
    // touch (within [0, kScatterWidth)): P2G and G2P move only these rows.
    std::uint8_t lo[2] = {0, 0};
    std::uint8_t hi[2] = {kScatterWidth, kScatterWidth};
  };

  // A block coordinate (each in [0, 2^21)) packed into 21 bits per axis, x highest: equal for
  // equal blocks, ordered as (x, y, z), and unpacked with shifts.
  static std::uint64_t PackCoord(const Vec3i& b) {
    return std::uint64_t(b(0)) << 42 | std::uint64_t(b(1)) << 21 | std::uint64_t(b(2));
  }
  static Vec3i UnpackCoord(std::uint64_t key) {
    constexpr std::uint64_t kMask = (std::uint64_t(1) << 21) - 1;
    return Vec3i(static_cast<int>(key >> 42), static_cast<int>(key >> 21 & kMask),
                 static_cast<int>(key & kMask));
  }

  // Sizes the block table for a domain of `resolution` cells per axis (nodes 0..resolution).
  void Configure(const Vec3i& resolution);

  // Bins particles at positions `x` (m) for cell size dx. Every position must satisfy
  // 0.5 <= x / dx < resolution - 0.5 per axis so that its whole stencil lies on the grid.
  // Node contents are left undefined (P2G overwrites them).
  void Rebuild(const std::vector<Vec3>& x, Real dx);
  // Makes the next Rebuild visit particles in index order. Call it when particle indices
  // change meaning (a permutation, a new particle set), and wherever a run must not depend
  // on earlier steps (the solver does at each frame start, so a resumed run matches).
  void ResetOrder();

  // Particle indices grouped by block with the blocks in order of their coordinates (x, then
  // y, then z), each block's particles in visit order. Sorting particles this way (the solver
  // does at each frame) numbers blocks in space order, so blocks that share nodes sit close
  // in memory and are visited close in time.
  void SpatialOrder(std::vector<std::uint32_t>* order) const;

  const std::vector<ParticleBlock>& particle_blocks() const { return particle_blocks_; }
  // Particle indices grouped by particle block (see ParticleBlock::begin/end).
  const std::vector<std::uint32_t>& order() const { return order_; }
  // Block layers along x: layer x holds the blocks with coord(0) == x, for x in
  // [0, num_layers()). A particle block's particles reach grid blocks of its own layer and the
  // next, so particle blocks in layers of one parity never share a node (P2G's two phases).
  int num_layers() const { return blocks_(0); }
  // Particle blocks of layer x, in index order.
  std::span<const std::uint32_t> layer_pblocks(int x) const {
    return {layer_pblocks_.data() + layer_pblock_start_[x],
            layer_pblocks_.data() + layer_pblock_start_[x + 1]};
  }
  // Particles in the particle blocks of layer x.
  std::uint32_t layer_particles(int x) const { return layer_particles_[x]; }
  // Grid block slots of layer x, in slot order.
  std::span<const std::uint32_t> layer_slots(int x) const {
    return {layer_slots_.data() + layer_slot_start_[x],
            layer_slots_.data() + layer_slot_start_[x + 1]};
  }
  // The particle block whose P2G contribution to grid block `slot` comes first: the lowest
  // index among its sources in an even layer, else among those in the odd one. That block
  // writes the slot's nodes (so they need no zeroing); the others add to them.
  std::int32_t first_source(int slot) const { return first_source_[slot]; }
  // The particle blocks whose particles reach grid block `slot`: entry (a * 4 + b * 2 + c) is the
  // particle block at coord - (a, b, c), or -1.
  const std::array<std::int32_t, 8>& sources(int slot) const { return sources_[slot]; }

  int num_blocks() const { return static_cast<int>(block_coords_.size()); }
  const Vec3i& block_coord(int slot) const { return block_coords_[slot]; }
  GridNode* block_nodes(int slot) { return nodes_.data() + std::size_t(slot) * kBlockNodes; }
  const GridNode* block_nodes(int slot) const {
    return nodes_.data() + std::size_t(slot) * kBlockNodes;
  }
  // Grid block slot holding node `node`, or -1 if that block is not allocated.
  int FindBlock(const Vec3i& node) const;

  const Vec3i& resolution() const { return resolution_; }
  // Bytes its arrays have allocated (capacities): nodes, tables and scratch.
  std::size_t bytes() const;

 private:
  // Index of a block in the dense table.
  std::int64_t Key(const Vec3i& block) const {
    return (std::int64_t(block(0)) * blocks_(1) + block(1)) * blocks_(2) + block(2);
  }
  int AddBlock(const Vec3i& block);

  struct Run {  // visit_[begin, end) all in particle block `pblock`, at block `coord`
    std::uint32_t begin, end;
    std::uint32_t dest;  // where the run starts in order_
    std::uint64_t key;   // PackCoord(coord)
    std::int32_t pblock;
    Vec3i coord;
    std::uint8_t reach, lo[2], hi[2];  // as in ParticleBlock, over this run
  };
  // Counting sort of items 0..count-1 by layer_of(i) in [0, num_layers()), stable: *items
  // grouped by layer, layer x at [(*start)[x], (*start)[x + 1]).
  template <typename LayerOf>
  void GroupByLayer(std::size_t count, LayerOf layer_of, std::vector<std::uint32_t>* start,
                    std::vector<std::uint32_t>* items);
  // Appends to `runs` the runs of equal keys among the `count` visited particles from visit
  // index `first` (keys[i], bases[i] for visit index first + i: see BinParticles); a run that
  // continues the last one of `runs` extends it.
  static void ScanRuns(const std::uint64_t* keys, const std::uint16_t* bases, std::size_t count,
                       std::size_t first, std::vector<Run>* runs);

  Vec3i resolution_{0, 0, 0};
  Vec3i blocks_{0, 0, 0};                 // blocks per axis in the table
  std::vector<std::int32_t> slot_of_key_; // dense table: grid block slot or -1
  std::vector<std::int32_t> pblock_of_slot_;  // grid slot -> particle block index or -1
  std::vector<Vec3i> block_coords_;       // per grid slot
  CacheAlignedVector<GridNode> nodes_;    // kBlockNodes per grid slot
  std::vector<ParticleBlock> particle_blocks_;
  std::vector<std::uint32_t> order_;
  std::vector<std::uint32_t> visit_;  // the order Rebuild visits particles in; scratch
  bool reuse_order_ = false;          // visit in the previous order_ (see ResetOrder)
  std::vector<std::array<std::int32_t, 8>> sources_;  // per grid slot
  // Per layer: particle blocks and grid slots, grouped by layer (counting sort, stable).
  std::vector<std::uint32_t> layer_pblocks_, layer_pblock_start_, layer_particles_;
  std::vector<std::uint32_t> layer_slots_, layer_slot_start_;
  std::vector<std::int32_t> first_source_;  // per grid slot
  std::vector<std::array<std::int32_t, 2>> first_by_parity_;  // per grid slot; scratch
  std::vector<std::uint32_t> layer_fill_;   // scratch
  std::vector<std::vector<Run>> runs_;  // per OpenMP thread, in particle order; scratch
  mutable std::vector<std::pair<std::uint64_t, std::int32_t>> sorted_;  // SpatialOrder scratch
};

}  // namespace mpm
