// Marching cubes over a sparse DensityField: the surface rho = iso as an indexed mesh.
//
// A node is inside when rho >= iso (iso > 0, so unallocated nodes, rho = 0, are outside). One
// vertex per crossed grid edge (one end inside, the other outside), shared by the cells around
// that edge: no duplicates, no cracks. The vertex sits where the linear interpolation of
// rho^(1/3) along the edge equals iso^(1/3): outside a front of particles the density is a sum
// of kernel tails, rho ~ (1.5 - d / h)^3 / 6 at distance d beyond the front, so its cube root
// is linear there and the vertices land on the continuous iso-surface. (Plain linear
// interpolation of rho puts them 0.06 h to 0.17 h too far out: +5.7% / +4.0% in area / volume
// for a lattice ball of radius 13 h at spacing h / 2, against +0.4% / +0.03% this way; see
// tests/surface/mesher_test.cc.) The parameter is clamped to [kEdgeMargin, 1 - kEdgeMargin] so
// that no vertex lands on a node (rho == iso exactly) and no triangle has zero area. Cases come
// from mc_tables.h (ambiguous faces resolved by the same rule from the face's own signs), so
// the mesh is closed and manifold, and triangles are counter-clockwise seen from outside
// (toward lower density). The field is zero outside its blocks, so the mesh is closed
// everywhere, also where particles sit on the domain's faces (it may then reach up to about
// 2 h beyond them).
//
// Normals: -grad rho normalised, grad rho by central differences of the nodal field at both
// ends of the edge, interpolated linearly with the vertex's parameter (along the edge, inside
// to outside, where the gradient vanishes).
//
// Work: only blocks that some inside node can reach are visited (a cell belongs to the block
// of its lowest corner), and within them only the cells with both inside and outside corners
// (found with bit masks of rows of nodes). Vertices are numbered block by block (blocks in
// coordinate order), triangles likewise, so the output is identical for any thread count.
#pragma once

#include <cstdint>
#include <vector>

#include "base/cancel.h"
#include "core/types.h"
#include "surface/density_field.h"
#include "surface/surface_mesh.h"

namespace mpm {
namespace mc_internal {

constexpr int kW = kFieldBlockWidth;

// A block of cells (those whose lowest corner is in the field block of the same coordinate)
// and the edges it owns (those starting at its nodes, along +x, +y, +z).
struct Block {
  Vec3i coord;                   // internal block coordinate (as DensityField's)
  std::uint32_t vert_begin = 0;  // first vertex and triangle of this block in the mesh
  std::uint32_t tri_begin = 0;
  std::uint32_t num_verts = 0;
  std::uint32_t num_tris = 0;
};

// Rows of a block along z, index i * kW + j for nodes (i, j, 0..): inside masks over the
// (kW + 1)^2 rows of corners, kW + 1 bits each (bit kW from the +z block), and per owned row
// and axis the crossed edges and the block's vertex count before them.
struct Rows {
  std::uint16_t inside[kW + 1][kW + 1];
  std::uint16_t crossed[kW * kW][3];
  std::uint16_t base[kW * kW][3];
};

}  // namespace mc_internal

class MarchingCubes {
 public:
  static constexpr float kEdgeMargin = 1e-3f;  // vertex parameter margin along an edge

  // Replaces `mesh` with the surface rho = iso (iso > 0) of `field`; positions in m (node i at
  // i * h), unit normals. Storage of this object and of `mesh` is reused between calls.
  // `cancelled` is asked before each slab of blocks (surface/slabs.h) of both passes; when it
  // answers true Extract returns false at once with `mesh` empty. Returns true otherwise.
  // `cube_root`: vertices where rho^(1/3) crosses iso^(1/3) (the seed's kernel, see above);
  // false: where rho crosses iso linearly (smooth fields such as Resample's, whose profile
  // near iso is close to linear).
  bool Extract(const DensityField& field, float iso, SurfaceMesh* mesh,
               const CancelFn& cancelled = nullptr, bool cube_root = true);

 private:
  std::vector<std::int32_t> slot_of_key_;  // dense table over field blocks: MC block or -1
  Vec3i table_blocks_{0, 0, 0};
  std::vector<mc_internal::Block> blocks_;
  std::vector<mc_internal::Rows> rows_;
  std::vector<std::uint16_t> field_masks_;  // per field block: kW * kW inside masks
  std::vector<std::uint8_t> field_full_;    // per field block: every node inside
};

}  // namespace mpm
