// SessionManager, the scheduler: at most limits.max_running sessions BUILDING or RUNNING;
// admitted queued ones take a slot in queue order (a built scene's worker thread starts then;
// worker.cc); pause, resume and cancel move sessions in and out of the run slots.
#include <thread>

#include "base/log.h"
#include "session/session_entry.h"

namespace mpm {

void SessionManager::ScheduleLocked() {
  int running = 0;
  for (const auto& [id, e] : sessions_) running += HoldsRunSlot(e->info.state);
  while (running < limits_.max_running) {
    Entry* next = nullptr;
    for (const auto& [id, e] : sessions_)
      if (e->info.state == SessionState::kQueued && e->admitted && !e->cancel_requested() &&
          (!next || e->queue_order < next->queue_order))
        next = e.get();
    if (!next) break;
    next->info.state = next->built ? SessionState::kRunning : SessionState::kBuilding;
    if (next->info.start_time == Clock::time_point{}) next->info.start_time = Clock::now();
    Log(LogLevel::kInfo, "session " + next->info.id + ": " + SessionStateName(next->info.state));
    if (!next->started) {
      next->started = true;
      next->worker = std::thread(&SessionManager::RunWorker, this, sessions_.at(next->info.id));
    }
    Touch(next);
    ++running;
  }
}

Status SessionManager::Pause(const std::string& owner, const std::string& id, SessionInfo* info) {
  std::lock_guard lock(mu_);
  EntryPtr e;
  if (Status s = FindLocked(owner, id, &e); !s.ok()) return s;
  SessionState& st = e->info.state;
  if (IsFinished(st))
    return {StatusCode::kFailedPrecondition, "session " + id + " is " + SessionStateName(st) +
                                                 "; only QUEUED, BUILDING or RUNNING sessions can be paused"};
  if (st != SessionState::kPaused) {
    st = SessionState::kPaused;
    Log(LogLevel::kInfo, "session " + id + ": PAUSED");
    Touch(e.get());
    PersistLocked(*e);
    ScheduleLocked();  // its run slot is free
  }
  *info = SnapshotLocked(*e);
  return Status::Ok();
}

Status SessionManager::Resume(const std::string& owner, const std::string& id, SessionInfo* info) {
  std::lock_guard lock(mu_);
  EntryPtr e;
  if (Status s = FindLocked(owner, id, &e); !s.ok()) return s;
  SessionState& st = e->info.state;
  if (IsFinished(st))
    return {StatusCode::kFailedPrecondition,
            "session " + id + " is " + SessionStateName(st) + "; only PAUSED sessions can be resumed"};
  if (st == SessionState::kPaused) {
    st = SessionState::kQueued;
    e->queue_order = ++sequence_;
    Log(LogLevel::kInfo, "session " + id + ": QUEUED (resumed)");
    Touch(e.get());
    PersistLocked(*e);
    ScheduleLocked();
  }
  *info = SnapshotLocked(*e);
  return Status::Ok();
}

Status SessionManager::Cancel(const std::string& owner, const std::string& id, SessionInfo* info) {
  std::unique_lock lock(mu_);
  EntryPtr e;
  if (Status s = FindLocked(owner, id, &e); !s.ok()) return s;
  if (IsFinished(e->info.state))
    return {StatusCode::kFailedPrecondition,
            "session " + id + " is " + SessionStateName(e->info.state) + "; it cannot be cancelled"};
  e->cancel_reason = CancelReason::kClient;
  if (!e->started) {
    lock.unlock();
    Finish(e.get(), SessionState::kCancelled, "");
    lock.lock();
  } else {
    Touch(e.get());
    changed_.wait(lock, [&] { return IsFinished(e->info.state); });
  }
  *info = SnapshotLocked(*e);
  return Status::Ok();
}

}  // namespace mpm
