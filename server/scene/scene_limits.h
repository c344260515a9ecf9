// Server-side limits on what one scene may ask for; each is a flag of mpmd and mpmctl.
#pragma once

#include <cstddef>
#include <cstdint>

#include <unistd.h>

namespace mpm {

// Half of the machine's physical memory (bytes), from sysconf; 8 GiB when it cannot be read.
inline std::size_t HalfOfPhysicalMemory() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
  if (pages <= 0 || page <= 0) return std::size_t(8) << 30;
  return std::size_t(pages) * std::size_t(page) / 2;
}

struct SceneLimits {
  std::uint32_t max_resolution = 1024;             // cells along the longest axis
  std::uint32_t max_frames = 100000;
  std::size_t max_particles = 20'000'000;          // per scene
  std::size_t max_objects = 256;
  std::size_t max_colliders = 64;                  // per scene
  std::size_t max_mesh_bytes = 256u << 20;         // embedded mesh data, all objects together
  std::size_t max_mesh_triangles = 10'000'000;     // per mesh
  // Estimated bytes of one session (scene/admission.h: engine, grid, one frame, mesher);
  // mpmd --max-session-memory.
  std::size_t max_session_memory = HalfOfPhysicalMemory();
};

}  // namespace mpm
