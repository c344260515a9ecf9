#include "core/sparse_grid.h"

#include <cmath>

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

void SparseGrid::Rebuild(const std::vector<Vec3>& x, Real dx) {
  // Reset the table entries the previous step used.
  for (const Vec3i& b : block_coords_) slot_of_key_[Key(b)] = -1;
  block_coords_.clear();
  pblock_of_slot_.clear();
  sources_.clear();
  particle_blocks_.clear();

  const std::size_t n = x.size();
  const Real inv_dx = 1 / dx;
  particle_pblock_.resize(n);

  // Assign each particle to the block of its stencil base, numbering blocks on first sight.
  for (std::size_t p = 0; p < n; ++p) {
    Vec3i block;
    for (int a = 0; a < 3; ++a)
      block(a) = static_cast<int>(std::floor(x[p](a) * inv_dx - Real(0.5))) >> kBlockBits;
    const int slot = AddBlock(block);
    std::int32_t& pb = pblock_of_slot_[slot];
    if (pb < 0) {
      pb = static_cast<std::int32_t>(particle_blocks_.size());
      particle_blocks_.push_back(ParticleBlock{block, 0, 0, {}});
    }
    particle_blocks_[pb].end++;  // count for now
    particle_pblock_[p] = pb;
  }

  // Counts to ranges, then a stable counting sort of particle indices.
  std::uint32_t offset = 0;
  for (ParticleBlock& pb : particle_blocks_) {
    const std::uint32_t count = pb.end;
    pb.begin = pb.end = offset;
    offset += count;
  }
  order_.resize(n);
  for (std::size_t p = 0; p < n; ++p)
    order_[particle_blocks_[particle_pblock_[p]].end++] = static_cast<std::uint32_t>(p);

  // Dilate by one block in +x, +y, +z, recording who scatters into each grid block.
  for (std::size_t i = 0; i < particle_blocks_.size(); ++i) {
    for (int nb = 0; nb < 8; ++nb) {
      const Vec3i shift(nb >> 2, (nb >> 1) & 1, nb & 1);
      const int slot = AddBlock(particle_blocks_[i].coord + shift);
      particle_blocks_[i].neighbor[nb] = slot;
      sources_[slot][nb] = static_cast<std::int32_t>(i);
    }
  }

  // Capacity is kept across steps so pages are touched once.
  nodes_.resize(block_coords_.size() * kBlockNodes);
  scatter_.resize(particle_blocks_.size() * kScatterNodes);
}

}  // namespace mpm
