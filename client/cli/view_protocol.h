// The messages between `mpmctl view`'s gateway and the viewer page (client/viewer/): JSON text
// for sessions, status and errors, and one binary message per frame whose arrays go straight
// into the page's typed arrays. The page's side is client/viewer/viewer.js.
//
// Binary frame message, little-endian: "MPMF", uint32 header length L, L bytes of header JSON
// (space-padded so that 8 + L is a multiple of 4), then the frame's arrays, each starting at a
// multiple of 4 bytes at the offset (from the message start) the header gives:
//   {"session", "frame", "time" (s), "live", "particles": N,
//    "positions": {"offset", "encoding": "float32"} or {"offset", "encoding": "uint16",
//                  "extent": [x, y, z]} (x = q / 65535 * extent), absent without particles,
//    "object": {"offset"} (N uint16 object ids), absent when the session stores none,
//    "meshes": [{"name", "kind": "object" | "collider", "index", "vertices": {"offset", "count"}
//               (float32, 3 per vertex), "normals": {...} (float32), "indices": {...} (uint32,
//               3 per triangle)}]}
#pragma once

#include <cstdint>
#include <string>

#include "mpm/v1/simulation.pb.h"
#include "wire/frame_header.h"

namespace mpm::cli::view {

// True when every section of `header` lies inside `data_size` bytes with the length its count,
// components and type give (what EncodeFrameMessage copies from).
bool SectionsFit(const FrameHeader& header, std::size_t data_size);

// The binary message of one frame: its wire header (sections into `data`, the frame's verified
// data bytes), the session's id and whether it was sent as the live (newest) frame.
std::string EncodeFrameMessage(const FrameHeader& header, const std::string& data,
                               const v1::Session& session, bool live);

// {"type": "sessions", "sessions": [...], "unreachable_nodes": [...]}: per session id,
// scene_name, state, frames_done, frames_total, eta_s (null when not running), substeps_per_s,
// labels; the nodes of a cluster whose sessions could not be listed (mpmd --peers).
std::string SessionsMessage(const v1::ListSessionsResponse& list);
// {"type": "session", "session": {...}}: the listing's fields plus objects, colliders (those
// shown in frames), domain_extent, frame_duration, oldest_frame, newest_frame, meshing, error.
std::string SessionMessage(const v1::Session& session);
// {"type": "error", "scope", "code" (gRPC code name), "message"}.
std::string ErrorMessage(const std::string& scope, const std::string& code, const std::string& message);
// {"type": "control", "action", "ok": true, "state"}.
std::string ControlMessage(const std::string& action, const v1::Session& session);
// {"type": "gateway", "following", "awaiting_ack", "last_sent", "seek"}: what the page's worker
// will send next (sent each second with the session's status; for people and tests debugging a
// page that stopped advancing). last_sent and seek are -1 when none.
std::string GatewayMessage(bool following, bool awaiting_ack, std::int64_t last_sent, std::int64_t seek);

}  // namespace mpm::cli::view
