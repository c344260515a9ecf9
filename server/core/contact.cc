#include "core/contact.h"

#include <algorithm>
#include <cmath>

namespace mpm {

void ApplyContact(const Wall& wall, const Vec3& n, Vec3* v_rel) {
  if (wall.behavior == WallBehavior::kSticky || n.isZero()) {
    v_rel->setZero();
    return;
  }
  const Real vn = n.dot(*v_rel);
  if (wall.behavior == WallBehavior::kSeparate && vn >= 0) return;
  *v_rel -= vn * n;
  if (wall.friction > 0) {
    const Real vt = v_rel->norm();
    *v_rel *= vt > 0 ? std::max(Real(0), 1 - wall.friction * std::abs(vn) / vt) : Real(0);
  }
}

}  // namespace mpm
