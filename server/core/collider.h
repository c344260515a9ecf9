// Colliders: rigid obstacles, static or moving, that act on the grid velocities (Stomakhin et
// al. 2013, section 8) and keep particles out (a particle-level projection after G2P).
//
// Frames. A collider's shape is given in its own shape frame (metres): a plane through the
// origin with unit normal `normal`, a box centred on the origin, a sphere centred on the
// origin, a cylinder along +y with its base centred on the origin, or a mesh's DistanceGrid. At
// time 0 it lies at x = rest_rotation y + rest_origin (rest_rotation a rotation; any scale is
// folded into the sizes or the mesh). Its rigid motion about the centre c moves it from there:
//   x(t) = c + d(t) + R(t) (x(0) - c)
// with d, R constant-rate (velocity, angular_velocity) or keyframed (linear d, slerped R, held
// before the first key and after the last). The collider's velocity at a world point x is
// d'(t) + omega(t) x (x - c - d(t)).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Geometry>

#include "core/contact.h"
#include "core/distance_grid.h"
#include "core/types.h"

namespace mpm {

enum class ColliderShape : std::uint8_t { kPlane = 0, kBox, kSphere, kCylinder, kMesh };

// "plane", "box", "sphere", "cylinder" or "mesh": the scene's name of the shape (the oneof
// field of mpm.v1.Collider), as sessions and export manifests list it.
const char* ColliderShapeName(ColliderShape shape);

// One key of a keyframed motion: d and R at `time`.
struct ColliderKey {
  double time = 0;                                       // s
  Vec3d translation = Vec3d::Zero();                     // m, d
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  // R
};

struct ColliderMotion {
  Vec3d velocity = Vec3d::Zero();          // m/s, constant motion
  Vec3d angular_velocity = Vec3d::Zero();  // rad/s, constant motion (world axes)
  std::vector<ColliderKey> keys;           // keyframed motion when not empty (times increasing)
  bool moving() const { return !keys.empty() || !velocity.isZero() || !angular_velocity.isZero(); }
};

// Where a collider is at one time, and how it moves there: what the contact code evaluates.
struct ColliderPose {
  Mat3 to_shape = Mat3::Identity();  // world -> shape frame: y = to_shape x + shape_offset
  Vec3 shape_offset = Vec3::Zero();
  Vec3 centre = Vec3::Zero();            // m, c + d(t)
  Vec3 velocity = Vec3::Zero();          // m/s, d'(t)
  Vec3 angular_velocity = Vec3::Zero();  // rad/s, omega(t)
  Eigen::AlignedBox<Real, 3> bounds;     // world box holding the solid at this time (plane: all)

  Vec3 VelocityAt(const Vec3& x) const { return velocity + angular_velocity.cross(x - centre); }
};

struct Collider {
  ColliderShape shape = ColliderShape::kBox;
  Mat3 rest_rotation = Mat3::Identity();  // shape frame -> world axes at time 0
  Vec3 rest_origin = Vec3::Zero();        // m, the shape frame's origin in the world at time 0
  Vec3 normal{0, 1, 0};                   // plane: unit outward normal, shape frame
  Vec3 half_size = Vec3::Zero();          // m, box
  Real radius = 0;                        // m, sphere, cylinder
  Real height = 0;                        // m, cylinder
  std::shared_ptr<const DistanceGrid> distance;  // mesh: its field, in the shape frame
  Wall contact;                           // behaviour and friction, as the walls'
  ColliderMotion motion;
  Vec3d centre = Vec3d::Zero();           // m, c: the rest bounds' centre (plane: its point)
  // World box of the solid at time 0 (m); ignored for a plane (unbounded).
  Eigen::AlignedBox3d rest_bounds;
};

// The collider's pose and velocities at time t (s).
ColliderPose PoseAt(const Collider& collider, double t);

// Signed distance (m, negative inside) from world point x to the collider at `pose`, and the
// outward unit normal there (world axes) in *normal (null: not wanted, cheaper). Inside a
// mesh, farther than its band from the surface, the normal is zero (no direction is known:
// contact then moves with it).
Real ColliderDistance(const Collider& collider, const ColliderPose& pose, const Vec3& x,
                      Vec3* normal = nullptr);

// True when world point x is inside the collider at `pose`: signed distance < 0, or <= 0 when
// `inclusive`. What contact asks (the distance without its normal).
bool ColliderContains(const Collider& collider, const ColliderPose& pose, const Vec3& x,
                      bool inclusive);

// False when no point of `box` (m, world) can be inside the collider at `pose` (signed
// distance <= 0): the box misses its bounds, or its centre is farther from the shape than the
// box's half-diagonal (analytic shapes: exact distances), or the box meets only the mesh
// field's kOutside bricks. True otherwise (then test each point).
bool ColliderMayTouch(const Collider& collider, const ColliderPose& pose,
                      const Eigen::AlignedBox<Real, 3>& box);

// Poses of every collider of a substep: during the grid update (at the substep's start) and at
// its end (where the particles are projected out of them).
struct ColliderPoses {
  std::vector<ColliderPose> grid;
  std::vector<ColliderPose> end;
  bool empty() const { return grid.empty(); }
};
void PosesAt(const std::vector<Collider>& colliders, double t, double dt, ColliderPoses* poses);

}  // namespace mpm
