#include "surface/marching_cubes.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>

#include "surface/hot_kernel.h"
#include "surface/mc_tables.h"
#include "surface/slabs.h"

namespace mpm {
namespace {

using mc_internal::Block;
using mc_internal::kW;
using mc_internal::Rows;

constexpr std::uint32_t kLow = (1u << kW) - 1;  // bits of the kW nodes / edges / cells of a row
constexpr int kG = kW + 3;                      // gathered field: nodes -1 .. kW + 1 per axis
constexpr int kMinParallelBlocks = 32;          // fewer field blocks: one thread

inline Vec3i Offset(int o) { return Vec3i(o >> 2, (o >> 1) & 1, o & 1); }

// Bits set in a row mask of kW bits, by table: the portable x86-64 build has no popcnt.
static_assert(kW <= 8);
constexpr std::array<std::uint8_t, 256> kPopcount = [] {
  std::array<std::uint8_t, 256> t{};
  for (int i = 0; i < 256; ++i) t[i] = static_cast<std::uint8_t>(std::popcount(unsigned(i)));
  return t;
}();
inline int RowPopcount(std::uint32_t m) { return kPopcount[m & 255]; }

// Cube root of x >= 0 to float precision: a guess from a third of the exponent, then two
// Halley steps (each triples the correct digits). Cheaper than libm's cbrtf.
inline float Cbrt(float x) {
  if (!(x > 1e-30f)) return 0;
  float y = std::bit_cast<float>(std::bit_cast<std::uint32_t>(x) / 3 + 709921077u);
  for (int it = 0; it < 2; ++it) {
    const float y3 = y * y * y;
    y *= (y3 + 2 * x) / (2 * y3 + x);
  }
  return y;
}

// Cells of a row (fixed i, j; bit k = cell k along z) with both inside and outside corners,
// from the inside masks of the four node rows around it.
inline std::uint32_t MixedCells(std::uint32_t m00, std::uint32_t m10, std::uint32_t m01,
                                std::uint32_t m11) {
  const std::uint32_t all = m00 & m10 & m01 & m11, any = m00 | m10 | m01 | m11;
  const std::uint32_t full = all & (all >> 1), empty = ~(any | (any >> 1));
  return ~(full | empty) & kLow;
}

// Case index of cell k: bit (x + 2 y + 4 z) from node row (x, y) at position k + z.
inline int CaseOf(std::uint32_t m00, std::uint32_t m10, std::uint32_t m01, std::uint32_t m11,
                  int k) {
  const std::uint32_t lo = ((m00 >> k) & 1) | (((m10 >> k) & 1) << 1) | (((m01 >> k) & 1) << 2) |
                           (((m11 >> k) & 1) << 3);
  const std::uint32_t hi = ((m00 >> k) & 2) | (((m10 >> k) & 2) << 1) | (((m01 >> k) & 2) << 2) |
                           (((m11 >> k) & 2) << 3);
  return static_cast<int>(lo | (hi << 3));
}

// Pass 1 of one block: corner masks from the inside masks of the field blocks coord + Offset(o)
// (`masks[o]`, nullptr where none), crossed edges, vertex and triangle counts.
MPM_SURFACE_KERNEL void CountBlock(const std::uint16_t* const masks[8], const McTables& table,
                                   Rows* r, Block* b) {
  for (int i = 0; i <= kW; ++i)
    for (int j = 0; j <= kW; ++j) {
      const int o = ((i >= kW) << 2) | ((j >= kW) << 1);
      const int row = (i & (kW - 1)) * kW + (j & (kW - 1));
      const std::uint32_t low = masks[o] ? masks[o][row] : 0;
      const std::uint32_t high = masks[o | 1] ? masks[o | 1][row] & 1 : 0;
      r->inside[i][j] = static_cast<std::uint16_t>(low | (high << kW));
    }
  std::uint32_t verts = 0, tris = 0;
  for (int i = 0; i < kW; ++i)
    for (int j = 0; j < kW; ++j) {
      const std::uint32_t m00 = r->inside[i][j], m10 = r->inside[i + 1][j],
                          m01 = r->inside[i][j + 1], m11 = r->inside[i + 1][j + 1];
      const std::uint32_t crossed[3] = {(m00 ^ m10) & kLow, (m00 ^ m01) & kLow,
                                        (m00 ^ (m00 >> 1)) & kLow};
      for (int a = 0; a < 3; ++a) {
        r->crossed[i * kW + j][a] = static_cast<std::uint16_t>(crossed[a]);
        r->base[i * kW + j][a] = static_cast<std::uint16_t>(verts);
        verts += RowPopcount(crossed[a]);
      }
      for (std::uint32_t mixed = MixedCells(m00, m10, m01, m11); mixed; mixed &= mixed - 1)
        tris += table.num_triangles[CaseOf(m00, m10, m01, m11, std::countr_zero(mixed))];
    }
  b->num_verts = verts;
  b->num_tris = tris;
}

// Pass 2, vertices of one block: gathers rho at nodes -1 .. kW + 1 around it (0 where no
// field block is), then places one vertex per crossed owned edge, in the order of pass 1.
MPM_SURFACE_KERNEL void BlockVertices(const DensityField& field, const Block& b, const Rows& r,
                                      bool cube_root,
                                      float iso, Eigen::Vector3f* vertices,
                                      Eigen::Vector3f* normals) {
  float f[kG][kG][kG];
  constexpr int kSrc[3] = {kW - 1, 0, 0}, kDst[3] = {0, 1, kW + 1}, kLen[3] = {1, kW, 2};
  for (int da = 0; da < 3; ++da)
    for (int db = 0; db < 3; ++db) {
      // The three blocks along z; each row is [last of -z][kW of the block][first 2 of +z].
      const float* v[3];
      for (int dc = 0; dc < 3; ++dc) {
        const int s = field.FindBlock(b.coord + Vec3i(da - 1, db - 1, dc - 1));
        v[dc] = s >= 0 ? field.block_values(s) : nullptr;
      }
      for (int i = 0; i < kLen[da]; ++i)
        for (int j = 0; j < kLen[db]; ++j) {
          float* out = f[kDst[da] + i][kDst[db] + j];
          const int row = FieldNodeInBlock(kSrc[da] + i, kSrc[db] + j, 0);
          out[0] = v[0] ? v[0][row + kW - 1] : 0.0f;
          for (int k = 0; k < kW; ++k) out[1 + k] = v[1] ? v[1][row + k] : 0.0f;
          out[kW + 1] = v[2] ? v[2][row] : 0.0f;
          out[kW + 2] = v[2] ? v[2][row + 1] : 0.0f;
        }
    }
  auto grad = [&](const int* n) {
    return Eigen::Vector3f(f[n[0] + 1][n[1]][n[2]] - f[n[0] - 1][n[1]][n[2]],
                           f[n[0]][n[1] + 1][n[2]] - f[n[0]][n[1] - 1][n[2]],
                           f[n[0]][n[1]][n[2] + 1] - f[n[0]][n[1]][n[2] - 1]);
  };
  const double h = field.cell_size();
  const float edge_iso = cube_root ? Cbrt(iso) : iso;
  const Vec3i origin = b.coord * kW - Vec3i::Constant(field.node_shift());
  std::uint32_t out = b.vert_begin;
  for (int i = 0; i < kW; ++i)
    for (int j = 0; j < kW; ++j)
      for (int a = 0; a < 3; ++a)
        for (std::uint32_t bits = r.crossed[i * kW + j][a]; bits; bits &= bits - 1) {
          const int k = std::countr_zero(bits);
          const int n0[3] = {i + 1, j + 1, k + 1};  // indices into f
          int n1[3] = {n0[0], n0[1], n0[2]};
          ++n1[a];
          const float r0 = f[n0[0]][n0[1]][n0[2]], r1 = f[n1[0]][n1[1]][n1[2]];
          // Linear in rho^(1/3) or in rho (see the header), kept off the nodes.
          const float c0 = cube_root ? Cbrt(r0) : r0, c1 = cube_root ? Cbrt(r1) : r1;
          const float t = std::clamp(c1 != c0 ? (edge_iso - c0) / (c1 - c0) : 0.5f,
                                     MarchingCubes::kEdgeMargin, 1 - MarchingCubes::kEdgeMargin);
          Eigen::Vector3d p(origin(0) + i, origin(1) + j, origin(2) + k);
          p(a) += t;
          vertices[out] = (p * h).cast<float>();
          const Eigen::Vector3f g = (1 - t) * grad(n0) + t * grad(n1);
          const float len = g.norm();
          if (len > 1e-30f) {
            normals[out] = -g / len;
          } else {  // along the edge, from its inside end to its outside end
            Eigen::Vector3f e = Eigen::Vector3f::Zero();
            e(a) = r0 >= iso ? 1.0f : -1.0f;
            normals[out] = e;
          }
          ++out;
        }
}

// Pass 2, triangles of one block. owner_*[o]: the block coord + Offset(o) owning the edges
// its cells reach past its +x / +y / +z faces.
MPM_SURFACE_KERNEL void BlockTriangles(const Block& b, const Rows& r,
                                       const Block* const owner_block[8],
                                       const Rows* const owner_rows[8], const McTables& table,
                                       std::array<std::uint32_t, 3>* triangles) {
  auto vertex = [&](int x, int y, int z, int a) -> std::uint32_t {
    const int o = ((x >= kW) << 2) | ((y >= kW) << 1) | (z >= kW);
    const Rows& orow = *owner_rows[o];
    const int row = (x & (kW - 1)) * kW + (y & (kW - 1));
    const std::uint32_t below = (1u << (z & (kW - 1))) - 1;
    return owner_block[o]->vert_begin + orow.base[row][a] +
           RowPopcount(orow.crossed[row][a] & below);
  };
  std::uint32_t out = b.tri_begin;
  for (int i = 0; i < kW; ++i)
    for (int j = 0; j < kW; ++j) {
      const std::uint32_t m00 = r.inside[i][j], m10 = r.inside[i + 1][j],
                          m01 = r.inside[i][j + 1], m11 = r.inside[i + 1][j + 1];
      for (std::uint32_t mixed = MixedCells(m00, m10, m01, m11); mixed; mixed &= mixed - 1) {
        const int k = std::countr_zero(mixed);
        const int mc = CaseOf(m00, m10, m01, m11, k);
        for (int t = 0; t < table.num_triangles[mc]; ++t) {
          std::array<std::uint32_t, 3>& tri = triangles[out++];
          for (int v = 0; v < 3; ++v) {
            const int e = table.triangles[mc][t][v];
            const auto& o = table.edge_origin[e];
            tri[v] = vertex(i + o[0], j + o[1], k + o[2], table.edge_axis[e]);
          }
        }
      }
    }
}

}  // namespace

bool MarchingCubes::Extract(const DensityField& field, float iso, SurfaceMesh* mesh,
                            const CancelFn& cancelled, bool cube_root) {
  const McTables& table = MarchingCubesTables();
  const Vec3i& dims = field.table_blocks();
  if (dims != table_blocks_) {
    table_blocks_ = dims;
    slot_of_key_.assign(std::size_t(dims.prod()), -1);
    blocks_.clear();
  }
  for (const Block& b : blocks_) slot_of_key_[field.Key(b.coord)] = -1;
  blocks_.clear();

  // Inside masks of every field block; state 0 = no node inside, 1 = some, 2 = all.
  const int num_field = field.num_blocks();
  field_masks_.resize(std::size_t(num_field) * kW * kW);
  field_full_.resize(num_field);
  int num_blocks = 0;
  bool stopped[2] = {false, false};  // per slabbed pass: the interrupt answered true
  // Small fields run on one thread: waking a team costs more than it saves there.
#pragma omp parallel if (num_field >= kMinParallelBlocks)
  {
#pragma omp for schedule(static)
    for (int s = 0; s < num_field; ++s) {
      std::uint16_t* masks = field_masks_.data() + std::size_t(s) * kW * kW;
      std::uint8_t state = 0;
      if (field.block_max(s) >= iso) {
        const float* v = field.block_values(s);
        std::uint32_t all = kLow, any = 0;
        for (int r = 0; r < kW * kW; ++r) {
          std::uint32_t m = 0;
          for (int k = 0; k < kW; ++k) m |= std::uint32_t(v[r * kW + k] >= iso) << k;
          masks[r] = static_cast<std::uint16_t>(m);
          all &= m;
          any |= m;
        }
        state = all == kLow ? 2 : any ? 1 : 0;
      } else {
        std::fill(masks, masks + kW * kW, std::uint16_t(0));
      }
      field_full_[s] = state;
    }

    // Candidate blocks: those with a cell corner in a field block that has an inside node,
    // numbered in coordinate order.
#pragma omp single
    {
      for (int s = 0; s < num_field; ++s) {
        if (field_full_[s] == 0) continue;
        for (int o = 0; o < 8; ++o) {
          const Vec3i c = field.block_coord(s) - Offset(o);
          if ((c.array() < 0).any()) continue;
          std::int32_t& slot = slot_of_key_[field.Key(c)];
          if (slot != -1) continue;
          slot = -2;
          blocks_.push_back(Block{c});
        }
      }
      std::sort(blocks_.begin(), blocks_.end(), [&](const Block& a, const Block& b) {
        return field.Key(a.coord) < field.Key(b.coord);
      });
      num_blocks = static_cast<int>(blocks_.size());
      for (int i = 0; i < num_blocks; ++i) slot_of_key_[field.Key(blocks_[i].coord)] = i;
      rows_.resize(num_blocks);
    }

    // Pass 1: crossed edges and counts; blocks whose 8 field blocks are all inside have none.
    const bool counted = SlabbedFor(num_blocks, 8, cancelled, &stopped[0], [&](int bi) {
      Block& b = blocks_[bi];
      b.num_verts = b.num_tris = 0;
      const std::uint16_t* masks[8];
      bool all_full = true;
      for (int o = 0; o < 8; ++o) {
        const int s = field.FindBlock(b.coord + Offset(o));
        masks[o] = s >= 0 ? field_masks_.data() + std::size_t(s) * kW * kW : nullptr;
        all_full = all_full && s >= 0 && field_full_[s] == 2;
      }
      if (!all_full) CountBlock(masks, table, &rows_[bi], &b);
    });

    // Offsets in block order.
#pragma omp single
    if (counted) {
      std::uint32_t num_verts = 0, num_tris = 0;
      for (Block& b : blocks_) {
        b.vert_begin = num_verts;
        b.tri_begin = num_tris;
        num_verts += b.num_verts;
        num_tris += b.num_tris;
      }
      mesh->vertices.resize(num_verts);
      mesh->normals.resize(num_verts);
      mesh->triangles.resize(num_tris);
    }

    // Pass 2: vertices and triangles of each block.
    if (counted) SlabbedFor(num_blocks, 8, cancelled, &stopped[1], [&](int bi) {
      const Block& b = blocks_[bi];
      if (b.num_verts > 0)
        BlockVertices(field, b, rows_[bi], cube_root, iso, mesh->vertices.data(), mesh->normals.data());
      if (b.num_tris == 0) return;
      // Every block owning a crossed edge is a candidate (one end of the edge is inside).
      const Block* owner_block[8];
      const Rows* owner_rows[8];
      for (int o = 0; o < 8; ++o) {
        const Vec3i c = b.coord + Offset(o);
        const int s = (c.array() < dims.array()).all() ? slot_of_key_[field.Key(c)] : -1;
        owner_block[o] = s >= 0 ? &blocks_[s] : nullptr;
        owner_rows[o] = s >= 0 ? &rows_[s] : nullptr;
      }
      BlockTriangles(b, rows_[bi], owner_block, owner_rows, table, mesh->triangles.data());
    });
  }
  if (!stopped[0] && !stopped[1]) return true;
  mesh->Clear();  // interrupted: no partial mesh
  return false;
}

}  // namespace mpm
