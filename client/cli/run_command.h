// `mpmctl run SCENE.json --out DIR`: runs the embedded engine locally, no daemon, and writes
// the same files as `mpmctl submit --out` / `mpmctl frames` (frame_export.h), frame 0 (the
// initial state) included. --stats adds stats.csv (per frame, per object statistics).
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
  std::string format = "obj";            // mesh files: obj, ply, glb
  bool stats = false;                    // also write stats.csv
  bool quiet = false;
  bool json = false;
};

// Registers the subcommand; `options` must outlive the app.
CLI::App* AddRunCommand(CLI::App* app, RunOptions* options);

// Runs it. Returns the process exit code (0 ok, 1 bad input, 3 the engine failed).
int RunLocal(const RunOptions& options);

}  // namespace mpm::cli
