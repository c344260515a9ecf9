// `mpmctl run`: runs the embedded engine locally, no daemon, and writes per-frame statistics.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

namespace mpm::cli {

struct RunOptions {
  std::string scene = "default";  // built-in scene: default | seed | dam
  std::string out_dir = "out/default";
  std::string mesh_dir;           // seed meshes; empty: $MPM_MESH_DIR or ../shared/meshes
  int frames = 0;                 // 0: the scene's own count (default 120, seed 300)
  int threads = 0;                // 0: all cores
  bool quiet = false;
};

// Registers the subcommand; `options` must outlive the app.
CLI::App* AddRunCommand(CLI::App* app, RunOptions* options);

// Runs it. Returns the process exit code (0 ok, 2 engine error, 1 bad input).
int RunLocal(const RunOptions& options);

}  // namespace mpm::cli
