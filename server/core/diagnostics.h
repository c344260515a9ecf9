// Per-object summaries of a State: what a person checks first when a run looks wrong.
#pragma once

#include <cstddef>
#include <vector>

#include "core/state.h"

namespace mpm {

struct ObjectStats {
  std::size_t particles = 0;
  double mass = 0;                         // kg
  Vec3d centroid = Vec3d::Zero();          // m, mass-weighted
  Vec3d lo = Vec3d::Zero(), hi = Vec3d::Zero();  // m, bounding box
  Vec3d momentum = Vec3d::Zero();          // kg m/s
  double kinetic_energy = 0;               // J
  double max_speed = 0;                    // m/s
  double mean_j = 1;                       // mass-weighted volume ratio (fluid J; else det F)
  bool finite = true;                      // every x, v, C, F, J, Jp finite
};

// One entry per object id in [0, num_objects); ids beyond are ignored.
std::vector<ObjectStats> ComputeObjectStats(const State& state, std::size_t num_objects);

}  // namespace mpm
