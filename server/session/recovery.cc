// SessionManager, recovery after a restart: every session of the data dir comes back;
// finished ones as they ended, unfinished ones from their last checkpoint (QUEUED, or PAUSED
// as they were), those whose scene cannot be rebuilt as FAILED.
#include <algorithm>

#include "base/log.h"
#include "session/session_entry.h"
#include "session/session_id.h"

namespace mpm {

void SessionManager::Recover(const RebuildFn& rebuild) {
  if (!disk_) return;
  std::lock_guard lock(mu_);
  for (const std::string& id : disk_->ListSessions()) {
    auto e = std::make_shared<Entry>();
    if (Status s = disk_->ReadInfo(id, &e->info); !s.ok()) {
      Log(LogLevel::kError, "recovery: " + s.message() + " (session skipped)");
      continue;
    }
    SessionInfo& i = e->info;
    sequence_ = std::max(sequence_, i.sequence);
    // Held here, it is served here; a front that routes by the id sends its calls elsewhere.
    if (const std::string node = SessionIdNode(id); !node.empty() && node != node_id_)
      Log(LogLevel::kWarning, "session " + id + ": its id names node " + node + ", not this node (" +
                                  node_id_ + "): a front routes its calls to " + node);
    if (IsFinished(i.state)) {
      e->worker_done = true;
      store_->MarkPersisted(id, i.progress.frames_done);
      sessions_[id] = e;
      continue;
    }
    std::string request;
    Status s = disk_->ReadRequest(id, &request);
    if (s.ok()) s = rebuild(request, &e->setup);
    if (!s.ok()) {
      i.state = SessionState::kFailed;
      i.error = "cannot resume after a restart: " + s.message();
      i.end_time = Clock::now();
      e->worker_done = true;
      store_->MarkPersisted(id, i.progress.frames_done);
      sessions_[id] = e;
      PersistLocked(*e);
      Log(LogLevel::kError, "session " + id + ": " + i.error);
      continue;
    }
    State checkpoint;
    std::int64_t resume_frame = 0;  // the state's frame, already on disk
    if (Status c = disk_->ReadCheckpoint(id, &checkpoint); c.ok()) {
      e->setup.state = std::move(checkpoint);
      resume_frame = e->setup.state.frame;
    } else if (c.code() != StatusCode::kNotFound) {
      Log(LogLevel::kError, "session " + id + ": " + c.message() + "; restarting from frame 0");
    }
    const bool have_frame = disk_->HasFrame(id, resume_frame);
    i.progress.frames_done = have_frame ? resume_frame + 1 : 0;
    i.progress.sim_time = e->setup.state.time;
    i.progress.substeps = e->setup.state.substep;
    store_->MarkPersisted(id, i.progress.frames_done);
    if (i.state != SessionState::kPaused) i.state = SessionState::kQueued;
    e->queue_order = i.sequence;
    sessions_[id] = e;
    Log(LogLevel::kInfo, "session " + id + ": recovered at frame " + std::to_string(i.progress.frames_done) +
                             " of " + std::to_string(i.progress.frames_total) + ", " + SessionStateName(i.state));
  }
  for (auto& [id, e] : sessions_) e->queue_order = std::max(e->queue_order, e->info.sequence);
  RetainLocked();
  ScheduleLocked();
}

}  // namespace mpm
