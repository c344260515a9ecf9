// SessionManager: holds the sessions, enforces the limits, schedules at most max_running at a
// time (queued ones start in order), runs each on its own worker thread, and answers the
// service's questions. No gRPC types: the service maps requests and Status codes.
// Implemented by concept: session_manager.cc (registry, quotas), scheduler.cc, worker.cc (over
// run/runner.h), waits.cc, recovery.cc, retention.cc (retention, shutdown).
//
// Ownership: every call names the calling client (`owner`); a session created by another
// client answers NOT_FOUND, so its existence does not leak. Without auth every caller is
// "anonymous". Thread-safe.
//
// Nodes (session_id.h): the ids of new sessions carry `node_id`. A call for an id that names
// another node, and that this manager does not hold, answers UNAVAILABLE naming that node
// (the owner is down or unreachable, not gone); ids without a node are this node's.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "base/status.h"
#include "scene/scene_setup.h"
#include "session/data_dir.h"
#include "session/frame_store.h"
#include "session/scene_recipe.h"
#include "session/session.h"

namespace mpm {

struct SessionLimits {
  int max_sessions = 64;             // held at once (finished ones count until deleted)
  int max_sessions_per_client = 16;  // held at once per owner
  int max_running = 1;               // run slots
  int threads = 0;                   // OpenMP threads per running session (0 = all cores)
  // Bytes a running session may hold (RunnerOptions::max_memory_bytes; 0: no limit); mpmd
  // --max-session-memory sets it with the admission's limit.
  std::size_t max_session_memory = 0;
};

enum class ShutdownMode { kCancel, kFinish };

// --data-dir behaviour: checkpoints and retention of finished sessions.
struct DurabilityOptions {
  int checkpoint_every = 10;      // frames between engine checkpoints
  double retain_seconds = 0;      // delete finished sessions older than this (0: keep)
  std::uint64_t retain_bytes = 0; // keep finished sessions' files under this total (0: no cap)
};

// Rebuilds a session's scene from the request bytes it was created with (the service parses
// its own message; this layer stores them opaquely).
using RebuildFn = std::function<Status(const std::string& request, SceneSetup* setup)>;

struct FrameReport;
class ProgressRate;

class SessionManager {
 public:
  // `disk` (may be null) persists metadata, frames (through `store`) and checkpoints.
  // `node_id`: a valid node id (CheckNodeId), or empty for ids without a node.
  SessionManager(const SessionLimits& limits, FrameStore* store, DataDir* disk = nullptr,
                 const DurabilityOptions& durability = {}, const std::string& node_id = "");

  // Loads every session of the data dir: finished ones are listed and streamable; unfinished
  // ones resume from their last checkpoint (QUEUED; PAUSED ones stay PAUSED). Corrupt
  // metadata is reported and skipped. Call once, before serving.
  void Recover(const RebuildFn& rebuild);
  ~SessionManager();  // cancels what is unfinished and joins every worker

  // RESOURCE_EXHAUSTED if `owner` may not create another session now; UNAVAILABLE when
  // draining. Create checks again; this lets the service refuse before building a scene.
  Status CheckQuota(const std::string& owner) const;

  // Takes a built scene and queues it (or holds it PAUSED).
  Status Create(const std::string& owner, const std::map<std::string, std::string>& labels,
                const std::string& scene_name, SceneSetup setup, bool start_paused,
                SessionInfo* info, const std::string& request = {});

  // Takes a scene to build (scene_recipe.h): the session's thread starts at once and admits
  // it (recipe.admit), whatever the state; once admitted the session can take a run slot, where
  // it is BUILDING (recipe.build) and then RUNNING. A paused session admits but does not build.
  // Create waits up to `admission_wait` for the admission: a refusal within it is returned
  // (and the session is gone); a later one ends the session FAILED with its message.
  Status Create(const std::string& owner, const std::map<std::string, std::string>& labels,
                const std::string& scene_name, SceneRecipe recipe, bool start_paused,
                std::chrono::steady_clock::duration admission_wait, SessionInfo* info,
                const std::string& request = {});

  Status Get(const std::string& owner, const std::string& id, SessionInfo* info) const;
  // The owner's sessions, newest first.
  std::vector<SessionInfo> List(const std::string& owner) const;

  Status Pause(const std::string& owner, const std::string& id, SessionInfo* info);
  Status Resume(const std::string& owner, const std::string& id, SessionInfo* info);
  // Returns once the worker has stopped (within one substep, or one slab of meshing).
  Status Cancel(const std::string& owner, const std::string& id, SessionInfo* info);
  // Cancels if unfinished, joins the worker, frees the frames.
  Status Delete(const std::string& owner, const std::string& id);

  // Waits until the session's version exceeds `seen_version`, it is deleted (NOT_FOUND), or
  // `deadline` passes (then returns the current snapshot; compare versions).
  Status WaitForChange(const std::string& owner, const std::string& id,
                       std::uint64_t seen_version, std::chrono::steady_clock::time_point deadline,
                       SessionInfo* info) const;

  // Waits until frame `index` has been produced (OK), the session finished without producing
  // it (OUT_OF_RANGE), it is deleted (NOT_FOUND), or `deadline` passes (DEADLINE: returns OK
  // with *ready = false).
  Status WaitForFrame(const std::string& owner, const std::string& id, std::int64_t index,
                      std::chrono::steady_clock::time_point deadline, bool* ready) const;

  // Frame `index` (OUT_OF_RANGE when evicted or not produced).
  Status GetFrame(const std::string& owner, const std::string& id, std::int64_t index,
                  std::shared_ptr<const Frame>* frame) const;

  // Stops accepting sessions; with kFinish waits up to `timeout` for unfinished sessions to
  // complete; then cancels the rest ("daemon shutting down") and joins the workers.
  void Shutdown(ShutdownMode mode, std::chrono::steady_clock::duration timeout);

  const SessionLimits& limits() const { return limits_; }
  const std::string& node_id() const { return node_id_; }
  const FrameStore& store() const { return *store_; }

 private:
  struct Entry;
  using EntryPtr = std::shared_ptr<Entry>;

  Status CheckQuotaLocked(const std::string& owner) const;
  Status FindLocked(const std::string& owner, const std::string& id, EntryPtr* entry) const;
  SessionInfo SnapshotLocked(const Entry& e) const;
  void ScheduleLocked();
  void Touch(Entry* e);  // bumps the version and wakes waiters (lock held)
  // RESOURCE_EXHAUSTED when one frame of the scene's particles exceeds the frame memory.
  Status FitsFrameMemory(const SceneSetup& setup) const;
  static EntryPtr NewEntry(const std::string& owner, const std::map<std::string, std::string>& labels,
                           const std::string& scene_name, bool start_paused, SceneSetup setup);
  // Registers and persists a new entry (quota checked again under the lock), schedules.
  Status InsertLocked(const EntryPtr& e, const std::string& request);
  void RunWorker(EntryPtr e);
  bool RunAdmission(Entry* e);  // recipe.admit; false ends the run (the session is finished)
  bool RunBuild(Entry* e);      // waits for a run slot, recipe.build; false ends the run
  // Stores one frame of the run, checkpoints when due, updates progress; false ends the run
  // (the session is then finished).
  bool PublishFrame(Entry* e, const FrameReport& report, ProgressRate* rate);
  bool CheckCancelled(Entry* e);  // the run's CancelFn: blocks while paused
  void Finish(Entry* e, SessionState state, const std::string& error);
  void FinishLocked(Entry* e, SessionState state, const std::string& error);
  void PersistLocked(const Entry& e);  // session.json, when there is a data dir
  void RetainLocked();                 // applies the retention policy
  void EraseLocked(const std::string& id);

  const SessionLimits limits_;
  FrameStore* const store_;
  DataDir* const disk_;
  const DurabilityOptions durability_;
  const std::string node_id_;
  mutable std::mutex mu_;
  mutable std::condition_variable changed_;
  std::map<std::string, EntryPtr> sessions_;
  std::uint64_t sequence_ = 0;
  bool draining_ = false;
};

}  // namespace mpm
