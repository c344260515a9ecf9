// Particle density on a sparse grid, by splatting with the quadratic B-spline (seed section 3.1):
//   rho_i = sum_p w_ip,  w_ip = N(x_p / h - i) = prod_a N_a,
// N the quadratic B-spline of bspline_weights.h (support 3 nodes per axis). Node i (a 3-vector
// of integers) sits at i * h. rho is dimensionless: about (h / spacing)^3 inside a lattice of
// particles. Values are float32 whatever mpm::Real is (the meshes are float32).
//
// Storage: blocks of kFieldBlockWidth^3 nodes, allocated only where some particle's stencil
// reaches. Work is proportional to the particles and the blocks they touch; the block index is
// a dense table over the domain's blocks (4 bytes per 512 nodes) whose used entries are reset
// each call. Particles are binned by block with a stable parallel counting sort, each block
// scatters its particles into a (W + 2)^3 buffer of its own, then each grid block sums the
// (up to) eight buffers overlapping it in a fixed order: the field is bitwise identical for any
// thread count. All buffers are kept between calls (pass the same object each frame).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "base/cancel.h"
#include "core/types.h"

namespace mpm {

struct Ellipsoid;  // anisotropy.h

inline constexpr int kFieldBlockBits = 3;
inline constexpr int kFieldBlockWidth = 1 << kFieldBlockBits;  // nodes per block edge (W)
inline constexpr int kFieldBlockNodes = kFieldBlockWidth * kFieldBlockWidth * kFieldBlockWidth;

// Floats of SplatInOrder's z-copies of one block that holds many particles (in_order_splat.cc:
// W copies of (W + 2) x (W + 3) rows of 4 floats), beyond its scatter buffer.
inline constexpr int kFieldZCopyFloats = kFieldBlockWidth * (kFieldBlockWidth + 2) * (kFieldBlockWidth + 3) * 4;

// Index of node (i, j, k), each in [0, W), inside a block; z runs fastest.
inline constexpr int FieldNodeInBlock(int i, int j, int k) {
  return (i * kFieldBlockWidth + j) * kFieldBlockWidth + k;
}

class DensityField {
 public:
  // Internal node coordinates are world node coordinates plus node_shift() (a whole number
  // of blocks, one unless Configure was given a larger reach), so that the stencils of
  // particles on the domain's faces (which reach node -1, or -reach) and the cells around
  // them have non-negative block coordinates.

  // Grid over the domain [0, extent] (m, every component > 0) with `resolution` cells along
  // the longest axis: h = max(extent) / resolution.
  void Configure(const Vec3& extent, int resolution);
  // The same with node spacing h = cell_size (m, > 0) given directly; values may reach
  // `reach` nodes (>= 1) beyond the domain's faces (Resample's fields reach further than 1).
  void ConfigureCellSize(const Vec3& extent, Real cell_size, int reach = 1);
  int node_shift() const { return node_shift_; }

  // rho from the particles at positions[indices[i]] for every i, or from all positions when
  // `indices` is empty. Positions are clamped into [0, extent] per axis; non-finite ones are
  // skipped. Summation order is fixed (particle order within a block), independent of threads.
  // `cancelled` is asked before each slab of blocks (surface/slabs.h) of the scatter and sum
  // passes; when it answers true Splat returns false at once and the field is empty
  // (num_blocks() == 0). Returns true otherwise. Every value is multiplied by `scale` (> 0)
  // once summed: rho_i = scale * sum_p w_ip.
  bool Splat(std::span<const Vec3> positions, std::span<const std::uint32_t> indices = {},
             const CancelFn& cancelled = nullptr, float scale = 1);

  // The same field as Splat without binning (in_order_splat.cc): every thread reads every
  // particle and splats those whose block it owns, in particle order, into that block's
  // buffer. Splat's blocks and, where its particles are fewer than 768 per block (counted on a
  // sample), Splat's values bitwise; with more, into buffers split by the stencil's first z
  // node (about 14% faster a particle there, 14 KB more a block), summed in a fixed order:
  // Splat's values up to float rounding. Bitwise identical for any thread count either way.
  // Cheaper than Splat where particles are many per block (a coarse kernel grid). `cancelled`
  // is asked before each run of 2^18 particles and each slab of blocks of the sum pass.
  bool SplatInOrder(std::span<const Vec3> positions, std::span<const std::uint32_t> indices = {},
                    const CancelFn& cancelled = nullptr, float scale = 1);

  // Replaces this field (configured with its own h) by samples of the smooth field that
  // `coarse` (any node spacing a) defines: phi(x) = sum_i c_i N(x / a - i), c_i its node
  // values, N the same quadratic B-spline, so phi is C1 and does not depend on this grid.
  // Blocks are allocated where phi may be nonzero and sampled exactly where a node within 2
  // nodes of the block may lie on the other side of `iso` from another; elsewhere (never read
  // by marching cubes: no crossed edge or normal stencil reaches them) a block holds a bound:
  // the smallest coarse value of a neighbourhood of it (all nodes >= iso) or 0 (all nodes <
  // iso). So the iso-surface and its normals are those of phi. Coarse-to-fine work: the blocks
  // near the surface only. `cancelled` as in Splat. Implemented in field_resample.cc.
  bool Resample(const DensityField& coarse, float iso, const CancelFn& cancelled = nullptr);

  // Replaces this field by phi(x) = volume * sum_p W_p(x) at its nodes, W_p the anisotropic
  // kernel kernels[i] (anisotropy.h) of the particle at positions[indices[i]] (all positions
  // when `indices` is empty; clamped into the domain, non-finite ones skipped). Every node a
  // kernel reaches is sampled exactly; each block sums its particles in their input order
  // (bitwise identical for any thread count). `cancelled` as in Splat. Implemented in
  // ellipsoid_splat.cc.
  bool SplatEllipsoids(std::span<const Vec3> positions, std::span<const std::uint32_t> indices,
                       std::span<const Ellipsoid> kernels, float volume,
                       const CancelFn& cancelled = nullptr);

  Real cell_size() const { return h_; }      // h (m)
  const Vec3& extent() const { return extent_; }
  const Vec3i& table_blocks() const { return blocks_; }  // block table size per axis

  // Allocated blocks, in a deterministic order (the particle blocks by coordinate, then the
  // neighbours their stencils reach). Block coordinates are internal (node >> kFieldBlockBits).
  int num_blocks() const { return static_cast<int>(coords_.size()); }
  const Vec3i& block_coord(int slot) const { return coords_[slot]; }
  // kFieldBlockNodes values of block `slot`, FieldNodeInBlock order.
  const float* block_values(int slot) const { return values_.data() + std::size_t(slot) * kFieldBlockNodes; }
  float block_max(int slot) const { return block_max_[slot]; }
  float block_min(int slot) const { return block_min_[slot]; }
  // Slot of the block at internal block coordinate `block`, or -1 (not allocated or outside
  // the table: rho = 0 there).
  int FindBlock(const Vec3i& block) const {
    for (int a = 0; a < 3; ++a)
      if (block(a) < 0 || block(a) >= blocks_(a)) return -1;
    return slot_of_key_[Key(block)];
  }
  // rho at world node `node` (0 where no block is allocated). For tests and tools.
  float NodeValue(const Vec3i& node) const;
  // Index of internal block coordinate b (inside table_blocks()) in a dense block table.
  std::int64_t Key(const Vec3i& b) const {
    return (std::int64_t(b(0)) * blocks_(1) + b(1)) * blocks_(2) + b(2);
  }

 private:
  using Float3 = std::array<float, 3>;
  // Internal grid coordinate (x / h + node_shift()) of a clamped position, in float so that
  // binning and splatting see the same stencil base.
  Float3 GridCoord(const Vec3& x) const;
  std::uint32_t KeyOf(const Float3& g) const;
  // The blocks of the keys in new_keys_[0, nt) into coords_, in key order (independent of
  // threads and particle order); returns their number.
  int SortedParticleBlocks(int nt);
  // Splat's last passes (call from every thread of a parallel region): the grid blocks the
  // particle blocks' buffers (buffers_, reach_) reach, each summing them in a fixed order.
  void SumParticleBlocks(int num_pblocks, const CancelFn& cancelled, bool* stopped, float scale);

  Vec3 extent_ = Vec3::Zero();
  Real h_ = 0, inv_h_ = 0;
  int reach_nodes_ = 1;
  int node_shift_ = kFieldBlockWidth;
  Vec3 max_grid_ = Vec3::Zero();  // extent / h per axis
  Vec3i blocks_{0, 0, 0};

  std::vector<std::int32_t> slot_of_key_;  // dense block table: slot or -1
  std::vector<Vec3i> coords_;              // per slot
  std::vector<std::array<std::int32_t, 8>> sources_;  // per slot: particle block at coord - (a,b,c)
  std::vector<float> values_;              // kFieldBlockNodes per slot
  std::vector<float> block_max_;           // per slot
  std::vector<float> block_min_;           // per slot
  // SplatEllipsoids scratch: per slot its particles (CSR, input order).
  std::vector<std::uint32_t> pair_begin_, pairs_;
  // Resample scratch: the coarse field's bounds per 2 x 2 x 2 node cell of each block.
  std::vector<std::array<float, 2>> sub_bounds_;

  // Binning scratch.
  std::vector<std::uint32_t> keys_;        // per input particle: block key, then slot
  std::vector<std::vector<std::uint32_t>> new_keys_;  // per thread: keys first seen
  std::vector<std::uint32_t> counts_;      // threads x particle blocks
  std::vector<std::uint32_t> begin_;       // particle block ranges in sorted_ (P + 1)
  std::vector<Float3> sorted_;             // grid coordinates sorted by particle block
  std::vector<std::uint8_t> reach_;        // per particle block: +x, +y, +z neighbours reached
  std::vector<float> scatter_;             // (W + 2)^3 per particle block
  std::vector<const float*> buffers_;      // per particle block: its scatter buffer
  // SplatInOrder (in_order_splat.cc): per thread, the blocks it owns: their z-copies (zero
  // between calls), their scatter buffers, and their reach bits and z-copies used (one entry
  // per block); the keys its sample marked.
  std::vector<std::vector<float>> zcopies_;
  std::vector<std::vector<float>> pools_;
  std::vector<std::vector<std::uint16_t>> pool_reach_;
  std::vector<std::uint32_t> sampled_keys_;
};

}  // namespace mpm
