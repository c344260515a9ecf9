// An object's transform (mpm.v1.Transform: translation, scale or scale_xyz, rotation_deg, fit)
// as one affine map from the shape's frame to the world, x_world = linear x_shape + translation
// (m). The one place of this math: the scene builder places shapes with it, and any estimate
// of what an object occupies (its world bounding box) calls TransformedBounds.
#pragma once

#include <array>
#include <span>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/types.h"
#include "mpm/v1/scene.pb.h"

namespace mpm {

struct Placement {
  Eigen::Matrix3d linear;  // 3 x 3, shape frame -> world axes (rotation times scale)
  Vec3d translation;       // m, world
  Vec3d Apply(const Vec3d& x) const { return linear * x + translation; }
};

// R = Rz Ry Rx for rotations of degrees.x about x, then degrees.y about y, then degrees.z
// about z (Transform.rotation_deg, ColliderKey.rotation_deg).
Eigen::Matrix3d EulerRotation(const v1::Vec3& degrees);
// The scale factors of `t` without fit: scale, or scale_xyz, or 1.
Vec3d TransformScale(const v1::Transform& t);

// The map of `t` (validated: scene_validation.h). R = Rz Ry Rx from rotation_deg (applied x,
// then y, then z).
// - Without fit: linear = R diag(scale), translation = t.translation; `shape_points` unused.
// - With fit: rotate, then scale and centre: linear = F R, translation = t.translation - F c,
//   c the centre of the bounding box of R p over shape_points (the mesh's vertices, m in its
//   own units), F = f I with f = min over axes of size_a / extent_a (fit.keep_aspect, default)
//   or diag(size_a / extent_a) per axis; an axis of zero extent takes the smallest factor of
//   the others, 1 if every extent is 0 (or there are no points).
Placement ToPlacement(const v1::Transform& t, std::span<const Vec3d> shape_points);

// World bounding box (m) of `shape_points` under ToPlacement(t, shape_points): for a mesh its
// vertices, for a primitive the 8 corners of its box in its own frame (BoxCorners; a bound,
// exact for boxes). Empty for no points.
Eigen::AlignedBox3d TransformedBounds(const v1::Transform& t, std::span<const Vec3d> shape_points);

// The 8 corners of `box`, in Eigen's CornerType order.
std::array<Vec3d, 8> BoxCorners(const Eigen::AlignedBox3d& box);

}  // namespace mpm
