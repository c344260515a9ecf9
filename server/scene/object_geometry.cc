#include "scene/object_geometry.h"

#include <algorithm>
#include <cmath>

#include "base/message_text.h"
#include "core/scene_defaults.h"

namespace mpm {
namespace {

Vec3d ToVec(const v1::Vec3& v) { return Vec3d(v.x(), v.y(), v.z()); }

}  // namespace

SceneGrid SceneGridOf(const v1::Domain& d) {
  const Vec3d extent = d.has_extent() ? ToVec(d.extent()) : Vec3d::Constant(defaults::kExtent);
  const int resolution = d.has_resolution() ? int(d.resolution()) : defaults::kResolution;
  SceneGrid g;
  g.dx = extent.maxCoeff() / resolution;
  for (int a = 0; a < 3; ++a) g.cells(a) = std::max(8, int(std::lround(extent(a) / g.dx)));
  return g;
}

Status ObjectSpacing(const v1::Object& o, const std::string& field, double dx, double* spacing) {
  const v1::Sampling& s = o.sampling();
  *spacing = dx * defaults::kSpacingCells;
  if (s.has_spacing()) *spacing = s.spacing();
  if (s.has_particles_per_cell()) *spacing = dx / std::cbrt(double(s.particles_per_cell()));
  if (*spacing < dx / 8 || *spacing > 4 * dx)
    return InvalidArgumentError(field + ".sampling: spacing " + FormatNumber(*spacing) +
                                " m is outside [dx / 8, 4 dx] = [" + FormatNumber(dx / 8) + ", " +
                                FormatNumber(4 * dx) + "]");
  return Status::Ok();
}

Eigen::AlignedBox3d PrimitiveLocalBounds(const v1::Object& o) {
  switch (o.shape_case()) {
    case v1::Object::kBox: {
      const Vec3d half = ToVec(o.box().size()) / 2;
      return Eigen::AlignedBox3d(-half, half);
    }
    case v1::Object::kSphere: {
      const double r = o.sphere().radius();
      return Eigen::AlignedBox3d(Vec3d::Constant(-r), Vec3d::Constant(r));
    }
    case v1::Object::kCylinder: {
      const double r = o.cylinder().radius(), h = o.cylinder().height();
      return Eigen::AlignedBox3d(Vec3d(-r, 0, -r), Vec3d(r, h, r));
    }
    default:
      return Eigen::AlignedBox3d();
  }
}

Eigen::AlignedBox3d PrimitiveLatticeBounds(const v1::Object& o) {
  return TransformedBounds(o.transform(), BoxCorners(PrimitiveLocalBounds(o)));
}

Placement ObjectPlacement(const v1::Object& o, const TriMesh* mesh) {
  if (o.shape_case() == v1::Object::kMesh && mesh != nullptr)
    return ToPlacement(o.transform(), mesh->vertices);
  return ToPlacement(o.transform(), {});
}

Eigen::AlignedBox3d ObjectWorldBounds(const v1::Object& o, const TriMesh* mesh) {
  const Placement place = ObjectPlacement(o, mesh);
  const Eigen::Matrix3d& l = place.linear;
  Eigen::AlignedBox3d world;
  switch (o.shape_case()) {
    case v1::Object::kSphere: {
      // The placed ellipsoid reaches r * |row a of L| from its centre along world axis a.
      const Vec3d half = o.sphere().radius() * l.rowwise().norm();
      world.extend(place.translation - half).extend(place.translation + half);
      return world;
    }
    case v1::Object::kCylinder: {
      // Two end discs (local y = 0 and height), spanned by L e_x and L e_z: a disc reaches
      // r * sqrt(L_a0^2 + L_a2^2) from its centre along world axis a.
      const double r = o.cylinder().radius();
      Vec3d half;
      for (int a = 0; a < 3; ++a) half(a) = r * std::hypot(l(a, 0), l(a, 2));
      for (double y : {0.0, o.cylinder().height()}) {
        const Vec3d centre = place.Apply(Vec3d(0, y, 0));
        world.extend(centre - half).extend(centre + half);
      }
      return world;
    }
    case v1::Object::kMesh:
      if (mesh != nullptr)
        for (const Vec3d& v : mesh->vertices) world.extend(place.Apply(v));
      return world;
    default:
      return PrimitiveLatticeBounds(o);  // a box: its placed corners are its extreme points
  }
}

}  // namespace mpm
