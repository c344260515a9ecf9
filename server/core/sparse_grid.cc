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
  keys_.resize(n);
  reach_.resize(n);

  // The key of each particle's block (truncation is the floor: x / dx >= 0.5).
  const int num = static_cast<int>(n);
#pragma omp parallel for schedule(static)
  for (int p = 0; p < num; ++p) {
    Vec3i block;
    int reach = 0;
    for (int a = 0; a < 3; ++a) {
      const int base = static_cast<int>(x[p](a) * inv_dx - Real(0.5));
      block(a) = base >> kBlockBits;
      reach = (reach << 1) | ((base & (kBlockWidth - 1)) >= kBlockWidth - 2);
    }
    keys_[p] = Key(block);
    reach_[p] = static_cast<std::uint8_t>(reach);
  }

  // Runs of equal keys (long ones: the solver keeps particles sorted by block), each assigned
  // to its block, numbering blocks on first sight.
  runs_.clear();
  for (std::size_t p = 0; p < n;) {
    const std::int64_t key = keys_[p];
    std::uint8_t reach = reach_[p];
    std::size_t q = p + 1;
    for (; q < n && keys_[q] == key; ++q) reach |= reach_[q];
    const Vec3i block = Decode(key);
    const int slot = AddBlock(block);
    std::int32_t& pb = pblock_of_slot_[slot];
    if (pb < 0) {
      pb = static_cast<std::int32_t>(particle_blocks_.size());
      particle_blocks_.push_back(ParticleBlock{block, 0, 0, {}, 0});
    }
    particle_blocks_[pb].end += static_cast<std::uint32_t>(q - p);  // count for now
    particle_blocks_[pb].reach |= reach;
    runs_.push_back({static_cast<std::uint32_t>(p), static_cast<std::uint32_t>(q), pb});
    p = q;
  }

  // Counts to ranges, then a stable counting sort of particle indices, one run at a time.
  std::uint32_t offset = 0;
  for (ParticleBlock& pb : particle_blocks_) {
    const std::uint32_t count = pb.end;
    pb.begin = pb.end = offset;
    offset += count;
  }
  order_.resize(n);
  for (const Run& r : runs_) {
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
  scatter_.resize(particle_blocks_.size() * kScatterNodes);
}

}  // namespace mpm
