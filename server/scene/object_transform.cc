#include "scene/object_transform.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/scene_defaults.h"

namespace mpm {
namespace {

Vec3d ToVec(const v1::Vec3& v) { return Vec3d(v.x(), v.y(), v.z()); }

// Diagonal of F for a rotated bounding box of `extent` (see ToPlacement).
Vec3d FitFactors(const v1::Fit& fit, const Vec3d& extent) {
  const Vec3d size = fit.has_size() ? Vec3d::Constant(fit.size()) : ToVec(fit.size_xyz());
  Vec3d factor = Vec3d::Constant(std::numeric_limits<double>::infinity());
  double smallest = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (extent(a) > 0) factor(a) = size(a) / extent(a);
    smallest = std::min(smallest, factor(a));
  }
  if (!std::isfinite(smallest)) return Vec3d::Ones();
  const bool keep_aspect = fit.has_keep_aspect() ? fit.keep_aspect() : defaults::kFitKeepAspect;
  if (keep_aspect) return Vec3d::Constant(smallest);
  for (int a = 0; a < 3; ++a)
    if (!(extent(a) > 0)) factor(a) = smallest;
  return factor;
}

}  // namespace

Eigen::Matrix3d EulerRotation(const v1::Vec3& degrees) {
  const Vec3d rad = ToVec(degrees) * (M_PI / 180);
  return (Eigen::AngleAxisd(rad.z(), Vec3d::UnitZ()) * Eigen::AngleAxisd(rad.y(), Vec3d::UnitY()) *
          Eigen::AngleAxisd(rad.x(), Vec3d::UnitX()))
      .toRotationMatrix();
}

Vec3d TransformScale(const v1::Transform& t) {
  Vec3d scale = Vec3d::Constant(defaults::kScale);
  if (t.has_scale()) scale.setConstant(t.scale());
  if (t.has_scale_xyz()) scale = ToVec(t.scale_xyz());
  return scale;
}

Placement ToPlacement(const v1::Transform& t, std::span<const Vec3d> shape_points) {
  const Eigen::Matrix3d r = EulerRotation(t.rotation_deg());
  if (t.has_fit()) {
    Eigen::AlignedBox3d rotated;
    for (const Vec3d& p : shape_points) rotated.extend(r * p);
    const Vec3d extent = rotated.isEmpty() ? Vec3d(Vec3d::Zero()) : Vec3d(rotated.sizes());
    const Vec3d centre = rotated.isEmpty() ? Vec3d(Vec3d::Zero()) : Vec3d(rotated.center());
    const Vec3d factor = FitFactors(t.fit(), extent);
    return Placement{factor.asDiagonal() * r,
                     ToVec(t.translation()) - factor.cwiseProduct(centre)};
  }
  return Placement{r * TransformScale(t).asDiagonal(), ToVec(t.translation())};
}

Eigen::AlignedBox3d TransformedBounds(const v1::Transform& t, std::span<const Vec3d> shape_points) {
  const Placement place = ToPlacement(t, shape_points);
  Eigen::AlignedBox3d world;
  for (const Vec3d& p : shape_points) world.extend(place.Apply(p));
  return world;
}

std::array<Vec3d, 8> BoxCorners(const Eigen::AlignedBox3d& box) {
  std::array<Vec3d, 8> corners;
  for (int c = 0; c < 8; ++c) corners[c] = box.corner(Eigen::AlignedBox3d::CornerType(c));
  return corners;
}

}  // namespace mpm
