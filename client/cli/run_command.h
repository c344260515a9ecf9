// `mpmctl run`: runs the embedded engine locally, no daemon, and writes per-frame statistics.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace mpm::cli {

struct RunOptions {
  std::string scene_file;                // JSON in the mpm.v1.Scene mapping
  std::string out_dir = "out/run";
  std::vector<std::string> mesh_path;    // folders searched for relative mesh paths
  int frames = 0;                        // 0: the scene's time.frames
  int threads = 0;                       // 0: all cores
  bool quiet = false;
};

// Registers the subcommand; `options` must outlive the app.
CLI::App* AddRunCommand(CLI::App* app, RunOptions* options);

// Runs it. Returns the process exit code (0 ok, 2 engine error, 1 bad input).
int RunLocal(const RunOptions& options);

}  // namespace mpm::cli
