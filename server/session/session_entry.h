// SessionManager's record of one session, shared by the files that implement the manager
// (registry, scheduler, worker, recovery, retention); not for other users. Fields are guarded
// by the manager's mutex, except `setup` and `recipe`, which only the worker touches once it has
// started.
#pragma once

#include <cstdint>
#include <string>
#include <thread>
#include <vector>

#include "session/cancel_reason.h"
#include "session/session_manager.h"

namespace mpm {

struct SessionManager::Entry {
  SessionInfo info;
  SceneSetup setup;    // the plan until built
  SceneRecipe recipe;  // empty when created built (or recovered)
  bool admitted = true, built = true;  // false until recipe.admit / recipe.build succeed
  bool creating = false;  // Create is still waiting for the admission
  Status admission;       // recipe.admit's refusal, for that waiting Create
  std::uint64_t queue_order = 0;  // smaller starts first
  CancelReason cancel_reason = CancelReason::kNone;
  bool deleted = false;
  bool started = false;  // worker thread launched (at Create for a recipe, else when scheduled)
  bool worker_done = false;
  bool shutdown_cancelled = false;  // stays unfinished on disk: resumes after a restart
  std::thread worker;

  bool cancel_requested() const { return cancel_reason != CancelReason::kNone; }
};

// What a session reports of its scene (setup: a plan or the built scene): frames, domain,
// output, objects and particle counts.
void DescribeSetup(const SceneSetup& setup, SessionInfo* info);

// Logs `warnings` and appends them to info->warnings, at most 32 of at most 300 bytes each.
void AddWarnings(SessionInfo* info, const std::vector<std::string>& warnings);

// NOT_FOUND's message for session `id`.
inline std::string SessionNotFound(const std::string& id) {
  return "session \"" + id + "\" not found";
}

}  // namespace mpm
