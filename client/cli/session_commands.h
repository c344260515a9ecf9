// The daemon commands of mpmctl: submit, list, status, watch, pause, resume, cancel, delete,
// health. Each returns an exit code (connection.h).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "cli/connection.h"
#include "cli/frames_command.h"

namespace mpm::cli {

struct SubmitOptions {
  std::string scene_file;
  bool paused = false;
  std::vector<std::string> labels;  // k=v
  bool watch = false;
  std::string out_dir;  // non-empty: stream the frames there while it runs
  std::vector<std::string> mesh_path;
  std::string format = "obj";
};

int Submit(Connection& c, const SubmitOptions& o);
int List(Connection& c, const std::string& state);
int ShowStatus(Connection& c, const std::string& id);
// Follows the session to its end; exit 3 when it ends FAILED or CANCELLED.
int Watch(Connection& c, const std::string& id);
// verb: "pause", "resume", "cancel", "delete".
int Control(Connection& c, const std::string& verb, const std::string& id);
int Health(Connection& c);

}  // namespace mpm::cli
