// State: everything that changes during a run (MuJoCo's mjData). A State plus its Model is a
// complete checkpoint: the solver keeps no other history.
#pragma once

#include <cstdint>

#include "core/particles.h"

namespace mpm {

struct State {
  Particles particles;
  double time = 0;           // s, simulated time of the last completed substep
  std::int64_t frame = 0;    // frames completed
  std::int64_t substep = 0;  // substeps completed since the start
};

}  // namespace mpm
