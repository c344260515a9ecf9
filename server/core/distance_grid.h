// DistanceGrid: a narrow-band signed distance field on a regular lattice, the shape of a mesh
// collider (core/collider.h). Negative inside, positive outside, metres.
//
// Lattice point (i, j, k) sits at origin + h (i, j, k), 0 <= i < bricks.x() * kBrick (same for
// j, k). Points are grouped in bricks of kBrick^3; only bricks that meet the band (|phi| <
// band somewhere in them) store values (`values`, kBrick^3 floats per brick, point (a, b, c)
// of a brick at a kBrick^2 + b kBrick + c). Every other brick stores only its sign: it reads
// +band (kOutside) or -band (kInside) at each of its points. Built by geometry/mesh_distance.h.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "core/types.h"

namespace mpm {

struct DistanceGrid {
  static constexpr int kBrick = 8;
  static constexpr std::int32_t kOutside = -1;
  static constexpr std::int32_t kInside = -2;

  Vec3 origin = Vec3::Zero();  // m, lattice point (0, 0, 0)
  Real h = 0;                  // m, lattice spacing
  Vec3i bricks = Vec3i::Zero();
  Real band = 0;  // m, |phi| of every point outside the stored bricks
  // Per brick, x-major ((bx * bricks.y() + by) * bricks.z() + bz): the first index of its
  // values in `values` (a multiple of kBrick^3), or kOutside / kInside.
  std::vector<std::int32_t> brick_index;
  std::vector<float> values;

  Vec3i points() const { return bricks * kBrick; }
  bool empty() const { return brick_index.empty(); }
  // phi at lattice point (i, j, k), each in range.
  Real At(int i, int j, int k) const;
  // phi at p by trilinear interpolation of the 8 surrounding lattice points, and its gradient
  // (that of the interpolant; not normalised) in *gradient. Outside the lattice: +band and a
  // zero gradient (the lattice covers the shape and its band, so nothing is in contact there).
  // A null `gradient` skips it.
  Real Sample(const Vec3& p, Vec3* gradient) const;
  // True when every point of `box` (m, the field's frame) samples +band: all lattice points
  // whose interpolation reaches into it lie in kOutside bricks or off the lattice. Exact (it
  // reads the bricks, not distances), a few brick lookups for a box of a few cells.
  bool AllOutside(const Eigen::AlignedBox<Real, 3>& box) const;
  // Bytes held by the two arrays.
  std::size_t bytes() const {
    return brick_index.capacity() * sizeof(std::int32_t) + values.capacity() * sizeof(float);
  }
};

}  // namespace mpm
