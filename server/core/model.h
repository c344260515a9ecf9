// Model: everything that stays constant during a run (MuJoCo's mjModel, Drake's model data).
//
// The domain is the box [0, resolution * dx] per axis with its grid nodes at i * dx,
// i = 0..resolution. Nodes within `bound` cells of a face belong to that face's wall.
#pragma once

#include <array>
#include <vector>

#include "core/collider.h"
#include "core/contact.h"
#include "core/material.h"
#include "core/scene_defaults.h"
#include "core/types.h"

namespace mpm {

// Faces in the order x-, x+, y-, y+, z-, z+.
enum Face { kXMin = 0, kXMax, kYMin, kYMax, kZMin, kZMax };

enum class TimeStepMode : std::uint8_t {
  kFixed = 0,  // every substep at most `dt`; a frame splits into ceil(frame_dt / dt) equal ones.
  kCfl = 1,    // dt = min(dt_max, cfl dx / max speed, wave_cfl dx / max wave speed).
};

// Defaults of what a scene sets: core/scene_defaults.h.
struct TimeStepPolicy {
  TimeStepMode mode = TimeStepMode::kFixed;
  double dt = defaults::kFixedDt;        // s, fixed mode (seed: 1e-4).
  double cfl = defaults::kCfl;           // CFL number on particle speed, cfl mode.
  double wave_cfl = defaults::kWaveCfl;  // CFL number on the elastic / acoustic wave speed.
  double dt_max = defaults::kDtMax;      // s, cfl mode upper bound.
  double dt_min = 1e-8;                  // s, cfl mode: a smaller step means a blow-up.
};

// Defaults of what a scene sets: core/scene_defaults.h.
struct Model {
  Vec3i resolution = Vec3i::Constant(defaults::kResolution);  // cells per axis (seed: 128^3)
  Real dx = Real(defaults::kExtent) / defaults::kResolution;  // cell size (m)
  int bound = defaults::kBoundaryCells;           // wall thickness in cells (seed: 3)
  std::array<Wall, 6> walls{};                    // per face, see Face
  Vec3 gravity{0, Real(defaults::kGravityY), 0};  // m/s^2
  TimeStepPolicy time_step;
  double frame_dt = defaults::kFrameDuration;     // s, duration of one frame (seed: 1/120)
  std::vector<Material> materials{SeedFluid(), SeedElastic(), SeedSnow()};
  std::vector<Collider> colliders;  // in scene order; none by default
  // A particle moving more than this many cells in one substep is a blow-up.
  Real runaway_cells = 2;

  Vec3 Extent() const { return resolution.cast<Real>() * dx; }
};

}  // namespace mpm
