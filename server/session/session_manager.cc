// SessionManager, the registry: construction, quotas, create / get / list / delete, and the
// helpers every other part uses (find, snapshot, touch, persist, erase). The other parts:
// scheduler.cc, worker.cc, waits.cc, recovery.cc, retention.cc.
#include "session/session_manager.h"

#include <algorithm>

#include "base/log.h"
#include "session/session_entry.h"
#include "session/session_id.h"

namespace mpm {

SessionManager::SessionManager(const SessionLimits& limits, FrameStore* store, DataDir* disk,
                               const DurabilityOptions& durability, const std::string& node_id)
    : limits_(limits), store_(store), disk_(disk && disk->enabled() ? disk : nullptr),
      durability_(durability), node_id_(node_id) {}

SessionManager::~SessionManager() { Shutdown(ShutdownMode::kCancel, std::chrono::seconds(0)); }

Status SessionManager::CheckQuota(const std::string& owner) const {
  std::lock_guard lock(mu_);
  return CheckQuotaLocked(owner);
}

Status SessionManager::CheckQuotaLocked(const std::string& owner) const {
  if (draining_) return {StatusCode::kUnavailable, "the daemon is shutting down"};
  const int owned = static_cast<int>(std::count_if(
      sessions_.begin(), sessions_.end(), [&](const auto& kv) { return kv.second->info.owner == owner; }));
  if (static_cast<int>(sessions_.size()) >= limits_.max_sessions)
    return {StatusCode::kResourceExhausted,
            "sessions: the daemon holds " + std::to_string(sessions_.size()) +
                " sessions, its limit (--max-sessions " + std::to_string(limits_.max_sessions) +
                "); delete finished sessions first"};
  if (owned >= limits_.max_sessions_per_client)
    return {StatusCode::kResourceExhausted,
            "sessions: client \"" + owner + "\" holds " + std::to_string(owned) +
                " sessions, its limit (--max-sessions-per-client " +
                std::to_string(limits_.max_sessions_per_client) + "); delete finished sessions first"};
  return Status::Ok();
}

void DescribeSetup(const SceneSetup& setup, SessionInfo* info) {
  info->particle_count = static_cast<std::int64_t>(setup.state.particles.size());
  info->progress.frames_total = setup.frames + 1;
  info->domain_extent = setup.model.Extent().cast<double>();
  info->frame_duration = setup.model.frame_dt;
  info->meshing = setup.output.meshing;
  info->velocity = setup.output.velocity;
  info->material = setup.output.material;
  info->object = setup.output.object;
  info->objects = DescribeObjects(setup);
  info->colliders = DescribeColliders(setup);
}

void AddWarnings(SessionInfo* info, const std::vector<std::string>& warnings) {
  constexpr std::size_t kMaxWarnings = 32, kMaxBytes = 300;
  for (const std::string& w : warnings) {
    Log(LogLevel::kInfo, "session " + info->id + ": warning: " + w);
    if (info->warnings.size() == kMaxWarnings) continue;
    info->warnings.push_back(w.size() <= kMaxBytes ? w : w.substr(0, kMaxBytes - 3) + "...");
  }
}

Status SessionManager::FitsFrameMemory(const SceneSetup& setup) const {
  // A frame's particle arrays must fit the frame memory on their own.
  const std::size_t n = setup.state.particles.size();
  const std::size_t particle_bytes =
      n * (12 + (setup.output.velocity ? 12 : 0) + (setup.output.material ? 2 : 0) +
           (setup.output.object ? 2 : 0));
  if (particle_bytes > store_->budget())
    return {StatusCode::kResourceExhausted,
            "frame memory: one frame of " + std::to_string(n) + " particles takes " +
                std::to_string(particle_bytes) + " bytes, more than the daemon's frame memory (" +
                std::to_string(store_->budget()) + " bytes, --frame-memory)"};
  return Status::Ok();
}

SessionManager::EntryPtr SessionManager::NewEntry(const std::string& owner,
                                                  const std::map<std::string, std::string>& labels,
                                                  const std::string& scene_name, bool start_paused,
                                                  SceneSetup setup) {
  auto e = std::make_shared<Entry>();
  SessionInfo& i = e->info;
  i.owner = owner;
  i.labels = labels;
  i.scene_name = scene_name;
  i.state = start_paused ? SessionState::kPaused : SessionState::kQueued;
  i.create_time = Clock::now();
  DescribeSetup(setup, &i);
  e->setup = std::move(setup);
  return e;
}

Status SessionManager::Create(const std::string& owner,
                              const std::map<std::string, std::string>& labels,
                              const std::string& scene_name, SceneSetup setup, bool start_paused,
                              SessionInfo* info, const std::string& request) {
  if (Status s = FitsFrameMemory(setup); !s.ok()) return s;
  if (Status s = CheckQuota(owner); !s.ok()) return s;
  EntryPtr e = NewEntry(owner, labels, scene_name, start_paused, std::move(setup));
  std::lock_guard lock(mu_);
  if (Status s = InsertLocked(e, request); !s.ok()) return s;
  *info = SnapshotLocked(*e);
  return Status::Ok();
}

Status SessionManager::Create(const std::string& owner,
                              const std::map<std::string, std::string>& labels,
                              const std::string& scene_name, SceneRecipe recipe, bool start_paused,
                              std::chrono::steady_clock::duration admission_wait,
                              SessionInfo* info, const std::string& request) {
  if (Status s = CheckQuota(owner); !s.ok()) return s;
  EntryPtr e = NewEntry(owner, labels, scene_name, start_paused, std::move(recipe.plan));
  e->recipe = std::move(recipe);
  e->admitted = e->built = false;
  e->creating = true;
  std::unique_lock lock(mu_);
  if (Status s = InsertLocked(e, request); !s.ok()) return s;
  e->started = true;
  e->worker = std::thread(&SessionManager::RunWorker, this, e);
  if (admission_wait > admission_wait.zero())  // zero: not even a moment's wait
    changed_.wait_for(lock, admission_wait, [&] { return e->admitted || IsFinished(e->info.state); });
  e->creating = false;
  if (!e->admission.ok()) {  // refused while Create waited: the caller gets the refusal
    const Status refusal = e->admission;
    e->deleted = true;
    lock.unlock();
    e->worker.join();
    lock.lock();
    EraseLocked(e->info.id);
    changed_.notify_all();
    return refusal;
  }
  *info = SnapshotLocked(*e);
  return Status::Ok();
}

Status SessionManager::InsertLocked(const EntryPtr& e, const std::string& request) {
  SessionInfo& i = e->info;
  // Again under the lock that inserts: concurrent creates must not pass the limits together.
  if (Status s = CheckQuotaLocked(i.owner); !s.ok()) return s;
  do i.id = NewSessionId(node_id_);
  while (sessions_.count(i.id));
  i.sequence = ++sequence_;
  e->queue_order = i.sequence;
  if (disk_) {
    if (Status s = disk_->WriteRequest(i.id, request); !s.ok()) {
      disk_->RemoveSession(i.id);
      return s;
    }
  }
  sessions_[i.id] = e;
  PersistLocked(*e);
  Log(LogLevel::kInfo, "session " + i.id + ": created by " + i.owner + " (scene \"" + i.scene_name +
                           "\", " + std::to_string(i.particle_count) + " particles, " +
                           std::to_string(i.progress.frames_total) + " frames) " +
                           SessionStateName(i.state));
  ScheduleLocked();
  return Status::Ok();
}

Status SessionManager::FindLocked(const std::string& owner, const std::string& id,
                                  EntryPtr* entry) const {
  auto it = sessions_.find(id);
  if (it == sessions_.end()) {
    // Another node's session (a front sent the call here, its owner being down): not gone.
    const std::string node = SessionIdNode(id);
    if (!node.empty() && node != node_id_) return {StatusCode::kUnavailable, ForeignSessionMessage(id, node)};
  }
  if (it == sessions_.end() || it->second->deleted || it->second->info.owner != owner)
    return {StatusCode::kNotFound, SessionNotFound(id)};
  *entry = it->second;
  return Status::Ok();
}

SessionInfo SessionManager::SnapshotLocked(const Entry& e) const {
  SessionInfo info = e.info;
  store_->Range(info.id, &info.oldest_frame, &info.newest_frame);
  return info;
}

void SessionManager::Touch(Entry* e) {
  ++e->info.version;
  changed_.notify_all();
}

Status SessionManager::Get(const std::string& owner, const std::string& id, SessionInfo* info) const {
  std::lock_guard lock(mu_);
  EntryPtr e;
  if (Status s = FindLocked(owner, id, &e); !s.ok()) return s;
  *info = SnapshotLocked(*e);
  return Status::Ok();
}

std::vector<SessionInfo> SessionManager::List(const std::string& owner) const {
  std::lock_guard lock(mu_);
  std::vector<SessionInfo> out;
  for (const auto& [id, e] : sessions_)
    if (e->info.owner == owner && !e->deleted) out.push_back(SnapshotLocked(*e));
  std::sort(out.begin(), out.end(),
            [](const SessionInfo& a, const SessionInfo& b) { return a.sequence > b.sequence; });
  return out;
}

Status SessionManager::Delete(const std::string& owner, const std::string& id) {
  EntryPtr e;
  {
    std::lock_guard lock(mu_);
    if (Status s = FindLocked(owner, id, &e); !s.ok()) return s;
    e->deleted = true;
    e->cancel_reason = CancelReason::kDeleted;
    Touch(e.get());
  }
  if (e->worker.joinable()) e->worker.join();
  std::lock_guard lock(mu_);
  EraseLocked(id);
  Log(LogLevel::kInfo, "session " + id + ": deleted");
  changed_.notify_all();
  ScheduleLocked();
  return Status::Ok();
}

void SessionManager::PersistLocked(const Entry& e) {
  if (!disk_ || e.deleted) return;
  if (Status s = disk_->WriteInfo(SnapshotLocked(e)); !s.ok())
    Log(LogLevel::kError, "session " + e.info.id + ": cannot save its metadata: " + s.message());
}

void SessionManager::EraseLocked(const std::string& id) {
  store_->Remove(id);
  if (disk_) disk_->RemoveSession(id);
  sessions_.erase(id);
}

}  // namespace mpm
