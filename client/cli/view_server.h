// `mpmctl view`'s gateway: one web page (client/viewer/, embedded at build time) and a
// WebSocket per open page, served over HTTP with Boost.Beast; behind it, gRPC to mpmd with
// every connection option mpmctl has (TLS, tokens). The daemon stays gRPC only.
//
// Each page gets a worker thread that speaks gRPC for it: the sessions list every second, the
// open session's status every second, frames on demand, and pause / resume / cancel. Frames
// are pulled, newest first, one at a time: the next is fetched only after the page has
// acknowledged the last, so a slow browser sees the newest frame and the gateway holds at most
// one frame per page (view_protocol.h has the messages).
#pragma once

#include <atomic>
#include <cstdint>
#include <string>

#include "cli/connection.h"

namespace mpm::cli {

struct ViewOptions {
  std::string session_id;               // open straight into this session (optional)
  std::string listen = "127.0.0.1:8080";  // host:port of the page
};

// Frames the gateway holds for all pages (fetched, not yet written), for GET /stats.
struct ViewStats {
  std::atomic<int> viewers{0};
  std::atomic<std::int64_t> frames_held{0}, bytes_held{0}, max_bytes_held{0};
  void Hold(std::int64_t bytes);
  void Release(std::int64_t bytes);
};

// Serves until SIGINT or SIGTERM; returns an exit code (connection.h): kExitUsage when it cannot
// listen on options.listen.
int RunView(Connection& connection, const ViewOptions& options);

}  // namespace mpm::cli
