// A collider's surface as a triangle mesh (SurfaceMesh) at any time, for frames and files: its
// shape tessellated once in the shape frame (core/collider.h), then placed by the pose of each
// frame (x = to_shape^T (y - shape_offset)). A plane is unbounded: its surface is the convex
// polygon where it meets the domain box [0, extent], rebuilt at each time.
//
// Tessellations (metres; vertex normals unit and outward; triangles counter-clockwise seen
// from outside):
//   box       24 vertices, 12 triangles, flat normals (4 vertices per face)
//   sphere    a UV sphere of kSphereSegments x kSphereRings: 2 + 32 * 15 vertices,
//             960 triangles, closed, normals radial
//   cylinder  kCylinderSegments around +y from y = 0 to height: side 2 * 64 vertices with
//             radial normals, caps 65 vertices each with axial normals; 256 triangles
//   mesh      the placed mesh (world coordinates at time 0 = its shape frame), normals the
//             area-weighted mean of the faces' at each vertex
//   plane     the polygon of plane and domain box, a fan of (corners - 2) triangles with the
//             plane's normal; empty where the plane misses the box
#pragma once

#include <span>

#include <Eigen/Core>

#include "core/collider.h"
#include "core/types.h"
#include "surface/surface_mesh.h"

namespace mpm {

inline constexpr int kSphereSegments = 32, kSphereRings = 16;
inline constexpr int kCylinderSegments = 64;

// The closed surface of an analytic box, sphere or cylinder collider in its shape frame;
// empty for a plane or a mesh (whose surfaces are not fixed by the shape alone).
SurfaceMesh ShapeSurface(const Collider& collider);

// A mesh's surface: float32 vertices, the triangles as given, area-weighted vertex normals
// (zero for a vertex of degenerate triangles only).
SurfaceMesh MeshSurface(std::span<const Vec3d> vertices, std::span<const Eigen::Vector3i> triangles);

// `shape` (in the shape frame) in world coordinates at `pose` into *out (replaced).
void PlaceSurface(const SurfaceMesh& shape, const ColliderPose& pose, SurfaceMesh* out);

// The convex polygon where the plane through `point` with unit normal `normal` (world axes)
// meets the box [0, extent] (m), as a fan; empty when they meet in fewer than three distinct
// points (apart, or touching an edge or a corner only).
SurfaceMesh PlaneInBox(const Vec3d& point, const Vec3d& normal, const Vec3d& extent);

// A collider's surface at any time: tessellated once, placed per call.
class ColliderSurface {
 public:
  // `collider` is copied (a mesh collider's field is shared, not copied). `mesh`: the rest
  // surface of a mesh collider (MeshSurface of its placed mesh); ignored for other shapes.
  // `extent`: the domain's size (m), where a plane is cut.
  ColliderSurface(const Collider& collider, const Vec3d& extent, SurfaceMesh mesh = {});

  // The surface at time t (s) in world coordinates into *out (replaced).
  void At(double t, SurfaceMesh* out) const;

 private:
  Collider collider_;
  Vec3d extent_;
  SurfaceMesh shape_;  // in the shape frame; empty for a plane
};

}  // namespace mpm
