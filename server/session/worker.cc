// SessionManager, the worker: one thread per started session admits and builds its scene when
// it came as a recipe (scene_recipe.h), runs its frames (run/runner.h) and publishes each one:
// into the frame store, a checkpoint when due, progress, and the session's end (COMPLETED with
// its last frame, CANCELLED, FAILED).
#include <omp.h>

#include <algorithm>

#include "base/log.h"
#include "run/runner.h"
#include "session/progress_rate.h"
#include "session/session_entry.h"

namespace mpm {

void SessionManager::RunWorker(EntryPtr ep) {
  Entry* e = ep.get();
  if (limits_.threads > 0) omp_set_num_threads(limits_.threads);
  if (!e->admitted && !RunAdmission(e)) return;
  if (!e->built && !RunBuild(e)) return;
  RunnerOptions options;
  options.last_frame = e->info.progress.frames_total - 1;
  // A session recovered from a checkpoint has its checkpoint frame on disk already.
  options.skip_first_frame = e->info.progress.frames_done > e->setup.state.frame;
  options.checkpoint_every = disk_ ? durability_.checkpoint_every : 0;
  options.cancelled = [this, e] { return CheckCancelled(e); };
  options.max_memory_bytes = limits_.max_session_memory;
  ProgressRate rate;
  const RunResult run = RunFrames(&e->setup, options, [&](const FrameReport& frame) {
    return PublishFrame(e, frame, &rate);
  });
  if (run.end == RunEnd::kCancelled) return Finish(e, SessionState::kCancelled, "");
  if (run.end == RunEnd::kFailed)
    return Finish(e, SessionState::kFailed,
                  "frame " + std::to_string(run.frame) + ": " + run.status.message());
  // PublishFrame finished the session: with its last frame (frames_total >= 1 always), or
  // when the frame store refused a frame.
}

bool SessionManager::RunAdmission(Entry* e) {
  std::vector<std::string> warnings;
  const Status s = e->recipe.admit(&warnings);
  std::lock_guard lock(mu_);
  AddWarnings(&e->info, warnings);
  if (s.ok()) {
    e->admitted = true;
    Touch(e);
    ScheduleLocked();
    return true;
  }
  if (!e->creating) {
    FinishLocked(e, SessionState::kFailed, s.message());
    return false;
  }
  // Create is still waiting: it answers the refusal itself and removes the session.
  e->admission = s;
  e->info.state = SessionState::kFailed;
  e->worker_done = true;
  Touch(e);
  return false;
}

bool SessionManager::RunBuild(Entry* e) {
  if (CheckCancelled(e)) {  // waits for a run slot (BUILDING)
    Finish(e, SessionState::kCancelled, "");
    return false;
  }
  SceneSetup setup;
  std::vector<std::string> warnings;
  Status s = e->recipe.build([this, e] { return CheckCancelled(e); }, &setup, &warnings);
  if (s.ok()) s = FitsFrameMemory(setup);
  std::lock_guard lock(mu_);
  AddWarnings(&e->info, warnings);
  if (!s.ok()) {
    if (e->cancel_requested()) FinishLocked(e, SessionState::kCancelled, "");
    else FinishLocked(e, SessionState::kFailed, s.message());
    return false;
  }
  e->recipe = {};  // frees what admission loaded
  DescribeSetup(setup, &e->info);
  e->setup = std::move(setup);
  e->built = true;
  if (e->info.state == SessionState::kBuilding) e->info.state = SessionState::kRunning;
  Log(LogLevel::kInfo, "session " + e->info.id + ": built (" + std::to_string(e->info.particle_count) +
                           " particles), " + SessionStateName(e->info.state));
  Touch(e);
  PersistLocked(*e);
  return true;
}

bool SessionManager::PublishFrame(Entry* e, const FrameReport& report, ProgressRate* rate) {
  const std::int64_t index = report.frame->index;
  if (Status st = store_->Put(e->info.id, report.frame); !st.ok()) {
    std::lock_guard lock(mu_);
    FinishLocked(e, SessionState::kFailed, "frame " + std::to_string(index) + ": " + st.message());
    return false;
  }
  if (report.checkpoint_due)
    if (Status st = disk_->WriteCheckpoint(e->info.id, *report.state); !st.ok())
      Log(LogLevel::kError, "session " + e->info.id + ": checkpoint at frame " +
                                std::to_string(index) + " failed: " + st.message());
  std::lock_guard lock(mu_);
  SessionProgress& p = e->info.progress;
  p.frames_done = report.state->frame + 1;
  p.sim_time = report.state->time;
  p.substeps = report.state->substep;
  if (report.advanced) {
    rate->Add(report.substeps, std::max(report.advance_seconds, 1e-9));
    p.substeps_per_second = rate->substeps_per_second();
    p.eta_seconds = rate->seconds_per_frame() * static_cast<double>(p.frames_total - p.frames_done);
  }
  // The last frame and COMPLETED in one step: a reader that has the last frame never sees
  // the session still RUNNING.
  if (p.frames_done == p.frames_total) {
    FinishLocked(e, SessionState::kCompleted, "");
    return false;
  }
  Touch(e);
  if (report.checkpoint_due) PersistLocked(*e);
  return true;
}

bool SessionManager::CheckCancelled(Entry* e) {
  std::unique_lock lock(mu_);
  changed_.wait(lock, [&] { return e->cancel_requested() || HoldsRunSlot(e->info.state); });
  return e->cancel_requested();
}

void SessionManager::Finish(Entry* e, SessionState state, const std::string& error) {
  std::lock_guard lock(mu_);
  FinishLocked(e, state, error);
}

void SessionManager::FinishLocked(Entry* e, SessionState state, const std::string& error) {
  const bool cancelled = state == SessionState::kCancelled;
  e->info.state = state;
  e->info.error = cancelled && error.empty() ? CancelReasonText(e->cancel_reason) : error;
  e->info.end_time = Clock::now();
  e->info.progress.eta_seconds = 0;
  e->info.progress.substeps_per_second = 0;
  e->worker_done = true;
  e->shutdown_cancelled = cancelled && draining_ && e->cancel_reason == CancelReason::kShutdown;
  if (!e->shutdown_cancelled) PersistLocked(*e);
  Log(state == SessionState::kFailed ? LogLevel::kError : LogLevel::kInfo,
      "session " + e->info.id + ": " + SessionStateName(state) +
          (error.empty() ? "" : " (" + error + ")") + " after " +
          std::to_string(e->info.progress.frames_done) + " frames");
  Touch(e);
  RetainLocked();
  ScheduleLocked();
}

}  // namespace mpm
