// The contact rule that walls and colliders share: how a boundary treats the grid velocity
// relative to it at a node inside it.
#pragma once

#include <cstdint>

#include "core/types.h"

namespace mpm {

// How a wall treats grid velocity at its nodes (seed section 2.2 (2) is kSeparate).
enum class WallBehavior : std::uint8_t {
  kSticky = 0,    // v = 0.
  kSlip = 1,      // normal component removed, tangential kept (less friction).
  kSeparate = 2,  // only the component into the wall is removed: v - n min(n.v, 0).
};

// A wall or collider's contact: behaviour and Coulomb friction.
struct Wall {
  WallBehavior behavior = WallBehavior::kSeparate;
  Real friction = 0;  // Coulomb coefficient mu >= 0 on the tangential velocity.
};

// Applies `wall`'s rule to the velocity v_rel (m/s) relative to the boundary at a node whose
// outward unit normal (pointing out of the solid, into the material) is n: kSeparate removes
// the component into the boundary (n.v_rel < 0), kSlip the normal component whatever its sign,
// kSticky all of v_rel; when a normal component is removed, Coulomb friction reduces the
// tangential speed by friction |removed normal speed|, never past zero. A zero n (no known
// direction) is treated as sticky.
void ApplyContact(const Wall& wall, const Vec3& n, Vec3* v_rel);

}  // namespace mpm
