// `mpmctl frames ID --out DIR`: streams a session's frames and writes them as files plus the
// manifest (frame_export.h). A rerun after an interruption fetches only what is missing; a
// stream cut by the network or a daemon restart reconnects on its own (bounded retries,
// resuming from the first frame not yet written).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "cli/connection.h"

namespace mpm::cli {

struct FramesOptions {
  std::string session_id;
  std::string out_dir;
  std::int64_t from = 0;
  std::optional<std::int64_t> to;  // inclusive
  std::int64_t stride = 1;
  bool particles = false, meshes = false;  // neither: particles, and meshes if the session has them
  std::string format = "obj";              // mesh format: obj, ply, glb
  int retries = 8;                         // reconnect attempts without progress
  bool verbose = true;                     // a line per frame written
};

// Returns an exit code (connection.h).
int FetchFrames(Connection& connection, const FramesOptions& options);

}  // namespace mpm::cli
