// Server-side limits on what one scene may ask for; each is a flag of mpmd and mpmctl.
#pragma once

#include <cstddef>
#include <cstdint>

namespace mpm {

struct SceneLimits {
  std::uint32_t max_resolution = 1024;             // cells along the longest axis
  std::uint32_t max_frames = 100000;
  std::size_t max_particles = 20'000'000;          // per scene
  std::size_t max_objects = 256;
  std::size_t max_mesh_bytes = 256u << 20;         // embedded mesh data, all objects together
  std::size_t max_mesh_triangles = 10'000'000;     // per mesh
};

}  // namespace mpm
