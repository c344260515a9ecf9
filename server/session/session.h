// A session's description and progress as the service reports it (no gRPC types), and its
// state machine:
//
//   QUEUED -> BUILDING -> RUNNING <-> PAUSED -> COMPLETED / FAILED / CANCELLED
//   (QUEUED, BUILDING <-> PAUSED too; resume goes through QUEUED; a session whose scene is
//   built skips BUILDING; any unfinished state can end FAILED or CANCELLED)
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "scene/scene_objects.h"

namespace mpm {

enum class SessionState {
  kQueued = 1, kRunning = 2, kPaused = 3, kCompleted = 4, kFailed = 5, kCancelled = 6, kBuilding = 7
};

const char* SessionStateName(SessionState state);  // "QUEUED", ...
// BUILDING and RUNNING sessions take the run slots (--max-running).
inline bool HoldsRunSlot(SessionState s) {
  return s == SessionState::kBuilding || s == SessionState::kRunning;
}
inline bool IsFinished(SessionState s) {
  return s == SessionState::kCompleted || s == SessionState::kFailed || s == SessionState::kCancelled;
}

struct SessionProgress {
  std::int64_t frames_done = 0;   // frames produced, frame 0 included
  std::int64_t frames_total = 0;  // scene frames + 1
  double sim_time = 0;            // s
  std::int64_t substeps = 0;
  double substeps_per_second = 0;  // recent rate while running
  double eta_seconds = 0;          // while running
};

using Clock = std::chrono::system_clock;

// A snapshot of one session.
struct SessionInfo {
  std::string id, owner, scene_name;
  std::map<std::string, std::string> labels;
  SessionState state = SessionState::kQueued;
  SessionProgress progress;
  std::string error;
  Clock::time_point create_time;
  Clock::time_point start_time{}, end_time{};  // epoch = not yet
  std::int64_t particle_count = 0;
  std::vector<SceneObject> objects;  // DescribeObjects of the session's scene (particles: once built)
  std::vector<SceneCollider> colliders;  // DescribeColliders of the session's scene
  std::vector<std::string> warnings;  // the scene's non-fatal notes (admission, then sampling)
  std::int64_t oldest_frame = -1, newest_frame = -1;
  Eigen::Vector3d domain_extent = Eigen::Vector3d::Zero();
  double frame_duration = 0;
  bool meshing = false, velocity = false, material = false, object = false;
  std::uint64_t version = 0;  // bumps on every change
  std::uint64_t sequence = 0;  // creation order
};

}  // namespace mpm
