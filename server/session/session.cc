#include "session/session.h"

namespace mpm {

const char* SessionStateName(SessionState state) {
  switch (state) {
    case SessionState::kQueued: return "QUEUED";
    case SessionState::kRunning: return "RUNNING";
    case SessionState::kPaused: return "PAUSED";
    case SessionState::kCompleted: return "COMPLETED";
    case SessionState::kFailed: return "FAILED";
    case SessionState::kCancelled: return "CANCELLED";
    case SessionState::kBuilding: return "BUILDING";
  }
  return "UNKNOWN";
}

}  // namespace mpm
