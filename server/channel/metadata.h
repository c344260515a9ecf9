// Request metadata of the mpm.v1.Simulation protocol beyond the messages, for clients and
// for balancers in front of several daemons (README "Many daemons").
#pragma once

namespace mpm {

// Every session-scoped call (GetSession, Pause/Resume/Cancel/DeleteSession, WatchSession,
// StreamFrames, GetFrame) names its session here, equal to the request's session_id, so that
// a balancer routes it to the session's node without reading the message. CreateSession,
// ListSessions and health checks carry none.
inline constexpr char kSessionMetadata[] = "x-mpm-session";

// "1" on a ListSessions: answer only this daemon's own sessions (no fan-out to its peers).
// The daemon's fan-out sends it; any client may.
inline constexpr char kLocalMetadata[] = "x-mpm-local";

// The bearer token: "Bearer <token>".
inline constexpr char kAuthorizationMetadata[] = "authorization";

}  // namespace mpm
